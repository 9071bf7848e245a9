//! A mesh's faces sampled (before the fit): a mesh given as input is a
//! surface, not only its vertices.
//!
//! **Every face's centroid.** Fitted to the vertices alone, a patch
//! follows the smooth surface through them, which stands outside the
//! flat faces wherever the mesh curves outward (inside where it curves
//! inward) by up to the faces' sagitta, κ·L²/8 for an edge of length L at
//! curvature κ. The mesh that the two-sided error and the reference
//! renders measure is the faces: on a coarse mesh (the dragon_res3, 23 k
//! vertices, its scales a few faces across) that offset is the patches'
//! largest error, and every silhouette stood a fraction of a pixel
//! outside the mesh's. For a quadratic over a triangle the mean of the
//! faces' offset below the interpolating surface is 3/4 of its offset at
//! the centroid; the vertices with one centroid a face (2 per vertex on a
//! closed mesh) weigh it at 2/3 of that, close to the faces' mean. So
//! every face that is not sampled below gets its centroid. Measured
//! (`fit --bytes` with a compact file at the per-byte budgets, worst of
//! three views): the bunny 37.81 → 41.81 dB at B, the dragon_res3 28.89
//! → 33.81, the armadillo 35.09 → 38.78; the vertices alone, moved to the
//! same weighted mean of their faces' centroids, gained less than a third
//! of that (the dragon 28.89 → 29.99): the centroids are data between the
//! vertices as well, for the fits, the coverage and the overhang tests.
//!
//! **A large face's grid.** Where a face is much larger than the
//! typical one (a flat base, a hoof's sole, a decimated region), its
//! vertices alone leave the fit no data inside it: the hole-free selection
//! then covers the vertices but not the face between them, and the
//! overhang trim takes the face's interior for empty space. A face whose
//! longest edge exceeds [`EDGE_FACTOR`] times the scale of its corners
//! (a corner's scale: the median length of its edges, bounded to grow at
//! most [`GRADATION`] times the distance over the mesh from a finer
//! vertex) gets the points of a barycentric grid of about that scale, its
//! long edges split likewise (once, shared by both faces). A mesh whose
//! faces grow gradually (one made finer where it curves) is left as it
//! is: its vertex density is the adaptivity the hole-free selection
//! should follow. A patch of large faces beside fine ones is not: the
//! fine side's small discs cover its vertices and leave its faces open
//! (the horse's inner thigh, faces 4–5 times the median edge, a hole in
//! every view of it at every s).
//!
//! Normals (where the mesh has them) and colours are interpolated from
//! the corners.
use crate::cloud::PointCloud;
use glam::Vec3;
use std::collections::HashSet;

/// A face is sampled when an edge is longer than this many times its
/// corners' scale.
pub const EDGE_FACTOR: f32 = 3.0;

/// How fast a vertex's scale may grow with the distance over the mesh
/// from a finer vertex (see `EdgeTable::grade`): a quarter of the distance, a ratio
/// of 1.25 from one face to the next. Measured with `asplat eval` (576
/// cells): ¼ gave +0.26 dB on average and 15 of 18 per-byte cells, ½
/// +0.12 dB and 13.
pub const GRADATION: f32 = 0.25;

