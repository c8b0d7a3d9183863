//! `cargo xtask fuzz`: a short run of the file-format fuzz target (native/fuzz, its own workspace).
//!
//! The machine has a stable toolchain only; cargo-fuzz passes `-Zsanitizer=address` and friends, which
//! stable rustc accepts when `RUSTC_BOOTSTRAP=1` is set (the sanitizer runtimes ship with stable's
//! rust-std on x86_64 Linux). Nothing else in the project is built that way: the fuzz crate has its own
//! target folder, native/fuzz/target.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

/// The fuzz target (native/fuzz/fuzz_targets/open_read_evaluate.rs).
const TARGET: &str = "open_read_evaluate";
/// libFuzzer's memory cap per process, MiB; the target's `Limits` keep real use far below it.
const RSS_LIMIT_MB: u32 = 2048;
/// One input taking longer than this, seconds, is reported as a hang.
const INPUT_TIMEOUT_S: u32 = 10;

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

/// Installs cargo-fuzz when `cargo fuzz --version` does not answer.
fn ensure_cargo_fuzz() -> Result<(), String> {
    let present = Command::new(cargo())
        .args(["fuzz", "--version"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if present {
        return Ok(());
    }
    println!("xtask fuzz: installing cargo-fuzz (cargo install cargo-fuzz --locked)");
    let status = Command::new(cargo())
        .args(["install", "cargo-fuzz", "--locked"])
        .status()
        .map_err(|e| format!("cannot run cargo install cargo-fuzz: {e}"))?;
    if !status.success() {
        return Err(format!(
            "cargo install cargo-fuzz --locked failed ({status})"
        ));
    }
    Ok(())
}

/// Files libFuzzer left in the artifact folder since `since` (crash-*, oom-*, timeout-*, leak-*).
fn new_artifacts(dir: &Path, since: SystemTime) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut found: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .filter(|e| {
            e.metadata()
                .and_then(|m| m.modified())
                .map(|t| t >= since)
                .unwrap_or(false)
        })
        .map(|e| e.path())
        .collect();
    found.sort();
    found
}

/// Runs the fuzz target for `seconds` seconds from the workspace `root`, installing cargo-fuzz first if
/// needed. Seeds are native/fuzz/seeds and the regression corpus native/tests/corpus (read only); new
/// inputs go to native/fuzz/corpus/open_read_evaluate (git-ignored). A crash, hang or OOM is an error
/// that names the artifact to minimise and copy into native/tests/corpus.
pub fn run(root: &Path, seconds: u32) -> Result<(), String> {
    ensure_cargo_fuzz()?;
    let fuzz_dir = root.join("native/fuzz");
    let corpus = fuzz_dir.join("corpus").join(TARGET);
    std::fs::create_dir_all(&corpus)
        .map_err(|e| format!("cannot create {}: {e}", corpus.display()))?;
    let artifacts = fuzz_dir.join("artifacts").join(TARGET);
    let started = SystemTime::now();
    let args = [
        "fuzz".to_string(),
        "run".into(),
        TARGET.into(),
        format!("corpus/{TARGET}"),
        "seeds".into(),
        "../tests/corpus".into(),
        "--".into(),
        format!("-max_total_time={seconds}"),
        format!("-rss_limit_mb={RSS_LIMIT_MB}"),
        format!("-timeout={INPUT_TIMEOUT_S}"),
    ];
    println!(
        "xtask fuzz: (cd native/fuzz && RUSTC_BOOTSTRAP=1 cargo {})",
        args.join(" ")
    );
    let status = Command::new(cargo())
        .args(&args)
        .current_dir(&fuzz_dir)
        .env("RUSTC_BOOTSTRAP", "1")
        .status()
        .map_err(|e| format!("cannot run cargo fuzz: {e}"))?;
    let found = new_artifacts(&artifacts, started);
    if status.success() && found.is_empty() {
        println!("xtask fuzz: {TARGET} ran {seconds} s without a finding");
        return Ok(());
    }
    let list = if found.is_empty() {
        "no artifact was written (the build or cargo-fuzz itself failed: see above)".to_string()
    } else {
        found
            .iter()
            .map(|p| format!("  {}", p.display()))
            .collect::<Vec<_>>()
            .join("\n")
    };
    Err(format!(
        "the fuzz target {TARGET} failed ({status}):\n{list}\n\
         reproduce:  (cd native/fuzz && RUSTC_BOOTSTRAP=1 cargo fuzz run {TARGET} <artifact>)\n\
         minimise:   (cd native/fuzz && RUSTC_BOOTSTRAP=1 cargo fuzz tmin {TARGET} <artifact>)\n\
         then copy the minimised file into native/tests/corpus/ so the replay test keeps it fixed"
    ))
}
