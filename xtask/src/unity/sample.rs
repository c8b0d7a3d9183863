//! `cargo xtask unity-sample`: the demo sample's two materials, made the way a user makes them — with
//! the `abtf` CLI (`synthesize` frames, then `assemble` them) — into `target/unity-sample/`.
//!
//! - `abtf-panel.abtf`: anisotropic, 8 θ × 12 φ, 256², RGBA8 sRGB with mips, LZ4, 80 × 80 mm.
//! - `abtf-sphere.abtf`: isotropic (one φ: the `ABTF_ISOTROPIC` keyword is on), 6 θ, 128²,
//!   RGBA16F with mips, 50 × 50 mm.
//! - `abtf-car-paint.abtf`: the synthetic sample's car paint alone (`--patch paint`: blue under a clear
//!   coat, metallic flakes), 10 θ × 16 φ, 256², RGBA16F with mips, 40 × 40 mm.
//! - `abtf-fabric.abtf`: its plain-weave fabric alone (`--patch woven`), 8 θ × 16 φ, 256², RGBA8
//!   sRGB with mips, 30 × 30 mm.

use super::target_dir;
use crate::run::{cargo, status};
use std::path::Path;
use std::process::Command;

/// One material of the sample: `abtf synthesize` and `abtf assemble` arguments.
struct Sample {
    name: &'static str,
    size: &'static str,
    thetas: &'static str,
    phis: &'static str,
    texel: &'static str,
    mm: &'static str,
    /// `--patch`: one patch kind of the synthetic sample alone, or the whole board.
    patch: Option<&'static str>,
}

const SAMPLES: [Sample; 4] = [
    Sample {
        name: "abtf-panel",
        size: "256",
        thetas: "8",
        phis: "12",
        texel: "rgba8-srgb",
        mm: "80,80",
        patch: None,
    },
    Sample {
        name: "abtf-sphere",
        size: "128",
        thetas: "6",
        phis: "1",
        texel: "rgba16f",
        mm: "50,50",
        patch: None,
    },
    Sample {
        name: "abtf-car-paint",
        size: "256",
        thetas: "10",
        phis: "16",
        texel: "rgba16f",
        mm: "40,40",
        patch: Some("paint"),
    },
    Sample {
        name: "abtf-fabric",
        size: "256",
        thetas: "8",
        phis: "16",
        texel: "rgba8-srgb",
        mm: "30,30",
        patch: Some("woven"),
    },
];

pub fn run(root: &Path) -> Result<(), String> {
    status(cargo().current_dir(root).args([
        "build",
        "--release",
        "-p",
        "abtf-cli",
        "--features",
        "registration",
    ]))?;
    let abtf = target_dir(root).join("release/abtf");
    let out = target_dir(root).join("unity-sample");
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let s = |p: &Path| p.to_string_lossy().into_owned();
    for Sample {
        name,
        size,
        thetas,
        phis,
        texel,
        mm,
        patch,
    } in SAMPLES
    {
        let frames = out.join(format!("{name}-frames"));
        let mut synth = Command::new(&abtf);
        synth.args([
            "synthesize",
            "--out",
            &s(&frames),
            "--size",
            size,
            "--thetas",
            thetas,
            "--phis",
            phis,
        ]);
        if let Some(p) = patch {
            synth.args(["--patch", p]);
        }
        status(&mut synth)?;
        let file = out.join(format!("{name}.abtf"));
        status(Command::new(&abtf).args([
            "assemble",
            "--manifest",
            &s(&frames.join("frames.csv")),
            "--out",
            &s(&file),
            "--texel",
            texel,
            "--mips",
            "--compress",
            "lz4",
            "--size-mm",
            mm,
            "--name",
            name,
        ]))?;
        status(Command::new(&abtf).args(["validate", &s(&file)]))?;
    }
    eprintln!(
        "\nxtask unity-sample: {}/abtf-panel.abtf, abtf-sphere.abtf, abtf-car-paint.abtf and \
         abtf-fabric.abtf: copy them into a Unity project's Assets/ and run Tools ▸ ABTF ▸ Build Demo Scene",
        out.display()
    );
    Ok(())
}
