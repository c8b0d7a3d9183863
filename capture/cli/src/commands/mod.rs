//! The file commands of the `abtf` command line, each a module owning its arguments and its run
//! (espflash style); `main` only parses and dispatches. The capture commands are abtf-capture's
//! (`abtf_capture::commands`), flattened into the same list.

use abtf_capture::error::Result;

pub mod assemble;
pub mod contact_sheet;
pub mod convert;
pub mod diff;
pub mod fit;
pub mod inspect;
pub mod plan;
pub mod render;
pub mod tile;
pub mod validate;
pub mod view;

/// Every command of `abtf`.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Write a material in another representation: raw layers (rgba8-srgb, rgba8, rgba16f), BC7 / BC6H blocks (bc7, bc7-srgb, bc6h) or a PCA
    /// with K basis functions and f16 or 8-bit coefficients (pca4-f16 … pca16-u8).
    Convert(convert::Args),
    /// Build an .abtf file from captured images listed in a FRAMES.csv manifest.
    Assemble(assemble::Args),
    /// Print what a file holds: size, texel format, grid, layers, compression, metadata.
    Inspect(inspect::Args),
    /// Read every layer and mip and check every checksum; exit 1 naming the first bad part.
    Validate(validate::Args),
    /// Render a preview through the CPU reference evaluation.
    Render(render::Args),
    /// Which layers a scene can ever read (a superset), the remap a compacted upload needs, and the
    /// shader keywords it needs.
    Plan(plan::Args),
    /// Every layer as a labelled thumbnail on one picture (rows = θ rings, columns = φ, pole first).
    ContactSheet(contact_sheet::Args),
    /// Compare two materials on the same grid: per-node and overall PSNR and max abs error (linear; a
    /// PCA through its reconstructed nodes).
    Diff(diff::Args),
    /// Make a material cover a large surface: `--method wrap` joins its opposite borders by a
    /// minimum-error cut over an overlap band; `--method wang` builds 16 Wang tiles (a 4 × 4 atlas the
    /// renderer lays out without repeats). Cuts are chosen on features spanning the layers; every
    /// texel is a copy of a measured texel. Raw, BC and PCA files (a PCA keeps its basis).
    Tile(tile::Args),
    /// Fit an analytic material (glTF PBR: base colour, normal, roughness, F0, anisotropy) to every
    /// texel: PBR maps with their conventions, a residual map, a JSON report and a .glb.
    Fit(fit::Args),
    /// Look at one or two captures in the browser: a page on 127.0.0.1 (a per-run token in the URL)
    /// draws the material on a plane under a draggable light (WebGL2, the shaders' own lookup).
    View(view::Args),
    #[command(flatten)]
    Capture(abtf_capture::commands::Command),
}

/// Runs one command; `quiet`: no progress bars.
pub fn run(command: Command, quiet: bool) -> Result<()> {
    match command {
        Command::Convert(args) => convert::run(args, quiet),
        Command::Assemble(args) => assemble::run(args, quiet),
        Command::Inspect(args) => inspect::run(args, quiet),
        Command::Validate(args) => validate::run(args, quiet),
        Command::Render(args) => render::run(args, quiet),
        Command::Plan(args) => plan::run(args, quiet),
        Command::ContactSheet(args) => contact_sheet::run(args, quiet),
        Command::Diff(args) => diff::run(args, quiet),
        Command::Tile(args) => tile::run(args, quiet),
        Command::Fit(args) => fit::run(args, quiet),
        Command::View(args) => view::run(args, quiet),
        // `--view`: the scan with the live viewer beside it (crate::view::live).
        Command::Capture(c) => match c.live_view().cloned() {
            Some(view) => crate::view::live::run(c, &view, quiet),
            None => abtf_capture::commands::run(c, quiet),
        },
    }
}
