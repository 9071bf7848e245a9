//! The hole-free selection (paper §2.3.2): the greedy discard loop over the
//! points not yet covered.
use super::{make_splat, Fit, FitScratch};
use crate::pipeline::Progress;
use crate::select::select_grown_batched;
use crate::splat::Splat;

impl Fit<'_> {
    /// Hole-free selection with quality s (paper §2.3.2).
    pub(super) fn select_hole_free(&self, quality: f64, progress: &dyn Progress) -> HoleFreeSet {
        progress.start("select", 0);
        self.select_hole_free_over(quality, vec![false; self.cloud.len()])
    }

    /// The hole-free selection over the points not yet `covered`.
    pub(super) fn select_hole_free_over(&self, quality: f64, covered: Vec<bool>) -> HoleFreeSet {
        let k_wide = self.wide_support(quality);
        let pos = &self.cloud.positions;
        let batch = BATCH_PER_THREAD * rayon::current_num_threads();
        let chosen = select_grown_batched(
            pos,
            self.discard_normals(),
            &self.index,
            self.cfg.seed,
            covered,
            batch,
            |scratch: &mut FitScratch, i| {
                let f = self.splat_at_memo(i, k_wide, scratch)?;
                Some((f.frame, f.h, f.poly, quality * f.h, (f.color, f.halved)))
            },
        );
        let lowered = chosen
            .iter()
            .filter(|(s, _)| s.poly.degree < self.cfg.degree)
            .count();
        let halved = chosen.iter().filter(|(_, (_, d))| *d).count();
        let splats = chosen
            .iter()
            .map(|(s, (c, _))| {
                let r = s.radius + self.local_spacing(s.index);
                make_splat(&s.frame, s.h, r, &s.poly, *c)
            })
            .collect();
        HoleFreeSet {
            splats,
            lowered,
            halved,
        }
    }
}

/// A hole-free selection's discs, and what it took.
pub(super) struct HoleFreeSet {
    pub(super) splats: Vec<Splat>,
    /// fitted at a lower degree than asked
    pub(super) lowered: usize,
    /// fitted over a support that detail halved
    pub(super) halved: usize,
}

/// Points fitted ahead per worker thread by the greedy selections
/// ([`select_grown_batched`]; 2, 4 and 8 measured on the bunny's error
/// bound: 0.36, 0.30 and 0.31 s of selection on 2 threads).
pub(super) const BATCH_PER_THREAD: usize = 4;
