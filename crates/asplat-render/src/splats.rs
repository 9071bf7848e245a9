//! The CPU ray tracer of algebraic splats (paper §3, SPEC §5).
//!
//! **One splat.** The ray is moved into the splat's frame and scaled by
//! 1/R, so the disc is the unit disc and the patch w = g'(u, v) with
//! g'(u, v) = g(Ru, Rv)/R. The ray's interval inside the splat's bounding
//! cylinder (u² + v² ≤ 1, |w| ≤ H, H a bound of |g'| on the disc) is found
//! first; most rays that enter a splat's screen box miss it there, cheaply.
//! The ray parameter is then re-centred on that interval and scaled to
//! [−1, 1], so the polynomial F(s) = g'(c + s d) − (c_z + s d_z) (eq. 5) has
//! coefficients of order one whatever the distance to the camera, and is
//! solved in closed form ([`crate::roots`]). The hit is the nearest root in
//! the interval whose (u, v) lies in the disc; nearer roots outside the disc
//! are skipped (paper fig. 4). The normal is ∇(g − n), moved to world space.
//!
//! **Many splats, two passes.** Each splat is traced only inside its screen
//! bounding box (the projection of its bounding cylinder's box, so the
//! patch's height is inside it). Pass 1 keeps, per pixel, the nearest hit
//! depth pushed back by a fraction δ. Pass 2 accumulates (αC, α) over the
//! hits no farther than that, α = exp(−ρ²/σ²) with ρ the hit's distance
//! from the splat centre in the unit disc; the final colour is ΣαC / Σα.
//! Shading is deferred: pass 2 accumulates α-weighted normals and base
//! colours and the final pass lights the blended normal once per pixel
//! (the lighting is the same for one hit and smoother across overlaps, and
//! it is done once per pixel instead of once per hit).
//! Both passes share one intersection per (pixel, splat): pass 1 records
//! the hits of a tile, pass 2 reads them back.
//!
//! **Fast.** Splats are binned into 16-pixel bands of rows, bands run in
//! parallel (rayon) and each writes its own rows, so the result is the same
//! bit for bit whatever the number of threads. Ray directions are affine in
//! the pixel coordinates, so each splat's local ray is set up once per frame
//! and stepped per pixel. Buffers are kept between frames.
use crate::camera::{shade, Camera};
use crate::roots;
use asplat_core::poly::{exponents, num_coeffs, MAX_COEFFS};
use asplat_core::SplatSet;
use glam::Vec3;
use rayon::prelude::*;

/// Band height (rows) of the parallel work split.
pub const BAND: usize = 16;

/// Rendering options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderConfig {
    /// Depth offset δ of pass 1 as a fraction of depth; None = derived from
    /// the data: half the mean splat radius over the distance to the model.
    pub delta: Option<f32>,
    /// σ of the blending Gaussian, in disc radii.
    pub blend_width: f32,
    /// Blend overlapping splats (pass 2); off = nearest hit only.
    pub blend: bool,
    /// Colour of splats without their own.
    pub base_color: Vec3,
    /// Skip splats that face away from the eye by more than 30° past the
    /// silhouette (their normals are oriented, so on a closed or scanned
    /// surface they are hidden, and skipping them also keeps the far side
    /// of a thin sheet out of the blend).
    pub cull_back: bool,
}

impl Default for RenderConfig {
    fn default() -> Self {
        Self {
            delta: None,
            blend_width: 0.6,
            blend: true,
            base_color: Vec3::new(0.75, 0.78, 0.85),
            cull_back: true,
        }
    }
}

/// A rendered frame: RGB, view depth (∞ = background), world normals.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Image {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// RGB8, row-major; background is (0, 0, 0), surface never is.
    pub rgb: Vec<u8>,
    /// Nearest hit depth per pixel (∞ where background).
    pub depth: Vec<f32>,
    /// Unit normal of the nearest hit (zero where background).
    pub normal: Vec<Vec3>,
}

impl Image {
    /// A background image.
    pub fn new(width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        Self {
            width,
            height,
            rgb: vec![0; 3 * n],
            depth: vec![f32::INFINITY; n],
            normal: vec![Vec3::ZERO; n],
        }
    }
    /// Pixels showing surface.
    pub fn covered(&self) -> usize {
        self.depth.iter().filter(|d| d.is_finite()).count()
    }
}

/// Counters of one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FrameStats {
    /// Ray–splat tests made.
    pub tests: u64,
    /// Of which hits.
    pub hits: u64,
    /// Pixels showing surface.
    pub covered_pixels: u64,
}

/// A splat prepared for tracing, as every back end packs it: its frame,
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
            }
        })
        .collect()
}

/// The default depth offset δ of pass 1 (SPEC §5): half the mean splat
/// radius over the distance from the eye to the model's centre.
pub fn auto_delta(mean_radius: f32, center: Vec3, eye: Vec3) -> f32 {
    0.5 * mean_radius / (center - eye).length().max(f32::MIN_POSITIVE)
}

/// Per-frame set-up of one splat for the current camera.
#[derive(Debug, Clone, Copy, Default)]
struct Prep {
    /// ray origin in the scaled local frame
    o: Vec3,
    /// local ray direction of pixel (0, 0), and its steps per pixel
    d00: Vec3,
    dx: Vec3,
    dy: Vec3,
    /// o.x² + o.y² − 1
    cyl_c: f32,
    /// view depth of the splat's origin (bins are traced front to back)
    depth: f32,
    /// squared radius of the disc, around the origin in the splat plane,
    /// that every hitting ray crosses (1 + H · the steepest ray slope over
    /// the box); 0 = no per-row bound (the box is seen edge-on)
    rho2: f32,
    /// screen box, inclusive
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
}

/// One hit recorded in pass 1.
#[derive(Debug, Clone, Copy)]
struct Hit {
    pix: u32,
    splat: u32,
    t: f32,
    rho2: f32,
    gu: f32,
    gv: f32,
}

/// The result of intersecting one ray with one splat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalHit {
    /// View depth (ray parameter).
    pub t: f32,
    /// Hit position in the unit disc.
    pub u: f32,
    /// Hit position in the unit disc.
    pub v: f32,
    /// ∂g/∂u at the hit.
    pub gu: f32,
    /// ∂g/∂v at the hit.
    pub gv: f32,
}

