//! The names the fit's Lit materials set (unity-package/Runtime/Core/AbtfLitTargets.cs: the shader, its
//! texture, float and colour properties, its keywords) against Unity's own Lit shaders, so a property
//! that a Lit shader does not have — which Unity's `Material.SetTexture` ignores without a word — fails
//! here. Run by [`super::shaders::check`] (`cargo xtask unity-check` / `unity-shaders`) for each copy
//! named by the same variables as the shader checks:
//!
//! - `ABTF_UNITY_URP_PACKAGES`: `com.unity.render-pipelines.universal/Shaders/Lit.shader`;
//! - `ABTF_UNITY_HDRP_PACKAGES`: `com.unity.render-pipelines.high-definition/Runtime/Material/Lit/Lit.shader`
//!   (both HDRP targets: Specular Color and Anisotropy);
//! - `ABTF_UNITY_BUILTIN_SHADERS` (a `CGIncludes` folder): `../DefaultResourcesExtra/StandardSpecular.shader`.
//!
//! The C# marks each target's block with `// lit-target LABEL: SHADER` and `// end lit-target`; inside,
//! every string literal is the shader's name (the first), a property (`_BaseMap`: it has a lower-case
//! letter) or a keyword (`_NORMALMAP`: none). A property must be declared in the shader's `Properties`
//! block (`NAME(` or `NAME (` before the first `SubShader`), a keyword on one of its `#pragma
//! shader_feature…` / `multi_compile…` lines, and `Shader "SHADER"` must be its name.

use std::path::{Path, PathBuf};

/// The C# file holding the targets, relative to the package.
pub const TARGETS_CS: &str = "Runtime/Core/AbtfLitTargets.cs";

/// One target's names, as the C# spells them.
#[derive(Debug, PartialEq)]
pub struct Target {
    pub label: String,
    pub shader: String,
    pub properties: Vec<String>,
    pub keywords: Vec<String>,
}

/// The string literals of `text`, in order (no escapes in these names).
fn literals(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(a) = rest.find('"') {
        let after = &rest[a + 1..];
        let Some(b) = after.find('"') else { break };
        out.push(after[..b].to_owned());
        rest = &after[b + 1..];
    }
    out
}

/// The targets of the C# `text` (module docs).
pub fn targets(text: &str) -> Result<Vec<Target>, String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(a) = rest.find("// lit-target ") {
        let head_end = rest[a..].find('\n').map_or(rest.len(), |n| a + n);
        let head = &rest[a + "// lit-target ".len()..head_end];
        let (label, _) = head.split_once(':').ok_or_else(|| {
            format!("{TARGETS_CS}: `// lit-target {head}` has no `LABEL: SHADER`")
        })?;
        let end = rest[head_end..].find("// end lit-target").ok_or_else(|| {
            format!("{TARGETS_CS}: lit-target {label} has no `// end lit-target`")
        })?;
        let body = &rest[head_end..head_end + end];
        let mut lits = literals(body).into_iter();
        let shader = lits
            .next()
            .ok_or_else(|| format!("{TARGETS_CS}: lit-target {label} names no shader"))?;
        let (mut properties, mut keywords) = (Vec::new(), Vec::new());
        for l in lits {
            if !l.starts_with('_') {
                return Err(format!(
                    "{TARGETS_CS}: lit-target {label}: \"{l}\" is neither a property nor a keyword"
                ));
            }
            if l.chars().any(|c| c.is_ascii_lowercase()) {
                properties.push(l);
            } else {
                keywords.push(l);
            }
        }
        if properties.is_empty() || keywords.is_empty() {
            return Err(format!(
                "{TARGETS_CS}: lit-target {label} sets no property or no keyword"
            ));
        }
        out.push(Target {
            label: label.trim().to_owned(),
            shader,
            properties,
            keywords,
        });
        rest = &rest[head_end + end..];
    }
    Ok(out)
}

/// What `shader` (a .shader file's text) lacks of `t`: one line per missing name.
pub fn missing(t: &Target, shader: &str) -> Vec<String> {
    let mut out = Vec::new();
    if !shader.contains(&format!("Shader \"{}\"", t.shader)) {
        out.push(format!("the shader is not named \"{}\"", t.shader));
    }
    let properties = shader.split("SubShader").next().unwrap_or("");
    for p in &t.properties {
        let declared = [format!("{p}("), format!("{p} (")].iter().any(|d| {
            properties.match_indices(d.as_str()).any(|(i, _)| {
                // A whole word: not the tail of a longer name.
                i == 0 || {
                    let c = properties.as_bytes()[i - 1];
                    !(c.is_ascii_alphanumeric() || c == b'_')
                }
            })
        });
        if !declared {
            out.push(format!("no property {p} in its Properties block"));
        }
    }
    for k in &t.keywords {
        let on_a_pragma = shader.lines().any(|l| {
            let l = l.trim_start();
            l.starts_with("#pragma")
                && (l.contains("shader_feature") || l.contains("multi_compile"))
                && l.split_whitespace().any(|w| w == k)
        });
        if !on_a_pragma {
            out.push(format!(
                "no keyword {k} on a #pragma shader_feature / multi_compile line"
            ));
        }
    }
    out
}

