//! Algebraic splats (paper §2.2, eq. 1–2) and sets of them.
//!
//! A splat is the patch g(u, v) − n = 0 in the frame (o, u, v, n), cut by
//! the disc u² + v² ≤ R², and by a clip line where one is set ([`Clip`]).
//! Stored in f32 as the file stores it; all geometry on it is done in f64.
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
    /// The clip line ([`Clip::NONE`] for the whole disc).
    pub clip: Clip,
}

/// A clip line (issue 11's "no overhang"; the clipped splats of
/// Pointshop 3D, Zwicker et al. 2002, there for sharp features): the disc
/// keeps the (u, v) with a·u + b·v ≤ d·R, (a, b) a unit vector in the
/// tangent plane (u, v) and d relative to the radius R. A disc at an open
/// boundary or a thin tip is cut where its data ends instead of shrunk about
/// its own point, so it keeps covering the data on its other side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clip {
    /// The line's unit normal (a, b), pointing out of the kept part.
    pub dir: [f32; 2],
    /// d: the line's distance from the origin along `dir`, over R.
    pub offset: f32,
}

impl Clip {
    /// No clip: the whole disc (every point of it has a·u + b·v ≤ R).
    pub const NONE: Clip = Clip {
        dir: [1.0, 0.0],
        offset: 1.0,
    };

    /// Whether the line cuts the disc at all (d < 1).
    pub fn cuts(&self) -> bool {
        self.offset < 1.0
    }

    /// Whether (x, y), in units of the radius (the unit disc), is on the
    /// kept side.
    pub fn keeps_unit(&self, x: f64, y: f64) -> bool {
        !self.cuts() || self.dir[0] as f64 * x + self.dir[1] as f64 * y <= self.offset as f64
    }
}

/// The (ring, u, v) of `rings` rings of `spokes` points inside a disc of
/// radius `r`, ring k (1 to `rings`) at radius r·k/rings, odd rings turned
/// half a spoke: the samples of the overhang trim, the clip lines and the
/// two-sided error's surface side.
pub fn ring_points(r: f64, rings: usize, spokes: usize) -> impl Iterator<Item = (usize, f64, f64)> {
    (1..=rings).flat_map(move |k| {
        let rr = r * k as f64 / rings as f64;
        (0..spokes).map(move |a| {
            let t = std::f64::consts::TAU * (a as f64 + 0.5 * (k % 2) as f64) / spokes as f64;
            (k, rr * t.cos(), rr * t.sin())
        })
    })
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

    /// Whether (u, v) in the splat's frame lies in its disc and on the kept
    /// side of its clip line.
    pub fn keeps(&self, u: f64, v: f64) -> bool {
        let r = self.radius as f64;
        u * u + v * v <= r * r && self.clip.keeps_unit(u / r, v / r)
    }

    /// Whether p lies in the disc's bounding cylinder, u² + v² ≤ R² (on the
    /// kept side of the clip line) and |w| ≤ R in its frame `frame`
    /// ([`Splat::frame`]): the coverage the error figures count
    /// ([`crate::metrics::covered_points`]).
    pub fn cylinder_holds(&self, frame: &Frame, p: DVec3) -> bool {
        self.in_cylinder(frame, p).is_some()
    }

    /// p in the disc's frame where [`Splat::cylinder_holds`] it.
    pub fn in_cylinder(&self, frame: &Frame, p: DVec3) -> Option<DVec3> {
        let r = self.radius as f64;
        let l = frame.to_local(p);
        (l.z.abs() <= r && self.keeps(l.x, l.y)).then_some(l)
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

    /// How many splats have a clip line that cuts their disc.
    pub fn clipped(&self) -> usize {
        self.splats.iter().filter(|s| s.clip.cuts()).count()
    }

    /// Bounding box of the splat origins.
    pub fn bbox(&self) -> (Vec3, Vec3) {
        let o: Vec<Vec3> = self.splats.iter().map(|s| s.origin).collect();
        crate::cloud::bbox(&o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clip_line_keeps_one_side_of_the_disc() {
        let mut s = Splat {
            origin: Vec3::new(1.0, 0.0, 0.0),
            normal: Vec3::Z,
            u: Vec3::X,
            radius: 2.0,
            h: 1.0,
            coeffs: [0.0; MAX_COEFFS],
            color: [0; 3],
            clip: Clip::NONE,
        };
        assert!(s.keeps(1.9, 0.0) && s.keeps(-1.9, 0.0) && !s.keeps(1.5, 1.5));
        // keep v ≤ 0.5·R = 1 (the line's normal along +v)
        s.clip = Clip {
            dir: [0.0, 1.0],
            offset: 0.5,
        };
        assert!(s.clip.cuts());
        assert!(s.keeps(0.0, 0.9) && s.keeps(1.0, -1.5) && !s.keeps(0.0, 1.1));
        let f = s.frame();
        // the same in the cylinder test, in world space (v = n × u = +y)
        assert!(s.cylinder_holds(&f, DVec3::new(1.0, 0.9, 0.5)));
        assert!(!s.cylinder_holds(&f, DVec3::new(1.0, 1.1, 0.5)));
        assert!(!Clip::NONE.cuts() && Clip::NONE.keeps_unit(1.0, 0.0));
    }
}
