//! Consistent normal orientation (not in the paper, which takes oriented
//! points for granted; this is a known pain point of point-cloud tools).
//!
//! * With normals in the file: each fitted normal is flipped to agree with
//!   the file's normal at that point (zero file normals are ignored there and
//!   filled by propagation). A file whose normals are inside out (at all
//!   six axis-extreme points they point inward, as the shared horse's do:
//!   its faces are wound inward) is turned outward as a whole, since the
//!   renderers cull splats facing away; a partly inward file, or an open
//!   scan whose extremes do not all agree, is kept as it is.
//! * Without: Hoppe et al. (1992) propagation over a minimum spanning tree
//!   of the k-nearest-neighbour graph with edge cost 1 − |n_i · n_j|, so the
//!   orientation travels across flat regions first and crosses creases
//!   last. Hoppe's cost alone happily crosses a thin sheet (the two sides
//!   have parallel normals), which orients both sides alike; we add
//!   2 · max(|d̂ · n_i|, |d̂ · n_j|), d̂ the edge direction, which is near
//!   zero along a surface and near one across a sheet, so such edges are
//!   taken only when nothing else connects. The tree is built with
//!   Kruskal's algorithm (edges sorted in parallel, union-find). Each connected component is seeded at its extreme point along the
//!   axis of largest extent, whose normal is turned outward (to +axis).
use glam::Vec3;
use rayon::prelude::*;

/// Neighbours per point used for the spanning tree (Hoppe et al. use a
/// k = 8 Riemannian graph; more edges only slow the tree down).
pub const GRAPH_DEGREE: usize = 8;

/// Orients `normals` in place. `graph` holds `stride` neighbour indices per
/// point (u32::MAX marks none), of which the first [`GRAPH_DEGREE`] are
/// used; `positions` the points; `reference` optional file normals (zero =
/// unknown). Returns which normals were flipped.
pub fn orient_normals(
    positions: &[Vec3],
    normals: &mut [Vec3],
    graph: &[u32],
    stride: usize,
    reference: Option<&[Vec3]>,
) -> Vec<bool> {
    let file = reference.map(|r| move |i: usize, _: Vec3| r[i]);
    let hint = file.as_ref().map(|f| f as &Hint<'_>);
    orient_normals_with(positions, normals, graph, stride, hint, true)
}

/// A point's orientation hint: from its index and its unoriented normal,
/// the direction its normal should face (zero: no hint there).
pub type Hint<'a> = dyn Fn(usize, Vec3) -> Vec3 + Sync + 'a;

/// [`orient_normals`], the reference asked point by point (`hint`; a
/// sensor's or an up direction's is not held as a vector of normals), with
/// the inside-out check only when `outward_check`: hints from a sensor or
/// an up direction are trusted as they are (a room scanned from inside
/// faces inward on purpose). Without file normals (no `hint`, or hints:
/// `outward_check` false) a lone normal left facing against its neighbours
/// is turned last ([`flip_lone_normals`]); file normals are the user's word
/// and stay.
pub fn orient_normals_with(
    positions: &[Vec3],
    normals: &mut [Vec3],
    graph: &[u32],
    stride: usize,
    hint: Option<&Hint<'_>>,
    outward_check: bool,
) -> Vec<bool> {
    let n = positions.len();
    let file = hint.is_some() && outward_check;
    let mut flipped = vec![false; n];
    let mut fixed = vec![false; n];
    if let Some(h) = hint {
        for i in 0..n {
            let r = h(i, normals[i]);
            if r.length_squared() > 0.0 {
                fixed[i] = true;
                if normals[i].dot(r) < 0.0 {
                    normals[i] = -normals[i];
                    flipped[i] = true;
                }
            }
        }
    }
    if !fixed.iter().all(|f| *f) {
        let forest = spanning_forest(positions, normals, graph, stride);
        propagate(positions, normals, &fixed, &mut flipped, &forest);
    }
    if file {
        turn_outward_if_inside_out(positions, normals, &mut flipped);
    } else {
        let lone = flip_lone_normals(positions, normals, graph, stride);
        for (f, l) in flipped.iter_mut().zip(lone) {
            *f ^= l;
        }
    }
    flipped
}

/// Points per block while the spanning tree's edge list is written.
const EDGE_BLOCK: usize = 4096;

/// The minimum spanning forest of the neighbour graph, as adjacency lists
/// (compressed rows: the neighbours of i are `adj[deg[i]..deg[i + 1]]`).
struct Forest {
    deg: Vec<u32>,
    adj: Vec<u32>,
}

/// Kruskal over the graph's edges sorted by cost: Hoppe's cost plus the
/// across-the-sheet term.
fn spanning_forest(positions: &[Vec3], normals: &[Vec3], graph: &[u32], stride: usize) -> Forest {
    let used = stride.min(GRAPH_DEGREE + 1);
    let n = positions.len();
    // Hoppe's cost plus the across-the-sheet term; f32 bits of a
    // non-negative number order like the number
    let cost = |i: usize, j: usize, normals: &[Vec3]| -> u32 {
        let (a, b) = (normals[i], normals[j]);
        let d = (positions[j] - positions[i]).normalize_or_zero();
        let across = d.dot(a).abs().max(d.dot(b).abs());
        ((1.0 - a.dot(b).abs()).max(0.0) + 2.0 * across).to_bits()
    };
    // the spanning forest: Kruskal over the graph's edges sorted by cost
    // each undirected edge once: (i, j) from i's list, unless j < i lists i
    // too (then it came from j's); sorted as one u64 key, cost then index
    let lists = |i: usize| &graph[i * stride..i * stride + used];
    let taken = |i: usize, j: u32| {
        j != u32::MAX
            && (j as usize) != i
            && ((j as usize) > i || !lists(j as usize).contains(&(i as u32)))
    };
    // written in place, block by block, into a list of exactly its length
    // (a parallel collect holds its pieces and the joined list at once:
    // on an aerial scan, the fit's peak memory)
    let blocks: Vec<std::ops::Range<usize>> = (0..n)
        .step_by(EDGE_BLOCK)
        .map(|b| b..(b + EDGE_BLOCK).min(n))
        .collect();
    let counts: Vec<usize> = blocks
        .par_iter()
        .map(|r| {
            r.clone()
                .map(|i| lists(i).iter().filter(|&&j| taken(i, j)).count())
                .sum()
        })
        .collect();
    let mut edges = vec![0u64; counts.iter().sum()];
    let mut rest = edges.as_mut_slice();
    let mut parts = Vec::with_capacity(blocks.len());
    for (r, &c) in blocks.into_iter().zip(&counts) {
        let (part, tail) = rest.split_at_mut(c);
        parts.push((r, part));
        rest = tail;
    }
    parts.into_par_iter().for_each(|(r, part)| {
        let mut out = part.iter_mut();
        for i in r {
            for (s, &j) in lists(i).iter().enumerate() {
                if taken(i, j) {
                    let e = out.next().expect("counted");
                    *e = ((cost(i, j as usize, normals) as u64) << 32) | (i * used + s) as u64;
                }
            }
        }
    });
    edges.par_sort_unstable();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            let p = parent[parent[x as usize] as usize];
            parent[x as usize] = p;
            x = p;
        }
        x
    }
    let mut deg = vec![0u32; n + 1];
    let mut tree: Vec<(u32, u32)> = Vec::with_capacity(n);
    for &e in &edges {
        let slot = (e & 0xFFFF_FFFF) as usize;
        let (a, b) = ((slot / used) as u32, lists(slot / used)[slot % used]);
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent[ra as usize] = rb;
            tree.push((a, b));
            deg[a as usize + 1] += 1;
            deg[b as usize + 1] += 1;
        }
    }
    drop(edges);
    drop(parent);
    for i in 0..n {
        deg[i + 1] += deg[i];
    }
    let mut adj = vec![0u32; deg[n] as usize];
    let mut fill = deg.clone();
    for &(a, b) in &tree {
        adj[fill[a as usize] as usize] = b;
        fill[a as usize] += 1;
        adj[fill[b as usize] as usize] = a;
        fill[b as usize] += 1;
    }
    drop(fill);
    drop(tree);
    Forest { deg, adj }
}

