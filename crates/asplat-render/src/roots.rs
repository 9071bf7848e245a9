//! Real roots of polynomials of degree 1–4 (paper §3 names closed forms:
//! "degree 2: closed form; degree 3: Blinn's method; degree 4: Ferrari's";
//! here degrees 1–2 are closed forms and degrees 3–4 are bracketed at the
//! critical points, which are closed forms one degree lower).
//!
//! Coefficients are given lowest power first: `c[0] + c[1] t + … + c[m] t^m`.
//! Every root found is polished by Newton steps on the original polynomial,
//! which repairs the cancellation closed forms suffer near multiple roots.
//!
//! * linear: −c0/c1;
//! * quadratic: the stable form q = −½(b + sign(b)√Δ), t₀ = q/a, t₁ = c/q
//!   (pbrt), Δ by a fused difference of products;
//! * cubic: normalised and depressed (t = x − b/3a), then the three-real-root
//!   case by Viète's trigonometric form and the one-real-root case by
//!   Cardano with the cube roots chosen to avoid cancellation, the
//!   arrangement Blinn recommends ("How to Solve a Cubic Equation", IEEE
//!   CG&A 2006–07);
//! * degrees 3–4 in [`roots_in`]: cut at the roots of F′ (the cubic form
//!   above for a quartic's F′), one safeguarded Newton–bisection per
//!   monotone piece. Ferrari's quartic measured less robust against the
//!   oracle (`tests/solver_oracle.rs`) and was removed.

/// At most four real roots, ascending.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Roots {
    /// Roots (first `len` valid), ascending.
    pub t: [f64; 4],
    /// Number of roots.
    pub len: usize,
}

impl Roots {
    fn push(&mut self, x: f64) {
        if x.is_finite() && self.len < 4 {
            self.t[self.len] = x;
            self.len += 1;
        }
    }
    /// The roots as a slice.
    pub fn as_slice(&self) -> &[f64] {
        &self.t[..self.len]
    }
    fn sort(&mut self) {
        let s = &mut self.t[..self.len];
        s.sort_by(f64::total_cmp);
    }
}

/// Evaluates the polynomial and its derivative (Horner).
#[inline]
pub fn eval_deriv(c: &[f64]) -> impl Fn(f64) -> (f64, f64) + '_ {
    move |t| {
        let mut p = 0.0;
        let mut d = 0.0;
        for &ci in c.iter().rev() {
            d = d * t + p;
            p = p * t + ci;
        }
        (p, d)
    }
}

fn polish(c: &[f64], x: f64) -> f64 {
    let f = eval_deriv(c);
    let mut x = x;
    let (mut p, mut d) = f(x);
    for _ in 0..6 {
        if d == 0.0 || !p.is_finite() || p == 0.0 {
            break;
        }
        let nx = x - p / d;
        if !nx.is_finite() || (nx - x).abs() > 1e-3 * (1.0 + x.abs()) {
            // Newton would jump (near a double root): keep the closed form
            break;
        }
        let (np, nd) = f(nx);
        if np.abs() >= p.abs() {
            break; // no longer improving: at the rounding floor
        }
        (x, p, d) = (nx, np, nd);
    }
    x
}

#[inline]
fn diff_of_products(a: f64, b: f64, c: f64, d: f64) -> f64 {
    // a*b − c*d with one rounding error (Kahan, pbrt's DifferenceOfProducts)
    let cd = c * d;
    let err = (-c).mul_add(d, cd);
    let dop = a.mul_add(b, -cd);
    dop + err
}

fn quadratic(c: f64, b: f64, a: f64, out: &mut Roots) {
    quadratic_tol(c, b, a, 1e-12, out)
}

fn quadratic_tol(c: f64, b: f64, a: f64, tol: f64, out: &mut Roots) {
    if a == 0.0 {
        if b != 0.0 {
            out.push(-c / b);
        }
        return;
    }
    let disc = diff_of_products(b, b, 4.0 * a, c);
    if disc < 0.0 {
        // a near-tangent ray: keep the double root when the discriminant is
        // only rounding noise
        if disc > -tol * (b * b + (4.0 * a * c).abs()) {
            out.push(-b / (2.0 * a));
        }
        return;
    }
    let s = disc.sqrt();
    let q = -0.5 * (b + s.copysign(b));
    if q == 0.0 {
        out.push(0.0);
        out.push(0.0);
        return;
    }
    out.push(q / a);
    out.push(c / q);
}

