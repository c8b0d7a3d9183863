//! Every shader the package ships through glslang (`glslangValidator -D`: HLSL → SPIR-V, Vulkan 1.1),
//! for its vertex and fragment stages, so syntax and type errors fail the check.
//!
//! - `.shader` files: each `HLSLPROGRAM … ENDHLSL` block is cut out with the SubShader's `HLSLINCLUDE`
//!   blocks in front (what Unity does), entry points from `#pragma vertex/fragment`, its pass's
//!   `LightMode` tag read, and its keyword sets read from every `multi_compile*` / `shader_feature*`
//!   pragma (Unity's built-in shortcuts `multi_compile_fwdbase`, `_fwdadd(_fullshadows)`,
//!   `_shadowcaster`, `_fog` and `_instancing` expanded to the keyword combinations Unity renders
//!   with, [`builtin_sets`]; pragmas inside `#if UNITY_VERSION …` blocks count for the versions the
//!   condition admits, in Unity's encoding, [`unity_version_code`]).
//! - The variants compiled, per Unity version ([`VERSIONS`]): at Unity 6.0 the material (`*_local`)
//!   keyword sets — the combinations the loader can set — with the pipeline's sets at their last
//!   option (shadows, additional lights, Forward+… on): in the test command a covering array of
//!   strength 3 (every choice of options of any three material sets appears in some variant, so a
//!   fault that needs up to three keywords' values to show is compiled; 3 × 2⁶ combinations become
//!   about 30), with `cargo xtask unity-check --all-variants` every combination; plus the material sets
//!   at their first and at their last option with each option of each pipeline set (the other
//!   pipeline sets at their first, then at their last option) — so every combination a Built-in
//!   shortcut produces is compiled. At the other versions: both ends of both, and each option of the
//!   sets that exist only at some versions. A vertex stage is compiled once per distinct set of
//!   keywords it can see (`*_fragment` keywords are invisible to it).
//! - Required passes ([`REQUIRED_PASSES`]): a shader that lacks one (by LightMode) fails the check, and
//!   each lit pass must declare every keyword of native/src/keyword.rs the way it says (`Declared`:
//!   `multi_compile_local_fragment` variants, kept in player builds for materials the loader creates
//!   at run time, or `dynamic_branch_local_fragment` switches, whose uniform bools the check declares).
//! - `ShaderLibrary/AbtfShaderGraph.hlsl`: through tests/unity-shader-standin/shadergraph_harness.hlsl.
//! - Every `ShaderLibrary/*.hlsl` is compiled as part of the above (each is included by at least one
//!   pass; the check fails if one is not).
//!
//! Unity's own includes come from tests/unity-shader-standin (declarations mirroring Unity 2022.3 /
//! URP 14 and Unity 6 / URP 17). Before the Built-in passes are compiled, [`BUILTIN_PROBES`] holds the
//! stand-in's Built-in macros to Unity's definitions for every keyword set compiled; with
//! [`BUILTIN_SHADERS_ENV`] set, the probes and the Built-in variants also run against copies of Unity's
//! own includes. `Packages/com.abtf.unity/...` resolves to the package through a link in a scratch
//! include folder. With [`URP_PACKAGES_ENV`] set, the URP variants also run against copies of Unity's
//! URP + SRP core packages, first made glslang-compilable ([`glslang_patch`]: float/half overload pairs).

use super::scratch;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// The package's name in package.json (its include path prefix).
pub const PACKAGE_NAME: &str = "com.abtf.unity";

/// `UNITY_VERSION` values compiled, in Unity's own encoding ([`unity_version_code`]): 2022.3 (URP 14),
/// 6000.0 LTS (URP 17.0, the full matrix), 6000.1 (URP 17.1, `_CLUSTER_LIGHT_LOOP`) and 6000.3 LTS.
pub const VERSIONS: [(u32, &str); 4] = [
    (202230, "2022.3"),
    (60000000, "6000.0"),
    (60010000, "6000.1"),
    (60030000, "6000.3"),
];
const PRIMARY_VERSION: u32 = 60000000;

/// The `UNITY_VERSION` a Unity release defines (the manual's "Branch based on Unity version",
/// docs.unity3d.com/6000.3/Documentation/Manual/shader-branching-unity-version.html): YYYYMP up to
/// 2023, minor and patch each one digit (2022.3.0 → 202230; a patch above 9 is held at 9 here, the
/// manual says none can be told apart), 6MMMPPPP from Unity 6 on (6000.0.30f1 → 60000030,
/// 6000.2.3 → 60020003): so a test for "6.1 or later" is `>= 60010000`, and `>= 600010` is true on
/// every 6000.0.
pub fn unity_version_code(release: &str) -> Result<u32, String> {
    let bad = || format!("`{release}` is not a Unity version (like 2022.3.62f1 or 6000.0.30f1)");
    let mut parts = release.split('.');
    let major: u32 = parts.next().and_then(|p| p.parse().ok()).ok_or_else(bad)?;
    let minor: u32 = parts.next().and_then(|p| p.parse().ok()).ok_or_else(bad)?;
    let patch: u32 = parts
        .next()
        .map(|p| {
            p.chars()
                .take_while(char::is_ascii_digit)
                .collect::<String>()
        })
        .and_then(|p| p.parse().ok())
        .unwrap_or(0);
    match major {
        2017..=2023 if minor < 10 => Ok(major * 100 + minor * 10 + patch.min(9)),
        6000..=9999 if minor < 1000 && patch < 10000 => {
            Ok((major / 1000) * 10_000_000 + minor * 10_000 + patch)
        }
        _ => Err(bad()),
    }
}

/// Per shader file stem: the LightMode tags it must have, and whether each is a lit pass (which must
/// declare the loader's keywords).
pub const REQUIRED_PASSES: &[(&str, &[(&str, bool)])] = &[
    (
        "AbtfURP",
        &[
            ("UniversalForwardOnly", true),
            ("ShadowCaster", false),
            ("DepthOnly", false),
            ("DepthNormalsOnly", false),
        ],
    ),
    (
        "AbtfHDRP",
        &[
            ("ForwardOnly", true),
            ("DepthForwardOnly", false),
            ("ShadowCaster", false),
            ("MotionVectors", false),
            ("META", false),
            ("SceneSelectionPass", false),
            ("Picking", false),
        ],
    ),
    (
        "AbtfBuiltin",
        &[
            ("ForwardBase", true),
            ("ForwardAdd", true),
            ("ShadowCaster", false),
        ],
    ),
];

/// Loader keywords a pipeline's lit passes do not declare, and why.
const NOT_VARIANTS: &[(&str, &str, &str)] = &[
    (
        "AbtfBuiltin",
        "ABTF_ADDITIONAL_LIGHTS",
        "Built-in enables or disables its ForwardAdd pass instead (Material.SetShaderPassEnabled)",
    ),
    (
        "AbtfHDRP",
        "ABTF_ADDITIONAL_LIGHTS",
        "HDRP's light loop evaluates every light of the tile or cluster (LightLoop.hlsl); a light's \
         layers decide what it reaches",
    ),
];

/// Keyword combinations Unity never renders, per shader: (stem, the keyword dropped, the keyword it
/// cannot be combined with, why). A selected set holding both loses the first (so the rest of the set
/// is still compiled).
pub const UNRENDERED: &[(&str, &str, &str, &str)] = &[(
    "AbtfHDRP",
    "DOTS_INSTANCING_ON",
    "DYNAMICLIGHTMAP_ON",
    "the GPU Resident Drawer and Entities Graphics, which set DOTS_INSTANCING_ON, do not draw renderers \
     with realtime (Enlighten) lightmaps, and HDRP's own code does not compile the pair: \
     BuiltinGIUtilities.hlsl:94-98 (HDRP 17.0.3) passes the dynamic lightmap as a Texture2D where DOTS \
     instancing makes the lightmap parameters texture arrays (EntityLighting.hlsl:204-210)",
)];

/// `set` without the keywords [`UNRENDERED`] drops for `stem`.
fn without_unrendered(stem: &str, mut set: Vec<(bool, String)>) -> Vec<(bool, String)> {
    for (s, drop, with, _) in UNRENDERED {
        if *s == stem && set.iter().any(|(_, k)| k == with) {
            set.retain(|(_, k)| k != drop);
        }
    }
    set
}

/// One keyword set: its options ("" = none of them), whether it is a material (`_local`) set, and
/// whether only the fragment stage sees it.
#[derive(Clone, Debug)]
struct Group {
    options: Vec<String>,
    material: bool,
    fragment_only: bool,
    /// A `dynamic_branch*` pragma: no variants; Unity declares a uniform bool per keyword, which the
    /// check declares in the compiled source ([`extract`]).
    branch: bool,
    /// `#if UNITY_VERSION` conditions around the pragma: (at least, below) bounds.
    since: u32,
    before: u32,
}

#[derive(Clone)]
struct Program {
    /// `<shader file stem>-<n>-<LightMode>`.
    name: String,
    stem: String,
    light_mode: String,
    source: String,
    vertex: String,
    fragment: String,
    groups: Vec<Group>,
}

/// One glslang run.
struct Job {
    program: usize,
    stage: &'static str,
    version: u32,
    keywords: Vec<String>,
    /// Index into the include sets ([`IncludeSet`]; 0: the stand-ins).
    set: usize,
}

/// Where Unity's own includes come from for a glslang run: the stand-ins (always), or a verbatim copy
/// of Unity's files named by an environment variable ([`real_builtin_sets`]).
struct IncludeSet {
    /// What the messages call it ("stand-ins", "builtin_shaders 6000.0.30f1").
    name: String,
    /// Include folders after the package's scratch folder.
    dirs: Vec<PathBuf>,
    /// Further `-D` arguments the real files need under glslang.
    defines: Vec<String>,
    /// The `UNITY_VERSION` of a real copy (None: the stand-ins, compiled at every [`VERSIONS`]).
    version: Option<u32>,
    /// Which shader file stems compile against it (None: all).
    stems: Option<&'static [&'static str]>,
    /// Our stand-ins (tests/unity-shader-standin), not a copy of Unity's files.
    standin: bool,
}