/// The neighbours of a point that lie near its tangent plane (the edge
/// within 30° of it) count in [`flip_lone_normals`]' vote: across a thin
/// sheet the other side's points lie along the normal, and vote the other
/// way by right.
const VOTE_PLANE_SIN: f32 = 0.5;

/// At least this many in-plane neighbours, and more than this share of
/// them ([`LONE_SHARE`]) facing the other way, flip a point's normal.
const VOTE_MIN: usize = 4;

/// See [`VOTE_MIN`].
const LONE_SHARE: f32 = 0.75;

/// A point whose normal faces against nearly all its in-plane neighbours'
/// ([`VOTE_MIN`], [`LONE_SHARE`], [`VOTE_PLANE_SIN`]; among the `stride`
/// neighbours per point of `graph`) is turned to face with them, all from
/// the normals as given (one pass: a lone wrong point is turned, a patch
/// of them is left to the orientation itself). A hint at a grazing angle
/// or a spanning-tree edge across noise can leave such a point; its
/// splat's neighbourhood (the neighbours facing its way) then holds the
/// far side of the surface and not its own, and the splat stands across
/// the surface (the simulated scans: 3 discs of 1,388 tilted 82–133° from
/// the truth, 3.7σ off it). Returns which normals were flipped.
pub fn flip_lone_normals(
    positions: &[Vec3],
    normals: &mut [Vec3],
    graph: &[u32],
    stride: usize,
) -> Vec<bool> {
    let flip: Vec<bool> = (0..positions.len())
        .into_par_iter()
        .map(|i| {
            let (p, n) = (positions[i], normals[i]);
            if n.length_squared() == 0.0 {
                return false;
            }
            let (mut with, mut against) = (0usize, 0usize);
            for &j in &graph[i * stride..(i + 1) * stride] {
                let j = j as usize;
                if j == i || j >= positions.len() || normals[j].length_squared() == 0.0 {
                    continue;
                }
                let d = (positions[j] - p).normalize_or_zero();
                if d == Vec3::ZERO || d.dot(n).abs() > VOTE_PLANE_SIN {
                    continue;
                }
                if normals[j].dot(n) < 0.0 {
                    against += 1;
                } else {
                    with += 1;
                }
            }
            let all = with + against;
            all >= VOTE_MIN && against as f32 > LONE_SHARE * all as f32
        })
        .collect();
    for (n, f) in normals.iter_mut().zip(&flip) {
        if *f {
            *n = -*n;
        }
    }
    flip
}

