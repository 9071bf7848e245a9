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
}
