//! How fast this machine is running right now: a chain of dependent integer adds (one per
//! cycle on any current x86-64 core), timed in samples of 2·10⁹ iterations, so that a timing
//! taken on a machine whose speed drifts (docs/PERFORMANCE.md, thirteenth session: a virtual
//! machine whose host gives it 1.2 to 2.7 G iterations/s in spells of seconds) can be put next
//! to the speed it ran at.
//!
//! ```text
//! cargo run --release --example clock_probe -- [samples]
//! ```
//! (default 10 samples; one line each, G iterations/s.)

use std::time::Instant;

fn main() {
    let samples: usize = std::env::args().nth(1).map(|s| s.parse().expect("samples: a count")).unwrap_or(10);
    let iters = 2_000_000_000u64;
    let mut rates = Vec::with_capacity(samples);
    for _ in 0..samples {
        let mut x = 0u64;
        let t = Instant::now();
        for _ in 0..iters {
            // One add per iteration, kept in a register and not folded away.
            #[cfg(target_arch = "x86_64")]
            unsafe {
                std::arch::asm!("add {0}, 1", inout(reg) x, options(nomem, nostack, pure));
            }
            #[cfg(not(target_arch = "x86_64"))]
            {
                x = std::hint::black_box(x + 1);
            }
        }
        let s = t.elapsed().as_secs_f64();
        std::hint::black_box(x);
        let r = iters as f64 / s / 1e9;
        println!("{s:.3} s: {r:.2} G iterations/s");
        rates.push(r);
    }
    rates.sort_by(f64::total_cmp);
    println!("slowest {:.2}, median {:.2}, fastest {:.2} G iterations/s", rates[0], rates[rates.len() / 2], rates[rates.len() - 1]);
}
