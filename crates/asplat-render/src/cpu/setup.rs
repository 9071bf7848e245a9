//! Per-frame set-up of each splat for the camera: its ray in the splat's
//! scaled local frame (affine in the pixel coordinates, so it is stepped,
//! not recomputed, per pixel), its screen box and the per-row bound.
use crate::camera::Camera;
use crate::ray_poly::stable_quadratic;
use crate::scene::PackedSplat;
use glam::Vec3;

/// Per-frame set-up of one splat for the current camera.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Prep {
    /// ray origin in the scaled local frame
    pub o: Vec3,
    /// local ray direction of pixel (0, 0), and its steps per pixel
    pub d00: Vec3,
    pub dx: Vec3,
    pub dy: Vec3,
    /// o.x² + o.y² − 1
    pub cyl_c: f32,
    /// view depth of the splat's origin (bins are traced front to back)
    pub depth: f32,
    /// squared radius of the disc, around the origin in the splat plane,
    /// that every hitting ray crosses (1 + H · the steepest ray slope over
    /// the box); 0 = no per-row bound (the box is seen edge-on)
    pub rho2: f32,
    /// screen box, inclusive
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

/// The camera's pixel grid as an affine map: screen offsets
/// (ax · x + bx, ay · y + by) of pixel (x, y).
#[derive(Debug, Clone, Copy)]
pub(super) struct PixelGrid {
    ax: f32,
    bx: f32,
    ay: f32,
    by: f32,
}

impl PixelGrid {
    pub fn new(cam: &Camera) -> Self {
        let (p0, q0) = cam.pixel_offsets(0.0, 0.0);
        let (p1, _) = cam.pixel_offsets(1.0, 0.0);
        let (_, q1) = cam.pixel_offsets(0.0, 1.0);
        Self {
            ax: p1 - p0,
            bx: p0,
            ay: q1 - q0,
            by: q0,
        }
    }
}

impl Prep {
    /// An empty screen box: the splat is not traced this frame.
    pub const CULLED: Prep = Prep {
        o: Vec3::ZERO,
        d00: Vec3::ZERO,
        dx: Vec3::ZERO,
        dy: Vec3::ZERO,
        cyl_c: 0.0,
        depth: 0.0,
        rho2: 0.0,
        x0: 1,
        y0: 1,
        x1: 0,
        y1: 0,
    };

    /// Whether the screen box is empty.
    pub fn is_culled(&self) -> bool {
        self.x0 > self.x1 || self.y0 > self.y1
    }

    /// The set-up of `s` for `cam`; culled when `cull` and `s` faces away
    /// from the eye by more than 30° past the silhouette.
    pub fn new(s: &PackedSplat, cam: &Camera, grid: &PixelGrid, cull: bool) -> Prep {
        let inv_r = 1.0 / s.r;
        if cull {
            let to_eye = cam.eye - s.origin;
            if s.n.dot(to_eye) < -0.5 * to_eye.length() {
                return Prep::CULLED;
            }
        }
        let loc = |w: Vec3| Vec3::new(w.dot(s.u), w.dot(s.v), w.dot(s.n)) * inv_r;
        let o = loc(cam.eye - s.origin);
        let d0 = loc(cam.forward);
        let dxr = loc(cam.right);
        let dyu = loc(cam.up);
        let mut pr = Prep {
            o,
            d00: d0 + dxr * grid.bx + dyu * grid.by,
            dx: dxr * grid.ax,
            dy: dyu * grid.ay,
            cyl_c: o.x * o.x + o.y * o.y - 1.0,
            depth: (s.origin - cam.eye).dot(cam.forward),
            ..Prep::CULLED
        };
        pr.screen_box(s, cam);
        pr.rho2 = pr.row_bound(s.hb);
        pr
    }

    /// The screen box of the bounding cylinder's box (the patch's height is
    /// inside it), clipped to the image.
    fn screen_box(&mut self, s: &PackedSplat, cam: &Camera) {
        let (w, h) = (cam.width as f32, cam.height as f32);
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
                    (lx, ly, hx, hy) = (0.0, 0.0, w, h);
                    break;
                }
            }
        }
        self.x0 = (lx.floor() as i32).max(0);
        self.y0 = (ly.floor() as i32).max(0);
        self.x1 = (hx.ceil() as i32).min(cam.width as i32 - 1);
        self.y1 = (hy.ceil() as i32).min(cam.height as i32 - 1);
    }

    /// ρ²: a hit at height |w| ≤ hb lies within hb·|d_xy|/|d_z| of where
    /// the ray crosses the plane; that slope is quasi-convex over the box,
    /// so its corners bound it. 0 (no bound) when the box is seen edge-on.
    fn row_bound(&self, hb: f32) -> f32 {
        if self.is_culled() {
            return 0.0;
        }
        let mut slope = 0.0f32;
        for (cx, cy) in [
            (self.x0, self.y0),
            (self.x1, self.y0),
            (self.x0, self.y1),
            (self.x1, self.y1),
        ] {
            let d = self.d00 + self.dx * cx as f32 + self.dy * cy as f32;
            let dz = d.z.abs();
            if dz <= 1e-6 * (d.x.abs() + d.y.abs()) || d.z.signum() != self.d00.z.signum() {
                return 0.0;
            }
            slope = slope.max((d.x * d.x + d.y * d.y).sqrt() / dz);
        }
        let rho = 1.0 + hb * 1.0001 * slope + 1e-4;
        rho * rho
    }
}

/// The pixels of a row (local ray `row + x · dx`) whose rays cross the
/// splat plane within radius √ρ² of the origin, a quadratic inequality in
/// x, clipped to the box with a pixel of margin; None when none can hit.
#[inline]
pub(super) fn row_span(pr: &Prep, row: Vec3) -> Option<(usize, usize)> {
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
    let (r0, r1) = stable_quadratic(q2, q1, q0)?;
    let (lo, hi) = (r0.min(r1), r0.max(r1));
    let x0 = (lo.floor() - 1.0).max(pr.x0 as f32);
    let x1 = (hi.ceil() + 1.0).min(pr.x1 as f32);
    if !(x0 <= x1) {
        return None;
    }
    Some((x0 as usize, x1 as usize))
}
