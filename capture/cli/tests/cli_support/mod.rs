//! Running the `abtf` binary from the CLI tests.

#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// `abtf --quiet ARGS`.
pub fn abtf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_abtf"))
        .arg("--quiet")
        .args(args)
        .output()
        .expect("the abtf binary runs")
}

/// `abtf --quiet ARGS`, which must succeed.
pub fn ok(args: &[&str]) -> Output {
    let out = abtf(args);
    assert!(
        out.status.success(),
        "abtf {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs a command that must fail with exit code 1; returns stderr.
pub fn fails(args: &[&str]) -> String {
    let out = abtf(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "abtf {args:?}: {err}");
    assert!(err.starts_with("error: "), "{err}");
    err
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `abtf --quiet ARGS`, which must succeed and print JSON (a `--json` command).
pub fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_slice(&ok(args).stdout).expect("--json prints JSON")
}

/// Writes `layers` (the grid's measured nodes) to `path` as RGBA16F with a full mip chain.
pub fn write_rgba16f_mips(path: &Path, grid: abtf::AngleGrid, layers: &[abtf::LinearImage]) {
    let opts = abtf::WriteOptions {
        texel_format: abtf::TexelFormat::Rgba16Float,
        mips: true,
        ..abtf::WriteOptions::default()
    };
    abtf::write_material(path, grid, layers, opts).unwrap();
}
