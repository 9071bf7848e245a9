//! Eight rays against one splat at once (SIMD, `wide::f32x8`): pixels
//! x … x+7 of a row share the splat's local ray set-up, and their
//! directions are affine in x. Degrees ≤ 2 are exact here ([`quadric8`]);
//! cubics are settled where a quick quadric start plus Newton proves a hit
//! or a miss ([`cubic8`]); other lanes go to [`super::scalar`] after the
//! conservative [`cylinder_mask`] pre-test.
use super::setup::Prep;
use crate::ray_poly::quadric_along_ray;
use asplat_core::poly::MAX_COEFFS;
use glam::Vec3;

/// discriminant Δ, q = −½(b + sign(b)√Δ) and the roots (q/a, c/q). Lanes
/// with Δ < 0, a = 0 or q = 0 give NaN or ±∞ roots: callers mask them.
#[inline]
fn quadratic8(
    a: wide::f32x8,
    b: wide::f32x8,
    c: wide::f32x8,
) -> (wide::f32x8, wide::f32x8, wide::f32x8, wide::f32x8) {
    use wide::{f32x8, CmpLt};
    let disc = b * b - f32x8::splat(4.0) * a * c;
    let sq = disc.max(f32x8::ZERO).sqrt();
    let q = f32x8::splat(-0.5) * (b + b.cmp_lt(f32x8::ZERO).blend(-sq, sq));
    (disc, q, q / a, c / q)
}

/// The quadric coefficients c₀ … c₅ of a patch, one per lane set.
#[inline]
fn quadric_lanes(c: &[f32; MAX_COEFFS]) -> [wide::f32x8; 6] {
    std::array::from_fn(|i| wide::f32x8::splat(c[i]))
}

/// The local ray directions `row + (x + l) · step` of eight pixels, by axis.
#[inline]
fn lane_dirs(row: Vec3, step: Vec3, x: f32) -> (wide::f32x8, wide::f32x8, wide::f32x8) {
    use wide::f32x8;
    let xs = f32x8::new([
        x,
        x + 1.0,
        x + 2.0,
        x + 3.0,
        x + 4.0,
        x + 5.0,
        x + 6.0,
        x + 7.0,
    ]);
    (
        f32x8::splat(row.x) + xs * f32x8::splat(step.x),
        f32x8::splat(row.y) + xs * f32x8::splat(step.y),
        f32x8::splat(row.z) + xs * f32x8::splat(step.z),
    )
}

/// Eight local rays and where they cross the splat plane w = 0.
struct PlaneCrossing {
    dx: wide::f32x8,
    dy: wide::f32x8,
    dz: wide::f32x8,
    /// lanes not too close to parallel to the plane for the re-centred form
    steep: wide::f32x8,
    /// ray parameter of the crossing
    tc: wide::f32x8,
    /// crossing point (u, v)
    ux: wide::f32x8,
    vx: wide::f32x8,
}

impl PlaneCrossing {
    /// (dx, dy, dz, steep, tc, ux, vx)
    #[inline]
    #[allow(clippy::type_complexity)]
    fn parts(
        self,
    ) -> (
        wide::f32x8,
        wide::f32x8,
        wide::f32x8,
        wide::f32x8,
        wide::f32x8,
        wide::f32x8,
        wide::f32x8,
    ) {
        (
            self.dx, self.dy, self.dz, self.steep, self.tc, self.ux, self.vx,
        )
    }
}

/// The rays `row + (x + l) · step` from `o`, re-centred on their plane
/// crossing t_c = −o_z/d_z (shared by [`quadric8`] and [`cubic8`]).
#[inline]
fn plane_crossing8(o: Vec3, row: Vec3, step: Vec3, x: f32) -> PlaneCrossing {
    use wide::{f32x8, CmpGt};
    let (dx, dy, dz) = lane_dirs(row, step, x);
    let steep = dz
        .abs()
        .cmp_gt(f32x8::splat(1e-3) * (dx.abs() + dy.abs() + dz.abs()));
    let tc = f32x8::splat(-o.z) / steep.blend(dz, f32x8::splat(1.0));
    PlaneCrossing {
        dx,
        dy,
        dz,
        steep,
        tc,
        ux: f32x8::splat(o.x) + dx * tc,
        vx: f32x8::splat(o.y) + dy * tc,
    }
}

