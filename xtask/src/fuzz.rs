//! `cargo xtask fuzz`: a short run of each fuzz target — the file format (native/fuzz) and the rig
//! line parser with the client's reply handling (capture/fuzz); each is a workspace of its own.
//!
//! The machine has a stable toolchain only; cargo-fuzz passes `-Zsanitizer=address` and friends, which
//! stable rustc accepts when `RUSTC_BOOTSTRAP=1` is set (the sanitizer runtimes ship with stable's
//! rust-std on x86_64 Linux). Nothing else in the project is built that way: each fuzz crate has its own
//! target folder (native/fuzz/target, capture/fuzz/target).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

/// One fuzz target: its crate folder, its name, and the folders of inputs it starts from (seeds and
/// the regression corpus its replay test runs), relative to the crate folder.
struct Target {
    dir: &'static str,
    name: &'static str,
    inputs: &'static [&'static str],
    regressions: &'static str,
}

/// The file format: native/fuzz/fuzz_targets/open_read_evaluate.rs.
const FILE_FORMAT: Target = Target {
    dir: "native/fuzz",
    name: "open_read_evaluate",
    inputs: &["seeds", "../tests/corpus"],
    regressions: "native/tests/corpus",
};
/// The rig link: capture/fuzz/fuzz_targets/rig_reply.rs.
const RIG_LINK: Target = Target {
    dir: "capture/fuzz",
    name: "rig_reply",
    inputs: &["seeds/rig_reply", "../tests/corpus_rig"],
    regressions: "capture/tests/corpus_rig",
};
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

/// Runs every fuzz target for `seconds` seconds each from the workspace `root`, installing cargo-fuzz
/// first if needed. New inputs go to <crate>/corpus/<target> (git-ignored); the seeds and regression
/// corpora are read only. A crash, hang or OOM is an error that names the artifact to minimise and
/// copy into the target's regression corpus.
pub fn run(root: &Path, seconds: u32) -> Result<(), String> {
    run_with(root, seconds, Build::Release)
}

/// How the fuzz targets are built.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Build {
    /// Optimised (cargo-fuzz's default: one codegen unit, debug assertions): the most executions per
    /// second, for `cargo xtask fuzz`'s real runs.
    Release,
    /// Unoptimised (`cargo fuzz run --dev`): a fraction of the build time, for the test command's short
    /// run, which checks that the targets build and survive their seeds, corpora and a few seconds of
    /// mutation.
    Dev,
}

/// [`run`], built as `build` says.
pub fn run_with(root: &Path, seconds: u32, build: Build) -> Result<(), String> {
    ensure_cargo_fuzz()?;
    for target in [FILE_FORMAT, RIG_LINK] {
        run_target(root, &target, seconds, build)?;
    }
    Ok(())
}

fn run_target(root: &Path, target: &Target, seconds: u32, build: Build) -> Result<(), String> {
    let name = target.name;
    let fuzz_dir = root.join(target.dir);
    let corpus = fuzz_dir.join("corpus").join(name);
    std::fs::create_dir_all(&corpus)
        .map_err(|e| format!("cannot create {}: {e}", corpus.display()))?;
    let artifacts = fuzz_dir.join("artifacts").join(name);
    let started = SystemTime::now();
    // Both fuzz crates build into one folder, so what they share (libfuzzer-sys, instrumented) is
    // compiled once. The rig target builds only the protocol crate (abtf-rig) and its few dependencies.
    let target_dir = crate::unity::target_dir(root).join("fuzz");
    let mut args = vec![
        "fuzz".to_string(),
        "run".into(),
        if build == Build::Dev {
            "--dev"
        } else {
            "--release"
        }
        .into(),
        "--target-dir".into(),
        target_dir.to_string_lossy().into_owned(),
        name.into(),
        format!("corpus/{name}"),
    ];
    args.extend(target.inputs.iter().map(|s| s.to_string()));
    args.extend([
        "--".into(),
        format!("-max_total_time={seconds}"),
        format!("-rss_limit_mb={RSS_LIMIT_MB}"),
        format!("-timeout={INPUT_TIMEOUT_S}"),
    ]);
    println!(
        "xtask fuzz: (cd {} && RUSTC_BOOTSTRAP=1 cargo {})",
        target.dir,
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
        println!("xtask fuzz: {name} ran {seconds} s without a finding");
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
    let (dir, regressions) = (target.dir, target.regressions);
    Err(format!(
        "the fuzz target {name} failed ({status}):\n{list}\n\
         reproduce:  (cd {dir} && RUSTC_BOOTSTRAP=1 cargo fuzz run {name} <artifact>)\n\
         minimise:   (cd {dir} && RUSTC_BOOTSTRAP=1 cargo fuzz tmin {name} <artifact>)\n\
         then copy the minimised file into {regressions}/ so the replay test keeps it fixed"
    ))
}
