//! The moving-least-squares fit at one point (paper §2.1 and §2.3.1).
//!
//! 1. **Plane** H_i: weighted least squares, weights θ(‖p_j − r_i‖) with
//!    θ(d) = exp(−d²/h₀²), h₀ the mean 3-D distance of the neighbours to r_i
//!    (a first estimate: the paper's h is defined on the plane it is used to
//!    find, so we break the cycle with h₀). The normal is the eigenvector of
//!    the smallest eigenvalue of the weighted covariance; the origin o_i is
//!    r_i projected onto H_i.
//! 2. **Local feature size** h_i: the mean distance, in (u, v), of the
//!    projected neighbours from o_i (paper §2.3.1, "mean distance in the
//!    (u, v) space"; points coinciding with r_i are not counted).
//! 3. **Polynomial** g_i: minimise Σ_j (g_i(u_j, v_j) − f_j)² θ(‖p_j − r_i‖)
//!    with θ now using h_i, f_j the height of p_j over H_i. The system is
//!    solved in f64 in the frame scaled by 1/h_i (u' = u/h, f' = f/h), which
//!    keeps the normal equations' entries of order one whatever the model's
//!    units.
//!
//! **Fallback.** If the weighted normal equations of degree m are singular
//! or ill conditioned (a Cholesky pivot below 1e-9 of the largest diagonal
//! entry, or fewer neighbours than coefficients), the degree is lowered one
//! step at a time, down to a plane (degree 1) and finally a constant height;
//! so is a fit steeper than 72° against its plane at the edge of its support
//! (`slope_is_sane`: a neighbourhood that leaves a direction unconstrained);
//! [`PolyFit::degree`] says what was fitted, and the stored coefficient
//! array is zero-padded to the splat set's degree, so the splat is still
//! exact for what it fitted.
use crate::frame::Frame;
use crate::linalg::{cholesky_solve, sym3_smallest};
use crate::math::exp_neg;
use crate::poly::{self, num_coeffs, MAX_COEFFS};
use glam::DVec3;

/// Relative Cholesky pivot tolerance below which a degree is rejected.
pub const PIVOT_TOL: f64 = 1e-9;

/// Result of the plane step: frame and local feature size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneFit {
    /// Local frame (o, u, v, n) of H_i.
    pub frame: Frame,
    /// Local feature size h_i.
    pub h: f64,
}

/// Result of the polynomial step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolyFit {
    /// Degree actually fitted (≤ the one asked for, see the fallback).
    pub degree: usize,
    /// Coefficients in unscaled frame units, in [`poly`] order, zero-padded.
    pub coeffs: [f64; MAX_COEFFS],
    /// Weighted RMS residual of the fit (model units).
    pub rms: f64,
}

impl PolyFit {
    /// g(u, v) in unscaled frame units.
    pub fn eval(&self, u: f64, v: f64) -> f64 {
        poly::eval(self.degree, &self.coeffs, u, v)
    }
}

/// Gaussian weight θ(d) = exp(−d²/h²) from a squared distance.
#[inline]
pub fn theta(d2: f64, h: f64) -> f64 {
    exp_neg(-d2 / (h * h))
}

