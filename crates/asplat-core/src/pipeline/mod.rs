//! The whole fit (paper §2.3): a point cloud in, a [`SplatSet`] out.
//!
//! [`fit_cloud`] runs the stages of [`stages::Fit`] in order, each timed:
//! 1. **neighbors**: the k nearest neighbours of every point (one bulk
//!    grid query, [`crate::neighbors::all_knn`]), on a copy of the cloud in
//!    Morton order ([`order`]);
//! 2. **fit**: the MLS plane and h at every point (parallel), consistent
//!    orientation ([`crate::orient`]), and the spacing;
//! 3. **select**: hole-free (quality s), LOP (count M, [`lop_fit`]) or all
//!    points, fitting the polynomial of every point that becomes a splat.
pub mod densify;
mod lop_fit;
mod order;
pub mod orient_hint;
pub mod outliers;
pub mod stages;
pub mod stray_vertices;

pub use orient_hint::Orientation;
pub use outliers::OutlierFilter;

use crate::cloud::PointCloud;
use crate::error::CoreError;
use crate::frame::Frame;
use crate::linalg::sym3_eigen;
use crate::select::LopConfig;
use crate::splat::SplatSet;
use glam::{DVec3, Vec3};
use stages::Fit;
use std::borrow::Cow;

/// Which points become splats.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Selection {
    /// Hole-free selection with quality factor s (paper §2.3.2).
    HoleFree {
        /// Quality factor s.
        quality: f64,
    },
    /// Exactly M splats placed by LOP (paper §2.3.3).
    Count(usize),
    /// Every point is a splat (the full MLS representation), R = h.
    All,
    /// The hole-free selection with the smallest quality factor s whose
    /// splats (after the clamp, trim and repair) number at most M: the
    /// finest hole-free set for a size budget (`fit --bytes`). s is
    /// searched in log space from the hole-free law n ∝ 1/s² (at most
    /// [`BUDGET_TRIALS`] selections over one neighbour and plane stage).
    HoleFreeAtMost(usize),
    /// The fewest splats found whose two-sided error stays under
    /// `tolerance` times the bounding-box diagonal (`fit --error`): each
    /// splat grown as far as its patch stays within the tolerance of the
    /// data, then the redundant ones removed (see
    /// `stages::error_bound`).
    ErrorBound {
        /// ε relative to the diagonal.
        tolerance: f64,
    },
    /// The error-bound selection with the smallest tolerance found whose
    /// splats number at most M (`fit --bytes B --search error`): E searched
    /// as s is for [`Selection::HoleFreeAtMost`]; where no tolerance gives
    /// that few, that search, then LOP.
    ErrorBoundAtMost(usize),
}

/// Selections a [`Selection::HoleFreeAtMost`] search may run.
pub const BUDGET_TRIALS: usize = 8;

/// Parameters of [`fit_cloud`]; [`FitConfig::validate`] checks them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitConfig {
    /// Polynomial degree 1–4.
    pub degree: usize,
    /// Neighbourhood size k of each splat's MLS fit (defines h and the
    /// polynomial's support).
    pub k: usize,
    /// Neighbourhood size of the per-point normals used for orientation and
    /// for the normal-agreement test of the selection.
    pub k_normal: usize,
    /// Selection method.
    pub selection: Selection,
    /// Seed for the random choices (visiting order, LOP start).
    pub seed: u64,
    /// LOP parameters (used by [`Selection::Count`]).
    pub lop: LopConfig,
    /// Statistical outlier removal before the fit, for point clouds (a
    /// mesh's vertices are kept); None: keep every point.
    pub outliers: Option<OutlierFilter>,
    /// Where the normals' orientation comes from.
    pub orientation: Orientation,
    /// Robust (reweighted) polynomial fits ([`crate::mls::fit_poly_robust`]).
    /// Off by default: measured on the clean shared meshes it costs 0.3–1.6
    /// dB at s = 1 (it smooths detail as if it were noise) and gains 0.01σ
    /// on the simulated scans (`asplat bench --only synth-truth`).
    pub robust: bool,
    /// No splat's radius above this multiple of its neighbourhood's scale
    /// (see [`RADIUS_GUARD`]); None: no guard.
    pub radius_guard: Option<f64>,
    /// Shrink the discs that stand past the data by more than this many
    /// local spacings (plus 3σ of noise; see [`OVERHANG_SPACINGS`]); None:
    /// no trim.
    pub overhang: Option<f64>,
    /// With the trim, cut the discs that still stand past the data on one
    /// side by a clip line ([`crate::Clip`]).
    pub clip: bool,
    /// Sample a mesh's faces before the fit ([`densify`]): every face's
    /// centroid, a large face's grid.
    pub densify: bool,
    /// With [`FitConfig::densify`]: every face's centroid too, not only a
    /// large face's grid (`fit --bytes` goes without where no hole-free set
    /// of any degree is small enough with them).
    pub face_centroids: bool,
    /// What a clip line costs against the budget of
    /// [`Selection::HoleFreeAtMost`] and [`Selection::ErrorBoundAtMost`], in
    /// splats: a clip record's bytes over a splat record's (`fit --bytes`
    /// sets it from the output's layout; 0 counts splats only).
    pub clip_cost: f64,
    /// Where a budget selection places the count by LOP (paper §2.3.3).
    pub budget_lop: BudgetLop,
}