/// The Unity file of a target's label in a copy (`dir` as its variable names it).
fn unity_file(label: &str, dir: &Path) -> Option<PathBuf> {
    match label {
        "URP" => Some(dir.join("com.unity.render-pipelines.universal/Shaders/Lit.shader")),
        "HDRP" | "HDRP anisotropic" => Some(
            dir.join("com.unity.render-pipelines.high-definition/Runtime/Material/Lit/Lit.shader"),
        ),
        "Built-in" => Some(dir.join("../DefaultResourcesExtra/StandardSpecular.shader")),
        _ => None,
    }
}

/// Checks every target of the package at `pkg` against each copy of Unity's files named (module docs);
/// returns how many (target, copy) pairs were compared.
pub fn check(pkg: &Path) -> Result<usize, String> {
    let path = pkg.join(TARGETS_CS);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let targets = targets(&text)?;
    for label in ["URP", "HDRP", "HDRP anisotropic", "Built-in"] {
        if !targets.iter().any(|t| t.label == label) {
            return Err(format!("{TARGETS_CS}: no lit-target {label}"));
        }
    }
    let mut compared = 0;
    for (label, env) in [
        ("URP", super::shaders::URP_PACKAGES_ENV),
        ("HDRP", super::shaders::HDRP_PACKAGES_ENV),
        ("HDRP anisotropic", super::shaders::HDRP_PACKAGES_ENV),
        ("Built-in", super::shaders::BUILTIN_SHADERS_ENV),
    ] {
        let t = targets.iter().find(|t| t.label == label).expect("checked");
        for (release, _, dir) in super::shaders::release_copies(env, &[], "a copy")? {
            let file = unity_file(label, &dir).expect("a known label");
            let shader =
                std::fs::read(&file).map_err(|e| format!("{env}: {}: {e}", file.display()))?;
            let gaps = missing(t, &String::from_utf8_lossy(&shader));
            if !gaps.is_empty() {
                return Err(format!(
                    "the fit's {label} material ({TARGETS_CS}) against {release}'s {}:\n  {}",
                    file.display(),
                    gaps.join("\n  ")
                ));
            }
            eprintln!(
                "xtask: the fit's {label} material: {} properties and {} keywords are {release}'s \"{}\"",
                t.properties.len(),
                t.keywords.len(),
                t.shader
            );
            compared += 1;
        }
    }
    if compared == 0 {
        eprintln!(
            "xtask: the fit's Lit materials: names read, not compared (name copies of Unity's files with \
             {} / {} / {} to compare them)",
            super::shaders::URP_PACKAGES_ENV,
            super::shaders::HDRP_PACKAGES_ENV,
            super::shaders::BUILTIN_SHADERS_ENV
        );
    }
    Ok(compared)
}

#[cfg(test)]
mod tests {
    use super::*;

    const CS: &str = r#"
        // lit-target URP: Universal Render Pipeline/Lit
        X = new T("Universal Render Pipeline/Lit", new[] { Tex("_BaseMap", 1) }, new[] { "_NORMALMAP" });
        // end lit-target
    "#;

    #[test]
    fn targets_are_read_with_properties_and_keywords_apart() {
        let t = targets(CS).unwrap();
        assert_eq!(
            t,
            vec![Target {
                label: "URP".into(),
                shader: "Universal Render Pipeline/Lit".into(),
                properties: vec!["_BaseMap".into()],
                keywords: vec!["_NORMALMAP".into()],
            }]
        );
    }

    #[test]
    fn a_name_the_shader_lacks_is_reported() {
        let t = &targets(CS).unwrap()[0];
        let good = "Shader \"Universal Render Pipeline/Lit\"\n{ Properties { [MainTexture] _BaseMap(\"A\", 2D) = \"white\" {} }\nSubShader { Pass { HLSLPROGRAM\n  #pragma shader_feature_local _NORMALMAP\n } } }";
        assert!(missing(t, good).is_empty(), "{:?}", missing(t, good));
        // Declared only as the tail of another name, or only inside a pass, or the keyword only used.
        let bad = "Shader \"Universal Render Pipeline/Lit\"\n{ Properties { _Other_BaseMap(\"A\", 2D) = \"white\" {} }\nSubShader { _BaseMap(\n #if defined(_NORMALMAP)\n } }";
        assert_eq!(missing(t, bad).len(), 2, "{:?}", missing(t, bad));
        assert_eq!(missing(t, "Shader \"Other\"\n").len(), 3);
    }

    #[test]
    fn the_packages_targets_parse() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let text = std::fs::read_to_string(root.join("unity-package").join(TARGETS_CS)).unwrap();
        let t = targets(&text).unwrap();
        assert_eq!(
            t.iter().map(|t| t.label.as_str()).collect::<Vec<_>>(),
            ["URP", "HDRP", "HDRP anisotropic", "Built-in"]
        );
    }
}
