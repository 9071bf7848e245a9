//! Exact distance from a point to a triangle mesh, for the surface side
//! of the two-sided error ([`crate::metrics::surface_error`]: every patch
//! sample's distance to the input mesh).
//!
//! Most queries lie on or near the surface, a triangle or two from it, so
//! the common case is a uniform grid: each triangle is listed in every
//! cell its bounding box overlaps, and a query reads its own cell, then
//! every cell the ball of the best distance so far reaches. That answer is
//! exact: a triangle closer than d has a point within d of the query, in a
//! cell of that ball's box, and the triangle is listed there. A query far
//! from the mesh (a disc standing past the data), whose own cell is empty,
//! takes its first bound from boxes of cells about it, twice as wide each
//! time. Triangles much larger than the typical one (a scan's hole filled)
//! would be listed in many cells; they go to [`TriangleClasses`] instead,
//! searched after the grid with its bound.
//!
//! The grid took the whole error check (both sides) from 0.49 to 0.29 s
//! on the bunny's default fit, from 1.41 to 0.84 s on igea, with the same
//! figures to the last digit (the classes alone were themselves the fix
//! for one bound for all triangles: horse 1.21 s, then 0.35 s).
use crate::grid::BoxGrid;
use crate::neighbors::{Neighbor, NeighborIndex};
use glam::{DVec3, Vec3};
use std::borrow::Cow;

/// The distance from points to a mesh's triangles (faces with an index
/// out of range are left out).
pub struct MeshDistance<'a> {
    points: &'a [Vec3],
    /// the faces, those in range (a copy only where some are not)
    faces: Cow<'a, [[u32; 3]]>,
    /// the triangles' boxes, with cells 1.5 times the median box side
    grid: BoxGrid,
    /// the triangles the grid leaves out
    large: TriangleClasses,
}

impl<'a> MeshDistance<'a> {
    /// Indexes `faces` over `points`.
    pub fn new(points: &'a [Vec3], faces: &'a [[u32; 3]]) -> Self {
        let valid = |f: &[u32; 3]| f.iter().all(|&i| (i as usize) < points.len());
        let faces: Cow<'a, [[u32; 3]]> = if faces.iter().all(valid) {
            Cow::Borrowed(faces)
        } else {
            Cow::Owned(faces.iter().copied().filter(valid).collect())
        };
        let box_of = |t: usize| {
            let [a, b, c] = faces[t].map(|i| points[i as usize].as_dvec3());
            (a.min(b).min(c), a.max(b).max(c))
        };
        let grid = BoxGrid::new(faces.len(), box_of, 1.5);
        let large: Vec<u32> = (0..faces.len() as u32)
            .filter(|&t| !grid.holds(&box_of(t as usize)))
            .collect();
        let large = TriangleClasses::new(points, &faces, large.into_iter());
        Self {
            points,
            faces,
            grid,
            large,
        }
    }

    /// Whether this indexes exactly `faces` over `points` (the same slices,
    /// not copies): a caller's mesh that a fit may use in place of its own
    /// ([`crate::pipeline::fit_cloud_on`]).
    pub fn is_over(&self, points: &[Vec3], faces: &[[u32; 3]]) -> bool {
        std::ptr::eq(self.points, points)
            && matches!(&self.faces, Cow::Borrowed(f) if std::ptr::eq(*f, faces))
    }

    /// The corners of face `t` (an index among the faces in range, as
    /// [`MeshDistance::nearest`] gives).
    pub fn face(&self, t: u32) -> [u32; 3] {
        self.faces[t as usize]
    }

    /// Whether there are triangles to measure against.
    pub fn is_empty(&self) -> bool {
        self.faces.is_empty()
    }

    fn dist2(&self, q: DVec3, t: u32) -> f64 {
        let [a, b, c] = self.faces[t as usize].map(|i| self.points[i as usize].as_dvec3());
        point_triangle_dist2(q, a, b, c)
    }

    /// Whether some triangle lies within `d` of `q` (exactly
    /// `distance(q) <= d`, without the distance): the query's own cell
    /// first, then every cell the ball of radius d reaches, stopping at
    /// the first triangle inside it. The overhang trim asks only this of a
    /// patch sample, and most samples lie on the surface, a triangle of
    /// their own cell within reach; one that stands off reads only the
    /// ball's cells, where [`MeshDistance::distance`] searches outward
    /// until it meets the mesh.
    pub fn within(&self, q: DVec3, d: f64, buf: &mut Vec<Neighbor>) -> bool {
        let d2 = d * d;
        let g = &self.grid;
        if !g.is_empty() {
            let own = g.index(q);
            if g.cell(g.flat(own)).iter().any(|&t| self.dist2(q, t) <= d2) {
                return true;
            }
            let (lo, hi) = g.range(q, d * (1.0 + 1e-9) + 1e-12 * g.side);
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        if [x, y, z] == own {
                            continue;
                        }
                        if g.cell(g.flat([x, y, z]))
                            .iter()
                            .any(|&t| self.dist2(q, t) <= d2)
                        {
                            return true;
                        }
                    }
                }
            }
        }
        self.large.any_within(self, q, d2, buf)
    }

    /// The distance from `q` to the nearest triangle (infinite without
    /// triangles); `buf` is scratch for the index queries.
    pub fn distance(&self, q: DVec3, buf: &mut Vec<Neighbor>) -> f64 {
        self.nearest(q, buf).map_or(f64::INFINITY, |(d, _)| d)
    }

    /// The nearest triangle to `q` (None without triangles): its distance
    /// and its index among the faces in range.
    pub fn nearest(&self, q: DVec3, buf: &mut Vec<Neighbor>) -> Option<(f64, u32)> {
        let mut best = Best::NONE;
        let g = &self.grid;
        let scan = |best: &mut Best, lo: [usize; 3], hi: [usize; 3]| {
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        for &t in g.cell(g.flat([x, y, z])) {
                            best.offer(self.dist2(q, t), t);
                        }
                    }
                }
            }
        };
        if !g.is_empty() {
            // a first bound from the query's own cell, else from boxes of
            // cells about it twice as wide each time (a query far from the
            // mesh), then every cell the ball of that bound reaches
            let c = g.index(q);
            let around = |k: usize| {
                let lo = c.map(|v| v.saturating_sub(k));
                let hi = [0, 1, 2].map(|a| (c[a] + k).min(g.dims[a] - 1));
                (lo, hi)
            };
            let mut k = 0;
            let mut seen = around(0);
            scan(&mut best, seen.0, seen.1);
            while !best.d2.is_finite() && BoxGrid::cells(seen.0, seen.1) < g.len() {
                k = (2 * k).max(1);
                seen = around(k);
                scan(&mut best, seen.0, seen.1);
            }
            if best.d2.is_finite() {
                let (lo, hi) = g.range(q, best.d2.sqrt() * (1.0 + 1e-9) + 1e-12 * g.side);
                if !(0..3).all(|a| lo[a] >= seen.0[a] && hi[a] <= seen.1[a]) {
                    scan(&mut best, lo, hi);
                }
            }
        }
        self.large.closest(self, q, &mut best, buf);
        best.d2.is_finite().then(|| (best.d2.sqrt(), best.face))
    }
}