/// The stand-ins' sets: the Built-in and URP stand-ins (tests/unity-shader-standin) and the HDRP ones
/// (tests/unity-shader-standin/hdrp, with their own SRP core, which HDRP's files include differently).
fn standin_sets(standin: &Path) -> Vec<IncludeSet> {
    vec![
        IncludeSet {
            name: "stand-ins".into(),
            dirs: vec![standin.to_path_buf()],
            defines: Vec::new(),
            version: None,
            stems: Some(&["AbtfBuiltin", "AbtfURP", "AbtfShaderGraph"]),
            standin: true,
        },
        IncludeSet {
            name: "HDRP stand-ins".into(),
            dirs: vec![standin.join("hdrp")],
            defines: Vec::new(),
            version: None,
            stems: Some(&["AbtfHDRP"]),
            standin: true,
        },
    ]
}

/// The environment variable naming copies of Unity's Built-in shader includes: `RELEASE@DIR` entries
/// separated like PATH, DIR the folder holding UnityCG.cginc and AutoLight.cginc (a release's
/// `CGIncludes/`, e.g. from Unity's builtin_shaders download or a public copy of it), RELEASE its
/// Unity version (`2022.3.62f1`).
pub const BUILTIN_SHADERS_ENV: &str = "ABTF_UNITY_BUILTIN_SHADERS";

/// glslang and Unity's Built-in includes: HLSLSupport.cginc leaves the HLSLcc precision types
/// (`Texture2D_half`, `sampler2D_float`, …) to Unity's own compiler on Vulkan (it defines them only
/// for other APIs), so they are the plain types here; and glslang cannot assign through the swizzle of
/// a `float1` (UnityCG.cginc's fog coordinate), which HLSL allows, so `float1` is `float`.
/// SHADER_TARGET is the shader's `#pragma target 3.5`.
fn builtin_glslang_defines() -> Vec<String> {
    let mut d = vec!["-DSHADER_TARGET=35".to_owned(), "-Dfloat1=float".to_owned()];
    for t in [
        "Texture2D",
        "Texture2DArray",
        "Texture3D",
        "TextureCube",
        "TextureCubeArray",
        "Texture2DMS",
        "sampler1D",
        "sampler2D",
        "sampler3D",
        "samplerCUBE",
    ] {
        d.push(format!("-D{t}_half={t}"));
        d.push(format!("-D{t}_float={t}"));
    }
    d
}

/// The `RELEASE@DIR` entries of the environment variable `env` (separated like PATH): each release,
/// its `UNITY_VERSION` and its folder, which must hold every file of `required` (else the error says
/// to name `what`).
pub(super) fn release_copies(
    env: &str,
    required: &[&str],
    what: &str,
) -> Result<Vec<(String, u32, PathBuf)>, String> {
    let Some(value) = std::env::var_os(env) else {
        return Ok(Vec::new());
    };
    let mut copies = Vec::new();
    for entry in std::env::split_paths(&value) {
        let text = entry.to_string_lossy().into_owned();
        let (release, dir) = text.split_once('@').ok_or_else(|| {
            format!("{env}: `{text}` is not RELEASE@DIR (like 6000.0.30f1@DIR, DIR {what})")
        })?;
        let version = unity_version_code(release).map_err(|e| format!("{env}: {e}"))?;
        let dir = PathBuf::from(dir);
        if let Some(f) = required.iter().find(|f| !dir.join(f).is_file()) {
            return Err(format!("{env}: {} has no {f} (name {what})", dir.display()));
        }
        copies.push((release.to_owned(), version, dir));
    }
    Ok(copies)
}

/// The copies of Unity's Built-in includes named by [`BUILTIN_SHADERS_ENV`], if any.
fn real_builtin_sets() -> Result<Vec<IncludeSet>, String> {
    let copies = release_copies(
        BUILTIN_SHADERS_ENV,
        &["UnityCG.cginc", "AutoLight.cginc", "HLSLSupport.cginc"],
        "a builtin_shaders CGIncludes folder",
    )?;
    let mut sets = Vec::new();
    for (release, version, dir) in copies {
        sets.push(IncludeSet {
            name: format!("builtin_shaders {release}"),
            dirs: vec![dir],
            defines: builtin_glslang_defines(),
            version: Some(version),
            stems: Some(&["AbtfBuiltin"]),
            standin: false,
        });
    }
    Ok(sets)
}

#[path = "glslang_patch.rs"]
mod glslang_patch;

/// The environment variable naming copies of Unity's URP and SRP core packages: `RELEASE@DIR` entries
/// separated like PATH, DIR the folder holding `com.unity.render-pipelines.core` and
/// `com.unity.render-pipelines.universal` (a project's `Packages/` with both embedded), RELEASE the
/// Unity release they come with (`6000.0.30f1`; they are built into the editor, and one package version
/// ships different files in different editor releases).
pub const URP_PACKAGES_ENV: &str = "ABTF_UNITY_URP_PACKAGES";

/// glslang and Unity's SRP includes (URP, HDRP, SRP core), as Unity's Vulkan path (FXC, then HLSLcc)
/// sees them: SHADER_TARGET is the shader's `#pragma target` (`target`: 35 for URP's 3.5, 45 for HDRP's
/// 4.5); a desktop player (`real` is float); URP 14's
/// API/Vulkan.hlsl declares textures with HLSLcc's precision types (`Texture2D_half`), which are the
/// typed forms here (URP 17's `Texture2D<half4>`); and glslang knows `min16floatN` vectors but not
/// `min16floatNxM` matrices (Common.hlsl's half matrices where `real` is half), which are float
/// matrices here. SHADER_STAGE_VERTEX / SHADER_STAGE_FRAGMENT: [`run_jobs`].
fn srp_glslang_defines(target: u32) -> Vec<String> {
    let mut d = vec![
        format!("-DSHADER_TARGET={target}"),
        "-DSHADER_API_DESKTOP=1".to_owned(),
        "-DABTF_HARNESS_REAL_SRP=1".to_owned(),
    ];
    for t in [
        "Texture2D",
        "Texture2DArray",
        "TextureCube",
        "TextureCubeArray",
        "Texture3D",
        "Texture2DMS",
    ] {
        d.push(format!("-D{t}_half={t}<half4>"));
        d.push(format!("-D{t}_float={t}<float4>"));
    }
    for r in 1..=4 {
        for c in 1..=4 {
            d.push(format!("-Dmin16float{r}x{c}=float{r}x{c}"));
        }
    }
    d
}

/// One kind of SRP copy the checks compile against (URP or HDRP, with SRP core).
struct SrpCopies {
    /// The environment variable naming the copies ([`URP_PACKAGES_ENV`], [`HDRP_PACKAGES_ENV`]).
    env: &'static str,
    /// Files every copy must hold (relative to its `Packages/`).
    required: &'static [&'static str],
    /// What DIR must be, for the error message.
    what: &'static str,
    /// "URP" / "HDRP": the include set's name and its scratch folder (`urp-RELEASE`).
    label: &'static str,
    /// The shaders' `#pragma target` ([`srp_glslang_defines`]).
    target: u32,
    /// The shader file stems that compile against it.
    stems: &'static [&'static str],
}

const URP_COPIES: SrpCopies = SrpCopies {
    env: URP_PACKAGES_ENV,
    required: &[
        "com.unity.render-pipelines.core/ShaderLibrary/Common.hlsl",
        "com.unity.render-pipelines.universal/ShaderLibrary/Core.hlsl",
    ],
    what: "a folder holding the URP and SRP core packages, like a project's Packages/",
    label: "URP",
    target: 35,
    // The Shader Graph file too, through the harness with Unity's own Core.hlsl and Texture.hlsl
    // (ABTF_HARNESS_REAL_SRP).
    stems: &["AbtfURP", "AbtfShaderGraph"],
};

const HDRP_COPIES: SrpCopies = SrpCopies {
    env: HDRP_PACKAGES_ENV,
    required: &[
        "com.unity.render-pipelines.core/ShaderLibrary/Common.hlsl",
        "com.unity.render-pipelines.high-definition/Runtime/Lighting/LightLoop/LightLoop.hlsl",
        "com.unity.render-pipelines.high-definition-config/Runtime/ShaderConfig.cs.hlsl",
    ],
    what:
        "a folder holding the HDRP, HDRP config and SRP core packages, like a project's Packages/",
    label: "HDRP",
    target: 45,
    stems: &["AbtfHDRP"],
};

/// The glslang-compilable copy of the SRP packages of `src` (a `Packages/` folder) in `dst`
/// ([`glslang_patch::patch_tree`]); the list of changes.
fn srp_copy(src: &Path, dst: &Path) -> Result<Vec<String>, String> {
    glslang_patch::patch_tree(src, dst, &|name| {
        name.starts_with("com.unity.render-pipelines.")
    })
}

/// The copies of `kind` named by its environment variable, if any, each patched for glslang into
/// `scratch_dir/<label>-RELEASE/Packages/`.
fn real_srp_sets(scratch_dir: &Path, kind: &SrpCopies) -> Result<Vec<IncludeSet>, String> {
    let mut sets = Vec::new();
    for (release, version, dir) in release_copies(kind.env, kind.required, kind.what)? {
        let root = scratch_dir.join(format!("{}-{release}", kind.label.to_lowercase()));
        let changes = srp_copy(&dir, &root.join("Packages"))?;
        sets.push(IncludeSet {
            name: format!(
                "{} packages {release} (glslang copy: {} changes)",
                kind.label,
                changes.len()
            ),
            dirs: vec![root],
            defines: srp_glslang_defines(kind.target),
            version: Some(version),
            stems: Some(kind.stems),
            standin: false,
        });
    }
    Ok(sets)
}

/// The environment variable naming copies of Unity's HDRP packages: `RELEASE@DIR` entries separated
/// like PATH, DIR the folder holding `com.unity.render-pipelines.core`,
/// `com.unity.render-pipelines.high-definition` and `com.unity.render-pipelines.high-definition-config`
/// (a project's `Packages/` with the three embedded), RELEASE the Unity release they come with.
pub const HDRP_PACKAGES_ENV: &str = "ABTF_UNITY_HDRP_PACKAGES";