/// Where a budget selection ([`Selection::HoleFreeAtMost`],
/// [`Selection::ErrorBoundAtMost`]) places its count by LOP (paper §2.3.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BudgetLop {
    /// Never: where no hole-free (or error-bound) set is that small, the fit
    /// ends in [`CoreError::NoBudgetSet`](crate::CoreError::NoBudgetSet), so
    /// that a caller trying another degree or sampling first (`fit
    /// --bytes`) runs LOP only where it keeps its set.
    Never,
    /// Where no hole-free (or error-bound) set is that small.
    Fallback,
    /// At once, without the search: the caller's last resort, once every
    /// search it tried found no set that small (the same set as
    /// [`BudgetLop::Fallback`] after a failed search gives).
    Only,
}

/// A point of a disc's patch farther than this many local spacings (the
/// mean nearest-neighbour distance around the nearest input point), plus
/// three times the noise level, from every input point stands past the
/// data (issue 11, "no overhang": an open boundary, a thin tip). On a
/// surface sampled at spacing d a patch point lies within about 0.7 d of
/// a sample, so 1.5 spacings leaves the patch room to bridge between
/// samples and still catches a disc reaching past the last sample row.
pub const OVERHANG_SPACINGS: f64 = 1.5;

/// On a mesh the ring trim measures a patch point's distance to the
/// surface itself (exact, [`crate::mesh_distance::MeshDistance`]), and a
/// point farther than this many local spacings (plus 3σ) stands past it:
/// past an open edge, beyond a thin tip, or bulging off a coarse mesh's
/// facets. The nearest-vertex test of [`OVERHANG_SPACINGS`] lets a patch
/// stand a spacing or more off a coarse mesh (its vertices are that far
/// apart). Chosen on the default fit's worst of three views over the six
/// shared meshes (session 21, one seed; bunny, horse, igea, dragon_res3,
/// armadillo, angel): 0.25 spacing +0.68 dB on average, 0.5 +0.87, 0.75
/// +0.98 (+0.94, +1.41, +0.45, +1.73, +0.70, +0.63; splats −4 to +2.4 %),
/// 1.0 +0.78.
pub const MESH_OVERHANG_SPACINGS: f64 = 0.75;

/// After the surface trim ([`MESH_OVERHANG_SPACINGS`]) the repair counts
/// a point covered only where a patch whose cylinder holds it passes
/// within this many local spacings (plus 3σ) of it
/// ([`crate::metrics::points_on_patches`]); the cylinder alone let a
/// trimmed thin part's points stay "covered" by a larger disc whose patch
/// passes far off (the angel's data side: max 0.31 → 3.81 % of the
/// diagonal with the trim). Twice the ring trim's vertex test
/// ([`OVERHANG_SPACINGS`]). Measured on the default fit (session 22; the
/// six shared meshes' worst of three views, summed, and the largest of the
/// two-sided maxima): 0.75 spacing 212.9 dB, 1.5 213.9, 2.5 214.8, 3
/// 214.1, 6 214.2 (where the angel is already fixed) and ∞ (the cylinder)
/// 214.2 with the angel's data side at 3.81 %; armadillo's patch side max
/// 0.96, 0.81, 0.40 % at 1.5, 2.5 and 3.
pub const ON_PATCH_SPACINGS: f64 = 3.0;

