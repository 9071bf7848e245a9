//! A mesh's stray vertices: vertices that no face uses and that stand off
//! the faces. A mesh's vertices are the surface by construction, so the
//! outlier filter leaves them alone, but a vertex that no face uses is
//! not held to that: a reconstruction leaves such vertices where it
//! dropped faces (the Stanford meshes keep scan samples that the
//! zippering left out). Most lie on the faces and are samples of the
//! surface like any vertex: the bunny's 1,113 all lie within 0.75 of the
//! nearest face's mean edge from it. Some stand off: the dragon_res3's 16
//! lie 0.2–1.2 % of the diagonal from the nearest face, 12 of them beyond
//! 0.75 of its mean edge, and the hole-free selection covered three with
//! a disc that bent 1.4 % of the diagonal off the faces (the patch side's
//! maximum; 0.31 % without the 12). A vertex that no face uses is a
//! stray when its distance to the nearest face exceeds [`STRAY_EDGES`]
//! times that face's mean edge length, in a file whose faces use at least
//! half its vertices (else it is a point cloud with a few faces). Strays are left out of the fit and
//! of the data side of the error, and counted (`stray_vertices` in `fit
//! --json`).
use crate::mesh_distance::MeshDistance;
use glam::Vec3;
use rayon::prelude::*;

/// A vertex no face uses is a stray beyond this many times the nearest
/// face's mean edge length from it: as far as the overhang trim lets a
/// patch stand off a mesh, in local spacings
/// ([`super::MESH_OVERHANG_SPACINGS`]), so that a disc that covered the
/// vertex would be one that the trim cuts back.
pub const STRAY_EDGES: f64 = super::MESH_OVERHANG_SPACINGS;

/// The vertices of `faces` over `points` that no face uses, as a mask
/// (None where every vertex is used, or there are no faces).
pub fn unused_vertices(points: &[Vec3], faces: &[[u32; 3]]) -> Option<Vec<bool>> {
    if faces.is_empty() {
        return None;
    }
    let mut unused = vec![true; points.len()];
    for f in faces {
        for &i in f {
            if let Some(u) = unused.get_mut(i as usize) {
                *u = false;
            }
        }
    }
    unused.contains(&true).then_some(unused)
}

/// The stray vertices of the mesh `mesh` indexes (module doc), as a mask
/// over `points` (None where there is none); `unused` is
/// [`unused_vertices`]'s mask.
pub fn stray_vertices(points: &[Vec3], unused: &[bool], mesh: &MeshDistance) -> Option<Vec<bool>> {
    // a file whose faces use fewer than half its vertices is a point cloud
    // with a few faces, not a mesh with a few loose vertices: its points
    // are data, wherever its faces are
    if 2 * unused.iter().filter(|u| **u).count() > points.len() {
        return None;
    }
    let stray: Vec<bool> = points
        .par_iter()
        .zip(unused)
        .map_init(Vec::new, |buf, (p, &u)| {
            u && mesh.nearest(p.as_dvec3(), buf).is_some_and(|(d, t)| {
                let [a, b, c] = mesh.face(t).map(|i| points[i as usize].as_dvec3());
                let edge = ((a - b).length() + (b - c).length() + (c - a).length()) / 3.0;
                d > STRAY_EDGES * edge
            })
        })
        .collect();
    stray.contains(&true).then_some(stray)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square of two faces, with a vertex no face uses on it, one
    /// off it within the gate and one beyond it.
    #[test]
    fn a_stray_is_an_unused_vertex_off_the_faces() {
        let points = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.5, 0.5, 0.0),
            Vec3::new(0.3, 0.6, 0.3),
            Vec3::new(0.7, 0.2, 1.0),
        ];
        let faces = [[0, 1, 2], [0, 2, 3]];
        let unused = unused_vertices(&points, &faces).unwrap();
        assert_eq!(unused, [false, false, false, false, true, true, true]);
        let mesh = MeshDistance::new(&points, &faces);
        // the faces' mean edge is (1 + 1 + √2)/3 ≈ 1.14: the gate 0.85
        let stray = stray_vertices(&points, &unused, &mesh).unwrap();
        assert_eq!(stray, [false, false, false, false, false, false, true]);
        assert!(unused_vertices(&points[..4], &faces).is_none());
        // one face among many loose points: a cloud, nothing is a stray
        let mut cloud = points.clone();
        cloud.extend((0..8).map(|k| Vec3::new(k as f32, 5.0, 3.0)));
        let unused = unused_vertices(&cloud, &faces[..1]).unwrap();
        let mesh = MeshDistance::new(&cloud, &faces[..1]);
        assert!(stray_vertices(&cloud, &unused, &mesh).is_none());
        assert!(unused_vertices(&points, &[]).is_none());
    }
}
