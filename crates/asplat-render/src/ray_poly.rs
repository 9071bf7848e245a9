//! The formulas every intersection path shares, in one place: the scalar
//! and SIMD CPU paths call these, and the WGSL shaders mirror them by name.
//!
//! * [`stable_quadratic`]: pbrt's q = −½(b + sign(b)√Δ), roots q/a and c/q;
//! * [`quadric_along_ray`]: the quadric part of eq. (5),
//!   F(s) = g(u₀ + s du, v₀ + s dv) − (w₀ + s dw), as coefficients in s;
//! * [`patch_grad`]: ∇g at a point of the unit disc (the hit normal is
//!   n − g_u u − g_v v).
//!
//! They are generic over [`Lane`] (f32, or eight f32 lanes), so the scalar
//! and SIMD paths evaluate the very same expression in the same order and
//! agree bit for bit. The f64 solver of degrees 3–4 is [`crate::roots`].
use asplat_core::poly::{exponents, num_coeffs, MAX_COEFFS};
use std::ops::{Add, Mul, Sub};

/// A number the shared formulas run on: one f32, or eight lanes of them.
pub trait Lane: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> {
    /// `x` in every lane.
    fn splat(x: f32) -> Self;
}

impl Lane for f32 {
    #[inline]
    fn splat(x: f32) -> Self {
        x
    }
}

impl Lane for wide::f32x8 {
    #[inline]
    fn splat(x: f32) -> Self {
        wide::f32x8::splat(x)
    }
}

/// The real roots of a x² + b x + c by pbrt's stable form, unordered
/// (q/a, c/q); None when the discriminant is negative; (0, 0) when q = 0.
/// WGSL mirrors it as `stable_quadratic`.
#[inline]
pub fn stable_quadratic(a: f32, b: f32, c: f32) -> Option<(f32, f32)> {
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    Some(if q != 0.0 { (q / a, c / q) } else { (0.0, 0.0) })
}

/// Eq. (5) for the quadric part of a patch: with c = (c₀ … c₅) the
/// coefficients 1, u, v, u², uv, v² and the line (u₀ + s du, v₀ + s dv,
/// w₀ + s dw), F(s) = g(u, v) − w = a₀ + a₁ s + a₂ s². Returns [a₀, a₁, a₂].
/// WGSL mirrors it as `quadric_along_ray`.
#[inline]
pub fn quadric_along_ray<T: Lane>(c: [T; 6], u0: T, du: T, v0: T, dv: T, w0: T, dw: T) -> [T; 3] {
    let two = T::splat(2.0);
    let a0 = c[0] + c[1] * u0 + c[2] * v0 + c[3] * u0 * u0 + c[4] * u0 * v0 + c[5] * v0 * v0 - w0;
    let a1 = c[1] * du
        + c[2] * dv
        + two * c[3] * u0 * du
        + c[4] * (u0 * dv + du * v0)
        + two * c[5] * v0 * dv
        - dw;
    let a2 = c[3] * du * du + c[4] * du * dv + c[5] * dv * dv;
    [a0, a1, a2]
}

/// ∇g = (∂g/∂u, ∂g/∂v) of the degree-`m` patch `c` at (u, v), in f32 for
/// the tracers' hot loops (core's f64 `poly::eval_grad` is the reference).
#[inline]
pub fn patch_grad(m: usize, c: &[f32; MAX_COEFFS], u: f32, v: f32) -> (f32, f32) {
    if m <= 2 {
        return (
            c[1] + 2.0 * c[3] * u + c[4] * v,
            c[2] + c[4] * u + 2.0 * c[5] * v,
        );
    }
    let mut gu = 0.0;
    let mut gv = 0.0;
    let mut pu = [1.0f32; 5];
    let mut pv = [1.0f32; 5];
    for k in 1..5 {
        pu[k] = pu[k - 1] * u;
        pv[k] = pv[k - 1] * v;
    }
    for (i, &ci) in c.iter().enumerate().take(num_coeffs(m)) {
        let (a, b) = exponents(i);
        if a > 0 {
            gu += ci * a as f32 * pu[a - 1] * pv[b];
        }
        if b > 0 {
            gv += ci * b as f32 * pu[a] * pv[b - 1];
        }
    }
    (gu, gv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stable_quadratic_finds_both_roots_without_cancellation() {
        // (x − 1e-4)(x − 1e4): the naive form loses the small root
        let (a, b, c) = (1.0f32, -(1e4 + 1e-4), 1.0);
        let (r0, r1) = stable_quadratic(a, b, c).unwrap();
        let (lo, hi) = (r0.min(r1), r0.max(r1));
        assert!((lo - 1e-4).abs() <= 1e-9, "{lo}");
        assert!((hi - 1e4).abs() <= 1e-2, "{hi}");
        assert!(stable_quadratic(1.0, 0.0, 1.0).is_none());
    }

    #[test]
    fn quadric_along_ray_matches_direct_evaluation() {
        let c = [0.1f32, -0.2, 0.3, 0.5, -0.4, 0.25];
        let g = |u: f32, v: f32| {
            c[0] + c[1] * u + c[2] * v + c[3] * u * u + c[4] * u * v + c[5] * v * v
        };
        let (u0, du, v0, dv, w0, dw) = (0.2f32, 0.3, -0.1, 0.4, 0.05, -0.7);
        let [a0, a1, a2] = quadric_along_ray(c, u0, du, v0, dv, w0, dw);
        for s in [-1.0f32, -0.3, 0.0, 0.6, 1.0] {
            let want = g(u0 + s * du, v0 + s * dv) - (w0 + s * dw);
            assert!((a0 + a1 * s + a2 * s * s - want).abs() <= 1e-6, "s = {s}");
        }
    }
}
