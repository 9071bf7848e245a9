//! What every back end takes: the rendering options.
use glam::Vec3;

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
