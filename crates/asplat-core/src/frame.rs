//! The local reference frame (o, u, v, n) of a splat (paper §2.1).
use glam::DVec3;

/// An orthonormal right-handed frame: origin `o`, tangents `u`, `v`, normal
/// `n = u × v`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Origin o: the projection of the point onto its MLS plane.
    pub origin: DVec3,
    /// First tangent axis.
    pub u: DVec3,
    /// Second tangent axis, `n × u`.
    pub v: DVec3,
    /// Unit normal.
    pub n: DVec3,
}

/// A point of a patch, in the world ([`Frame::patch_at`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchPoint {
    /// The point.
    pub point: DVec3,
    /// The unit normal there.
    pub normal: DVec3,
    /// (g_u, g_v) there.
    pub grad: (f64, f64),
}

impl Frame {
    /// The frame at `origin` with normal `n` (need not be unit); `u` is
    /// chosen deterministically orthogonal to it (Frisvad / Duff et al. 2017
    /// branchless basis).
    pub fn from_normal(origin: DVec3, n: DVec3) -> Self {
        let n = n.normalize();
        let sign = 1.0f64.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let u = DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let v = n.cross(u);
        Self { origin, u, v, n }
    }

    /// Coordinates (u, v, height) of a world point in this frame.
    #[inline]
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        let d = p - self.origin;
        DVec3::new(d.dot(self.u), d.dot(self.v), d.dot(self.n))
    }

    /// World point of local coordinates (u, v, height).
    #[inline]
    pub fn to_world(&self, l: DVec3) -> DVec3 {
        self.origin + self.u * l.x + self.v * l.y + self.n * l.z
    }

    /// The patch n = g(u, v) (degree `m`, coefficients `c` in
    /// [`crate::poly`] order) above (u, v) in this frame: its world point,
    /// its unit normal (−g_u, −g_v, 1) turned to the world, and g's
    /// gradient.
    pub fn patch_at(&self, m: usize, c: &[f64], u: f64, v: f64) -> PatchPoint {
        let (g, gu, gv) = crate::poly::eval_grad(m, c, u, v);
        PatchPoint {
            point: self.to_world(DVec3::new(u, v, g)),
            normal: self.to_world_dir(DVec3::new(-gu, -gv, 1.0)).normalize(),
            grad: (gu, gv),
        }
    }

    /// A direction from frame coordinates to the world (no origin).
    pub fn to_world_dir(&self, d: DVec3) -> DVec3 {
        self.u * d.x + self.v * d.y + self.n * d.z
    }

    /// The same frame with the normal reversed (u kept, v flipped so the
    /// frame stays right-handed).
    pub fn flipped(&self) -> Self {
        Self {
            origin: self.origin,
            u: self.u,
            v: -self.v,
            n: -self.n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_is_orthonormal_and_right_handed() {
        for n in [
            DVec3::Z,
            -DVec3::Z,
            DVec3::X,
            DVec3::new(0.3, -0.4, 0.5),
            DVec3::new(1e-9, 0.0, -1.0),
        ] {
            let f = Frame::from_normal(DVec3::ZERO, n);
            assert!((f.u.length() - 1.0).abs() < 1e-12);
            assert!((f.v.length() - 1.0).abs() < 1e-12);
            assert!(f.u.dot(f.n).abs() < 1e-12);
            assert!((f.u.cross(f.v) - f.n).length() < 1e-12);
            let p = DVec3::new(0.7, -2.0, 3.0);
            assert!((f.to_world(f.to_local(p)) - p).length() < 1e-12);
        }
    }
}