/// `cargo xtask unity-glslang-copy SRC DST`: the glslang-compilable copy of the SRP packages in SRC (a
/// project's `Packages/`) that the real-copy checks compile against, written to DST, for compiling a
/// single pass by hand while porting a shader. Prints where the change list is.
pub fn glslang_copy(src: &Path, dst: &Path) -> Result<(), String> {
    if dst.exists() {
        return Err(format!("{} exists: name a new folder", dst.display()));
    }
    let changes = srp_copy(src, dst)?;
    eprintln!(
        "xtask: {} -> {}: {} changes, listed in {}",
        src.display(),
        dst.display(),
        changes.len(),
        dst.join(glslang_patch::CHANGES_FILE).display()
    );
    Ok(())
}

/// Which material keyword combinations [`check`] compiles at the primary version.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coverage {
    /// A covering array of strength 3 (the test command).
    Triples,
    /// Every combination (`cargo xtask unity-check --all-variants`).
    All,
}

pub fn check(root: &Path, pkg: &Path, coverage: Coverage) -> Result<(), String> {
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
    check_required_passes(&programs)?;
    let batcher = srp_batcher_check(pkg)?;
    let harness = std::fs::read_to_string(standin.join("shadergraph_harness.hlsl"))
        .map_err(|e| format!("shadergraph_harness.hlsl: {e}"))?;
    programs.push(Program {
        name: "AbtfShaderGraph".into(),
        stem: "AbtfShaderGraph".into(),
        light_mode: String::new(),
        source: harness,
        vertex: "vert".into(),
        fragment: "frag".into(),
        groups: Vec::new(),
    });

    let mut jobs = Vec::new();
    let mut variants = 0;
    let mut included: BTreeSet<String> = BTreeSet::new();
    // Every include the package ships: each must be compiled by some checked program.
    let mut libs: Vec<String> = std::fs::read_dir(pkg.join("ShaderLibrary"))
        .map_err(|e| format!("ShaderLibrary/: {e}"))?
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.ends_with(".hlsl"))
        .collect();
    libs.sort();
    let mut include_sets = standin_sets(&standin);
    include_sets.extend(real_builtin_sets()?);
    include_sets.extend(real_srp_sets(&dir, &URP_COPIES)?);
    include_sets.extend(real_srp_sets(&dir, &HDRP_COPIES)?);
    // Every stand-in declaration against each copy of Unity's files: the same name, the same number of
    // parameters (super::standin).
    for set in include_sets.iter().filter(|s| !s.standin) {
        let has = |stem: &str| set.stems.is_some_and(|s| s.contains(&stem));
        let ours = if has("AbtfBuiltin") {
            super::standin::declarations(&standin, false, &["cginc"])?
        } else if has("AbtfHDRP") {
            super::standin::declarations(&standin.join("hdrp/Packages"), true, &["hlsl"])?
        } else {
            super::standin::declarations(&standin.join("Packages"), true, &["hlsl"])?
        };
        let mut theirs = BTreeMap::new();
        for d in &set.dirs {
            for (name, arities) in super::standin::declarations(d, true, &["hlsl", "cginc"])? {
                theirs
                    .entry(name)
                    .or_insert_with(BTreeSet::new)
                    .extend(arities);
            }
        }
        let n = super::standin::compare(&set.name, &ours, &theirs)?;
        eprintln!(
            "xtask: {n} stand-in declarations have the parameter counts of {}",
            set.name
        );
    }
    // The stand-ins' Built-in macros against Unity's definitions, and each real copy against the same
    // table (so the table itself is checked wherever a copy is given).
    let mut probed = probe_builtin(&programs, &include_sets[0], PRIMARY_VERSION, &dir)?;
    for set in include_sets.iter().filter(|s| !s.standin) {
        probed += probe_builtin(&programs, set, set.version.unwrap_or(PRIMARY_VERSION), &dir)?;
    }
    // `ABTF_UNITY_SHADER_STEMS=AbtfHDRP,…`: compile only those shaders (porting one; the test command
    // compiles all).
    let only: Option<Vec<String>> = std::env::var("ABTF_UNITY_SHADER_STEMS")
        .ok()
        .map(|v| v.split(',').map(|x| x.trim().to_owned()).collect());
    for (i, p) in programs.iter().enumerate() {
        if only.as_ref().is_some_and(|o| !o.contains(&p.stem)) {
            continue;
        }
        let file = dir.join(format!("{}.hlsl", p.name));
        std::fs::write(&file, &p.source).map_err(|e| format!("{}: {e}", file.display()))?;
        let runs: Vec<(usize, u32)> = include_sets
            .iter()
            .enumerate()
            .filter(|(_, s)| s.stems.is_none_or(|st| st.contains(&p.stem.as_str())))
            .flat_map(|(k, s)| match s.version {
                Some(v) => vec![(k, v)],
                None => VERSIONS.iter().map(|(v, _)| (k, *v)).collect(),
            })
            .collect();
        for (set_index, version) in runs {
            let groups: Vec<&Group> = p
                .groups
                .iter()
                .filter(|g| g.since <= version && version < g.before)
                .collect();
            let full = version == PRIMARY_VERSION || include_sets[set_index].version.is_some();
            let mut sets: Vec<Vec<(bool, String)>> =
                variant_selection(&groups, full.then_some(coverage))
                    .into_iter()
                    .map(|set| without_unrendered(&p.stem, set))
                    .collect();
            let mut seen_sets = BTreeSet::new();
            sets.retain(|set| seen_sets.insert(set.clone()));
            variants += sets.len();
            let mut vertex_seen = BTreeSet::new();
            for set in sets {
                let vertex_keys: Vec<String> = set
                    .iter()
                    .filter(|(frag, _)| !*frag)
                    .map(|(_, k)| k.clone())
                    .collect();
                if vertex_seen.insert(vertex_keys.clone()) {
                    jobs.push(Job {
                        program: i,
                        stage: "vert",
                        version,
                        keywords: vertex_keys,
                        set: set_index,
                    });
                }
                jobs.push(Job {
                    program: i,
                    stage: "frag",
                    version,
                    keywords: set.into_iter().map(|(_, k)| k).collect(),
                    set: set_index,
                });
            }
        }
        // Which of the shipped includes this program pulled in.
        for lib in &libs {
            if includes(&p.source, lib, &pkg.join("ShaderLibrary")) {
                included.insert(lib.to_owned());
            }
        }
    }
    let compiles = run_jobs(&jobs, &programs, &include_sets, &dir, &inc, pkg)?;
    for lib in &libs {
        if only.is_none() && !included.contains(lib) {
            return Err(format!(
                "ShaderLibrary/{lib} is shipped but no checked shader includes it (add it to a pass \
                 or to the harness)"
            ));
        }
    }
    let mut per_pass: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for p in &programs[..programs.len() - 1] {
        per_pass
            .entry(p.stem.clone())
            .or_default()
            .push(p.light_mode.clone());
    }
    for (stem, passes) in &per_pass {
        eprintln!("xtask: {stem}.shader passes: {}", passes.join(", "));
    }
    eprintln!("xtask: SRP Batcher layout: {batcher}");
    eprintln!(
        "xtask: Built-in macro probes: {probed} keyword sets × {} probes agree with Unity's definitions",
        BUILTIN_PROBES.len()
    );
    for (k, set) in include_sets.iter().enumerate() {
        let n = jobs.iter().filter(|j| j.set == k).count();
        if n > 0 {
            eprintln!("xtask: {n} glslang compiles against the {}", set.name);
        }
    }
    if include_sets.iter().all(|s| s.standin) {
        eprintln!(
            "xtask: against the stand-ins only (set {BUILTIN_SHADERS_ENV}=RELEASE@CGIncludes-DIR and \
             {URP_PACKAGES_ENV} / {HDRP_PACKAGES_ENV}=RELEASE@Packages-DIR to compile against \
             Unity's own files too)"
        );
    }
    eprintln!(
        "xtask: shaders: {shader_files} .shader files ({} programs) + the Shader Graph file, {} \
         ShaderLibrary includes; {variants} variants over Unity {}; {} glslang jobs passed ({} \
         distinct programs compiled, {} the same as one of them after preprocessing)",
        programs.len() - 1,
        libs.len(),
        VERSIONS.map(|v| v.1).join(" / "),
        compiles.compiled + compiles.same,
        compiles.compiled,
        compiles.same
    );
    // The fit's Lit materials' names against the same copies of Unity's files.
    super::lit_names::check(pkg)?;
    Ok(())
}

/// Option choices (one index per factor, `levels[i]` options for factor i) such that every choice of
/// options of any `strength` factors appears in at least one of them: greedy (each step takes the
/// first combination, in lexicographic order, that covers the most uncovered tuples), so the same
/// factors always give the same array. Fewer factors than `strength`: every combination.
fn covering_array(levels: &[usize], strength: usize) -> Vec<Vec<usize>> {
    let mut every: Vec<Vec<usize>> = vec![Vec::new()];
    for &l in levels {
        every = every
            .into_iter()
            .flat_map(|c| {
                (0..l).map(move |o| {
                    let mut c = c.clone();
                    c.push(o);
                    c
                })
            })
            .collect();
    }
    if levels.len() <= strength {
        return every;
    }
    // The factor subsets of size `strength`.
    let mut subsets: Vec<Vec<usize>> = vec![Vec::new()];
    for _ in 0..strength {
        subsets = subsets
            .into_iter()
            .flat_map(|s| {
                let from = s.last().map_or(0, |&l| l + 1);
                (from..levels.len()).map(move |f| {
                    let mut s = s.clone();
                    s.push(f);
                    s
                })
            })
            .collect();
    }
    let tuples = |c: &[usize]| -> Vec<(usize, Vec<usize>)> {
        subsets
            .iter()
            .enumerate()
            .map(|(k, s)| (k, s.iter().map(|&f| c[f]).collect()))
            .collect()
    };
    let mut uncovered: BTreeSet<(usize, Vec<usize>)> =
        every.iter().flat_map(|c| tuples(c)).collect();
    let mut out = Vec::new();
    while !uncovered.is_empty() {
        let best = every
            .iter()
            .max_by_key(|c| {
                // max_by_key keeps the last maximum: rank earlier combinations higher on ties.
                let gain = tuples(c).iter().filter(|t| uncovered.contains(*t)).count();
                (gain, std::cmp::Reverse(c.to_vec()))
            })
            .expect("there is a combination")
            .clone();
        for t in tuples(&best) {
            uncovered.remove(&t);
        }
        out.push(best);
    }
    out
}

