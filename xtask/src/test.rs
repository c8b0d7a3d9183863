//! `cargo xtask test`: every test, in the order that fails fastest.

use crate::run::{cargo, status};
use std::path::Path;

/// Seconds the fuzzer runs during the test command.
const FUZZ_SECONDS: u32 = 30;

pub fn run(root: &Path) -> Result<(), String> {
    crate::run::started();
    crate::system::ensure_packages(crate::system::TEST_PACKAGES)?;
    crate::system::ensure_rust_components()?;
    step("formatting");
    status(cargo().current_dir(root).args(["fmt", "--all", "--check"]))?;
    step("clippy");
    status(cargo().current_dir(root).args([
        "clippy",
        "--workspace",
        "--all-targets",
        "--features",
        crate::run::WORKSPACE_FEATURES[1],
        "--",
        "-D",
        "warnings",
    ]))?;
    step("unit, property, round-trip, hostile-file, header, CLI, shader and GPU-upload tests");
    // The Unity stand-in loads the real plugin library, built with the Vulkan path.
    status(cargo().current_dir(root).args([
        "build",
        "-p",
        "abtf-ffi",
        "--features",
        "vulkan",
        "--lib",
    ]))?;
    let cdylib = root.join("target/debug").join(format!(
        "{}abtf{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ));
    status(
        cargo()
            .current_dir(root)
            .args(["test", "--workspace"])
            .args(crate::run::WORKSPACE_FEATURES)
            .env("ABTF_CDYLIB", &cdylib),
    )?;
    step("the .glb of `abtf fit`: the Khronos glTF Validator (every model) and three.js in headless Chromium");
    crate::gltf::run(root, &crate::unity::target_dir(root).join("debug/abtf"))?;
    step("abtf view's page in headless Chromium (the GLSL generated from shaders/abtf.hlsl) against abtf render");
    crate::view_check::run(
        root,
        &crate::unity::target_dir(root).join("debug/abtf"),
        None,
    )?;
    step("accuracy report smoke run (cargo xtask report --quick, into target/report-quick)");
    crate::report::run(root, &["--quick".to_string()])?;
    step("benchmarks compile (as tests: the tests' build, no second optimised one)");
    // `cargo test --benches`, not `cargo bench --profile dev`: the latter rebuilt the libraries as
    // units of its own, which made the next `cargo test` recompile them and relink every test binary
    // (measured with CARGO_LOG=cargo::core::compiler::fingerprint=info: StaleDependency).
    status(
        cargo()
            .current_dir(root)
            .args(["test", "--workspace", "--benches", "--no-run"])
            .args(crate::run::WORKSPACE_FEATURES),
    )?;
    step("C ABI under AddressSanitizer");
    crate::c_abi::run(root)?;
    step("Unity package without Unity (mono interop, C# stand-in, glslang shaders, Wine)");
    // A covering array of the material keywords (every triple of options); every combination:
    // `cargo xtask unity-check --all-variants`.
    // The plugins the tests built (dev profile): `cargo xtask unity-check` checks release ones.
    crate::unity::run_check(
        root,
        crate::unity::shaders::Coverage::Triples,
        crate::unity::plugins::Profile::Dev,
    )?;
    step("the abtf command line for Windows: abtf.exe under Wine gives the Linux binary's outputs");
    crate::cli_wine::run(root, crate::unity::plugins::Profile::Dev)?;
    step("fuzzing briefly");
    // Unoptimised: the optimised instrumented build costs several minutes on a cold machine for no
    // gain in a 30-second smoke run (`cargo xtask fuzz N` runs the optimised build).
    crate::fuzz::run_with(root, FUZZ_SECONDS, crate::fuzz::Build::Dev)?;
    step("all tests passed");
    Ok(())
}

fn step(what: &str) {
    crate::run::step("test", what);
}
