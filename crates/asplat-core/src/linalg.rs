//! Small dense solvers in f64: the normal equations of the polynomial fit
//! (at most 15 × 15) and the 3 × 3 covariance of the plane fit.
//!
//! Written here rather than taken from nalgebra: the matrices are tiny and
//! of fixed maximum size, so a stack-allocated Cholesky with an explicit
//! pivot test (which drives the degree fallback of [`crate::mls`]) is both
//! simpler and faster than a generic dense solver.

use crate::poly::MAX_COEFFS;

/// Solves `A x = b` for symmetric positive definite `A` (n × n, row-major in
/// a 15 × 15 array) by Cholesky, in place. Returns `false` if a pivot falls
/// below `rel_tol` times the largest diagonal entry (the system is singular
/// or too badly conditioned to trust).
pub fn cholesky_solve(
    a: &mut [[f64; MAX_COEFFS]; MAX_COEFFS],
    b: &mut [f64; MAX_COEFFS],
    n: usize,
    rel_tol: f64,
) -> bool {
    let max_diag = (0..n).map(|i| a[i][i]).fold(0.0f64, f64::max);
    if max_diag <= 0.0 || !max_diag.is_finite() {
        return false;
    }
    let tol = rel_tol * max_diag;
    for j in 0..n {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if d <= tol {
            return false;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..n {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    // forward: L y = b
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s / a[i][i];
    }
    // backward: Lᵀ x = y
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k][i] * b[k];
        }
        b[i] = s / a[i][i];
    }
    true
}

/// Eigen-decomposition of a symmetric 3 × 3 matrix by cyclic Jacobi
/// rotations: eigenvalues ascending, with their unit eigenvectors.
pub fn sym3_eigen(m: [[f64; 3]; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut a = m;
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..32 {
        let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        let diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
        if off <= 1e-30 * diag || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // A ← Jᵀ A J
            for k in 0..3 {
                let akp = a[k][p];
                let akq = a[k][q];
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let apk = a[p][k];
                let aqk = a[q][k];
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in v.iter_mut() {
                let vp = row[p];
                let vq = row[q];
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j]));
    let vals = idx.map(|i| a[i][i]);
    let vecs = idx.map(|i| [v[0][i], v[1][i], v[2][i]]);
    (vals, vecs)
}

/// The eigenvector of the smallest eigenvalue of a symmetric 3 × 3 matrix
/// (the normal of a covariance), with the eigenvalues ascending.
///
/// Closed form: the eigenvalues by the trigonometric solution of the
/// characteristic cubic (Smith 1961), the eigenvector as the longest cross
/// product of two rows of A − λI. Falls back to [`sym3_eigen`] when that
/// cross product is too short to trust (λ nearly repeated).
pub fn sym3_smallest(m: [[f64; 3]; 3]) -> ([f64; 3], [f64; 3]) {
    let p1 = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
    let q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    let p2 = (m[0][0] - q).powi(2) + (m[1][1] - q).powi(2) + (m[2][2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if !(p > 1e-300) || !p.is_finite() {
        let (v, e) = sym3_eigen(m);
        return (v, e[0]);
    }
    let mut b = m;
    for (i, row) in b.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (*x - if i == j { q } else { 0.0 }) / p;
        }
    }
    let det_b = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
        - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
        + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
    let r = (det_b / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let l_max = q + 2.0 * p * phi.cos();
    let l_min = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let l_mid = 3.0 * q - l_max - l_min;
    let a = [
        [m[0][0] - l_min, m[0][1], m[0][2]],
        [m[1][0], m[1][1] - l_min, m[1][2]],
        [m[2][0], m[2][1], m[2][2] - l_min],
    ];
    let cross = |u: [f64; 3], v: [f64; 3]| {
        [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ]
    };
    let cands = [cross(a[0], a[1]), cross(a[0], a[2]), cross(a[1], a[2])];
    let norms = cands.map(|c| c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    let (bi, bn) = norms.iter().enumerate().fold(
        (0, 0.0),
        |acc, (i, &n)| if n > acc.1 { (i, n) } else { acc },
    );
    let scale = (l_max - l_min).abs().max(1e-300);
    if bn <= 1e-12 * scale * scale * scale * scale {
        let (v, e) = sym3_eigen(m);
        return (v, e[0]);
    }
    let inv = 1.0 / bn.sqrt();
    let c = cands[bi];
    ([l_min, l_mid, l_max], [c[0] * inv, c[1] * inv, c[2] * inv])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_recovers_known_solution() {
        let n = 6;
        let mut a = [[0.0; MAX_COEFFS]; MAX_COEFFS];
        let x: Vec<f64> = (0..n).map(|i| i as f64 - 2.5).collect();
        // A = Mᵀ M + I, SPD
        for i in 0..n {
            for j in 0..n {
                let mut s = if i == j { 1.0 } else { 0.0 };
                for k in 0..n {
                    s += ((i * 7 + k * 3) % 5) as f64 * ((j * 7 + k * 3) % 5) as f64;
                }
                a[i][j] = s;
            }
        }
        let mut b = [0.0; MAX_COEFFS];
        for i in 0..n {
            b[i] = (0..n).map(|j| a[i][j] * x[j]).sum();
        }
        assert!(cholesky_solve(&mut a, &mut b, n, 1e-14));
        for i in 0..n {
            assert!((b[i] - x[i]).abs() < 1e-9, "{} vs {}", b[i], x[i]);
        }
    }

    #[test]
    fn cholesky_rejects_singular() {
        let mut a = [[0.0; MAX_COEFFS]; MAX_COEFFS];
        a[0][0] = 1.0;
        a[0][1] = 1.0;
        a[1][0] = 1.0;
        a[1][1] = 1.0;
        let mut b = [0.0; MAX_COEFFS];
        assert!(!cholesky_solve(&mut a, &mut b, 2, 1e-12));
    }

    #[test]
    fn closed_form_smallest_matches_jacobi() {
        let mut rng = crate::testing::Rng::new(7);
        let mut rnd = || rng.next_f64() - 0.5;
        for _ in 0..2000 {
            // covariance of a flattened random cloud, like a neighbourhood
            let mut m = [[0.0; 3]; 3];
            let flat = rnd().abs() * 0.1;
            for _ in 0..20 {
                let p = [rnd(), rnd(), rnd() * flat];
                for r in 0..3 {
                    for c in 0..3 {
                        m[r][c] += p[r] * p[c];
                    }
                }
            }
            let (v1, e1) = sym3_eigen(m);
            let (v2, e2) = sym3_smallest(m);
            assert!((v1[0] - v2[0]).abs() < 1e-9 * v1[2]);
            let dot: f64 = (0..3).map(|i| e1[0][i] * e2[i]).sum();
            assert!(dot.abs() > 1.0 - 1e-8, "{dot}");
        }
    }

    #[test]
    fn jacobi_eigen_matches_definition() {
        let m = [[4.0, 1.0, -2.0], [1.0, 3.0, 0.5], [-2.0, 0.5, 1.0]];
        let (vals, vecs) = sym3_eigen(m);
        assert!(vals[0] <= vals[1] && vals[1] <= vals[2]);
        for (l, e) in vals.iter().zip(vecs.iter()) {
            for r in 0..3 {
                let mv: f64 = (0..3).map(|c| m[r][c] * e[c]).sum();
                assert!((mv - l * e[r]).abs() < 1e-10);
            }
        }
    }
}
