//! The sphere both pictures of a material use — `abtf render --shape sphere` (the CPU reference) and
//! the sphere of the `.glb` that `abtf fit` writes — mapped the same way, so the two can be compared
//! pixel for pixel (xtask/src/gltf.rs).

/// Tiles of the material around the sphere's equator; each keeps the sample's aspect at the equator.
pub const SPHERE_TILES_AROUND: f64 = 4.0;