/// At an open boundary (the disc's data off centre by more than
/// [`INSET_CENTROID`] of its radius) a disc's edge stands at most this
/// many local spacings past the farthest of its data in that direction
/// (about half the gap to the next sample row, which no sample of the
/// data would have there). The disc is moved inward and narrowed to reach
/// it, its inner edge kept (see `Fit::inset`).
pub const INSET_MARGIN: f64 = 0.5;

/// A disc's data whose tangential centroid lies off its centre by more
/// than this fraction of its radius mark an open boundary to inset at
/// (`Fit::inset`; a half disc's centroid: 0.42). Lower than
/// [`INTERIOR_CENTROID`] (0.15), the support's test: at 0.15 only a disc
/// reaching 0.45 R past a straight rim is seen, at 0.05 one reaching 0.2 R.
pub const INSET_CENTROID: f64 = 0.05;

/// The hole-free selection insets its discs at open boundaries (and the
/// global pass may then drop the discs that touched) only at s at least
/// this; below it the discs get the ring trim alone, as the error-bound
/// selection's do. The small discs of s < 1 overlap by about one spacing
/// and hold few points: their centroid strays off centre in a sparse
/// interior as at an edge, and an inset or the pass after it leaves gaps
/// between points that the repair, which covers points, does not see.
/// Measured with `asplat eval` (six models, degrees 1–4, worst of three
/// views, at equal bytes against the fit before the inset): up to 3.3 dB
/// lost at s = 0.5 (angel), 2.6 dB at s = 0.25 (armadillo), 0.8 dB at
/// s = 0.75 (horse), while at s ≥ 1 the fit with the inset gained (horse
/// +2.3 dB). With the gate no cell of that grid is more than 0.3 dB below
/// the fit before the inset (754e155), in the mean or the worst view.
pub const OVERHANG_MIN_QUALITY: f64 = 1.0;

/// Where the overhang trim keeps the coverage (a scan's hole-free discs at
/// s ≥ [`OVERHANG_MIN_QUALITY`]; see `stages::Fit::trim_kept`), a disc
/// grown back for a point that only its trimmed part held reaches this
/// many of the point's local spacings past it, so that it overlaps the
/// discs beyond as the selection's own do (R = s·h plus a spacing) and
/// the surface closes between the points, not only at them. Measured with
/// the coverage kept at every s (`asplat eval --quick`, worst of three
/// views, against the trim alone with its repair): at 0 spacings the
/// angel's quadrics at s = 0.5 fell 6.2 dB (holes between the points), at
/// 1 spacing 2.5 dB, at 2 0.9 dB, at 3 0.6 dB; autzen kept 8.8, 8.5 and
/// 8.4 % of its points at 1, 2 and 3, the simulated blob's max distance to
/// the truth was 2.1σ, 2.5σ and 2.5σ and its views' PSNR best at 2.
pub const KEEP_MARGIN: f64 = 2.0;

/// On a scan, a disc the hole repair adds is sized to the points it is
/// added for: it reaches each point that no other disc covers, plus this
/// many of the point's local spacings, and is never narrower than that
/// (see `stages::Fit::fit_to_claims`). The repair's points lie at rims,
/// where the first discs were trimmed and inset, a few to a disc; at its
/// full hole-free radius (the simulated blob's worst: 8.6 spacings, for
/// two points) the disc stood past the scan's edge again and its patch
/// bent away from the truth there. Measured with `asplat bench --only
/// synth-truth` against the ring trim with [`KEEP_MARGIN`] (before): blob
/// max 2.49σ → 1.90σ (at 1.5, 1 and 0.5 spacings: 2.30, 2.08 and 1.90σ),
/// every view 0.1–0.7 dB up (sphere 35.7 / 34.8 / 28.0 → 36.4 / 35.0 /
/// 28.4, blob 33.7 / 29.1 / 23.8 → 33.8 / 29.4 / 24.2); autzen 8731 →
/// 8739 splats, the mug 11001 → 11004, none uncovered. Not on a mesh's
/// vertices (keep off, as for the ring trim): there the angel's worst view
/// fell 2.2 dB (holes between its vertices that the points' coverage does
/// not see).
pub const REPAIR_MARGIN: f64 = 0.5;