/// Step 1–2: plane and h_i at `center` from its neighbours (which may
/// include `center` itself). `None` when the neighbourhood is degenerate
/// (all points at one spot, or on one line).
pub fn fit_plane(center: DVec3, nbrs: &[DVec3]) -> Option<PlaneFit> {
    let mut sum = 0.0;
    let mut cnt = 0usize;
    for p in nbrs {
        let d = (*p - center).length();
        if d > 0.0 {
            sum += d;
            cnt += 1;
        }
    }
    if cnt < 2 {
        return None;
    }
    let h0 = sum / cnt as f64;
    let mut wsum = 0.0;
    let mut c = DVec3::ZERO;
    // the weights, on the stack for the usual supports (a wide one, up to
    // ~1,400 neighbours, on the heap)
    let mut local = [0.0f64; 256];
    let mut heap = Vec::new();
    let ws: &mut [f64] = if nbrs.len() <= local.len() {
        &mut local[..nbrs.len()]
    } else {
        heap.resize(nbrs.len(), 0.0);
        &mut heap
    };
    for (w, p) in ws.iter_mut().zip(nbrs) {
        *w = theta((*p - center).length_squared(), h0);
        wsum += *w;
        c += *p * *w;
    }
    c /= wsum;
    let mut cov = [[0.0f64; 3]; 3];
    for (&w, p) in ws.iter().zip(nbrs) {
        let d = (*p - c).to_array();
        for r in 0..3 {
            for s in r..3 {
                cov[r][s] += w * d[r] * d[s];
            }
        }
    }
    cov[1][0] = cov[0][1];
    cov[2][0] = cov[0][2];
    cov[2][1] = cov[1][2];
    let (vals, normal) = sym3_smallest(cov);
    // collinear (or single-spot) neighbourhood: the plane is not defined
    if !(vals[1] > 1e-10 * vals[2]) || !vals[2].is_finite() {
        return None;
    }
    let n = DVec3::from_array(normal).normalize();
    let origin = center - n * n.dot(center - c);
    let frame = Frame::from_normal(origin, n);
    let mut hs = 0.0;
    let mut hc = 0usize;
    for p in nbrs {
        if (*p - center).length_squared() > 0.0 {
            let l = frame.to_local(*p);
            hs += (l.x * l.x + l.y * l.y).sqrt();
            hc += 1;
        }
    }
    let h = hs / hc as f64;
    if !(h > 0.0) || !h.is_finite() {
        return None;
    }
    Some(PlaneFit { frame, h })
}

/// Step 3: the weighted least-squares polynomial of degree `degree` over
/// `frame`, weights θ(‖p_j − `weight_center`‖) with feature size `h`.
pub fn fit_poly(
    frame: &Frame,
    h: f64,
    weight_center: DVec3,
    nbrs: &[DVec3],
    degree: usize,
) -> PolyFit {
    fit_poly_with(frame, h, weight_center, nbrs, degree, true)
}

/// [`fit_poly_with`] made robust (iteratively reweighted least squares,
/// in the spirit of RIMLS, Öztireli et al. 2009): after each solve every
/// neighbour's weight is multiplied by exp(−(e/(3ŝ))²), e its residual and
/// ŝ = max(1.4826 · median |e|, `noise`), and the patch solved again (two
/// rounds). A second layer of a misregistered scan, a stray, or the far side
/// of a fold pulls a plain least-squares patch off the surface; here its
/// weight falls away. Residuals within 3ŝ of a clean surface keep weights
/// above 0.9, so clean data fit as before. The RMS reported is the plain
/// fit's (the adaptive support and the discard tolerance judge how well
/// the neighbourhood is represented, strays included).
pub fn fit_poly_robust(
    frame: &Frame,
    h: f64,
    weight_center: DVec3,
    nbrs: &[DVec3],
    degree: usize,
    noise: f64,
) -> PolyFit {
    let mut fit = fit_poly_with(frame, h, weight_center, nbrs, degree, true);
    if fit.degree == 0 || nbrs.len() < 8 {
        return fit;
    }
    let plain_rms = fit.rms;
    let mut scaled: Vec<f64> = vec![1.0; nbrs.len()];
    let mut resid: Vec<f64> = vec![0.0; nbrs.len()];
    for _round in 0..2 {
        for (e, p) in resid.iter_mut().zip(nbrs) {
            let l = frame.to_local(*p);
            *e = (l.z - fit.eval(l.x, l.y)).abs();
        }
        let mut sorted = resid.clone();
        let mid = sorted.len() / 2;
        let med = *sorted.select_nth_unstable_by(mid, f64::total_cmp).1;
        let scale = (1.4826 * med).max(noise).max(1e-12 * h);
        let inv = 1.0 / (3.0 * scale);
        for (w, e) in scaled.iter_mut().zip(&resid) {
            *w = exp_neg(-(e * inv) * (e * inv));
        }
        let next = fit_poly_core(frame, h, weight_center, nbrs, degree, true, Some(&scaled));
        if next.degree == 0 {
            break;
        }
        fit = PolyFit {
            rms: plain_rms,
            ..next
        };
    }
    fit
}