/// Intersects the ray o + t d (scaled local frame) with the patch
/// w = g'(u, v), u² + v² ≤ 1, |w| ≤ hb, for t ≥ 0. `c` are g's
/// coefficients of degree `m` in [`asplat_core::poly`] order.
#[inline]
pub fn intersect_local(
    m: usize,
    c: &[f32; MAX_COEFFS],
    hb: f32,
    o: Vec3,
    d: Vec3,
    cyl_c: f32,
) -> Option<LocalHit> {
    intersect_local_before(m, c, hb, o, d, cyl_c, f32::INFINITY)
}

/// [`intersect_local`] for hits no farther than `t_max`: a splat whose
/// cylinder the ray enters beyond `t_max` is dismissed before any root is
/// solved (pass 1 passes the current pushed-back depth).
#[inline]
pub fn intersect_local_before(
    m: usize,
    c: &[f32; MAX_COEFFS],
    hb: f32,
    o: Vec3,
    d: Vec3,
    cyl_c: f32,
    t_max: f32,
) -> Option<LocalHit> {
    // interval inside the cylinder u² + v² ≤ 1
    let a = d.x * d.x + d.y * d.y;
    let b = 2.0 * (o.x * d.x + o.y * d.y);
    let (mut t0, mut t1);
    if a <= 1e-12 * d.length_squared() {
        if cyl_c > 0.0 {
            return None;
        }
        t0 = f32::NEG_INFINITY;
        t1 = f32::INFINITY;
    } else {
        let disc = b * b - 4.0 * a * cyl_c;
        if disc < 0.0 {
            return None;
        }
        let sq = disc.sqrt();
        let q = -0.5 * (b + sq.copysign(b));
        let (r0, r1) = if q != 0.0 {
            (q / a, cyl_c / q)
        } else {
            (0.0, 0.0)
        };
        t0 = r0.min(r1);
        t1 = r0.max(r1);
    }
    // and inside the slab |w| ≤ hb
    let slab = hb * 1.0001 + 1e-6;
    if d.z.abs() > 1e-20 {
        let inv = 1.0 / d.z;
        let ta = (-slab - o.z) * inv;
        let tb = (slab - o.z) * inv;
        t0 = t0.max(ta.min(tb));
        t1 = t1.min(ta.max(tb));
    } else if o.z.abs() > slab {
        return None;
    }
    t0 = t0.max(0.0);
    if !(t0 <= t1) || t0 > t_max {
        return None;
    }
    // re-centre: t = tm + half · s, s ∈ [−1, 1]
    let tm = 0.5 * (t0 + t1);
    let half = 0.5 * (t1 - t0);
    let p0 = o + d * tm;
    let dd = d * half;
    // F(s) = g'(p0.x + s dd.x, p0.y + s dd.y) − (p0.z + s dd.z), as coefficients in s
    let accept = |s: f32| -> Option<LocalHit> {
        if !(-1.0 - 1e-5..=1.0 + 1e-5).contains(&s) {
            return None;
        }
        let s = s.clamp(-1.0, 1.0);
        let u = p0.x + s * dd.x;
        let v = p0.y + s * dd.y;
        if u * u + v * v > 1.0 + 1e-5 {
            return None; // a root outside the disc: skip to the next (fig. 4)
        }
        let t = tm + half * s;
        if t < 0.0 {
            return None;
        }
        let (gu, gv) = grad(m, c, u, v);
        Some(LocalHit { t, u, v, gu, gv })
    };
    if m <= 2 {
        // degrees 1 and 2 in f32, coefficients written out
        let (ux, uy, vx, vy) = (p0.x, dd.x, p0.y, dd.y);
        let a0 =
            c[0] + c[1] * ux + c[2] * vx + c[3] * ux * ux + c[4] * ux * vx + c[5] * vx * vx - p0.z;
        let a1 = c[1] * uy
            + c[2] * vy
            + 2.0 * c[3] * ux * uy
            + c[4] * (ux * vy + uy * vx)
            + 2.0 * c[5] * vx * vy
            - dd.z;
        let a2 = c[3] * uy * uy + c[4] * uy * vy + c[5] * vy * vy;
        if a2.abs() <= 1e-6 * (a1.abs() + a0.abs()) {
            if a1 == 0.0 {
                return None;
            }
            return accept(-a0 / a1);
        }
        let disc = a1 * a1 - 4.0 * a2 * a0;
        if disc < 0.0 {
            return None;
        }
        let q = -0.5 * (a1 + disc.sqrt().copysign(a1));
        let (r0, r1) = if q != 0.0 {
            (q / a2, a0 / q)
        } else {
            (0.0, 0.0)
        };
        let (lo, hi) = if r0 <= r1 { (r0, r1) } else { (r1, r0) };
        return accept(lo).or_else(|| accept(hi));
    }
    let mut f = [0.0f64; 5];
    let mut up = [[0.0f64; 5]; 5];
    let mut vp = [[0.0f64; 5]; 5];
    up[0][0] = 1.0;
    vp[0][0] = 1.0;
    let (ux, uy, vx, vy) = (p0.x as f64, dd.x as f64, p0.y as f64, dd.y as f64);
    for k in 1..=m {
        for j in 0..=k {
            let lo = if j < k { up[k - 1][j] * ux } else { 0.0 };
            let hi = if j > 0 { up[k - 1][j - 1] * uy } else { 0.0 };
            up[k][j] = lo + hi;
            let lo = if j < k { vp[k - 1][j] * vx } else { 0.0 };
            let hi = if j > 0 { vp[k - 1][j - 1] * vy } else { 0.0 };
            vp[k][j] = lo + hi;
        }
    }
    for (i, &ci) in c.iter().enumerate().take(num_coeffs(m)) {
        if ci == 0.0 {
            continue;
        }
        let (ea, eb) = exponents(i);
        for ja in 0..=ea {
            let ua = up[ea][ja] * ci as f64;
            for jb in 0..=eb {
                f[ja + jb] += ua * vp[eb][jb];
            }
        }
    }
    f[0] -= p0.z as f64;
    f[1] -= dd.z as f64;
    let mut found = None;
    roots::first_root_in(&f[..=m], -1.0 - 1e-5, 1.0 + 1e-5, 1e-9, |s| {
        found = accept(s as f32);
        found.is_some()
    });
    found
}

