//! What a fit is asked for: the selection and the parameters, checked before any work.
use super::tuning::{DEFAULT_DEGREE, DEFAULT_K, DEFAULT_K_NORMAL, OVERHANG_SPACINGS};
use super::{Orientation, OutlierFilter, Stage, Without};
use crate::cloud::PointCloud;
use crate::error::CoreError;
use crate::select::LopConfig;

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
    /// Robust (reweighted) polynomial fits ([`crate::mls::fit_poly_robust`]);
    /// off by default: it smooths detail as if it were noise
    /// (`docs/method.md`, *Robust fits*).
    pub robust: bool,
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
    /// Stages switched off (`fit --without`, for measuring each).
    pub without: Without,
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
            overhang: Some(OVERHANG_SPACINGS),
            clip: true,
            densify: true,
            face_centroids: true,
            robust: false,
            clip_cost: 0.0,
            budget_lop: BudgetLop::Fallback,
            without: Without::NONE,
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

    /// This config with the stages of `w` switched off: those with a
    /// setting of their own (face samples, outliers, trim, clip) through it, the rest read from [`FitConfig::without`].
    pub fn going_without(mut self, w: Without) -> Self {
        if w.has(Stage::FaceSamples) {
            self.densify = false;
        }
        if w.has(Stage::Outliers) {
            self.outliers = None;
        }
        if w.has(Stage::Trim) {
            self.overhang = None;
        }
        if w.has(Stage::Clip) {
            self.clip = false;
        }
        self.without = w;
        self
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
