//! stub
use std::path::Path;
pub fn check(_root: &Path) -> Result<(), String> { Ok(()) }
pub fn sync_hlsl(_root: &Path) -> Result<(), String> { Ok(()) }
