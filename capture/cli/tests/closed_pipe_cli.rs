//! Every command that prints to stdout, run with stdout a pipe nobody reads any more (`| head -c1`):
//! none panics (no "panicked", no status 101); each ends quietly with status 0.
//!
//! Three ways the pipe closes: before the command writes anything (the read end closed before the
//! command starts, so its first write fails for certain — the output of these commands fits in a pipe's
//! buffer, so a reader that goes away later may never be noticed); after reading one byte (`head -c1`
//! itself); and with stderr on the same closed pipe (`2>&1 | head -c1`), without `--quiet`, so the
//! commands' notes on stderr fail too.
//!
//! One test function: the pipes are made with `pipe(2)`, whose ends a child spawned by a concurrent
//! test could inherit.

#![cfg(unix)]

mod cli_support;

use cli_support::{ok, s};
use std::io::Read;
use std::os::fd::OwnedFd;
use std::path::Path;
use std::process::{Command, ExitStatus, Stdio};

const ABTF: &str = env!("CARGO_BIN_EXE_abtf");

/// A pipe whose read end is already closed: writing to the returned end fails with EPIPE.
fn closed_pipe() -> OwnedFd {
    let (read, write) = nix::unistd::pipe().expect("a pipe");
    drop(read);
    write
}

/// Checks a run that had its stdout closed under it.
fn quiet_exit(args: &[String], how: &str, status: ExitStatus, stderr: &[u8]) {
    let err = String::from_utf8_lossy(stderr);
    assert!(
        !err.contains("panicked"),
        "abtf {args:?} ({how}) panicked: {err}"
    );
    assert_ne!(status.code(), Some(101), "abtf {args:?} ({how}): {err}");
    assert!(status.success(), "abtf {args:?} ({how}): {status}: {err}");
}

/// Runs `abtf ARGS` with stdout closed before it starts; stderr captured.
fn closed_before(args: &[String]) {
    let out = Command::new(ABTF)
        .args(args)
        .stdin(Stdio::null())
        .stdout(closed_pipe())
        .stderr(Stdio::piped())
        .output()
        .expect("abtf runs");
    quiet_exit(args, "stdout closed before it ran", out.status, &out.stderr);
    assert!(
        out.stderr.is_empty(),
        "abtf {args:?}: a closed stdout is not reported: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Runs `abtf ARGS | head -c1`: reads one byte of stdout, closes it, waits.
fn head_c1(args: &[String]) {
    let mut child = Command::new(ABTF)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("abtf runs");
    let mut stdout = child.stdout.take().unwrap();
    let mut byte = [0u8; 1];
    let n = stdout.read(&mut byte).unwrap();
    assert_eq!(n, 1, "abtf {args:?} printed nothing");
    drop(stdout);
    let mut stderr = Vec::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_end(&mut stderr)
        .unwrap();
    let status = child.wait().unwrap();
    quiet_exit(args, "| head -c1", status, &stderr);
}

/// Runs `abtf ARGS 2>&1 | head -c0`: stdout and stderr on one pipe closed before it starts.
fn both_closed(args: &[String]) {
    let write = closed_pipe();
    let status = Command::new(ABTF)
        .args(args)
        .stdin(Stdio::null())
        .stdout(write.try_clone().unwrap())
        .stderr(write)
        .status()
        .expect("abtf runs");
    quiet_exit(args, "2>&1, closed before it ran", status, b"");
}

fn args(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

/// A small assembled material in `dir`.
fn material(dir: &Path) -> std::path::PathBuf {
    let syn = dir.join("syn");
    ok(&[
        "synthesize",
        "--out",
        s(&syn),
        "--size",
        "32",
        "--thetas",
        "3",
        "--phis",
        "4",
    ]);
    let m = dir.join("m.abtf");
    ok(&[
        "assemble",
        "--manifest",
        s(&syn.join("frames.csv")),
        "--out",
        s(&m),
    ]);
    m
}

#[test]
fn no_printing_command_panics_when_its_reader_goes_away() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let m = material(d);
    let m = s(&m);
    let scene = "key:theta=30,phi=45,cone=5";
    let tile = d.join("tile.abtf");

    // Every command that prints to stdout (each run with and without --quiet).
    #[cfg_attr(not(feature = "registration"), allow(unused_mut))]
    let mut printing: Vec<Vec<String>> = vec![
        args(&["--help"]),
        args(&["--version"]),
        args(&["inspect", m]),
        args(&["inspect", m, "--json"]),
        args(&["validate", m]),
        args(&["plan", m, "--scene", scene]),
        args(&["plan", m, "--scene", scene, "--json"]),
        args(&["diff", m, m]),
        args(&["diff", m, m, "--json"]),
        // Writes the tile (each run replaces it), then prints its report.
        args(&["tile", m, "--out", s(&tile), "--band", "2", "--json"]),
        // Writes the fit's folder (each run replaces its files), then prints its report.
        args(&["fit", m, "--out", s(&d.join("fit")), "--model", "lambert"]),
        args(&[
            "fit",
            m,
            "--out",
            s(&d.join("fit")),
            "--model",
            "lambert",
            "--json",
        ]),
    ];
    #[cfg(feature = "registration")]
    {
        let target = d.join("target");
        ok(&[
            "simulate",
            "--session",
            s(&target),
            "--calibration-target",
            "--rotations",
            "4",
            "--leds",
            "2",
            "--size",
            "128",
        ]);
        let cal = d.join("cal.json");
        printing.push(args(&["calibrate", s(&target), "--out", s(&cal), "--json"]));
    }

    for a in &printing {
        let quiet: Vec<String> = std::iter::once("--quiet".to_string())
            .chain(a.iter().cloned())
            .collect();
        closed_before(&quiet);
        head_c1(&quiet);
        both_closed(a);
    }

    // Any other failure to write stdout is an error, not a quiet success (Linux's /dev/full: ENOSPC).
    if let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") {
        let out = Command::new(ABTF)
            .args(["--quiet", "inspect", m, "--json"])
            .stdout(full)
            .output()
            .expect("abtf runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.starts_with("error: cannot write to stdout"), "{err}");
    }

    // Commands that only write notes on stderr, with stderr closed: no panic either.
    let syn2 = d.join("syn2");
    both_closed(&args(&[
        "synthesize",
        "--out",
        s(&syn2),
        "--size",
        "16",
        "--thetas",
        "2",
        "--phis",
        "2",
    ]));
    both_closed(&args(&[
        "assemble",
        "--manifest",
        s(&syn2.join("frames.csv")),
        "--out",
        s(&d.join("m2.abtf")),
    ]));
    assert!(d.join("m2.abtf").exists(), "the work was done all the same");
}