/// Eight rays against one splat of degree ≤ 2 at once (SIMD): the local
/// rays `row + (x + l) · step` for l = 0..8 from `o`. Returns, per lane, the
/// hit (t, u, v) in `out` and two masks: lanes that hit (nearest root with
/// t ≥ 0, inside the disc, not beyond `t_max`) and lanes too close to
/// parallel to the splat plane for this form, which the caller traces with
/// [`intersect_local_before`].
///
/// The ray parameter is re-centred on the plane crossing t_c = −o_z/d_z, so
/// F(s) = g′(p₀ + s d) − s d_z with p₀ on the plane; every root inside the
/// disc lies inside the slab, so no cylinder interval is needed.
#[inline]
pub fn quadric8(
    c: &[f32; MAX_COEFFS],
    o: Vec3,
    row: Vec3,
    step: Vec3,
    x: f32,
    t_max: &[f32; 8],
) -> (u32, u32, [[f32; 8]; 3]) {
    use wide::{f32x8, CmpGe, CmpLe};
    let (dx, dy, dz, steep, tc, ux, vx) = plane_crossing8(o, row, step, x).parts();
    let sp = |v: f32| f32x8::splat(v);
    let [a0, a1, a2] = quadric_along_ray(quadric_lanes(c), ux, dx, vx, dy, f32x8::ZERO, dz);
    let linear = a2.abs().cmp_le(sp(1e-6) * (a1.abs() + a0.abs()));
    let (disc, _, q0, q1) = quadratic8(a2, a1, a0);
    let lin_root = -a0 / a1;
    let r0 = linear.blend(lin_root, q0);
    let r1 = linear.blend(lin_root, q1);
    let lo = r0.min(r1);
    let hi = r0.max(r1);
    let tmax = f32x8::new(*t_max);
    let ok = |s: f32x8| {
        let t = tc + s;
        let u = ux + s * dx;
        let v = vx + s * dy;
        let inside =
            (u * u + v * v).cmp_le(sp(1.0 + 1e-5)) & t.cmp_ge(f32x8::ZERO) & t.cmp_le(tmax);
        (inside, t, u, v)
    };
    let (ok_lo, t_lo, u_lo, v_lo) = ok(lo);
    let (ok_hi, t_hi, u_hi, v_hi) = ok(hi);
    let real = linear | disc.cmp_ge(f32x8::ZERO);
    let hit = real & steep & (ok_lo | ok_hi);
    let t = ok_lo.blend(t_lo, t_hi);
    let u = ok_lo.blend(u_lo, u_hi);
    let v = ok_lo.blend(v_lo, v_hi);
    // a NaN from a degenerate lane fails every comparison above: no hit
    (
        hit.move_mask() as u32,
        (!steep).move_mask() as u32,
        [t.to_array(), u.to_array(), v.to_array()],
    )
}

