//! The checked-in C header is what cbindgen makes of native/ffi/src/ffi/ with native/ffi/cbindgen.toml.
//! `ABTF_BLESS=1 cargo test -p abtf-ffi --test header` (or `cargo xtask header`) rewrites it.

use std::path::Path;

#[test]
fn the_checked_in_header_matches_the_ffi_module() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    // Same inputs as xtask/src/header.rs: the crate directory and its cbindgen.toml.
    let config_path = crate_dir.join("cbindgen.toml");
    let config = cbindgen::Config::from_file(&config_path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", config_path.display()));
    let bindings = cbindgen::Builder::new()
        .with_src(crate_dir.join("src/ffi/mod.rs"))
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header");
    let mut generated = Vec::new();
    bindings.write(&mut generated);

    let path = crate_dir.join("../include/abtf.h");
    if std::env::var_os("ABTF_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&path, &generated).unwrap();
        return;
    }
    let checked_in = std::fs::read(&path).unwrap_or_default();
    if checked_in != generated {
        let first_diff = checked_in
            .split(|&b| b == b'\n')
            .zip(generated.split(|&b| b == b'\n'))
            .position(|(a, b)| a != b)
            .map_or_else(
                || "the files differ in length".to_owned(),
                |i| format!("first difference at line {}", i + 1),
            );
        panic!("native/include/abtf.h is stale: run `cargo xtask header` ({first_diff})");
    }
}
