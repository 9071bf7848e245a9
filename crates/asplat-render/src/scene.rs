//! A splat set packed for tracing, as every back end (CPU and GPU) takes
//! it: each splat's frame, its patch scaled to the unit disc and a bound of
//! the patch's height there, plus what the whole scene needs per frame
//! (mean radius and centre, for the depth offset δ of pass 1).
use crate::camera::Camera;
use crate::config::RenderConfig;
use asplat_core::poly::{exponents, num_coeffs, MAX_COEFFS};
use asplat_core::SplatSet;
use glam::Vec3;

/// the coefficients of the patch scaled to the unit disc and a bound of
/// its height there.
#[derive(Debug, Clone, Copy)]
pub struct PackedSplat {
    /// Origin o.
    pub origin: Vec3,
    /// Unit tangent u.
    pub u: Vec3,
    /// Unit tangent v = n × u.
    pub v: Vec3,
    /// Unit normal n.
    pub n: Vec3,
    /// Disc radius R.
    pub r: f32,
    /// Coefficients of g'(u, v) = g(Ru, Rv)/R (the unit-disc patch).
    pub c: [f32; MAX_COEFFS],
    /// Bound of |g'| over the unit disc.
    pub hb: f32,
    /// Colour in [0, 1].
    pub color: Vec3,
    /// The clip line [a, b, d] in the unit disc: the disc keeps
    /// a·u + b·v ≤ d ([`asplat_core::Clip`]; d = 1 keeps it whole).
    pub clip: [f32; 3],
}

impl PackedSplat {
    /// Whether its clip line cuts the disc.
    pub fn clipped(&self) -> bool {
        self.clip[2] < 1.0
    }
}

/// Every splat of a set, packed, and the scene's constants.
#[derive(Debug, Clone)]
pub struct PackedScene {
    /// The splats (see [`PackedSplat`]).
    pub splats: Vec<PackedSplat>,
    /// Polynomial degree of every splat.
    pub degree: usize,
    /// Whether splats carry their own colour.
    pub has_color: bool,
    /// What δ is derived from.
    pub bounds: SceneBounds,
}

/// The scene constants δ is derived from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneBounds {
    /// Mean disc radius.
    pub mean_radius: f32,
    /// Centre of the splat origins' bounding box.
    pub center: Vec3,
}

impl SceneBounds {
    /// The δ of pass 1 for `cam` under `cfg` (see [`SceneBounds::delta`]).
    pub fn delta(&self, cam: &Camera, cfg: &RenderConfig) -> f32 {
        cfg.delta
            .unwrap_or_else(|| auto_delta(self.mean_radius, self.center, cam.eye))
    }
}

impl PackedScene {
    /// Packs `set`.
    pub fn new(set: &SplatSet) -> Self {
        let splats = pack_splats(set);
        let mean_radius = splats.iter().map(|p| p.r).sum::<f32>() / splats.len().max(1) as f32;
        let (lo, hi) = set.bbox();
        Self {
            splats,
            degree: set.degree,
            has_color: set.has_color,
            bounds: SceneBounds {
                mean_radius,
                center: (lo + hi) * 0.5,
            },
        }
    }

    /// Number of splats.
    pub fn len(&self) -> usize {
        self.splats.len()
    }

    /// True when there are no splats.
    pub fn is_empty(&self) -> bool {
        self.splats.is_empty()
    }

    /// The δ of pass 1 for `cam` under `cfg`: the configured one, or
    /// [`auto_delta`].
    pub fn delta(&self, cam: &Camera, cfg: &RenderConfig) -> f32 {
        self.bounds.delta(cam, cfg)
    }
}

/// Packs every splat of `set` (see [`PackedSplat`]).
pub fn pack_splats(set: &SplatSet) -> Vec<PackedSplat> {
    let m = set.degree;
    set.splats
        .iter()
        .map(|s| {
            let r = s.radius;
            let mut c = [0.0f32; MAX_COEFFS];
            for i in 0..num_coeffs(m) {
                let (a, b) = exponents(i);
                // g'(u, v) = g(Ru, Rv)/R: c'_ab = c_ab R^(a+b−1)
                c[i] = (s.coeffs[i] as f64 * (r as f64).powi(a as i32 + b as i32 - 1)) as f32;
            }
            let hb = height_bound(&c);
            // the fit keeps slopes below 72°, so a patch never needs a
            // slab taller than ~its radius; cap the bound as a safety net
            let hb = hb.min(3.0);
            PackedSplat {
                origin: s.origin,
                u: s.u,
                v: s.v(),
                n: s.normal,
                r,
                c,
                hb,
                color: Vec3::new(s.color[0] as f32, s.color[1] as f32, s.color[2] as f32) / 255.0,
                clip: [s.clip.dir[0], s.clip.dir[1], s.clip.offset.min(1.0)],
            }
        })
        .collect()
}

/// The default depth offset δ of pass 1 (SPEC §5): half the mean splat
/// radius over the distance from the eye to the model's centre.
pub fn auto_delta(mean_radius: f32, center: Vec3, eye: Vec3) -> f32 {
    0.5 * mean_radius / (center - eye).length().max(f32::MIN_POSITIVE)
}

/// A bound of |g′| over the unit disc, by terms: |c₀|, the linear part's
/// gradient length, the quadratic form's largest |eigenvalue|, and Σ|c| of
/// the cubic and quartic terms (zero-padded coefficients). Tighter than
/// Σ|c|, which matters: it sets the slab of the cylinder tests and the
/// per-row screen bound.
pub fn height_bound(c: &[f32; MAX_COEFFS]) -> f32 {
    let lin = (c[1] * c[1] + c[2] * c[2]).sqrt();
    // eigenvalues of [[c3, c4/2], [c4/2, c5]]
    let (p, q) = (
        0.5 * (c[3] + c[5]),
        (0.25 * (c[3] - c[5]).powi(2) + 0.25 * c[4] * c[4]).sqrt(),
    );
    let quad = (p + q).abs().max((p - q).abs());
    let high: f32 = c[6..].iter().map(|x| x.abs()).sum();
    (c[0].abs() + lin + quad + high) * 1.0001
}
