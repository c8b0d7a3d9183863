//! Running the `abtf` binary from the CLI tests.

#![allow(dead_code)]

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
