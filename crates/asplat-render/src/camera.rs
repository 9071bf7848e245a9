//! The pinhole camera, shared by the splat renderer, the mesh reference
//! renderer and the GPU back end.
//!
//! Views are azimuth / elevation around the model's up axis, looking at the
//! centre of its bounding sphere from `distance` bounding radii (auto: the
//! sphere just fits the vertical field of view, with 5 % margin). A splat
//! file and the mesh it came from have nearly the same bounding box, so the
//! same view arguments frame both alike; callers can also pass the bounds
//! explicitly (`--frame-from`) to make them identical.
use glam::Vec3;

/// Which world axis is up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UpAxis {
    /// +x
    X,
    /// +y (most scans)
    Y,
    /// +z (LiDAR, CAD)
    Z,
    /// −y (some camera-frame scans)
    NegY,
}

impl UpAxis {
    /// Parses `x`, `y`, `z`, `-y` (also `+y` …).
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s.trim_start_matches('+') {
            "x" => Self::X,
            "y" => Self::Y,
            "z" => Self::Z,
            "-y" => Self::NegY,
            _ => return None,
        })
    }
    /// The unit vector.
    pub fn vector(self) -> Vec3 {
        match self {
            Self::X => Vec3::X,
            Self::Y => Vec3::Y,
            Self::Z => Vec3::Z,
            Self::NegY => -Vec3::Y,
        }
    }
}

/// View parameters, in the user's terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Degrees around the up axis (0 = looking along −z for +y up).
    pub azimuth: f32,
    /// Degrees above the horizon.
    pub elevation: f32,
    /// Vertical field of view in degrees.
    pub fov: f32,
    /// Distance from the centre in bounding radii; None = fit the sphere.
    pub distance: Option<f32>,
    /// Up axis.
    pub up: UpAxis,
}

impl Default for View {
    fn default() -> Self {
        Self {
            azimuth: 0.0,
            elevation: 15.0,
            fov: 30.0,
            distance: None,
            up: UpAxis::Y,
        }
    }
}

/// A pinhole camera. Rays are `eye + t · (forward + px · right + py · up)`,
/// so t is the view-space depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// Unit view direction.
    pub forward: Vec3,
    /// Unit right vector.
    pub right: Vec3,
    /// Unit up vector.
    pub up: Vec3,
    /// tan(fov_y / 2).
    pub tan_half: f32,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl Camera {
    /// Frames the bounding box (lo, hi) as `view` says.
    pub fn framing(lo: Vec3, hi: Vec3, view: &View, width: u32, height: u32) -> Self {
        let center = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(f32::MIN_POSITIVE);
        let tan_half = (view.fov.to_radians() * 0.5).tan();
        let fit = radius / (view.fov.to_radians() * 0.5).sin() * 1.05;
        let dist = view.distance.map_or(fit, |d| d * radius);
        let up = view.up.vector();
        // a horizontal reference direction orthogonal to up
        let (ref_fwd, ref_side) = match view.up {
            UpAxis::Y | UpAxis::NegY => (-Vec3::Z, Vec3::X),
            UpAxis::Z => (Vec3::Y, Vec3::X),
            UpAxis::X => (-Vec3::Z, Vec3::Y),
        };
        let (az, el) = (view.azimuth.to_radians(), view.elevation.to_radians());
        // direction from centre to eye
        let horiz = -ref_fwd * az.cos() + ref_side * az.sin();
        let to_eye = (horiz * el.cos() + up * el.sin()).normalize();
        let eye = center + to_eye * dist;
        Self::from_axes(eye, -to_eye, up, ref_side, tan_half, width, height)
    }

    /// A camera at `eye` looking at `target`, upright for `view.up` (a
    /// sensor's viewpoint: `render --from-sensor`); `view`'s angles and
    /// distance are not used.
    pub fn looking_at(eye: Vec3, target: Vec3, view: &View, width: u32, height: u32) -> Self {
        let forward = (target - eye).normalize_or(-Vec3::Z);
        let tan_half = (view.fov.to_radians() * 0.5).tan();
        let side = forward.any_orthonormal_vector();
        Self::from_axes(
            eye,
            forward,
            view.up.vector(),
            side,
            tan_half,
            width,
            height,
        )
    }

    /// The camera of a unit `forward`, upright for `up` (`side` is the
    /// right vector when the two are parallel).
    fn from_axes(
        eye: Vec3,
        forward: Vec3,
        up: Vec3,
        side: Vec3,
        tan_half: f32,
        width: u32,
        height: u32,
    ) -> Self {
        let right = forward.cross(up).normalize_or(side);
        let cam_up = right.cross(forward).normalize();
        Self {
            eye,
            forward,
            right,
            up: cam_up,
            tan_half,
            width,
            height,
        }
    }

    /// Screen offsets (px, py) of pixel (x, y)'s centre.
    #[inline]
    pub fn pixel_offsets(&self, x: f32, y: f32) -> (f32, f32) {
        let aspect = self.width as f32 / self.height as f32;
        let px = ((x + 0.5) / self.width as f32 * 2.0 - 1.0) * self.tan_half * aspect;
        let py = (1.0 - (y + 0.5) / self.height as f32 * 2.0) * self.tan_half;
        (px, py)
    }

    /// The (unnormalised, forward component 1) ray direction of pixel (x, y).
    #[inline]
    pub fn ray_dir(&self, x: f32, y: f32) -> Vec3 {
        let (px, py) = self.pixel_offsets(x, y);
        self.forward + self.right * px + self.up * py
    }

    /// Projects a world point: (pixel x, pixel y, depth); None behind the eye.
    #[inline]
    pub fn project(&self, p: Vec3) -> Option<(f32, f32, f32)> {
        let d = p - self.eye;
        let z = d.dot(self.forward);
        if z <= 1e-9 {
            return None;
        }
        let aspect = self.width as f32 / self.height as f32;
        let px = d.dot(self.right) / z / (self.tan_half * aspect);
        let py = d.dot(self.up) / z / self.tan_half;
        Some((
            (px + 1.0) * 0.5 * self.width as f32 - 0.5,
            (1.0 - py) * 0.5 * self.height as f32 - 0.5,
            z,
        ))
    }
}

/// Blinn–Phong with a head light (light at the eye): ambient, diffuse and a
/// specular lobe; `n` is turned toward the viewer (two-sided lighting).
#[inline]
pub fn shade(base: Vec3, n: Vec3, view_dir: Vec3) -> Vec3 {
    let v = -view_dir;
    let n = if n.dot(v) < 0.0 { -n } else { n };
    let ndl = n.dot(v).max(0.0);
    // head light: the half vector is the view vector
    let spec = ndl.powi(32) * 0.25;
    base * (0.12 + 0.78 * ndl) + Vec3::splat(spec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_inverts_ray() {
        let cam = Camera::framing(
            Vec3::splat(-1.0),
            Vec3::splat(1.0),
            &View {
                azimuth: 30.0,
                ..View::default()
            },
            640,
            480,
        );
        let d = cam.ray_dir(100.0, 300.0);
        let p = cam.eye + d * 2.5;
        let (x, y, z) = cam.project(p).unwrap();
        assert!((x - 100.0).abs() < 1e-3 && (y - 300.0).abs() < 1e-3 && (z - 2.5).abs() < 1e-4);
        // the centre is in the middle of the image
        let (x, y, _) = cam.project(Vec3::ZERO).unwrap();
        assert!((x - 319.5).abs() < 1e-3 && (y - 239.5).abs() < 1e-3);
    }
}
