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
use rayon::prelude::*;
use std::num::NonZero;

/// Bucket size of the tree leaves.
const BUCKET: usize = 32;

/// [`NeighborIndex::knn_into`] answers k above this with a ball query.
pub(crate) const BALL_FROM: usize = 48;

/// The neighbours that measure the density for such a ball.
const PROBE: usize = 16;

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
    ///
    /// A large k (the wide supports, up to several hundred) is a ball
    /// query instead: the [`PROBE`] nearest give the density, a ball that
    /// holds about 1.5 k on a surface is gathered unsorted (widened until it
    /// holds k), and the k nearest of it are sorted, ties by index. kiddo's
    /// `nearest_n` keeps its candidates in a binary heap, whose sifting was
    /// an eighth of the bunny's `fit --bytes 30000`.
    pub fn knn_into(&self, q: Vec3, k: usize, out: &mut Vec<Neighbor>) {
        out.clear();
        let (Some(tree), Some(k)) = (self.tree.as_ref(), NonZero::new(k.min(self.len))) else {
            return;
        };
        let qa = q.to_array();
        let as_neighbor = |n: kiddo::NearestNeighbour<f32, u32>| Neighbor {
            index: n.item,
            dist2: n.distance,
        };
        let by_heap = |out: &mut Vec<Neighbor>| {
            out.clear();
            let found = tree.nearest_n::<SquaredEuclidean>(&qa, k);
            out.extend(found.into_iter().map(as_neighbor));
        };
        if k.get() <= BALL_FROM {
            return by_heap(out);
        }
        let probe = tree.nearest_n::<SquaredEuclidean>(&qa, NonZero::new(PROBE).expect("> 0"));
        let d2 = probe.last().map_or(0.0, |n| n.distance);
        // on a surface the count grows with the ball's area
        let mut r2 = d2 * (1.5 * k.get() as f32 / PROBE as f32);
        while r2 > 0.0 && r2.is_finite() {
            out.clear();
            let found = tree.within_unsorted::<SquaredEuclidean>(&qa, r2);
            out.extend(found.into_iter().map(as_neighbor));
            if out.len() >= k.get() {
                break;
            }
            r2 *= 2.0;
        }
        if out.len() < k.get() {
            // the probe all at one spot, or a non-finite coordinate
            return by_heap(out);
        }
        let by =
            |a: &Neighbor, b: &Neighbor| a.dist2.total_cmp(&b.dist2).then(a.index.cmp(&b.index));
        if out.len() > k.get() {
            out.select_nth_unstable_by(k.get() - 1, by);
            out.truncate(k.get());
        }
        out.sort_unstable_by(by);
    }

    /// The nearest point to `q` (kiddo's `nearest_one`: several times
    /// faster than a one-point [`NeighborIndex::knn_into`]).
    pub fn nearest(&self, q: Vec3) -> Option<Neighbor> {
        let tree = self.tree.as_ref()?;
        let n = tree.nearest_one::<SquaredEuclidean>(&q.to_array());
        Some(Neighbor {
            index: n.item,
            dist2: n.distance,
        })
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

/// The k nearest neighbours of **every** point (itself included, nearest
/// first, ties by index), as a flat `n × k` array of indices.
///
/// This bulk query is the fit's largest single cost, so it has its own
/// implementation rather than n kd-tree queries: the points are bucketed
/// into a uniform grid whose cell is about the k-th neighbour distance
/// (measured with the kd-tree on a sample); all queries of a cell share one
/// candidate list, the points of the 27 cells around it, held as
/// struct-of-arrays so the distance loop vectorises; the k best are picked
/// by selection. A query whose k-th distance could lie beyond the block
/// (sparse spots, outliers) asks the kd-tree instead, so the result is exact. Measured on
/// the bunny (k = 17) it is several times faster than kiddo's `nearest_n`,
/// whose sorted result vector dominates at this k; kiddo stays the index
/// for every other query, and the tests check this against it.
pub fn all_knn(points: &[Vec3], index: &NeighborIndex, k: usize) -> Vec<u32> {
    let n = points.len();
    let k = k.min(n);
    let mut out = vec![u32::MAX; n * k];
    if n == 0 || k == 0 {
        return out;
    }
    let grid = CellGrid::new(points, index, k);
    struct Rows(*mut u32);
    // SAFETY: each query writes only its own row `i*k..(i+1)*k`, and every
    // point index i occurs once in `grid.order`, so no two tasks write the
    // same element; `out` outlives the parallel loop.
    unsafe impl Sync for Rows {}
    unsafe impl Send for Rows {}
    let rows = Rows(out.as_mut_ptr());
    let rows = &rows;
    grid.nonempty().par_chunks(256).for_each(|cells| {
        let mut block = Block::default();
        let mut fallback = Vec::new();
        for &cell_id in cells {
            let c = cell_id as usize;
            grid.gather(c, &mut block);
            // a block far denser than the cell size assumed (a depth
            // camera's near range beside its sparse far range): the tree
            // is faster than a scan of it per query
            let dense = block.ci.len() > DENSE_BLOCK * k;
            let (wall_lo, wall_hi) = grid.walls(c);
            for s in grid.start[c] as usize..grid.start[c + 1] as usize {
                let qi = grid.order[s] as usize;
                let q = grid.sorted[s];
                // SAFETY: see `Rows`.
                let row = unsafe { std::slice::from_raw_parts_mut(rows.0.add(qi * k), k) };
                let margin = (q - wall_lo).min(wall_hi - q).min_element();
                if dense || !block.knn(q, k, margin, row) {
                    // the k-th neighbour may lie beyond the block: ask the tree
                    index.knn_into(q, k, &mut fallback);
                    for (slot, e) in row.iter_mut().zip(&fallback) {
                        *slot = e.index;
                    }
                }
            }
        }
    });
    out
}

/// A block of more than this many candidates per neighbour asked is
/// queried through the kd-tree instead (about 5 times what a block of an
/// evenly sampled surface holds at the grid's cell size).
const DENSE_BLOCK: usize = 24;

/// The points bucketed into a uniform grid (compressed rows: the points of
/// cell c are `sorted[start[c]..start[c + 1]]`, input indices in `order`).
struct CellGrid {
    lo: Vec3,
    cell: f32,
    dims: glam::UVec3,
    start: Vec<u32>,
    order: Vec<u32>,
    sorted: Vec<Vec3>,
}

impl CellGrid {
    fn new(points: &[Vec3], index: &NeighborIndex, k: usize) -> Self {
        let n = points.len();
        let (lo, hi) = crate::cloud::bbox(points);
        let ext = hi - lo;
        let mut cell = Self::cell_size(points, index, k, ext);
        // keep the grid at most 2 cells a point
        let dims_of = |c: f32| (ext / c).floor().as_uvec3() + 1;
        loop {
            let d = dims_of(cell);
            if (d.x as u64) * (d.y as u64) * (d.z as u64) <= 2 * n as u64 + 64 {
                break;
            }
            cell *= 1.25;
        }
        let d = dims_of(cell);
        let inv = 1.0 / cell;
        let lin = |p: Vec3| -> usize {
            let c = ((p - lo) * inv).floor().as_uvec3().min(d - 1);
            (c.z as usize * d.y as usize + c.y as usize) * d.x as usize + c.x as usize
        };
        let ncells = d.x as usize * d.y as usize * d.z as usize;
        let mut start = vec![0u32; ncells + 1];
        let ids: Vec<u32> = points.iter().map(|p| lin(*p) as u32).collect();
        for &c in &ids {
            start[c as usize + 1] += 1;
        }
        for c in 0..ncells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; n];
        for (i, &c) in ids.iter().enumerate() {
            order[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        let sorted: Vec<Vec3> = order.iter().map(|&i| points[i as usize]).collect();
        Self {
            lo,
            cell,
            dims: d,
            start,
            order,
            sorted,
        }
    }

    /// Cell size: a little over the 90th percentile of the k-th neighbour
    /// distance over a sample, so that the first 27 cells nearly always
    /// settle the query.
    fn cell_size(points: &[Vec3], index: &NeighborIndex, k: usize, ext: Vec3) -> f32 {
        let n = points.len();
        let mut sample_r: Vec<f32> = (0..256.min(n))
            .map(|s| {
                let i = (s as u64 * 2_654_435_761 % n as u64) as usize;
                let mut buf = Vec::new();
                index.knn_into(points[i], k, &mut buf);
                buf.last().map_or(0.0, |x| x.dist2.sqrt())
            })
            .collect();
        sample_r.sort_by(f32::total_cmp);
        (1.1 * sample_r[sample_r.len() * 9 / 10])
            .max(ext.max_element() * 1e-6)
            .max(f32::MIN_POSITIVE)
    }

    /// The cells that hold points.
    fn nonempty(&self) -> Vec<u32> {
        let ncells = self.start.len() - 1;
        (0..ncells as u32)
            .filter(|&c| self.start[c as usize + 1] > self.start[c as usize])
            .collect()
    }

    /// Cell c's (x, y, z).
    fn coords(&self, c: usize) -> (usize, usize, usize) {
        let (dx, dy) = (self.dims.x as usize, self.dims.y as usize);
        (c % dx, (c / dx) % dy, c / (dx * dy))
    }

    /// The candidates of every query in cell c: its 27-cell block.
    fn gather(&self, c: usize, block: &mut Block) {
        let (x, y, z) = self.coords(c);
        let (dx, dy) = (self.dims.x as usize, self.dims.y as usize);
        block.clear();
        for zz in z.saturating_sub(1)..=(z + 1).min(self.dims.z as usize - 1) {
            for yy in y.saturating_sub(1)..=(y + 1).min(dy - 1) {
                let row0 = (zz * dy + yy) * dx;
                let (a, b) = (
                    self.start[row0 + x.saturating_sub(1)] as usize,
                    self.start[row0 + (x + 1).min(dx - 1) + 1] as usize,
                );
                for s in a..b {
                    block.push(self.sorted[s], self.order[s]);
                }
            }
        }
    }

    /// The walls of cell c's block (±∞ where the grid ends: cells outside
    /// it hold no points).
    fn walls(&self, c: usize) -> (Vec3, Vec3) {
        let (x, y, z) = self.coords(c);
        let at = [x, y, z];
        let block_lo =
            self.lo + Vec3::new(x as f32 - 1.0, y as f32 - 1.0, z as f32 - 1.0) * self.cell;
        let block_hi = block_lo + Vec3::splat(3.0 * self.cell);
        let d = self.dims.to_array();
        let lo = Vec3::from_array(std::array::from_fn(|a| {
            if at[a] == 0 {
                f32::NEG_INFINITY
            } else {
                block_lo[a]
            }
        }));
        let hi = Vec3::from_array(std::array::from_fn(|a| {
            if at[a] + 1 >= d[a] as usize {
                f32::INFINITY
            } else {
                block_hi[a]
            }
        }));
        (lo, hi)
    }
}

/// One block's candidates as struct-of-arrays (the distance loop
/// vectorises), and scratch for the selection.
#[derive(Default)]
struct Block {
    cx: Vec<f32>,
    cy: Vec<f32>,
    cz: Vec<f32>,
    ci: Vec<u32>,
    d2: Vec<f32>,
    best: Vec<(f32, u32)>,
}

impl Block {
    fn clear(&mut self) {
        self.cx.clear();
        self.cy.clear();
        self.cz.clear();
        self.ci.clear();
    }

    fn push(&mut self, p: Vec3, i: u32) {
        self.cx.push(p.x);
        self.cy.push(p.y);
        self.cz.push(p.z);
        self.ci.push(i);
    }

    /// The k nearest candidates of q into `row`, nearest first (ties by
    /// index), if they are provably the k nearest points of all: the k-th
    /// lies within `margin` of q, q's distance to the block's walls.
    fn knn(&mut self, q: Vec3, k: usize, margin: f32, row: &mut [u32]) -> bool {
        if self.ci.len() < k {
            return false;
        }
        let (cx, cy, cz) = (&self.cx, &self.cy, &self.cz);
        self.d2.clear();
        self.d2.extend((0..self.ci.len()).map(|j| {
            let (ax, ay, az) = (cx[j] - q.x, cy[j] - q.y, cz[j] - q.z);
            ax * ax + ay * ay + az * az
        }));
        self.best.clear();
        self.best
            .extend(self.d2.iter().copied().zip(self.ci.iter().copied()));
        let cmp = |a: &(f32, u32), b: &(f32, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        if self.best.len() > k {
            self.best.select_nth_unstable_by(k - 1, cmp);
            self.best.truncate(k);
        }
        if self.best.iter().map(|e| e.0).fold(0.0f32, f32::max) > margin * margin {
            return false;
        }
        self.best.sort_unstable_by(cmp);
        for (slot, e) in row.iter_mut().zip(&self.best) {
            *slot = e.1;
        }
        true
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
        let mut rng = crate::testing::Rng::new(12345);
        let mut rnd = || rng.next_f64() as f32;
        let pts: Vec<Vec3> = (0..2000).map(|_| Vec3::new(rnd(), rnd(), rnd())).collect();
        let idx = NeighborIndex::new(&pts);
        let mut out = Vec::new();
        for i in 0..50 {
            let q = pts[i * 7];
            idx.knn_into(q, 16, &mut out);
            let got: Vec<f32> = out.iter().map(|n| n.dist2).collect();
            assert_eq!(got, brute_knn(&pts, q, 16));
            idx.within_into(q, 0.1, &mut out);
            let want = pts
                .iter()
                .filter(|p| (**p - q).length_squared() <= 0.01)
                .count();
            assert_eq!(out.len(), want);
        }
    }

    #[test]
    fn all_knn_matches_kd_tree() {
        let mut rng = crate::testing::Rng::new(99);
        let mut rnd = || rng.next_f64() as f32;
        // a surface-like cloud (a wavy sheet), a few far outliers, duplicates;
        let mut pts: Vec<Vec3> = (0..5000)
            .map(|_| {
                let (x, y) = (rnd(), rnd());
                Vec3::new(x, y, 0.1 * (6.0 * x).sin())
            })
            .collect();
        // a spot 100 times denser (a depth camera's near range): its
        // blocks go to the tree
        for _ in 0..3000 {
            let (x, y) = (0.5 + 0.01 * rnd(), 0.5 + 0.01 * rnd());
            pts.push(Vec3::new(x, y, 0.1 * (6.0 * x).sin()));
        }
        pts.push(Vec3::new(50.0, 0.0, 0.0));
        pts.push(Vec3::new(-20.0, 9.0, 3.0));
        for i in 0..30 {
            pts.push(pts[i]);
        }
        let idx = NeighborIndex::new(&pts);
        for k in [1, 8, 17, 40] {
            let all = all_knn(&pts, &idx, k);
            let mut buf = Vec::new();
            for i in 0..pts.len() {
                idx.knn_into(pts[i], k, &mut buf);
                let want: Vec<f32> = buf.iter().map(|n| n.dist2).collect();
                let got: Vec<f32> = all[i * k..(i + 1) * k]
                    .iter()
                    .map(|&j| (pts[j as usize] - pts[i]).length_squared())
                    .collect();
                assert_eq!(got, want, "point {i}, k {k}");
            }
        }
    }

    /// Above [`BALL_FROM`] the ball query gives exactly the k nearest,
    /// nearest first, on a sheet (what its first ball assumes), on a line
    /// and in a volume (fewer and more points in that ball than it
    /// expects), among duplicates, and all points when k exceeds them.
    #[test]
    fn large_k_ball_is_the_k_nearest() {
        let mut rng = crate::testing::Rng::new(7);
        let mut rnd = || rng.next_f64() as f32;
        let sheet: Vec<Vec3> = (0..4000)
            .map(|_| Vec3::new(rnd(), rnd(), 0.01 * rnd()))
            .collect();
        let line: Vec<Vec3> = (0..3000).map(|_| Vec3::new(rnd(), 0.0, 0.0)).collect();
        let volume: Vec<Vec3> = (0..4000).map(|_| Vec3::new(rnd(), rnd(), rnd())).collect();
        let mut dups: Vec<Vec3> = (0..600).map(|i| Vec3::splat((i % 3) as f32)).collect();
        dups.extend((0..200).map(|_| Vec3::new(rnd(), rnd(), rnd())));
        for (name, pts) in [
            ("sheet", sheet),
            ("line", line),
            ("volume", volume),
            ("dups", dups),
        ] {
            let idx = NeighborIndex::new(&pts);
            let mut out = Vec::new();
            for k in [BALL_FROM + 1, 300, 900] {
                for i in (0..pts.len()).step_by(97) {
                    idx.knn_into(pts[i], k, &mut out);
                    let got: Vec<f32> = out.iter().map(|n| n.dist2).collect();
                    assert_eq!(got, brute_knn(&pts, pts[i], k), "{name}, k {k}, point {i}");
                    for n in &out {
                        assert_eq!((pts[n.index as usize] - pts[i]).length_squared(), n.dist2);
                    }
                }
            }
            idx.knn_into(pts[0], pts.len() + 10, &mut out);
            assert_eq!(out.len(), pts.len(), "{name}: every point");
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
