//! One ray against one splat, exactly (paper §3, eq. 5; fig. 4): the
//! path every pixel the SIMD kernels leave open takes, and the oracle they
//! are tested against.
//!
//! The ray o + t d is in the splat's frame scaled by 1/R, so the disc is
//! the unit disc and the patch w = g′(u, v). Its interval inside the
//! bounding cylinder (u² + v² ≤ 1, |w| ≤ H) comes first; the ray parameter
//! is then re-centred on that interval and scaled to [−1, 1], so F(s) has
//! coefficients of order one whatever the distance. Degrees 1–2 are solved
//! by [`stable_quadratic`]; degrees 3–4 are bracketed at F's critical
//! points and each piece solved by safeguarded Newton–bisection
//! ([`roots::first_root_in`]). The hit is the nearest root in the interval
//! whose (u, v) lies in the disc (and on the kept side of its clip line,
//! [`asplat_core::Clip`]); nearer roots outside it are skipped.
use crate::ray_poly::{patch_grad, quadric_along_ray, stable_quadratic};
use crate::roots;
use asplat_core::poly::{exponents, num_coeffs, MAX_COEFFS};
use glam::Vec3;

/// The result of intersecting one ray with one splat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalHit {
    /// View depth (ray parameter).
    pub t: f32,
    /// Hit position in the unit disc.
    pub u: f32,
    /// Hit position in the unit disc.
    pub v: f32,
    /// ∂g/∂u at the hit.
    pub gu: f32,
    /// ∂g/∂v at the hit.
    pub gv: f32,
}

/// Intersects the ray o + t d (scaled local frame) with the patch
/// w = g'(u, v), u² + v² ≤ 1, |w| ≤ hb, for t ≥ 0. `c` are g's
/// coefficients of degree `m` in [`asplat_core::poly`] order.
#[inline]
pub fn intersect_local(
    m: usize,
    c: &[f32; MAX_COEFFS],
    hb: f32,
    o: Vec3,
    d: Vec3,
    cyl_c: f32,
) -> Option<LocalHit> {
    intersect_local_before(m, c, hb, o, d, cyl_c, f32::INFINITY, &NO_CLIP)
}

/// No clip line: every point of the unit disc has 1·u + 0·v ≤ 1.
pub const NO_CLIP: [f32; 3] = [1.0, 0.0, 1.0];

/// [`intersect_local`] for hits no farther than `t_max` (a splat whose
/// cylinder the ray enters beyond `t_max` is dismissed before any root is
/// solved: pass 1 passes the current pushed-back depth), on a disc cut by
/// the clip line a·u + b·v ≤ d (`clip` = [a, b, d] in the unit disc,
/// [`NO_CLIP`] for none): a root beyond the line is skipped for the next,
/// as one outside the disc is.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn intersect_local_before(
    m: usize,
    c: &[f32; MAX_COEFFS],
    hb: f32,
    o: Vec3,
    d: Vec3,
    cyl_c: f32,
    t_max: f32,
    clip: &[f32; 3],
) -> Option<LocalHit> {
    let (t0, t1) = cylinder_interval(hb, o, d, cyl_c)?;
    if t0 > t_max {
        return None;
    }
    // re-centre: t = tm + half · s, s ∈ [−1, 1]
    let tm = 0.5 * (t0 + t1);
    let half = 0.5 * (t1 - t0);
    let seg = Segment {
        tm,
        half,
        p0: o + d * tm,
        dd: d * half,
        clip: *clip,
    };
    if m <= 2 {
        let (lo, hi) = quadric_roots(c, &seg)?;
        seg.accept(m, c, lo).or_else(|| seg.accept(m, c, hi))
    } else {
        solve_general(m, c, &seg)
    }
}

