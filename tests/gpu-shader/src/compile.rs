//! HLSL → SPIR-V with glslangValidator, at test time, so the tests always run the current
//! `shaders/abtf.hlsl`.

use crate::{repo_root, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The compute entry of the harness (includes `shaders/abtf.hlsl`).
pub fn lookup_entry() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/lookup_cs.hlsl")
}

/// Compiles the compute shader `source` (entry `main`) for Vulkan 1.1 with `-I<repo>/shaders` and the
/// given `-D` defines, and returns the SPIR-V words. A missing compiler or a failed compilation is an
/// error carrying glslang's output.
pub fn compile_compute(source: &Path, defines: &[&str]) -> Result<Vec<u32>> {
    let dir = tempfile::tempdir().map_err(|e| format!("cannot create a temporary folder: {e}"))?;
    let spv = dir.path().join("shader.spv");
    let mut cmd = Command::new("glslangValidator");
    cmd.args([
        "-D",
        "-V",
        "-S",
        "comp",
        "-e",
        "main",
        "--target-env",
        "vulkan1.1",
    ])
    .arg(format!("-I{}", repo_root().join("shaders").display()));
    for d in defines {
        cmd.arg(format!("-D{d}"));
    }
    cmd.arg(source).arg("-o").arg(&spv);
    let out = cmd.output().map_err(|e| {
        format!(
            "cannot run glslangValidator ({e}): install the Debian package glslang-tools \
             (apt-get install glslang-tools)"
        )
    })?;
    if !out.status.success() {
        return Err(format!(
            "glslangValidator failed on {} ({}):\n{}{}",
            source.display(),
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let bytes = std::fs::read(&spv).map_err(|e| format!("cannot read {}: {e}", spv.display()))?;
    if bytes.len() % 4 != 0 || bytes.len() < 20 {
        return Err(format!(
            "{} is not SPIR-V ({} bytes)",
            spv.display(),
            bytes.len()
        ));
    }
    Ok(bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect())
}
