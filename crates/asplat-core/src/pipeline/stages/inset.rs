//! The inset at open boundaries: a disc whose data lies off centre is moved
//! inward and narrowed to end at its data.
use super::Fit;
use crate::neighbors::Neighbor;
use crate::poly;
use crate::poly::MAX_COEFFS;
use crate::splat::Splat;
use glam::DVec3;
use rayon::prelude::*;

impl Fit<'_> {
    /// [`Fit::inset`] on every disc; returns how many moved.
    pub(super) fn inset_all(&self, splats: &mut [Splat]) -> usize {
        if self.cfg.overhang.is_none() {
            return 0;
        }
        splats
            .par_iter_mut()
            .map_init(InsetScratch::default, |scratch, s| {
                self.inset(s, scratch) as usize
            })
            .sum()
    }

    /// Open boundaries (issue 10's scan rims, issue 11's "no overhang"):
    /// the input points on a disc's patch (within its radius, and a quarter
    /// of it plus 3σ of the patch) whose tangential centroid lies off
    /// centre by more than [`crate::pipeline::INSET_CENTROID`] of the radius have
    /// an edge in the opposite direction w. When the disc reaches farther
    /// along w than the farthest of them plus [`crate::pipeline::INSET_MARGIN`]
    /// spacings (the larger of the local spacing and the data's gap
    /// between rows across w, [`row_gap`]), it is moved inward along −w and narrowed so that it ends
    /// there, its inner edge where it was: R' = (R + b + margin)/2, the
    /// origin moved by R − R' in the tangent plane and the patch re-expressed
    /// about it ([`poly::translate`]; the same surface). A ring trim can
    /// only shrink a disc about its own point, which stays at the rim; the
    /// inset keeps the disc's reach over its data. Discs narrower than
    /// [`crate::pipeline::INSET_MIN_SPACINGS`] local spacings stay (inset, the small
    /// discs of s = 0.25 took pinholes into the interiors: the armadillo's
    /// quadrics fell from 35.4 to 31.3 dB, now 34.2; at 3 spacings the
    /// simulated scans' rims stood 6.1σ off). Returns whether it moved.
    pub(super) fn inset(&self, s: &mut Splat, (nb, data): &mut InsetScratch) -> bool {
        let m = self.cfg.degree;
        let r = s.radius as f64;
        match self.index.nearest(s.origin) {
            Some(q)
                if r >= crate::pipeline::INSET_MIN_SPACINGS
                    * self.local_spacing(q.index as usize) => {}
            _ => return false,
        }
        let frame = s.frame();
        let c = s.coeffs_f64();
        let tol = 0.25 * r + 3.0 * self.noise;
        self.index.within_into(s.origin, r as f32, nb);
        // the disc's data in its frame: (u, v) of each point on the patch
        data.clear();
        data.extend(nb.iter().filter_map(|q| {
            let l = frame.to_local(self.cloud.positions[q.index as usize].as_dvec3());
            let on = s.keeps(l.x, l.y) && (l.z - poly::eval(m, &c, l.x, l.y)).abs() <= tol;
            on.then_some((l.x, l.y, q.index as usize))
        }));
        let n = data.len();
        let (cu, cv) = data
            .iter()
            .fold((0.0, 0.0), |(a, b), (u, v, _)| (a + u, b + v));
        let off = cu.hypot(cv) / n.max(1) as f64;
        if n < 4 || off <= crate::pipeline::INSET_CENTROID * r {
            return false;
        }
        let (wu, wv) = (-cu / (off * n as f64), -cv / (off * n as f64));
        // the farthest point along w, and the spacing about it
        let (b, at) = data
            .iter()
            .map(|&(u, v, i)| (u * wu + v * wv, i))
            .fold((f64::MIN, 0), |a, x| if x.0 > a.0 { x } else { a });
        // the row gap (a sort) only where the spacing alone would inset
        if b + crate::pipeline::INSET_MARGIN * self.local_spacing(at) >= r {
            return false;
        }
        let reach =
            b + crate::pipeline::INSET_MARGIN * self.local_spacing(at).max(row_gap(data, wu, wv));
        if reach >= r {
            return false;
        }
        let r_new = 0.5 * (r + reach);
        let (du, dv) = (-(r - r_new) * wu, -(r - r_new) * wv);
        let mut q = [0.0; MAX_COEFFS];
        poly::translate(m, &c, du, dv, &mut q);
        s.origin = frame.to_world(DVec3::new(du, dv, 0.0)).as_vec3();
        for (t, o) in s.coeffs.iter_mut().zip(q) {
            *t = o as f32;
        }
        s.radius = r_new as f32;
        true
    }
}

/// [`Fit::inset`]'s buffers: the neighbours of a disc, and the (u, v) and
/// index of those on its patch.
pub(super) type InsetScratch = (Vec<Neighbor>, Vec<(f64, f64, usize)>);

/// The gap between sample rows across direction (wu, wv) in a disc's data
/// ((u, v, index) in its frame): the largest step between consecutive
/// projections onto the direction. Isotropic samples project densely
/// (steps well under a spacing); the scan lines of an aerial or
/// terrestrial scan running across the direction project in clusters a
/// line spacing apart, which the nearest-neighbour spacing (along the
/// line) does not see. Sorts `data`.
pub(super) fn row_gap(data: &mut [(f64, f64, usize)], wu: f64, wv: f64) -> f64 {
    let along = |&(u, v, _): &(f64, f64, usize)| u * wu + v * wv;
    data.sort_unstable_by(|a, b| along(a).total_cmp(&along(b)));
    data.windows(2)
        .map(|w| along(&w[1]) - along(&w[0]))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::row_gap;

    #[test]
    fn row_gap_sees_scan_lines_across_the_direction_and_not_along_it() {
        // lines x = 0.9 j, samples 0.2 apart along y, each jittered
        let mut lines: Vec<(f64, f64, usize)> = (0..5)
            .flat_map(|j| {
                (0..20).map(move |i| (0.9 * j as f64 + 0.01 * (i % 3) as f64, 0.2 * i as f64, 0))
            })
            .collect();
        // across the lines (along x): the line spacing less the jitter
        let g = row_gap(&mut lines, 1.0, 0.0);
        assert!((g - 0.88).abs() < 1e-9, "{g}");
        // along the lines: the sample spacing
        let g = row_gap(&mut lines, 0.0, 1.0);
        assert!((g - 0.2).abs() < 1e-9, "{g}");
        // a square grid of spacing 0.2 seen along its diagonal projects
        // densely: steps of 0.2 / √2
        let mut grid: Vec<(f64, f64, usize)> = (0..100)
            .map(|i| (0.2 * (i % 10) as f64, 0.2 * (i / 10) as f64, i))
            .collect();
        let d = std::f64::consts::FRAC_1_SQRT_2;
        let g = row_gap(&mut grid, d, d);
        assert!((g - 0.2 * d).abs() < 1e-9, "{g}");
    }
}
