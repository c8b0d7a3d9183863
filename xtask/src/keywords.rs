//! `cargo xtask keywords`: writes the Unity package's C# keyword constants from the one list in the
//! `abtf` crate (native/src/keyword.rs). native/ffi/tests/keywords.rs fails while the checked-in file is stale.

use std::path::Path;

/// Where the generated C# lives, relative to the workspace root.
pub const CSHARP_PATH: &str = "unity-package/Runtime/Core/AbtfKeywords.cs";

pub fn run(root: &Path) -> Result<(), String> {
    let path = root.join(CSHARP_PATH);
    let source = abtf::keyword::csharp_source();
    if std::fs::read_to_string(&path).ok().as_deref() == Some(source.as_str()) {
        println!("{} is up to date", path.display());
        return Ok(());
    }
    abtf::atomic_file::write_atomic(&path, source.as_bytes()).map_err(|e| e.to_string())?;
    println!("wrote {}", path.display());
    Ok(())
}
