//! `cargo xtask header`: regenerates native/include/abtf.h from native/ffi/src/ffi/ with cbindgen and
//! native/ffi/cbindgen.toml. native/ffi/tests/header.rs makes the same call and fails when the checked-in
//! header differs, so keep the two in step (same config path, same crate directory).

use std::path::Path;

/// The header generated from the crate at `root/native/ffi`, as bytes.
pub fn generate(root: &Path) -> Result<Vec<u8>, String> {
    let crate_dir = root.join("native/ffi");
    let config_path = crate_dir.join("cbindgen.toml");
    let config = cbindgen::Config::from_file(&config_path)
        .map_err(|e| format!("cannot read {}: {e}", config_path.display()))?;
    let bindings = cbindgen::Builder::new()
        .with_src(crate_dir.join("src/ffi/mod.rs"))
        .with_config(config)
        .generate()
        .map_err(|e| format!("cbindgen failed on {}: {e}", crate_dir.display()))?;
    let mut out = Vec::new();
    bindings.write(&mut out);
    Ok(out)
}

/// Regenerates native/include/abtf.h under `root` (written atomically: abtf::atomic_file).
pub fn run(root: &Path) -> Result<(), String> {
    let header = generate(root)?;
    let path = root.join("native/include/abtf.h");
    if std::fs::read(&path).ok().as_deref() == Some(&header[..]) {
        println!("{} is up to date", path.display());
        return Ok(());
    }
    abtf::atomic_file::write_atomic(&path, &header).map_err(|e| e.to_string())?;
    println!("wrote {}", path.display());
    Ok(())
}