/// The keyword sets to compile: each a list of (fragment-only, keyword). `full`: the primary
/// version's material combinations (module docs).
fn variant_selection(groups: &[&Group], full: Option<Coverage>) -> Vec<Vec<(bool, String)>> {
    let (material, pipeline): (Vec<&Group>, Vec<&Group>) = groups
        .iter()
        .filter(|g| !g.branch)
        .partition(|g| g.material);
    let ends = |gs: &[&Group]| -> Vec<Vec<usize>> {
        let first = vec![0; gs.len()];
        let last: Vec<usize> = gs.iter().map(|g| g.options.len() - 1).collect();
        if first == last {
            vec![first]
        } else {
            vec![first, last]
        }
    };
    let all = |gs: &[&Group]| -> Vec<Vec<usize>> {
        let mut out = vec![Vec::new()];
        for g in gs {
            out = out
                .into_iter()
                .flat_map(|c| {
                    (0..g.options.len()).map(move |o| {
                        let mut c = c.clone();
                        c.push(o);
                        c
                    })
                })
                .collect();
        }
        out
    };
    // The pipeline sets one at a time: each option of each set, the others at their first and at
    // their last option (the full product of URP's sets is hundreds of combinations per material set).
    let one_at_a_time = |gs: &[&Group]| -> Vec<Vec<usize>> {
        let mut out = Vec::new();
        for base in ends(gs) {
            out.push(base.clone());
            for (i, g) in gs.iter().enumerate() {
                for o in 0..g.options.len() {
                    let mut c = base.clone();
                    c[i] = o;
                    out.push(c);
                }
            }
        }
        out
    };
    let mut picks: BTreeSet<(Vec<usize>, Vec<usize>)> = BTreeSet::new();
    if let Some(coverage) = full {
        // The material combinations (what the loader can set) with the pipeline's sets at their
        // last option (shadows, additional lights, Forward+ and soft shadows all on: the most code).
        let last: Vec<usize> = pipeline.iter().map(|g| g.options.len() - 1).collect();
        let combinations = match coverage {
            Coverage::All => all(&material),
            Coverage::Triples => covering_array(
                &material.iter().map(|g| g.options.len()).collect::<Vec<_>>(),
                3,
            ),
        };
        for m in combinations {
            picks.insert((m, last.clone()));
        }
    }
    if full.is_some() {
        // Every option of every pipeline set (the others at their first, then at their last option)
        // with the material sets at both ends: every pipeline option meets every on/off material
        // keyword both ways.
        for m in ends(&material) {
            for p in one_at_a_time(&pipeline) {
                picks.insert((m.clone(), p));
            }
        }
    } else {
        // Another version: the ends of both, and each option of the sets that exist only at some
        // versions (the version's own keywords: Forward+'s name, soft shadow quality …) with the
        // material sets at their first options. The rest is the primary version's code.
        let material_ends = ends(&material);
        for m in &material_ends {
            for p in ends(&pipeline) {
                picks.insert((m.clone(), p));
            }
        }
        for base in ends(&pipeline) {
            for (i, g) in pipeline.iter().enumerate() {
                if g.since == 0 && g.before == u32::MAX {
                    continue;
                }
                for o in 0..g.options.len() {
                    let mut c = base.clone();
                    c[i] = o;
                    picks.insert((material_ends[0].clone(), c));
                }
            }
        }
    }
    picks
        .into_iter()
        .map(|(m, p)| {
            let mut set = Vec::new();
            for (g, o) in material.iter().zip(&m).chain(pipeline.iter().zip(&p)) {
                // A built-in shortcut's option may be several keywords ("SPOT SHADOWS_DEPTH").
                for k in g.options[*o].split_whitespace() {
                    set.push((g.fragment_only, k.to_owned()));
                }
            }
            set
        })
        .collect()
}

/// A Built-in keyword set, for the probes' rules.
struct Keys<'a>(&'a [String]);

impl Keys<'_> {
    fn has(&self, k: &str) -> bool {
        self.0.iter().any(|x| x == k)
    }
}

/// One fact about Unity's Built-in includes for a keyword set: `expr` (a macro use, or `#ifdef NAME`
/// for "NAME is defined") expands to text containing `needle` exactly when `when` holds.
struct Probe {
    expr: &'static str,
    needle: &'static str,
    when: fn(&Keys) -> bool,
    /// Where Unity says so (builtin_shaders 2022.3.62f1 and 6000.0.30f1: the same lines).
    cite: &'static str,
}

/// The Built-in macros the package's shaders rely on, as Unity's files define them. The stand-ins
/// (tests/unity-shader-standin) must agree for every keyword set the variant model produces, and so
/// must a real copy when one is given ([`BUILTIN_SHADERS_ENV`]).
const BUILTIN_PROBES: &[Probe] = &[
    Probe {
        expr: "#ifdef SHADOW_COORDS",
        needle: "ABTF_YES",
        // Defined for screen-space, spot depth and cube shadows and for none; not for SHADOWS_DEPTH
        // without SPOT (the ShadowCaster's directional/spot depth variant).
        when: |k| {
            k.has("SHADOWS_SCREEN")
                || k.has("SHADOWS_CUBE")
                || k.has("SPOT")
                || !k.has("SHADOWS_DEPTH")
        },
        cite: "AutoLight.cginc:53, 241, 249, 258",
    },
    Probe {
        expr: "SHADOW_COORDS(4)",
        needle: "_ShadowCoord",
        when: |k| {
            k.has("SHADOWS_SCREEN")
                || k.has("SHADOWS_CUBE")
                || (k.has("SHADOWS_DEPTH") && k.has("SPOT"))
        },
        cite: "AutoLight.cginc:53, 241, 249",
    },
    Probe {
        expr: "UNITY_SHADOW_COORDS(4)",
        needle: "_ShadowCoord",
        // Every branch declares it, whatever the keywords.
        when: |_| true,
        cite: "AutoLight.cginc:125–142",
    },
    Probe {
        expr: "UNITY_TRANSFER_SHADOW(o, v.texcoord1)",
        needle: "unity_LightmapST",
        // The lightmap uv goes into _ShadowCoord for the baked occlusion, except where the base pass
        // blends baked shadows in its GI code.
        when: |k| k.has("SHADOWS_SHADOWMASK") && !(k.has("SHADOWS_SCREEN") && k.has("LIGHTMAP_ON")),
        cite: "AutoLight.cginc:125–144",
    },
    Probe {
        expr: "#ifdef HANDLE_SHADOWS_BLENDING_IN_GI",
        needle: "ABTF_YES",
        when: |k| k.has("SHADOWS_SCREEN") && k.has("LIGHTMAP_ON"),
        cite: "UnityShadowLibrary.cginc:7–9",
    },
    Probe {
        expr: "#ifdef UNITY_LIGHT_ATTENUATION",
        needle: "ABTF_YES",
        when: |_| true,
        cite: "AutoLight.cginc:14–16, 168–231",
    },
    Probe {
        expr: "UNITY_SHADOW_ATTENUATION(i, w)",
        needle: "UnityComputeForwardShadows",
        // The 5.6+ function (realtime × baked) everywhere but where the GI code blends.
        when: |k| !(k.has("SHADOWS_SCREEN") && k.has("LIGHTMAP_ON")),
        cite: "AutoLight.cginc:125–166",
    },
    Probe {
        expr: "UNITY_FOG_COORDS(5)",
        needle: "fogCoord",
        when: |k| k.has("FOG_LINEAR") || k.has("FOG_EXP") || k.has("FOG_EXP2"),
        cite: "UnityCG.cginc:1052–1071",
    },
    Probe {
        expr: "V2F_SHADOW_CASTER",
        needle: "vec",
        // The distance vector of a point light's cube exists only without depth cube maps, and Vulkan
        // has them (SHADOWS_CUBE_IN_DEPTH_TEX): never on the API these checks compile for.
        when: |_| false,
        cite: "UnityCG.cginc:48–51, 962–985",
    },
    Probe {
        expr: "UNITY_VERTEX_INPUT_INSTANCE_ID",
        needle: "SV_InstanceID",
        // GPU instancing, and single-pass instanced stereo (which draws both eyes as instances;
        // HLSLSupport.cginc:28–29 on Vulkan).
        when: |k| k.has("INSTANCING_ON") || k.has("STEREO_INSTANCING_ON"),
        cite: "UnityInstancing.cginc:59–62, 95–106",
    },
];

