//! Small numeric helpers the method's hot loops share: fast e^x for the
//! Gaussian weights (MLS, LOP, the renderers' blending).

/// e^x for x ≤ 0, to about 1e-9 relative: 2^i · e^(f ln 2) with a degree-10
/// Taylor polynomial on f ∈ [0, 1). Unlike libm's `exp` it inlines and
/// vectorises in the weight loops, where it is the largest single cost.
#[inline]
pub fn exp_neg(x: f64) -> f64 {
    if !(x > -700.0) {
        return 0.0;
    }
    let t = x * std::f64::consts::LOG2_E;
    // floor without a libm call (baseline x86-64 has no roundsd)
    let ti = t as i64;
    let i = (ti - (t < ti as f64) as i64) as f64;
    let y = (t - i) * std::f64::consts::LN_2;
    let mut p = 1.0 / 3_628_800.0;
    for c in [
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ] {
        p = p * y + c;
    }
    p * f64::from_bits(((i as i64 + 1023) as u64) << 52)
}

/// e^x for x ≤ 0 in f32, to about 1e-6 relative (degree-6 polynomial for
/// 2^f); for the vectorised weight loops of LOP.
#[inline]
pub fn exp_neg_f32(x: f32) -> f32 {
    let x = x.max(-87.0);
    // nearest integer n of t by the 1.5·2²³ trick, so f ∈ [−½, ½]: only
    // float adds and bit casts, which vectorise (a saturating `as i32`
    // does not)
    let t = x * std::f32::consts::LOG2_E;
    let k = t + 12_582_912.0;
    let n = k.to_bits() as i32 - 0x4B40_0000;
    let f = t - (k - 12_582_912.0);
    // 2^f on [−½, ½]: Taylor of e^(f ln 2), degree 6
    let y = f * std::f32::consts::LN_2;
    let p = 1.0
        + y * (1.0
            + y * (0.5
                + y * (1.0 / 6.0 + y * (1.0 / 24.0 + y * (1.0 / 120.0 + y * (1.0 / 720.0))))));
    p * f32::from_bits(((n + 127) as u32) << 23)
}

/// The smallest circle holding every point of `pts` (centre, radius):
/// Welzl's algorithm in its iterative form (Welzl 1991), expected linear
/// time over the points in random order (`pts` is shuffled in place, by a
/// fixed seed, so the result is deterministic). Small enough to keep here
/// rather than pull in a geometry crate for it. None for no points.
pub fn min_enclosing_circle(pts: &mut [[f64; 2]]) -> Option<([f64; 2], f64)> {
    use rand::seq::SliceRandom;
    use rand::SeedableRng;
    let first = *pts.first()?;
    pts.shuffle(&mut rand_pcg::Pcg64::seed_from_u64(0x5eed));
    let d = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    let two = |a: [f64; 2], b: [f64; 2]| {
        let c = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
        (c, d(a, c))
    };
    // the circle through three points; the widest pair's circle where they
    // are (nearly) collinear
    let three = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        let (bx, by, cx, cy) = (b[0] - a[0], b[1] - a[1], c[0] - a[0], c[1] - a[1]);
        let det = 2.0 * (bx * cy - by * cx);
        let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
        if det.abs() <= 1e-12 * (b2 + c2) {
            return [two(a, b), two(a, c), two(b, c)]
                .into_iter()
                .max_by(|x, y| x.1.total_cmp(&y.1))
                .expect("three pairs");
        }
        let o = [(cy * b2 - by * c2) / det, (bx * c2 - cx * b2) / det];
        (
            [a[0] + o[0], a[1] + o[1]],
            (o[0] * o[0] + o[1] * o[1]).sqrt(),
        )
    };
    let inside = |c: &([f64; 2], f64), p: [f64; 2]| d(c.0, p) <= c.1 * (1.0 + 1e-9) + 1e-300;
    let mut c = (first, 0.0);
    for i in 0..pts.len() {
        if inside(&c, pts[i]) {
            continue;
        }
        c = (pts[i], 0.0);
        for j in 0..i {
            if inside(&c, pts[j]) {
                continue;
            }
            c = two(pts[i], pts[j]);
            for k in 0..j {
                if !inside(&c, pts[k]) {
                    c = three(pts[i], pts[j], pts[k]);
                }
            }
        }
    }
    Some(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_exp_matches_libm() {
        let mut x = 0.0f64;
        while x > -720.0 {
            let (a, b) = (exp_neg(x), x.exp());
            assert!((a - b).abs() <= 2e-9 * b + 1e-300, "x = {x}: {a} vs {b}");
            x -= 0.0137;
        }
        assert_eq!(exp_neg(f64::NEG_INFINITY), 0.0);
        let mut x = 0.0f32;
        while x > -80.0 {
            let (a, b) = (exp_neg_f32(x), x.exp());
            assert!((a - b).abs() <= 1e-5 * b, "x = {x}: {a} vs {b}");
            x -= 0.0137;
        }
        assert_eq!(exp_neg(f64::NAN), 0.0);
    }

    #[test]
    fn enclosing_circle_is_smallest_and_holds_all() {
        // a square's corners and inner points: the circle through the corners
        let mut p = vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [0.0, 2.0],
            [2.0, 2.0],
            [1.0, 1.2],
            [0.5, 1.5],
        ];
        let (c, r) = super::min_enclosing_circle(&mut p).unwrap();
        assert!((c[0] - 1.0).abs() < 1e-12 && (c[1] - 1.0).abs() < 1e-12);
        assert!((r - 2f64.sqrt()).abs() < 1e-12);
        // an obtuse triangle: the circle on its longest side
        let mut p = vec![[0.0, 0.0], [4.0, 0.0], [2.0, 0.5]];
        let (c, r) = super::min_enclosing_circle(&mut p).unwrap();
        assert!((c[0] - 2.0).abs() < 1e-12 && c[1].abs() < 1e-12 && (r - 2.0).abs() < 1e-12);
        // collinear and repeated points
        let mut p = vec![[1.0, 1.0], [3.0, 3.0], [2.0, 2.0], [1.0, 1.0]];
        let (_, r) = super::min_enclosing_circle(&mut p).unwrap();
        assert!((r - 2f64.sqrt()).abs() < 1e-12);
        assert!(super::min_enclosing_circle(&mut []).is_none());
        // random points: all inside, and three (or two) on the rim
        let mut p: Vec<[f64; 2]> = (0..500)
            .map(|i| {
                let t = i as f64 * 2.399;
                let r = ((i * 7919) % 997) as f64 / 997.0;
                [r * t.cos() * 3.0, r * t.sin()]
            })
            .collect();
        let (c, r) = super::min_enclosing_circle(&mut p).unwrap();
        let d: Vec<f64> = p
            .iter()
            .map(|q| ((q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2)).sqrt())
            .collect();
        assert!(d.iter().all(|x| *x <= r * (1.0 + 1e-9)));
        assert!(d.iter().filter(|x| **x >= r * (1.0 - 1e-9)).count() >= 2);
    }
}
