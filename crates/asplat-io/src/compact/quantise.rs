//! What every layout of the compact file shares: the decoded splat's frame,
//! the octahedral normal, uniform quantisers, the coefficients refitted in
//! the decoded frame, and the clip line re-expressed there.
use asplat_core::linalg::cholesky_solve;
use asplat_core::poly::{self, exponents, num_coeffs, MAX_COEFFS};
use asplat_core::{Frame, Splat};
use glam::{Vec2, Vec3};

/// The frame of a decoded splat: the tangent is [`Frame::from_normal`]'s
/// (deterministic), the same on both sides of the file.
pub(super) fn frame_of(origin: Vec3, normal: Vec3) -> Frame {
    let f = Frame::from_normal(origin.as_dvec3(), normal.as_dvec3());
    // the tangent as the decoder stores it (f32), so the refit's frame is
    // the decoded splat's to the last bit of its axes
    let u = f.u.as_vec3().as_dvec3();
    Frame {
        u,
        v: f.n.cross(u),
        ..f
    }
}

/// Octahedral map of a unit vector to [−1, 1]².
pub(super) fn oct_encode(n: Vec3) -> Vec2 {
    let p = Vec2::new(n.x, n.y) / (n.x.abs() + n.y.abs() + n.z.abs());
    if n.z >= 0.0 {
        p
    } else {
        let s = Vec2::new(p.x.signum(), p.y.signum());
        (Vec2::ONE - Vec2::new(p.y.abs(), p.x.abs())) * s
    }
}

pub(super) fn oct_decode(p: Vec2) -> Vec3 {
    let z = 1.0 - p.x.abs() - p.y.abs();
    let t = (-z).max(0.0);
    let x = p.x - t * p.x.signum();
    let y = p.y - t * p.y.signum();
    Vec3::new(x, y, z).normalize()
}

/// The point of [−1, 1]² that octahedral code `q` of `bits` bits stands for.
pub(super) fn oct_unq(q: u32, bits: u32) -> f32 {
    q as f32 / ((1u32 << bits) - 1) as f32 * 2.0 - 1.0
}

/// The octahedral code of `bits` bits per axis of n nearest in angle (of
/// the four around it).
pub(super) fn oct_quantise(n: Vec3, bits: u32) -> (u32, u32) {
    let top = ((1u32 << bits) - 1) as f32;
    let p = (oct_encode(n) + 1.0) * 0.5 * top;
    let mut best = (0, 0, f32::NEG_INFINITY);
    for dx in [0.0, 1.0] {
        for dy in [0.0, 1.0] {
            let q = (
                (p.x.floor() + dx).clamp(0.0, top) as u32,
                (p.y.floor() + dy).clamp(0.0, top) as u32,
            );
            let d = oct_decode(Vec2::new(oct_unq(q.0, bits), oct_unq(q.1, bits))).dot(n);
            if d > best.2 {
                best = (q.0, q.1, d);
            }
        }
    }
    (best.0, best.1)
}

/// A uniform quantiser of `bits` bits over [lo, lo + step · (2^bits − 1)].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Range {
    pub(super) lo: f32,
    pub(super) step: f32,
}

impl Range {
    pub(super) fn over(lo: f32, hi: f32, bits: u32) -> Self {
        let levels = ((1u32 << bits) - 1) as f32;
        Range {
            lo,
            step: ((hi - lo) / levels).max(0.0),
        }
    }
    pub(super) fn q(&self, x: f32, bits: u32) -> u32 {
        let max = ((1u32 << bits) - 1) as f32;
        if self.step > 0.0 {
            ((x - self.lo) / self.step).round().clamp(0.0, max) as u32
        } else {
            0
        }
    }
    pub(super) fn at(&self, q: u32) -> f32 {
        self.lo + q as f32 * self.step
    }
}

/// The coefficients relative to the radius, d_ab = c_ab R^(a+b−1), of the
/// patch of `s` refitted about `frame` (see the module notes).
pub(super) fn refit(s: &Splat, degree: usize, frame: &Frame, r: f64) -> [f64; MAX_COEFFS] {
    let k = num_coeffs(degree);
    let mut ata = [[0.0; MAX_COEFFS]; MAX_COEFFS];
    let mut atb = [0.0; MAX_COEFFS];
    let mut mono = [0.0; MAX_COEFFS];
    let r0 = s.radius as f64;
    let mut add = |u: f64, v: f64| {
        let l = frame.to_local(s.surface_point(degree, u, v));
        poly::monomials(degree, l.x / r, l.y / r, &mut mono);
        // the lower triangle: all that the Cholesky factorisation reads
        for i in 0..k {
            for j in 0..=i {
                ata[i][j] += mono[i] * mono[j];
            }
            atb[i] += mono[i] * l.z / r;
        }
    };
    add(0.0, 0.0);
    // three rings of 6, 12 and 18 samples for cubics and quartics (10 and
    // 15 coefficients); two of 6 and 12 hold a quadric's 6 as well
    let rings: &[(f64, usize)] = if degree <= 2 {
        &[(0.5, 6), (1.0, 12)]
    } else {
        &[(1.0 / 3.0, 6), (2.0 / 3.0, 12), (1.0, 18)]
    };
    for &(ring, n) in rings {
        for j in 0..n {
            let a = std::f64::consts::TAU * (j as f64 + 0.5 * ring) / n as f64;
            add(r0 * ring * a.cos(), r0 * ring * a.sin());
        }
    }
    if cholesky_solve(&mut ata, &mut atb, k, 1e-12) {
        atb
    } else {
        // cannot happen for 19 or 37 samples on two or three rings; keep
        // the original
        let mut d = [0.0; MAX_COEFFS];
        for (i, c) in s.coeffs.iter().take(k).enumerate() {
            let (a, b) = exponents(i);
            d[i] = *c as f64 * r.powi(a as i32 + b as i32 - 1);
        }
        d
    }
}

/// The clip line of angle code `qa` and offset code `qd`.
pub(super) fn clip_of(qa: u8, qd: u8) -> asplat_core::Clip {
    let t = std::f32::consts::TAU * qa as f32 / 256.0;
    asplat_core::Clip {
        dir: [t.cos(), t.sin()],
        offset: qd as f32 / 256.0,
    }
}

/// The clip line of `s` in the decoded `frame` (origin and radius `r` as
/// decoded): its angle and offset codes, d rounded up; None for no clip
/// (or one the rounding takes to the rim).
pub(super) fn quantise_clip(s: &Splat, frame: &Frame, r: f64) -> Option<(u8, u8)> {
    if !s.clip.cuts() {
        return None;
    }
    let f = s.frame();
    let dir = f.u * s.clip.dir[0] as f64 + f.v * s.clip.dir[1] as f64;
    let (a, b) = (dir.dot(frame.u), dir.dot(frame.v));
    let theta = b.atan2(a).rem_euclid(std::f64::consts::TAU);
    let qa = (theta / std::f64::consts::TAU * 256.0).round() as u32 % 256;
    // the line through the same points, about the decoded origin
    let d = (s.clip.offset as f64 * s.radius as f64 + (f.origin - frame.origin).dot(dir)) / r;
    let qd = (d.max(0.0) * 256.0).ceil();
    (qd < 256.0).then_some((qa as u8, qd as u8))
}