fn cubic_normalised(b: f64, c: f64, d: f64, out: &mut Roots) {
    // x³ + b x² + c x + d, depressed by x = y − b/3: y³ + p y + q
    let b3 = b / 3.0;
    let p = c - b * b3;
    let q = d - c * b3 + 2.0 * b3 * b3 * b3;
    let h = q * q / 4.0 + p * p * p / 27.0;
    if p == 0.0 && q == 0.0 {
        out.push(-b3);
        out.push(-b3);
        out.push(-b3);
        return;
    }
    if h <= 0.0 {
        // three real roots (Viète)
        let m = 2.0 * (-p / 3.0).max(0.0).sqrt();
        let arg = if m == 0.0 {
            0.0
        } else {
            (3.0 * q / (p * m)).clamp(-1.0, 1.0)
        };
        let theta = arg.acos() / 3.0;
        for k in 0..3 {
            out.push(m * (theta - 2.0 * std::f64::consts::PI * k as f64 / 3.0).cos() - b3);
        }
    } else {
        // one real root (Cardano); pick the cube root that does not cancel
        let s = h.sqrt();
        let a = -(q / 2.0) - s.copysign(q);
        let u = a.cbrt();
        let y = if u != 0.0 { u - p / (3.0 * u) } else { 0.0 };
        out.push(y - b3);
        // h barely positive is a double root lost to rounding (a ray
        // tangent to the patch): y = −y₁/2 is that root
        if h <= 1e-9 * (q * q / 4.0 + (p * p * p / 27.0).abs()) {
            out.push(-y / 2.0 - b3);
        }
    }
}

/// Real roots of `c[0] + … + c[m] t^m`, m = `c.len() − 1` ≤ 4, ascending.
/// Degrees 1–2 by the closed forms; 3–4 by [`roots_in`] over the Cauchy
/// root bound, which keeps double and clustered roots that the closed
/// forms lose to rounding.
pub fn solve(c: &[f64]) -> Roots {
    let mut m = c.len() - 1;
    let scale = c.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    while m > 0 && c[m].abs() <= 1e-12 * scale {
        m -= 1;
    }
    if m <= 2 {
        return closed(c, true);
    }
    // every real root lies within the Cauchy bound
    let c = &c[..=m];
    let bound = 1.0 + c[..m].iter().map(|x| (x / c[m]).abs()).fold(0.0, f64::max);
    roots_in(c, -bound, bound)
}

/// The real roots of `c` in [lo, hi], ascending, found without closed
/// forms: the interval is cut at the critical points (roots of F′, in closed
/// form, one degree lower), F is monotone on each piece, and each piece
/// whose ends differ in sign holds exactly one root, found by safeguarded
/// Newton–bisection; a critical point where F vanishes is a double root.
/// The ray tracer uses this for degrees 3 and 4: it measured more robust
/// than Ferrari's quartic against the oracle (`tests/solver_oracle.rs`).
pub fn roots_in(c: &[f64], lo: f64, hi: f64) -> Roots {
    let mut out = Roots::default();
    first_root_in(c, lo, hi, 1e-14, |x| {
        out.push(x);
        false
    });
    out
}

/// Walks the roots of `c` in [lo, hi] in ascending order (as [`roots_in`]
/// finds them, to relative precision `tol`) and stops at the first one
/// `take` accepts, which it returns.
pub fn first_root_in(
    c: &[f64],
    lo: f64,
    hi: f64,
    tol: f64,
    mut take: impl FnMut(f64) -> bool,
) -> Option<f64> {
    let m = c.len() - 1;
    let f = eval_deriv(c);
    let mut knots = [0.0f64; 6];
    let mut nk = 0;
    knots[nk] = lo;
    nk += 1;
    if m >= 2 {
        let mut d = [0.0f64; 4];
        for i in 1..=m.min(4) {
            d[i - 1] = i as f64 * c[i];
        }
        for &x in closed(&d[..m], false).as_slice() {
            if x > lo && x < hi {
                knots[nk] = x;
                nk += 1;
            }
        }
    }
    knots[nk] = hi;
    nk += 1;
    let mag = |x: f64| -> f64 {
        c.iter()
            .enumerate()
            .map(|(i, ci)| ci.abs() * x.abs().powi(i as i32))
            .sum()
    };
    let mut fa = f(knots[0]).0;
    if fa == 0.0 && take(knots[0]) {
        return Some(knots[0]);
    }
    for k in 1..nk {
        let (a, b) = (knots[k - 1], knots[k]);
        let fb = f(b).0;
        if fa != 0.0 && fb != 0.0 && fa.signum() != fb.signum() {
            // one root in (a, b): Newton inside the bracket, else bisection
            let (mut l, mut h, mut fl) = (a, b, fa);
            let mut x = 0.5 * (a + b);
            for _ in 0..60 {
                let (fx, dx) = f(x);
                if fx == 0.0 {
                    break;
                }
                if fx.signum() == fl.signum() {
                    l = x;
                    fl = fx;
                } else {
                    h = x;
                }
                let nx = if dx != 0.0 { x - fx / dx } else { f64::NAN };
                let nx = if nx > l && nx < h { nx } else { 0.5 * (l + h) };
                if (nx - x).abs() <= tol * (1.0 + x.abs()) || (h - l) <= tol * (1.0 + x.abs()) {
                    x = nx;
                    break;
                }
                x = nx;
            }
            if take(x) {
                return Some(x);
            }
        } else if (fb == 0.0 || (k < nk - 1 && fb.abs() <= 1e-9 * mag(b))) && take(b) {
            // a root at the knot; at a critical point, a double root
            return Some(b);
        }
        fa = fb;
    }
    None
}