/// The ray's interval [t0, t1], t0 ≥ 0, inside the cylinder u² + v² ≤ 1
/// (`cyl_c` = o.x² + o.y² − 1) and the slab |w| ≤ hb; None when empty.
#[inline]
fn cylinder_interval(hb: f32, o: Vec3, d: Vec3, cyl_c: f32) -> Option<(f32, f32)> {
    let a = d.x * d.x + d.y * d.y;
    let b = 2.0 * (o.x * d.x + o.y * d.y);
    let (mut t0, mut t1);
    if a <= 1e-12 * d.length_squared() {
        if cyl_c > 0.0 {
            return None;
        }
        t0 = f32::NEG_INFINITY;
        t1 = f32::INFINITY;
    } else {
        let (r0, r1) = stable_quadratic(a, b, cyl_c)?;
        t0 = r0.min(r1);
        t1 = r0.max(r1);
    }
    let slab = hb * 1.0001 + 1e-6;
    if d.z.abs() > 1e-20 {
        let inv = 1.0 / d.z;
        let ta = (-slab - o.z) * inv;
        let tb = (slab - o.z) * inv;
        t0 = t0.max(ta.min(tb));
        t1 = t1.min(ta.max(tb));
    } else if o.z.abs() > slab {
        return None;
    }
    t0 = t0.max(0.0);
    (t0 <= t1).then_some((t0, t1))
}

/// The ray's stretch inside the cylinder as p0 + s dd, s ∈ [−1, 1], with
/// t = tm + half · s.
struct Segment {
    tm: f32,
    half: f32,
    p0: Vec3,
    dd: Vec3,
    /// the clip line [a, b, d]: the disc keeps a·u + b·v ≤ d
    clip: [f32; 3],
}

impl Segment {
    /// The hit at s, if s lies on the segment, in the disc and at t ≥ 0
    /// (a root outside the disc is skipped for the next one: fig. 4).
    #[inline]
    fn accept(&self, m: usize, c: &[f32; MAX_COEFFS], s: f32) -> Option<LocalHit> {
        if !(-1.0 - 1e-5..=1.0 + 1e-5).contains(&s) {
            return None;
        }
        let s = s.clamp(-1.0, 1.0);
        let u = self.p0.x + s * self.dd.x;
        let v = self.p0.y + s * self.dd.y;
        if u * u + v * v > 1.0 + 1e-5 {
            return None;
        }
        let [a, b, d] = self.clip;
        if a * u + b * v > d + 1e-5 {
            return None;
        }
        let t = self.tm + self.half * s;
        if t < 0.0 {
            return None;
        }
        let (gu, gv) = patch_grad(m, c, u, v);
        Some(LocalHit { t, u, v, gu, gv })
    }
}

/// Degrees 1–2 in f32: the roots of F(s), nearer first; a linear F gives
/// its one root and NaN (which [`Segment::accept`] rejects).
#[inline]
fn quadric_roots(c: &[f32; MAX_COEFFS], seg: &Segment) -> Option<(f32, f32)> {
    let (p0, dd) = (seg.p0, seg.dd);
    let [a0, a1, a2] = quadric_along_ray(
        [c[0], c[1], c[2], c[3], c[4], c[5]],
        p0.x,
        dd.x,
        p0.y,
        dd.y,
        p0.z,
        dd.z,
    );
    if a2.abs() <= 1e-6 * (a1.abs() + a0.abs()) {
        if a1 == 0.0 {
            return None;
        }
        return Some((-a0 / a1, f32::NAN));
    }
    let (r0, r1) = stable_quadratic(a2, a1, a0)?;
    Some(if r0 <= r1 { (r0, r1) } else { (r1, r0) })
}

/// Degrees 3–4: F(s) expanded in f64 and solved by bracketing.
fn solve_general(m: usize, c: &[f32; MAX_COEFFS], seg: &Segment) -> Option<LocalHit> {
    let f = along_ray_f64(m, c, seg);
    let mut found = None;
    roots::first_root_in(&f[..=m], -1.0 - 1e-5, 1.0 + 1e-5, 1e-9, |s| {
        found = seg.accept(m, c, s as f32);
        found.is_some()
    });
    found
}

