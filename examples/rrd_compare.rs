//! Compare two .rrd recordings as the golden test does (`record::rrd::compare`: every chunk
//! of one matches a distinct chunk of the other, the blueprint aside), without the rerun
//! CLI: for checking that a change to the recorder leaves what it writes unchanged.
//!
//! cargo run --release --example rrd_compare -- A.rrd B.rrd

use grain_ratchet::record::rrd;
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [a, b] = args.as_slice() else {
        eprintln!("usage: rrd_compare A.rrd B.rrd");
        std::process::exit(2);
    };
    let read = |p: &str| {
        rrd::read(Path::new(p)).unwrap_or_else(|e| {
            eprintln!("{p}: {e}");
            std::process::exit(2)
        })
    };
    let (ca, cb) = (read(a), read(b));
    match rrd::compare(&ca, &cb) {
        Ok(()) => println!("same: {} chunks", ca.chunks.len()),
        Err(e) => {
            eprintln!("differ: {e}");
            std::process::exit(1);
        }
    }
}
