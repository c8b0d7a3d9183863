//! `cargo xtask <command>`: the project's set-up, test and maintenance commands (see README.md).

mod c_abi;
mod cli_wine;
mod demo;
mod fuzz;
mod gltf;
mod header;
mod keywords;
mod peak_rss;
mod report;
mod run;
mod soak;
mod system;
mod test;
mod unity;
mod view_check;
mod web_shader;

const USAGE: &str = "usage: cargo xtask <command>
  demo          the simulated rig end to end: simulate, process, diff, validate, previews, contact sheet
  test          every test (installs missing system packages first)
  header        regenerate native/include/abtf.h from native/ffi/src/ffi/
  keywords      regenerate the Unity package's C# keyword names from native/src/keyword.rs
  c-abi         build libabtf and run the C test program under AddressSanitizer
  cli-wine      cross-build abtf.exe (no default features) and check its outputs under Wine equal Linux's
  web-shader    regenerate abtf view's WebGL2 fragment shader (capture/cli/src/view/abtf_web.frag.glsl)
                from shaders/web/abtf_web.hlsl: glslang → SPIR-V → SPIRV-Cross → GLSL ES 3.00
  view-check    abtf view's page in headless Chromium (WebGL2) against abtf render, pixel for pixel
  gltf          the .glb files of `abtf fit` (every model) through the Khronos glTF Validator (npm)
  fuzz [SECS]   run the fuzz targets: file format, rig line parser (default 60 s each)
  soak [N]      N (default 200) faulted simulated scans: recovered / stopped clearly / wrong angles (0)
  unity-plugins build libabtf.so + abtf.dll into unity-package/Runtime/Plugins/x86_64
  unity-check [--all-variants]
                the Unity package without Unity: mono interop test, C# vs a Unity API stand-in,
                shaders through glslang (every triple of material keyword options; --all-variants:
                every combination), the C test under Wine
  unity-shaders [--all-variants]
                only the shader step of unity-check, on unity-package/ as it is (no plugins, no
                tarball): with ABTF_UNITY_BUILTIN_SHADERS / ABTF_UNITY_URP_PACKAGES /
                ABTF_UNITY_HDRP_PACKAGES also against copies of Unity's own Built-in includes / URP,
                HDRP and SRP core packages
  unity-lit-names
                only the fit materials' Lit property and keyword names (unity-package/Runtime/Core/
                AbtfLitTargets.cs) against the Lit shaders of the copies those variables name (also
                part of unity-check and unity-shaders)
  unity-glslang-copy SRC DST
                the glslang-compilable copy of the SRP packages in SRC (a project's Packages/) that
                those checks use, into DST (to compile a pass by hand)
  unity-sync    copy shaders/abtf.hlsl into unity-package/ShaderLibrary
  unity-package the package tarball (npm pack layout) in target/, for Add package from tarball
  unity-sample  the Unity demo sample's .abtf files (abtf synthesize + assemble) in target/unity-sample
  report [--quick] [--size N]
                measure accuracy vs time (representations, orders, capture density, scene plans)
                into docs/accuracy-vs-time.md and docs/images/ (--quick: a smoke run into target/)
  peak-rss [--abtf PATH]... [--sizes 512,1024,2048] [--process-sizes LIST] [--dir DIR] [--fresh]
                peak memory (GNU time %M) of validate, diff, contact-sheet, convert, render, process
                run by a built abtf (default target/release/abtf) on materials it makes at each side";

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace root")
        .to_path_buf();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("demo") => demo::run(&root),
        Some("test") => test::run(&root),
        Some("header") => header::run(&root),
        Some("keywords") => keywords::run(&root),
        Some("c-abi") => c_abi::run(&root),
        Some("cli-wine") => system::ensure_packages(system::UNITY_PACKAGES)
            .and_then(|()| cli_wine::run(&root, unity::plugins::Profile::Release)),
        Some("unity-plugins") => unity::run_plugins(&root),
        Some("unity-check") => unity::run_check(
            &root,
            if args.iter().any(|a| a == "--all-variants") {
                unity::shaders::Coverage::All
            } else {
                unity::shaders::Coverage::Triples
            },
            unity::plugins::Profile::Release,
        ),
        Some("unity-shaders") => {
            crate::system::ensure_packages(&["glslang-tools"]).and_then(|()| {
                unity::shaders::check(
                    &root,
                    &root.join(unity::PACKAGE_DIR),
                    if args.iter().any(|a| a == "--all-variants") {
                        unity::shaders::Coverage::All
                    } else {
                        unity::shaders::Coverage::Triples
                    },
                )
            })
        }
        Some("unity-lit-names") => {
            unity::lit_names::check(&root.join(unity::PACKAGE_DIR)).map(|_| ())
        }
        Some("unity-glslang-copy") => match (args.get(1), args.get(2)) {
            (Some(src), Some(dst)) => {
                unity::shaders::glslang_copy(std::path::Path::new(src), std::path::Path::new(dst))
            }
            _ => Err("unity-glslang-copy: name SRC (a Packages/ folder) and DST".into()),
        },
        Some("unity-sync") => unity::run_sync(&root),
        Some("unity-sample") => unity::run_sample(&root),
        Some("unity-package") => unity::tarball::run(&root).map(|_| ()),
        Some("report") => report::run(&root, &args[1..]),
        Some("gltf") => gltf::check(&root),
        Some("web-shader") => web_shader::run(&root),
        Some("view-check") => view_check::check(&root, &args[1..]),
        Some("peak-rss") => peak_rss::run(&root, &args[1..]),
        Some("fuzz") => match args.get(1).map(|s| s.parse::<u32>()) {
            None => fuzz::run(&root, 60),
            Some(Ok(secs)) => fuzz::run(&root, secs),
            Some(Err(_)) => Err(format!("fuzz: `{}` is not a number of seconds", args[1])),
        },
        Some("soak") => match args.get(1).map(|s| s.parse::<u64>()) {
            None => soak::run(&root, 200),
            Some(Ok(n)) if n > 0 => soak::run(&root, n),
            _ => Err(format!("soak: `{}` is not a number of scans", args[1])),
        },
        _ => Err(USAGE.to_owned()),
    };
    if let Err(e) = result {
        eprintln!("xtask: {e}");
        std::process::exit(1);
    }
}
