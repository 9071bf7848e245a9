//! The progress hook the stages report to (the CLI draws bars with it).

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
