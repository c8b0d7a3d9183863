//! `cargo xtask demo`: the main job on its embedded default — a synthetic material, assembled into an
//! .abtf file, checked, rendered and laid out as a contact sheet, all through the `abtf` CLI a user runs.

use crate::run::{cargo, status};
use std::path::Path;
use std::process::Command;

pub fn run(root: &Path) -> Result<(), String> {
    crate::system::ensure_packages(crate::system::TEST_PACKAGES)?;
    status(
        cargo()
            .current_dir(root)
            .args(["build", "--release", "-p", "abtf-capture"]),
    )?;
    let abtf = root.join("target/release/abtf");
    let out = root.join("target/demo");
    if out.exists() {
        std::fs::remove_dir_all(&out)
            .map_err(|e| format!("cannot clear {}: {e}", out.display()))?;
    }
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let material = out.join("synthetic.abtf");
    let m = material.to_str().ok_or("non-UTF-8 path")?;
    let o = |name: &str| out.join(name).to_string_lossy().into_owned();
    let runs: Vec<Vec<String>> = vec![
        vec!["synthesize".into(), "--out".into(), o("capture")],
        vec![
            "assemble".into(),
            "--manifest".into(),
            o("capture/frames.csv"),
            "--out".into(),
            m.into(),
            "--mips".into(),
            "--compress".into(),
            "lz4".into(),
            "--size-mm".into(),
            "80,80".into(),
            "--name".into(),
            "synthetic sample".into(),
        ],
        vec!["inspect".into(), m.into()],
        vec!["validate".into(), m.into()],
        vec![
            "render".into(),
            m.into(),
            "--light".into(),
            "45,30".into(),
            "--out".into(),
            o("plane.png"),
        ],
        vec![
            "render".into(),
            m.into(),
            "--light".into(),
            "40,135".into(),
            "--shape".into(),
            "sphere".into(),
            "--out".into(),
            o("sphere.png"),
        ],
        vec![
            "contact-sheet".into(),
            m.into(),
            "--out".into(),
            o("contact-sheet.png"),
        ],
    ];
    for args in runs {
        status(Command::new(&abtf).args(&args))?;
    }
    eprintln!(
        "\nxtask demo: material {}\n            previews {}, {}\n            contact sheet {}",
        material.display(),
        o("plane.png"),
        o("sphere.png"),
        o("contact-sheet.png")
    );
    Ok(())
}
