//! What the splat before (in Morton order) predicts of the next in layout
//! 3: the next origin lies on its patch, so the cell coordinate along the
//! axis nearest its normal follows from the other two; and the next normal
//! is its patch's normal there. Both sides compute this from the decoded
//! codes alone, in the same order, so the predictions agree to the bit.
use super::quantise::{frame_of, oct_encode};
use asplat_core::poly::{self, exponents, num_coeffs, MAX_COEFFS};
use asplat_core::Frame;
use glam::{DVec3, Vec3};

/// The unscaled coefficients c_ab = q ε_j / R^(a+b) of codes `cq` at
/// `steps` about a disc of radius `r`: what the decoder stores (as f32)
/// and the prediction reads (as f64), the same on both sides.
pub(super) fn coefficients(
    cq: &[i32; MAX_COEFFS],
    steps: &[f64; MAX_COEFFS],
    r: f32,
    degree: usize,
) -> [f64; MAX_COEFFS] {
    let inv = 1.0 / r as f64;
    let pow = [1.0, inv, inv * inv, inv * inv * inv, inv * inv * inv * inv];
    std::array::from_fn(|j| match j < num_coeffs(degree) {
        true => {
            let (a, b) = exponents(j);
            cq[j] as f64 * steps[j] * pow[a + b]
        }
        false => 0.0,
    })
}

/// The octahedral code nearest `n` in the plane of the map (cheaper than
/// [`super::quantise::oct_quantise`]'s nearest in angle: a prediction
/// needs only to be the same on both sides).
pub(super) fn oct_round(n: Vec3, bits: u32) -> (u32, u32) {
    let top = ((1u32 << bits) - 1) as f32;
    let p = (oct_encode(n) + 1.0) * 0.5 * top;
    (
        p.x.round().clamp(0.0, top) as u32,
        p.y.round().clamp(0.0, top) as u32,
    )
}

/// How far from its origin, in radii, the patch before is trusted: past
/// that its plane alone predicts (a polynomial grows fast off its disc).
const REACH: f64 = 2.0;

/// The decoded splat before.
pub(super) struct Before {
    frame: Frame,
    c: [f64; MAX_COEFFS],
    degree: usize,
    r: f64,
}

impl Before {
    /// Before the first splat: a flat patch through `lo`, facing +z.
    pub(super) fn first(lo: Vec3) -> Self {
        Before {
            frame: frame_of(lo, Vec3::Z),
            c: [0.0; MAX_COEFFS],
            degree: 1,
            r: 0.0,
        }
    }

    /// The decoded splat of `frame` (its origin and normal's), radius `r`
    /// and coefficients `c` (unscaled, from [`coefficients`]).
    pub(super) fn of(frame: Frame, r: f32, degree: usize, c: [f64; MAX_COEFFS]) -> Self {
        Before {
            frame,
            c,
            degree,
            r: r as f64,
        }
    }

    /// The axis the next cell's coordinate is predicted along: the one
    /// nearest the normal (so that the patch is a graph over the other
    /// two).
    pub(super) fn axis(&self) -> usize {
        let n = self.frame.n.abs();
        if n.x >= n.y && n.x >= n.z {
            0
        } else if n.y >= n.z {
            1
        } else {
            2
        }
    }

    /// Where the patch lies along `axis` at the point whose other two
    /// coordinates are `x`'s (model units).
    pub(super) fn along(&self, axis: usize, x: DVec3) -> f64 {
        let (f, n) = (&self.frame, self.frame.n);
        let mut d = x - f.origin;
        d[axis] = 0.0;
        // onto the tangent plane along the axis, then up to the patch
        let t = -n.dot(d) / n[axis];
        d[axis] = t;
        let (u, v) = (d.dot(f.u), d.dot(f.v));
        let g = match u * u + v * v <= (REACH * self.r).powi(2) {
            true => poly::eval(self.degree, &self.c, u, v),
            false => 0.0,
        };
        f.origin[axis] + t + g / n[axis]
    }

    /// The patch's normal at the point of it nearest `p` (its plane's
    /// past [`REACH`] radii).
    pub(super) fn normal_at(&self, p: DVec3) -> Vec3 {
        let f = &self.frame;
        let l = f.to_local(p);
        if l.x * l.x + l.y * l.y > (REACH * self.r).powi(2) {
            return f.n.as_vec3();
        }
        let (_, gu, gv) = poly::eval_grad(self.degree, &self.c, l.x, l.y);
        (f.n - f.u * gu - f.v * gv).normalize().as_vec3()
    }
}
