//! Neighbour queries over a point set (paper §2.1: "in practice k nearest
//! neighbours of r_i only are used").
//!
//! A kiddo [`ImmutableKdTree`] is built once and queried from many threads.
//! The immutable tree is the one kiddo documents as safe for clouds with many
//! equal coordinates on one axis (the mutable tree's bucket splitting panics
//! there), so duplicate and collinear points are fine.
use glam::Vec3;
use kiddo::immutable::float::kdtree::ImmutableKdTree;
use kiddo::SquaredEuclidean;
use std::num::NonZero;

/// Bucket size of the tree leaves.
const BUCKET: usize = 32;

/// A static kd-tree over a point set.
pub struct NeighborIndex {
    tree: Option<ImmutableKdTree<f32, u32, 3, BUCKET>>,
    len: usize,
}

/// One neighbour: its index and its squared distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbor {
    /// Index into the point set the index was built on.
    pub index: u32,
    /// Squared Euclidean distance to the query.
    pub dist2: f32,
}

impl NeighborIndex {
    /// Builds the tree over `points`.
    pub fn new(points: &[Vec3]) -> Self {
        let raw: Vec<[f32; 3]> = points.iter().map(|p| p.to_array()).collect();
        let tree = if raw.is_empty() {
            None
        } else {
            Some(ImmutableKdTree::new_from_slice(&raw))
        };
        Self {
            tree,
            len: points.len(),
        }
    }

    /// Number of indexed points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when nothing is indexed.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The `k` nearest points to `q` (including a point at `q` itself),
    /// nearest first, appended to `out` after clearing it.
    pub fn knn_into(&self, q: Vec3, k: usize, out: &mut Vec<Neighbor>) {
        out.clear();
        let (Some(tree), Some(k)) = (self.tree.as_ref(), NonZero::new(k.min(self.len))) else {
            return;
        };
        let found = tree.nearest_n::<SquaredEuclidean>(&q.to_array(), k);
        out.extend(found.into_iter().map(|n| Neighbor {
            index: n.item,
            dist2: n.distance,
        }));
    }

    /// All points within distance `r` of `q`, in no particular order.
    pub fn within_into(&self, q: Vec3, r: f32, out: &mut Vec<Neighbor>) {
        out.clear();
        let Some(tree) = self.tree.as_ref() else {
            return;
        };
        let found = tree.within_unsorted::<SquaredEuclidean>(&q.to_array(), r * r);
        out.extend(found.into_iter().map(|n| Neighbor {
            index: n.item,
            dist2: n.distance,
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute_knn(points: &[Vec3], q: Vec3, k: usize) -> Vec<f32> {
        let mut d: Vec<f32> = points.iter().map(|p| (*p - q).length_squared()).collect();
        d.sort_by(f32::total_cmp);
        d.truncate(k);
        d
    }

    #[test]
    fn knn_matches_linear_scan() {
        let mut s = 12345u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 40) as f32 / (1u64 << 24) as f32
        };
        let pts: Vec<Vec3> = (0..2000).map(|_| Vec3::new(rnd(), rnd(), rnd())).collect();
        let idx = NeighborIndex::new(&pts);
        let mut out = Vec::new();
        for i in 0..50 {
            let q = pts[i * 7];
            idx.knn_into(q, 16, &mut out);
            let got: Vec<f32> = out.iter().map(|n| n.dist2).collect();
            assert_eq!(got, brute_knn(&pts, q, 16));
            idx.within_into(q, 0.1, &mut out);
            let want = pts.iter().filter(|p| (**p - q).length_squared() <= 0.01).count();
            assert_eq!(out.len(), want);
        }
    }

    #[test]
    fn duplicates_and_one_axis_do_not_panic() {
        // many equal x coordinates and exact duplicates: the known kd-tree pitfall
        let mut pts = Vec::new();
        for i in 0..5000 {
            pts.push(Vec3::new(1.0, (i % 7) as f32, 0.0));
        }
        let idx = NeighborIndex::new(&pts);
        let mut out = Vec::new();
        idx.knn_into(Vec3::new(1.0, 3.0, 0.0), 20, &mut out);
        assert_eq!(out.len(), 20);
        assert!(out.iter().all(|n| n.dist2 == 0.0));
    }
}