/// The nearest triangle so far: its squared distance and index.
#[derive(Clone, Copy)]
struct Best {
    d2: f64,
    face: u32,
}

impl Best {
    const NONE: Best = Best {
        d2: f64::INFINITY,
        face: u32::MAX,
    };

    fn offer(&mut self, d2: f64, face: u32) {
        if d2 < self.d2 {
            *self = Best { d2, face };
        }
    }
}

/// Triangles grouped by reach (the largest centroid-to-vertex distance,
/// within a factor of two), one index over the centroids each, as the
/// error's radius classes group discs: a triangle within distance d of a
/// point has its centroid within d plus its reach, so a few large
/// triangles widen only their own class's queries.
struct TriangleClasses {
    /// (largest reach, triangle ids, index over their centroids), the
    /// class with the most triangles first
    classes: Vec<(f64, Vec<u32>, NeighborIndex)>,
}

impl TriangleClasses {
    fn new(points: &[Vec3], faces: &[[u32; 3]], ids: impl Iterator<Item = u32>) -> Self {
        let mut by: std::collections::BTreeMap<i32, (f64, Vec<u32>, Vec<Vec3>)> =
            Default::default();
        for t in ids {
            let [a, b, c] = faces[t as usize].map(|i| points[i as usize].as_dvec3());
            let centroid = (a + b + c) / 3.0;
            let reach = [a, b, c]
                .iter()
                .map(|v| (*v - centroid).length())
                .fold(0.0, f64::max);
            let class = by
                .entry(reach.max(f64::MIN_POSITIVE).log2().floor() as i32)
                .or_default();
            class.0 = class.0.max(reach);
            class.1.push(t);
            class.2.push(centroid.as_vec3());
        }
        let mut classes: Vec<_> = by
            .into_values()
            .map(|(reach, ids, centroids)| (reach, ids, NeighborIndex::new(&centroids)))
            .collect();
        classes.sort_by_key(|c| std::cmp::Reverse(c.1.len()));
        Self { classes }
    }

    /// Whether one of these triangles lies within squared distance `d2`
    /// of `q` (its centroid within d plus its class's reach).
    fn any_within(&self, mesh: &MeshDistance, q: DVec3, d2: f64, buf: &mut Vec<Neighbor>) -> bool {
        let qf = q.as_vec3();
        self.classes.iter().any(|(reach, ids, index)| {
            index.within_into(qf, (d2.sqrt() + reach) as f32 * 1.0001, buf);
            buf.iter()
                .any(|nb| mesh.dist2(q, ids[nb.index as usize]) <= d2)
        })
    }

