//! Building the native plugin binaries for the package.

use super::{target_dir, PACKAGE_DIR, PLUGIN_DIR};
use crate::run::{cargo, status};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The Rust target of the Windows plugin (MinGW-w64 ABI; the linker is set in .cargo/config.toml).
pub const WINDOWS_TARGET: &str = "x86_64-pc-windows-gnu";

/// What `build` produced.
pub struct Built {
    /// The package's plugin folder.
    pub plugin_dir: PathBuf,
    /// `<plugin_dir>/libabtf.so`.
    pub linux_so: PathBuf,
    /// `<plugin_dir>/abtf.dll`.
    pub windows_dll: PathBuf,
    /// The MinGW import library for linking C programs against the DLL.
    pub windows_import_lib: PathBuf,
}

impl Built {
    /// The same binaries inside another copy of the package (the unpacked tarball); the import library
    /// stays where the build wrote it (it is not part of the package).
    pub fn in_package(&self, pkg: &Path) -> Built {
        let plugin_dir = pkg.join(PLUGIN_DIR);
        Built {
            linux_so: plugin_dir.join("libabtf.so"),
            windows_dll: plugin_dir.join("abtf.dll"),
            windows_import_lib: self.windows_import_lib.clone(),
            plugin_dir,
        }
    }
}

/// Which Cargo profile the Windows and Linux binaries are built in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    /// What a package ships (`unity-plugins`, `unity-package`, a standalone `unity-check`).
    Release,
    /// The test command's: the Linux library is the one its tests already built, and the Windows
    /// builds share one set of dependencies instead of compiling a release set of their own. The
    /// code is the same (Rust's floating point does not change with the optimisation level), so
    /// what is checked — the ABI, the package, the outputs under Wine — is the same.
    Dev,
}

impl Profile {
    /// Cargo's flag for it, if any.
    pub fn flag(self) -> Option<&'static str> {
        match self {
            Profile::Release => Some("--release"),
            Profile::Dev => None,
        }
    }

    /// The folder under the target directory.
    pub fn dir(self) -> &'static str {
        match self {
            Profile::Release => "release",
            Profile::Dev => "debug",
        }
    }
}

/// Builds libabtf (with the Vulkan GPU path) for Linux and Windows x86_64 in `profile` and copies
/// the binaries, stripped of debug info, into the package.
pub fn build(root: &Path, profile: Profile) -> Result<Built, String> {
    ensure_windows_target()?;
    let args = ["build", "-p", "abtf-ffi", "--lib", "--features", "vulkan"];
    status(cargo().current_dir(root).args(args).args(profile.flag()))?;
    status(
        cargo()
            .current_dir(root)
            .args(args)
            .args(profile.flag())
            .args(["--target", WINDOWS_TARGET]),
    )?;
    let target = target_dir(root);
    let plugin_dir = root.join(PACKAGE_DIR).join(PLUGIN_DIR);
    std::fs::create_dir_all(&plugin_dir)
        .map_err(|e| format!("cannot create {}: {e}", plugin_dir.display()))?;
    let linux_so = plugin_dir.join("libabtf.so");
    let windows_dll = plugin_dir.join("abtf.dll");
    copy_stripped(
        &target.join(profile.dir()).join("libabtf.so"),
        &linux_so,
        "strip",
    )?;
    let win_release = target.join(WINDOWS_TARGET).join(profile.dir());
    copy_stripped(
        &win_release.join("abtf.dll"),
        &windows_dll,
        "x86_64-w64-mingw32-strip",
    )?;
    eprintln!(
        "xtask: plugins in {}: libabtf.so ({} KiB), abtf.dll ({} KiB)",
        plugin_dir.display(),
        size_kib(&linux_so),
        size_kib(&windows_dll)
    );
    Ok(Built {
        plugin_dir,
        linux_so,
        windows_dll,
        windows_import_lib: win_release.join("libabtf.dll.a"),
    })
}

fn size_kib(p: &Path) -> u64 {
    std::fs::metadata(p).map(|m| m.len() / 1024).unwrap_or(0)
}

/// Copies `from` to `to` and strips debug information there (release builds keep line tables for
/// the workspace's own profiling; Unity users do not need 17 MB of them).
fn copy_stripped(from: &Path, to: &Path, strip: &str) -> Result<(), String> {
    std::fs::copy(from, to)
        .map_err(|e| format!("cannot copy {} to {}: {e}", from.display(), to.display()))?;
    status(Command::new(strip).arg("--strip-debug").arg(to))
}

/// `rustup target add` the Windows target when its standard library is missing.
pub fn ensure_windows_target() -> Result<(), String> {
    let installed = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map(|o| {
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .any(|l| l.trim() == WINDOWS_TARGET)
        })
        .unwrap_or(false);
    if installed {
        return Ok(());
    }
    status(Command::new("rustup").args(["target", "add", WINDOWS_TARGET]))
}
