//! The Windows `abtf.exe` against the Linux `abtf`: the command line's default build (abtf-cli, no
//! flags) is pure Rust and builds for Windows, and under Wine they give the same outputs — byte for byte —
//! as the Linux binary on the same inputs: assemble, inspect, validate, render and convert.

use crate::run::{cargo, status};
use crate::unity::plugins::{ensure_windows_target, Profile, WINDOWS_TARGET};
use crate::unity::{target_dir, wine};
use std::path::Path;
use std::process::Command;

/// One CLI run: its arguments (paths relative to the run folder, so both platforms print the same
/// text) and the output files it writes there.
struct Step {
    args: &'static [&'static str],
    outputs: &'static [&'static str],
}

const STEPS: &[Step] = &[
    Step {
        args: &[
            "assemble",
            "--manifest",
            "frames/frames.csv",
            "--out",
            "m.abtf",
            "--texel",
            "rgba16f",
            "--mips",
            "--compress",
            "lz4",
            "--name",
            "wine",
            "--capture-date",
            "2026-12-16",
        ],
        outputs: &["m.abtf"],
    },
    Step {
        args: &["inspect", "m.abtf"],
        outputs: &[],
    },
    Step {
        args: &["inspect", "m.abtf", "--json"],
        outputs: &[],
    },
    Step {
        args: &["validate", "m.abtf"],
        outputs: &[],
    },
    Step {
        args: &[
            "render", "m.abtf", "--light", "40,30", "--view", "20,200", "--shape", "sphere",
            "--size", "96", "--out", "r.png",
        ],
        outputs: &["r.png"],
    },
    Step {
        args: &[
            "convert",
            "m.abtf",
            "p.abtf",
            "--representation",
            "pca8-f16",
        ],
        outputs: &["p.abtf"],
    },
    Step {
        args: &[
            "convert",
            "m.abtf",
            "s.abtf",
            "--representation",
            "rgba8-srgb",
            "--compress",
            "zstd",
        ],
        outputs: &["s.abtf"],
    },
    Step {
        args: &["inspect", "p.abtf"],
        outputs: &[],
    },
];

/// `profile`: which build of abtf.exe runs under Wine (the test command's: dev, sharing the Windows
/// plugin's dependencies; outputs do not depend on it).
pub fn run(root: &Path, profile: Profile) -> Result<(), String> {
    ensure_windows_target()?;
    status(
        cargo()
            .current_dir(root)
            .args([
                "build",
                "--target",
                WINDOWS_TARGET,
                "--bin",
                "abtf",
                "-p",
                "abtf-cli",
            ])
            .args(profile.flag()),
    )?;
    // The Linux side is the binary the workspace tests already built: `cargo build -p abtf-cli`
    // would resolve features for that package alone and compile a second copy of 52 crates, OpenCV's
    // bindings among them (measured with `cargo build --unit-graph`); the workspace's test build is a
    // no-op after the test command's own, and makes target/debug/abtf otherwise.
    status(
        cargo()
            .current_dir(root)
            .args(["test", "--workspace", "--no-run"])
            .args(crate::run::WORKSPACE_FEATURES),
    )?;
    let target = target_dir(root);
    let exe = target
        .join(WINDOWS_TARGET)
        .join(profile.dir())
        .join("abtf.exe");
    let linux = target.join("debug/abtf");
    let base = target.join("cli-wine");
    let _ = std::fs::remove_dir_all(&base);
    let (lin_dir, win_dir) = (base.join("linux"), base.join("windows"));
    for d in [&lin_dir, &win_dir] {
        std::fs::create_dir_all(d).map_err(|e| format!("cannot create {}: {e}", d.display()))?;
    }
    // The same input frames for both (made once, by the Linux binary).
    let frames = base.join("frames");
    status(Command::new(&linux).args([
        "synthesize",
        "--out",
        &frames.to_string_lossy(),
        "--size",
        "48",
        "--thetas",
        "4",
        "--phis",
        "6",
    ]))?;
    for d in [&lin_dir, &win_dir] {
        copy_dir(&frames, &d.join("frames"))?;
    }
    wine::build_shim(root, &win_dir)?;
    let win_exe = win_dir.join("abtf.exe");
    std::fs::copy(&exe, &win_exe).map_err(|e| format!("cannot copy {}: {e}", exe.display()))?;

    let mut compared = 0;
    for step in STEPS {
        let shown = step.args.join(" ");
        let mut l = Command::new(&linux);
        l.args(step.args).current_dir(&lin_dir);
        let mut w = wine::command(root, &win_exe, &win_dir);
        w.args(step.args);
        let lo = run_captured(&mut l, &format!("abtf {shown}"))?;
        let wo = run_captured(&mut w, &format!("abtf.exe {shown} (Wine)"))?;
        // Windows consoles end lines with \n here too (we print with println!); compare as text.
        if lo != wo {
            return Err(format!(
                "abtf {shown}: the output differs on Windows\n--- Linux\n{lo}\n--- Windows (Wine)\n{wo}"
            ));
        }
        for out in step.outputs {
            let (a, b) = (read(&lin_dir.join(out))?, read(&win_dir.join(out))?);
            if a != b {
                return Err(format!(
                    "abtf {shown}: {out} differs ({} bytes on Linux, {} on Windows)",
                    a.len(),
                    b.len()
                ));
            }
            compared += 1;
        }
    }
    eprintln!(
        "xtask: abtf.exe under Wine: {} commands, stdout and {compared} output files equal the Linux binary's",
        STEPS.len()
    );
    Ok(())
}

fn run_captured(cmd: &mut Command, what: &str) -> Result<String, String> {
    eprintln!("xtask: $ {what}");
    let out = cmd
        .output()
        .map_err(|e| format!("cannot start {what}: {e}"))?;
    let stdout = String::from_utf8_lossy(&out.stdout).replace("\r\n", "\n");
    if !out.status.success() {
        return Err(format!(
            "{what} failed ({}):\n{stdout}{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(stdout)
}

fn read(p: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(p).map_err(|e| format!("cannot read {}: {e}", p.display()))
}

/// Copies a folder tree (`synthesize` writes `frames.csv` beside a `frames/` folder of PNGs).
fn copy_dir(from: &Path, to: &Path) -> Result<(), String> {
    std::fs::create_dir_all(to).map_err(|e| format!("cannot create {}: {e}", to.display()))?;
    for e in std::fs::read_dir(from).map_err(|e| format!("cannot list {}: {e}", from.display()))? {
        let e = e.map_err(|e| e.to_string())?;
        let (p, dest) = (e.path(), to.join(e.file_name()));
        if e.file_type().map_err(|e| e.to_string())?.is_dir() {
            copy_dir(&p, &dest)?;
        } else {
            std::fs::copy(&p, &dest).map_err(|e| format!("cannot copy {}: {e}", p.display()))?;
        }
    }
    Ok(())
}