/// [`fit_poly`], with the residual pass optional (`rms` is 0 without it).
pub fn fit_poly_with(
    frame: &Frame,
    h: f64,
    weight_center: DVec3,
    nbrs: &[DVec3],
    degree: usize,
    with_rms: bool,
) -> PolyFit {
    fit_poly_core(frame, h, weight_center, nbrs, degree, with_rms, None)
}

/// The polynomial step; with `extra`, each neighbour's MLS weight is
/// multiplied by its entry (the robust fit's reweighting).
fn fit_poly_core(
    frame: &Frame,
    h: f64,
    weight_center: DVec3,
    nbrs: &[DVec3],
    degree: usize,
    with_rms: bool,
    extra: Option<&[f64]>,
) -> PolyFit {
    let inv_h = 1.0 / h;
    // local scaled coordinates and weights, computed once for all degrees
    let mut local = [(0.0f64, 0.0f64, 0.0f64, 0.0f64); 512];
    let mut heap: Vec<(f64, f64, f64, f64)> = Vec::new();
    let pts: &mut [(f64, f64, f64, f64)] = if nbrs.len() <= local.len() {
        &mut local[..nbrs.len()]
    } else {
        heap.resize(nbrs.len(), (0.0, 0.0, 0.0, 0.0));
        &mut heap
    };
    for (j, (slot, p)) in pts.iter_mut().zip(nbrs).enumerate() {
        let l = frame.to_local(*p) * inv_h;
        let w = exp_neg(-(*p - weight_center).length_squared() * inv_h * inv_h);
        *slot = (l.x, l.y, l.z, extra.map_or(w, |x| w * x[j]));
    }
    let mut m = degree.min(poly::MAX_DEGREE);
    // the moments of the asked degree hold every lower degree's system too
    let mom = match m {
        0 => Moments::of::<1>(pts),
        1 => Moments::of::<3>(pts),
        2 => Moments::of::<5>(pts),
        3 => Moments::of::<7>(pts),
        _ => Moments::of::<9>(pts),
    };
    loop {
        let k = num_coeffs(m);
        if pts.len() >= k || m == 0 {
            let (mut a, mut b) = mom.normal_equations(k);
            if cholesky_solve(&mut a, &mut b, k, PIVOT_TOL) && slope_is_sane(m, &b) {
                // residual in scaled units
                let mut r2 = 0.0;
                let mut wsum = 0.0;
                if with_rms {
                    for &(u, v, f, w) in pts.iter() {
                        let e = poly::eval(m, &b, u, v) - f;
                        r2 += w * e * e;
                        wsum += w;
                    }
                }
                let mut coeffs = [0.0f64; MAX_COEFFS];
                poly::unscale(m, &b, h, &mut coeffs);
                let rms = if wsum > 0.0 {
                    (r2 / wsum).sqrt() * h
                } else {
                    0.0
                };
                return PolyFit {
                    degree: m,
                    coeffs,
                    rms,
                };
            }
        }
        if m == 0 {
            // no weight at all: a flat patch through the origin
            return PolyFit {
                degree: 0,
                coeffs: [0.0; MAX_COEFFS],
                rms: 0.0,
            };
        }
        m -= 1;
    }
}

/// The weighted moments of the scaled local points (u, v, f, w), indexed
/// [b][a]: Σ w·u^a·v^b for a + b ≤ 2m and Σ w·f·u^a·v^b for a + b ≤ m.
/// Entry (r, s) of the normal equations AᵀWA c = AᵀWf is the moment of
/// u^(a_r + a_s)·v^(b_r + b_s) and AᵀWf's r-th the f-moment of monomial r
/// (exponents a_r, b_r), so the (2m + 1)(2m + 2)/2 moments (45 for a
/// quartic) hold the whole system, and every lower degree's: per
/// neighbour 60 products where the K × K matrix itself took 240 (the
/// fit's hot loop: a quartic over 100 to 500 neighbours).
struct Moments {
    w: [[f64; 2 * poly::MAX_DEGREE + 1]; 2 * poly::MAX_DEGREE + 1],
    f: [[f64; poly::MAX_DEGREE + 1]; poly::MAX_DEGREE + 1],
}

