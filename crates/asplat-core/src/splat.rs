//! Algebraic splats (paper §2.2, eq. 1–2) and sets of them.
//!
//! A splat is the patch g(u, v) − n = 0 in the frame (o, u, v, n), cut by
//! the disc u² + v² ≤ R². Stored in f32 as the file stores it; all
//! geometry on it is done in f64.
use crate::frame::Frame;
use crate::poly::{self, num_coeffs, MAX_COEFFS};
use glam::{DVec3, Vec3};

/// One algebraic splat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Splat {
    /// Origin o (projection of the point onto its MLS plane).
    pub origin: Vec3,
    /// Unit normal n of the local plane.
    pub normal: Vec3,
    /// Unit tangent u (v = n × u).
    pub u: Vec3,
    /// Disc radius R (the cut-off of eq. 2).
    pub radius: f32,
    /// Local feature size h.
    pub h: f32,
    /// Coefficients of g in [`poly`] order, unscaled, zero-padded.
    pub coeffs: [f32; MAX_COEFFS],
    /// Colour (meaningful when the set has colours).
    pub color: [u8; 3],
}

impl Splat {
    /// The tangent v = n × u.
    pub fn v(&self) -> Vec3 {
        self.normal.cross(self.u)
    }

    /// The splat's frame in f64.
    pub fn frame(&self) -> Frame {
        let n = self.normal.as_dvec3();
        let u = self.u.as_dvec3();
        Frame {
            origin: self.origin.as_dvec3(),
            u,
            v: n.cross(u),
            n,
        }
    }

    /// Coefficients as f64.
    pub fn coeffs_f64(&self) -> [f64; MAX_COEFFS] {
        self.coeffs.map(f64::from)
    }

    /// Whether p lies in the disc's bounding cylinder, u² + v² ≤ R² and
    /// |w| ≤ R in its frame `frame` ([`Splat::frame`]): the coverage the
    /// error figures count ([`crate::metrics::covered_points`]).
    pub fn cylinder_holds(&self, frame: &Frame, p: DVec3) -> bool {
        self.in_cylinder(frame, p).is_some()
    }

    /// p in the disc's frame where [`Splat::cylinder_holds`] it.
    pub fn in_cylinder(&self, frame: &Frame, p: DVec3) -> Option<DVec3> {
        let r = self.radius as f64;
        let l = frame.to_local(p);
        (l.x * l.x + l.y * l.y <= r * r && l.z.abs() <= r).then_some(l)
    }

    /// World position of the patch point above (u, v).
    pub fn surface_point(&self, degree: usize, u: f64, v: f64) -> DVec3 {
        let c = self.coeffs_f64();
        self.frame()
            .to_world(DVec3::new(u, v, poly::eval(degree, &c, u, v)))
    }
}

/// A set of splats of one degree.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SplatSet {
    /// Polynomial degree (1–4) of every splat.
    pub degree: usize,
    /// The splats.
    pub splats: Vec<Splat>,
    /// Whether the colours are meaningful (the input had colours).
    pub has_color: bool,
    /// The bounding box of the input the splats were fitted to (the splat
    /// file records it, so a splat file and its source render with the
    /// same camera); None when unknown.
    pub source_bbox: Option<(Vec3, Vec3)>,
    /// Where the source's sensors stood (the cloud's `sensors`), for
    /// `render --from-sensor`; empty when unknown.
    pub sensors: Vec<Vec3>,
}

impl SplatSet {
    /// The box to frame: the source's where known, else the splats' own.
    pub fn frame_bbox(&self) -> (Vec3, Vec3) {
        self.source_bbox.unwrap_or_else(|| self.bbox())
    }

    /// Coefficients per splat, K = (m+1)(m+2)/2.
    pub fn coeff_count(&self) -> usize {
        num_coeffs(self.degree)
    }

    /// Number of splats.
    pub fn len(&self) -> usize {
        self.splats.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.splats.is_empty()
    }

    /// The mean disc radius (0 for no splats).
    pub fn mean_radius(&self) -> f64 {
        self.splats.iter().map(|s| s.radius as f64).sum::<f64>() / self.len().max(1) as f64
    }

    /// Bounding box of the splat origins.
    pub fn bbox(&self) -> (Vec3, Vec3) {
        let o: Vec<Vec3> = self.splats.iter().map(|s| s.origin).collect();
        crate::cloud::bbox(&o)
    }
}