    /// Lowers `best` to the nearest of these
    /// triangles: a first bound, when there is none, from the nearest
    /// centroid of the largest class, then every triangle that can lie
    /// closer (its centroid within the bound plus its class's reach).
    fn closest(&self, mesh: &MeshDistance, q: DVec3, best: &mut Best, buf: &mut Vec<Neighbor>) {
        let qf = q.as_vec3();
        if !best.d2.is_finite() {
            if let Some((_, ids, index)) = self.classes.first() {
                if let Some(nb) = index.nearest(qf) {
                    let t = ids[nb.index as usize];
                    best.offer(mesh.dist2(q, t), t);
                }
            }
        }
        for (reach, ids, index) in &self.classes {
            index.within_into(qf, (best.d2.sqrt() + reach) as f32 * 1.0001, buf);
            for nb in buf.iter() {
                let t = ids[nb.index as usize];
                best.offer(mesh.dist2(q, t), t);
            }
        }
    }
}

/// Squared distance from p to the triangle (a, b, c) (Ericson, Real-Time
/// Collision Detection §5.1.5: the closest point by Voronoi regions).
pub fn point_triangle_dist2(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length_squared();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length_squared();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (p - (a + ab * v)).length_squared();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length_squared();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (p - (a + ac * w)).length_squared();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + (c - b) * w)).length_squared();
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    (p - (a + ab * v + ac * w)).length_squared()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mesh is lent to a fit only over the very slices it indexes: a
    /// copy of them, or faces with one out of range (then copied within),
    /// is not the same index.
    #[test]
    fn is_over_only_the_slices_it_indexes() {
        let (points, faces) = crate::testing::grid_beside_two_triangles(
            4,
            |_, _| 0.0,
            [Vec3::new(3.0, 0.0, 0.0), Vec3::new(3.0, 1.0, 0.5)],
        );
        let mesh = MeshDistance::new(&points, &faces);
        assert!(mesh.is_over(&points, &faces));
        let (p2, f2) = (points.clone(), faces.clone());
        assert!(!mesh.is_over(&p2, &faces) && !mesh.is_over(&points, &f2));
        let mut bad = faces.clone();
        bad.push([0, 1, 99_999]);
        assert!(!MeshDistance::new(&points, &bad).is_over(&points, &bad));
    }

    /// Against the brute-force minimum over every triangle: a fine grid
    /// beside two large triangles, degenerate and out-of-range faces, and
    /// queries on, near and far from the mesh.
    #[test]
    fn distance_is_the_brute_force_minimum() {
        let (points, mut faces) = crate::testing::grid_beside_two_triangles(
            24,
            |x, y| 0.1 * (6.0 * x).sin() * y,
            [Vec3::new(3.0, 0.0, 0.0), Vec3::new(3.0, 1.0, 0.5)],
        );
        faces.push([0, 0, 1]);
        faces.push([0, 1, 99_999]);
        let mesh = MeshDistance::new(&points, &faces);
        assert!(!mesh.large.classes.is_empty(), "the two large triangles");
        let mut rng = crate::testing::Rng::new(7);
        let mut buf = Vec::new();
        for k in 0..4000 {
            let spread = [0.01, 0.1, 2.0][k % 3];
            let q = DVec3::new(
                -0.5 + 4.0 * rng.next_f64(),
                -0.5 + 2.0 * rng.next_f64(),
                spread * rng.sym(),
            );
            let brute = faces[..faces.len() - 1]
                .iter()
                .map(|f| {
                    let [a, b, c] = f.map(|i| points[i as usize].as_dvec3());
                    point_triangle_dist2(q, a, b, c)
                })
                .fold(f64::INFINITY, f64::min)
                .sqrt();
            let got = mesh.distance(q, &mut buf);
            assert!((got - brute).abs() <= 1e-12, "{q}: {got} vs {brute}");
            // `within` answers as the brute force does, on either side of
            // the distance (the grid's cells, and the large triangles')
            for d in [0.5 * brute, 0.999 * brute, 1.001 * brute, 2.0 * brute] {
                assert_eq!(
                    mesh.within(q, d, &mut buf),
                    brute <= d,
                    "{q}: within {d} of {brute}"
                );
            }
        }
    }

    #[test]
    fn no_triangles_is_infinitely_far() {
        let points = [Vec3::ZERO, Vec3::X];
        let mesh = MeshDistance::new(&points, &[[0, 1, 2]]);
        assert!(mesh.is_empty());
        assert_eq!(mesh.distance(DVec3::ONE, &mut Vec::new()), f64::INFINITY);
    }
}