/// The cloud's points (positions, normals, colours) with the samples of
/// its faces (the module doc: the large faces' grids, and with
/// `centroids` every other face's centroid), and without the faces; None
/// where it has no faces or none is sampled.
pub fn densify_faces(cloud: &PointCloud, centroids: bool) -> Option<PointCloud> {
    if cloud.faces.is_empty() {
        return None;
    }
    let p = &cloud.positions;
    let len = |a: u32, b: u32| (p[a as usize] - p[b as usize]).length();
    // each vertex's scale: the median length of the edges at it, graded
    let edges = EdgeTable::new(p, &cloud.faces);
    let mut scale: Vec<f32> = (0..p.len()).map(|v| edges.median(v)).collect();
    edges.grade(&mut scale);
    drop(edges);
    let step_of = |v: &[u32]| {
        v.iter()
            .map(|&i| scale[i as usize])
            .fold(f32::INFINITY, f32::min)
    };
    let normals = cloud.normals.as_deref();
    let mut extra = Samples::default();
    let mut split: HashSet<(u32, u32)> = HashSet::new();
    for f in &cloud.faces {
        let longest = [len(f[0], f[1]), len(f[1], f[2]), len(f[2], f[0])]
            .into_iter()
            .fold(0.0f32, f32::max);
        let step = step_of(f);
        if !(longest > EDGE_FACTOR * step) {
            if centroids {
                let third = 1.0 / 3.0;
                extra.push(
                    cloud,
                    normals,
                    [(f[0], third), (f[1], third), (f[2], third)],
                );
            }
            continue;
        }
        let n = (longest / step).round().max(2.0) as u32;
        // each long edge once, with its own number of pieces (from its
        // ends' scale, the same from either face)
        for (a, b) in [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])] {
            let key = (a.min(b), a.max(b));
            let pieces = (len(a, b) / step_of(&[a, b])).round() as u32;
            if pieces < 2 || !split.insert(key) {
                continue;
            }
            for i in 1..pieces {
                let t = i as f32 / pieces as f32;
                extra.push(cloud, normals, [(key.0, 1.0 - t), (key.1, t)]);
            }
        }
        // the interior of the n-grid
        for i in 1..n {
            for j in 1..n - i {
                let (wa, wb) = (i as f32 / n as f32, j as f32 / n as f32);
                extra.push(
                    cloud,
                    normals,
                    [(f[0], wa), (f[1], wb), (f[2], 1.0 - wa - wb)],
                );
            }
        }
    }
    if extra.positions.is_empty() {
        return None;
    }
    // the points without the faces: the fit is told the cloud is a mesh's
    // (on igea the faces' copy was 3.2 MB, held through the fit)
    fn joined<T: Copy>(a: &[T], b: impl ExactSizeIterator<Item = T>) -> Vec<T> {
        let mut v = Vec::with_capacity(a.len() + b.len());
        v.extend_from_slice(a);
        v.extend(b);
        v
    }
    let added = extra.positions.len();
    let out = PointCloud {
        normals: cloud
            .normals
            .as_ref()
            .map(|n| joined(n, extra.normals.into_iter())),
        colors: cloud
            .colors
            .as_ref()
            .map(|c| joined(c, extra.colors.into_iter())),
        positions: joined(&cloud.positions, extra.positions.into_iter()),
        faces: Vec::new(),
        offset: cloud.offset,
        // what the fit reads no more of than what `append` gave the
        // samples: no intensity or class; the first scan's sensor
        intensity: None,
        classification: None,
        sensors: cloud.sensors.clone(),
        scan: cloud
            .scan
            .as_ref()
            .map(|s| joined(s, std::iter::repeat_n(0, added))),
        up: cloud.up,
    };
    Some(out)
}

/// Every face edge at both of its ends, (vertex, length, other end),
/// sorted by vertex and then length: the edges at v are
/// `at[start[v]..start[v + 1]]`, their median length v's scale.
/// Zero-length and non-finite edges are left out.
struct EdgeTable {
    at: Vec<(u32, f32, u32)>,
    start: Vec<u32>,
}

