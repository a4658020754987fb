//! Compare two .rrd recordings as the golden test does (`record::rrd::compare`: every chunk
//! of one matches a distinct chunk of the other, the blueprint aside), without the rerun
//! CLI: for checking that a change to the recorder leaves what it writes unchanged.
//!
//! cargo run --release --example rrd_compare -- A.rrd B.rrd [--skip ENTITY_PREFIX ...]
//!
//! `--skip /plots/layers` leaves out the chunks of entities under that path in both files
//! (to check that a change touches only those).

use grain_ratchet::record::rrd;
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (files, rest) = args.split_at(args.len().min(2));
    let [a, b] = files else {
        eprintln!("usage: rrd_compare A.rrd B.rrd [--skip ENTITY_PREFIX ...]");
        std::process::exit(2);
    };
    let skip: Vec<&String> = rest.chunks(2).filter(|c| c[0] == "--skip" && c.len() == 2).map(|c| &c[1]).collect();
    if skip.len() * 2 != rest.len() {
        eprintln!("usage: rrd_compare A.rrd B.rrd [--skip ENTITY_PREFIX ...]");
        std::process::exit(2);
    }
    let read = |p: &str| {
        rrd::read(Path::new(p)).unwrap_or_else(|e| {
            eprintln!("{p}: {e}");
            std::process::exit(2)
        })
    };
    let (mut ca, mut cb) = (read(a), read(b));
    for c in [&mut ca, &mut cb] {
        c.chunks.retain(|k| !skip.iter().any(|p| k.entity_path().to_string().starts_with(p.as_str())));
    }
    match rrd::compare(&ca, &cb) {
        Ok(()) => println!("same: {} chunks", ca.chunks.len()),
        Err(e) => {
            eprintln!("differ: {e}");
            std::process::exit(1);
        }
    }
}