/// Runs [`BUILTIN_PROBES`] through glslang's preprocessor against `set` for every keyword set of the
/// Built-in shader's pipeline (Unity) keywords the variant selection compiles; returns how many sets it checked.
fn probe_builtin(
    programs: &[Program],
    set: &IncludeSet,
    version: u32,
    dir: &Path,
) -> Result<usize, String> {
    // A copy of other includes (URP's) has no Built-in macros.
    if set.stems.is_some_and(|s| !s.contains(&"AbtfBuiltin")) {
        return Ok(0);
    }
    let mut source = String::from(
        "#include \"UnityCG.cginc\"\n#include \"UnityLightingCommon.cginc\"\n#include \"AutoLight.cginc\"\n",
    );
    for (n, p) in BUILTIN_PROBES.iter().enumerate() {
        match p.expr.strip_prefix("#ifdef ") {
            Some(name) => source.push_str(&format!(
                "#ifdef {name}\nABTF_PROBE_{n}_BEGIN ABTF_YES ABTF_PROBE_{n}_END\n#endif\n"
            )),
            None => source.push_str(&format!(
                "ABTF_PROBE_{n}_BEGIN {} ABTF_PROBE_{n}_END\n",
                p.expr
            )),
        }
    }
    let file = dir.join("builtin_probes.hlsl");
    std::fs::write(&file, &source).map_err(|e| format!("{}: {e}", file.display()))?;
    let mut keyword_sets: BTreeSet<Vec<String>> = BTreeSet::new();
    for p in programs.iter().filter(|p| p.stem == "AbtfBuiltin") {
        let groups: Vec<&Group> = p
            .groups
            .iter()
            .filter(|g| !g.material && g.since <= version && version < g.before)
            .collect();
        for s in variant_selection(&groups, Some(Coverage::Triples)) {
            let mut keys: Vec<String> = s.into_iter().map(|(_, k)| k).collect();
            keys.sort();
            keyword_sets.insert(keys);
        }
    }
    let mut problems = Vec::new();
    for keys in &keyword_sets {
        let mut cmd = Command::new("glslangValidator");
        cmd.args(["-E", "-D", "-S", "frag", "-e", "main"]);
        for d in &set.dirs {
            cmd.arg(format!("-I{}", d.display()));
        }
        cmd.arg("-DSHADER_API_VULKAN=1")
            .arg(format!("-DUNITY_VERSION={version}"))
            .args(&set.defines);
        for k in keys {
            cmd.arg(format!("-D{k}=1"));
        }
        cmd.arg(&file);
        let out = cmd
            .output()
            .map_err(|e| format!("cannot start glslangValidator: {e}"))?;
        let text = String::from_utf8_lossy(&out.stdout);
        if !out.status.success() {
            return Err(format!(
                "the Built-in probes do not preprocess against the {} ({keys:?}):\n{text}{}",
                set.name,
                String::from_utf8_lossy(&out.stderr)
            ));
        }
        for (n, p) in BUILTIN_PROBES.iter().enumerate() {
            let expansion = text
                .split(&format!("ABTF_PROBE_{n}_BEGIN"))
                .nth(1)
                .and_then(|r| r.split(&format!("ABTF_PROBE_{n}_END")).next())
                .unwrap_or("");
            let got = expansion.contains(p.needle);
            let want = (p.when)(&Keys(keys));
            if got != want {
                problems.push(format!(
                    "{}: `{}` {} `{}` for {keys:?}, where Unity's {} {} (expanded: `{}`)",
                    set.name,
                    p.expr,
                    if got { "gives" } else { "does not give" },
                    p.needle,
                    p.cite,
                    if want { "does" } else { "does not" },
                    expansion.trim()
                ));
            }
        }
    }
    if problems.is_empty() {
        Ok(keyword_sets.len())
    } else {
        Err(format!(
            "the Built-in macros differ from Unity's definitions:\n  {}",
            problems.join("\n  ")
        ))
    }
}

/// What [`run_jobs`] did: every job passed, `compiled` of them through a whole glslang compile and the
/// rest identical, after preprocessing, to one of those.
struct Compiles {
    compiled: usize,
    same: usize,
}

/// A program as glslang compiles it: its preprocessed text without Unity's own `#pragma` lines (a
/// keyword list, the entry points, the target: Unity's compiler reads them, glslang's code
/// generation does not), with the stage and the entry point. Two jobs with the same key give the
/// same SPIR-V, so one compile answers for both. `pack_matrix` changes code and is kept.
fn compile_key(stage: &str, entry: &str, preprocessed: &[u8]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    (stage, entry).hash(&mut h);
    for line in preprocessed.split(|&b| b == b'\n') {
        let t = line.trim_ascii_start();
        if t.starts_with(b"#pragma") && !t.windows(11).any(|w| w == b"pack_matrix") {
            continue;
        }
        line.hash(&mut h);
    }
    h.finish()
}

/// Runs every job on all cores; the first failure stops the rest. Each job is preprocessed first
/// (`glslangValidator -E`, a fifth of a compile) and compiled only if no earlier job had the same
/// program ([`compile_key`]): the Unity versions and many keyword sets differ only in `#pragma` lines.
fn run_jobs(
    jobs: &[Job],
    programs: &[Program],
    sets: &[IncludeSet],
    dir: &Path,
    inc: &Path,
    pkg: &Path,
) -> Result<Compiles, String> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let same = AtomicUsize::new(0);
    let seen: Mutex<std::collections::HashSet<u64>> = Mutex::new(Default::default());
    let failed = AtomicBool::new(false);
    let errors = Mutex::new(Vec::new());
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    eprintln!(
        "xtask: {} glslang compiles on {threads} threads",
        jobs.len()
    );
    let library = pkg.join("ShaderLibrary");
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= jobs.len() || failed.load(Ordering::Relaxed) {
                    return;
                }
                let job = &jobs[i];
                let p = &programs[job.program];
                let entry = if job.stage == "vert" {
                    &p.vertex
                } else {
                    &p.fragment
                };
                let file: PathBuf = dir.join(format!("{}.hlsl", p.name));
                let spv = dir.join(format!("job{i}.spv"));
                let set = &sets[job.set];
                // The include paths and defines of this job (what preprocessing depends on).
                let inputs = |cmd: &mut Command| {
                    cmd.arg(format!("-I{}", inc.display()));
                    for d in &set.dirs {
                        cmd.arg(format!("-I{}", d.display()));
                    }
                    cmd.arg(format!("-I{}", library.display()))
                        .arg("-DSHADER_API_VULKAN=1")
                        .arg(format!("-DUNITY_VERSION={}", job.version))
                        // Unity's, per stage (UnityInstancing's stereo eye index, HLSLSupport's and
                        // SRP Common.hlsl's framebuffer inputs test them).
                        .arg(if job.stage == "vert" {
                            "-DSHADER_STAGE_VERTEX=1"
                        } else {
                            "-DSHADER_STAGE_FRAGMENT=1"
                        })
                        .args(&set.defines);
                    for k in &job.keywords {
                        cmd.arg(format!("-D{k}=1"));
                    }
                    cmd.arg(&file);
                };
                let mut pre = Command::new("glslangValidator");
                pre.args(["-D", "-E", "-S", job.stage, "-e", entry]);
                inputs(&mut pre);
                // A program that does not preprocess is compiled anyway, for glslang's own error.
                if let Ok(out) = pre.output() {
                    if out.status.success()
                        && !seen
                            .lock()
                            .unwrap()
                            .insert(compile_key(job.stage, entry, &out.stdout))
                    {
                        same.fetch_add(1, Ordering::Relaxed);
                        continue;
                    }
                }
                let mut cmd = Command::new("glslangValidator");
                cmd.args([
                    "-D",
                    "-V",
                    "--target-env",
                    "vulkan1.1",
                    "-S",
                    job.stage,
                    "-e",
                    entry,
                ]);
                inputs(&mut cmd);
                cmd.arg("-o").arg(&spv);
                match cmd.output() {
                    Ok(out) if out.status.success() => {
                        let _ = std::fs::remove_file(&spv);
                        done.fetch_add(1, Ordering::Relaxed);
                    }
                    Ok(out) => {
                        failed.store(true, Ordering::Relaxed);
                        errors.lock().unwrap().push(format!(
                            "{} ({}, UNITY_VERSION {}, against the {}, keywords {:?}) does not \
                             compile:\n{:?}\n{}{}",
                            p.name,
                            job.stage,
                            job.version,
                            set.name,
                            job.keywords,
                            cmd,
                            String::from_utf8_lossy(&out.stdout),
                            String::from_utf8_lossy(&out.stderr)
                        ));
                    }
                    Err(e) => {
                        failed.store(true, Ordering::Relaxed);
                        errors
                            .lock()
                            .unwrap()
                            .push(format!("cannot start glslangValidator: {e}"));
                    }
                }
            });
        }
    });
    let errors = errors.into_inner().unwrap();
    if let Some(e) = errors.into_iter().next() {
        return Err(e);
    }
    Ok(Compiles {
        compiled: done.into_inner(),
        same: same.into_inner(),
    })
}

/// Every required pass is present; each lit pass declares every loader keyword as keyword.rs says.
fn check_required_passes(programs: &[Program]) -> Result<(), String> {
    let mut problems = Vec::new();
    for (stem, passes) in REQUIRED_PASSES {
        let of_shader: Vec<&Program> = programs.iter().filter(|p| p.stem == *stem).collect();
        if of_shader.is_empty() {
            problems.push(format!("Shaders/{stem}.shader is missing"));
            continue;
        }
        for (mode, lit) in passes.iter() {
            let Some(p) = of_shader.iter().find(|p| p.light_mode == *mode) else {
                problems.push(format!(
                    "Shaders/{stem}.shader has no pass with \"LightMode\" = \"{mode}\""
                ));
                continue;
            };
            if !lit {
                continue;
            }
            for k in abtf::keyword::ALL.iter() {
                if NOT_VARIANTS
                    .iter()
                    .any(|(s, n, _)| s == stem && *n == k.name)
                {
                    continue;
                }
                match p
                    .groups
                    .iter()
                    .find(|g| g.options.iter().any(|o| o == k.name))
                {
                    None => problems.push(format!(
                        "{} ({mode}) does not declare the loader keyword {}",
                        p.name, k.name
                    )),
                    Some(g) if !g.material || !g.fragment_only => problems.push(format!(
                        "{} ({mode}): {} must be a material keyword ({})",
                        p.name,
                        k.name,
                        k.declared.pragma()
                    )),
                    Some(g) if g.branch != (k.declared == abtf::keyword::Declared::Branch) => {
                        problems.push(format!(
                            "{} ({mode}): {} is declared as a {}, native/src/keyword.rs says {}",
                            p.name,
                            k.name,
                            if g.branch {
                                "dynamic branch"
                            } else {
                                "variant"
                            },
                            k.declared.pragma()
                        ))
                    }
                    _ => {}
                }
            }
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!("shader passes:\n  {}", problems.join("\n  ")))
    }
}

