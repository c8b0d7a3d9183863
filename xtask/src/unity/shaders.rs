//! Every shader the package ships through glslang (`glslangValidator -D`: HLSL → SPIR-V, Vulkan 1.1),
//! for its vertex and fragment stages, so syntax and type errors fail the check.
//!
//! - `.shader` files: each `HLSLPROGRAM … ENDHLSL` block is cut out with the SubShader's `HLSLINCLUDE`
//!   blocks in front (what Unity does), entry points from `#pragma vertex/fragment`, its pass's
//!   `LightMode` tag read, and its keyword sets read from every `multi_compile*` / `shader_feature*`
//!   pragma (Unity's built-in sets `multi_compile_fwdbase`, `_fwdadd(_fullshadows)` and
//!   `_shadowcaster` expanded to the light and shadow keywords they declare; pragmas inside
//!   `#if UNITY_VERSION …` blocks count for the versions the condition admits).
//! - The variants compiled, per Unity version ([`VERSIONS`]): at Unity 6.0 the material (`*_local`)
//!   keyword sets — the combinations the loader can set — with the pipeline's sets at their last
//!   option (shadows, additional lights, Forward+… on): in the test command a covering array of
//!   strength 3 (every choice of options of any three material sets appears in some variant, so a
//!   fault that needs up to three keywords' values to show is compiled; 3 × 2⁶ combinations become
//!   about 30), with `cargo xtask unity-check --all-variants` every combination; plus, at every version,
//!   the material sets at their first and at their last option with each option of each pipeline set
//!   (the other pipeline sets at their first, then at their last option). A vertex stage is compiled
//!   once per distinct set of keywords it can see (`*_fragment` keywords are invisible to it).
//! - Required passes ([`REQUIRED_PASSES`]): a shader that lacks one (by LightMode) fails the check, and
//!   each lit pass must declare every keyword of native/src/keyword.rs with `multi_compile_local*`
//!   (so player builds keep the variants of materials the loader creates at run time).
//! - `ShaderLibrary/AbtfShaderGraph.hlsl`: through tests/unity-shader-standin/shadergraph_harness.hlsl.
//! - `ShaderLibrary/AbtfInput.hlsl`, `AbtfLighting.hlsl`, `abtf.hlsl` and `abtf_pca.hlsl` are compiled
//!   as part of the above (every one is included by at least one pass; the check fails if one is not).
//!
//! Unity's own includes come from tests/unity-shader-standin (declarations mirroring Unity 2022.3 /
//! URP 14 and Unity 6 / URP 17). `Packages/com.abtf.unity/...` resolves to the package through a link
//! in a scratch include folder.

use super::scratch;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// The package's name in package.json (its include path prefix).
pub const PACKAGE_NAME: &str = "com.abtf.unity";

/// `UNITY_VERSION` values compiled: 2022.3 (URP 14), 6000.0 LTS (URP 17.0, the full matrix) and
/// 6000.1+ (URP 17.1+, `_CLUSTER_LIGHT_LOOP`).
pub const VERSIONS: [(u32, &str); 3] =
    [(202230, "2022.3"), (600000, "6000.0"), (600010, "6000.1+")];
const PRIMARY_VERSION: u32 = 600000;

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
        "AbtfBuiltin",
        &[
            ("ForwardBase", true),
            ("ForwardAdd", true),
            ("ShadowCaster", false),
        ],
    ),
];

/// Loader keywords a pipeline's lit passes do not declare, and why.
const NOT_VARIANTS: &[(&str, &str, &str)] = &[(
    "AbtfBuiltin",
    "ABTF_ADDITIONAL_LIGHTS",
    "Built-in enables or disables its ForwardAdd pass instead (Material.SetShaderPassEnabled)",
)];