/// Discs narrower than this many local spacings are not inset: a few
/// samples cannot tell an open boundary from the irregular sampling of an
/// interior (their centroid strays off centre either way), and such a
/// disc stands at most its radius past its data.
pub const INSET_MIN_SPACINGS: f64 = 2.0;

/// The hole-free selection's global pass removes a disc when every point
/// on its patch stays on the patches of this many other discs (and every
/// point it covers stays covered). One other disc is the set-cover bound
/// (Wu & Kobbelt 2004) and leaves gaps between the points that blending
/// cannot close: it took the igea's worst view from 41.65 to 37.27 dB.
/// With two (over the discs the trim, inset and repair touched), the
/// shared models' worst views moved by −0.02 to +0.03 dB with 0.3–8 %
/// fewer splats, autzen's 16 % fewer (`scripts/psnr-vs-mesh.sh`).
pub const PRUNE_OTHERS: u32 = 2;

/// Rounds of the hole repair after the trim and the clamp: every round but
/// the last insets its discs at open boundaries; the last fills what is
/// left, clamped only. On the simulated scans and the shared models the
/// uncovered points fall about threefold a round.
const REPAIR_ROUNDS: usize = 5;

/// Rings (at R·k/6) and spokes of the samples that look for overhang.
const OVERHANG_RINGS: usize = 6;
const OVERHANG_SPOKES: usize = 16;

/// The radius guard's multiple: a point whose own feature size h (of its
/// k_normal neighbours) exceeds 3× the median h of those neighbours is a
/// stray or sits at the rim of a gap; its splat's h, and so its disc and
/// discard radius, is scaled down to that bound. On an even surface the
/// ratio stays near 1 (the shared models: under 2 at 99.9 % of the points),
/// so the guard only acts where one point would otherwise stand for a far
/// larger area than its neighbours do. The discard radius shrinks with the
/// disc, so the selection stays hole free.
pub const RADIUS_GUARD: f64 = 3.0;

/// After the selection, no disc's radius exceeds this multiple of the
/// median radius of its 8 nearest splats (a guard on the stored radius,
/// where [`RADIUS_GUARD`] acts on the feature size before the selection).
pub const RADIUS_CLAMP: f64 = 4.0;

/// Default neighbourhood size of a splat's fit.
///
/// k fixes h (the mean projected distance of the k neighbours), and h fixes
/// how many input points one splat stands for: with R = s·h the hole-free
/// selection keeps about 3.5/k–4.5/k of the points at s = 1 on any model,
/// whatever its resolution or units (measured: 19 % at k = 16, 12 % at 32,
/// 6.3 % at 64, 4.3 % at 100 on the bunny, the same within a few tenths on
/// the other models). The paper reports 2.7–6.1 % kept at s = 1, i.e. one
/// splat for 16–37 input points; k = 100 is that operating point. Use a
/// smaller k (or s < 1) for more, smaller, more local splats.
pub const DEFAULT_K: usize = 100;

/// Largest weighted RMS residual of a splat's fit, as a fraction of its h,
/// before its neighbourhood is halved (see the pipeline's splat fit).
pub const ADAPT_RESIDUAL: f64 = 0.05;

/// A residual below this multiple of the cloud's noise level is noise, not
/// detail: the support is not halved for it (see [`stages::Fit`]'s noise
/// estimate). 2σ: the residual of a fit that follows the surface exactly
/// is about σ, so halving the support for anything under 2σ would chase
/// noise.
pub const NOISE_RESIDUAL: f64 = 2.0;

/// Adaptive support: a halving that takes less than this fraction off the
/// residual, from a residual within [`NOISE_RESIDUAL`] times the local
/// noise, met noise, not detail, and the support above is kept (see
/// `stages::Fit::noise_like`). Detail the support resolves leaves a
/// residual falling as h² or faster, half or less per halving; scatter
/// leaves about the same. Measured on the real scans: splats 12.8 → 11.0 %
/// (autzen_trim.las) and 9.9 → 5.5 % (the PCD mug scene), the six clean
/// models within 0.3 dB (README).
pub const HALVING_GAIN: f64 = 0.8;