/// Eight rays against one cubic splat at once (SIMD). Fitted cubics are
/// quadrics plus a small cubic term, so the quadric part's root (as in
/// [`quadric8`]) is polished by three Newton steps on the full cubic
/// F(s) = g′(p₀ + s d) − s d_z. A lane is reported only if the polished
/// point is a root (|F| ≤ 1e-5 against F's terms), lies in the disc, in
/// 0 ≤ t ≤ t_max, and F keeps one sign from the ray's entry into the disc
/// up to just before it (no earlier crossing). A lane is a sure miss if the
/// ray misses the disc or F keeps one sign over its whole stretch in it
/// (checked at the ends and the critical points between). The lanes that
/// are neither are returned as unsure, for the exact scalar path.
#[inline]
pub fn cubic8(
    c: &[f32; MAX_COEFFS],
    o: Vec3,
    row: Vec3,
    step: Vec3,
    x: f32,
    t_max: &[f32; 8],
) -> (u32, u32, [[f32; 8]; 3]) {
    use wide::{f32x8, CmpGe, CmpGt, CmpLe, CmpLt};
    let (dx, dy, dz, steep, tc, ux, vx) = plane_crossing8(o, row, step, x).parts();
    let sp = |v: f32| f32x8::splat(v);
    let zero = f32x8::ZERO;
    let k: [f32x8; 10] = std::array::from_fn(|i| sp(c[i]));
    let (ux2, vx2, dx2, dy2) = (ux * ux, vx * vx, dx * dx, dy * dy);
    // quadric part, written with the squares the cubic terms share (not
    // `quadric_along_ray`: its products round differently by an ulp, and
    // the pictures are kept bit for bit)
    let q0 = k[0] + k[1] * ux + k[2] * vx + k[3] * ux2 + k[4] * ux * vx + k[5] * vx2;
    let q1 = k[1] * dx
        + k[2] * dy
        + sp(2.0) * k[3] * ux * dx
        + k[4] * (ux * dy + dx * vx)
        + sp(2.0) * k[5] * vx * dy
        - dz;
    let q2 = k[3] * dx2 + k[4] * dx * dy + k[5] * dy2;
    // cubic additions
    let a0 = q0 + k[6] * ux2 * ux + k[7] * ux2 * vx + k[8] * ux * vx2 + k[9] * vx2 * vx;
    let a1 = q1
        + sp(3.0) * k[6] * ux2 * dx
        + k[7] * (ux2 * dy + sp(2.0) * ux * dx * vx)
        + k[8] * (dx * vx2 + sp(2.0) * ux * vx * dy)
        + sp(3.0) * k[9] * vx2 * dy;
    let a2 = q2
        + sp(3.0) * k[6] * ux * dx2
        + k[7] * (sp(2.0) * ux * dx * dy + dx2 * vx)
        + k[8] * (ux * dy2 + sp(2.0) * dx * vx * dy)
        + sp(3.0) * k[9] * vx * dy2;
    let a3 = k[6] * dx2 * dx + k[7] * dx2 * dy + k[8] * dx * dy2 + k[9] * dy2 * dy;
    let f = |s: f32x8| ((a3 * s + a2) * s + a1) * s + a0;
    let fd = |s: f32x8| (sp(3.0) * a3 * s + sp(2.0) * a2) * s + a1;
    // the quadric root nearest the eye in the disc, as a start
    let linear = q2.abs().cmp_le(sp(1e-6) * (q1.abs() + q0.abs()));
    let (disc, _, s0, s1) = quadratic8(q2, q1, q0);
    let lin_root = -q0 / q1;
    let r0 = linear.blend(lin_root, s0);
    let r1 = linear.blend(lin_root, s1);
    let (lo, hi) = (r0.min(r1), r0.max(r1));
    let inside = |s: f32x8| {
        let (u, v) = (ux + s * dx, vx + s * dy);
        (u * u + v * v).cmp_le(sp(1.0)) & (tc + s).cmp_ge(zero)
    };
    let real = linear | disc.cmp_ge(zero);
    let start_ok = real & (inside(lo) | inside(hi));
    let mut sv = inside(lo).blend(lo, hi);
    for _ in 0..3 {
        let d = fd(sv);
        sv = d.abs().cmp_gt(zero).blend(sv - f(sv) / d, sv);
    }
    let t = tc + sv;
    let u = ux + sv * dx;
    let v = vx + sv * dy;
    let mag = a0.abs() + (a1 * sv).abs() + (a2 * sv * sv).abs() + (a3 * sv * sv * sv).abs();
    let is_root = f(sv).abs().cmp_le(sp(1e-5) * (mag + sp(1e-6)));
    // no earlier crossing: F at the disc entry has the sign F has just before sv
    let qa = dx2 + dy2;
    let qb = sp(2.0) * (ux * dx + vx * dy);
    let qc = ux2 + vx2 - sp(1.0);
    let (cd, _, c0, c1) = quadratic8(qa, qb, qc);
    let entry = c0.min(c1).max(-tc);
    let before = sv - sp(1e-3) * (sv - entry).abs();
    let fe = f(entry);
    // F′'s roots: where F could turn back across zero before sv
    let (ca, cb) = (sp(3.0) * a3, sp(2.0) * a2);
    let (dd, _, d0, d1) = quadratic8(ca, cb, a1);
    let lin_d = ca.abs().cmp_le(sp(1e-7) * (cb.abs() + a1.abs()));
    let (e0, e1) = (lin_d.blend(-a1 / cb, d0), lin_d.blend(-a1 / cb, d1));
    let crit_real = lin_d | dd.cmp_ge(zero);
    let clear = |e: f32x8| {
        let between = crit_real & e.cmp_gt(entry) & e.cmp_lt(before);
        // a critical point in between is harmless if F keeps its sign there
        !between | (f(e) * fe).cmp_gt(zero)
    };
    let monotone_before = (fe * f(before)).cmp_gt(zero) & clear(e0) & clear(e1);
    let tmax = f32x8::new(*t_max);
    let hit = steep
        & start_ok
        & is_root
        & monotone_before
        & (u * u + v * v).cmp_le(sp(1.0 + 1e-5))
        & t.cmp_ge(zero)
        & t.cmp_le(tmax);
    // a sure miss: the ray misses the disc, or F keeps one sign over the
    // whole stretch in the disc (ends and critical points in between)
    let exit = c0.max(c1).min(tmax - tc);
    let in_disc = cd.cmp_ge(zero) & entry.cmp_le(exit);
    let fx = f(exit);
    let keeps = |e: f32x8| {
        let between = crit_real & e.cmp_gt(entry) & e.cmp_lt(exit);
        !between | (f(e) * fe).cmp_gt(zero)
    };
    let miss = steep & (!in_disc | ((fe * fx).cmp_gt(zero) & keeps(e0) & keeps(e1)));
    (
        hit.move_mask() as u32,
        (!(hit | miss)).move_mask() as u32,
        [t.to_array(), u.to_array(), v.to_array()],
    )
}

