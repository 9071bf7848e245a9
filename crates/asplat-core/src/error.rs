//! Errors of the method itself (degenerate input), independent of files.
use thiserror::Error;

/// What can go wrong when fitting a cloud.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CoreError {
    /// The cloud has fewer points than the neighbourhood needs.
    #[error("{have} points, but the fit needs at least {need} (k = {k})")]
    TooFewPoints {
        /// points in the cloud
        have: usize,
        /// points needed
        need: usize,
        /// neighbourhood size asked for
        k: usize,
    },
    /// Every point is at the same spot.
    #[error("all {0} points lie at one spot: there is no surface to fit")]
    SinglePoint(usize),
    /// The points lie on one straight line.
    #[error("all {0} points lie on one straight line: there is no surface to fit")]
    Collinear(usize),
    /// The selection kept no splat (every fit failed).
    #[error("no splat could be fitted to the {0} points")]
    NoSplats(usize),
    /// A budget selection without LOP ([`crate::BudgetLop::Never`]) found
    /// no hole-free set within its budget.
    #[error("no hole-free set of at most {0} splats was found")]
    NoBudgetSet(usize),
    /// Coordinates too large for the f32 splat files and renderers.
    #[error("coordinates reach {0:e}, outside what f32 splat files can hold (|x| up to {max:e} after re-centring); scale the data first", max = crate::pipeline::MAX_COORD)]
    OutOfRange(f32),
    /// A parameter is out of its range.
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
}
