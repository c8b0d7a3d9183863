//! `abtf view`: its arguments and its run.
//!
//! Look at one or two captures in the browser: a local page (WebGL2) drawing the material on a plane
//! under a draggable light, served from 127.0.0.1 with a per-run token.

use crate::view::{view, ViewOptions};
use abtf_capture::error::Result;
use std::path::PathBuf;

/// Look at one or two captures in the browser.
#[derive(clap::Args)]
pub struct Args {
    /// The .abtf file to show.
    pub file: PathBuf,
    /// A second .abtf file, drawn beside the first under the same light.
    pub file2: Option<PathBuf>,
    /// The port on 127.0.0.1 (0: a free one).
    #[arg(long, default_value_t = 0)]
    pub port: u16,
    /// Print the URL only; do not open a browser.
    #[arg(long)]
    pub no_open: bool,
}

/// Runs `abtf view` until Ctrl-C; `quiet` changes nothing (the URL is the output).
pub fn run(args: Args, _quiet: bool) -> Result<()> {
    let Args {
        file,
        file2,
        port,
        no_open,
    } = args;
    view(&ViewOptions {
        files: std::iter::once(file).chain(file2).collect(),
        port,
        open: !no_open,
    })
}