impl Moments {
    /// The moments up to degree N − 1 = 2m (N a constant, so that the
    /// loops unroll).
    #[inline]
    fn of<const N: usize>(pts: &[(f64, f64, f64, f64)]) -> Self {
        let mut out = Moments {
            w: Default::default(),
            f: Default::default(),
        };
        let half = N / 2;
        for &(u, v, f, w) in pts {
            // w·u^a and v^b
            let mut wu = [w; N];
            let mut vb = [1.0; N];
            for a in 1..N {
                wu[a] = wu[a - 1] * u;
                vb[a] = vb[a - 1] * v;
            }
            for b in 0..N {
                for a in 0..N - b {
                    out.w[b][a] += wu[a] * vb[b];
                }
            }
            for b in 0..=half {
                let fv = f * vb[b];
                for a in 0..=half - b {
                    out.f[b][a] += wu[a] * fv;
                }
            }
        }
        out
    }

    /// The normal equations of the first `k` monomials (a degree the
    /// moments reach).
    #[inline]
    fn normal_equations(&self, k: usize) -> ([[f64; MAX_COEFFS]; MAX_COEFFS], [f64; MAX_COEFFS]) {
        let mut a = [[0.0f64; MAX_COEFFS]; MAX_COEFFS];
        let mut b = [0.0f64; MAX_COEFFS];
        for r in 0..k {
            let (ar, br) = poly::EXPONENTS[r];
            for s in 0..k {
                let (as_, bs) = poly::EXPONENTS[s];
                a[r][s] = self.w[br + bs][ar + as_];
            }
            b[r] = self.f[br][ar];
        }
        (a, b)
    }
}

/// Largest slope |∇g| the fitted patch may reach on the edge of its
/// support (radius 1.5 h): 3, about 72° from the MLS plane.
pub const MAX_SLOPE: f64 = 3.0;

/// A fit whose patch stands steeper than [`MAX_SLOPE`] against its own
/// reference plane somewhere on the edge of its support is rejected (and
/// the degree lowered): it comes from a neighbourhood that leaves a
/// direction unconstrained (a thin part, a tip, points nearly on a line),
/// and would draw a long blade far off the surface.
fn slope_is_sane(m: usize, b: &[f64; MAX_COEFFS]) -> bool {
    static RING: std::sync::LazyLock<[(f64, f64); 16]> = std::sync::LazyLock::new(|| {
        std::array::from_fn(|i| {
            let a = i as f64 / 16.0 * std::f64::consts::TAU;
            (1.5 * a.cos(), 1.5 * a.sin())
        })
    });
    let limit = MAX_SLOPE * MAX_SLOPE;
    RING.iter().all(|&(u, v)| {
        let (gu, gv) = if m <= 2 {
            // a quadric's gradient, written out
            (
                b[1] + 2.0 * b[3] * u + b[4] * v,
                b[2] + b[4] * u + 2.0 * b[5] * v,
            )
        } else {
            let (_, gu, gv) = poly::eval_grad(m, b, u, v);
            (gu, gv)
        };
        gu * gu + gv * gv <= limit
    })
}

/// Distance of a local point (u, v, w) from the patch w = g(u, v), to first
/// order: |w − g| / √(1 + |∇g|²).
#[inline]
pub fn patch_distance(degree: usize, coeffs: &[f64], l: DVec3) -> f64 {
    patch_distance_grad(degree, coeffs, l).0
}

