//! The baseline of quality per byte: the input mesh decimated to a byte
//! budget with meshoptimizer's edge-collapse simplifier (the `meshopt`
//! crate), as a user wanting a compact surface would otherwise do, and
//! drawn by the same mesh renderer as the reference.
//!
//! A mesh's bytes are counted as a compact mesh file holds them: 12 B per
//! vertex (three f32) and 13 B per triangle (a count byte and three u32,
//! the binary PLY face record), so a mesh of V vertices and T triangles
//! takes 12 V + 13 T bytes (headers not counted, for the splats neither).
use asplat_core::PointCloud;
use asplat_render::mesh::{render_mesh, vertex_normals};
use asplat_render::{Camera, Image, RenderConfig};
use glam::Vec3;

/// Bytes of a compact mesh of `v` vertices and `t` triangles.
pub fn mesh_bytes(v: usize, t: usize) -> u64 {
    12 * v as u64 + 13 * t as u64
}

/// A decimated mesh (only the vertices its triangles use).
pub struct Decimated {
    /// Vertices.
    pub positions: Vec<Vec3>,
    /// Smooth vertex normals.
    pub normals: Vec<Vec3>,
    /// Triangles.
    pub faces: Vec<[u32; 3]>,
    /// Its bytes ([`mesh_bytes`]).
    pub bytes: u64,
}

impl Decimated {
    /// Draws it as the reference renderer draws the input mesh.
    pub fn render(&self, cam: &Camera) -> Image {
        let base = RenderConfig::default().base_color;
        render_mesh(&self.positions, &self.normals, &self.faces, cam, base)
    }
}

/// `mesh` decimated to at most `budget` bytes: the simplifier is asked for
/// the triangle count the budget allows (a closed mesh has about half as
/// many vertices as triangles: 19 B a triangle), then asked again for
/// fewer while the result is over. A mesh already within the budget is
/// kept whole.
pub fn decimate_to_bytes(mesh: &PointCloud, budget: u64) -> Decimated {
    let indices: Vec<u32> = mesh.faces.iter().flatten().copied().collect();
    let full = compact(mesh, &indices);
    if full.bytes <= budget || indices.is_empty() {
        return full;
    }
    let pos: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    let bytes: &[u8] = bytemuck::cast_slice(&pos);
    let adapter = meshopt::VertexDataAdapter::new(bytes, 12, 0).expect("12-byte vertices");
    let mut target = (budget / 19) as usize;
    let mut best = None;
    for _ in 0..6 {
        let out = meshopt::simplify(
            &indices,
            &adapter,
            (3 * target).max(3),
            1.0, // no error bound: the budget decides
            meshopt::SimplifyOptions::None,
            None,
        );
        let d = compact(mesh, &out);
        if d.bytes <= budget {
            best = Some(d);
            break;
        }
        // scale the target by how far over it came, a little under
        target = ((target as f64) * budget as f64 / d.bytes as f64 * 0.98) as usize;
        if target == 0 {
            break;
        }
    }
    best.unwrap_or_else(|| compact(mesh, &[]))
}

/// `mesh` decimated by meshoptimizer to at most `target` triangles (the
/// whole mesh at or above its count).
pub fn decimate_to_triangles(mesh: &PointCloud, target: usize) -> Decimated {
    let indices: Vec<u32> = mesh.faces.iter().flatten().copied().collect();
    if target >= mesh.faces.len() || indices.is_empty() {
        return compact(mesh, &indices);
    }
    let pos: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    let bytes: &[u8] = bytemuck::cast_slice(&pos);
    let adapter = meshopt::VertexDataAdapter::new(bytes, 12, 0).expect("12-byte vertices");
    let out = meshopt::simplify(
        &indices,
        &adapter,
        (3 * target).max(3),
        1.0,
        meshopt::SimplifyOptions::None,
        None,
    );
    compact(mesh, &out)
}

/// The triangles `indices` of `mesh` with only the vertices they use.
pub fn compact(mesh: &PointCloud, indices: &[u32]) -> Decimated {
    let mut remap = vec![u32::MAX; mesh.positions.len()];
    let mut positions = Vec::new();
    let faces: Vec<[u32; 3]> = indices
        .chunks_exact(3)
        .map(|t| {
            [t[0], t[1], t[2]].map(|i| {
                let r = &mut remap[i as usize];
                if *r == u32::MAX {
                    *r = positions.len() as u32;
                    positions.push(mesh.positions[i as usize]);
                }
                *r
            })
        })
        .collect();
    let normals = vertex_normals(&positions, &faces);
    let bytes = mesh_bytes(positions.len(), faces.len());
    Decimated {
        positions,
        normals,
        faces,
        bytes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_meets_the_budget_and_uses_most_of_it() {
        let mesh = asplat_core::synth::Star::Blob.mesh(60);
        let full = mesh_bytes(mesh.len(), mesh.faces.len());
        for share in [0.5, 0.25, 0.1] {
            let budget = (full as f64 * share) as u64;
            let d = decimate_to_bytes(&mesh, budget);
            assert!(d.bytes <= budget, "{} over {budget}", d.bytes);
            assert!(
                d.bytes as f64 > 0.8 * budget as f64,
                "{} of {budget}",
                d.bytes
            );
            assert_eq!(d.normals.len(), d.positions.len());
        }
        let whole = decimate_to_bytes(&mesh, full);
        assert_eq!(whole.faces.len(), mesh.faces.len());
    }
}
