//! What the splat before (in Morton order) predicts of the next in layout
//! 3: the next origin lies on its patch, so the cell coordinate along the
//! axis nearest its normal follows from the other two; and the next normal
//! is its patch's normal there. Both sides compute this from the decoded
//! codes alone, in the same order, so the predictions agree to the bit.
use super::quantise::frame_of;
use asplat_core::poly::{self, exponents, num_coeffs, MAX_COEFFS};
use asplat_core::Frame;
use glam::{DVec3, Vec3};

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

    /// The decoded splat of `origin`, `normal`, radius `r` and coefficient
    /// codes `cq` at `steps` (as the decoder's `c_ab = q ε_j / R^(a+b)`).
    pub(super) fn of(
        origin: Vec3,
        normal: Vec3,
        r: f32,
        degree: usize,
        cq: &[i32; MAX_COEFFS],
        steps: &[f64; MAX_COEFFS],
    ) -> Self {
        let r = r as f64;
        let c = std::array::from_fn(|j| match j < num_coeffs(degree) {
            true => {
                let (a, b) = exponents(j);
                cq[j] as f64 * steps[j] / r.powi(a as i32 + b as i32)
            }
            false => 0.0,
        });
        Before {
            frame: frame_of(origin, normal),
            c,
            degree,
            r,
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
