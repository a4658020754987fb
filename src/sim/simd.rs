//! Wider vectors for the streaming loops of the step, chosen at run time.
//!
//! The release build targets baseline x86-64 (SSE2: two f64 per instruction), so that the
//! binary runs on any x86-64 machine. The loops that stream over every grain (Verlet's
//! prediction and correction, monomer gravity and drag) and the neighbour build are also
//! compiled with AVX2 (four per instruction) through [`dispatch!`], and that copy runs where
//! the processor has it; the pair filter and the rebuild test (displacements, their bounding
//! box and finiteness in one pass) have hand-written AVX2 copies that ask [`avx2`] the same
//! way. Results are bit-identical either way: the same IEEE operations in the same order per
//! element (Rust never contracts a multiply and an add into an FMA), only more elements per
//! instruction; tests compare both paths on whole runs and on random pair lists.

use std::sync::atomic::{AtomicU8, Ordering};

/// 0: not decided yet; 1: baseline; 2: AVX2.
static MODE: AtomicU8 = AtomicU8::new(0);

/// Whether the AVX2 copies run: the processor has AVX2, `GRAIN_RATCHET_SIMD` is not
/// `baseline` (read once), and [`set`] has not said otherwise.
#[inline]
pub fn avx2() -> bool {
    match MODE.load(Ordering::Relaxed) {
        0 => decide(),
        m => m == 2,
    }
}

#[cold]
fn decide() -> bool {
    let off = std::env::var("GRAIN_RATCHET_SIMD").is_ok_and(|v| v == "baseline");
    let on = hardware() && !off;
    MODE.store(if on { 2 } else { 1 }, Ordering::Relaxed);
    on
}

fn hardware() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// Use the AVX2 loops from now on where the processor has them (`on`), or the baseline ones:
/// for tests and benchmarks that compare the two.
pub fn set(on: bool) {
    MODE.store(if on && hardware() { 2 } else { 1 }, Ordering::Relaxed);
}

/// Whether this processor has AVX2 at all.
pub fn available() -> bool {
    hardware()
}

/// `pub fn $name(args) -> ret` that runs `$body` compiled for AVX2 where [`avx2`] says so,
/// and for the baseline otherwise. The body is written once.
macro_rules! dispatch {
    ($(#[$m:meta])* $vis:vis fn $name:ident($($a:ident: $t:ty),* $(,)?) $(-> $r:ty)? $body:block) => {
        $(#[$m])*
        $vis fn $name($($a: $t),*) $(-> $r)? {
            #[inline(always)]
            fn body($($a: $t),*) $(-> $r)? $body
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            fn wide($($a: $t),*) $(-> $r)? {
                body($($a),*)
            }
            #[cfg(target_arch = "x86_64")]
            if $crate::sim::simd::avx2() {
                // SAFETY: avx2() is true only where the processor has AVX2.
                return unsafe { wide($($a),*) };
            }
            body($($a),*)
        }
    };
}
pub(crate) use dispatch;