/// Orients along the forest from its roots: points with a file normal
/// first, then each remaining component's extreme point along the axis of
/// largest extent (turned to point along that axis).
fn propagate(
    positions: &[Vec3],
    normals: &mut [Vec3],
    fixed: &[bool],
    flipped: &mut [bool],
    forest: &Forest,
) {
    let n = positions.len();
    let (deg, adj) = (&forest.deg, &forest.adj);
    let (lo, hi) = positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(l, h), p| (l.min(*p), h.max(*p)),
    );
    let ext = hi - lo;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.par_sort_unstable_by(|&a, &b| {
        positions[b as usize][axis]
            .total_cmp(&positions[a as usize][axis])
            .then(a.cmp(&b))
    });
    let roots = (0..n as u32).filter(|&i| fixed[i as usize]).chain(order);
    let mut visited = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    for r in roots {
        let r = r as usize;
        if visited[r] {
            continue;
        }
        if !fixed[r] && normals[r][axis] < 0.0 {
            normals[r] = -normals[r];
            flipped[r] = !flipped[r];
        }
        visited[r] = true;
        stack.push(r as u32);
        while let Some(i) = stack.pop() {
            let i = i as usize;
            for &j in &adj[deg[i] as usize..deg[i + 1] as usize] {
                let j = j as usize;
                if visited[j] {
                    continue;
                }
                visited[j] = true;
                if !fixed[j] && normals[j].dot(normals[i]) < 0.0 {
                    normals[j] = -normals[j];
                    flipped[j] = !flipped[j];
                }
                stack.push(j as u32);
            }
        }
    }
}

/// Flips every normal when the normals at the six axis-extreme points (the
/// lowest and highest point along x, y and z) all point inward: each more
/// than 75° from its outward axis (outward component below −0.25) and on
/// average more than 53° (mean below −0.6). The surface is then oriented
/// inside out. An open scan fails the test at some extreme (its rim's
/// normals are sideways there), so its own orientation is kept.
fn turn_outward_if_inside_out(positions: &[Vec3], normals: &mut [Vec3], flipped: &mut [bool]) {
    if positions.is_empty() {
        return;
    }
    let mut all_inward = true;
    let mut sum = 0.0f32;
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let i = (0..positions.len())
                .max_by(|&a, &b| {
                    (sign * positions[a][axis]).total_cmp(&(sign * positions[b][axis]))
                })
                .expect("not empty");
            let out = sign * normals[i][axis];
            all_inward &= out < -0.25;
            sum += out;
        }
    }
    if all_inward && sum / 6.0 < -0.6 {
        for (n, f) in normals.iter_mut().zip(flipped.iter_mut()) {
            *n = -*n;
            *f = !*f;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::flip_lone_normals;
    use glam::Vec3;

    /// Each point's `k` nearest (itself first), brute force.
    fn knn_graph(p: &[Vec3], k: usize) -> Vec<u32> {
        let mut g = Vec::with_capacity(p.len() * k);
        for a in p {
            let mut o: Vec<u32> = (0..p.len() as u32).collect();
            o.sort_by(|&i, &j| {
                (p[i as usize] - *a)
                    .length_squared()
                    .total_cmp(&(p[j as usize] - *a).length_squared())
            });
            g.extend(&o[..k]);
        }
        g
    }

    #[test]
    fn a_lone_inward_normal_is_turned_and_a_thin_sheet_is_left() {
        // a 12 × 12 grid facing +z with one normal turned inward
        let mut p = Vec::new();
        for i in 0..12 {
            for j in 0..12 {
                p.push(Vec3::new(i as f32, j as f32, 0.0));
            }
        }
        let grid = p.len();
        let mut n = vec![Vec3::Z; grid];
        n[5 * 12 + 6] = -Vec3::Z;
        // and a thin sheet: its two sides 0.3 apart, facing away from each
        // other, each side's points nearer to the other side's than to
        // their own
        for i in 0..12 {
            for j in 0..12 {
                p.push(Vec3::new(i as f32, j as f32 + 40.0, 0.0));
                p.push(Vec3::new(i as f32 + 0.05, j as f32 + 40.0, -0.3));
                n.push(Vec3::Z);
                n.push(-Vec3::Z);
            }
        }
        let want: Vec<Vec3> = (0..p.len())
            .map(|i| if i < grid { Vec3::Z } else { n[i] })
            .collect();
        let k = 17;
        let flipped = flip_lone_normals(&p, &mut n, &knn_graph(&p, k), k);
        assert_eq!(n, want);
        assert_eq!(flipped.iter().filter(|f| **f).count(), 1);
        assert!(flipped[5 * 12 + 6]);
    }
}