/// One keyword set: its options ("" = none of them), whether it is a material (`_local`) set, and
/// whether only the fragment stage sees it.
#[derive(Clone, Debug)]
struct Group {
    options: Vec<String>,
    material: bool,
    fragment_only: bool,
    /// `#if UNITY_VERSION` conditions around the pragma: (at least, below) bounds.
    since: u32,
    before: u32,
}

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
    for (i, p) in programs.iter().enumerate() {
        let file = dir.join(format!("{}.hlsl", p.name));
        std::fs::write(&file, &p.source).map_err(|e| format!("{}: {e}", file.display()))?;
        for (version, _) in VERSIONS {
            let groups: Vec<&Group> = p
                .groups
                .iter()
                .filter(|g| g.since <= version && version < g.before)
                .collect();
            let sets = variant_plan(&groups, (version == PRIMARY_VERSION).then_some(coverage));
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
                    });
                }
                jobs.push(Job {
                    program: i,
                    stage: "frag",
                    version,
                    keywords: set.into_iter().map(|(_, k)| k).collect(),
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
    let compiles = run_jobs(&jobs, &programs, &dir, &inc, &standin, pkg)?;
    for lib in &libs {
        if !included.contains(lib) {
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
        "xtask: shaders: {shader_files} .shader files ({} programs) + the Shader Graph file, {} \
         ShaderLibrary includes; {variants} variants over Unity {}; {compiles} glslang compiles passed",
        programs.len() - 1,
        libs.len(),
        VERSIONS.map(|v| v.1).join(" / ")
    );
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
fn variant_plan(groups: &[&Group], full: Option<Coverage>) -> Vec<Vec<(bool, String)>> {
    let (material, pipeline): (Vec<&Group>, Vec<&Group>) = groups.iter().partition(|g| g.material);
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
    for m in ends(&material) {
        for p in one_at_a_time(&pipeline) {
            picks.insert((m.clone(), p));
        }
    }
    picks
        .into_iter()
        .map(|(m, p)| {
            let mut set = Vec::new();
            for (g, o) in material.iter().zip(&m).chain(pipeline.iter().zip(&p)) {
                if !g.options[*o].is_empty() {
                    set.push((g.fragment_only, g.options[*o].clone()));
                }
            }
            set
        })
        .collect()
}

/// Runs every job on all cores; the first failure stops the rest.
fn run_jobs(
    jobs: &[Job],
    programs: &[Program],
    dir: &Path,
    inc: &Path,
    standin: &Path,
    pkg: &Path,
) -> Result<usize, String> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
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
                let entry = if job.stage == "vert" { &p.vertex } else { &p.fragment };
                let file: PathBuf = dir.join(format!("{}.hlsl", p.name));
                let spv = dir.join(format!("job{i}.spv"));
                let mut cmd = Command::new("glslangValidator");
                cmd.args(["-D", "-V", "--target-env", "vulkan1.1", "-S", job.stage, "-e", entry])
                    .arg(format!("-I{}", inc.display()))
                    .arg(format!("-I{}", standin.display()))
                    .arg(format!("-I{}", library.display()))
                    .arg("-DSHADER_API_VULKAN=1")
                    .arg(format!("-DUNITY_VERSION={}", job.version));
                for k in &job.keywords {
                    cmd.arg(format!("-D{k}=1"));
                }
                cmd.arg(&file).arg("-o").arg(&spv);
                match cmd.output() {
                    Ok(out) if out.status.success() => {
                        let _ = std::fs::remove_file(&spv);
                        done.fetch_add(1, Ordering::Relaxed);
                    }
                    Ok(out) => {
                        failed.store(true, Ordering::Relaxed);
                        errors.lock().unwrap().push(format!(
                            "{} ({}, UNITY_VERSION {}, keywords {:?}) does not compile:\n{:?}\n{}{}",
                            p.name,
                            job.stage,
                            job.version,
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
    Ok(done.into_inner())
}

/// Every required pass is present; each lit pass declares every loader keyword as multi_compile_local.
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
                    Some(g) if !g.material => problems.push(format!(
                        "{} ({mode}): {} must be a material keyword (multi_compile_local)",
                        p.name, k.name
                    )),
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

/// The keyword sets a Unity built-in `multi_compile_*` shortcut declares (the ones the package uses),
/// or `None` for an ordinary pragma.
fn builtin_sets(kind: &str) -> Option<Vec<Vec<&'static str>>> {
    const LIGHTS: [&str; 5] = [
        "POINT",
        "DIRECTIONAL",
        "SPOT",
        "POINT_COOKIE",
        "DIRECTIONAL_COOKIE",
    ];
    match kind {
        // With nolightmap nodirlightmap nodynlightmap novertexlight (the package's use).
        "multi_compile_fwdbase" => Some(vec![vec!["DIRECTIONAL"], vec!["", "SHADOWS_SCREEN"]]),
        "multi_compile_fwdadd" => Some(vec![LIGHTS.to_vec()]),
        "multi_compile_fwdadd_fullshadows" => Some(vec![
            LIGHTS.to_vec(),
            vec!["", "SHADOWS_DEPTH", "SHADOWS_SCREEN", "SHADOWS_CUBE"],
            vec!["", "SHADOWS_SOFT"],
        ]),
        "multi_compile_shadowcaster" => Some(vec![vec!["SHADOWS_DEPTH", "SHADOWS_CUBE"]]),
        _ => None,
    }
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
                if let Some(sets) = builtin_sets(kind) {
                    for set in sets {
                        groups.push(Group {
                            options: set.into_iter().map(str::to_owned).collect(),
                            material: false,
                            fragment_only: false,
                            since,
                            before,
                        });
                    }
                    continue;
                }
                let material = base.ends_with("_local");
                let base = base.trim_end_matches("_local");
                if base != "multi_compile" && base != "shader_feature" {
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
                if base == "shader_feature" && options.len() == 1 {
                    options.insert(0, String::new()); // one keyword: off or on
                }
                if options.is_empty() {
                    return Err(format!("{what}: `{l}` declares no keyword"));
                }
                groups.push(Group {
                    options,
                    material,
                    fragment_only,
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
                let groups = keyword_groups(&source, &name)?;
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

    const SOURCE: &str = "\
#pragma multi_compile_local_fragment ABTF_BILINEAR ABTF_NEAREST ABTF_CATMULL_ROM
#pragma shader_feature_local ABTF_ISOTROPIC
#if UNITY_VERSION >= 600010
#pragma multi_compile _ _CLUSTER_LIGHT_LOOP
#else
#pragma multi_compile _ _FORWARD_PLUS
#endif
#pragma multi_compile_fwdadd_fullshadows
";

    #[test]
    fn pragmas_become_keyword_sets_with_version_bounds() {
        let g = keyword_groups(SOURCE, "test").unwrap();
        assert_eq!(g.len(), 7);
        assert!(g[0].material && g[0].fragment_only && g[0].options[2] == "ABTF_CATMULL_ROM");
        assert_eq!(g[1].options, ["", "ABTF_ISOTROPIC"]);
        assert_eq!((g[2].since, g[2].before), (600010, u32::MAX));
        assert_eq!((g[3].since, g[3].before), (0, 600010));
        assert!(!g[4].material && g[4].options.len() == 5 && g[6].options == ["", "SHADOWS_SOFT"]);
    }

    #[test]
    fn the_plan_covers_every_material_combination_once_at_the_primary_version() {
        let g = keyword_groups(SOURCE, "test").unwrap();
        let at =
            |v: u32| -> Vec<&Group> { g.iter().filter(|x| x.since <= v && v < x.before).collect() };
        let full = variant_plan(&at(600000), Some(Coverage::All));
        let with_all_pipeline_last: Vec<_> = full
            .iter()
            .filter(|s| s.iter().any(|(_, k)| k == "DIRECTIONAL_COOKIE"))
            .filter(|s| s.iter().any(|(_, k)| k == "SHADOWS_CUBE"))
            .filter(|s| s.iter().any(|(_, k)| k == "_FORWARD_PLUS"))
            .filter(|s| s.iter().any(|(_, k)| k == "SHADOWS_SOFT"))
            .collect();
        assert!(
            with_all_pipeline_last.len() >= 6,
            "{with_all_pipeline_last:?}"
        ); // 3 × 2 material sets
           // Two material sets (3 × 2): the covering array is every combination too.
        let triples = variant_plan(&at(600000), Some(Coverage::Triples));
        assert_eq!(triples, full);
        let later = variant_plan(&at(600010), None);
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

    #[test]
    fn a_missing_shadow_caster_fails_the_check() {
        let pkg = Path::new(env!("CARGO_MANIFEST_DIR")).join("../unity-package/Shaders");
        let mut programs = extract(&pkg.join("AbtfURP.shader")).unwrap();
        programs.extend(extract(&pkg.join("AbtfBuiltin.shader")).unwrap());
        check_required_passes(&programs).unwrap();
        programs.retain(|p| !(p.stem == "AbtfURP" && p.light_mode == "ShadowCaster"));
        let e = check_required_passes(&programs).unwrap_err();
        assert!(e.contains("\"LightMode\" = \"ShadowCaster\""), "{e}");
    }
}