/// Scatter (issue 10: foliage, a stereo camera's grain): a point of a
/// point cloud whose local noise (the median quadric residual over its
/// neighbour row) exceeds this fraction of its local spacing, and whose
/// neighbours' normals agree with its own by less than
/// [`SCATTER_COHERENCE`] (mean |n_i · n_j| over the row; a surface, noisy
/// or a thin sheet's two sides, stays near 1, random directions give ½),
/// has no normal to speak of: the hole-free discard test waives its normal
/// condition there ([`crate::select::Represents::test`] with a zero
/// normal), so a patch through a tree discards the scatter it passes
/// within τ of instead of leaving each point with a disc of its own; so
/// does the global pass's test of which points lie on a patch.
/// Not on a mesh's vertices (a surface by construction). Measured:
/// autzen_trim.las 8.50 → 7.94 % splats (7.97 with the discard test
/// alone), the PCD mug scene 5.27 → 5.26 %,
/// the simulated scans (σ = 0.5 spacing: noise, not scatter) 14 of 60 k
/// points affected; waiving it on the noise alone (0.5 spacing) touched
/// 8 k of those 60 k.
pub const SCATTER_NOISE: f64 = 0.5;

/// See [`SCATTER_NOISE`].
pub const SCATTER_COHERENCE: f64 = 0.7;

/// A neighbourhood is interior when its tangential centroid lies within
/// this fraction of its radius of the point (an open edge's half disc:
/// 0.42); only interior splats keep the support above for noise.
pub const INTERIOR_CENTROID: f64 = 0.15;

/// In the error-bound selection the adaptive support never halves below
/// this many neighbours per coefficient of the polynomial (nor below
/// k_normal): a quartic's 15 coefficients over 16 neighbours nearly
/// interpolate them and swing past them, and a disc that fails its
/// tolerance there falls back to the smallest one anyway. `--error 0.001`
/// with the floor at k_normal alone: bunny 4,510 splats at 34.43 dB
/// (worst of three views, compact file), horse 2,323 at 33.83; with this
/// floor 3,104 at 35.22 and 2,022 at 34.38. The other selections keep
/// k_normal: there the floor cost every shared model 0.2–3.4 dB at s = 1.
pub const SUPPORT_PER_COEFF: usize = 3;

/// Default neighbourhood size of the per-point normals (as PCL, CGAL and
/// Open3D use for normal estimation).
pub const DEFAULT_K_NORMAL: usize = 16;

/// Default polynomial degree: quartics. At equal bytes they beat quadrics
/// on every shared mesh model (`fit --bytes 170000`, worst of three views:
/// bunny 36.0 against 33.6 dB, horse 32.3 / 30.6, igea 35.9 / 34.1,
/// armadillo 30.3 / 24.8, angel 36.2 / 35.8, dragon 24.5 / 24.4): a quartic
/// patch follows a larger piece of surface, so fewer, larger splats carry
/// the same detail. They cost more to ray-trace (the CPU renderer: about
/// 9× a quadric set's time on the bunny at 1024²); `--degree 2` is the
/// fast choice.
pub const DEFAULT_DEGREE: usize = 4;

impl Default for FitConfig {
    fn default() -> Self {
        Self {
            degree: DEFAULT_DEGREE,
            k: DEFAULT_K,
            k_normal: DEFAULT_K_NORMAL,
            selection: Selection::HoleFree { quality: 1.0 },
            seed: 0,
            lop: LopConfig::default(),
            outliers: Some(OutlierFilter::default()),
            orientation: Orientation::Auto,
            radius_guard: Some(RADIUS_GUARD),
            overhang: Some(OVERHANG_SPACINGS),
            clip: true,
            densify: true,
            face_centroids: true,
            robust: false,
            clip_cost: 0.0,
            budget_lop: BudgetLop::Fallback,
        }
    }
}

impl FitConfig {
    /// Whether the fit of `cloud` samples its faces' centroids
    /// ([`densify`]): a mesh, with [`FitConfig::densify`] and
    /// [`FitConfig::face_centroids`].
    pub fn samples_centroids(&self, cloud: &PointCloud) -> bool {
        self.densify && self.face_centroids && !cloud.faces.is_empty()
    }

