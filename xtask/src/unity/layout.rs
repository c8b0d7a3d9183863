//! The package's layout by UPM convention, checked without Unity: package.json's required fields, the
//! folders and their asmdefs (the plugin's assemblies compiled only where a plugin ships), a `.meta` with a unique GUID for every asset and folder (Unity ignores an
//! asset without one in an immutable, git-installed package), per-platform plugin settings, and the
//! shared HLSL being byte-identical to its one source (`shaders/abtf.hlsl`, `shaders/abtf_pca.hlsl`;
//! `cargo xtask unity-sync` copies them).

use super::{PACKAGE_DIR, PLUGIN_DIR};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The one HLSL source of the lookup and of the PCA reconstruction, and their copies in the package.
const HLSL_SHARED: &[(&str, &str)] = &[
    ("shaders/abtf.hlsl", "ShaderLibrary/abtf.hlsl"),
    ("shaders/abtf_pca.hlsl", "ShaderLibrary/abtf_pca.hlsl"),
    ("shaders/abtf_sh.hlsl", "ShaderLibrary/abtf_sh.hlsl"),
    ("shaders/abtf_tiling.hlsl", "ShaderLibrary/abtf_tiling.hlsl"),
    (
        "shaders/abtf_switches.hlsl",
        "ShaderLibrary/abtf_switches.hlsl",
    ),
];

/// What must exist in the package (relative paths; a trailing `/` is a folder).
const REQUIRED: &[&str] = &[
    "package.json",
    "README.md",
    "CHANGELOG.md",
    "LICENSE.md",
    "Runtime/",
    "Runtime/Abtf.Runtime.asmdef",
    "Runtime/Interop/",
    "Editor/",
    "Editor/Abtf.Editor.asmdef",
    "Tests/Editor/Abtf.Tests.Editor.asmdef",
    "Tests/Runtime/Abtf.Tests.Runtime.asmdef",
    "ShaderLibrary/",
    "Shaders/",
    "Samples~/Demo/",
    "Documentation~/index.md",
];

/// The shaders the package ships (Shaders/), each with the render pipeline package its SubShader requires
/// (ShaderLab's `PackageRequirements`: a project without it skips the SubShader instead of failing on
/// its includes) and the `RenderPipeline` tag Unity matches against the active pipeline (URP:
/// "UniversalPipeline"; HDRP: "HDRenderPipeline", as HDRP's own shaders, e.g. AxF.shader, tag theirs).
/// The Built-in shader has neither. A .shader file not listed here is a layout error.
pub const SHADERS: &[(&str, Option<(&str, &str)>)] = &[
    ("AbtfBuiltin.shader", None),
    (
        "AbtfURP.shader",
        Some(("com.unity.render-pipelines.universal", "UniversalPipeline")),
    ),
    (
        "AbtfHDRP.shader",
        Some((
            "com.unity.render-pipelines.high-definition",
            "HDRenderPipeline",
        )),
    ),
];

/// What a shader's SubShader declares against [`SHADERS`].
fn check_shaders(pkg: &Path) -> Result<Vec<String>, String> {
    let mut problems = Vec::new();
    let dir = pkg.join("Shaders");
    let mut found = Vec::new();
    for entry in std::fs::read_dir(&dir).map_err(|e| format!("{}: {e}", dir.display()))? {
        let name = entry
            .map_err(|e| e.to_string())?
            .file_name()
            .to_string_lossy()
            .into_owned();
        if name.ends_with(".shader") {
            found.push(name);
        }
    }
    for name in &found {
        let Some((_, wants)) = SHADERS.iter().find(|(n, _)| n == name) else {
            problems.push(format!(
                "Shaders/{name} is not one of the package's known shaders"
            ));
            continue;
        };
        let text = std::fs::read_to_string(dir.join(name)).map_err(|e| format!("{name}: {e}"))?;
        let requirement = text
            .lines()
            .map(str::trim)
            .find(|l| l.starts_with("PackageRequirements"));
        let tag = text.lines().find_map(|l| {
            let at = l.find("\"RenderPipeline\"")?;
            l[at..].split('"').nth(3).map(str::to_owned)
        });
        match wants {
            None => {
                if requirement.is_some() || tag.is_some() {
                    problems.push(format!(
                        "Shaders/{name} is the Built-in shader but names a render pipeline"
                    ));
                }
            }
            Some((package, pipeline)) => {
                if !requirement.is_some_and(|r| r.contains(&format!("\"{package}\""))) {
                    problems.push(format!(
                        "Shaders/{name}: its SubShader lacks PackageRequirements {{ \"{package}\" }}"
                    ));
                }
                if tag.as_deref() != Some(*pipeline) {
                    problems.push(format!(
                        "Shaders/{name}: Tags {{ \"RenderPipeline\" = \"{pipeline}\" }} expected, found {tag:?}"
                    ));
                }
            }
        }
    }
    for (name, _) in SHADERS {
        if !found.iter().any(|f| f == name) {
            problems.push(format!("missing Shaders/{name}"));
        }
    }
    Ok(problems)
}

