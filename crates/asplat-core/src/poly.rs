//! Bivariate polynomials g(u, v) of degree 1–4 (paper §2.2, eq. 1).
//!
//! **Coefficient order** (also the order of `c0 … c{K−1}` in the splat file):
//! by total degree, then by falling power of u:
//! `1, u, v, u², uv, v², u³, u²v, uv², v³, u⁴, u³v, u²v², uv³, v⁴`.
//! K = (m + 1)(m + 2) / 2 = 3, 6, 10, 15 for m = 1…4.

/// Highest supported degree.
pub const MAX_DEGREE: usize = 4;
/// Coefficients of a degree-4 polynomial, the most any splat stores.
pub const MAX_COEFFS: usize = 15;

/// Number of coefficients of a bivariate polynomial of degree `m`.
#[inline]
pub const fn num_coeffs(m: usize) -> usize {
    (m + 1) * (m + 2) / 2
}

/// The degree whose coefficient count is `k`, if any (1 ↦ 0, 3 ↦ 1, …).
pub fn degree_of_count(k: usize) -> Option<usize> {
    (0..=MAX_DEGREE).find(|&m| num_coeffs(m) == k)
}

/// Exponents (a, b) of every monomial up to degree 4, in the order above.
pub const EXPONENTS: [(usize, usize); MAX_COEFFS] = {
    let mut t = [(0, 0); MAX_COEFFS];
    let mut i = 0;
    while i < MAX_COEFFS {
        t[i] = exponents_of(i);
        i += 1;
    }
    t
};

/// Exponents (a, b) of the i-th monomial u^a v^b in the order above.
#[inline]
pub const fn exponents(i: usize) -> (usize, usize) {
    if i < MAX_COEFFS {
        EXPONENTS[i]
    } else {
        exponents_of(i)
    }
}

const fn exponents_of(i: usize) -> (usize, usize) {
    let mut d = 0;
    let mut start = 0;
    while start + d < i {
        start += d + 1;
        d += 1;
    }
    let j = i - start;
    (d - j, j)
}

/// Fills `out[..num_coeffs(m)]` with the monomials of (u, v) up to degree m.
#[inline]
pub fn monomials(m: usize, u: f64, v: f64, out: &mut [f64; MAX_COEFFS]) {
    out[0] = 1.0;
    let mut prev = 0; // start of the previous degree's block
    let mut cur = 1;
    for d in 1..=m {
        // degree-d block: u * (each of degree d−1), then v * last of degree d−1
        for j in 0..d {
            out[cur + j] = out[prev + j] * u;
        }
        out[cur + d] = out[prev + d - 1] * v;
        prev = cur;
        cur += d + 1;
    }
}

/// Evaluates g(u, v) for coefficients `c` of degree `m`.
#[inline]
pub fn eval(m: usize, c: &[f64], u: f64, v: f64) -> f64 {
    let mut mono = [0.0; MAX_COEFFS];
    monomials(m, u, v, &mut mono);
    (0..num_coeffs(m)).map(|i| c[i] * mono[i]).sum()
}

/// Per monomial u^a v^b (up to degree 4): (a, index of u^(a−1) v^b) and
/// (b, index of u^a v^(b−1)), the factor 0 where the power is 0: its two
/// partial derivatives as one monomial each, so [`eval_grad`] reads them
/// instead of working out the exponents per term.
const DERIVS: [((f64, usize), (f64, usize)); MAX_COEFFS] = {
    let mut t = [((0.0, 0), (0.0, 0)); MAX_COEFFS];
    let mut i = 0;
    while i < MAX_COEFFS {
        let (a, b) = exponents_of(i);
        if a > 0 {
            t[i].0 = (a as f64, index(a - 1, b));
        }
        if b > 0 {
            t[i].1 = (b as f64, index(a, b - 1));
        }
        i += 1;
    }
    t
};

/// Evaluates g and its gradient (g, ∂g/∂u, ∂g/∂v).
#[inline]
pub fn eval_grad(m: usize, c: &[f64], u: f64, v: f64) -> (f64, f64, f64) {
    let mut mono = [0.0; MAX_COEFFS];
    // monomials up to m−1 serve the derivatives
    monomials(m, u, v, &mut mono);
    let mut g = 0.0;
    let mut gu = 0.0;
    let mut gv = 0.0;
    for (ci, (mi, &((a, du), (b, dv)))) in
        c.iter().zip(mono.iter().zip(&DERIVS)).take(num_coeffs(m))
    {
        g += ci * mi;
        if a > 0.0 {
            gu += ci * a * mono[du];
        }
        if b > 0.0 {
            gv += ci * b * mono[dv];
        }
    }
    (g, gu, gv)
}