    /// Checks every parameter's range (before any work starts).
    pub fn validate(&self) -> Result<(), CoreError> {
        let bad = |m: String| Err(CoreError::InvalidParameter(m));
        if !(1..=4).contains(&self.degree) {
            return bad(format!("degree {} (must be 1 to 4)", self.degree));
        }
        if self.k < 3 {
            return bad(format!("k = {} (must be at least 3)", self.k));
        }
        if let Selection::HoleFree { quality } = self.selection {
            if !(quality > 0.0 && quality.is_finite()) {
                return bad(format!("quality {quality} (must be positive)"));
            }
        }
        if let Selection::ErrorBound { tolerance } = self.selection {
            if !(tolerance > 0.0 && tolerance.is_finite()) {
                return bad(format!("error tolerance {tolerance} (must be positive)"));
            }
        }
        if matches!(
            self.selection,
            Selection::HoleFreeAtMost(0) | Selection::ErrorBoundAtMost(0)
        ) {
            return Err(CoreError::InvalidParameter(
                "a splat budget must allow at least 1 splat".into(),
            ));
        }
        if self.selection == Selection::Count(0) {
            return bad("count 0".into());
        }
        if !(self.clip_cost >= 0.0 && self.clip_cost.is_finite()) {
            return bad(format!("clip cost {} (must be 0 or more)", self.clip_cost));
        }
        if self.k_normal < 3 {
            return bad(format!("k_normal = {} (must be at least 3)", self.k_normal));
        }
        Ok(())
    }
}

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
    /// Splats whose radius the radius guard reduced.
    pub guarded: usize,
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

/// Largest coordinate (after re-centring) a splat file holds safely: the
/// renderers square lengths in f32, which overflows past about 1e19.
pub const MAX_COORD: f32 = 1e15;

/// Checks that the cloud can carry a surface at all, in coordinates the
/// splat files hold.
pub fn validate_cloud(positions: &[Vec3], k: usize) -> Result<(), CoreError> {
    let n = positions.len();
    if n < k + 1 || n < 3 {
        return Err(CoreError::TooFewPoints {
            have: n,
            need: (k + 1).max(3),
            k,
        });
    }
    let (lo, hi) = crate::cloud::bbox(positions);
    let m = lo.abs().max(hi.abs()).max_element();
    if !(m <= MAX_COORD) {
        return Err(CoreError::OutOfRange(m));
    }
    if (hi - lo).length() == 0.0 {
        return Err(CoreError::SinglePoint(n));
    }
    let c = positions.iter().fold(DVec3::ZERO, |a, p| a + p.as_dvec3()) / n as f64;
    let mut cov = [[0.0; 3]; 3];
    for p in positions {
        let d = (p.as_dvec3() - c).to_array();
        for r in 0..3 {
            for s in 0..3 {
                cov[r][s] += d[r] * d[s];
            }
        }
    }
    let (vals, _) = sym3_eigen(cov);
    if vals[1] <= 1e-12 * vals[2] {
        return Err(CoreError::Collinear(n));
    }
    Ok(())
}

/// Progress reporting hook (the CLI draws bars with it).
pub trait Progress: Sync {
    /// A stage with `total` units of work starts.
    fn start(&self, _stage: &str, _total: u64) {}
    /// `n` more units are done.
    fn inc(&self, _n: u64) {}
}

/// A [`Progress`] that reports nothing.
pub struct NoProgress;
impl Progress for NoProgress {}

/// Fits `cloud` as configured.
pub fn fit_cloud(
    cloud: &PointCloud,
    cfg: &FitConfig,
    progress: &dyn Progress,
) -> Result<FitOutput, CoreError> {
    fit_cloud_on(cloud, cfg, progress, None)
}

