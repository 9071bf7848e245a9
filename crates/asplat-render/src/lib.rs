//! # asplat-render: pictures of algebraic splats
//!
//! What every back end shares:
//! * [`camera`]: the pinhole camera and shading;
//! * [`config`]: the rendering options ([`RenderConfig`]);
//! * [`image`]: a frame ([`Image`]) and its counters ([`FrameStats`]);
//! * [`scene`]: splats packed for tracing ([`PackedScene`]) and δ;
//! * [`ray_poly`]: the stable quadratic, eq. (5) along a ray, ∇g (the
//!   WGSL shaders mirror these by name);
//! * [`backend`]: the [`Backend`] trait the CPU and GPU renderers share.
//!
//! The CPU back end and the references:
//! * [`cpu`]: the two-pass blended ray tracer (paper §3, SPEC §5);
//! * [`roots`]: real roots of degree 1–4 (paper §3);
//! * [`mesh`]: the z-buffered triangle reference renderer;
//! * [`compare`]: PSNR, SSIM and hole fraction.

pub mod backend;
pub mod camera;
pub mod compare;
pub mod config;
pub mod cpu;
pub mod image;
pub mod mesh;
pub mod ray_poly;
pub mod roots;
pub mod scene;

pub use backend::{Backend, BackendError, TimedFrame};
pub use camera::{Camera, UpAxis, View};
pub use config::RenderConfig;
pub use cpu::SplatRenderer;
pub use image::{FrameStats, Image};
pub use scene::{auto_delta, pack_splats, PackedScene, PackedSplat};
