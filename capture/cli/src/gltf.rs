//! A binary glTF 2.0 file (`.glb`) carrying a fitted material (`abtf fit`) on a plane the size of the
//! sample and on a sphere: positions, normals, tangents (the material's +u, with the bitangent its +v:
//! w = +1) and texture coordinates; the maps embedded as PNG images.
//!
//! The conventions, as glTF 2.0 defines them (§ 3.7.2.1 meshes, § 3.9 materials, § 3.8 textures):
//! texture coordinate (0, 0) is the image's top-left corner, so a point of the sample at (u, v)
//! (v up) has TEXCOORD_0 = (u, 1 − v); the normal map's +Y is the bitangent (+v), OpenGL style. Units
//! are metres, +Y up: the plane lies in the XZ plane facing +Y, the material's +u along +X and +v
//! along −Z (away from a viewer looking down −Z... seen from above, u right and v away).
//!
//! Extensions used, none required (a viewer without them shows the metallic-roughness base):
//! `KHR_materials_specular` (F0 as `specularColorFactor` × `specularColorTexture`), and for an
//! anisotropic fit `KHR_materials_anisotropy` (`anisotropyTexture`, strength 1, rotation 0).

use abtf::analytic::AnalyticModel;
use serde_json::{json, Value};

/// What goes into the .glb: the material's name and size, the model it was fitted with, and the
/// maps' PNG bytes (module docs of `crate::fit` for their channels).
pub struct GlbMaterial<'a> {
    pub name: String,
    /// Width and height of the sample, metres.
    pub size_m: [f64; 2],
    /// The maps' width over their height, texels (the sphere's tile aspect).
    pub aspect: f64,
    pub model: AnalyticModel,
    pub specular_color_factor: f64,
    pub base_color: &'a [u8],
    pub normal: &'a [u8],
    pub metallic_roughness: &'a [u8],
    pub specular_color: &'a [u8],
    pub anisotropy: &'a [u8],
}

/// One mesh's vertices (position, normal, tangent xyzw, texcoord) and triangle indices.
#[derive(Default)]
struct Mesh {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    tangents: Vec<[f32; 4]>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<u32>,
}

fn normalised(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}

/// The sample as a plane, `w × h` metres, centred at the origin, facing +Y.
fn plane(w: f32, h: f32) -> Mesh {
    let mut m = Mesh::default();
    for (u, v) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
        m.positions.push([(u - 0.5) * w, 0.0, -(v - 0.5) * h]);
        m.normals.push([0.0, 1.0, 0.0]);
        m.tangents.push([1.0, 0.0, 0.0, 1.0]);
        m.uvs.push([u, 1.0 - v]);
    }
    // Counter-clockwise seen from +Y.
    m.indices = vec![0, 1, 2, 0, 2, 3];
    m
}

/// The material's tiles around the sphere's equator: `abtf render --shape sphere`'s default
/// (`crate::sphere::SPHERE_TILES_AROUND`), so the .glb's sphere and the CPU reference's are the same
/// picture.
const SPHERE_TILES: f32 = crate::sphere::SPHERE_TILES_AROUND as f32;