/// F(s) = g′(p0.x + s dd.x, p0.y + s dd.y) − (p0.z + s dd.z) as
/// coefficients in s (eq. 5), any degree, in f64: the powers of the two
/// linear forms by the binomial recurrence, then each monomial's product.
fn along_ray_f64(m: usize, c: &[f32; MAX_COEFFS], seg: &Segment) -> [f64; 5] {
    let mut f = [0.0f64; 5];
    let mut up = [[0.0f64; 5]; 5];
    let mut vp = [[0.0f64; 5]; 5];
    up[0][0] = 1.0;
    vp[0][0] = 1.0;
    let (p0, dd) = (seg.p0, seg.dd);
    let (ux, uy, vx, vy) = (p0.x as f64, dd.x as f64, p0.y as f64, dd.y as f64);
    for k in 1..=m {
        for j in 0..=k {
            let lo = if j < k { up[k - 1][j] * ux } else { 0.0 };
            let hi = if j > 0 { up[k - 1][j - 1] * uy } else { 0.0 };
            up[k][j] = lo + hi;
            let lo = if j < k { vp[k - 1][j] * vx } else { 0.0 };
            let hi = if j > 0 { vp[k - 1][j - 1] * vy } else { 0.0 };
            vp[k][j] = lo + hi;
        }
    }
    for (i, &ci) in c.iter().enumerate().take(num_coeffs(m)) {
        if ci == 0.0 {
            continue;
        }
        let (ea, eb) = exponents(i);
        for ja in 0..=ea {
            let ua = up[ea][ja] * ci as f64;
            for jb in 0..=eb {
                f[ja + jb] += ua * vp[eb][jb];
            }
        }
    }
    f[0] -= p0.z as f64;
    f[1] -= dd.z as f64;
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ray straight down at (x, y) onto the patch, from above it.
    fn down(m: usize, c: &[f32; MAX_COEFFS], x: f32, y: f32, clip: &[f32; 3]) -> Option<LocalHit> {
        let o = Vec3::new(x, y, 2.0);
        let cyl = x * x + y * y - 1.0;
        intersect_local_before(m, c, 1.5, o, -Vec3::Z, cyl, f32::INFINITY, clip)
    }

    #[test]
    fn a_clip_line_cuts_the_disc_where_it_says() {
        let flat = [0.0f32; MAX_COEFFS];
        // keep u·0.6 + v·0.8 ≤ 0.25
        let clip = [0.6, 0.8, 0.25];
        for (x, y) in [(0.0, 0.0), (-0.5, 0.2), (0.5, -0.3), (0.1, 0.2)] {
            let kept = 0.6 * x + 0.8 * y <= 0.25;
            assert_eq!(down(1, &flat, x, y, &clip).is_some(), kept, "at ({x}, {y})");
            assert!(down(1, &flat, x, y, &NO_CLIP).is_some());
        }
    }

    #[test]
    fn a_root_beyond_the_clip_line_gives_way_to_the_next() {
        // w = 0.8 − 2u²: a ray along u at w = 0.3 meets the patch at
        // u = ±0.5; clipped at u ≤ 0 the nearer root (u = 0.5) is beyond
        // the line and the hit is the farther one, at u = −0.5
        let mut c = [0.0f32; MAX_COEFFS];
        c[0] = 0.8;
        c[3] = -2.0;
        let o = Vec3::new(2.0, 0.0, 0.3);
        let d = -Vec3::X;
        let cyl = o.x * o.x - 1.0;
        for m in [2, 3, 4] {
            let whole = intersect_local_before(m, &c, 1.0, o, d, cyl, f32::INFINITY, &NO_CLIP);
            assert!((whole.unwrap().u - 0.5).abs() < 1e-4, "degree {m}");
            let cut = [1.0, 0.0, 0.0];
            let h = intersect_local_before(m, &c, 1.0, o, d, cyl, f32::INFINITY, &cut);
            assert!((h.unwrap().u + 0.5).abs() < 1e-4, "degree {m}: {h:?}");
        }
    }
}
