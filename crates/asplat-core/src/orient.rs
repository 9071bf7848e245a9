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
    orient_normals_with(positions, normals, graph, stride, reference, true)
}

/// [`orient_normals`], with the inside-out check only when `outward_check`:
/// hints from a sensor or an up direction are trusted as they are (a room
/// scanned from inside faces inward on purpose).
pub fn orient_normals_with(
    positions: &[Vec3],
    normals: &mut [Vec3],
    graph: &[u32],
    stride: usize,
    reference: Option<&[Vec3]>,
    outward_check: bool,
) -> Vec<bool> {
    let n = positions.len();
    let mut flipped = vec![false; n];
    let mut fixed = vec![false; n];
    if let Some(r) = reference {
        for i in 0..n {
            if r[i].length_squared() > 0.0 {
                fixed[i] = true;
                if normals[i].dot(r[i]) < 0.0 {
                    normals[i] = -normals[i];
                    flipped[i] = true;
                }
            }
        }
        if fixed.iter().all(|f| *f) {
            if outward_check {
                turn_outward_if_inside_out(positions, normals, &mut flipped);
            }
            return flipped;
        }
    }
    let forest = spanning_forest(positions, normals, graph, stride);
    propagate(positions, normals, &fixed, &mut flipped, &forest);
    if reference.is_some() && outward_check {
        turn_outward_if_inside_out(positions, normals, &mut flipped);
    }
    flipped
}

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
    let mut edges: Vec<u64> = (0..n)
        .into_par_iter()
        .flat_map_iter(|i| {
            lists(i)
                .iter()
                .enumerate()
                .filter(move |&(_, &j)| {
                    j != u32::MAX
                        && (j as usize) != i
                        && ((j as usize) > i || !lists(j as usize).contains(&(i as u32)))
                })
                .map(move |(s, &j)| {
                    ((cost(i, j as usize, normals) as u64) << 32) | (i * used + s) as u64
                })
        })
        .collect();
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