/// A UV sphere of `radius` metres mapped as `abtf render --shape sphere` maps it: longitude λ =
/// atan2(x, z) (0 facing +Z, the seam at the back), latitude β = asin(y); the sample's u =
/// [`SPHERE_TILES`] · (λ / 2π + ½) and v = [`SPHERE_TILES`] / 2 · `aspect` · (β / π + ½), so each tile
/// keeps the sample's aspect (`aspect` = width / height) at the equator. The tangent is ∂p/∂λ (where u
/// grows), the bitangent N × T points where v grows.
fn sphere(radius: f32, segments: u32, rings: u32, aspect: f32) -> Mesh {
    let mut m = Mesh::default();
    let pi = std::f32::consts::PI;
    for r in 0..=rings {
        let fv = r as f32 / rings as f32;
        let lat = (fv - 0.5) * pi;
        for s in 0..=segments {
            let fu = s as f32 / segments as f32;
            let lon = (fu - 0.5) * std::f32::consts::TAU;
            let n = normalised([lon.sin() * lat.cos(), lat.sin(), lon.cos() * lat.cos()]);
            m.positions.push(n.map(|c| c * radius));
            m.normals.push(n);
            // ∂p/∂λ normalised, never zero (also at the poles' duplicated vertices).
            m.tangents.push([lon.cos(), 0.0, -lon.sin(), 1.0]);
            let u = SPHERE_TILES * fu;
            let v = SPHERE_TILES / 2.0 * aspect * fv;
            m.uvs.push([u, 1.0 - v]);
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + 1;
            let c = a + row;
            let d = c + 1;
            // Outward-facing, counter-clockwise.
            m.indices.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    m
}

/// Appends `bytes` to the binary chunk, padded to 4 bytes; returns its bufferView index.
fn push_view(
    bin: &mut Vec<u8>,
    views: &mut Vec<Value>,
    bytes: &[u8],
    target: Option<u32>,
) -> usize {
    let offset = bin.len();
    bin.extend_from_slice(bytes);
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let mut view = json!({ "buffer": 0, "byteOffset": offset, "byteLength": bytes.len() });
    if let Some(t) = target {
        view["target"] = json!(t);
    }
    views.push(view);
    views.len() - 1
}

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;

fn floats<const N: usize>(v: &[[f32; N]]) -> Vec<u8> {
    v.iter()
        .flat_map(|a| a.iter().flat_map(|c| c.to_le_bytes()))
        .collect()
}

/// Adds `mesh`'s accessors; returns the primitive's attributes object and its indices accessor.
fn push_mesh(
    mesh: &Mesh,
    bin: &mut Vec<u8>,
    views: &mut Vec<Value>,
    accessors: &mut Vec<Value>,
) -> (Value, usize) {
    let n = mesh.positions.len();
    let mut add = |bytes: Vec<u8>,
                   target,
                   component,
                   count: usize,
                   ty: &str,
                   minmax: Option<(Value, Value)>| {
        let view = push_view(bin, views, &bytes, Some(target));
        let mut a =
            json!({ "bufferView": view, "componentType": component, "count": count, "type": ty });
        if let Some((min, max)) = minmax {
            a["min"] = min;
            a["max"] = max;
        }
        accessors.push(a);
        accessors.len() - 1
    };
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in &mesh.positions {
        for c in 0..3 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    let pos = add(
        floats(&mesh.positions),
        ARRAY_BUFFER,
        FLOAT,
        n,
        "VEC3",
        Some((json!(lo), json!(hi))),
    );
    let nor = add(floats(&mesh.normals), ARRAY_BUFFER, FLOAT, n, "VEC3", None);
    let tan = add(floats(&mesh.tangents), ARRAY_BUFFER, FLOAT, n, "VEC4", None);
    let uv = add(floats(&mesh.uvs), ARRAY_BUFFER, FLOAT, n, "VEC2", None);
    let idx = if n <= usize::from(u16::MAX) {
        let bytes: Vec<u8> = mesh
            .indices
            .iter()
            .flat_map(|&i| (i as u16).to_le_bytes())
            .collect();
        add(
            bytes,
            ELEMENT_ARRAY_BUFFER,
            UNSIGNED_SHORT,
            mesh.indices.len(),
            "SCALAR",
            None,
        )
    } else {
        let bytes: Vec<u8> = mesh.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        add(
            bytes,
            ELEMENT_ARRAY_BUFFER,
            UNSIGNED_INT,
            mesh.indices.len(),
            "SCALAR",
            None,
        )
    };
    (
        json!({ "POSITION": pos, "NORMAL": nor, "TANGENT": tan, "TEXCOORD_0": uv }),
        idx,
    )
}

/// The .glb's bytes: a scene of the plane (at −X) and the sphere (at +X) carrying the material.
pub fn material_glb(m: &GlbMaterial) -> Vec<u8> {
    let mut bin = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let (w, h) = (m.size_m[0].max(1e-3) as f32, m.size_m[1].max(1e-3) as f32);
    let radius = 0.5 * w.min(h);
    let (plane_attrs, plane_idx) = push_mesh(&plane(w, h), &mut bin, &mut views, &mut accessors);
    let (sphere_attrs, sphere_idx) = push_mesh(
        &sphere(radius, 128, 64, m.aspect as f32),
        &mut bin,
        &mut views,
        &mut accessors,
    );

    let anisotropic = m.model == AnalyticModel::GgxAniso;
    let mut pngs: Vec<(&str, &[u8])> = vec![
        ("base_color", m.base_color),
        ("normal", m.normal),
        ("metallic_roughness", m.metallic_roughness),
        ("specular_color", m.specular_color),
    ];
    if anisotropic {
        pngs.push(("anisotropy", m.anisotropy));
    }
    let mut images = Vec::new();
    let mut textures = Vec::new();
    for (name, bytes) in &pngs {
        let view = push_view(&mut bin, &mut views, bytes, None);
        images.push(json!({ "name": name, "bufferView": view, "mimeType": "image/png" }));
        textures.push(json!({ "sampler": 0, "source": images.len() - 1, "name": name }));
    }
    let tex = |i: usize| json!({ "index": i });
    let specular_factor = if m.model == AnalyticModel::Lambert {
        0.0
    } else {
        1.0
    };
    let f = m.specular_color_factor;
    let mut extensions = json!({
        "KHR_materials_specular": {
            "specularFactor": specular_factor,
            "specularColorFactor": [f, f, f],
            "specularColorTexture": tex(3),
        }
    });
    let mut used = vec!["KHR_materials_specular"];
    if anisotropic {
        extensions["KHR_materials_anisotropy"] = json!({
            "anisotropyStrength": 1.0,
            "anisotropyRotation": 0.0,
            "anisotropyTexture": tex(4),
        });
        used.push("KHR_materials_anisotropy");
    }
    let material = json!({
        "name": m.name,
        "pbrMetallicRoughness": {
            "baseColorTexture": tex(0),
            "metallicFactor": 0.0,
            "roughnessFactor": 1.0,
            "metallicRoughnessTexture": tex(2),
        },
        "normalTexture": tex(1),
        "extensions": extensions,
    });
    let gap = 0.1 * w.max(h);
    let doc = json!({
        "asset": { "version": "2.0", "generator": concat!("abtf fit ", env!("CARGO_PKG_VERSION")) },
        "extensionsUsed": used,
        "scene": 0,
        "scenes": [{ "name": "abtf fit", "nodes": [0, 1] }],
        "nodes": [
            { "name": "plane", "mesh": 0, "translation": [-(0.5 * w + gap) as f64, 0.0, 0.0] },
            { "name": "sphere", "mesh": 1, "translation": [(radius + gap) as f64, radius as f64, 0.0] },
        ],
        "meshes": [
            { "name": "plane", "primitives": [{ "attributes": plane_attrs, "indices": plane_idx, "material": 0 }] },
            { "name": "sphere", "primitives": [{ "attributes": sphere_attrs, "indices": sphere_idx, "material": 0 }] },
        ],
        "materials": [material],
        "textures": textures,
        "images": images,
        // Linear filtering with mipmaps, repeating (the fitted maps of a tiled material repeat).
        "samplers": [{ "magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497 }],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{ "byteLength": bin.len() }],
    });
    let mut json_bytes = serde_json::to_vec(&doc).expect("the glTF JSON serialises");
    while json_bytes.len() % 4 != 0 {
        json_bytes.push(b' ');
    }
    let total = 12 + 8 + json_bytes.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json_bytes);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sphere_is_closed_outward_and_its_tangents_follow_u() {
        let s = sphere(1.0, 16, 8, 1.0);
        for tri in s.indices.chunks(3) {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| s.positions[i as usize]);
            let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let n = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            let centre = [
                (a[0] + b[0] + c[0]) / 3.0,
                (a[1] + b[1] + c[1]) / 3.0,
                (a[2] + b[2] + c[2]) / 3.0,
            ];
            let area2 = n.iter().map(|x| x * x).sum::<f32>();
            if area2 > 1e-12 {
                assert!(
                    n[0] * centre[0] + n[1] * centre[1] + n[2] * centre[2] > 0.0,
                    "inward triangle"
                );
            }
        }
        // The tangent points where u grows: the next vertex along the ring.
        let row = 17;
        for r in 1..8 {
            for k in 0..16 {
                let i = r * row + k;
                let d: Vec<f32> = (0..3)
                    .map(|c| s.positions[i + 1][c] - s.positions[i][c])
                    .collect();
                let t = s.tangents[i];
                assert!(d[0] * t[0] + d[1] * t[1] + d[2] * t[2] > 0.0);
                // Bitangent (N × T, w = 1) points where v grows: up.
                let n = s.normals[i];
                let b = [
                    n[1] * t[2] - n[2] * t[1],
                    n[2] * t[0] - n[0] * t[2],
                    n[0] * t[1] - n[1] * t[0],
                ];
                let up: Vec<f32> = (0..3)
                    .map(|c| s.positions[i + row][c] - s.positions[i][c])
                    .collect();
                assert!(b[0] * up[0] + b[1] * up[1] + b[2] * up[2] > 0.0);
            }
        }
    }

    #[test]
    fn the_plane_faces_up_with_u_along_x_and_v_away() {
        let p = plane(2.0, 1.0);
        let n = p.normals[0];
        let t = p.tangents[0];
        let b = [
            n[1] * t[2] - n[2] * t[1],
            n[2] * t[0] - n[0] * t[2],
            n[0] * t[1] - n[1] * t[0],
        ];
        // v grows toward −Z: the bitangent is −Z.
        assert_eq!(b, [0.0, 0.0, -1.0]);
        assert_eq!(p.positions[2], [1.0, 0.0, -0.5]);
        assert_eq!(p.uvs[2], [1.0, 0.0]);
    }
}
