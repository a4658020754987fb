//! `ratchet golden`: check the golden drift signs, or `--write FILE` to regenerate them.

use crate::analysis::golden::{self, GoldenFile};
use crate::error::{Error, Result};
use crate::report::write_atomic;
use crate::units;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct GoldenArgs {
    /// The golden file.
    #[arg(long, default_value = "tests/golden/drift_signs.toml")]
    pub file: PathBuf,
    /// Regenerate the file from fresh runs instead of checking it.
    #[arg(long)]
    pub write: bool,
}

pub const REGENERATE: &str = "cargo run --release -- golden --write --file tests/golden/drift_signs.toml";

pub fn execute(a: GoldenArgs) -> Result<()> {
    if a.write {
        let cases = golden::regenerate(&|m| eprintln!("{m}"))?;
        let file = GoldenFile { command: REGENERATE.into(), case: cases };
        let text = format!(
            "# Golden drift signs of the default model (issue 5), made by running the simulator:\n#   {REGENERATE}\n# A nonzero sign holds with |<v>| ≥ {} SE over 10 blocks; 0 means |<v>| ≤ 2 SE and < {} cm/s.\n# v and se (simulation units) are the combined values of the runs that made each case.\n{}",
            golden::SIGNIFICANT,
            golden::ZERO_BOUND_CM_S,
            toml::to_string(&file).map_err(|e| Error::io(&a.file, e))?
        );
        write_atomic(&a.file, &text)?;
        println!("wrote {}", a.file.display());
        return Ok(());
    }
    let text = std::fs::read_to_string(&a.file).map_err(|e| Error::io(&a.file, e))?;
    let file: GoldenFile = toml::from_str(&text).map_err(|e| Error::Parse { source: a.file.display().to_string(), message: e.message().to_string() })?;
    let res = golden::run_all(&file.case)?;
    let mut bad = 0;
    for (c, (v, se)) in file.case.iter().zip(res) {
        let got = golden::class(v, se);
        let ok = got == Some(c.sign);
        bad += !ok as usize;
        println!(
            "{} {:<18} A={:<4} reversed={:<5} golden {:+} now {:+.3} ± {:.3} cm/s → {:?}",
            if ok { "ok " } else { "BAD" },
            c.preset,
            c.amplitude,
            c.reversed,
            c.sign,
            units::to_cm_s(v),
            units::to_cm_s(se),
            got
        );
    }
    if bad > 0 {
        return Err(Error::input("golden drift signs", format!("{bad} cases"), "all cases of the golden file"));
    }
    Ok(())
}
