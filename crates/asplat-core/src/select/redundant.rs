//! The global pass after a greedy selection: splats whose every point is
//! also represented by another splat are removed (Wu & Kobbelt 2004,
//! "Optimized sub-sampling of point sets for surface splatting", §4: the
//! greedy cover leaves overlap behind, and a set-cover pass over the
//! final discs takes the splats that add nothing).
//!
//! A point counts as represented by a splat under the selection's own
//! discard test ([`Represents`]), so what stays is still hole free with
//! respect to the points: every point the greedy loop covered keeps at
//! least one splat that represents it.
use super::holefree::{Represents, Selected};
use crate::neighbors::{Neighbor, NeighborIndex};
use glam::Vec3;
use rayon::prelude::*;

/// Removes the redundant splats of `chosen` (each with what the caller
/// keeps beside it), the ones representing the fewest points first (they
/// are the likeliest to lie inside the others); returns the splats kept,
/// in their order, and how many were removed.
pub fn prune_redundant<T: Sync>(
    positions: &[Vec3],
    normals: &[Vec3],
    index: &NeighborIndex,
    chosen: Vec<(Selected, T)>,
) -> (Vec<(Selected, T)>, usize) {
    // every point each splat represents (its own point always)
    let lists: Vec<Vec<u32>> = chosen
        .par_iter()
        .map_init(Vec::<Neighbor>::new, |buf, (s, _)| {
            let rep = Represents::new(s.frame, s.poly, s.radius);
            index.within_into(positions[s.index], rep.reach as f32, buf);
            let mut l: Vec<u32> = buf
                .iter()
                .filter(|nb| {
                    let j = nb.index as usize;
                    j == s.index || rep.test(positions[j], normals[j]).is_some()
                })
                .map(|nb| nb.index)
                .collect();
            if !l.contains(&(s.index as u32)) {
                l.push(s.index as u32);
            }
            l
        })
        .collect();
    let mut order: Vec<usize> = (0..chosen.len()).collect();
    order.sort_by_key(|&a| (lists[a].len(), a));
    let keep = drop_redundant(positions.len(), &lists, order, |_| 2);
    let removed = keep.iter().filter(|k| !**k).count();
    let kept = chosen
        .into_iter()
        .zip(keep)
        .filter_map(|(s, k)| k.then_some(s))
        .collect();
    (kept, removed)
}

/// The greedy pass of a set cover over `sets` of elements `0..elements`:
/// in `order`, a set goes when every element it holds is held by at least
/// `need(element)` sets still kept, itself included (2: another set keeps
/// it). Sets not in `order` always stay. Returns which sets stay.
pub fn drop_redundant(
    elements: usize,
    sets: &[Vec<u32>],
    order: impl IntoIterator<Item = usize>,
    need: impl Fn(u32) -> u32,
) -> Vec<bool> {
    let mut count = vec![0u32; elements];
    for l in sets {
        for &j in l {
            count[j as usize] += 1;
        }
    }
    let mut keep = vec![true; sets.len()];
    for a in order {
        if sets[a].iter().all(|&j| count[j as usize] >= need(j)) {
            keep[a] = false;
            for &j in &sets[a] {
                count[j as usize] -= 1;
            }
        }
    }
    keep
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mls::PolyFit;
    use crate::poly::MAX_COEFFS;
    use crate::Frame;
    use glam::DVec3;

    fn flat(index: usize, at: DVec3, r: f64) -> Selected {
        let frame = Frame::from_normal(at, DVec3::Z);
        Selected {
            index,
            frame,
            h: r,
            poly: PolyFit {
                degree: 1,
                coeffs: [0.0; MAX_COEFFS],
                rms: 0.0,
            },
            radius: r,
        }
    }

    #[test]
    fn a_disc_inside_another_goes_and_a_needed_one_stays() {
        // a 21 × 21 grid on z = 0, spacing 1
        let pts: Vec<Vec3> = (0..441)
            .map(|i| Vec3::new((i % 21) as f32, (i / 21) as f32, 0.0))
            .collect();
        let normals = vec![Vec3::Z; pts.len()];
        let index = NeighborIndex::new(&pts);
        let at = |i: usize| pts[i].as_dvec3();
        // a big disc at the centre (10, 10), a small one inside it, and one
        // at the corner (0, 0) that alone represents its points
        let big = flat(220, at(220), 6.0);
        let inner = flat(222, at(222), 2.0);
        let corner = flat(0, at(0), 2.0);
        let chosen = vec![(big, ()), (inner, ()), (corner, ())];
        let (kept, removed) = prune_redundant(&pts, &normals, &index, chosen);
        assert_eq!(removed, 1);
        let ids: Vec<usize> = kept.iter().map(|(s, _)| s.index).collect();
        assert_eq!(ids, vec![220, 0]);
    }
}
