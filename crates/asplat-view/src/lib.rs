//! # asplat-view: the interactive viewer
//!
//! A winit window drawn by [`asplat_gpu`]'s renderer with an egui panel:
//! orbit (left drag), pan (right or middle drag, or shift + left), zoom
//! (wheel), reset (R); blending, outlines and normals switches, δ and blend
//! width sliders; fps, frame time, splat count and degree; a screenshot key
//! (S or F12); files open from the command line or by drag and drop, in a
//! background thread (a point cloud or mesh is fitted first, with a
//! progress bar in the panel).
//!
//! * [`camera`]: the orbit camera over [`asplat_render::View`];
//! * [`app`]: the window, its events and the panel.

pub mod app;
pub mod camera;

pub use app::{run, Loader, ViewerOptions};
