//! Every shader the package ships through glslang (`glslangValidator -D`: HLSL → SPIR-V, Vulkan 1.1),
//! for its vertex and fragment stages, so syntax and type errors fail the check.
//!
//! - `.shader` files: each `HLSLPROGRAM … ENDHLSL` block is cut out with the SubShader's `HLSLINCLUDE`
//!   blocks in front (what Unity does), entry points from `#pragma vertex/fragment`, and compiled with
//!   no keyword, each `shader_feature_local` / `multi_compile` keyword alone, and all of them at once.
//! - `ShaderLibrary/AbtfShaderGraph.hlsl`: through tests/unity-shader-standin/shadergraph_harness.hlsl.
//! - `ShaderLibrary/AbtfInput.hlsl`, `AbtfLighting.hlsl` and `abtf.hlsl` are compiled as part of the
//!   above (every one is included by at least one pass; the check fails if one is not).
//!
//! Unity's own includes come from tests/unity-shader-standin (declarations mirroring 2022.3 / URP 14).
//! `Packages/com.abtf.unity/...` resolves to the package through a link in a scratch include folder.

use super::{output, scratch, PACKAGE_DIR};
use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

/// The package's name in package.json (its include path prefix).
pub const PACKAGE_NAME: &str = "com.abtf.unity";

struct Program {
    /// `<shader file stem>-<n>`.
    name: String,
    source: String,
    vertex: String,
    fragment: String,
    keywords: Vec<String>,
}

pub fn check(root: &Path) -> Result<(), String> {
    let pkg = root.join(PACKAGE_DIR);
    let dir = scratch(root, "shaders")?;
    let inc = dir.join("include");
    std::fs::create_dir_all(inc.join("Packages"))
        .map_err(|e| format!("cannot create {}: {e}", inc.display()))?;
    let link = inc.join("Packages").join(PACKAGE_NAME);
    std::os::unix::fs::symlink(
        pkg.canonicalize()
            .map_err(|e| format!("{}: {e}", pkg.display()))?,
        &link,
    )
    .map_err(|e| format!("cannot link {}: {e}", link.display()))?;
    let standin = root.join("tests/unity-shader-standin");

    let mut programs = Vec::new();
    let mut shader_files = 0;
    for entry in std::fs::read_dir(pkg.join("Shaders")).map_err(|e| format!("Shaders/: {e}"))? {
        let path = entry.map_err(|e| e.to_string())?.path();
        if path.extension().is_some_and(|x| x == "shader") {
            shader_files += 1;
            programs.extend(extract(&path)?);
        }
    }
    if shader_files == 0 {
        return Err("unity-package/Shaders has no .shader files".into());
    }
    programs.sort_by(|a, b| a.name.cmp(&b.name));
    let batcher = srp_batcher_check(&pkg)?;
    let harness = std::fs::read_to_string(standin.join("shadergraph_harness.hlsl"))
        .map_err(|e| format!("shadergraph_harness.hlsl: {e}"))?;
    programs.push(Program {
        name: "AbtfShaderGraph".into(),
        source: harness,
        vertex: "vert".into(),
        fragment: "frag".into(),
        keywords: Vec::new(),
    });

    let mut compiles = 0;
    let mut included: BTreeSet<String> = BTreeSet::new();
    for p in &programs {
        let file = dir.join(format!("{}.hlsl", p.name));
        std::fs::write(&file, &p.source).map_err(|e| format!("{}: {e}", file.display()))?;
        let mut sets: Vec<Vec<&str>> = vec![Vec::new()];
        sets.extend(p.keywords.iter().map(|k| vec![k.as_str()]));
        if p.keywords.len() > 1 {
            sets.push(p.keywords.iter().map(String::as_str).collect());
        }
        for set in &sets {
            for (stage, entry) in [("vert", &p.vertex), ("frag", &p.fragment)] {
                let spv = dir.join(format!("{}-{stage}-{}.spv", p.name, set.join("+")));
                let mut cmd = Command::new("glslangValidator");
                cmd.args([
                    "-D",
                    "-V",
                    "--target-env",
                    "vulkan1.1",
                    "-S",
                    stage,
                    "-e",
                    entry,
                ])
                .arg(format!("-I{}", inc.display()))
                .arg(format!("-I{}", standin.display()))
                .arg(format!("-I{}", pkg.join("ShaderLibrary").display()))
                .args(["-DSHADER_API_VULKAN=1", "-DUNITY_VERSION=202203"]);
                for k in set {
                    cmd.arg(format!("-D{k}=1"));
                }
                cmd.arg(&file).arg("-o").arg(&spv);
                output(&mut cmd).map_err(|e| {
                    format!(
                        "{} ({stage}, keywords {:?}) does not compile:\n{e}",
                        p.name, set
                    )
                })?;
                compiles += 1;
            }
        }
        // Which package includes this program pulled in.
        for lib in [
            "abtf.hlsl",
            "AbtfInput.hlsl",
            "AbtfLighting.hlsl",
            "AbtfShaderGraph.hlsl",
        ] {
            if includes(&p.source, lib, &pkg.join("ShaderLibrary")) {
                included.insert(lib.to_owned());
            }
        }
    }
    let libs: Vec<String> = std::fs::read_dir(pkg.join("ShaderLibrary"))
        .map_err(|e| format!("ShaderLibrary/: {e}"))?
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.ends_with(".hlsl"))
        .collect();
    for lib in &libs {
        if !included.contains(lib) {
            return Err(format!(
                "ShaderLibrary/{lib} is shipped but no checked shader includes it (add it to a pass \
                 or to the harness)"
            ));
        }
    }
    eprintln!("xtask: SRP Batcher layout: {batcher}");
    eprintln!(
        "xtask: shaders: {shader_files} .shader files ({} programs) + the Shader Graph file, {} \
         ShaderLibrary includes; {compiles} glslang compiles passed",
        programs.len() - 1,
        libs.len()
    );
    Ok(())
}

