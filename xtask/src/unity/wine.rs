//! The C ABI test program (tests/c/abtf_c_test.c) against the Windows plugin, under Wine: cross-
//! compiled with MinGW-w64 (`-Wall -Wextra -Werror`, static C runtime and winpthreads), linked with
//! `abtf.dll`'s import library, run on the same fixtures as the Linux run.
//!
//! Wine 8.0 (Debian 12) has no `bcryptprimitives.dll`, which Rust's standard library imports on
//! Windows (ProcessPrng, on every Windows 10+); `tests/wine/bcryptprimitives_shim.c` stands in for it,
//! next to the test only.

use super::plugins::Built;
use super::{expect_all_passed, output, scratch, target_dir};
use std::path::{Path, PathBuf};
use std::process::Command;

pub const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc";

/// Seconds the Wine run may take (the first start of a prefix boots Wine, ~15 s here).
const WINE_TIMEOUT_S: &str = "600";

pub fn c_test(root: &Path, built: &Built, fixtures: &[PathBuf]) -> Result<(), String> {
    let dir = scratch(root, "wine")?;
    let exe = dir.join("abtf_c_test.exe");
    output(
        Command::new(MINGW_GCC)
            .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-O1", "-pthread"])
            .arg("-I")
            .arg(root.join("native/include"))
            .arg(root.join("tests/c/abtf_c_test.c"))
            .arg(&built.windows_import_lib)
            .args(["-static", "-lm", "-o"])
            .arg(&exe),
    )?;
    build_shim(root, &dir)?;
    std::fs::copy(&built.windows_dll, dir.join("abtf.dll"))
        .map_err(|e| format!("cannot copy {}: {e}", built.windows_dll.display()))?;

    let mut cmd = command(root, &exe, &dir);
    cmd.args(fixtures.iter().map(|f| windows_path(f)));
    let text = output(&mut cmd)?;
    eprint!("{text}");
    let n = expect_all_passed("C test under Wine", &text)?;
    eprintln!(
        "xtask: C test under Wine: {n} checks passed against {}",
        built.windows_dll.display()
    );
    Ok(())
}

/// Builds the `bcryptprimitives.dll` stand-in into `dir`, next to the program that needs it.
pub fn build_shim(root: &Path, dir: &Path) -> Result<(), String> {
    output(
        Command::new(MINGW_GCC)
            .args([
                "-std=c11", "-Wall", "-Wextra", "-Werror", "-O1", "-shared", "-o",
            ])
            .arg(dir.join("bcryptprimitives.dll"))
            .arg(root.join("tests/wine/bcryptprimitives_shim.c"))
            .arg("-lbcrypt"),
    )?;
    Ok(())
}

/// `exe` under Wine (with a timeout), run in `dir`: our own prefix, kept between runs (creating one
/// takes a while); no display, no Mono/Gecko.
pub fn command(root: &Path, exe: &Path, dir: &Path) -> Command {
    let prefix = target_dir(root).join("unity-wine-prefix");
    let wine = ["/usr/lib/wine/wine64", "/usr/bin/wine64"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.exists())
        .unwrap_or_else(|| PathBuf::from("wine"));
    let mut cmd = Command::new("timeout");
    cmd.arg(WINE_TIMEOUT_S)
        .arg(&wine)
        .arg(exe)
        .current_dir(dir)
        .env("WINEPREFIX", &prefix)
        .env("WINEDEBUG", "-all")
        .env("WINEDLLOVERRIDES", "mscoree,mshtml=")
        .env("DISPLAY", "");
    cmd
}

/// Wine maps the Unix root to drive Z:.
fn windows_path(p: &Path) -> String {
    let abs = p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
    format!("Z:{}", abs.display())
}
