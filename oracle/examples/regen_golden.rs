//! Regenerates the golden files in `oracle/golden/` from the fixed-point steppers.
//!
//! `cargo run -p oracle --release --example regen_golden`
//! (equivalent to `ORACLE_REGEN=1 cargo test -p oracle --release --test golden`).

fn main() {
    // Where cargo runs it from (set at run time), not where it was compiled.
    let dir = std::env::var_os("CARGO_MANIFEST_DIR")
        .map_or_else(|| std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")), std::path::PathBuf::from)
        .join("golden");
    oracle::golden::write_all(&dir).expect("write golden files");
    println!("wrote golden files to {}", dir.display());
}