/// package.json members UPM needs or the brief asks for.
const PACKAGE_JSON_KEYS: &[&str] = &[
    "\"name\": \"com.abtf.unity\"",
    "\"version\":",
    "\"displayName\":",
    "\"description\":",
    "\"unity\": \"2022.3\"",
    "\"keywords\":",
    "\"samples\":",
];

/// Assembly names an asmdef may reference: ours, and Unity's test runners.
const KNOWN_ASSEMBLIES: &[&str] = &[
    "Abtf.Runtime",
    "Abtf.Editor",
    "UnityEngine.TestRunner",
    "UnityEditor.TestRunner",
];

/// Plugin binaries: name, the Editor OS its .meta must enable, and the asmdef platform name of the player it
/// ships in. The names: UnityCsReference Editor/Mono/Scripting/ScriptCompilation/CustomScriptAssembly.cs
/// (2018.1.0a1 lines 89 and 91, when the list was written out; since then the Editor reads it from its
/// build targets, and 6000.0.78f1 lines 352-363 retire only LinuxStandalone32 and LinuxStandaloneUniversal).
const PLUGINS: &[(&str, &str, &str)] = &[
    ("libabtf.so", "OS: Linux", "LinuxStandalone64"),
    ("abtf.dll", "OS: Windows", "WindowsStandalone64"),
];

/// The assemblies that call the plugin (AbtfNative's `[DllImport("abtf")]`, directly or through
/// Abtf.Runtime): they must compile for the Editor and the players a plugin ships for, and nowhere else —
/// on iOS, WebGL or macOS the import would find no library at run time.
const PLUGIN_ASSEMBLIES: &[&str] = &[
    "Runtime/Abtf.Runtime.asmdef",
    "Tests/Runtime/Abtf.Tests.Runtime.asmdef",
];

pub fn sync_hlsl(root: &Path) -> Result<(), String> {
    for (source, copy) in HLSL_SHARED {
        let from = root.join(source);
        let to = root.join(PACKAGE_DIR).join(copy);
        std::fs::copy(&from, &to)
            .map_err(|e| format!("cannot copy {} to {}: {e}", from.display(), to.display()))?;
        eprintln!("xtask: copied {} to {}", from.display(), to.display());
    }
    Ok(())
}

/// `pkg` is the package folder checked (the unpacked tarball, in `unity-check`).
pub fn check(root: &Path, pkg: &Path) -> Result<(), String> {
    let mut problems = Vec::new();
    for r in REQUIRED {
        let p = pkg.join(r.trim_end_matches('/'));
        let ok = if r.ends_with('/') {
            p.is_dir()
        } else {
            p.is_file()
        };
        if !ok {
            problems.push(format!("missing {r}"));
        }
    }
    let manifest = std::fs::read_to_string(pkg.join("package.json")).unwrap_or_default();
    for key in PACKAGE_JSON_KEYS {
        if !manifest.contains(key) {
            problems.push(format!("package.json lacks {key}"));
        }
    }
    problems.extend(check_metas(pkg)?);
    problems.extend(check_shaders(pkg)?);
    problems.extend(check_asmdefs(pkg)?);
    problems.extend(check_platforms(pkg));
    for (name, os, _) in PLUGINS {
        let meta = pkg.join(PLUGIN_DIR).join(format!("{name}.meta"));
        match std::fs::read_to_string(&meta) {
            Ok(t) if t.contains("PluginImporter:") && t.contains(os) => {}
            Ok(_) => problems.push(format!(
                "{PLUGIN_DIR}/{name}.meta is not a PluginImporter for the {os} Editor"
            )),
            Err(_) => problems.push(format!("missing {PLUGIN_DIR}/{name}.meta")),
        }
    }
    for (source_path, copy_path) in HLSL_SHARED {
        let source =
            std::fs::read(root.join(source_path)).map_err(|e| format!("{source_path}: {e}"))?;
        let copy = std::fs::read(pkg.join(copy_path)).unwrap_or_default();
        if source != copy {
            problems.push(format!(
                "{PACKAGE_DIR}/{copy_path} differs from {source_path}, its one source: run \
                 `cargo xtask unity-sync`"
            ));
        }
    }
    if !problems.is_empty() {
        return Err(format!(
            "the Unity package layout:\n  {}",
            problems.join("\n  ")
        ));
    }
    eprintln!(
        "xtask: package layout: required files, asmdefs, .meta GUIDs, the shaders' pipeline \
         requirements and the HLSL copies are in order"
    );
    Ok(())
}

