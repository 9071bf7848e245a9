//! The CPU ray tracer of algebraic splats (paper §3, SPEC §5).
//!
//! * [`setup`]: each splat's local ray, screen box and per-row bound, once
//!   per frame;
//! * [`scalar`]: one ray against one splat, exactly (the oracle);
//! * [`simd`]: eight rays against one splat at once;
//! * [`band`]: passes 1, 2 and the final pass over one band of rows.
//!
//! Splats are binned into 16-pixel bands of rows, sorted front to back in
//! each (hits behind the nearest one found so far are then dismissed
//! before their roots are solved); bands run in parallel (rayon) and each
//! writes its own rows, so the result is the same bit for bit whatever the
//! number of threads. Buffers are kept between frames.
mod band;
mod scalar;
mod setup;
mod simd;

pub use band::BAND;
pub use scalar::{intersect_local, intersect_local_before, LocalHit, NO_CLIP};
pub use simd::{cubic8, quadric8};

use crate::camera::Camera;
use crate::config::RenderConfig;
use crate::image::{FrameStats, Image};
use crate::scene::PackedScene;
use asplat_core::SplatSet;
use band::{BandRows, BandWork, FrameInputs};
use glam::Vec3;
use rayon::prelude::*;
use setup::{PixelGrid, Prep};

/// The CPU splat renderer; keeps its buffers between frames.
pub struct SplatRenderer {
    scene: PackedScene,
    prep: Vec<Prep>,
    bins: Vec<Vec<u32>>,
    work: Vec<BandWork>,
    last_target: (usize, u32, u32),
}

impl SplatRenderer {
    /// Prepares `set` for rendering.
    pub fn new(set: &SplatSet) -> Self {
        Self::from_scene(PackedScene::new(set))
    }

    /// Renders an already packed scene.
    pub fn from_scene(scene: PackedScene) -> Self {
        Self {
            scene,
            prep: Vec::new(),
            bins: Vec::new(),
            work: Vec::new(),
            last_target: (0, 0, 0),
        }
    }

    /// The packed scene.
    pub fn scene(&self) -> &PackedScene {
        &self.scene
    }

    /// Number of splats.
    pub fn len(&self) -> usize {
        self.scene.len()
    }

    /// True when there are no splats.
    pub fn is_empty(&self) -> bool {
        self.scene.is_empty()
    }

    /// The δ used for `cam` under `cfg`.
    pub fn delta(&self, cam: &Camera, cfg: &RenderConfig) -> f32 {
        self.scene.delta(cam, cfg)
    }

    /// Renders one frame into `img` (resized as needed).
    pub fn render(&mut self, cam: &Camera, cfg: &RenderConfig, img: &mut Image) -> FrameStats {
        self.claim(cam, img);
        let nb = (cam.height as usize).div_ceil(BAND);
        self.work.resize_with(nb, BandWork::fresh);
        self.prepare(cam, cfg);
        self.bin(nb);
        let f = FrameInputs {
            cam,
            scene: &self.scene,
            prep: &self.prep,
            delta: self.scene.delta(cam, cfg),
            inv_s2: 1.0 / (cfg.blend_width * cfg.blend_width),
            blend: cfg.blend,
            base: cfg.base_color,
        };
        let w = cam.width as usize;
        let bins = &self.bins;
        img.rgb
            .par_chunks_mut(3 * w * BAND)
            .zip(img.depth.par_chunks_mut(w * BAND))
            .zip(img.normal.par_chunks_mut(w * BAND))
            .zip(self.work.par_iter_mut())
            .enumerate()
            .for_each(|(band, (((rgb, depth), normal), work))| {
                let out = BandRows { rgb, depth, normal };
                work.trace(&f, band, &bins[band], out);
            });
        let mut st = FrameStats::default();
        for wk in &self.work[..nb] {
            st.tests += wk.tests;
            st.hits += wk.nhits;
        }
        st.covered_pixels = img.covered() as u64;
        st
    }

    /// Sizes `img` for `cam`. Each band clears only the columns it drew
    /// last time, which holds only if `img` is the image this renderer drew
    /// last: otherwise everything is cleared.
    fn claim(&mut self, cam: &Camera, img: &mut Image) {
        if img.width != cam.width || img.height != cam.height {
            *img = Image::new(cam.width, cam.height);
        }
        let target = (img.rgb.as_ptr() as usize, img.width, img.height);
        if self.last_target != target {
            img.rgb.fill(0);
            img.depth.fill(f32::INFINITY);
            img.normal.fill(Vec3::ZERO);
            for wk in &mut self.work {
                wk.prev_cols = (1, 0);
            }
            self.last_target = target;
        }
    }

    /// The per-frame set-up of every splat, in parallel.
    fn prepare(&mut self, cam: &Camera, cfg: &RenderConfig) {
        let grid = PixelGrid::new(cam);
        let cull = cfg.cull_back;
        self.prep.resize(self.scene.len(), Prep::default());
        self.prep
            .par_iter_mut()
            .zip(self.scene.splats.par_iter())
            .for_each(|(pr, s)| *pr = Prep::new(s, cam, &grid, cull));
    }

    /// Bins the splats into `nb` bands of rows, each sorted front to back.
    fn bin(&mut self, nb: usize) {
        self.bins.resize_with(nb, Vec::new);
        for b in &mut self.bins {
            b.clear();
        }
        for (i, pr) in self.prep.iter().enumerate() {
            if pr.is_culled() {
                continue;
            }
            for b in (pr.y0 as usize / BAND)..=(pr.y1 as usize / BAND) {
                self.bins[b].push(i as u32);
            }
        }
        let prep = &self.prep;
        self.bins.par_iter_mut().for_each(|b| {
            b.sort_unstable_by(|&i, &j| {
                prep[i as usize]
                    .depth
                    .total_cmp(&prep[j as usize].depth)
                    .then(i.cmp(&j))
            })
        });
    }
}
