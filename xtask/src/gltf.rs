//! `cargo xtask gltf`: the `.glb` files `abtf fit` writes, through the Khronos glTF Validator (npm
//! `gltf-validator`, the reference implementation of the glTF 2.0 specification's rules, run on
//! node). Every model (`lambert`, `ggx`, `ggx-aniso`) of a synthesized material, and a one-rotation
//! file, must give zero errors and zero warnings; infos and hints are printed.
//!
//! Node and npm come from the system (Debian's `nodejs` and `npm` when `npm` is missing); the
//! validator, pinned, is installed once into target/npm.

use crate::run::status;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The validator release the check pins (npm).
const VALIDATOR: &str = "gltf-validator@2.0.0-dev.3.10";

/// Runs the validator on `path`; the JSON summary it prints is parsed here.
const SCRIPT: &str = r#"
const v = require('gltf-validator');
const fs = require('fs');
const path = process.argv[2];
v.validateBytes(new Uint8Array(fs.readFileSync(path)), { maxIssues: 200, writeTimestamp: false })
  .then((r) => {
    console.log(JSON.stringify({
      errors: r.issues.numErrors, warnings: r.issues.numWarnings,
      infos: r.issues.numInfos, hints: r.issues.numHints, messages: r.issues.messages,
    }));
  })
  .catch((e) => { console.error(String(e)); process.exit(2); });
"#;

/// `npm` on the PATH, installing Debian's nodejs and npm when it is missing.
fn ensure_npm() -> Result<(), String> {
    let answers = Command::new("npm")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !answers {
        crate::system::ensure_packages(&["nodejs", "npm"])?;
    }
    Ok(())
}

/// The folder holding node_modules/gltf-validator (installed when missing).
fn validator(root: &Path) -> Result<PathBuf, String> {
    ensure_npm()?;
    let dir = crate::unity::target_dir(root).join("npm");
    if !dir
        .join("node_modules/gltf-validator/package.json")
        .is_file()
    {
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        status(Command::new("npm").current_dir(&dir).args([
            "install",
            "--no-audit",
            "--no-fund",
            "--prefix",
            &dir.to_string_lossy(),
            VALIDATOR,
        ]))?;
    }
    Ok(dir)
}

/// Validates one .glb; an error names the file and the validator's messages.
fn validate(node_dir: &Path, glb: &Path) -> Result<(), String> {
    let script = node_dir.join("validate-glb.js");
    std::fs::write(&script, SCRIPT)
        .map_err(|e| format!("cannot write {}: {e}", script.display()))?;
    let out = Command::new("node")
        .arg(&script)
        .arg(glb)
        .env("NODE_PATH", node_dir.join("node_modules"))
        .output()
        .map_err(|e| format!("cannot run node: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "the glTF validator could not read {}: {}",
            glb.display(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let report: serde_json::Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("the validator printed no JSON ({e})"))?;
    let count = |k: &str| report[k].as_u64().unwrap_or(u64::MAX);
    println!(
        "xtask gltf: {}: {} errors, {} warnings, {} infos, {} hints",
        glb.display(),
        count("errors"),
        count("warnings"),
        count("infos"),
        count("hints")
    );
    if count("errors") != 0 || count("warnings") != 0 {
        return Err(format!(
            "the Khronos glTF Validator found problems in {}:\n{}",
            glb.display(),
            serde_json::to_string_pretty(&report["messages"]).unwrap_or_default()
        ));
    }
    Ok(())
}

/// Fits a synthesized material with every model (and a one-rotation one) and validates each .glb.
/// `abtf`: the built command line (the test command's).
pub fn run(root: &Path, abtf: &Path) -> Result<(), String> {
    let node_dir = validator(root)?;
    let base = crate::unity::target_dir(root).join("gltf-check");
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).map_err(|e| format!("cannot create {}: {e}", base.display()))?;
    let s = |p: &Path| p.to_string_lossy().into_owned();
    let mut materials = Vec::new();
    for (name, thetas, phis) in [("sample", "6", "8"), ("one-rotation", "6", "1")] {
        let frames = base.join(format!("{name}-frames"));
        let m = base.join(format!("{name}.abtf"));
        status(Command::new(abtf).args([
            "--quiet",
            "synthesize",
            "--out",
            &s(&frames),
            "--size",
            "64",
            "--thetas",
            thetas,
            "--phis",
            phis,
        ]))?;
        status(Command::new(abtf).args([
            "--quiet",
            "assemble",
            "--manifest",
            &s(&frames.join("frames.csv")),
            "--out",
            &s(&m),
        ]))?;
        materials.push((name, m));
    }
    for (name, m) in &materials {
        let models: &[&str] = if *name == "sample" {
            &["lambert", "ggx", "ggx-aniso"]
        } else {
            &["ggx-aniso"]
        };
        for model in models {
            let out = base.join(format!("{name}-{model}"));
            status(Command::new(abtf).args([
                "--quiet",
                "fit",
                &s(m),
                "--out",
                &s(&out),
                "--model",
                model,
            ]))?;
            validate(&node_dir, &out.join("material.glb"))?;
        }
    }
    Ok(())
}

/// `cargo xtask gltf` on its own: builds the command line as the test command does (the workspace's
/// test build, which makes target/debug/abtf), then [`run`].
pub fn check(root: &Path) -> Result<(), String> {
    status(
        crate::run::cargo()
            .current_dir(root)
            .args(["test", "--workspace", "--no-run"])
            .args(crate::run::WORKSPACE_FEATURES),
    )?;
    run(root, &crate::unity::target_dir(root).join("debug/abtf"))
}
