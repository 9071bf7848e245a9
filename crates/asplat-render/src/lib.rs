//! # asplat-render: pictures of algebraic splats on the CPU
//!
//! * [`camera`]: the pinhole camera and shading every back end shares;
//! * [`roots`]: closed-form real roots of degree 1–4 (paper §3);
//! * [`splats`]: the two-pass blended ray tracer (paper §3, SPEC §5);
//! * [`mesh`]: the z-buffered triangle reference renderer;
//! * [`compare`]: PSNR, SSIM and hole fraction.
#![warn(missing_docs)]

pub mod camera;
pub mod compare;
pub mod mesh;
pub mod roots;
pub mod splats;

pub use camera::{Camera, UpAxis, View};
pub use splats::{
    auto_delta, pack_splats, FrameStats, Image, PackedSplat, RenderConfig, SplatRenderer,
};
