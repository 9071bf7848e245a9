//! The ray–patch intersection against an oracle: the exact polynomial
//! F(t) = g(c + t d) − (c_z + t d_z) evaluated in f64 on a fine grid along
//! the ray's interval in the splat's bounding cylinder, with bisection on
//! every sign change. A million seeded rays and patches per degree, a third
//! of them grazing (a few degrees off the tangent plane), a sixth exactly
//! tangent (a double root at the target), the rest steep or missing.
//!
//! The polynomial solver alone is checked against polynomials built from
//! known roots, clustered ones included.
use asplat_core::poly::{exponents, num_coeffs, MAX_COEFFS};
use asplat_render::cpu::intersect_local;
use asplat_render::roots::solve;
use glam::Vec3;

use asplat_core::testing::Rng;

fn g(m: usize, c: &[f64], u: f64, v: f64) -> (f64, f64, f64) {
    let (mut s, mut gu, mut gv) = (0.0, 0.0, 0.0);
    for i in 0..num_coeffs(m) {
        let (a, b) = exponents(i);
        s += c[i] * u.powi(a as i32) * v.powi(b as i32);
        if a > 0 {
            gu += c[i] * a as f64 * u.powi(a as i32 - 1) * v.powi(b as i32);
        }
        if b > 0 {
            gv += c[i] * b as f64 * u.powi(a as i32) * v.powi(b as i32 - 1);
        }
    }
    (s, gu, gv)
}

/// First transversal root of F in the disc, by sampling and bisection.
fn oracle(m: usize, c: &[f64], hb: f64, o: [f64; 3], d: [f64; 3]) -> Option<(f64, bool)> {
    // cylinder ∩ slab interval in f64
    let a = d[0] * d[0] + d[1] * d[1];
    let b = 2.0 * (o[0] * d[0] + o[1] * d[1]);
    let cc = o[0] * o[0] + o[1] * o[1] - 1.0;
    let disc = b * b - 4.0 * a * cc;
    if a == 0.0 || disc < 0.0 {
        return None;
    }
    let (mut t0, mut t1) = (
        (-b - disc.sqrt()) / (2.0 * a),
        (-b + disc.sqrt()) / (2.0 * a),
    );
    let (ta, tb) = ((-hb - o[2]) / d[2], (hb - o[2]) / d[2]);
    t0 = t0.max(ta.min(tb)).max(0.0);
    t1 = t1.min(ta.max(tb));
    if t0 > t1 {
        return None;
    }
    let f = |t: f64| g(m, c, o[0] + t * d[0], o[1] + t * d[1]).0 - (o[2] + t * d[2]);
    const N: usize = 400;
    let mut prev = f(t0);
    for k in 1..=N {
        let tk = t0 + (t1 - t0) * k as f64 / N as f64;
        let fk = f(tk);
        if prev == 0.0 || prev.signum() != fk.signum() {
            let (mut lo, mut hi) = (t0 + (t1 - t0) * (k - 1) as f64 / N as f64, tk);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if f(mid).signum() == f(lo).signum() && f(lo) != 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let t = 0.5 * (lo + hi);
            let (u, v) = (o[0] + t * d[0], o[1] + t * d[1]);
            if u * u + v * v <= 1.0 {
                // transversal: |F'| not tiny (clearly a crossing)
                let e = 1e-7 * (1.0 + t);
                let slope = (f(t + e) - f(t - e)) / (2.0 * e);
                let clear = slope.abs() > 1e-3 && u * u + v * v < 1.0 - 1e-3;
                return Some((t, clear));
            }
        }
        prev = fk;
    }
    None
}

