//! The GPU renderer as an [`asplat_render::Backend`], and the one place
//! that picks a back end (CPU, GPU, or a hardware GPU when there is one).
use crate::context::{AdapterChoice, GpuContext};
use crate::renderer::GpuRenderer;
use crate::GpuError;
use asplat_core::SplatSet;
use asplat_render::{
    Backend, BackendError, Camera, FrameStats, Image, RenderConfig, SplatRenderer, TimedFrame,
};
use std::sync::Arc;

impl From<GpuError> for BackendError {
    fn from(e: GpuError) -> Self {
        BackendError(e.to_string())
    }
}

impl Backend for GpuRenderer {
    fn name(&self) -> &'static str {
        "gpu"
    }
    fn adapter(&self) -> Option<String> {
        Some(self.context().describe())
    }
    fn len(&self) -> usize {
        GpuRenderer::len(self)
    }
    fn degree(&self) -> usize {
        GpuRenderer::degree(self)
    }
    fn delta(&self, cam: &Camera, cfg: &RenderConfig) -> f32 {
        GpuRenderer::delta(self, cam, cfg)
    }
    fn render(
        &mut self,
        cam: &Camera,
        cfg: &RenderConfig,
        img: &mut Image,
        depth: bool,
        normals: bool,
    ) -> Result<FrameStats, BackendError> {
        GpuRenderer::render(self, cam, cfg)?;
        self.read_image(cam, cfg, img, depth, normals)?;
        Ok(FrameStats {
            covered_pixels: img.covered() as u64,
            ..FrameStats::default()
        })
    }
    fn time_frame(
        &mut self,
        cam: &Camera,
        cfg: &RenderConfig,
        _img: &mut Image,
    ) -> Result<TimedFrame, BackendError> {
        let f = GpuRenderer::render(self, cam, cfg)?;
        Ok(TimedFrame {
            wall_ms: f.wall_ms,
            gpu_ms: f.gpu_ms,
            stats: FrameStats::default(),
        })
    }
}

/// Which back end draws splats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackendChoice {
    /// The CPU ray tracer.
    Cpu,
    /// The wgpu ray tracer on any adapter (lavapipe included).
    Gpu,
    /// A hardware GPU if there is one, else the CPU (never lavapipe).
    Auto,
}

/// The device a [`BackendChoice`] resolves to, opened once and shared by
/// every model drawn (eval and bench draw many).
#[derive(Clone)]
pub struct Device(Option<Arc<GpuContext>>);

impl Device {
    /// Opens the device `choice` asks for; `Auto` without a hardware GPU
    /// and `Cpu` give the CPU.
    pub fn open(choice: BackendChoice) -> Result<Self, GpuError> {
        let adapter = match choice {
            BackendChoice::Cpu => return Ok(Self(None)),
            BackendChoice::Gpu => AdapterChoice::Any,
            BackendChoice::Auto => AdapterChoice::Hardware,
        };
        match GpuContext::new(adapter) {
            Ok(ctx) => Ok(Self(Some(Arc::new(ctx)))),
            Err(_) if choice == BackendChoice::Auto => Ok(Self(None)),
            Err(e) => Err(e),
        }
    }

    /// The GPU context, if this is a GPU.
    pub fn gpu(&self) -> Option<&Arc<GpuContext>> {
        self.0.as_ref()
    }

    /// A renderer of `set` on this device.
    pub fn backend(&self, set: &SplatSet) -> Result<Box<dyn Backend>, GpuError> {
        Ok(match &self.0 {
            Some(ctx) => Box::new(GpuRenderer::new(ctx.clone(), set)?),
            None => Box::new(SplatRenderer::new(set)),
        })
    }
}

/// A renderer of `set` on the device `choice` asks for.
pub fn open_backend(choice: BackendChoice, set: &SplatSet) -> Result<Box<dyn Backend>, GpuError> {
    Device::open(choice)?.backend(set)
}