/// pbrt's stable quadratic on eight lanes: for a x² + b x + c, the
/// discriminant Δ, q = −½(b + sign(b)√Δ) and the roots (q/a, c/q). Lanes
/// with Δ < 0, a = 0 or q = 0 give NaN or ±∞ roots: callers mask them.
#[inline]
fn quadratic8(
    a: wide::f32x8,
    b: wide::f32x8,
    c: wide::f32x8,
) -> (wide::f32x8, wide::f32x8, wide::f32x8, wide::f32x8) {
    use wide::{f32x8, CmpLt};
    let disc = b * b - f32x8::splat(4.0) * a * c;
    let sq = disc.max(f32x8::ZERO).sqrt();
    let q = f32x8::splat(-0.5) * (b + b.cmp_lt(f32x8::ZERO).blend(-sq, sq));
    (disc, q, q / a, c / q)
}

/// The local ray directions `row + (x + l) · step` of eight pixels, by axis.
#[inline]
fn lane_dirs(row: Vec3, step: Vec3, x: f32) -> (wide::f32x8, wide::f32x8, wide::f32x8) {
    use wide::f32x8;
    let xs = f32x8::new([
        x,
        x + 1.0,
        x + 2.0,
        x + 3.0,
        x + 4.0,
        x + 5.0,
        x + 6.0,
        x + 7.0,
    ]);
    (
        f32x8::splat(row.x) + xs * f32x8::splat(step.x),
        f32x8::splat(row.y) + xs * f32x8::splat(step.y),
        f32x8::splat(row.z) + xs * f32x8::splat(step.z),
    )
}

/// Eight local rays and where they cross the splat plane w = 0.
struct PlaneCrossing {
    dx: wide::f32x8,
    dy: wide::f32x8,
    dz: wide::f32x8,
    /// lanes not too close to parallel to the plane for the re-centred form
    steep: wide::f32x8,
    /// ray parameter of the crossing
    tc: wide::f32x8,
    /// crossing point (u, v)
    ux: wide::f32x8,
    vx: wide::f32x8,
}

/// The rays `row + (x + l) · step` from `o`, re-centred on their plane
/// crossing t_c = −o_z/d_z (shared by [`quadric8`] and [`cubic8`]).
#[inline]
fn plane_crossing8(o: Vec3, row: Vec3, step: Vec3, x: f32) -> PlaneCrossing {
    use wide::{f32x8, CmpGt};
    let (dx, dy, dz) = lane_dirs(row, step, x);
    let steep = dz
        .abs()
        .cmp_gt(f32x8::splat(1e-3) * (dx.abs() + dy.abs() + dz.abs()));
    let tc = f32x8::splat(-o.z) / steep.blend(dz, f32x8::splat(1.0));
    PlaneCrossing {
        dx,
        dy,
        dz,
        steep,
        tc,
        ux: f32x8::splat(o.x) + dx * tc,
        vx: f32x8::splat(o.y) + dy * tc,
    }
}

/// Eight rays against one splat of degree ≤ 2 at once (SIMD): the local
/// rays `row + (x + l) · step` for l = 0..8 from `o`. Returns, per lane, the
/// hit (t, u, v) in `out` and two masks: lanes that hit (nearest root with
/// t ≥ 0, inside the disc, not beyond `t_max`) and lanes too close to
/// parallel to the splat plane for this form, which the caller traces with
/// [`intersect_local_before`].
///
/// The ray parameter is re-centred on the plane crossing t_c = −o_z/d_z, so
/// F(s) = g′(p₀ + s d) − s d_z with p₀ on the plane; every root inside the
/// disc lies inside the slab, so no cylinder interval is needed.
#[inline]
pub fn quadric8(
    c: &[f32; MAX_COEFFS],
    o: Vec3,
    row: Vec3,
    step: Vec3,
    x: f32,
    t_max: &[f32; 8],
) -> (u32, u32, [[f32; 8]; 3]) {
    use wide::{f32x8, CmpGe, CmpLe};
    let PlaneCrossing {
        dx,
        dy,
        dz,
        steep,
        tc,
        ux,
        vx,
    } = plane_crossing8(o, row, step, x);
    let sp = |v: f32| f32x8::splat(v);
    let (c0, c1, c2, c3, c4, c5) = (sp(c[0]), sp(c[1]), sp(c[2]), sp(c[3]), sp(c[4]), sp(c[5]));
    let a0 = c0 + c1 * ux + c2 * vx + c3 * ux * ux + c4 * ux * vx + c5 * vx * vx;
    let a1 = c1 * dx
        + c2 * dy
        + sp(2.0) * c3 * ux * dx
        + c4 * (ux * dy + dx * vx)
        + sp(2.0) * c5 * vx * dy
        - dz;
    let a2 = c3 * dx * dx + c4 * dx * dy + c5 * dy * dy;
    let linear = a2.abs().cmp_le(sp(1e-6) * (a1.abs() + a0.abs()));
    let (disc, _, q0, q1) = quadratic8(a2, a1, a0);
    let lin_root = -a0 / a1;
    let r0 = linear.blend(lin_root, q0);
    let r1 = linear.blend(lin_root, q1);
    let lo = r0.min(r1);
    let hi = r0.max(r1);
    let tmax = f32x8::new(*t_max);
    let ok = |s: f32x8| {
        let t = tc + s;
        let u = ux + s * dx;
        let v = vx + s * dy;
        let inside =
            (u * u + v * v).cmp_le(sp(1.0 + 1e-5)) & t.cmp_ge(f32x8::ZERO) & t.cmp_le(tmax);
        (inside, t, u, v)
    };
    let (ok_lo, t_lo, u_lo, v_lo) = ok(lo);
    let (ok_hi, t_hi, u_hi, v_hi) = ok(hi);
    let real = linear | disc.cmp_ge(f32x8::ZERO);
    let hit = real & steep & (ok_lo | ok_hi);
    let t = ok_lo.blend(t_lo, t_hi);
    let u = ok_lo.blend(u_lo, u_hi);
    let v = ok_lo.blend(v_lo, v_hi);
    // a NaN from a degenerate lane fails every comparison above: no hit
    (
        hit.move_mask() as u32,
        (!steep).move_mask() as u32,
        [t.to_array(), u.to_array(), v.to_array()],
    )
}

