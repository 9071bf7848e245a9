//! Approximation error of a splat set against the input points (paper §2.4).
//!
//! For every input point p_i, the splats J whose disc covers it are those
//! with p_i inside their bounding cylinder: u² + v² ≤ R_j² and |w| ≤ R_j in
//! the splat's frame. For each, ε_ij is the first-order distance of p_i from
//! the patch. Then
//! * δ_i = Σ_{j∈J} ε_ij θ(‖o_j − p_i‖), θ with the splat's h_j (eq. 3), and
//!   Φ = Σ_i δ_i (eq. 4);
//! * the geometric error at p_i is min_{j∈J} ε_ij (the patch that represents
//!   it); RMS and max of it over the covered points, also relative to the
//!   bounding-box diagonal;
//! * points with J empty are *uncovered*: holes in the representation.
use crate::mls::patch_distance;
use crate::neighbors::{Neighbor, NeighborIndex};
use crate::splat::SplatSet;
use glam::Vec3;
use rayon::prelude::*;

/// Error figures of a representation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ErrorReport {
    /// RMS geometric error over covered points (model units).
    pub rms: f64,
    /// Maximum geometric error over covered points (model units).
    pub max: f64,
    /// `rms` divided by the bounding-box diagonal.
    pub rms_rel: f64,
    /// `max` divided by the bounding-box diagonal.
    pub max_rel: f64,
    /// Input points covered by no splat.
    pub uncovered: usize,
    /// Φ of eq. (4).
    pub phi: f64,
    /// Bounding-box diagonal of the input.
    pub diagonal: f64,
}

/// Measures `set` against `points`.
pub fn evaluate(points: &[Vec3], set: &SplatSet) -> ErrorReport {
    let (lo, hi) = crate::cloud::bbox(points);
    let diagonal = (hi - lo).length() as f64;
    if set.is_empty() || points.is_empty() {
        return ErrorReport {
            uncovered: points.len(),
            diagonal,
            ..Default::default()
        };
    }
    let origins: Vec<Vec3> = set.splats.iter().map(|s| s.origin).collect();
    let index = NeighborIndex::new(&origins);
    let frames: Vec<_> = set.splats.iter().map(|s| s.frame()).collect();
    let coeffs: Vec<[f64; 15]> = set.splats.iter().map(|s| s.coeffs_f64()).collect();
    let rmax = set.splats.iter().map(|s| s.radius).fold(0.0f32, f32::max);
    let m = set.degree;
    let (sum2, max, uncovered, phi) = points
        .par_iter()
        .map_init(Vec::<Neighbor>::new, |buf, p| {
            index.within_into(*p, rmax * std::f32::consts::SQRT_2, buf);
            let pd = p.as_dvec3();
            let mut best = f64::INFINITY;
            let mut delta = 0.0;
            for nb in buf.iter() {
                let j = nb.index as usize;
                let s = &set.splats[j];
                let r = s.radius as f64;
                let l = frames[j].to_local(pd);
                if l.x * l.x + l.y * l.y > r * r || l.z.abs() > r {
                    continue;
                }
                let e = patch_distance(m, &coeffs[j], l);
                best = best.min(e);
                let h = s.h as f64;
                delta += e * (-(nb.dist2 as f64) / (h * h)).exp();
            }
            if best.is_finite() {
                (best * best, best, 0usize, delta)
            } else {
                (0.0, 0.0, 1usize, 0.0)
            }
        })
        .reduce(
            || (0.0, 0.0, 0, 0.0),
            |a, b| (a.0 + b.0, a.1.max(b.1), a.2 + b.2, a.3 + b.3),
        );
    let covered = points.len() - uncovered;
    let rms = if covered > 0 {
        (sum2 / covered as f64).sqrt()
    } else {
        0.0
    };
    let rel = |x: f64| if diagonal > 0.0 { x / diagonal } else { 0.0 };
    ErrorReport {
        rms,
        max,
        rms_rel: rel(rms),
        max_rel: rel(max),
        uncovered,
        phi,
        diagonal,
    }
}
