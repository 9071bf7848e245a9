//! What the tests of every crate share: where the shared models are, one
//! seeded random generator and the default fit. Tests that need the shared
//! models say SKIPPED (on stderr) and return when they are absent.
use crate::pipeline::NoProgress;
use crate::{fit_cloud, FitConfig, PointCloud, Selection, SplatSet};
use std::path::PathBuf;

/// The seeded generator of every test (SplitMix64).
pub use crate::synth::SplitMix as Rng;

/// The shared data folder: `$ASPLAT_DATA`, else `shared/data` beside the
/// checkout; None (and a SKIPPED line) when it holds no bunny.ply.
pub fn shared_data() -> Option<PathBuf> {
    let dir = std::env::var("ASPLAT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|_| {
            PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"))
        });
    if dir.join("bunny.ply").exists() {
        Some(dir)
    } else {
        eprintln!(
            "SKIPPED: shared data not found at {} (set ASPLAT_DATA)",
            dir.display()
        );
        None
    }
}

/// A file of the shared data folder; None (and a SKIPPED line) when absent.
pub fn shared_file(name: &str) -> Option<PathBuf> {
    let p = shared_data()?.join(name);
    if p.exists() {
        Some(p)
    } else {
        eprintln!("SKIPPED: {} not found (set ASPLAT_DATA)", p.display());
        None
    }
}

/// The fit of `cloud` with the defaults at `degree` and `selection`.
pub fn fit_with(cloud: &PointCloud, degree: usize, selection: Selection) -> crate::FitOutput {
    let cfg = FitConfig {
        degree,
        selection,
        ..FitConfig::default()
    };
    fit_cloud(cloud, &cfg, &NoProgress).expect("the test cloud fits")
}

/// The hole-free fit at s = 1 of `cloud` at `degree`.
pub fn fit_hole_free(cloud: &PointCloud, degree: usize) -> SplatSet {
    fit_with(cloud, degree, Selection::HoleFree { quality: 1.0 }).splats
}
