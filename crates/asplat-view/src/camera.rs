//! The orbit camera: azimuth / elevation / distance around the model's
//! centre plus a pan offset, mapped onto the renderers' shared
//! [`View`] and [`Camera::framing`].
use asplat_render::{Camera, UpAxis, View};
use glam::Vec3;

/// Orbit state for one model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orbit {
    /// The model's bounding box.
    pub bbox: (Vec3, Vec3),
    /// Azimuth, elevation, fov, distance and up, as the CLI's views.
    pub view: View,
    /// Distance in bounding radii (the framing one at reset).
    pub distance: f32,
    /// World offset of the point looked at from the box centre.
    pub pan: Vec3,
}

impl Orbit {
    /// The default view of `bbox` (as `asplat render`'s).
    pub fn new(bbox: (Vec3, Vec3), up: UpAxis) -> Self {
        let view = View {
            up,
            ..View::default()
        };
        // the distance that just fits the bounding sphere (Camera::framing)
        let distance = 1.05 / (view.fov.to_radians() * 0.5).sin();
        Self {
            bbox,
            view,
            distance,
            pan: Vec3::ZERO,
        }
    }

    /// Back to the default view.
    pub fn reset(&mut self) {
        *self = Self::new(self.bbox, self.view.up);
    }

    /// The camera for a `w` × `h` picture.
    pub fn camera(&self, w: u32, h: u32) -> Camera {
        let view = View {
            distance: Some(self.distance),
            ..self.view
        };
        Camera::framing(
            self.bbox.0 + self.pan,
            self.bbox.1 + self.pan,
            &view,
            w.max(1),
            h.max(1),
        )
    }

    /// Turns by a drag of (dx, dy) pixels.
    pub fn rotate(&mut self, dx: f32, dy: f32) {
        self.view.azimuth = (self.view.azimuth - dx * 0.4).rem_euclid(360.0);
        self.view.elevation = (self.view.elevation + dy * 0.4).clamp(-89.0, 89.0);
    }

    /// Moves the looked-at point by a drag of (dx, dy) pixels of a window
    /// `h` pixels high, so the model follows the cursor.
    pub fn pan_by(&mut self, dx: f32, dy: f32, w: u32, h: u32) {
        let cam = self.camera(w, h);
        let radius = (self.bbox.1 - self.bbox.0).length() * 0.5;
        let world_per_px = 2.0 * self.distance * radius * cam.tan_half / h.max(1) as f32;
        self.pan += (-cam.right * dx + cam.up * dy) * world_per_px;
    }

    /// Zooms by `steps` wheel notches (positive = closer).
    pub fn zoom(&mut self, steps: f32) {
        self.distance = (self.distance * 0.9f32.powf(steps)).clamp(0.05, 200.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reset_view_is_the_cli_default_framing() {
        let bb = (Vec3::new(-1.0, -2.0, -0.5), Vec3::new(3.0, 1.0, 0.5));
        let o = Orbit::new(bb, UpAxis::Y);
        let a = o.camera(640, 480);
        let b = Camera::framing(bb.0, bb.1, &View::default(), 640, 480);
        assert!((a.eye - b.eye).length() < 1e-4 * b.eye.length().max(1.0));
        assert!((a.forward - b.forward).length() < 1e-6);
    }

    #[test]
    fn panning_moves_the_centre_with_the_cursor() {
        let bb = (Vec3::splat(-1.0), Vec3::splat(1.0));
        let mut o = Orbit::new(bb, UpAxis::Y);
        let before = o.camera(400, 400).project(Vec3::ZERO).unwrap();
        o.pan_by(40.0, -25.0, 400, 400);
        let after = o.camera(400, 400).project(Vec3::ZERO).unwrap();
        // the centre (at the focus depth) moved by the drag
        assert!(
            (after.0 - before.0 - 40.0).abs() < 0.5,
            "{before:?} {after:?}"
        );
        assert!(
            (after.1 - before.1 + 25.0).abs() < 0.5,
            "{before:?} {after:?}"
        );
    }

    #[test]
    fn rotation_and_zoom_stay_in_range() {
        let mut o = Orbit::new((Vec3::splat(-1.0), Vec3::splat(1.0)), UpAxis::Z);
        o.rotate(10_000.0, 10_000.0);
        assert!((0.0..360.0).contains(&o.view.azimuth));
        assert_eq!(o.view.elevation, 89.0);
        for _ in 0..1000 {
            o.zoom(1.0);
        }
        assert_eq!(o.distance, 0.05);
        o.reset();
        assert_eq!(o.view.elevation, 15.0);
    }
}