/// The closed forms; `verify` polishes and drops candidates that are no
/// roots (the critical points of `first_root_in` need neither).
fn closed(c: &[f64], verify: bool) -> Roots {
    let mut m = c.len() - 1;
    let scale = c.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let mut out = Roots::default();
    if scale == 0.0 || !scale.is_finite() {
        return out;
    }
    while m > 0 && c[m].abs() <= 1e-12 * scale {
        m -= 1;
    }
    let c = &c[..=m];
    match m {
        0 => {}
        1 => out.push(-c[0] / c[1]),
        2 => quadratic(c[0], c[1], c[2], &mut out),
        3 => cubic_normalised(c[2] / c[3], c[1] / c[3], c[0] / c[3], &mut out),
        // degree 4 is bracketed ([`roots_in`]), never solved in closed form
        _ => {}
    }
    if !verify {
        out.sort();
        return out;
    }
    for i in 0..out.len {
        out.t[i] = polish(c, out.t[i]);
    }
    // keep only candidates that are roots: |F(x)| small against the size of
    // F's terms there (drops the loose near-double candidates that are not)
    let mut kept = Roots::default();
    for &x in out.as_slice() {
        let mag: f64 = c
            .iter()
            .enumerate()
            .map(|(i, ci)| ci.abs() * x.abs().powi(i as i32))
            .sum();
        let (p, _) = eval_deriv(c)(x);
        if p.abs() <= 1e-6 * mag.max(f64::MIN_POSITIVE) {
            kept.push(x);
        }
    }
    kept.sort();
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_roots(rs: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for &r in rs {
            let mut n = vec![0.0; c.len() + 1];
            for (i, ci) in c.iter().enumerate() {
                n[i + 1] += ci;
                n[i] -= ci * r;
            }
            c = n;
        }
        c
    }

    #[test]
    fn known_roots_are_found() {
        let cases: &[&[f64]] = &[
            &[1.5],
            &[-2.0, 3.0],
            &[1.0, 2.0, 3.0],
            &[-1.0, 0.5, 4.0],
            &[1.0, 2.0, 3.0, 4.0],
            &[2.0, 2.001, 2.002, 2.003],
            &[-3.0, -1.0, 0.25, 10.0],
        ];
        for rs in cases {
            let c = from_roots(rs);
            let got = solve(&c);
            assert_eq!(got.len, rs.len(), "{rs:?}: {:?}", got.as_slice());
            for (g, w) in got.as_slice().iter().zip(rs.iter()) {
                // a cluster of four roots 1e-3 apart is only determined to ~1e-6
                assert!(
                    (g - w).abs() < 2e-6 * (1.0 + w.abs()),
                    "{rs:?}: {:?}",
                    got.as_slice()
                );
            }
        }
    }

    #[test]
    fn complex_pairs_give_no_spurious_roots() {
        // (t² + 1)(t − 2): one real root
        let c = [-2.0, 1.0, -2.0, 1.0];
        assert_eq!(solve(&c).as_slice().len(), 1);
        // (t² + 1)(t² + 4): none
        let c = [4.0, 0.0, 5.0, 0.0, 1.0];
        assert_eq!(solve(&c).len, 0);
    }
}
