//! What `render` draws: splats on a [`Backend`] (CPU or GPU), or a mesh by
//! the reference renderer.
use super::fitting::fit_default;
use super::reference::surfel_reference;
use super::{time_frames, timed, FrameTimes};
use crate::input;
use anyhow::{bail, Result};
use asplat_gpu::{BackendChoice, Device};
use asplat_io::Loaded;
use asplat_render::mesh::{render_mesh, vertex_normals};
use asplat_render::{Backend, Camera, FrameStats, Image, RenderConfig};
use glam::Vec3;

/// What is drawn.
pub enum Scene {
    /// Splats, ray traced.
    Splats(Box<dyn Backend>),
    /// A triangle mesh.
    Mesh {
        /// vertices
        pos: Vec<Vec3>,
        /// smooth normals
        normals: Vec<Vec3>,
        /// triangles
        faces: Vec<[u32; 3]>,
    },
}

/// Where a loaded input puts the camera: the box to frame and the
/// sensors its source recorded (a cloud's own, or those a splat file kept).
#[derive(Debug, Clone, Default)]
pub struct Framing {
    /// The box to frame.
    pub bbox: (Vec3, Vec3),
    /// Sensor positions, for `--from-sensor`.
    pub sensors: Vec<Vec3>,
}

impl Framing {
    /// The framing of a loaded file.
    pub fn of(loaded: &Loaded) -> Self {
        match loaded {
            Loaded::Points(c) => Self {
                bbox: c.bbox(),
                sensors: c.sensors.clone(),
            },
            Loaded::Splats(s) => Self {
                bbox: s.frame_bbox(),
                sensors: s.sensors.clone(),
            },
        }
    }
}

impl Scene {
    /// Loads INPUT: a splat file as it is; a cloud fitted with the defaults
    /// (or, with `reference`, its mesh or surfels). Also returns where to
    /// put the camera.
    pub fn load(spec: &str, reference: bool, choice: BackendChoice) -> Result<(Scene, Framing)> {
        let i = input::load(spec)?;
        let bb = Framing::of(&i.loaded);
        let set = match i.loaded {
            Loaded::Splats(set) => {
                if reference {
                    bail!("{spec}: is a splat file; --reference draws meshes and point clouds");
                }
                set
            }
            Loaded::Points(cloud) => {
                if reference && !cloud.faces.is_empty() {
                    let normals = vertex_normals(&cloud.positions, &cloud.faces);
                    let mesh = Scene::Mesh {
                        pos: cloud.positions,
                        normals,
                        faces: cloud.faces,
                    };
                    return Ok((mesh, bb));
                }
                if reference {
                    surfel_reference(&cloud, spec)?
                } else {
                    fit_default(&cloud, spec)?
                }
            }
        };
        let device = Device::open(choice).map_err(|e| anyhow::anyhow!("--backend gpu: {e}"))?;
        Ok((Scene::Splats(device.backend(&set)?), bb))
    }

    /// The splat back end, if splats are drawn.
    pub fn backend(&self) -> Option<&dyn Backend> {
        match self {
            Scene::Splats(b) => Some(b.as_ref()),
            Scene::Mesh { .. } => None,
        }
    }

    /// Draws one frame into `img` (depth and normals read back as asked).
    pub fn draw(
        &mut self,
        cam: &Camera,
        cfg: &RenderConfig,
        img: &mut Image,
        depth: bool,
        normals: bool,
    ) -> Result<FrameStats> {
        match self {
            Scene::Splats(b) => Ok(b.render(cam, cfg, img, depth, normals)?),
            Scene::Mesh {
                pos,
                normals,
                faces,
            } => {
                *img = render_mesh(pos, normals, faces, cam, cfg.base_color);
                Ok(FrameStats {
                    covered_pixels: img.covered() as u64,
                    ..FrameStats::default()
                })
            }
        }
    }

    /// Times `frames` frames from `cam` after a warm-up.
    pub fn time(
        &mut self,
        cam: &Camera,
        cfg: &RenderConfig,
        img: &mut Image,
        frames: usize,
    ) -> Result<FrameTimes> {
        match self {
            Scene::Splats(b) => time_frames(b.as_mut(), cam, cfg, img, frames),
            Scene::Mesh { .. } => {
                let (t, _) = timed(frames, || self.draw(cam, cfg, img, false, false));
                Ok(FrameTimes {
                    wall_ms: t.iter().map(|s| s * 1e3).collect(),
                    gpu_ms: Vec::new(),
                })
            }
        }
    }
}
