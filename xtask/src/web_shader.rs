//! `cargo xtask web-shader`: the fragment shaders of `abtf view`'s page (WebGL2, GLSL ES 3.00),
//! generated from the repository's HLSL so the browser runs the same lookup and PCA reconstruction as
//! Unity and the Vulkan harness (shaders/abtf.hlsl and shaders/abtf_pca.hlsl, the one HLSL
//! definition). One per entry point of shaders/web/abtf_web.hlsl ([`OUTPUTS`]):
//!
//! ```text
//! shaders/web/abtf_web.hlsl ─ glslangValidator -D -V -S frag -e ENTRY ─► SPIR-V
//!                           ─ spirv-cross --es --version 300         ─► GLSL ES 3.00
//!                           ─ fix-ups (below)                         ─► capture/cli/src/view/*.frag.glsl
//! ```
//!
//! The fix-ups for WebGL2 (each a plain text edit, checked to apply exactly once):
//! - a header after `#version` saying where the file comes from;
//! - `precision mediump float;` → `highp`: SPIRV-Cross writes mediump as the ES default and qualifies
//!   its own declarations highp; the default still applies to anything it leaves unqualified, and the
//!   lookup is float32 by design (shaders/abtf.hlsl: half breaks its tie rules);
//! - each combined image-sampler SPIRV-Cross makes of a texture and its sampler (`Layers` +
//!   `LayersSampler` → `SPIRV_Cross_CombinedLayersLayersSampler`) → the name the page binds
//!   (`abtfLayers`; [`Output::samplers`]);
//! - each uniform block's instance, which SPIRV-Cross names by SPIR-V id (`_383`, changing with every
//!   edit of the HLSL) → a fixed name (`abtfWeb`; [`Output::blocks`]). The blocks keep their HLSL
//!   names (`AbtfWeb`, std140, which the page fills by the offsets of the HLSL's cbuffers).
//!
//! The generated text is committed (the page embeds it with include_str!, so building abtf needs
//! neither tool); the test below regenerates it and fails while the committed file is stale.
//! Made with Debian bookworm's glslang-tools (glslang 12.0.0) and spirv-cross (2021.01.15): another
//! version of either may write different text for the same HLSL.

use std::path::Path;
use std::process::Command;

/// The HLSL entry, relative to the workspace root.
pub const HLSL_PATH: &str = "shaders/web/abtf_web.hlsl";

/// One generated shader: an entry point of [`HLSL_PATH`] and where its GLSL goes.
pub struct Output {
    /// The HLSL entry point.
    pub entry: &'static str,
    /// The generated GLSL the page embeds, relative to the workspace root.
    pub path: &'static str,
    /// SPIRV-Cross's combined image-sampler names → the page's.
    pub samplers: &'static [(&'static str, &'static str)],
    /// Uniform blocks (HLSL cbuffer names) → their instance names.
    pub blocks: &'static [(&'static str, &'static str)],
    /// Preprocessor definitions (`NAME=VALUE`, glslang's `-D`).
    pub defines: &'static [&'static str],
}

/// The page's fragment shaders: raw and block layers; PCA up to 16 basis functions (abtf_pca.hlsl's
/// default variant, cheaper per pixel) and up to 64 (the format's most).
pub const OUTPUTS: [Output; 3] = [
    Output {
        entry: "main",
        path: "capture/cli/src/view/abtf_web.frag.glsl",
        samplers: &[("SPIRV_Cross_CombinedLayersLayersSampler", "abtfLayers")],
        blocks: &[("AbtfWeb", "abtfWeb")],
        defines: &[],
    },
    Output {
        entry: "mainPca",
        path: "capture/cli/src/view/abtf_web_pca.frag.glsl",
        samplers: &[
            ("SPIRV_Cross_CombinedCoeffsCoeffsSampler", "abtfCoeffs"),
            ("SPIRV_Cross_CombinedBasisBasisSampler", "abtfBasis"),
        ],
        blocks: &[("AbtfWeb", "abtfWeb"), ("AbtfWebPca", "abtfWebPca")],
        defines: &[],
    },
    Output {
        entry: "mainPca",
        path: "capture/cli/src/view/abtf_web_pca64.frag.glsl",
        samplers: &[
            ("SPIRV_Cross_CombinedCoeffsCoeffsSampler", "abtfCoeffs"),
            ("SPIRV_Cross_CombinedBasisBasisSampler", "abtfBasis"),
        ],
        blocks: &[("AbtfWeb", "abtfWeb"), ("AbtfWebPca", "abtfWebPca")],
        defines: &["ABTF_PCA_MAX_BASIS=64"],
    },
];

/// The Debian packages of the two tools.
pub const PACKAGES: &[&str] = &["glslang-tools", "spirv-cross"];