/// The keyword sets a Unity built-in `multi_compile_*` shortcut declares, or `None` for an ordinary
/// pragma; `skip` are the pragma's further words (Unity's `nolightmap`, `novertexlight`, …; an unknown
/// one is an error, so the model never silently compiles less than Unity would).
///
/// Keywords: the manual's "Add built-in keyword sets" table (SL-MultipleProgramVariants-shortcuts,
/// 2022.3 and 6000.0). Combinations: a shortcut is one keyword set here whose options are the
/// combinations Unity renders with — the light's type with the shadow kind that type uses (a
/// directional light screen-space shadows, a spot light a depth map, a point light a cube; soft only
/// with a shadow), lightmapped or light-probe lit (DIRLIGHTMAP_COMBINED only with a lightmap,
/// LIGHTPROBE_SH and VERTEXLIGHT_ON only without one) and the mixed-lighting keywords
/// SHADOWS_SHADOWMASK / LIGHTMAP_SHADOW_MIXING in every combination (shadowmask, distance
/// shadowmask, subtractive, baked indirect). The order puts the most code last (the variant selection's "last
/// option").
fn builtin_sets(kind: &str, skip: &[&str]) -> Result<Option<Vec<Vec<String>>>, String> {
    const SKIPS: [&str; 6] = [
        "nolightmap",
        "nodirlightmap",
        "nodynlightmap",
        "novertexlight",
        "noshadowmask",
        "noshadow",
    ];
    const SHORTCUTS: [&str; 6] = [
        "multi_compile_fwdbase",
        "multi_compile_fwdadd",
        "multi_compile_fwdadd_fullshadows",
        "multi_compile_shadowcaster",
        "multi_compile_fog",
        "multi_compile_instancing",
    ];
    if !SHORTCUTS.contains(&kind) {
        return Ok(None);
    }
    if let Some(bad) = skip.iter().find(|w| !SKIPS.contains(w)) {
        return Err(format!(
            "#pragma {kind} {bad}: the variant model does not know `{bad}` (known: {})",
            SKIPS.join(", ")
        ));
    }
    let has = |w: &str| !skip.contains(&w);
    // Every subset (in order) of the mixed-lighting keywords.
    let mixing: Vec<Vec<&str>> = if has("noshadowmask") {
        vec![
            vec![],
            vec!["LIGHTMAP_SHADOW_MIXING"],
            vec!["SHADOWS_SHADOWMASK"],
            vec!["SHADOWS_SHADOWMASK", "LIGHTMAP_SHADOW_MIXING"],
        ]
    } else {
        vec![vec![], vec!["LIGHTMAP_SHADOW_MIXING"]]
    };
    let join = |parts: &[&[&str]]| -> String {
        parts
            .iter()
            .flat_map(|p| p.iter().copied())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let sets = match kind {
        "multi_compile_fwdbase" => {
            // The object's GI: light probes (with or without vertex lights) or lightmaps.
            let mut gi: Vec<Vec<&str>> = vec![vec![], vec!["LIGHTPROBE_SH"]];
            if has("novertexlight") {
                gi.push(vec!["VERTEXLIGHT_ON"]);
                gi.push(vec!["LIGHTPROBE_SH", "VERTEXLIGHT_ON"]);
            }
            let mut maps: Vec<Vec<&str>> = Vec::new();
            if has("nolightmap") {
                maps.push(vec!["LIGHTMAP_ON"]);
            }
            if has("nodynlightmap") {
                maps.push(vec!["DYNAMICLIGHTMAP_ON"]);
            }
            if has("nolightmap") && has("nodynlightmap") {
                maps.push(vec!["LIGHTMAP_ON", "DYNAMICLIGHTMAP_ON"]);
            }
            if has("nodirlightmap") {
                let directional: Vec<Vec<&str>> = maps
                    .iter()
                    .map(|m| [m.as_slice(), &["DIRLIGHTMAP_COMBINED"]].concat())
                    .collect();
                maps.extend(directional);
            }
            gi.extend(maps);
            let shadows: Vec<Vec<&str>> = if has("noshadow") {
                vec![vec![], vec!["SHADOWS_SCREEN"]]
            } else {
                vec![vec![]]
            };
            let mut options = Vec::new();
            for g in &gi {
                for sh in &shadows {
                    for m in &mixing {
                        options.push(join(&[&["DIRECTIONAL"], g, sh, m]));
                    }
                }
            }
            vec![options]
        }
        "multi_compile_fwdadd" | "multi_compile_fwdadd_fullshadows" => {
            let full = kind == "multi_compile_fwdadd_fullshadows";
            let lights: [(&str, &str); 5] = [
                ("POINT", "SHADOWS_CUBE"),
                ("DIRECTIONAL", "SHADOWS_SCREEN"),
                ("SPOT", "SHADOWS_DEPTH"),
                ("POINT_COOKIE", "SHADOWS_CUBE"),
                ("DIRECTIONAL_COOKIE", "SHADOWS_SCREEN"),
            ];
            let mut options = Vec::new();
            for (light, shadow) in lights {
                options.push(light.to_owned());
                if full {
                    for m in &mixing {
                        if !m.is_empty() {
                            options.push(join(&[&[light], m]));
                        }
                        if has("noshadow") {
                            for soft in [&[][..], &["SHADOWS_SOFT"][..]] {
                                options.push(join(&[&[light, shadow], soft, m]));
                            }
                        }
                    }
                }
            }
            vec![options]
        }
        "multi_compile_shadowcaster" => {
            vec![vec!["SHADOWS_DEPTH".to_owned(), "SHADOWS_CUBE".to_owned()]]
        }
        "multi_compile_fog" => vec![["", "FOG_LINEAR", "FOG_EXP", "FOG_EXP2"]
            .map(str::to_owned)
            .to_vec()],
        "multi_compile_instancing" => vec![vec![String::new(), "INSTANCING_ON".to_owned()]],
        _ => return Ok(None),
    };
    Ok(Some(sets))
}

/// The keyword sets of a program's source, with the `#if UNITY_VERSION` bounds around each pragma.
fn keyword_groups(source: &str, what: &str) -> Result<Vec<Group>, String> {
    // Each open #if: Some((since, before)) for a UNITY_VERSION test (the versions it admits), None
    // otherwise (not evaluated: its pragmas count for every version).
    let mut stack: Vec<Option<(u32, u32)>> = Vec::new();
    let mut groups = Vec::new();
    for line in source.lines() {
        let l = line.trim();
        let mut w = l.split_whitespace();
        match w.next() {
            Some("#if") | Some("#ifdef") | Some("#ifndef") => {
                let rest: Vec<&str> = w.collect();
                let bound = match rest.as_slice() {
                    ["UNITY_VERSION", ">=", n] => n.parse().ok().map(|n| (n, u32::MAX)),
                    ["UNITY_VERSION", "<", n] => n.parse().ok().map(|n| (0, n)),
                    _ => None,
                };
                stack.push(bound);
            }
            Some("#else") => {
                if let Some(top) = stack.last_mut() {
                    *top = top.map(|(s, b)| if b == u32::MAX { (0, s) } else { (b, u32::MAX) });
                }
            }
            Some("#elif") if stack.last().is_some_and(|t| t.is_some()) => {
                return Err(format!(
                    "{what}: #elif after #if UNITY_VERSION is not understood"
                ));
            }
            Some("#endif") => {
                stack.pop();
            }
            Some("#pragma") => {
                let kind = w.next().unwrap_or("");
                let (since, before) = stack
                    .iter()
                    .flatten()
                    .fold((0, u32::MAX), |(s, b), (s2, b2)| (s.max(*s2), b.min(*b2)));
                let base = kind
                    .trim_end_matches("_fragment")
                    .trim_end_matches("_vertex");
                let fragment_only = kind.ends_with("_fragment");
                let words: Vec<&str> = w.clone().collect();
                if let Some(sets) =
                    builtin_sets(kind, &words).map_err(|e| format!("{what}: {e}"))?
                {
                    for set in sets {
                        groups.push(Group {
                            options: set,
                            material: false,
                            fragment_only: false,
                            branch: false,
                            since,
                            before,
                        });
                    }
                    continue;
                }
                let material = base.ends_with("_local");
                let base = base.trim_end_matches("_local");
                if base != "multi_compile" && base != "shader_feature" && base != "dynamic_branch" {
                    continue;
                }
                let mut options: Vec<String> = w
                    .map(|k| {
                        if k.chars().all(|c| c == '_') {
                            String::new()
                        } else {
                            k.to_owned()
                        }
                    })
                    .collect();
                if base != "multi_compile" && options.len() == 1 {
                    options.insert(0, String::new()); // one keyword: off or on
                }
                if options.is_empty() {
                    return Err(format!("{what}: `{l}` declares no keyword"));
                }
                groups.push(Group {
                    options,
                    material,
                    fragment_only,
                    branch: base == "dynamic_branch",
                    since,
                    before,
                });
            }
            _ => {}
        }
    }
    Ok(groups)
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

/// The programs of a `.shader` file, each with its SubShader's HLSLINCLUDE text in front and its
/// pass's LightMode.
fn extract(path: &Path) -> Result<Vec<Program>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    // A keyword counts where it begins its line (not inside a comment that names it).
    let block = |start: &str, from: usize| -> Option<(usize, usize, usize)> {
        let mut s = text[from..].find(start)? + from;
        loop {
            let line = text[..s].rfind('\n').map_or(0, |i| i + 1);
            if text[line..s].trim().is_empty() {
                break;
            }
            s = text[s + start.len()..].find(start)? + s + start.len();
        }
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
            (_, Some((ps, b, e))) => {
                // The pass's tags sit between the previous block and this one.
                let light_mode = text[at..ps]
                    .rsplit("\"LightMode\"")
                    .next()
                    .filter(|_| text[at..ps].contains("\"LightMode\""))
                    .and_then(|r| r.split('"').nth(1))
                    .unwrap_or("")
                    .to_owned();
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
                let vertex = pragma("vertex").ok_or_else(|| {
                    format!("{}: a program without #pragma vertex", path.display())
                })?;
                let fragment = pragma("fragment").ok_or_else(|| {
                    format!("{}: a program without #pragma fragment", path.display())
                })?;
                let name = format!("{stem}-{}-{light_mode}", programs.len());
                let mut groups = keyword_groups(&source, &name)?;
                // Single-pass instanced XR: Unity compiles every shader's passes with and without
                // STEREO_INSTANCING_ON when the project enables it (no pragma; the manual's "Single-pass
                // instanced rendering and custom shaders"), so the stereo macros are compiled both ways.
                groups.push(Group {
                    options: vec![String::new(), "STEREO_INSTANCING_ON".to_owned()],
                    material: false,
                    fragment_only: false,
                    branch: false,
                    since: 0,
                    before: u32::MAX,
                });
                // Unity declares a uniform bool named after each dynamic-branch keyword.
                let bools: String = groups
                    .iter()
                    .filter(|g| g.branch)
                    .flat_map(|g| g.options.iter().filter(|o| !o.is_empty()))
                    .map(|k| format!("bool {k}; // dynamic_branch: Unity's uniform\n"))
                    .collect();
                let source = format!("{bools}{source}");
                programs.push(Program {
                    name,
                    stem: stem.clone(),
                    light_mode,
                    source,
                    vertex,
                    fragment,
                    groups,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_compile_answers_for_programs_that_differ_only_in_unity_pragmas() {
        let a = b"#pragma multi_compile _ _FORWARD_PLUS\nfloat4 frag() : SV_Target { return 1; }\n";
        let b = b"  #pragma multi_compile _ _CLUSTER_LIGHT_LOOP\nfloat4 frag() : SV_Target { return 1; }\n";
        assert_eq!(
            compile_key("frag", "frag", a),
            compile_key("frag", "frag", b)
        );
        // Code, the stage, the entry point and a layout pragma each make another program.
        let c = b"#pragma multi_compile _ _FORWARD_PLUS\nfloat4 frag() : SV_Target { return 0; }\n";
        let d = b"#pragma pack_matrix(row_major)\nfloat4 frag() : SV_Target { return 1; }\n";
        let key = compile_key("frag", "frag", a);
        assert_ne!(key, compile_key("frag", "frag", c));
        assert_ne!(key, compile_key("frag", "frag", d));
        assert_ne!(key, compile_key("vert", "frag", a));
        assert_ne!(key, compile_key("frag", "frag2", a));
    }

    const SOURCE: &str = "\
#pragma multi_compile_local_fragment ABTF_BILINEAR ABTF_NEAREST ABTF_CATMULL_ROM
#pragma shader_feature_local ABTF_ISOTROPIC
#if UNITY_VERSION >= 60010000
#pragma multi_compile _ _CLUSTER_LIGHT_LOOP
#else
#pragma multi_compile _ _FORWARD_PLUS
#endif
#pragma multi_compile_fwdadd_fullshadows
";

    #[test]
    fn pragmas_become_keyword_sets_with_version_bounds() {
        let g = keyword_groups(SOURCE, "test").unwrap();
        assert_eq!(g.len(), 5);
        assert!(g[0].material && g[0].fragment_only && g[0].options[2] == "ABTF_CATMULL_ROM");
        assert_eq!(g[1].options, ["", "ABTF_ISOTROPIC"]);
        assert_eq!((g[2].since, g[2].before), (60010000, u32::MAX));
        assert_eq!((g[3].since, g[3].before), (0, 60010000));
        // multi_compile_fwdadd_fullshadows: one set of Unity's light × shadow × mixing combinations.
        assert!(
            !g[4].material && g[4].options.len() == 60,
            "{:?}",
            g[4].options
        );
        assert_eq!(g[4].options[0], "POINT");
        assert_eq!(
            g[4].options.last().unwrap(),
            "DIRECTIONAL_COOKIE SHADOWS_SCREEN SHADOWS_SOFT SHADOWS_SHADOWMASK LIGHTMAP_SHADOW_MIXING"
        );
    }

    #[test]
    fn unity_versions_are_encoded_as_unity_does() {
        assert_eq!(unity_version_code("2022.3.0f1"), Ok(202230));
        assert_eq!(unity_version_code("2022.3.62f1"), Ok(202239));
        assert_eq!(unity_version_code("6000.2.3"), Ok(60020003));
        assert_eq!(unity_version_code("6000.0.30f1"), Ok(60000030));
        assert_eq!(unity_version_code("6000.0.2"), Ok(60000002));
        assert_eq!(unity_version_code("6000.1.0f1"), Ok(60010000));
        assert_eq!(unity_version_code("6000.3.19f1"), Ok(60030019));
        // Every 6000.0 release is before 6.1 (a `>= 600010` test was true on all of them).
        for patch in 0..100 {
            let v = unity_version_code(&format!("6000.0.{patch}f1")).unwrap();
            assert!(v >= VERSIONS[1].0 && v < VERSIONS[2].0, "{v}");
        }
        assert_eq!(
            VERSIONS.map(|v| v.0),
            [202230, 60000000, 60010000, 60030000]
        );
        for bad in ["", "6000", "unity", "2022.x.1", "1999.1.1"] {
            assert!(unity_version_code(bad).is_err(), "{bad}");
        }
    }

    /// The shipped URP shader's Forward+ keyword at a release: `_FORWARD_PLUS` through 6000.0,
    /// `_CLUSTER_LIGHT_LOOP` from 6000.1 (URP 17.1 renamed it).
    #[test]
    fn the_urp_forward_plus_keyword_follows_the_release() {
        let pkg = Path::new(env!("CARGO_MANIFEST_DIR")).join("../unity-package/Shaders");
        let programs = extract(&pkg.join("AbtfURP.shader")).unwrap();
        let lit = programs
            .iter()
            .find(|p| p.light_mode == "UniversalForwardOnly")
            .unwrap();
        let declares = |release: &str, k: &str| {
            let v = unity_version_code(release).unwrap();
            lit.groups
                .iter()
                .filter(|g| g.since <= v && v < g.before)
                .any(|g| g.options.iter().any(|o| o == k))
        };
        for r in ["6000.0.0f1", "6000.0.30f1", "6000.0.78f1", "2022.3.62f1"] {
            assert!(declares(r, "_FORWARD_PLUS"), "{r}");
            assert!(!declares(r, "_CLUSTER_LIGHT_LOOP"), "{r}");
        }
        for r in ["6000.1.0f1", "6000.3.19f1"] {
            assert!(declares(r, "_CLUSTER_LIGHT_LOOP"), "{r}");
            assert!(!declares(r, "_FORWARD_PLUS"), "{r}");
        }
    }

    #[test]
    fn the_built_in_shortcuts_are_unity_keyword_sets() {
        let one = |pragma: &str| -> Vec<String> {
            let mut g = keyword_groups(pragma, "test").unwrap();
            assert_eq!(g.len(), 1);
            g.remove(0).options
        };
        let base = one("#pragma multi_compile_fwdbase");
        assert_eq!(base.len(), 80);
        for want in [
            "DIRECTIONAL",
            "DIRECTIONAL SHADOWS_SHADOWMASK",
            "DIRECTIONAL LIGHTPROBE_SH VERTEXLIGHT_ON SHADOWS_SCREEN",
            "DIRECTIONAL LIGHTMAP_ON SHADOWS_SCREEN SHADOWS_SHADOWMASK LIGHTMAP_SHADOW_MIXING",
            "DIRECTIONAL LIGHTMAP_ON DYNAMICLIGHTMAP_ON DIRLIGHTMAP_COMBINED",
        ] {
            assert!(base.iter().any(|o| o == want), "{want}");
        }
        // Lightmaps exclude light probes and vertex lights; a directional lightmap needs a lightmap.
        assert!(!base
            .iter()
            .any(|o| o.contains("LIGHTMAP_ON") && o.contains("LIGHTPROBE_SH")));
        assert!(!base
            .iter()
            .any(|o| o.contains("LIGHTMAP_ON") && o.contains("VERTEXLIGHT_ON")));
        assert!(!base.iter().any(|o| o.contains("DIRLIGHTMAP")
            && !o.contains("LIGHTMAP_ON")
            && !o.contains("DYNAMIC")));
        let lean = one(
            "#pragma multi_compile_fwdbase nolightmap nodirlightmap nodynlightmap novertexlight",
        );
        assert_eq!(lean.len(), 16);
        assert!(!lean
            .iter()
            .any(|o| o.contains("LIGHTMAP_ON") || o.contains("VERTEXLIGHT")));
        let add = one("#pragma multi_compile_fwdadd_fullshadows");
        for want in [
            "SPOT SHADOWS_DEPTH SHADOWS_SOFT",
            "POINT SHADOWS_SHADOWMASK",
            "POINT_COOKIE SHADOWS_CUBE",
        ] {
            assert!(add.iter().any(|o| o == want), "{want}");
        }
        assert!(!add
            .iter()
            .any(|o| o.starts_with("SPOT") && o.contains("SHADOWS_CUBE")));
        assert_eq!(one("#pragma multi_compile_fwdadd").len(), 5);
        assert_eq!(
            one("#pragma multi_compile_fog"),
            ["", "FOG_LINEAR", "FOG_EXP", "FOG_EXP2"]
        );
        assert_eq!(
            one("#pragma multi_compile_instancing"),
            ["", "INSTANCING_ON"]
        );
        assert_eq!(
            one("#pragma multi_compile_shadowcaster"),
            ["SHADOWS_DEPTH", "SHADOWS_CUBE"]
        );
        let e = keyword_groups("#pragma multi_compile_fwdbase nolightmaps", "t").unwrap_err();
        assert!(e.contains("nolightmaps"), "{e}");
    }

    /// Every combination Unity's shortcuts produce for the shipped Built-in shader is compiled at the
    /// primary version, with the material sets at both ends (other versions compile the ends and the
    /// keywords only they have).
    #[test]
    fn every_built_in_shortcut_combination_is_compiled() {
        let pkg = Path::new(env!("CARGO_MANIFEST_DIR")).join("../unity-package/Shaders");
        let programs = extract(&pkg.join("AbtfBuiltin.shader")).unwrap();
        for p in &programs {
            for version in [PRIMARY_VERSION] {
                let groups: Vec<&Group> = p.groups.iter().collect();
                let selection = variant_selection(&groups, Some(Coverage::Triples));
                for g in p.groups.iter().filter(|g| !g.material) {
                    for option in &g.options {
                        let want: Vec<&str> = option.split_whitespace().collect();
                        assert!(
                            selection
                                .iter()
                                .any(|set| want.iter().all(|k| set.iter().any(|(_, s)| s == k))),
                            "{} at {version}: `{option}` is never compiled",
                            p.name
                        );
                    }
                }
            }
        }
        let modes: Vec<&str> = programs.iter().map(|p| p.light_mode.as_str()).collect();
        assert_eq!(modes, ["ForwardBase", "ForwardAdd", "ShadowCaster"]);
        // The shortcuts the passes use, with nothing skipped.
        assert_eq!(
            programs[0]
                .groups
                .iter()
                .filter(|g| !g.material)
                .map(|g| g.options.len())
                .collect::<Vec<_>>(),
            [80, 4, 2, 2]
        );
        assert_eq!(
            programs[1]
                .groups
                .iter()
                .filter(|g| !g.material)
                .map(|g| g.options.len())
                .collect::<Vec<_>>(),
            [60, 4, 2, 2]
        );
        assert_eq!(
            programs[2]
                .groups
                .iter()
                .map(|g| g.options.len())
                .collect::<Vec<_>>(),
            [2, 2, 2]
        );
    }

    /// The stand-in AutoLight as it was: SHADOW_COORDS defined (empty) for SHADOWS_DEPTH without SPOT,
    /// where Unity leaves it undefined — the probes catch it (and the real ShadowCaster failure it hid).
    #[test]
    fn a_stand_in_that_defines_shadow_coords_where_unity_does_not_fails_the_probes() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let programs = extract(&root.join("unity-package/Shaders/AbtfBuiltin.shader")).unwrap();
        let scratch = tempfile::tempdir().unwrap();
        let standin = |dir: &Path| IncludeSet {
            name: "stand-ins".into(),
            dirs: vec![dir.to_owned()],
            defines: Vec::new(),
            version: None,
            stems: None,
            standin: true,
        };
        let real = root.join("tests/unity-shader-standin");
        let n = probe_builtin(&programs, &standin(&real), PRIMARY_VERSION, scratch.path()).unwrap();
        assert!(n > 100, "{n} keyword sets");
        let bad = scratch.path().join("standin");
        std::fs::create_dir(&bad).unwrap();
        for f in [
            "UnityCG.cginc",
            "UnityLightingCommon.cginc",
            "UnityShadowLibrary.cginc",
        ] {
            std::fs::copy(real.join(f), bad.join(f)).unwrap();
        }
        let autolight = std::fs::read_to_string(real.join("AutoLight.cginc")).unwrap();
        let end = autolight.rfind("#endif").unwrap();
        let wrong = format!(
            "{}#ifndef SHADOW_COORDS\n#define SHADOW_COORDS(idx1)\n#endif\n{}",
            &autolight[..end],
            &autolight[end..]
        );
        std::fs::write(bad.join("AutoLight.cginc"), wrong).unwrap();
        let e =
            probe_builtin(&programs, &standin(&bad), PRIMARY_VERSION, scratch.path()).unwrap_err();
        assert!(
            e.contains("#ifdef SHADOW_COORDS") && e.contains("SHADOWS_DEPTH"),
            "{e}"
        );
    }

    #[test]
    fn the_selection_covers_every_material_combination_once_at_the_primary_version() {
        let g = keyword_groups(SOURCE, "test").unwrap();
        let at =
            |v: u32| -> Vec<&Group> { g.iter().filter(|x| x.since <= v && v < x.before).collect() };
        let full = variant_selection(&at(60000000), Some(Coverage::All));
        let with_all_pipeline_last: Vec<_> = full
            .iter()
            .filter(|s| s.iter().any(|(_, k)| k == "DIRECTIONAL_COOKIE"))
            .filter(|s| s.iter().any(|(_, k)| k == "SHADOWS_SCREEN"))
            .filter(|s| s.iter().any(|(_, k)| k == "_FORWARD_PLUS"))
            .filter(|s| s.iter().any(|(_, k)| k == "SHADOWS_SOFT"))
            .collect();
        assert!(
            with_all_pipeline_last.len() >= 6,
            "{with_all_pipeline_last:?}"
        ); // 3 × 2 material sets
           // Two material sets (3 × 2): the covering array is every combination too.
        let triples = variant_selection(&at(60000000), Some(Coverage::Triples));
        assert_eq!(triples, full);
        let later = variant_selection(&at(60010000), None);
        assert!(later
            .iter()
            .any(|s| s.iter().any(|(_, k)| k == "_CLUSTER_LIGHT_LOOP")));
        assert!(!later
            .iter()
            .any(|s| s.iter().any(|(_, k)| k == "_FORWARD_PLUS")));
    }

    /// Every choice of options of every three factors appears in some row.
    fn covers_triples(rows: &[Vec<usize>], levels: &[usize]) -> bool {
        let n = levels.len();
        (0..n).all(|a| {
            (a + 1..n).all(|b| {
                (b + 1..n).all(|c| {
                    let seen: BTreeSet<[usize; 3]> =
                        rows.iter().map(|r| [r[a], r[b], r[c]]).collect();
                    seen.len() == levels[a] * levels[b] * levels[c]
                })
            })
        })
    }

    #[test]
    fn the_covering_array_covers_every_triple_in_far_fewer_rows() {
        // The lit passes' material sets: the interpolation order (3) and six on/off keywords, and
        // with the additional-lights keyword seven.
        for levels in [vec![3, 2, 2, 2, 2, 2, 2], vec![3, 2, 2, 2, 2, 2, 2, 2]] {
            let rows = covering_array(&levels, 3);
            let all: usize = levels.iter().product();
            assert!(covers_triples(&rows, &levels), "{levels:?}");
            assert!(rows.len() * 4 < all, "{} rows of {all}", rows.len());
            assert_eq!(rows, covering_array(&levels, 3), "deterministic");
        }
        // A row missing breaks the cover (the check above can fail).
        let mut rows = covering_array(&[3, 2, 2, 2, 2], 3);
        rows.pop();
        assert!(!covers_triples(&rows, &[3, 2, 2, 2, 2]));
        // Three factors or fewer: every combination.
        assert_eq!(covering_array(&[3, 2], 3).len(), 6);
    }

    /// The lit passes declare each loader keyword the way native/src/keyword.rs says: a switch declared
    /// as a variant (or the other way round) fails, and so does one missing from a pass.
    #[test]
    fn a_keyword_declared_otherwise_than_keyword_rs_says_fails_the_check() {
        let pkg = Path::new(env!("CARGO_MANIFEST_DIR")).join("../unity-package/Shaders");
        let mut programs = extract(&pkg.join("AbtfURP.shader")).unwrap();
        programs.extend(extract(&pkg.join("AbtfBuiltin.shader")).unwrap());
        programs.extend(extract(&pkg.join("AbtfHDRP.shader")).unwrap());
        check_required_passes(&programs).unwrap();
        // The URP lit pass: 9 material variants (interpolation × tiling), the switches branch.
        let lit = programs
            .iter()
            .find(|p| p.light_mode == "UniversalForwardOnly")
            .unwrap();
        let variants: usize = lit
            .groups
            .iter()
            .filter(|g| g.material && !g.branch)
            .map(|g| g.options.len())
            .product();
        assert_eq!(variants, 9);
        assert!(
            lit.source.starts_with("bool ABTF_ISOTROPIC;"),
            "{}",
            &lit.source[..80]
        );
        for (name, flip) in [
            ("ABTF_ISOTROPIC", true),
            ("ABTF_NEAREST", true),
            ("ABTF_SH_AMBIENT", false),
        ] {
            let mut wrong = programs.clone();
            let p = wrong
                .iter_mut()
                .find(|p| p.light_mode == "UniversalForwardOnly")
                .unwrap();
            let g = p
                .groups
                .iter_mut()
                .position(|g| g.options.iter().any(|o| o == name))
                .unwrap();
            if flip {
                p.groups[g].branch = !p.groups[g].branch;
            } else {
                p.groups.remove(g);
            }
            let e = check_required_passes(&wrong).unwrap_err();
            assert!(e.contains(name), "{e}");
        }
    }

    #[test]
    fn unrendered_pairs_lose_the_dropped_keyword_only() {
        let set = |ks: &[&str]| {
            ks.iter()
                .map(|k| (false, (*k).to_owned()))
                .collect::<Vec<_>>()
        };
        let both = set(&["DOTS_INSTANCING_ON", "DYNAMICLIGHTMAP_ON", "LIGHTMAP_ON"]);
        assert_eq!(
            without_unrendered("AbtfHDRP", both.clone()),
            set(&["DYNAMICLIGHTMAP_ON", "LIGHTMAP_ON"])
        );
        assert_eq!(without_unrendered("AbtfURP", both.clone()), both);
        let dots = set(&["DOTS_INSTANCING_ON", "LIGHTMAP_ON"]);
        assert_eq!(without_unrendered("AbtfHDRP", dots.clone()), dots);
    }

    /// A comment naming HLSLINCLUDE (AbtfHDRP.shader's header does) is not the block.
    #[test]
    fn blocks_begin_their_line() {
        let pkg = Path::new(env!("CARGO_MANIFEST_DIR")).join("../unity-package/Shaders");
        let programs = extract(&pkg.join("AbtfHDRP.shader")).unwrap();
        assert_eq!(programs.len(), 7);
        for p in &programs {
            assert!(p.source.contains("#pragma target 4.5"), "{}", p.name);
            assert!(
                !p.source.contains("ComputeStencilProperties"),
                "{}: the header comment leaked in",
                p.name
            );
        }
    }

    #[test]
    fn a_missing_shadow_caster_fails_the_check() {
        let pkg = Path::new(env!("CARGO_MANIFEST_DIR")).join("../unity-package/Shaders");
        let mut programs = extract(&pkg.join("AbtfURP.shader")).unwrap();
        programs.extend(extract(&pkg.join("AbtfBuiltin.shader")).unwrap());
        programs.extend(extract(&pkg.join("AbtfHDRP.shader")).unwrap());
        check_required_passes(&programs).unwrap();
        programs.retain(|p| !(p.stem == "AbtfURP" && p.light_mode == "ShadowCaster"));
        let e = check_required_passes(&programs).unwrap_err();
        assert!(e.contains("\"LightMode\" = \"ShadowCaster\""), "{e}");
        // HDRP without its depth prepass: refused too (HDRP's ForwardOnly materials need it).
        let mut hdrp = extract(&pkg.join("AbtfHDRP.shader")).unwrap();
        hdrp.extend(extract(&pkg.join("AbtfURP.shader")).unwrap());
        hdrp.extend(extract(&pkg.join("AbtfBuiltin.shader")).unwrap());
        hdrp.retain(|p| !(p.stem == "AbtfHDRP" && p.light_mode == "DepthForwardOnly"));
        let e = check_required_passes(&hdrp).unwrap_err();
        assert!(e.contains("DepthForwardOnly"), "{e}");
    }
}
