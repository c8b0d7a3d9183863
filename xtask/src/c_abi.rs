//! `cargo xtask c-abi`: builds libabtf, writes fixture files, compiles tests/c/abtf_c_test.c against
//! native/include/abtf.h with `-Wall -Wextra -Werror` under AddressSanitizer, LeakSanitizer and UBSan,
//! and runs it on the fixtures. Fails when the build, the compile or any C check fails.

use abtf::{
    AngleGrid, Compression, LinearImage, Metadata, ObserverFalloff, TexelFormat, WriteOptions,
};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The fixture's constant colour of grid layer `layer` (linear RGB, exact in binary16).
/// tests/c/abtf_c_test.c has the same function (`layer_colour`): keep them in step.
fn layer_colour(layer: u32) -> [f32; 4] {
    [
        (layer + 1) as f32 / 16.0,
        (layer % 3) as f32 / 4.0 + 0.125,
        1.0 - layer as f32 / 16.0,
        1.0,
    ]
}

/// Builds, compiles and runs the C test from the workspace at `root`.
pub fn run(root: &Path) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    // The same build the test command makes first (the Unity stand-in's plugin, with the Vulkan path):
    // one compile of the library, not two. The C test calls no GPU function.
    run_command(
        Command::new(&cargo)
            .args(["build", "-p", "abtf-ffi", "--features", "vulkan", "--lib"])
            .current_dir(root),
        "cargo build -p abtf-ffi --features vulkan --lib",
    )?;
    let target = match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) => root.join(dir),
        None => root.join("target"),
    };
    let lib_dir = target
        .join("debug")
        .canonicalize()
        .map_err(|e| format!("cannot find {}: {e}", target.join("debug").display()))?;

    let dir = target.join("c-abi-test");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let fixtures = write_fixtures(&dir)?;

    let exe = dir.join("abtf_c_test");
    compile_c(root, &lib_dir, "tests/c/abtf_c_test.c", &exe)?;

    // No LeakSanitizer suppressions are needed: the Rust runtime's allocations (thread-locals such as
    // the last-error message) are freed by the thread-exit and exit-time destructors before LSan runs.
    let mut test = Command::new(&exe);
    test.args(&fixtures)
        .env("ASAN_OPTIONS", "detect_leaks=1")
        .env("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
        // The panic-boundary tests live in Rust; here no panic is expected, so show it if one happens.
        .env("RUST_BACKTRACE", "1");
    run_command(&mut test, "tests/c/abtf_c_test")?;

    // The example a user copies from must build warning-free and run on a real file too.
    let example = dir.join("abtf_info");
    compile_c(root, &lib_dir, "examples/c/abtf_info.c", &example)?;
    run_command(
        Command::new(&example).arg(&fixtures[0]),
        "examples/c/abtf_info",
    )
}

/// Compiles the C program `source` (relative to `root`) against the header and libabtf in `lib_dir`,
/// with every warning an error and AddressSanitizer + UBSan on.
fn compile_c(root: &Path, lib_dir: &Path, source: &str, exe: &Path) -> Result<(), String> {
    let mut cc = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()));
    cc.args([
        "-std=c11",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-g",
        "-fsanitize=address,undefined",
        "-fno-sanitize-recover=all",
        "-fno-omit-frame-pointer",
        "-pthread",
    ])
    .arg("-I")
    .arg(root.join("native/include"))
    .arg(root.join(source))
    .arg("-o")
    .arg(exe)
    .arg("-L")
    .arg(lib_dir)
    .arg("-labtf")
    .arg(format!("-Wl,-rpath,{}", lib_dir.display()))
    .arg("-lm");
    run_command(&mut cc, &format!("compiling {source}"))
}

/// Runs `cmd` with its output shown; an error unless it exits 0.
fn run_command(cmd: &mut Command, what: &str) -> Result<(), String> {
    let status = cmd
        .status()
        .map_err(|e| format!("{what}: cannot start {:?}: {e}", cmd.get_program()))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

/// Writes the five fixtures the C program takes, in its argument order.
pub(crate) fn write_fixtures(dir: &Path) -> Result<Vec<PathBuf>, String> {
    fn e(what: &'static str) -> impl Fn(abtf::Error) -> String {
        move |err| format!("{what}: {err}")
    }
    let grid = AngleGrid::new(vec![0.0, 30.0, 60.0], vec![0.0, 120.0, 240.0]).map_err(e("grid"))?;
    let layers: Vec<LinearImage> = (0..grid.measured_node_count())
        .map(|i| LinearImage::filled(8, 4, layer_colour(i)))
        .collect();
    let metadata = Metadata {
        name: "c-abi-fixture".into(),
        size_mm: [40.0, 20.0],
        observer_falloff: ObserverFalloff {
            strength: 0.5,
            exponent: 2.0,
        },
        ..Metadata::default()
    };
    let valid = dir.join("valid.abtf");
    let lz4_mips = dir.join("lz4-mips.abtf");
    for (path, mips, compression) in [
        (&valid, false, Compression::None),
        (&lz4_mips, true, Compression::Lz4),
    ] {
        let opts = WriteOptions {
            texel_format: TexelFormat::Rgba16Float,
            mips,
            compression,
            metadata: metadata.clone(),
            ..WriteOptions::default()
        };
        abtf::write_material(path, grid.clone(), &layers, opts).map_err(e("writing a fixture"))?;
    }

    let bytes =
        std::fs::read(&valid).map_err(|err| format!("reading {}: {err}", valid.display()))?;
    let file = abtf::MaterialFile::open(&valid).map_err(e("reopening the fixture"))?;
    let entry = file.entry(4, 0).map_err(e("layer 4"))?;
    let write = |name: &str, data: &[u8]| -> Result<PathBuf, String> {
        let path = dir.join(name);
        std::fs::write(&path, data).map_err(|err| format!("writing {}: {err}", path.display()))?;
        Ok(path)
    };
    // A flipped byte inside layer 4's blob: the file opens, reading layer 4 mip 0 is a CHECKSUM error.
    let mut corrupt_layer = bytes.clone();
    corrupt_layer[entry.offset as usize + 5] ^= 0x40;
    // A flipped byte of the header's width: the header checksum fails at open.
    let mut corrupt_header = bytes.clone();
    corrupt_header[16] ^= 0x01;
    Ok(vec![
        valid,
        lz4_mips,
        write("corrupt-layer.abtf", &corrupt_layer)?,
        write("corrupt-header.abtf", &corrupt_header)?,
        // Cut inside the chunk table: a FORMAT error at open.
        write("truncated.abtf", &bytes[..100])?,
    ])
}
