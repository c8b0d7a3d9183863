//! stub
use std::path::Path;
pub fn check(_root: &Path) -> Result<(), String> { Ok(()) }
