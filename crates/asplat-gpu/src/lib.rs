//! # asplat-gpu: algebraic splats ray traced on the GPU (wgpu)
//!
//! The paper's renderer (§3–4, SPEC §5) on the GPU: each splat is an
//! instanced screen quad whose fragments ray-trace the patch with the same
//! closed-form and bracketed roots as the CPU renderer; pass 1 writes the
//! depth pushed back by δ, pass 2 adds (αC, α) and α·n into float targets
//! under that depth, a final pass normalises and lights. Camera, packing,
//! δ, blending and shading are the CPU renderer's ([`asplat_render`]), so
//! the two agree pixel for pixel up to f32 rounding.
//!
//! * [`context`]: adapter and device (lavapipe works where no GPU is);
//! * [`pipelines`]: the shader module (`shaders/*.wgsl`), layouts, splat
//!   storage and the passes' pipelines, built once per model;
//! * [`renderer`]: the passes, headless frames and window frames;
//! * [`backend`]: [`asplat_render::Backend`] for the GPU renderer.

pub mod backend;
pub mod context;
pub mod pipelines;
pub mod renderer;

pub use backend::{open_backend, BackendChoice, Device};
pub use context::{AdapterChoice, GpuContext};
pub use renderer::{GpuFrame, GpuRenderer, Overlays};

/// What can go wrong on the GPU path.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No usable adapter.
    #[error("no GPU adapter: {0}")]
    NoAdapter(String),
    /// The device failed (creation, a lost device, a readback).
    #[error("GPU device: {0}")]
    Device(String),
}