/// [`patch_distance`], and g's gradient (∂g/∂u, ∂g/∂v) at (u, v), for a
/// caller that also wants the patch normal there.
#[inline]
pub fn patch_distance_grad(degree: usize, coeffs: &[f64], l: DVec3) -> (f64, f64, f64) {
    let (g, gu, gv) = poly::eval_grad(degree, coeffs, l.x, l.y);
    ((l.z - g).abs() / (1.0 + gu * gu + gv * gv).sqrt(), gu, gv)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Plane, h and polynomial at `center` in one call.
    #[derive(Debug, Clone, Copy, PartialEq)]
    struct LocalFit {
        /// Plane step.
        plane: PlaneFit,
        /// Polynomial step.
        poly: PolyFit,
    }

    /// Fits the whole local MLS approximation at `center`.
    fn fit_local(center: DVec3, nbrs: &[DVec3], degree: usize) -> Option<LocalFit> {
        let plane = fit_plane(center, nbrs)?;
        let poly = fit_poly(&plane.frame, plane.h, center, nbrs, degree);
        Some(LocalFit { plane, poly })
    }
    use crate::poly::exponents;

    fn grid(n: i32, step: f64, f: impl Fn(f64, f64) -> f64) -> Vec<DVec3> {
        let mut v = Vec::new();
        for i in -n..=n {
            for j in -n..=n {
                // a slightly irregular grid
                let x = (i as f64 + 0.17 * ((j * 3 + i) as f64).sin()) * step;
                let y = (j as f64 + 0.11 * ((i * 5 - j) as f64).cos()) * step;
                v.push(DVec3::new(x, y, f(x, y)));
            }
        }
        v
    }

    /// The moments give the normal equations that accumulating the
    /// monomials' products does (AᵀWA and AᵀWf term by term), at every
    /// degree, for the degree they were taken at and the lower ones.
    #[test]
    fn moments_give_the_normal_equations() {
        let mut rng = crate::synth::SplitMix::new(3);
        let pts: Vec<(f64, f64, f64, f64)> = (0..300)
            .map(|_| (2.5 * rng.sym(), 2.5 * rng.sym(), rng.sym(), rng.next_f64()))
            .collect();
        let moments = [
            Moments::of::<1>(&pts),
            Moments::of::<3>(&pts),
            Moments::of::<5>(&pts),
            Moments::of::<7>(&pts),
            Moments::of::<9>(&pts),
        ];
        for (top, mom) in moments.iter().enumerate() {
            for m in 0..=top {
                let k = num_coeffs(m);
                let (a, b) = mom.normal_equations(k);
                let mut mono = [0.0; MAX_COEFFS];
                let (mut a0, mut b0) = ([[0.0f64; MAX_COEFFS]; MAX_COEFFS], [0.0; MAX_COEFFS]);
                for &(u, v, f, w) in &pts {
                    poly::monomials(m, u, v, &mut mono);
                    for r in 0..k {
                        b0[r] += w * mono[r] * f;
                        for s in 0..k {
                            a0[r][s] += w * mono[r] * mono[s];
                        }
                    }
                }
                for r in 0..k {
                    assert!((b[r] - b0[r]).abs() <= 1e-12 * b0[r].abs().max(1.0), "b{r}");
                    for s in 0..k {
                        let tol = 1e-12 * a0[r][s].abs().max(1.0);
                        assert!((a[r][s] - a0[r][s]).abs() <= tol, "degree {m}: a{r}{s}");
                    }
                }
            }
        }
    }

    #[test]
    fn polynomial_of_degree_m_is_recovered_exactly() {
        for m in 1..=4usize {
            let k = num_coeffs(m);
            let truth: Vec<f64> = (0..k)
                .map(|i| 0.3 * ((i as f64) * 1.7 + 0.4).sin())
                .collect();
            let step = 0.01;
            let pts = grid(4, step, |x, y| poly::eval(m, &truth, x, y));
            let frame = Frame::from_normal(DVec3::ZERO, DVec3::Z);
            // the frame's u, v are not x, y: rotate the truth into it by
            // sampling in world coordinates and comparing g at local points
            let fit = fit_poly(&frame, 0.03, DVec3::ZERO, &pts, m);
            assert_eq!(fit.degree, m);
            for p in &pts {
                let l = frame.to_local(*p);
                assert!((fit.eval(l.x, l.y) - l.z).abs() < 1e-12);
            }
            // and with u = x, v = y the coefficients themselves
            let xy = Frame {
                origin: DVec3::ZERO,
                u: DVec3::X,
                v: DVec3::Y,
                n: DVec3::Z,
            };
            let fit = fit_poly(&xy, 0.03, DVec3::ZERO, &pts, m);
            for i in 0..k {
                let (a, b) = exponents(i);
                let scale = 0.03f64.powi(1 - (a + b) as i32); // coefficient's natural size
                let rel =
                    (fit.coeffs[i] - truth[i]).abs() / (truth[i].abs().max(1e-3 * scale.abs()));
                assert!(rel < 1e-9, "m={m} c{i}: {} vs {}", fit.coeffs[i], truth[i]);
            }
        }
    }

    #[test]
    fn tilted_plane_is_recovered_by_whole_fit() {
        let n = DVec3::new(0.2, -0.5, 1.0).normalize();
        let f = Frame::from_normal(DVec3::new(1.0, 2.0, 3.0), n);
        let mut pts = Vec::new();
        for i in -3..=3 {
            for j in -3..=3 {
                pts.push(f.to_world(DVec3::new(i as f64 * 0.1, j as f64 * 0.13, 0.0)));
            }
        }
        let fit = fit_local(pts[24], &pts, 2).unwrap();
        assert!(fit.plane.frame.n.dot(n).abs() > 1.0 - 1e-12);
        assert!(fit.poly.coeffs.iter().all(|c| c.abs() < 1e-9));
    }

    #[test]
    fn degenerate_neighbourhoods_fall_back() {
        // collinear neighbourhood: no plane
        let line: Vec<DVec3> = (0..10).map(|i| DVec3::X * i as f64).collect();
        assert!(fit_plane(line[0], &line).is_none());
        let spot = vec![DVec3::ONE; 10];
        assert!(fit_plane(spot[0], &spot).is_none());
        // 5 points cannot carry a quadric (6 coefficients): lower degree
        let pts: Vec<DVec3> = [(0., 0.), (1., 0.), (0., 1.), (-1., 0.), (0., -1.)]
            .iter()
            .map(|&(x, y)| DVec3::new(x, y, 0.1 * x))
            .collect();
        let frame = Frame::from_normal(DVec3::ZERO, DVec3::Z);
        let fit = fit_poly(&frame, 1.0, DVec3::ZERO, &pts, 2);
        assert_eq!(fit.degree, 1);
    }

    #[test]
    fn error_falls_at_rate_h_pow_m_plus_one() {
        // z = sin(x) cos(1.3 y) + 0.2 x^3 y: fit at the origin with spacing
        // halved four times; max error over the disc of radius h against the
        // analytic surface should fall like h^(m+1) (or faster).
        let f = |x: f64, y: f64| (x + 0.3).sin() * (1.3 * y).cos() + 0.2 * x * x * x * y;
        for m in 1..=3usize {
            let mut errs = Vec::new();
            let mut hs = Vec::new();
            for level in 0..4 {
                let step = 0.04 / 2f64.powi(level);
                let pts = grid(3, step, f);
                let c = DVec3::new(0.0, 0.0, f(0.0, 0.0));
                let fit = fit_local(c, &pts, m).unwrap();
                let fr = fit.plane.frame;
                let h = fit.plane.h;
                let mut e = 0.0f64;
                for a in 0..16 {
                    let t = a as f64 / 16.0 * std::f64::consts::TAU;
                    for r in [0.3, 0.6, 1.0] {
                        let l = DVec3::new(r * h * t.cos(), r * h * t.sin(), 0.0);
                        let l = DVec3::new(l.x, l.y, fit.poly.eval(l.x, l.y));
                        let w = fr.to_world(l);
                        e = e.max((w.z - f(w.x, w.y)).abs());
                    }
                }
                errs.push(e);
                hs.push(h);
            }
            let slope = (errs[0] / errs[3]).ln() / (hs[0] / hs[3]).ln();
            assert!(
                slope > m as f64 + 1.0 - 0.3,
                "degree {m}: slope {slope}, errors {errs:?}"
            );
        }
    }
}