impl EdgeTable {
    fn new(p: &[Vec3], faces: &[[u32; 3]]) -> Self {
        let mut at: Vec<(u32, f32, u32)> = Vec::with_capacity(faces.len() * 6);
        for f in faces {
            for (a, b) in [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])] {
                let l = (p[a as usize] - p[b as usize]).length();
                if l.is_finite() && l > 0.0 {
                    at.extend([(a, l, b), (b, l, a)]);
                }
            }
        }
        at.sort_unstable_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
        let mut start = vec![0u32; p.len() + 1];
        for e in &at {
            start[e.0 as usize + 1] += 1;
        }
        for i in 0..p.len() {
            start[i + 1] += start[i];
        }
        EdgeTable { at, start }
    }

    /// The edges at vertex v.
    fn of(&self, v: usize) -> &[(u32, f32, u32)] {
        &self.at[self.start[v] as usize..self.start[v + 1] as usize]
    }

    /// The median length of the edges at v; infinite where it has none.
    fn median(&self, v: usize) -> f32 {
        let e = self.of(v);
        e.get(e.len() / 2).map_or(f32::INFINITY, |x| x.1)
    }

    /// Limits the growth of the vertices' scale over the mesh:
    /// scale(v) ≤ scale(u) + [`GRADATION`] · |uv| along every path of
    /// edges (a sizing field's gradation, as mesh generators bound it), by
    /// a multi-source Dijkstra from the vertices' own scales. A patch of
    /// uniformly large faces beside a fine region (the horse's inner
    /// thigh, faces 4–5 times the median edge) then has the fine region's
    /// scale at its border and a little more inside it, so its faces are
    /// sampled though each corner's own median edge is large; a mesh made
    /// coarser gradually (a decimated mesh's flat parts) keeps its own
    /// scale.
    fn grade(&self, scale: &mut [f32]) {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        // (scale, vertex) keys: non-negative finite f32 order as their
        // bits. The vertices' own scales, sorted, are taken in order beside
        // a heap of only the lowered ones (most are never lowered): the
        // same order as one heap of all of them, without its sifting (on
        // igea, 134 k vertices, the gradation took 0.17 s so; now the whole
        // densify adds about 0.035 s to the fit)
        let key = |h: f32, v: u32| (u64::from(h.to_bits()) << 32) | u64::from(v);
        let mut own: Vec<u64> = (0..scale.len() as u32)
            .filter(|&i| scale[i as usize].is_finite())
            .map(|i| key(scale[i as usize], i))
            .collect();
        own.sort_unstable();
        let mut own = own.into_iter().peekable();
        let mut lowered: BinaryHeap<Reverse<u64>> = BinaryHeap::new();
        loop {
            let next = match (own.peek(), lowered.peek()) {
                (Some(&a), Some(&Reverse(b))) if b < a => lowered.pop().map(|r| r.0),
                (Some(_), _) => own.next(),
                (None, _) => lowered.pop().map(|r| r.0),
            };
            let Some(k) = next else { break };
            let (hv, v) = (f32::from_bits((k >> 32) as u32), k as u32);
            if hv > scale[v as usize] {
                continue;
            }
            for &(_, l, u) in self.of(v as usize) {
                let c = hv + GRADATION * l;
                if c < scale[u as usize] {
                    scale[u as usize] = c;
                    lowered.push(Reverse(key(c, u)));
                }
            }
        }
    }
}

/// The new samples, attribute by attribute.
#[derive(Default)]
struct Samples {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    colors: Vec<[u8; 3]>,
}