/// Index of the monomial u^a v^b.
#[inline]
pub const fn index(a: usize, b: usize) -> usize {
    let d = a + b;
    num_coeffs(d) - (d + 1) + b
}

/// Rescales coefficients fitted in a frame scaled by `h` (u' = u/h,
/// g' = g/h) back to unscaled units: c_ab = c'_ab · h^(1 − a − b).
pub fn unscale(m: usize, c_scaled: &[f64], h: f64, out: &mut [f64]) {
    for i in 0..num_coeffs(m) {
        let (a, b) = exponents(i);
        out[i] = c_scaled[i] * h.powi(1 - (a + b) as i32);
    }
}

/// An upper bound of |g| over the disc u² + v² ≤ r² (sum of |c_ab| r^(a+b)).
pub fn abs_bound(m: usize, c: &[f64], r: f64) -> f64 {
    (0..num_coeffs(m))
        .map(|i| {
            let (a, b) = exponents(i);
            c[i].abs() * r.powi((a + b) as i32)
        })
        .sum()
}

/// The coefficients of q(u, v) = g(u + du, v + dv): the same patch over
/// its frame moved by (du, dv) in the tangent plane, each monomial
/// expanded binomially.
pub fn translate(m: usize, c: &[f64], du: f64, dv: f64, out: &mut [f64]) {
    // C(n, k) for n ≤ MAX_DEGREE, by rows of Pascal's triangle
    let binom = |n: usize, k: usize| -> f64 {
        (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
    };
    out[..num_coeffs(m)].fill(0.0);
    for (k, &ck) in c.iter().enumerate().take(num_coeffs(m)) {
        let (a, b) = exponents(k);
        for i in 0..=a {
            let fu = ck * binom(a, i) * du.powi((a - i) as i32);
            for j in 0..=b {
                out[index(i, j)] += fu * binom(b, j) * dv.powi((b - j) as i32);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_documented_one() {
        let want = [
            (0, 0),
            (1, 0),
            (0, 1),
            (2, 0),
            (1, 1),
            (0, 2),
            (3, 0),
            (2, 1),
            (1, 2),
            (0, 3),
            (4, 0),
            (3, 1),
            (2, 2),
            (1, 3),
            (0, 4),
        ];
        for (i, w) in want.iter().enumerate() {
            assert_eq!(exponents(i), *w);
            assert_eq!(index(w.0, w.1), i);
        }
        assert_eq!([1, 2, 3, 4].map(num_coeffs), [3, 6, 10, 15]);
        assert_eq!(degree_of_count(10), Some(3));
        assert_eq!(degree_of_count(7), None);
    }

    #[test]
    fn translated_patch_is_the_same_surface() {
        let c: Vec<f64> = (0..15).map(|i| (i as f64 * 1.3).cos() * 0.4).collect();
        let (du, dv) = (0.31, -0.77);
        for m in 1..=MAX_DEGREE {
            let mut q = [0.0; MAX_COEFFS];
            translate(m, &c, du, dv, &mut q);
            for (u, v) in [(0.0, 0.0), (0.5, -0.2), (-1.1, 0.9), (2.0, 1.5)] {
                let want = eval(m, &c, u + du, v + dv);
                assert!(
                    (eval(m, &q, u, v) - want).abs() < 1e-12,
                    "m {m} at ({u}, {v})"
                );
            }
        }
    }

    #[test]
    fn monomials_and_gradient_match_direct_formula() {
        let (u, v) = (0.37, -1.3);
        let mut mono = [0.0; MAX_COEFFS];
        monomials(4, u, v, &mut mono);
        for (i, m) in mono.iter().enumerate() {
            let (a, b) = exponents(i);
            assert!((m - u.powi(a as i32) * v.powi(b as i32)).abs() < 1e-14);
        }
        let c: Vec<f64> = (0..15).map(|i| (i as f64 * 0.7).sin()).collect();
        let (g, gu, gv) = eval_grad(4, &c, u, v);
        let e = 1e-6;
        assert!((g - eval(4, &c, u, v)).abs() < 1e-14);
        assert!((gu - (eval(4, &c, u + e, v) - eval(4, &c, u - e, v)) / (2.0 * e)).abs() < 1e-8);
        assert!((gv - (eval(4, &c, u, v + e) - eval(4, &c, u, v - e)) / (2.0 * e)).abs() < 1e-8);
    }
}
