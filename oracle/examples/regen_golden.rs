//! Regenerates the golden files in `oracle/golden/` from the fixed-point steppers.
//!
//! `cargo run -p oracle --release --example regen_golden`
//! (equivalent to `ORACLE_REGEN=1 cargo test -p oracle --release --test golden`).

fn main() {
    let dir = oracle::golden::dir();
    oracle::golden::write_all(&dir).expect("write golden files");
    println!("wrote golden files to {}", dir.display());
}
