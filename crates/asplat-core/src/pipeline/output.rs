//! What a fit returns: the splats, the stage timings and the counts of what each stage did.
use crate::frame::Frame;
use crate::splat::SplatSet;
use glam::Vec3;

/// Seconds spent in each stage.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimes {
    /// The outlier filter.
    pub outliers: f64,
    /// k-nearest-neighbour queries.
    pub neighbors: f64,
    /// Planes, orientation, polynomials.
    pub fit: f64,
    /// Selection (hole-free greedy or LOP iterations).
    pub select: f64,
}

/// What [`fit_cloud`] returns.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOutput {
    /// The splats.
    pub splats: SplatSet,
    /// Stage timings.
    pub times: StageTimes,
    /// Mean nearest-neighbour spacing of the input.
    pub spacing: f64,
    /// Points whose neighbourhood was degenerate (no plane).
    pub degenerate: usize,
    /// Splats whose degree fell back below the one asked for.
    pub lowered_degree: usize,
    /// LOP iterations (count selection only).
    pub lop_iterations: Option<usize>,
    /// The LOP points D before the splat fit (count selection only).
    pub lop_points: Option<Vec<Vec3>>,
    /// Seconds of the LOP iterations alone (count selection only).
    pub lop_seconds: Option<f64>,
    /// Points dropped as strays by the outlier filter.
    pub outliers: usize,
    /// A mesh's stray vertices, left out of the fit
    /// ([`stray_vertices`]).
    pub stray_vertices: usize,
    /// The input points the fit kept (indices; None: all of them).
    pub kept: Option<Vec<u32>>,
    /// Discs shrunk because they stood past the data ([`OVERHANG_SPACINGS`]).
    pub trimmed: usize,
    /// The quality factor s a [`Selection::HoleFreeAtMost`] search chose
    /// (the tolerance E, relative, for [`Selection::ErrorBoundAtMost`]).
    pub chosen_quality: Option<f64>,
    /// Splats the global pass removed as redundant (the error-bound
    /// selection's over the points each represents; the hole-free
    /// selection's over its final discs, `Fit::prune_covered`).
    pub pruned: usize,
    /// The error-bound selection's splats whose two-sided error stayed
    /// above the tolerance even at the smallest disc (kept, so that their
    /// points stay covered); None for the other selections.
    pub over_tolerance: Option<usize>,
    /// A [`Selection::ErrorBoundAtMost`] budget that no tolerance met was
    /// met by the quality factor's search ([`Selection::HoleFreeAtMost`]);
    /// `chosen_quality` is then its s.
    pub budget_by_quality: bool,
    /// The selections a budget search ran (the hole-free or error-bound
    /// trials, none for LOP's own run); None for the other selections.
    pub budget_selections: Option<usize>,
}

/// Per-point plane fits, compact: normal, offset of o along n, h.
pub struct PointFrames {
    /// Oriented unit normals (zero where degenerate).
    pub normals: Vec<Vec3>,
    /// o = p − n · offset.
    pub offsets: Vec<f32>,
    /// Local feature size (0 where degenerate).
    pub h: Vec<f32>,
}

impl PointFrames {
    /// Frame and h of point i, if its neighbourhood was not degenerate.
    pub fn get(&self, positions: &[Vec3], i: usize) -> Option<(Frame, f64)> {
        let h = self.h[i];
        if h <= 0.0 {
            return None;
        }
        let n = self.normals[i].as_dvec3();
        let o = positions[i].as_dvec3() - n * self.offsets[i] as f64;
        Some((Frame::from_normal(o, n), h as f64))
    }
}
