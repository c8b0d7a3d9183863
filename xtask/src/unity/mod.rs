//! The Unity package's commands (unity-package/, README § Unity package):
//!
//! - `cargo xtask unity-plugins`: builds the native plugin for Linux x86_64 (`libabtf.so`) and Windows
//!   x86_64 (`abtf.dll`, cross-built with Debian's gcc-mingw-w64-x86-64) and copies both to
//!   `unity-package/Runtime/Plugins/x86_64/`, where their committed `.meta` files expect them.
//! - `cargo xtask unity-check`: everything about the package that can be checked without a Unity
//!   Editor — the layout and `.meta` GUIDs, the shared HLSL copy, the C# bindings against every
//!   function and struct of the C header (and its C layout), the C# interop under mono against the
//!   real `libabtf.so`, the Unity-facing C# against a declaration-only stand-in of Unity's API, every
//!   shader through glslang, and the C test program against `abtf.dll` under Wine.
//! - `cargo xtask unity-sync`: copies `shaders/abtf.hlsl` into the package (the check fails until then).
//! - `cargo xtask unity-sample`: the demo sample's .abtf files, through the `abtf` CLI.
//! - `cargo xtask unity-package`: `target/com.abtf.unity-VERSION.tgz` for "Add package from tarball".

mod bindings;
mod csharp;
mod fixtures;
mod layout;
pub mod lit_names;
pub mod plugins;
mod sample;
pub mod shaders;
mod standin;
pub mod tarball;
pub mod wine;

use std::path::{Path, PathBuf};

/// The package folder, relative to the workspace root.
pub const PACKAGE_DIR: &str = "unity-package";

/// Where the package's plugin binaries go (relative to the package).
pub const PLUGIN_DIR: &str = "Runtime/Plugins/x86_64";

/// The Cargo target folder (CARGO_TARGET_DIR or `<root>/target`).
pub fn target_dir(root: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) => root.join(dir),
        None => root.join("target"),
    }
}

/// A fresh scratch folder under the target folder.
fn scratch(root: &Path, name: &str) -> Result<PathBuf, String> {
    let dir = target_dir(root).join("unity-check").join(name);
    if dir.exists() {
        std::fs::remove_dir_all(&dir)
            .map_err(|e| format!("cannot clear {}: {e}", dir.display()))?;
    }
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    Ok(dir)
}

/// `cargo xtask unity-plugins`.
pub fn run_plugins(root: &Path) -> Result<(), String> {
    crate::system::ensure_packages(crate::system::UNITY_PACKAGES)?;
    plugins::build(root, plugins::Profile::Release).map(|_| ())
}

/// `cargo xtask unity-sample`.
pub fn run_sample(root: &Path) -> Result<(), String> {
    crate::system::ensure_packages(crate::system::TEST_PACKAGES)?;
    sample::run(root)
}

/// `cargo xtask unity-sync`.
pub fn run_sync(root: &Path) -> Result<(), String> {
    layout::sync_hlsl(root)
}

/// `cargo xtask unity-check [--all-variants]`: `coverage` says which material keyword combinations
/// go through glslang ([`shaders::Coverage`]), `profile` which build of the plugins is checked.
pub fn run_check(
    root: &Path,
    coverage: shaders::Coverage,
    profile: plugins::Profile,
) -> Result<(), String> {
    crate::system::ensure_packages(crate::system::UNITY_PACKAGES)?;
    step("native plugins (Linux .so, Windows .dll)");
    let built = plugins::build(root, profile)?;
    // Everything below checks what a user installs: the tarball, unpacked. Packed into a scratch folder:
    // `target/<name>-<version>.tgz` is the user's, written only by `cargo xtask unity-package` with release
    // plugins, and this check may test another build of them (`cargo xtask test`: the dev profile's).
    step("the package tarball (npm pack layout), unpacked: every check below reads that copy");
    let tgz = tarball::write(root, &scratch(root, "pack")?)?;
    let bytes = std::fs::read(&tgz).map_err(|e| format!("cannot read {}: {e}", tgz.display()))?;
    let pkg = tarball::unpack(&bytes, &scratch(root, "tarball")?)?;
    let built = built.in_package(&pkg);
    step("package layout, .meta GUIDs, shared HLSL copies");
    layout::check(root, &pkg)?;
    step("C# bindings: every function and struct of native/include/abtf.h");
    bindings::check(root, &pkg)?;
    let fixture_dir = scratch(root, "fixtures")?;
    let fixtures = fixtures::write(&fixture_dir)?;
    bindings::c_layout(root, &fixture_dir)?;
    step("C# interop under mono against the real libabtf.so");
    csharp::interop_test(root, &pkg, &built, &fixture_dir)?;
    step("shaders through glslang (HLSL, vert + frag, every keyword)");
    shaders::check(root, &pkg, coverage)?;
    step("Unity-facing C# against the Unity API stand-in (type-checks only)");
    csharp::unity_compile(root, &pkg)?;
    step("C test program against abtf.dll under Wine");
    wine::c_test(root, &built, &fixtures)?;
    bindings::c_layout_windows(root, &fixture_dir)?;
    step("unity-check passed");
    Ok(())
}

fn step(what: &str) {
    crate::run::step("unity-check", what);
}

/// Runs `cmd` echoed, capturing stdout+stderr; returns them, or an error with them when it fails.
fn output(cmd: &mut std::process::Command) -> Result<String, String> {
    let shown = format!("{cmd:?}").replace('"', "");
    eprintln!("xtask: $ {shown}");
    let out = cmd
        .output()
        .map_err(|e| format!("cannot start `{shown}`: {e}"))?;
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if out.status.success() {
        Ok(text)
    } else {
        Err(format!("`{shown}` failed ({}):\n{text}", out.status))
    }
}

/// The last line of a test program's output must read `N passed, 0 failed` with N > 0.
fn expect_all_passed(what: &str, text: &str) -> Result<u32, String> {
    let last = text
        .lines()
        .rev()
        .find(|l| l.contains(" passed, "))
        .ok_or_else(|| format!("{what}: no `N passed, N failed` line in its output:\n{text}"))?;
    let mut words = last.split_whitespace();
    let passed: u32 = words.next().and_then(|w| w.parse().ok()).unwrap_or(0);
    let failed: Option<u32> = words.nth(1).and_then(|w| w.parse().ok());
    match failed {
        Some(0) if passed > 0 => Ok(passed),
        _ => Err(format!("{what}: {last}\n{text}")),
    }
}
