//! Discs wrapped to their data (issue 11, "no overhang"): after the
//! selection each disc is centred on its own splat's point, and at an open
//! boundary, a thin tip (an ear) or a sharp rim (a hoof's sole) half of it
//! stands past the data. Each disc becomes the smallest circle, in its
//! plane, that holds the input points its patch represents (the hole-free
//! discard test of [`crate::select::holefree`]: in the disc, near the
//! patch, normal agreeing), plus the local spacing, when that is smaller.
//! The patch is kept exactly: its polynomial is re-expanded about the new
//! centre ([`crate::poly::shift`]), so only the cut moves. Every point the
//! disc held stays in it, so coverage is kept.
use super::Fit;
use crate::math::min_enclosing_circle;
use crate::mls::patch_distance;
use crate::poly::{self, num_coeffs, MAX_COEFFS};
use crate::splat::Splat;
use glam::DVec3;
use rayon::prelude::*;

/// A disc is wrapped only when that shrinks its radius by more than this
/// fraction (an interior disc's circle is its own, to within a spacing).
const MIN_SHRINK: f64 = 0.03;

impl Fit<'_> {
    /// Wraps every disc to its data; returns how many changed.
    pub(super) fn wrap_discs(&self, splats: &mut [Splat]) -> usize {
        let m = self.cfg.degree;
        let pos = &self.cloud.positions;
        splats
            .par_iter_mut()
            .map_init(
                || (Vec::new(), Vec::new()),
                |(nb, uv), s| {
                    let r = s.radius as f64;
                    let frame = s.frame();
                    let c = s.coeffs_f64();
                    let tau = (0.25 * r).max(3.0 * self.noise);
                    self.index
                        .within_into(s.origin, (r * std::f64::consts::SQRT_2) as f32, nb);
                    let Some(near) = nb.iter().min_by(|a, b| a.dist2.total_cmp(&b.dist2)) else {
                        return 0;
                    };
                    let spacing = self.local_spacing(near.index as usize);
                    uv.clear();
                    for x in nb.iter() {
                        let j = x.index as usize;
                        let l = frame.to_local(pos[j].as_dvec3());
                        if l.x * l.x + l.y * l.y > r * r || patch_distance(m, &c, l) > tau {
                            continue;
                        }
                        let (_, gu, gv) = poly::eval_grad(m, &c, l.x, l.y);
                        let np = (frame.n - frame.u * gu - frame.v * gv).normalize();
                        let nj = self.frames.normals[j].as_dvec3();
                        if nj.length_squared() > 0.0 && np.dot(nj) < 0.5 * nj.length() {
                            continue;
                        }
                        uv.push([l.x, l.y]);
                    }
                    let Some((centre, rho)) = min_enclosing_circle(uv) else {
                        return 0;
                    };
                    let new_r = (rho + spacing).max(self.spacing);
                    if new_r >= (1.0 - MIN_SHRINK) * r {
                        return 0;
                    }
                    let [a, b] = centre;
                    let mut shifted = [0.0; MAX_COEFFS];
                    poly::shift(m, &c, a, b, &mut shifted);
                    let g0 = shifted[0];
                    shifted[0] = 0.0;
                    s.origin = frame.to_world(DVec3::new(a, b, g0)).as_vec3();
                    for (d, x) in s.coeffs.iter_mut().zip(&shifted).take(num_coeffs(m)) {
                        *d = *x as f32;
                    }
                    s.radius = new_r as f32;
                    1
                },
            )
            .sum()
    }
}