#[test]
fn intersection_matches_oracle_on_a_million_rays_per_degree() {
    let n: usize = std::env::var("ASPLAT_ORACLE_RAYS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let degrees: Vec<usize> = std::env::var("ASPLAT_ORACLE_DEGREES")
        .ok()
        .map_or(vec![1, 2, 3, 4], |s| {
            s.split(',').filter_map(|x| x.parse().ok()).collect()
        });
    for m in degrees {
        let mut rng = Rng::new(m as u64 * 7919);
        let (mut misses, mut extra, mut hits, mut worst) = (0usize, 0usize, 0usize, 0.0f64);
        let (mut grazing, mut tangent, mut touches) = (0usize, 0usize, 0usize);
        for case in 0..n {
            // a patch: coefficients shrinking with degree, as fitted ones do
            let mut c = [0.0f64; MAX_COEFFS];
            for i in 0..num_coeffs(m) {
                let (a, b) = exponents(i);
                c[i] = rng.sym() * [0.05, 0.3, 0.5, 0.3, 0.15][a + b];
            }
            let hb: f64 = c.iter().map(|x| x.abs()).sum();
            // a target on the patch and a direction toward it
            let (r, th) = (
                rng.next_f64().sqrt() * 0.98,
                rng.next_f64() * std::f64::consts::TAU,
            );
            let (tu, tv) = (r * th.cos(), r * th.sin());
            let (tw, gu, gv) = g(m, &c, tu, tv);
            let nrm = Vec3::new(-gu as f32, -gv as f32, 1.0)
                .normalize()
                .as_dvec3();
            let kind = case % 6;
            let dir = {
                let rnd = glam::DVec3::new(rng.sym(), rng.sym(), rng.sym()).normalize();
                let tang = (rnd - nrm * rnd.dot(nrm)).normalize();
                match kind {
                    0 | 1 => {
                        grazing += 1;
                        let ang = (0.5 + 4.5 * rng.next_f64()).to_radians();
                        (tang * ang.cos() - nrm * ang.sin()).normalize()
                    }
                    2 => {
                        tangent += 1;
                        tang
                    }
                    3 => glam::DVec3::new(rng.sym(), rng.sym(), rng.sym()).normalize(),
                    _ => (-nrm + rnd * 0.6).normalize(),
                }
            };
            let dist = 2.0 + 18.0 * rng.next_f64();
            let o = glam::DVec3::new(tu, tv, tw) - dir * dist;
            let want = oracle(m, &c, hb, o.to_array(), dir.to_array());
            let cf: [f32; MAX_COEFFS] = c.map(|x| x as f32);
            let of = o.as_vec3();
            let df = dir.as_vec3();
            let got = intersect_local(m, &cf, hb as f32, of, df, of.x * of.x + of.y * of.y - 1.0);
            match (want, got) {
                (Some((t, clear)), None) => {
                    if clear {
                        misses += 1;
                        if std::env::var("ASPLAT_ORACLE_DEBUG").is_ok() {
                            println!("MISS case {case} kind {kind}: oracle t={t}; c={:?} o={o:?} d={dir:?}", &c[..num_coeffs(m)]);
                        }
                    }
                }
                (Some((t, clear)), Some(h)) => {
                    hits += 1;
                    // both clearly inside the disc (a root at the rim is
                    // inside or out by rounding alone)
                    // ours may be an earlier touching (double) root, which a
                    // sign-change oracle cannot see: fine if F vanishes there
                    let (u, v) = (h.u as f64, h.v as f64);
                    let f_ours = g(m, &c, u, v).0 - (o.z + h.t as f64 * dir.z);
                    let earlier_touch = t - h.t as f64 > 1e-3 && f_ours.abs() < 1e-4;
                    if earlier_touch {
                        touches += 1;
                    }
                    if clear && !earlier_touch && h.u * h.u + h.v * h.v < 1.0 - 1e-3 {
                        let e = (h.t as f64 - t).abs();
                        if e > 1e-2 && std::env::var("ASPLAT_ORACLE_DEBUG").is_ok() {
                            println!("case {case} kind {kind}: ours t={} (u {} v {}) oracle t={t}; c={:?} o={o:?} d={dir:?}", h.t, h.u, h.v, &c[..num_coeffs(m)]);
                        }
                        worst = worst.max(e);
                    }
                }
                (None, Some(h)) => {
                    // a hit the sampled oracle has no crossing for: only a
                    // tangency (double root) may do that
                    let (u, v) = (h.u as f64, h.v as f64);
                    let f = g(m, &c, u, v).0 - (o.z + h.t as f64 * dir.z);
                    if f.abs() > 1e-3 {
                        extra += 1;
                    }
                }
                (None, None) => {}
            }
        }
        println!(
            "degree {m}: {n} rays ({grazing} grazing, {tangent} tangent): {hits} hits ({touches} at an earlier touching or ill-conditioned root where F vanishes too), {misses} clear misses, {extra} spurious hits, worst depth error {worst:.2e} disc radii"
        );
        assert_eq!(misses, 0, "degree {m}: clear crossings missed");
        assert_eq!(extra, 0, "degree {m}: hits off the surface");
        assert!(
            worst < 2e-3,
            "degree {m}: worst depth error {worst} disc radii"
        );
    }
}

#[test]
fn polynomial_solver_finds_known_roots_including_clusters() {
    let mut rng = Rng::new(42);
    let n = 1_000_000;
    let mut worst = 0.0f64;
    for case in 0..n {
        let m = 2 + case % 3; // degrees 2, 3, 4
        let mut rs: Vec<f64> = (0..m).map(|_| rng.sym() * 3.0).collect();
        match case % 5 {
            0 => rs[1] = rs[0],                                        // double root
            1 => (1..m).for_each(|i| rs[i] = rs[0] + 1e-3 * i as f64), // cluster
            _ => {}
        }
        let mut c = vec![1.0];
        for &r in &rs {
            let mut nc = vec![0.0; c.len() + 1];
            for (i, ci) in c.iter().enumerate() {
                nc[i + 1] += ci;
                nc[i] -= ci * r;
            }
            c = nc;
        }
        let got = solve(&c);
        // every known root must be matched by a found root
        for &r in &rs {
            let d = got
                .as_slice()
                .iter()
                .map(|g| (g - r).abs())
                .fold(f64::INFINITY, f64::min);
            // a double root or a 1e-3 cluster is only determined to ~sqrt(eps)
            // or eps^(1/m) of the coefficients; simple roots to ~1e-9
            let tol = if case % 5 < 2 { 1e-3 } else { 1e-6 };
            assert!(
                d < tol * (1.0 + r.abs()),
                "case {case}: roots {rs:?}, found {:?}",
                got.as_slice()
            );
            if case % 5 >= 2 {
                worst = worst.max(d);
            }
        }
    }
    println!("{n} polynomials: worst error on simple roots {worst:.2e}");
}
