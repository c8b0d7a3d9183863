//! Setting up a fresh Debian/Ubuntu machine: the system packages and Rust components a command needs,
//! installed only when missing.

use std::process::Command;

/// Debian packages every test run needs: a C compiler with AddressSanitizer/UBSan runtimes (the C ABI
/// test), pkg-config, and a real Vulkan driver on the CPU (lavapipe) with the Khronos validation layer
/// and glslang for the shader and upload tests, OpenCV with clang (bindgen) for frame registration, and
/// Aravis (GenICam cameras; libusb's headers for its pkg-config file) with its fake GigE Vision camera,
/// and the Unity package's mono, MinGW-w64 and Wine.
pub const TEST_PACKAGES: &[&str] = &[
    "gcc",
    "libc6-dev",
    "libasan8",
    "libubsan1",
    "pkg-config",
    "mesa-vulkan-drivers",
    "libvulkan1",
    "vulkan-validationlayers",
    "glslang-tools",
    // `abtf view`'s fragment shader: HLSL → SPIR-V (glslang) → GLSL ES 3.00 (xtask/src/web_shader.rs).
    "spirv-cross",
    "libopencv-dev",
    "clang",
    "libclang-dev",
    "libaravis-dev",
    "libusb-1.0-0-dev",
    "aravis-tools",
    // The Unity package's checks (UNITY_PACKAGES).
    "mono-mcs",
    "mono-devel",
    "gcc-mingw-w64-x86-64",
    "wine",
    "wine64",
];

/// Debian packages the Unity package's checks need (`cargo xtask unity-check`): mono's C# compiler
/// and runtime, the MinGW-w64 cross compiler for the Windows plugin and C test, and Wine to run it.
pub const UNITY_PACKAGES: &[&str] = &[
    "mono-mcs",
    "mono-devel",
    "gcc-mingw-w64-x86-64",
    "wine",
    "wine64",
    "glslang-tools",
];

fn installed(package: &str) -> bool {
    Command::new("dpkg-query")
        .args(["-W", "-f=${Status}", package])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).contains("install ok installed"))
        .unwrap_or(false)
}

/// Installs the missing ones of `packages` with apt-get (through sudo when not root).
pub fn ensure_packages(packages: &[&str]) -> Result<(), String> {
    if Command::new("dpkg-query")
        .arg("--version")
        .output()
        .is_err()
    {
        eprintln!("xtask: not a Debian/Ubuntu system; make sure these are installed: {packages:?}");
        return Ok(());
    }
    let missing: Vec<&str> = packages.iter().copied().filter(|p| !installed(p)).collect();
    if missing.is_empty() {
        return Ok(());
    }
    eprintln!(
        "xtask: installing missing system packages: {}",
        missing.join(" ")
    );
    let root = Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
        .unwrap_or(false);
    let apt = |args: &[&str]| -> Result<(), String> {
        let mut cmd = if root {
            Command::new("apt-get")
        } else {
            let mut c = Command::new("sudo");
            c.arg("apt-get");
            c
        };
        cmd.args(args).env("DEBIAN_FRONTEND", "noninteractive");
        crate::run::status(&mut cmd)
    };
    apt(&["update", "-q"])?;
    let mut args = vec!["install", "-y", "-q", "--no-install-recommends"];
    args.extend(&missing);
    apt(&args)
}

/// Makes sure rustfmt and clippy are available to cargo.
pub fn ensure_rust_components() -> Result<(), String> {
    let has = |sub: &str| {
        Command::new("cargo")
            .args([sub, "--version"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false)
    };
    if has("fmt") && has("clippy") {
        return Ok(());
    }
    crate::run::status(Command::new("rustup").args(["component", "add", "rustfmt", "clippy"]))
}
