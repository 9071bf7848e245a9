//! The [`Backend`] trait: what the CLI, the evaluation and the viewer ask
//! of a splat renderer, whichever device it runs on. The CPU tracer
//! ([`crate::SplatRenderer`]) implements it here; the GPU renderer in
//! `asplat-gpu`.
use crate::camera::Camera;
use crate::config::RenderConfig;
use crate::cpu::SplatRenderer;
use crate::image::{FrameStats, Image};
use std::time::Instant;

/// A back end's failure (a lost device, a failed readback), as one line.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct BackendError(pub String);

/// What one timed frame cost.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TimedFrame {
    /// Wall-clock milliseconds, until the frame was complete.
    pub wall_ms: f64,
    /// Device milliseconds (GPU timestamp queries), where there are any.
    pub gpu_ms: Option<f64>,
    /// Ray–splat counters (CPU only; zero on the GPU, which has none).
    pub stats: FrameStats,
}

/// A renderer of one splat set.
pub trait Backend {
    /// `"cpu"` or `"gpu"`.
    fn name(&self) -> &'static str;
    /// The device, in words (None for the CPU).
    fn adapter(&self) -> Option<String> {
        None
    }
    /// Number of splats.
    fn len(&self) -> usize;
    /// True when there are no splats.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Polynomial degree of the splats.
    fn degree(&self) -> usize;
    /// The δ of pass 1 for `cam` under `cfg`.
    fn delta(&self, cam: &Camera, cfg: &RenderConfig) -> f32;
    /// Renders one frame into `img`. Colour always; depth and normals as
    /// asked (a GPU back end reads them back only then; the CPU always has
    /// them). Counters where the back end keeps them.
    fn render(
        &mut self,
        cam: &Camera,
        cfg: &RenderConfig,
        img: &mut Image,
        depth: bool,
        normals: bool,
    ) -> Result<FrameStats, BackendError>;
    /// Renders one frame for timing: complete on the device, not read
    /// back (the CPU draws into `img`).
    fn time_frame(
        &mut self,
        cam: &Camera,
        cfg: &RenderConfig,
        img: &mut Image,
    ) -> Result<TimedFrame, BackendError>;
}

impl Backend for SplatRenderer {
    fn name(&self) -> &'static str {
        "cpu"
    }
    fn len(&self) -> usize {
        self.scene().len()
    }
    fn degree(&self) -> usize {
        self.scene().degree
    }
    fn delta(&self, cam: &Camera, cfg: &RenderConfig) -> f32 {
        self.scene().delta(cam, cfg)
    }
    fn render(
        &mut self,
        cam: &Camera,
        cfg: &RenderConfig,
        img: &mut Image,
        _depth: bool,
        _normals: bool,
    ) -> Result<FrameStats, BackendError> {
        Ok(SplatRenderer::render(self, cam, cfg, img))
    }
    fn time_frame(
        &mut self,
        cam: &Camera,
        cfg: &RenderConfig,
        img: &mut Image,
    ) -> Result<TimedFrame, BackendError> {
        let t = Instant::now();
        let stats = SplatRenderer::render(self, cam, cfg, img);
        Ok(TimedFrame {
            wall_ms: t.elapsed().as_secs_f64() * 1e3,
            gpu_ms: None,
            stats,
        })
    }
}