/// Which of the eight pixels x .. x+7 of a row (local ray `row + x · dx`)
/// can hit the splat: the ray meets the cylinder u² + v² ≤ 1 inside the
/// slab |w| ≤ hb at t ≥ 0. Conservative (lanes where the ray is almost
/// parallel to the axis pass), so the exact test decides.
#[inline]
pub(super) fn cylinder_mask(pr: &Prep, hb: f32, row: Vec3, x: f32) -> u32 {
    use wide::{f32x8, CmpEq, CmpGe, CmpLe};
    let (dx, dy, dz) = lane_dirs(row, pr.dx, x);
    let (ox, oy, oz) = (
        f32x8::splat(pr.o.x),
        f32x8::splat(pr.o.y),
        f32x8::splat(pr.o.z),
    );
    let c = f32x8::splat(pr.cyl_c);
    let a = dx * dx + dy * dy;
    let b = f32x8::splat(2.0) * (ox * dx + oy * dy);
    let (disc, q, r0, r1) = quadratic8(a, b, c);
    let mut t0 = r0.min(r1);
    let mut t1 = r0.max(r1);
    let slab = f32x8::splat(hb * 1.0001 + 1e-6);
    let ta = (-slab - oz) / dz;
    let tb = (slab - oz) / dz;
    t0 = t0.max(ta.min(tb)).max(f32x8::ZERO);
    t1 = t1.min(ta.max(tb));
    let ok = disc.cmp_ge(f32x8::ZERO) & t0.cmp_le(t1);
    // nearly axis-parallel rays (a ≈ 0) or q = 0: let the exact test decide
    let unsure = a.cmp_le(f32x8::splat(1e-12) * (a + dz * dz)) | q.cmp_eq(f32x8::ZERO);
    (ok | unsure).move_mask() as u32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpu::scalar::intersect_local;
    use asplat_core::poly::num_coeffs;

    type Kernel =
        fn(&[f32; MAX_COEFFS], Vec3, Vec3, Vec3, f32, &[f32; 8]) -> (u32, u32, [[f32; 8]; 3]);

    /// A SIMD kernel against the scalar (oracle-tested) path on random
    /// patches of degree `m` and rays: every lane it settles must agree.
    fn simd_agrees(m: usize, kernel: Kernel, scale: impl Fn(usize) -> f32, seed: u64) {
        let mut rng = asplat_core::testing::Rng::new(seed);
        let mut rnd = || rng.sym() as f32;
        let (mut agree, mut total, mut hits) = (0, 0, 0usize);
        for _ in 0..20_000 {
            let mut c = [0.0f32; MAX_COEFFS];
            for (i, ci) in c.iter_mut().enumerate().take(num_coeffs(m)) {
                *ci = rnd() * scale(i);
            }
            let hb: f32 = c.iter().map(|x| x.abs()).sum();
            let o = Vec3::new(3.0 * rnd(), 3.0 * rnd(), 5.0 + 20.0 * rnd().abs());
            let row = Vec3::new(-o.x + 0.5 * rnd(), -o.y + 0.5 * rnd(), -o.z) / o.length();
            let step = Vec3::new(0.01 * rnd(), 0.01 * rnd(), 0.002 * rnd());
            let (hit, unsure, r) = kernel(&c, o, row, step, 0.0, &[f32::INFINITY; 8]);
            for l in 0..8 {
                if unsure & (1 << l) != 0 {
                    continue; // left to the exact path
                }
                total += 1;
                let d = row + step * l as f32;
                let want = intersect_local(m, &c, hb, o, d, o.x * o.x + o.y * o.y - 1.0);
                let got = (hit & (1 << l) != 0).then_some(r[0][l]);
                hits += got.is_some() as usize;
                match (want, got) {
                    (Some(w), Some(g)) if (w.t - g).abs() <= 1e-3 * (1.0 + w.t) => agree += 1,
                    (None, None) => agree += 1,
                    // the two forms may disagree right at the rim
                    (Some(w), None) if w.u * w.u + w.v * w.v > 0.999 => agree += 1,
                    (None, Some(_)) if r[1][l].powi(2) + r[2][l].powi(2) > 0.999 => agree += 1,
                    _ => {}
                }
            }
        }
        assert!(
            hits > total / 10,
            "degree {m}: {hits} hits of {total} settled lanes: the test must hit"
        );
        assert_eq!(
            agree,
            total,
            "degree {m}: {} of {total} settled lanes disagree",
            total - agree
        );
    }

    #[test]
    fn simd_quadrics_agree_with_the_scalar_path() {
        simd_agrees(2, quadric8, |_| 0.3, 3);
    }

    #[test]
    fn simd_cubics_agree_with_the_scalar_path() {
        simd_agrees(
            3,
            cubic8,
            |i| {
                if i < 3 {
                    0.1
                } else if i < 6 {
                    0.3
                } else {
                    0.15
                }
            },
            11,
        );
    }
}