/// Eight rays against one cubic splat at once (SIMD). Fitted cubics are
/// quadrics plus a small cubic term, so the quadric part's root (as in
/// [`quadric8`]) is polished by three Newton steps on the full cubic
/// F(s) = g′(p₀ + s d) − s d_z. A lane is reported only if the polished
/// point is a root (|F| ≤ 1e-5 against F's terms), lies in the disc, in
/// 0 ≤ t ≤ t_max, and F keeps one sign from the ray's entry into the disc
/// up to just before it (no earlier crossing). A lane is a sure miss if the
/// ray misses the disc or F keeps one sign over its whole stretch in it
/// (checked at the ends and the critical points between). The lanes that
/// are neither are returned as unsure, for the exact scalar path.
#[inline]
pub fn cubic8(
    c: &[f32; MAX_COEFFS],
    o: Vec3,
    row: Vec3,
    step: Vec3,
    x: f32,
    t_max: &[f32; 8],
) -> (u32, u32, [[f32; 8]; 3]) {
    use wide::{f32x8, CmpGe, CmpGt, CmpLe, CmpLt};
    let PlaneCrossing {
        dx,
        dy,
        dz,
        steep,
        tc,
        ux,
        vx,
    } = plane_crossing8(o, row, step, x);
    let sp = |v: f32| f32x8::splat(v);
    let zero = f32x8::ZERO;
    let k: [f32x8; 10] = std::array::from_fn(|i| sp(c[i]));
    let (ux2, vx2, dx2, dy2) = (ux * ux, vx * vx, dx * dx, dy * dy);
    // quadric part
    let q0 = k[0] + k[1] * ux + k[2] * vx + k[3] * ux2 + k[4] * ux * vx + k[5] * vx2;
    let q1 = k[1] * dx
        + k[2] * dy
        + sp(2.0) * k[3] * ux * dx
        + k[4] * (ux * dy + dx * vx)
        + sp(2.0) * k[5] * vx * dy
        - dz;
    let q2 = k[3] * dx2 + k[4] * dx * dy + k[5] * dy2;
    // cubic additions
    let a0 = q0 + k[6] * ux2 * ux + k[7] * ux2 * vx + k[8] * ux * vx2 + k[9] * vx2 * vx;
    let a1 = q1
        + sp(3.0) * k[6] * ux2 * dx
        + k[7] * (ux2 * dy + sp(2.0) * ux * dx * vx)
        + k[8] * (dx * vx2 + sp(2.0) * ux * vx * dy)
        + sp(3.0) * k[9] * vx2 * dy;
    let a2 = q2
        + sp(3.0) * k[6] * ux * dx2
        + k[7] * (sp(2.0) * ux * dx * dy + dx2 * vx)
        + k[8] * (ux * dy2 + sp(2.0) * dx * vx * dy)
        + sp(3.0) * k[9] * vx * dy2;
    let a3 = k[6] * dx2 * dx + k[7] * dx2 * dy + k[8] * dx * dy2 + k[9] * dy2 * dy;
    let f = |s: f32x8| ((a3 * s + a2) * s + a1) * s + a0;
    let fd = |s: f32x8| (sp(3.0) * a3 * s + sp(2.0) * a2) * s + a1;
    // the quadric root nearest the eye in the disc, as a start
    let linear = q2.abs().cmp_le(sp(1e-6) * (q1.abs() + q0.abs()));
    let (disc, _, s0, s1) = quadratic8(q2, q1, q0);
    let lin_root = -q0 / q1;
    let r0 = linear.blend(lin_root, s0);
    let r1 = linear.blend(lin_root, s1);
    let (lo, hi) = (r0.min(r1), r0.max(r1));
    let inside = |s: f32x8| {
        let (u, v) = (ux + s * dx, vx + s * dy);
        (u * u + v * v).cmp_le(sp(1.0)) & (tc + s).cmp_ge(zero)
    };
    let real = linear | disc.cmp_ge(zero);
    let start_ok = real & (inside(lo) | inside(hi));
    let mut sv = inside(lo).blend(lo, hi);
    for _ in 0..3 {
        let d = fd(sv);
        sv = d.abs().cmp_gt(zero).blend(sv - f(sv) / d, sv);
    }
    let t = tc + sv;
    let u = ux + sv * dx;
    let v = vx + sv * dy;
    let mag = a0.abs() + (a1 * sv).abs() + (a2 * sv * sv).abs() + (a3 * sv * sv * sv).abs();
    let is_root = f(sv).abs().cmp_le(sp(1e-5) * (mag + sp(1e-6)));
    // no earlier crossing: F at the disc entry has the sign F has just before sv
    let qa = dx2 + dy2;
    let qb = sp(2.0) * (ux * dx + vx * dy);
    let qc = ux2 + vx2 - sp(1.0);
    let (cd, _, c0, c1) = quadratic8(qa, qb, qc);
    let entry = c0.min(c1).max(-tc);
    let before = sv - sp(1e-3) * (sv - entry).abs();
    let fe = f(entry);
    // F′'s roots: where F could turn back across zero before sv
    let (ca, cb) = (sp(3.0) * a3, sp(2.0) * a2);
    let (dd, _, d0, d1) = quadratic8(ca, cb, a1);
    let lin_d = ca.abs().cmp_le(sp(1e-7) * (cb.abs() + a1.abs()));
    let (e0, e1) = (lin_d.blend(-a1 / cb, d0), lin_d.blend(-a1 / cb, d1));
    let crit_real = lin_d | dd.cmp_ge(zero);
    let clear = |e: f32x8| {
        let between = crit_real & e.cmp_gt(entry) & e.cmp_lt(before);
        // a critical point in between is harmless if F keeps its sign there
        !between | (f(e) * fe).cmp_gt(zero)
    };
    let monotone_before = (fe * f(before)).cmp_gt(zero) & clear(e0) & clear(e1);
    let tmax = f32x8::new(*t_max);
    let hit = steep
        & start_ok
        & is_root
        & monotone_before
        & (u * u + v * v).cmp_le(sp(1.0 + 1e-5))
        & t.cmp_ge(zero)
        & t.cmp_le(tmax);
    // a sure miss: the ray misses the disc, or F keeps one sign over the
    // whole stretch in the disc (ends and critical points in between)
    let exit = c0.max(c1).min(tmax - tc);
    let in_disc = cd.cmp_ge(zero) & entry.cmp_le(exit);
    let fx = f(exit);
    let keeps = |e: f32x8| {
        let between = crit_real & e.cmp_gt(entry) & e.cmp_lt(exit);
        !between | (f(e) * fe).cmp_gt(zero)
    };
    let miss = steep & (!in_disc | ((fe * fx).cmp_gt(zero) & keeps(e0) & keeps(e1)));
    (
        hit.move_mask() as u32,
        (!(hit | miss)).move_mask() as u32,
        [t.to_array(), u.to_array(), v.to_array()],
    )
}