/// Whether `source` includes `lib` directly or through another package include.
fn includes(source: &str, lib: &str, library: &Path) -> bool {
    let mut seen = BTreeSet::new();
    let mut todo = vec![source.to_owned()];
    while let Some(text) = todo.pop() {
        for line in text.lines() {
            let l = line.trim();
            if let Some(rest) = l.strip_prefix("#include") {
                let name = rest.trim().trim_matches('"');
                let file = name.rsplit('/').next().unwrap_or(name).to_owned();
                if file == lib {
                    return true;
                }
                if seen.insert(file.clone()) {
                    if let Ok(t) = std::fs::read_to_string(library.join(&file)) {
                        todo.push(t);
                    }
                }
            }
        }
    }
    false
}

/// The programs of a `.shader` file, each with its SubShader's HLSLINCLUDE text in front.
fn extract(path: &Path) -> Result<Vec<Program>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let block = |start: &str, from: usize| -> Option<(usize, usize, usize)> {
        let s = text[from..].find(start)? + from;
        let body = s + start.len();
        let e = text[body..].find("ENDHLSL")? + body;
        Some((s, body, e))
    };
    let mut include = String::new();
    let mut programs = Vec::new();
    let mut at = 0;
    loop {
        let inc = block("HLSLINCLUDE", at);
        let prog = block("HLSLPROGRAM", at);
        match (inc, prog) {
            (Some((s, b, e)), Some((ps, _, _))) if s < ps => {
                include.push_str(&text[b..e]);
                at = e;
            }
            (Some((_, b, e)), None) => {
                include.push_str(&text[b..e]);
                at = e;
            }
            (_, Some((_, b, e))) => {
                let body = &text[b..e];
                let source = format!(
                    "// extracted from {} by cargo xtask unity-check\n{include}\n{body}",
                    path.display()
                );
                let pragma = |what: &str| -> Option<String> {
                    source.lines().find_map(|l| {
                        let mut w = l.split_whitespace();
                        (w.next() == Some("#pragma") && w.next() == Some(what))
                            .then(|| w.next().map(str::to_owned))
                            .flatten()
                    })
                };
                let mut keywords = Vec::new();
                for l in source.lines() {
                    let mut w = l.split_whitespace();
                    if w.next() != Some("#pragma") {
                        continue;
                    }
                    let kind = w.next().unwrap_or("");
                    if kind.starts_with("shader_feature")
                        || kind == "multi_compile"
                        || kind == "multi_compile_local"
                    {
                        for k in w.filter(|k| *k != "_" && !k.starts_with("__")) {
                            if !keywords.iter().any(|x| x == k) {
                                keywords.push(k.to_owned());
                            }
                        }
                    }
                }
                let vertex = pragma("vertex").ok_or_else(|| {
                    format!("{}: a program without #pragma vertex", path.display())
                })?;
                let fragment = pragma("fragment").ok_or_else(|| {
                    format!("{}: a program without #pragma fragment", path.display())
                })?;
                programs.push(Program {
                    name: format!("{stem}-{}", programs.len()),
                    source,
                    vertex,
                    fragment,
                    keywords,
                });
                at = e;
            }
            (None, None) => break,
        }
    }
    if programs.is_empty() {
        return Err(format!("{}: no HLSLPROGRAM blocks", path.display()));
    }
    Ok(programs)
}