/// `cargo xtask web-shader`: regenerates every [`OUTPUTS`] file (installing the tools when missing).
pub fn run(root: &Path) -> Result<(), String> {
    crate::system::ensure_packages(PACKAGES)?;
    for out in &OUTPUTS {
        let text = generate(root, out)?;
        let path = root.join(out.path);
        if std::fs::read_to_string(&path).ok().as_deref() == Some(text.as_str()) {
            println!("{} is up to date", path.display());
            continue;
        }
        abtf::atomic_file::write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// The GLSL ES 3.00 text of `out`'s entry point of [`HLSL_PATH`] (module docs), from the tools on
/// the PATH.
pub fn generate(root: &Path, out: &Output) -> Result<String, String> {
    let dir = tempfile::tempdir().map_err(|e| format!("cannot make a temporary folder: {e}"))?;
    let spv = dir.path().join("abtf_web.spv");
    let hlsl = root.join(HLSL_PATH);
    let mut glslang = Command::new("glslangValidator");
    glslang
        .args(["-D", "-V", "-S", "frag", "-e", out.entry])
        .args(out.defines.iter().map(|d| format!("-D{d}")))
        .arg(format!("-I{}", root.join("shaders").display()))
        .arg("-o")
        .arg(&spv)
        .arg(&hlsl);
    tool(&mut glslang, "glslangValidator", "glslang-tools")?;
    let mut cross = Command::new("spirv-cross");
    cross.args(["--es", "--version", "300"]).arg(&spv);
    let glsl = tool(&mut cross, "spirv-cross", "spirv-cross")?;
    fix_up(&glsl, out)
}

/// Runs a tool; its stdout, or an error with its output (or how to install it).
fn tool(cmd: &mut Command, name: &str, package: &str) -> Result<String, String> {
    let out = cmd.output().map_err(|e| {
        format!("cannot run {name} ({e}): install the Debian package {package} (apt-get install {package})")
    })?;
    if !out.status.success() {
        return Err(format!(
            "{name} failed on {HLSL_PATH} ({}):\n{}{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    String::from_utf8(out.stdout).map_err(|_| format!("{name} wrote something that is not UTF-8"))
}

/// The header put after `#version` (`{ENTRY}`: the entry point and definitions).
const HEADER: &str =
    "// Generated by `cargo xtask web-shader` from shaders/web/abtf_web.hlsl's {ENTRY} (which includes
// shaders/abtf.hlsl and abtf_pca.hlsl): glslang → SPIR-V → SPIRV-Cross → GLSL ES 3.00, with the
// WebGL2 fix-ups of xtask/src/web_shader.rs. Do not edit: edit the HLSL and run `cargo xtask web-shader`.
";

/// The WebGL2 fix-ups of the module docs on SPIRV-Cross's text for `out`.
pub fn fix_up(glsl: &str, out: &Output) -> Result<String, String> {
    let once = |text: &str, from: &str, to: &str| -> Result<String, String> {
        match text.matches(from).count() {
            1 => Ok(text.replacen(from, to, 1)),
            n => Err(format!(
                "SPIRV-Cross's output has `{from}` {n} times, not once: the fix-ups of \
                 xtask/src/web_shader.rs need updating for this version"
            )),
        }
    };
    let text = once(
        glsl,
        "#version 300 es\n",
        &format!(
            "#version 300 es\n{}",
            HEADER.replace(
                "{ENTRY}",
                &std::iter::once(out.entry.to_owned())
                    .chain(out.defines.iter().map(|d| format!("-D{d}")))
                    .collect::<Vec<_>>()
                    .join(" ")
            )
        ),
    )?;
    if !text.starts_with("#version 300 es\n") {
        return Err("SPIRV-Cross's output does not start with `#version 300 es`".into());
    }
    let text = once(&text, "precision mediump float;", "precision highp float;")?;
    let mut text = text;
    for (sampler, name) in out.samplers {
        if !text.contains(&format!("uniform highp sampler2DArray {sampler};")) {
            return Err(format!(
                "SPIRV-Cross's output declares no `uniform highp sampler2DArray {sampler}`"
            ));
        }
        text = text.replace(sampler, name);
    }
    for (block_name, name) in out.blocks {
        // The block's instance: `} _NNN;` right after the block's members.
        let block = text
            .find(&format!("uniform {block_name}\n{{"))
            .ok_or_else(|| format!("SPIRV-Cross's output has no `uniform {block_name}` block"))?;
        let close = text[block..]
            .find("\n} ")
            .map(|i| block + i + 3)
            .ok_or_else(|| format!("the {block_name} block does not close"))?;
        let end = text[close..]
            .find(";\n")
            .map(|i| close + i)
            .ok_or_else(|| format!("the {block_name} block's instance has no `;`"))?;
        let instance = text[close..end].to_owned();
        if !(instance.starts_with('_') && instance[1..].bytes().all(|b| b.is_ascii_digit())) {
            return Err(format!(
                "the {block_name} block's instance is `{instance}`, not SPIRV-Cross's `_<id>`"
            ));
        }
        text = replace_identifier(&text, &instance, name);
    }
    Ok(text)
}

/// `text` with every whole identifier `from` replaced by `to`.
fn replace_identifier(text: &str, from: &str, to: &str) -> String {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find(from) {
        let before = rest[..i].chars().next_back();
        let after = rest[i + from.len()..].chars().next();
        out.push_str(&rest[..i]);
        if before.is_some_and(ident) || after.is_some_and(ident) {
            out.push_str(from);
        } else {
            out.push_str(to);
        }
        rest = &rest[i + from.len()..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The workspace root (xtask's parent).
    fn root() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .parent()
            .expect("xtask lives in the workspace root")
            .to_path_buf()
    }

    #[test]
    fn the_committed_web_shaders_are_what_the_hlsl_generates() {
        let root = root();
        for out in &OUTPUTS {
            let generated = generate(&root, out).unwrap();
            let committed = std::fs::read_to_string(root.join(out.path)).unwrap_or_default();
            assert!(
                committed == generated,
                "{} is stale (or was made by other versions of glslang / spirv-cross): run \
                 `cargo xtask web-shader`",
                out.path
            );
        }
    }

    #[test]
    fn identifiers_are_replaced_whole() {
        assert_eq!(
            replace_identifier("_38._a + _383.b + x_383 + _3830", "_383", "w"),
            "_38._a + w.b + x_383 + _3830"
        );
    }

    #[test]
    fn an_unexpected_output_names_the_fix_up_that_no_longer_applies() {
        let e = fix_up("#version 300 es\nprecision highp float;\n", &OUTPUTS[0]).unwrap_err();
        assert!(e.contains("precision mediump float;"), "{e}");
    }
}
