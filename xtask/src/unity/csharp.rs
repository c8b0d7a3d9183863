//! The package's C# through mono's `mcs` (Debian mono-mcs / mono-devel; C# up to about 7, no Roslyn).
//!
//! - The interop layer (`Runtime/Interop`, `Runtime/Core`: no UnityEngine) is compiled with
//!   `tests/unity-interop/InteropTest.cs` into one program and run under mono against the package's
//!   real `libabtf.so`; it compares every answer with the Rust library's on the same files.
//! - Everything that needs UnityEngine / UnityEditor is compiled against `tests/unity-api-standin`, a
//!   declaration-only stand-in of exactly the Unity 2022.3 LTS members the package uses. That proves the
//!   code type-checks against those signatures, nothing more: it never runs.

use super::plugins::Built;
use super::{expect_all_passed, output, scratch};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The C# language version mcs is held to (what Unity 2022.3's compiler accepts is a superset).
const LANG_VERSION: &str = "-langversion:7";

/// The `.cs` files under `dir` (recursively), sorted, skipping nothing.
fn sources(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries =
            std::fs::read_dir(&d).map_err(|e| format!("cannot list {}: {e}", d.display()))?;
        for entry in entries {
            let p = entry.map_err(|e| format!("{}: {e}", d.display()))?.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "cs") {
                out.push(p);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// `mcs` with warnings as errors and the package's language version. Unsafe code is allowed only where
/// the asmdef allows it (Abtf.Runtime: the CPU path writes into NativeArrays through pointers).
fn mcs() -> Command {
    let mut c = Command::new("mcs");
    c.args([LANG_VERSION, "-warnaserror+", "-nologo", "-debug-"]);
    c
}

/// Compiles and runs the interop test under mono; fails unless it ends `N passed, 0 failed`.
pub fn interop_test(root: &Path, pkg: &Path, built: &Built, fixtures: &Path) -> Result<(), String> {
    let out = scratch(root, "interop")?;
    let exe = out.join("abtf_interop_test.exe");
    let mut cmd = mcs();
    cmd.arg("-target:exe")
        .arg(format!("-out:{}", exe.display()));
    cmd.args(sources(&pkg.join("Runtime/Interop"))?);
    cmd.args(sources(&pkg.join("Runtime/Core"))?);
    cmd.args(sources(&root.join("tests/unity-interop"))?);
    output(&mut cmd)?;
    let text = output(
        Command::new("mono")
            .arg("--debug")
            .arg(&exe)
            .arg(fixtures)
            .env("LD_LIBRARY_PATH", &built.plugin_dir),
    )?;
    eprint!("{text}");
    let n = expect_all_passed("mono interop test", &text)?;
    eprintln!(
        "xtask: mono interop test: {n} checks passed against {}",
        built.linux_so.display()
    );
    Ok(())
}

/// Compiles the stand-in, then the package's assemblies as their asmdefs group them, then the sample.
pub fn unity_compile(root: &Path, pkg: &Path) -> Result<(), String> {
    let out = scratch(root, "unity-csharp")?;
    let standin_src = root.join("tests/unity-api-standin");
    let lib = |name: &str| out.join(format!("{name}.dll"));
    let compile =
        |name: &str, dirs: &[PathBuf], refs: &[&str], extra: &[&str]| -> Result<(), String> {
            let mut cmd = mcs();
            cmd.arg("-target:library")
                .arg(format!("-out:{}", lib(name).display()));
            // The stand-in declares members it never implements; its own warnings are not ours.
            if name == "UnityEngine" {
                cmd.arg("-unsafe");
            }
            if name.starts_with("UnityEngine")
                || name.starts_with("UnityEditor")
                || name == "nunit.framework"
            {
                cmd.arg("-warnaserror-")
                    .arg("-nowarn:0067,0649,0169,0414,0626,0824");
            }
            for r in refs {
                cmd.arg(format!("-r:{}", lib(r).display()));
            }
            cmd.args(extra);
            let mut n = 0;
            for d in dirs {
                let s = sources(d)?;
                n += s.len();
                cmd.args(s);
            }
            if n == 0 {
                return Err(format!("{name}: no C# sources in {dirs:?}"));
            }
            output(&mut cmd)?;
            eprintln!("xtask: {name}.dll: {n} files compiled");
            Ok(())
        };
    compile("UnityEngine", &[standin_src.join("UnityEngine")], &[], &[])?;
    compile(
        "UnityEditor",
        &[standin_src.join("UnityEditor")],
        &["UnityEngine"],
        &[],
    )?;
    compile("nunit.framework", &[standin_src.join("NUnit")], &[], &[])?;
    compile(
        "Abtf.Runtime",
        &[pkg.join("Runtime")],
        &["UnityEngine"],
        &["-unsafe"],
    )?;
    compile(
        "Abtf.Editor",
        &[pkg.join("Editor")],
        &["UnityEngine", "UnityEditor", "Abtf.Runtime"],
        &[],
    )?;
    compile(
        "Abtf.Tests.Runtime",
        &[pkg.join("Tests/Runtime")],
        &["UnityEngine", "Abtf.Runtime", "nunit.framework"],
        &[],
    )?;
    compile(
        "Abtf.Tests.Editor",
        &[pkg.join("Tests/Editor")],
        &[
            "UnityEngine",
            "UnityEditor",
            "Abtf.Runtime",
            "Abtf.Editor",
            "nunit.framework",
        ],
        &[],
    )?;
    compile(
        "Abtf.Samples.Demo",
        &[pkg.join("Samples~/Demo")],
        &["UnityEngine", "UnityEditor", "Abtf.Runtime", "Abtf.Editor"],
        &[],
    )?;
    Ok(())
}
