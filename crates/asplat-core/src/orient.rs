//! Consistent normal orientation (not in the paper, which takes oriented
//! points for granted; this is a known pain point of point-cloud tools).
//!
//! * With normals in the file: each fitted normal is flipped to agree with
//!   the file's normal at that point (zero file normals are ignored there and
//!   filled by propagation).
//! * Without: Hoppe et al. (1992) propagation over a minimum spanning tree
//!   of the k-nearest-neighbour graph with edge cost 1 − |n_i · n_j|, so the
//!   orientation travels across flat regions first and crosses creases
//!   last. Hoppe's cost alone happily crosses a thin sheet (the two sides
//!   have parallel normals), which orients both sides alike; we add
//!   2 · max(|d̂ · n_i|, |d̂ · n_j|), d̂ the edge direction, which is near
//!   zero along a surface and near one across a sheet, so such edges are
//!   taken only when nothing else connects. Each connected component is seeded at its extreme point along the
//!   axis of largest extent, whose normal is turned outward (to +axis).
use glam::DVec3;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Neighbours per point used for the spanning tree (Hoppe et al. use a
/// k = 8 Riemannian graph; more edges only slow the tree down).
pub const GRAPH_DEGREE: usize = 8;

/// Orients `normals` in place. `graph` holds `stride` neighbour indices per
/// point (u32::MAX marks none), of which the first [`GRAPH_DEGREE`] are
/// used; `positions` the points; `reference` optional file normals (zero =
/// unknown). Returns the number of normals flipped.
pub fn orient_normals(
    positions: &[DVec3],
    normals: &mut [DVec3],
    graph: &[u32],
    stride: usize,
    reference: Option<&[DVec3]>,
) -> usize {
    let used = stride.min(GRAPH_DEGREE + 1);
    let n = positions.len();
    let mut flips = 0;
    let mut fixed = vec![false; n];
    if let Some(r) = reference {
        for i in 0..n {
            if r[i].length_squared() > 0.0 {
                fixed[i] = true;
                if normals[i].dot(r[i]) < 0.0 {
                    normals[i] = -normals[i];
                    flips += 1;
                }
            }
        }
        if fixed.iter().all(|f| *f) {
            return flips;
        }
    }
    // seeds: file-normal points first (already right), then extreme points
    let (lo, hi) = positions.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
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
    order.sort_by(|&a, &b| positions[b as usize][axis].total_cmp(&positions[a as usize][axis]));
    let mut visited = vec![false; n];
    let mut heap: BinaryHeap<(Reverse<u32>, u32, u32)> = BinaryHeap::new();
    let cost = |i: usize, j: usize, normals: &[DVec3]| -> u32 {
        let (a, b) = (normals[i], normals[j]);
        let d = (positions[j] - positions[i]).normalize_or_zero();
        let across = d.dot(a).abs().max(d.dot(b).abs());
        (((1.0 - a.dot(b).abs()).max(0.0) + 2.0 * across) as f32).to_bits()
    };
    let mut grow = |seed: usize, visited: &mut Vec<bool>, normals: &mut [DVec3], flips: &mut usize| {
        visited[seed] = true;
        let push = |i: usize, heap: &mut BinaryHeap<(Reverse<u32>, u32, u32)>, normals: &[DVec3], visited: &[bool]| {
            for &j in &graph[i * stride..i * stride + used] {
                if j != u32::MAX && !visited[j as usize] {
                    heap.push((Reverse(cost(i, j as usize, normals)), j, i as u32));
                }
            }
        };
        push(seed, &mut heap, normals, visited);
        while let Some((_, j, from)) = heap.pop() {
            let j = j as usize;
            if visited[j] {
                continue;
            }
            visited[j] = true;
            if !fixed[j] && normals[j].dot(normals[from as usize]) < 0.0 {
                normals[j] = -normals[j];
                *flips += 1;
            }
            push(j, &mut heap, normals, visited);
        }
    };
    // components that touch a file normal grow from those first
    for i in 0..n {
        if fixed[i] && !visited[i] {
            grow(i, &mut visited, normals, &mut flips);
        }
    }
    for &s in &order {
        let s = s as usize;
        if visited[s] {
            continue;
        }
        if normals[s][axis] < 0.0 {
            normals[s] = -normals[s];
            flips += 1;
        }
        grow(s, &mut visited, normals, &mut flips);
    }
    flips
}
