//! Golden reference trajectories of the fixed-point steppers ([`crate::fixed`]).
//!
//! Each case is run with both steppers and written as text: a `#` header carrying the
//! case, its parameters, `dt`, the step count, the stride and the regenerate command,
//! then one line per stride: the step number and the Q64 words of `x y vx vy` as 32
//! hexadecimal digits (two's complement of the `i128`; value = word · 2^-64).
//! The files in `oracle/golden/` are produced by this code and compared byte for byte
//! by `tests/golden.rs`; regenerate them with
//!
//! ```text
//! cd /work/main && ORACLE_REGEN=1 CARGO_TARGET_DIR=$HOME/.cache/grain-ratchet/oracle-target \
//!     cargo test -p oracle --release --test golden
//! ```
//!
//! (or `cargo run -p oracle --release --example regen_golden`).

use std::fmt::Write;

use crate::fixed::{ExactMonomer, FxState, VvMonomer};
use crate::params::{Contact, DragFrame, Env, Plate};

/// The command that regenerates the golden files.
pub const REGEN_COMMAND: &str = "ORACLE_REGEN=1 CARGO_TARGET_DIR=$HOME/.cache/grain-ratchet/oracle-target cargo test -p oracle --release --test golden";

/// Which fixed-point stepper.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stepper {
    /// [`VvMonomer`]: velocity Verlet with predictor (the simulator's scheme).
    Vv,
    /// [`ExactMonomer`]: exact per-step propagators.
    Exact,
}

impl Stepper {
    pub fn tag(self) -> &'static str {
        match self {
            Stepper::Vv => "vv",
            Stepper::Exact => "exact",
        }
    }
}

/// One golden case.
#[derive(Clone, Copy, Debug)]
pub struct Case {
    pub name: &'static str,
    pub what: &'static str,
    pub contact: Contact,
    pub env: Env,
    pub plate: Plate,
    pub dt: f64,
    pub steps: u64,
    pub stride: u64,
    pub pos: [f64; 2],
    pub vel: [f64; 2],
}

/// The golden cases.
pub fn cases() -> Vec<Case> {
    let c = Contact::default();
    let env = Env::default();
    vec![
        Case {
            name: "free_flight",
            what: "1a: free flight under gravity and lab drag, base at rest far below",
            contact: c,
            env,
            plate: Plate::at_rest(),
            dt: 1e-3,
            steps: 20_000,
            stride: 100,
            pos: [0.0, 5.0],
            vel: [0.3, 0.4],
        },
        Case {
            name: "wall_bounce",
            what: "1b/1c with A = 0: drop from rest at y = 1 onto the base at rest, one bounce and the flight after it",
            contact: c,
            env,
            plate: Plate::at_rest(),
            dt: 1e-3,
            steps: 10_000,
            stride: 50,
            pos: [0.0, 1.0],
            vel: [0.1, 0.0],
        },
        Case {
            name: "plate_bounce",
            what: "1c with A > 0: drop from rest at y = 1 onto the base moving as 0.05 sin(2.813 t)",
            contact: c,
            env,
            plate: Plate { amplitude: 0.05, ..Plate::default() },
            dt: 1e-3,
            steps: 10_000,
            stride: 50,
            pos: [0.0, 1.0],
            vel: [0.1, 0.0],
        },
        Case {
            name: "vibrating_multi",
            what: "1d: multi-bounce run on the base at the paper's A = 0.75, omega = 2.813, lab drag",
            contact: c,
            env,
            plate: Plate::default(),
            dt: 1e-3,
            steps: 60_000,
            stride: 200,
            pos: [0.0, 2.0],
            vel: [0.05, 0.0],
        },
        Case {
            name: "vibrating_multi_basedrag",
            what: "1d: multi-bounce run at A = 0.75 with the drag acting on v - v_base",
            contact: c,
            env: Env { drag_frame: DragFrame::Base, ..env },
            plate: Plate::default(),
            dt: 1e-3,
            steps: 60_000,
            stride: 200,
            pos: [0.0, 2.0],
            vel: [0.05, 0.0],
        },
        Case {
            name: "small_amplitude_multi",
            what: "1d: many bounces at A = 0.006 (Gamma = 0.95, inside the stable period-1 window)",
            contact: c,
            env,
            plate: Plate { amplitude: 0.006, ..Plate::default() },
            dt: 1e-3,
            steps: 60_000,
            stride: 200,
            pos: [0.0, 0.6],
            vel: [0.0, 0.0],
        },
    ]
}