/// [`fit_cloud`], with `mesh`, the caller's
/// [`MeshDistance`](crate::mesh_distance::MeshDistance) over
/// `cloud.positions` and `cloud.faces` (these very slices: otherwise the
/// fit builds its own), for the overhang trim's distance to the surface,
/// so that a caller measuring the error after (the surface side's
/// distance to the mesh, [`crate::metrics::surface_error_on`]) builds the
/// index once.
pub fn fit_cloud_on<'a>(
    cloud: &'a PointCloud,
    cfg: &FitConfig,
    progress: &dyn Progress,
    mesh: Option<&'a crate::mesh_distance::MeshDistance<'a>>,
) -> Result<FitOutput, CoreError> {
    cfg.validate()?;
    validate_cloud(&cloud.positions, cfg.k.min(cfg.k_normal).max(3))?;
    // a mesh: its faces sampled (`densify`), the fit told it is a mesh's
    // (the densified points have no faces)
    let meshed = !cloud.faces.is_empty();
    // a mesh's stray vertices (`stray_vertices`), with the mesh's index
    // built here where the caller lent none (then lent to the fit)
    let own;
    let mut mesh = mesh.filter(|m| m.is_over(&cloud.positions, &cloud.faces));
    let unused = stray_vertices::unused_vertices(&cloud.positions, &cloud.faces);
    let stray = match unused {
        Some(u) => {
            if mesh.is_none() {
                own = crate::mesh_distance::MeshDistance::new(&cloud.positions, &cloud.faces);
                mesh = Some(&own);
            }
            stray_vertices::stray_vertices(&cloud.positions, &u, mesh.unwrap())
        }
        None => None,
    };
    let dense = cfg
        .densify
        .then(|| densify::densify_faces(cloud, cfg.face_centroids))
        .flatten();
    let fitted = dense.as_ref().unwrap_or(cloud);
    let (source_bbox, sensors) = (fitted.bbox(), fitted.sensors.clone());
    let (input, kept) = match (&stray, dense) {
        // the strays are vertices, the densified cloud's first points
        (Some(stray), d) => {
            let all = d.as_ref().unwrap_or(cloud);
            let keep: Vec<u32> = (0..all.len() as u32)
                .filter(|&i| !stray.get(i as usize).copied().unwrap_or(false))
                .collect();
            let vertices = keep.iter().copied().filter(|&i| (i as usize) < cloud.len());
            (Cow::Owned(all.subset(&keep)), Some(vertices.collect()))
        }
        (None, Some(d)) => (Cow::Owned(d), None),
        (None, None) => (Cow::Borrowed(cloud), None),
    };
    let strays = stray.map_or(0, |s| s.iter().filter(|s| **s).count());
    if strays > 0 {
        validate_cloud(&input.positions, cfg.k.min(cfg.k_normal).max(3))?;
    }
    let mut fit = Fit::neighbors(input, meshed, cfg, progress).with_surface(
        &cloud.positions,
        &cloud.faces,
        mesh,
    );
    let (mut outliers, mut kept, mut outlier_seconds) = (0, kept, 0.0);
    // a mesh's vertices are the surface by construction (reconstructed,
    // resampled): only point clouds are filtered; on the clean shared
    // meshes the filter would take the tips of thin parts (the horse's
    // ears) for strays
    let filter = cfg.outliers.filter(|_| !meshed);
    if let Some(f) = &filter {
        // the strays, from the neighbour table the fit made anyway; only
        // when there are some is the neighbour stage run again without them
        let t = std::time::Instant::now();
        let drop = fit.strays(f);
        outliers = drop.iter().filter(|d| **d).count();
        if outliers > 0 {
            let (c, input) = fit.without(&drop);
            // the first neighbour table goes before the second is made
            // (two at once were the peak memory of a filtered scan)
            std::mem::drop(fit);
            validate_cloud(&c.positions, cfg.k.min(cfg.k_normal).max(3))?;
            kept = Some(input);
            fit = Fit::neighbors(Cow::Owned(c), meshed, cfg, progress).with_surface(
                &cloud.positions,
                &cloud.faces,
                mesh,
            );
        }
        outlier_seconds = t.elapsed().as_secs_f64();
    }
    fit.planes(progress)?;
    let mut out = fit.select(progress)?;
    out.splats.source_bbox = Some(source_bbox);
    out.splats.sensors = sensors;
    out.outliers = outliers;
    out.stray_vertices = strays;
    out.kept = kept;
    out.times.outliers = outlier_seconds;
    Ok(out)
}
