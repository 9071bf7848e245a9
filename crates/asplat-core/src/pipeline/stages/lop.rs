//! A fixed count M by LOP (paper §2.3.3), with the ring trim.
use super::{Cleanup, Fit, Trim};
use crate::pipeline::Progress;
use crate::select::{lop_project, LopConfig};
use crate::splat::Splat;
use std::time::Instant;

impl Fit<'_> {
    /// [`Fit::select_count`] with the ring trim (no repair: LOP is not
    /// hole free by construction); also the budget search's fallback.
    pub(super) fn select_count_clamped(
        &self,
        m: usize,
        progress: &dyn Progress,
    ) -> (Vec<Splat>, usize, LopRun, Cleanup) {
        let (mut s, l, lop) = self.select_count(m, progress);
        let ct = self.trim_and_repair(&mut s, None, Trim::Ring);
        (s, l, lop, ct)
    }

    /// Exactly M splats placed by LOP (paper §2.3.3).
    pub(super) fn select_count(
        &self,
        m: usize,
        progress: &dyn Progress,
    ) -> (Vec<Splat>, usize, LopRun) {
        progress.start("lop", 0);
        let lcfg = LopConfig {
            seed: self.cfg.seed,
            ..self.cfg.lop
        };
        let tl = Instant::now();
        let res = lop_project(
            &self.cloud.positions,
            Some(&self.frames.normals),
            &self.index,
            m,
            self.spacing,
            &lcfg,
        );
        let run = LopRun {
            seconds: tl.elapsed().as_secs_f64(),
            iterations: res.iterations,
            points: res.points.iter().map(|p| p.as_vec3()).collect(),
        };
        let (s, low) = crate::pipeline::lop_fit::fit_lop_splats(
            &self.cloud,
            &self.frames,
            &self.index,
            &res,
            self.cfg,
        );
        (s, low, run)
    }
}

/// What the LOP iterations gave.
pub(super) struct LopRun {
    pub(super) seconds: f64,
    pub(super) iterations: usize,
    pub(super) points: Vec<glam::Vec3>,
}
