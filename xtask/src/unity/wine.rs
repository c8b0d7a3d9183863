//! stub
use std::path::{Path, PathBuf};
use super::plugins::Built;
pub fn c_test(_root: &Path, _b: &Built, _f: &[PathBuf]) -> Result<(), String> { Ok(()) }