impl Samples {
    /// The point of weights `w` over vertices (index, weight).
    fn push<const K: usize>(
        &mut self,
        cloud: &PointCloud,
        normals: Option<&[Vec3]>,
        w: [(u32, f32); K],
    ) {
        let mix =
            |v: &dyn Fn(usize) -> Vec3| w.iter().map(|&(i, t)| v(i as usize) * t).sum::<Vec3>();
        self.positions.push(mix(&|i| cloud.positions[i]));
        if let Some(n) = normals {
            self.normals.push(mix(&|i| n[i]).normalize_or_zero());
        }
        if let Some(c) = &cloud.colors {
            let m = mix(&|i| Vec3::from_array(c[i].map(f32::from)));
            self.colors
                .push(m.round().to_array().map(|x| x.clamp(0.0, 255.0) as u8));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 10×10 grid of unit cells whose middle 4×4 cells are one big
    /// square (two triangles, the grid's inner vertices left out): every
    /// small face gets its centroid, the square a grid of about the
    /// grid's scale.
    #[test]
    fn every_face_gets_its_centroid_and_a_large_one_a_grid() {
        let hole = |x: u32, y: u32| (4..7).contains(&x) && (4..7).contains(&y);
        let mut pos = Vec::new();
        let mut id = std::collections::HashMap::new();
        for y in 0..=10 {
            for x in 0..=10 {
                if !hole(x, y) {
                    id.insert((x, y), pos.len() as u32);
                    pos.push(Vec3::new(x as f32, y as f32, 0.0));
                }
            }
        }
        let mut faces = Vec::new();
        for y in 0..10 {
            for x in 0..10 {
                if (3..7).contains(&x) && (3..7).contains(&y) {
                    continue;
                }
                let c = |x, y| id[&(x, y)];
                faces.push([c(x, y), c(x + 1, y), c(x + 1, y + 1)]);
                faces.push([c(x, y), c(x + 1, y + 1), c(x, y + 1)]);
            }
        }
        let small = faces.len();
        let (a, b, c, d) = (id[&(3, 3)], id[&(7, 3)], id[&(7, 7)], id[&(3, 7)]);
        faces.extend([[a, b, c], [a, c, d]]);
        let mut cloud = PointCloud::from_positions(pos.clone());
        cloud.faces = faces.clone();
        let out = densify_faces(&cloud, true).expect("a mesh is sampled");
        let added = &out.positions[pos.len()..];
        // the small faces' centroids, in face order, then the square's grid
        let centroid = |f: &[u32; 3]| f.iter().map(|&i| pos[i as usize]).sum::<Vec3>() / 3.0;
        for (f, s) in faces[..small].iter().zip(added) {
            assert!(
                centroid(f).distance(*s) < 1e-5,
                "{s} is not {f:?}'s centroid"
            );
        }
        let grid = &added[small..];
        assert!(!grid.is_empty());
        let inside =
            |p: &Vec3| p.z == 0.0 && (3.0..=7.0).contains(&p.x) && (3.0..=7.0).contains(&p.y);
        assert!(grid.iter().all(inside));
        // no sample repeats (shared edges split once) and none is a vertex
        for (i, a) in added.iter().enumerate() {
            assert!(pos.iter().all(|c| c.distance(*a) > 0.1));
            assert!(added[i + 1..].iter().all(|b| b.distance(*a) > 0.1));
        }
        // about one grid step apart: every point of the square near a sample
        for y in 30..=70 {
            for x in 30..=70 {
                let q = Vec3::new(x as f32 / 10.0, y as f32 / 10.0, 0.0);
                let d = out
                    .positions
                    .iter()
                    .map(|p| p.distance(q))
                    .fold(f32::MAX, f32::min);
                assert!(d < 0.8, "{q} is {d} from every sample");
            }
        }
        assert!(out.normals.is_none() && out.faces.is_empty());
        // the same grid with its square made of unit cells gets the
        // centroids only
        let mut even = PointCloud::from_positions(pos.clone());
        even.faces = faces[..small].to_vec();
        let out = densify_faces(&even, true).expect("a mesh is sampled");
        assert_eq!(out.positions.len(), pos.len() + small);
        // and without the centroids nothing
        assert!(densify_faces(&even, false).is_none());
        let grid_only = densify_faces(&cloud, false).expect("the square is sampled");
        assert_eq!(&grid_only.positions[pos.len()..], grid);
    }

    /// A strip of triangles along x (rows y = 0 and 1, x = 0..9, one
    /// diagonal a cell): every vertex coarse but the two at x = 0 and the
    /// two at x = 8. Along a row the path is straight (a diagonal adds
    /// length), so the graded scale is exactly the bound from the nearer
    /// fine pair.
    #[test]
    fn the_scale_grows_at_most_gradation_times_the_distance() {
        let mut pos = Vec::new();
        for x in 0..10 {
            pos.push(Vec3::new(x as f32, 0.0, 0.0));
            pos.push(Vec3::new(x as f32, 1.0, 0.0));
        }
        let faces: Vec<[u32; 3]> = (0..9u32)
            .flat_map(|i| [[2 * i, 2 * i + 2, 2 * i + 3], [2 * i, 2 * i + 3, 2 * i + 1]])
            .collect();
        let mut scale = vec![10.0f32; pos.len()];
        for (v, h) in [(0, 0.5), (1, 0.5), (16, 1.0), (17, 1.0)] {
            scale[v] = h;
        }
        EdgeTable::new(&pos, &faces).grade(&mut scale);
        for (v, &h) in scale.iter().enumerate() {
            let x = (v / 2) as f32;
            let bound = (0.5 + GRADATION * x).min(1.0 + GRADATION * (x - 8.0).abs());
            assert!(
                (h - bound).abs() < 1e-5,
                "vertex {v}: {h}, the bound {bound}"
            );
        }
    }
}
