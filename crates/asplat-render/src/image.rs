//! What every back end gives: a frame (colour, depth, normals) and its counters.
use glam::Vec3;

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

/// Writes a lit colour in [0, 1] as RGB8 into `px`, rounded; every channel
/// at least 1, so surface is never the (0, 0, 0) of the background.
#[inline]
pub fn write_rgb8(px: &mut [u8], col: Vec3) {
    for k in 0..3 {
        px[k] = ((col[k].clamp(0.0, 1.0) * 255.0 + 0.5) as u8).max(1);
    }
}