/// The pixels of a row (local ray `row + x · dx`) whose rays cross the
/// splat plane within radius √ρ² of the origin, a quadratic inequality in
/// x, clipped to the box with a pixel of margin; None when none can hit.
#[inline]
fn row_span(pr: &Prep, row: Vec3) -> Option<(usize, usize)> {
    let full = Some((pr.x0 as usize, pr.x1 as usize));
    if pr.rho2 == 0.0 {
        return full;
    }
    let (o, e) = (pr.o, pr.dx);
    // A(x) = o.x d.z − o.z d.x, B(x) = o.y d.z − o.z d.y, C(x) = d.z
    let (a1, a0) = (o.x * e.z - o.z * e.x, o.x * row.z - o.z * row.x);
    let (b1, b0) = (o.y * e.z - o.z * e.y, o.y * row.z - o.z * row.y);
    let (c1, c0) = (e.z, row.z);
    let r2 = pr.rho2;
    let q2 = a1 * a1 + b1 * b1 - r2 * c1 * c1;
    let q1 = 2.0 * (a1 * a0 + b1 * b0 - r2 * c1 * c0);
    let q0 = a0 * a0 + b0 * b0 - r2 * c0 * c0;
    if !(q2 > 1e-12 * (q1.abs() + q0.abs())) {
        return full; // not a bounded interval in x: keep the box
    }
    let disc = q1 * q1 - 4.0 * q2 * q0;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let (lo, hi) = ((-q1 - sq) / (2.0 * q2), (-q1 + sq) / (2.0 * q2));
    let x0 = (lo.floor() - 1.0).max(pr.x0 as f32);
    let x1 = (hi.ceil() + 1.0).min(pr.x1 as f32);
    if !(x0 <= x1) {
        return None;
    }
    Some((x0 as usize, x1 as usize))
}

/// Which of the eight pixels x .. x+7 of a row (local ray `row + x · dx`)
/// can hit the splat: the ray meets the cylinder u² + v² ≤ 1 inside the
/// slab |w| ≤ hb at t ≥ 0. Conservative (lanes where the ray is almost
/// parallel to the axis pass), so the exact test decides.
#[inline]
fn cylinder_mask(pr: &Prep, hb: f32, row: Vec3, x: f32) -> u32 {
    use wide::{f32x8, CmpEq, CmpGe, CmpLe};
    let (dx, dy, dz) = lane_dirs(row, pr.dx, x);
    let (ox, oy, oz) = (
        f32x8::splat(pr.o.x),
        f32x8::splat(pr.o.y),
        f32x8::splat(pr.o.z),
    );
    let c = f32x8::splat(pr.cyl_c);
    let a = dx * dx + dy * dy;
    let b = f32x8::splat(2.0) * (ox * dx + oy * dy);
    let (disc, q, r0, r1) = quadratic8(a, b, c);
    let mut t0 = r0.min(r1);
    let mut t1 = r0.max(r1);
    let slab = f32x8::splat(hb * 1.0001 + 1e-6);
    let ta = (-slab - oz) / dz;
    let tb = (slab - oz) / dz;
    t0 = t0.max(ta.min(tb)).max(f32x8::ZERO);
    t1 = t1.min(ta.max(tb));
    let ok = disc.cmp_ge(f32x8::ZERO) & t0.cmp_le(t1);
    // nearly axis-parallel rays (a ≈ 0) or q = 0: let the exact test decide
    let unsure = a.cmp_le(f32x8::splat(1e-12) * (a + dz * dz)) | q.cmp_eq(f32x8::ZERO);
    (ok | unsure).move_mask() as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    type Kernel =
        fn(&[f32; MAX_COEFFS], Vec3, Vec3, Vec3, f32, &[f32; 8]) -> (u32, u32, [[f32; 8]; 3]);

    /// A SIMD kernel against the scalar (oracle-tested) path on random
    /// patches of degree `m` and rays: every lane it settles must agree.
    fn simd_agrees(m: usize, kernel: Kernel, scale: impl Fn(usize) -> f32, mut seed: u64) {
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
        };
        let (mut agree, mut total, mut hits) = (0, 0, 0usize);
        for _ in 0..20_000 {
            let mut c = [0.0f32; MAX_COEFFS];
            for (i, ci) in c.iter_mut().enumerate().take(num_coeffs(m)) {
                *ci = rnd() * scale(i);
            }
            let hb: f32 = c.iter().map(|x| x.abs()).sum();
            let o = Vec3::new(3.0 * rnd(), 3.0 * rnd(), 5.0 + 20.0 * rnd().abs());
            let row = Vec3::new(-o.x + 0.5 * rnd(), -o.y + 0.5 * rnd(), -o.z) / o.length();
            let step = Vec3::new(0.01 * rnd(), 0.01 * rnd(), 0.002 * rnd());
            let (hit, unsure, r) = kernel(&c, o, row, step, 0.0, &[f32::INFINITY; 8]);
            for l in 0..8 {
                if unsure & (1 << l) != 0 {
                    continue; // left to the exact path
                }
                total += 1;
                let d = row + step * l as f32;
                let want = intersect_local(m, &c, hb, o, d, o.x * o.x + o.y * o.y - 1.0);
                let got = (hit & (1 << l) != 0).then_some(r[0][l]);
                hits += got.is_some() as usize;
                match (want, got) {
                    (Some(w), Some(g)) if (w.t - g).abs() <= 1e-3 * (1.0 + w.t) => agree += 1,
                    (None, None) => agree += 1,
                    // the two forms may disagree right at the rim
                    (Some(w), None) if w.u * w.u + w.v * w.v > 0.999 => agree += 1,
                    (None, Some(_)) if r[1][l].powi(2) + r[2][l].powi(2) > 0.999 => agree += 1,
                    _ => {}
                }
            }
        }
        assert!(
            hits > total / 10,
            "degree {m}: {hits} hits of {total} settled lanes: the test must hit"
        );
        assert_eq!(
            agree,
            total,
            "degree {m}: {} of {total} settled lanes disagree",
            total - agree
        );
    }

    #[test]
    fn simd_quadrics_agree_with_the_scalar_path() {
        simd_agrees(2, quadric8, |_| 0.3, 3);
    }

    #[test]
    fn simd_cubics_agree_with_the_scalar_path() {
        simd_agrees(
            3,
            cubic8,
            |i| {
                if i < 3 {
                    0.1
                } else if i < 6 {
                    0.3
                } else {
                    0.15
                }
            },
            11,
        );
    }
}