/// Every file and folder outside `~` folders has a `.meta` with a unique 32-hex-digit GUID; no `.meta`
/// is left without its asset (except the plugin binaries', which exist once built).
fn check_metas(pkg: &Path) -> Result<Vec<String>, String> {
    let mut problems = Vec::new();
    let mut guids: BTreeMap<String, PathBuf> = BTreeMap::new();
    let mut assets = 0;
    let mut stack = vec![pkg.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let entries = std::fs::read_dir(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        for entry in entries {
            let path = entry.map_err(|e| e.to_string())?.path();
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let rel = path
                .strip_prefix(pkg)
                .unwrap_or(&path)
                .display()
                .to_string();
            if name.starts_with('.') || name.ends_with('~') {
                continue; // hidden, or ignored by Unity (Samples~, Documentation~)
            }
            if let Some(asset) = name.strip_suffix(".meta") {
                let is_plugin = PLUGINS.iter().any(|(p, _, _)| *p == asset);
                if !dir.join(asset).exists() && !is_plugin {
                    problems.push(format!("{rel} has no asset"));
                }
                let text = std::fs::read_to_string(&path).unwrap_or_default();
                match text.lines().find_map(|l| l.strip_prefix("guid: ")) {
                    Some(g) if g.len() == 32 && g.bytes().all(|b| b.is_ascii_hexdigit()) => {
                        if let Some(other) = guids.insert(g.to_owned(), path.clone()) {
                            problems.push(format!("{rel} repeats the GUID of {}", other.display()));
                        }
                    }
                    _ => problems.push(format!("{rel} has no 32-digit guid")),
                }
                continue;
            }
            assets += 1;
            if !dir.join(format!("{name}.meta")).is_file() {
                problems.push(format!("{rel} has no .meta"));
            }
            if path.is_dir() {
                stack.push(path);
            }
        }
    }
    if assets == 0 {
        problems.push("the package is empty".into());
    }
    Ok(problems)
}

/// Each asmdef's "name" is its file name and its references are known assemblies.
fn check_asmdefs(pkg: &Path) -> Result<Vec<String>, String> {
    let mut problems = Vec::new();
    for dir in ["Runtime", "Editor", "Tests/Editor", "Tests/Runtime"] {
        let d = pkg.join(dir);
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        let asmdefs: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "asmdef"))
            .collect();
        if asmdefs.len() != 1 {
            problems.push(format!("{dir}/ has {} asmdefs, wants 1", asmdefs.len()));
        }
        for a in asmdefs {
            let stem = a
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let text = std::fs::read_to_string(&a).unwrap_or_default();
            if !text.contains(&format!("\"name\": \"{stem}\"")) {
                problems.push(format!("{dir}/{stem}.asmdef: \"name\" is not \"{stem}\""));
            }
            if let Some(refs) = text
                .split("\"references\":")
                .nth(1)
                .and_then(|r| r.split(']').next())
            {
                for r in refs
                    .split(',')
                    .map(|r| r.trim().trim_start_matches('[').trim().trim_matches('"'))
                {
                    if !r.is_empty() && !KNOWN_ASSEMBLIES.contains(&r) {
                        problems.push(format!(
                            "{dir}/{stem}.asmdef references unknown assembly {r}"
                        ));
                    }
                }
            }
        }
    }
    Ok(problems)
}