/// SRP Batcher compatibility as far as text can tell: every non-texture property in a `.shader`'s
/// Properties block is declared inside the one `CBUFFER_START(UnityPerMaterial)` of AbtfInput.hlsl, and
/// every program of that shader includes AbtfInput.hlsl (so all passes share the layout).
fn srp_batcher_check(pkg: &Path) -> Result<String, String> {
    let input = std::fs::read_to_string(pkg.join("ShaderLibrary/AbtfInput.hlsl"))
        .map_err(|e| format!("AbtfInput.hlsl: {e}"))?;
    let cbuffer = input
        .split("CBUFFER_START(UnityPerMaterial)")
        .nth(1)
        .and_then(|r| r.split("CBUFFER_END").next())
        .ok_or("AbtfInput.hlsl has no CBUFFER_START(UnityPerMaterial) … CBUFFER_END")?;
    let declared = |name: &str| {
        cbuffer
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .any(|w| w == name)
    };
    let mut checked = 0;
    let mut problems = Vec::new();
    for entry in std::fs::read_dir(pkg.join("Shaders")).map_err(|e| format!("Shaders/: {e}"))? {
        let path = entry.map_err(|e| e.to_string())?.path();
        if path.extension().is_none_or(|x| x != "shader") {
            continue;
        }
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let props = text
            .split("Properties")
            .nth(1)
            .and_then(|r| r.split("SubShader").next())
            .unwrap_or("");
        for line in props.lines() {
            let l = line.trim();
            let Some(start) = l.find("_Abtf") else {
                continue;
            };
            let name: String = l[start..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            let texture = ["2D)", "2DArray)", "3D)", "Cube)"]
                .iter()
                .any(|t| l.contains(t));
            if !texture {
                checked += 1;
                if !declared(&name) {
                    problems.push(format!(
                        "{}: property {name} is not in UnityPerMaterial (AbtfInput.hlsl)",
                        path.display()
                    ));
                }
            }
        }
        for p in extract(&path)? {
            if !includes(&p.source, "AbtfInput.hlsl", &pkg.join("ShaderLibrary")) {
                problems.push(format!("{}: does not include AbtfInput.hlsl", p.name));
            }
        }
    }
    if problems.is_empty() {
        Ok(format!(
            "{checked} non-texture properties, all in UnityPerMaterial; every pass includes AbtfInput.hlsl"
        ))
    } else {
        Err(problems.join("\n"))
    }
}