#[inline]
fn grad(m: usize, c: &[f32; MAX_COEFFS], u: f32, v: f32) -> (f32, f32) {
    if m <= 2 {
        return (
            c[1] + 2.0 * c[3] * u + c[4] * v,
            c[2] + c[4] * u + 2.0 * c[5] * v,
        );
    }
    let mut gu = 0.0;
    let mut gv = 0.0;
    // powers
    let mut pu = [1.0f32; 5];
    let mut pv = [1.0f32; 5];
    for k in 1..5 {
        pu[k] = pu[k - 1] * u;
        pv[k] = pv[k - 1] * v;
    }
    for (i, &ci) in c.iter().enumerate().take(num_coeffs(m)) {
        let (a, b) = exponents(i);
        if a > 0 {
            gu += ci * a as f32 * pu[a - 1] * pv[b];
        }
        if b > 0 {
            gv += ci * b as f32 * pu[a] * pv[b - 1];
        }
    }
    (gu, gv)
}

/// A bound of |g′| over the unit disc, by terms: |c₀|, the linear part's
/// gradient length, the quadratic form's largest |eigenvalue|, and Σ|c| of
/// the cubic and quartic terms (zero-padded coefficients). Tighter than
/// Σ|c|, which matters: it sets the slab of the cylinder tests and the
/// per-row screen bound.
fn height_bound(c: &[f32; MAX_COEFFS]) -> f32 {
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

/// The CPU splat renderer; keeps its buffers between frames.
pub struct SplatRenderer {
    degree: usize,
    has_color: bool,
    packed: Vec<PackedSplat>,
    prep: Vec<Prep>,
    bins: Vec<Vec<u32>>,
    work: Vec<BandWork>,
    mean_radius: f32,
    center: Vec3,
    last_target: (usize, u32, u32),
}

#[derive(Default)]
struct BandWork {
    hits: Vec<Hit>,
    zbuf: Vec<f32>,
    accum: Vec<[f32; 4]>,
    nacc: Vec<Vec3>,
    /// columns drawn in the last frame (to clear), empty when (1, 0)
    prev_cols: (usize, usize),
    tests: u64,
    nhits: u64,
}

impl SplatRenderer {
    /// Prepares `set` for rendering.
    pub fn new(set: &SplatSet) -> Self {
        let packed = pack_splats(set);
        let mean_radius = packed.iter().map(|p| p.r).sum::<f32>() / packed.len().max(1) as f32;
        let (lo, hi) = set.bbox();
        Self {
            degree: set.degree,
            has_color: set.has_color,
            packed,
            prep: Vec::new(),
            bins: Vec::new(),
            work: Vec::new(),
            mean_radius,
            center: (lo + hi) * 0.5,
            last_target: (0, 0, 0),
        }
    }

    /// Number of splats.
    pub fn len(&self) -> usize {
        self.packed.len()
    }

    /// True when there are no splats.
    pub fn is_empty(&self) -> bool {
        self.packed.is_empty()
    }

    /// The δ used for `cam` under `cfg`.
    pub fn delta(&self, cam: &Camera, cfg: &RenderConfig) -> f32 {
        cfg.delta
            .unwrap_or_else(|| auto_delta(self.mean_radius, self.center, cam.eye))
    }

    /// Renders one frame into `img` (resized as needed).
    pub fn render(&mut self, cam: &Camera, cfg: &RenderConfig, img: &mut Image) -> FrameStats {
        let (w, h) = (cam.width as usize, cam.height as usize);
        if img.width != cam.width || img.height != cam.height {
            *img = Image::new(cam.width, cam.height);
        }
        // only the columns drawn last time are cleared, which holds only
        // if `img` is the image this renderer drew last: otherwise clear all
        let target = (img.rgb.as_ptr() as usize, img.width, img.height);
        if self.last_target != target {
            img.rgb.fill(0);
            img.depth.fill(f32::INFINITY);
            img.normal.fill(Vec3::ZERO);
            for wk in &mut self.work {
                wk.prev_cols = (1, 0);
            }
            self.last_target = target;
        }
        let delta = self.delta(cam, cfg);
        let nb = h.div_ceil(BAND);
        self.bins.resize_with(nb, Vec::new);
        for b in &mut self.bins {
            b.clear();
        }
        self.work.resize_with(nb, || BandWork {
            prev_cols: (1, 0),
            ..BandWork::default()
        });
        // per-frame set-up and binning
        let (ax, bx) = {
            let (p0, _) = cam.pixel_offsets(0.0, 0.0);
            let (p1, _) = cam.pixel_offsets(1.0, 0.0);
            (p1 - p0, p0)
        };
        let (ay, by) = {
            let (_, q0) = cam.pixel_offsets(0.0, 0.0);
            let (_, q1) = cam.pixel_offsets(0.0, 1.0);
            (q1 - q0, q0)
        };
        let packed = &self.packed;
        self.prep.resize(packed.len(), Prep::default());
        let cull = cfg.cull_back;
        self.prep
            .par_iter_mut()
            .zip(packed.par_iter())
            .for_each(|(pr, s)| {
                let inv_r = 1.0 / s.r;
                if cull {
                    let to_eye = cam.eye - s.origin;
                    if s.n.dot(to_eye) < -0.5 * to_eye.length() {
                        *pr = Prep {
                            x0: 1,
                            x1: 0,
                            y0: 1,
                            y1: 0,
                            ..Prep::default()
                        };
                        return;
                    }
                }
                let loc = |w: Vec3| Vec3::new(w.dot(s.u), w.dot(s.v), w.dot(s.n)) * inv_r;
                let o = loc(cam.eye - s.origin);
                let d0 = loc(cam.forward);
                let dxr = loc(cam.right);
                let dyu = loc(cam.up);
                *pr = Prep {
                    o,
                    d00: d0 + dxr * bx + dyu * by,
                    dx: dxr * ax,
                    dy: dyu * ay,
                    cyl_c: o.x * o.x + o.y * o.y - 1.0,
                    depth: (s.origin - cam.eye).dot(cam.forward),
                    rho2: 0.0,
                    x0: 1,
                    y0: 1,
                    x1: 0,
                    y1: 0,
                };
                // screen box of the bounding cylinder's box
                let (mut lx, mut ly, mut hx, mut hy) = (
                    f32::INFINITY,
                    f32::INFINITY,
                    f32::NEG_INFINITY,
                    f32::NEG_INFINITY,
                );
                let zr = s.hb * s.r;
                for corner in 0..8 {
                    let cu = if corner & 1 == 0 { -s.r } else { s.r };
                    let cv = if corner & 2 == 0 { -s.r } else { s.r };
                    let cw = if corner & 4 == 0 { -zr } else { zr };
                    let p = s.origin + s.u * cu + s.v * cv + s.n * cw;
                    match cam.project(p) {
                        Some((x, y, _)) => {
                            lx = lx.min(x);
                            ly = ly.min(y);
                            hx = hx.max(x);
                            hy = hy.max(y);
                        }
                        None => {
                            // straddles the eye: the whole screen
                            lx = 0.0;
                            ly = 0.0;
                            hx = w as f32;
                            hy = h as f32;
                            break;
                        }
                    }
                }
                pr.x0 = (lx.floor() as i32).max(0);
                pr.y0 = (ly.floor() as i32).max(0);
                pr.x1 = (hx.ceil() as i32).min(w as i32 - 1);
                pr.y1 = (hy.ceil() as i32).min(h as i32 - 1);
                // a hit at height |w| ≤ hb lies within hb·|d_xy|/|d_z| of
                // where the ray crosses the plane; that slope is
                // quasi-convex over the box, so its corners bound it
                pr.rho2 = 0.0;
                if pr.x0 <= pr.x1 && pr.y0 <= pr.y1 {
                    let mut slope = 0.0f32;
                    let mut ok = true;
                    for (cx, cy) in [
                        (pr.x0, pr.y0),
                        (pr.x1, pr.y0),
                        (pr.x0, pr.y1),
                        (pr.x1, pr.y1),
                    ] {
                        let d = pr.d00 + pr.dx * cx as f32 + pr.dy * cy as f32;
                        let dz = d.z.abs();
                        if dz <= 1e-6 * (d.x.abs() + d.y.abs()) || d.z.signum() != pr.d00.z.signum()
                        {
                            ok = false;
                            break;
                        }
                        slope = slope.max((d.x * d.x + d.y * d.y).sqrt() / dz);
                    }
                    if ok {
                        let rho = 1.0 + s.hb * 1.0001 * slope + 1e-4;
                        pr.rho2 = rho * rho;
                    }
                }
            });
        for (i, pr) in self.prep.iter().enumerate() {
            if pr.x0 > pr.x1 || pr.y0 > pr.y1 {
                continue;
            }
            for b in (pr.y0 as usize / BAND)..=(pr.y1 as usize / BAND) {
                self.bins[b].push(i as u32);
            }
        }
        // front to back: hits behind the nearest one found so far are then
        // dismissed before their roots are solved
        {
            let prep = &self.prep;
            self.bins.par_iter_mut().for_each(|b| {
                b.sort_unstable_by(|&i, &j| {
                    prep[i as usize]
                        .depth
                        .total_cmp(&prep[j as usize].depth)
                        .then(i.cmp(&j))
                })
            });
        }
        let m = self.degree;
        let has_color = self.has_color;
        let prep = &self.prep;
        let bins = &self.bins;
        let inv_s2 = 1.0 / (cfg.blend_width * cfg.blend_width);
        let blend = cfg.blend;
        let base = cfg.base_color;
        let rows_rgb = img.rgb.par_chunks_mut(3 * w * BAND);
        let rows_depth = img.depth.par_chunks_mut(w * BAND);
        let rows_normal = img.normal.par_chunks_mut(w * BAND);
        rows_rgb
            .zip(rows_depth)
            .zip(rows_normal)
            .zip(self.work.par_iter_mut())
            .enumerate()
            .for_each(|(band, (((rgb, depth), normal), work))| {
                let y_base = band * BAND;
                let rows = depth.len() / w;
                let npix = rows * w;
                // only the columns some splat of this band can reach are
                // touched: cost follows the splats' footprints, not the window
                let (mut cx0, mut cx1) = (usize::MAX, 0usize);
                for &si in &bins[band] {
                    let pr = &prep[si as usize];
                    cx0 = cx0.min(pr.x0 as usize);
                    cx1 = cx1.max(pr.x1 as usize);
                }
                let (px0, px1) = work.prev_cols;
                work.prev_cols = (cx0, cx1);
                // clear what the last frame drew here
                if px0 <= px1 {
                    for y in 0..rows {
                        for x in px0..=px1.min(w - 1) {
                            let p = y * w + x;
                            rgb[3 * p..3 * p + 3].copy_from_slice(&[0, 0, 0]);
                            depth[p] = f32::INFINITY;
                            normal[p] = Vec3::ZERO;
                        }
                    }
                }
                work.hits.clear();
                work.zbuf.resize(npix, f32::INFINITY);
                work.accum.resize(npix, [0.0; 4]);
                work.nacc.resize(npix, Vec3::ZERO);
                if cx0 <= cx1 {
                    for y in 0..rows {
                        let r = y * w + cx0..=y * w + cx1;
                        work.zbuf[r.clone()].fill(f32::INFINITY);
                        work.accum[r.clone()].fill([0.0; 4]);
                        work.nacc[r].fill(Vec3::ZERO);
                    }
                }
                work.tests = 0;
                work.nhits = 0;
                // pass 1: intersect, record hits, keep the offset depth
                for &si in &bins[band] {
                    let pr = &prep[si as usize];
                    let s = &packed[si as usize];
                    let y0 = (pr.y0 as usize).max(y_base);
                    let y1 = (pr.y1 as usize).min(y_base + rows - 1);
                    for y in y0..=y1 {
                        let dy = pr.d00 + pr.dy * y as f32;
                        let Some((x0, x1)) = row_span(pr, dy) else {
                            continue;
                        };
                        let mut x = x0;
                        while x <= x1 {
                            // eight pixels at once through the cheap cylinder
                            // and slab tests; only survivors are traced
                            let lanes = (x1 + 1 - x).min(8);
                            work.tests += lanes as u64;
                            let live = (1u32 << lanes) - 1;
                            let row_pix = (y - y_base) * w;
                            // exact SIMD quadrics for degree ≤ 2; the others (and
                            // lanes nearly parallel to the plane) go one by one
                            // after a SIMD cylinder/slab pre-test
                            let (fast, slow, res) = if m <= 3 {
                                let mut tmax = [f32::INFINITY; 8];
                                tmax[..lanes]
                                    .copy_from_slice(&work.zbuf[row_pix + x..row_pix + x + lanes]);
                                if m <= 2 {
                                    let (hit, unsure, r) =
                                        quadric8(&s.c, pr.o, dy, pr.dx, x as f32, &tmax);
                                    (hit & live, unsure & live, r)
                                } else {
                                    // lanes the quick cubic leaves open go to the
                                    // exact path if the cylinder test passes
                                    let (hit, open, r) =
                                        cubic8(&s.c, pr.o, dy, pr.dx, x as f32, &tmax);
                                    let open = open & live;
                                    let slow = if open != 0 {
                                        cylinder_mask(pr, s.hb, dy, x as f32) & open
                                    } else {
                                        0
                                    };
                                    (hit & live, slow, r)
                                }
                            } else {
                                (
                                    0,
                                    cylinder_mask(pr, s.hb, dy, x as f32) & live,
                                    [[0.0f32; 8]; 3],
                                )
                            };
                            let mut bits = fast | slow;
                            while bits != 0 {
                                let l = bits.trailing_zeros() as usize;
                                bits &= bits - 1;
                                let xx = x + l;
                                let pix = row_pix + xx;
                                let hit = if fast & (1 << l) != 0 {
                                    let (u, v) = (res[1][l], res[2][l]);
                                    let (gu, gv) = grad(m, &s.c, u, v);
                                    LocalHit {
                                        t: res[0][l],
                                        u,
                                        v,
                                        gu,
                                        gv,
                                    }
                                } else {
                                    let d = dy + pr.dx * xx as f32;
                                    match intersect_local_before(
                                        m,
                                        &s.c,
                                        s.hb,
                                        pr.o,
                                        d,
                                        pr.cyl_c,
                                        work.zbuf[pix],
                                    ) {
                                        Some(h) => h,
                                        None => continue,
                                    }
                                };
                                let z = hit.t * (1.0 + delta);
                                let zb = &mut work.zbuf[pix];
                                if blend {
                                    if z < *zb {
                                        *zb = z;
                                    }
                                } else if hit.t < *zb {
                                    *zb = hit.t;
                                }
                                work.hits.push(Hit {
                                    pix: pix as u32,
                                    splat: si,
                                    t: hit.t,
                                    rho2: hit.u * hit.u + hit.v * hit.v,
                                    gu: hit.gu,
                                    gv: hit.gv,
                                });
                            }
                            x += 8;
                        }
                    }
                }
                work.nhits = work.hits.len() as u64;
                // pass 2: accumulate (αC, α) of the hits near the front
                for hit in &work.hits {
                    let p = hit.pix as usize;
                    let zb = work.zbuf[p];
                    let keep = if blend { hit.t <= zb } else { hit.t == zb };
                    if !keep {
                        continue;
                    }
                    let s = &packed[hit.splat as usize];
                    let nrm = (s.n - s.u * hit.gu - s.v * hit.gv).normalize_or_zero();
                    let col = if has_color { s.color } else { base };
                    let alpha = if blend {
                        asplat_core::mls::exp_neg_f32(-hit.rho2 * inv_s2)
                    } else {
                        1.0
                    };
                    let acc = &mut work.accum[p];
                    acc[0] += alpha * col.x;
                    acc[1] += alpha * col.y;
                    acc[2] += alpha * col.z;
                    acc[3] += alpha;
                    let an = &mut work.nacc[p];
                    *an += nrm * alpha;
                    if hit.t < depth[p] {
                        depth[p] = hit.t;
                    }
                }
                // final pass: normalise and light
                if cx0 <= cx1 {
                    for y in 0..rows {
                        for xx in cx0..=cx1 {
                            let p = y * w + xx;
                            let a = work.accum[p];
                            if !(depth[p].is_finite() && a[3] > 0.0) {
                                continue;
                            }
                            let view = cam.ray_dir(xx as f32, (y_base + y) as f32).normalize();
                            let mut nrm = work.nacc[p].normalize_or_zero();
                            if nrm.dot(view) > 0.0 {
                                nrm = -nrm;
                            }
                            normal[p] = nrm;
                            let col = shade(Vec3::new(a[0], a[1], a[2]) / a[3], nrm, view);
                            let px = &mut rgb[3 * p..3 * p + 3];
                            for k in 0..3 {
                                px[k] = ((col[k].clamp(0.0, 1.0) * 255.0 + 0.5) as u8).max(1);
                            }
                        }
                    }
                }
            });
        let mut st = FrameStats::default();
        for wk in &self.work[..nb] {
            st.tests += wk.tests;
            st.hits += wk.nhits;
        }
        st.covered_pixels = img.depth.iter().filter(|d| d.is_finite()).count() as u64;
        st
    }
}
