//! `cargo xtask demo`: the main job on its embedded default — the simulated rig end to end: `abtf simulate`
//! drives the real scan code over the rig emulator's pseudo-terminal with the simulated camera (centre
//! offset, backlash, noise, dark offset), `abtf process` registers the rotations back to 0° and writes the
//! material, `abtf diff` compares it with the simulator's ground truth, and the material is checked,
//! rendered and laid out as a contact sheet — all through the `abtf` CLI a user runs.

use crate::run::{cargo, status};
use std::path::Path;
use std::process::Command;

pub fn run(root: &Path) -> Result<(), String> {
    crate::system::ensure_packages(crate::system::TEST_PACKAGES)?;
    status(cargo().current_dir(root).args([
        "build",
        "--release",
        "-p",
        "abtf-cli",
        "--features",
        "registration",
    ]))?;
    let abtf = root.join("target/release/abtf");
    let out = root.join("target/demo");
    if out.exists() {
        std::fs::remove_dir_all(&out)
            .map_err(|e| format!("cannot clear {}: {e}", out.display()))?;
    }
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let material = out.join("material.abtf");
    let m = material.to_str().ok_or("non-UTF-8 path")?;
    let o = |name: &str| out.join(name).to_string_lossy().into_owned();
    let v = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<String>>();
    let session = o("session");
    let runs: Vec<Vec<String>> = vec![
        v(&[
            "simulate",
            "--session",
            &session,
            "--rotations",
            "12",
            "--size",
            "384",
            "--effects",
            "noise,dark,backlash",
            "--centre-offset",
            "9,-6",
        ]),
        v(&[
            "process",
            &session,
            "--out",
            m,
            "--mips",
            "--compress",
            "lz4",
            "--save-calibration",
            &o("calibration.json"),
        ]),
        v(&[
            "diff",
            m,
            &o("session/truth.abtf"),
            "--heatmap",
            &o("error-heatmap.png"),
        ]),
        v(&["inspect", m]),
        v(&["validate", m]),
        v(&["render", m, "--light", "45,30", "--out", &o("plane.png")]),
        v(&[
            "render",
            m,
            "--light",
            "40,135",
            "--shape",
            "sphere",
            "--out",
            &o("sphere.png"),
        ]),
        v(&["contact-sheet", m, "--out", &o("contact-sheet.png")]),
    ];
    for args in runs {
        status(Command::new(&abtf).args(&args))?;
    }
    eprintln!(
        "\nxtask demo: session {session} (simulated rig)\n            material {}\n            previews {}, {}\n            contact sheet {}\n            error against the truth {}",
        material.display(),
        o("plane.png"),
        o("sphere.png"),
        o("contact-sheet.png"),
        o("error-heatmap.png")
    );
    Ok(())
}