/// Each of [`PLUGIN_ASSEMBLIES`] lists exactly the Editor and the players of [`PLUGINS`] in
/// `includePlatforms` (an empty list would mean every platform).
fn check_platforms(pkg: &Path) -> Vec<String> {
    let mut want: Vec<&str> = std::iter::once("Editor")
        .chain(PLUGINS.iter().map(|(_, _, player)| *player))
        .collect();
    want.sort_unstable();
    let mut problems = Vec::new();
    for rel in PLUGIN_ASSEMBLIES {
        let asmdef: Option<serde_json::Value> = std::fs::read_to_string(pkg.join(rel))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        let Some(list) = asmdef
            .as_ref()
            .and_then(|v| v.get("includePlatforms"))
            .and_then(|v| v.as_array())
        else {
            problems.push(format!("{rel}: no \"includePlatforms\" list"));
            continue;
        };
        let mut got: Vec<&str> = list.iter().filter_map(|v| v.as_str()).collect();
        got.sort_unstable();
        if got != want {
            problems.push(format!(
                "{rel}: \"includePlatforms\" is {got:?}; it must be {want:?}, the Editor and the players a \
                 plugin ships for (anywhere else [DllImport(\"abtf\")] finds no library)"
            ));
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    fn asmdefs(pkg: &Path, platforms: &str) {
        for rel in PLUGIN_ASSEMBLIES {
            let p = pkg.join(rel);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(
                p,
                format!("{{\"name\": \"x\", \"includePlatforms\": {platforms}}}"),
            )
            .unwrap();
        }
    }

    #[test]
    fn each_shader_requires_its_pipeline_package_and_tags_the_pipeline() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
        let real = root.join("unity-package");
        assert_eq!(check_shaders(&real).unwrap(), Vec::<String>::new());
        let t = tempfile::tempdir().unwrap();
        let dir = t.path().join("Shaders");
        std::fs::create_dir(&dir).unwrap();
        for (name, _) in SHADERS {
            std::fs::copy(real.join("Shaders").join(name), dir.join(name)).unwrap();
        }
        // The HDRP shader without its PackageRequirements, tagged for URP.
        let hdrp = std::fs::read_to_string(dir.join("AbtfHDRP.shader")).unwrap();
        let broken = hdrp
            .replace(
                "PackageRequirements { \"com.unity.render-pipelines.high-definition\" }",
                "",
            )
            .replace("\"HDRenderPipeline\"", "\"UniversalPipeline\"");
        std::fs::write(dir.join("AbtfHDRP.shader"), broken).unwrap();
        std::fs::write(dir.join("Other.shader"), "Shader \"x\" {}").unwrap();
        let p = check_shaders(t.path()).unwrap().join("\n");
        assert!(
            p.contains("AbtfHDRP.shader: its SubShader lacks PackageRequirements"),
            "{p}"
        );
        assert!(p.contains("\"HDRenderPipeline\" } expected"), "{p}");
        assert!(p.contains("Other.shader is not one of"), "{p}");
    }

    #[test]
    fn the_assemblies_that_bind_the_plugin_compile_only_where_a_plugin_ships() {
        let t = tempfile::tempdir().unwrap();
        // Every platform (Unity's default) and a list with iOS: refused, per assembly.
        asmdefs(t.path(), "[]");
        assert_eq!(check_platforms(t.path()).len(), PLUGIN_ASSEMBLIES.len());
        asmdefs(
            t.path(),
            r#"["Editor", "LinuxStandalone64", "WindowsStandalone64", "iOS"]"#,
        );
        let problems = check_platforms(t.path());
        assert_eq!(problems.len(), PLUGIN_ASSEMBLIES.len(), "{problems:?}");
        assert!(problems[0].contains("iOS"), "{problems:?}");
        // The Editor and the two players, in any order.
        asmdefs(
            t.path(),
            r#"["WindowsStandalone64", "Editor", "LinuxStandalone64"]"#,
        );
        assert_eq!(check_platforms(t.path()), Vec::<String>::new());
        // And the package's own asmdefs.
        let pkg = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("..")
            .join(PACKAGE_DIR);
        assert_eq!(check_platforms(&pkg), Vec::<String>::new());
    }
}