/// Runs `case` with `stepper`, returning the states at every stride (step 0 included).
pub fn run(case: &Case, stepper: Stepper) -> Vec<FxState> {
    let mut out = Vec::with_capacity((case.steps / case.stride + 1) as usize);
    match stepper {
        Stepper::Vv => {
            let mut m = VvMonomer::new(&case.contact, &case.env, &case.plate, case.dt, case.pos, case.vel).expect("valid golden case");
            out.push(m.state());
            for n in 1..=case.steps {
                m.step();
                if n % case.stride == 0 {
                    out.push(m.state());
                }
            }
        }
        Stepper::Exact => {
            let mut m = ExactMonomer::new(&case.contact, &case.env, &case.plate, case.dt, case.pos, case.vel).expect("valid golden case");
            out.push(m.state());
            for n in 1..=case.steps {
                m.step();
                if n % case.stride == 0 {
                    out.push(m.state());
                }
            }
        }
    }
    out
}

/// File name of a golden file, e.g. `wall_bounce.vv.txt`.
pub fn file_name(case: &Case, stepper: Stepper) -> String {
    format!("{}.{}.txt", case.name, stepper.tag())
}

/// The full text of a golden file.
pub fn render(case: &Case, stepper: Stepper) -> String {
    let mut s = String::new();
    let (c, e, p) = (&case.contact, &case.env, &case.plate);
    let _ = writeln!(s, "# oracle golden file: case {} ({})", case.name, case.what);
    let _ = writeln!(
        s,
        "# stepper: {} ({})",
        stepper.tag(),
        match stepper {
            Stepper::Vv => "velocity Verlet with velocity predictor, oracle::fixed::VvMonomer",
            Stepper::Exact => "exact per-step propagators, oracle::fixed::ExactMonomer",
        }
    );
    let _ = writeln!(s, "# contact: k={:?} gamma={:?} gamma_s={:?} range={:?} m={:?}", c.k, c.gamma, c.gamma_s, c.range, c.m);
    let _ = writeln!(s, "# env: g={:?} drag={:?} drag_frame={:?}", e.g, e.drag, e.drag_frame);
    let _ = writeln!(s, "# plate: y_b = A sin(omega t + phase), A={:?} omega={:?} phase={:?}", p.amplitude, p.omega, p.phase);
    let _ = writeln!(s, "# initial (t=0): x={:?} y={:?} vx={:?} vy={:?}", case.pos[0], case.pos[1], case.vel[0], case.vel[1]);
    let _ = writeln!(s, "# dt={:?} steps={} stride={}", case.dt, case.steps, case.stride);
    let _ = writeln!(s, "# words: Q64 fixed point, i128 two's complement as 32 hex digits, value = word * 2^-64");
    let _ = writeln!(s, "# regenerate: {}", REGEN_COMMAND);
    let _ = writeln!(s, "# columns: step x y vx vy");
    for st in run(case, stepper) {
        let _ = writeln!(s, "{} {} {} {} {}", st.step, st.x.hex(), st.y.hex(), st.vx.hex(), st.vy.hex());
    }
    s
}

/// Parses the data lines of a golden file into `(step, [x, y, vx, vy] words)`.
pub fn parse(text: &str) -> Vec<(u64, [i128; 4])> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let mut it = l.split_whitespace();
            let step = it.next().and_then(|w| w.parse().ok()).expect("step");
            let mut w = [0i128; 4];
            for v in w.iter_mut() {
                *v = u128::from_str_radix(it.next().expect("word"), 16).expect("hex") as i128;
            }
            (step, w)
        })
        .collect()
}

/// Writes all golden files into `dir`.
/// The golden files' directory, oracle/golden, in the checkout cargo runs from
/// (CARGO_MANIFEST_DIR at run time), not the one this was compiled in: a target directory
/// shared between checkouts can hold a binary built in another one.
pub fn dir() -> std::path::PathBuf {
    std::env::var_os("CARGO_MANIFEST_DIR")
        .map_or_else(|| std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")), std::path::PathBuf::from)
        .join("golden")
}

pub fn write_all(dir: &std::path::Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    for case in cases() {
        for st in [Stepper::Vv, Stepper::Exact] {
            std::fs::write(dir.join(file_name(&case, st)), render(&case, st))?;
        }
    }
    Ok(())
}
