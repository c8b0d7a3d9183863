//! ABTF — Approximate Bi-directional Texturing Function materials.
//!
//! A material is a stack of images of a flat sample, one per measured light direction (θ, φ), seen from
//! straight above. This crate holds the file format ([`MaterialFile`], [`Writer`]; native/FORMAT.md),
//! the one definition of the θ/φ lookup ([`lookup`]), the CPU reference evaluation
//! ([`Material::evaluate`]), PCA and block decoding, SH projection, tiling maths and scene plans. Pure
//! Rust: the C ABI, the Unity plugin interface and the Vulkan uploader are the crate `abtf-ffi`
//! (native/ffi/, the library Unity loads), which depends on this one and nothing depends on.
//!
//! Features: `write` adds everything that makes files (the [`Writer`], the compressors' encode side,
//! PCA fitting, [`convert`](crate::convert::convert), the [`atomic_file`] writer); the Unity plugin
//! ships without it. `fit` (implied by `write`) adds the analytic fit ([`analytic_fit`], [`fitted`]),
//! which the plugin enables for its importer.
//!
//! Conventions: tangent space has x along u (left → right), y along v (bottom → top), z along the normal;
//! angles are degrees; stored values are linear radiance ratios with cos θ included.
#![warn(unsafe_op_in_unsafe_fn)]

pub mod analytic;
#[cfg(feature = "fit")]
pub mod analytic_fit;
pub mod analytic_maps;
pub mod array_split;
#[cfg(feature = "write")]
pub mod atomic_file;
pub mod block;
pub mod compact;
pub mod compression;
pub mod convert;
pub mod error;
#[cfg(feature = "fit")]
pub mod fitted;
pub mod grid;
pub mod image;
pub mod keyword;
pub mod layout;
pub mod limits;
pub mod lookup;
pub mod material;
pub mod metadata;
pub mod pca;
/// PCA fitting and projection (the writer side of [`pca`]): a module of its own, so [`pca`] and the
/// reader do not depend on each other through it.
#[cfg(feature = "write")]
pub mod pca_fit;
pub mod plan;
pub mod reader;
pub mod sampler;
pub mod sh;
pub mod source;
pub mod subset;
pub mod texel;
pub mod tiling;
#[cfg(feature = "write")]
pub mod writer;

pub use block::{BlockFormat, BlockQuality};
pub use error::{Error, Result};
pub use grid::AngleGrid;
pub use image::LinearImage;
pub use layout::Compression;
pub use limits::Limits;
pub use lookup::{AnyTaps, WideTaps};
pub use lookup::{Interpolation, Taps};
pub use material::Material;
pub use metadata::{Metadata, ObserverFalloff};
pub use pca::{CoefficientFormat, PcaBasis, Representation};
pub use reader::MaterialFile;
pub use source::NodeSource;
pub use texel::TexelFormat;
pub use tiling::Tiling;
#[cfg(feature = "write")]
pub use writer::{write_material, WriteOptions, Writer};
// Scene-driven loading (issue 6).
pub use compact::CompactLayers;
pub use plan::{Keywords, LayerPlan, Scene, SceneLight};
pub use subset::LayerSubset;
