//! Stage 3, the selection (paper §2.3.2–2.3.3): one of the selections, then the
//! clip lines, gathered into the fit's output.
use super::budget::Picked;
use super::{Cleanup, Fit, Trim};
use crate::error::CoreError;
use crate::pipeline::{FitOutput, Progress, Selection};
use crate::splat::SplatSet;
use std::time::Instant;

impl Fit<'_> {
    /// Frees the neighbour table before the selection, which needs of it
    /// only what is taken here: the discard normals; a support of k_normal asks the kd-tree instead
    /// (the same neighbours but at exact distance ties, which it may order
    /// or cut otherwise: the stereo mug's quantised depth kept 11,003
    /// splats, not 11,004).
    /// The table was a quarter of an aerial scan's peak memory, held
    /// through the selection for nothing else.
    pub(super) fn drop_neighbor_table(&mut self) {
        // every point of `--all` is fitted over its own row: the table is
        // what its supports read
        if self.cfg.selection != Selection::All {
            self.discard_normals();
            self.knn = Vec::new();
        }
    }

    /// Stage 3: the selection, and the polynomials of the chosen points.
    pub fn select(mut self, progress: &dyn Progress) -> Result<FitOutput, CoreError> {
        let t2 = Instant::now();
        self.drop_neighbor_table();
        let picked = match self.cfg.selection {
            Selection::HoleFree { quality } => {
                let mut set = self.select_hole_free(quality, progress);
                let repair = |cov| self.select_hole_free_over(quality, cov).splats;
                let ct =
                    self.trim_and_repair(&mut set.splats, Some(&repair), Trim::hole_free(quality));
                Picked::plain(set.splats, set.lowered, None, ct)
            }
            Selection::ErrorBound { tolerance } => {
                progress.start("select", 0);
                let (lo, hi) = self.cloud.bbox();
                let tol = tolerance * (hi - lo).length() as f64;
                let (run, ct) = self.error_bound_repaired(tol);
                Picked {
                    pruned: run.pruned,
                    over: Some(run.over),
                    ..Picked::plain(run.splats, run.lowered, None, ct)
                }
            }
            Selection::HoleFreeAtMost(m) | Selection::ErrorBoundAtMost(m) => self
                .select_at_most(m, None, progress)
                .and_then(|p| self.keep_within(m, p, progress))
                .ok_or(CoreError::NoBudgetSet(m))?,
            Selection::All => {
                let (s, l) = self.select_all(progress);
                Picked::plain(s, l, None, Cleanup::default())
            }
            Selection::Count(m) => {
                let (s, l, lop, ct) = self.select_count_clamped(m, progress);
                Picked::plain(s, l, Some(lop), ct)
            }
        };
        // the clip lines change no count: set once on the final discs, not
        // in every trial of a budget search (`--bytes`: 3–8 selections;
        // there `Fit::keep_within` set them, on the sets it counts)
        let mut picked = picked;
        if !matches!(
            self.cfg.selection,
            Selection::All | Selection::HoleFreeAtMost(_) | Selection::ErrorBoundAtMost(_)
        ) {
            self.clip_picked(&mut picked);
        }
        let Picked {
            splats,
            lowered,
            lop,
            cleanup:
                Cleanup {
                    trimmed,
                    pruned: cover_pruned,
                },
            chosen: chosen_quality,
            pruned,
            over,
            fell_back,
            spare: _,
            clipped: _,
        } = picked;
        let pruned = pruned + cover_pruned;
        self.times.select = t2.elapsed().as_secs_f64();
        let n = self.cloud.len();
        if splats.is_empty() {
            return Err(CoreError::NoSplats(n));
        }
        let (lop_iterations, lop_points, lop_seconds) = match lop {
            Some(l) => (Some(l.iterations), Some(l.points), Some(l.seconds)),
            None => (None, None, None),
        };
        Ok(FitOutput {
            splats: SplatSet {
                degree: self.cfg.degree,
                splats,
                has_color: self.cloud.colors.is_some(),
                source_bbox: None,
                sensors: Vec::new(),
            },
            times: self.times,
            spacing: self.spacing,
            degenerate: self.degenerate,
            lowered_degree: lowered,
            lop_iterations,
            lop_points,
            lop_seconds,
            outliers: 0,
            stray_vertices: 0,
            kept: None,
            trimmed,
            chosen_quality,
            pruned,
            over_tolerance: over,
            budget_by_quality: fell_back,
            budget_selections: matches!(
                self.cfg.selection,
                Selection::HoleFreeAtMost(_) | Selection::ErrorBoundAtMost(_)
            )
            .then(|| self.trials.load(std::sync::atomic::Ordering::Relaxed)),
        })
    }
}
