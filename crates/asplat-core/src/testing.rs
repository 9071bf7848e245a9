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

/// A mesh of unequal triangles: a grid of 2·n² over the unit square at
/// height z(x, y), and beside it two large triangles from its x = 1 edge
/// to `far` (the corners (far₀, far₁) with (1, 0) and (1, 1)).
pub fn grid_beside_two_triangles(
    n: usize,
    z: impl Fn(f32, f32) -> f32,
    far: [glam::Vec3; 2],
) -> (Vec<glam::Vec3>, Vec<[u32; 3]>) {
    let mut points = Vec::new();
    let mut faces = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
            points.push(glam::Vec3::new(x, y, z(x, y)));
        }
    }
    let at = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    for j in 0..n {
        for i in 0..n {
            faces.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            faces.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    let base = points.len() as u32;
    points.extend(far);
    faces.push([at(n, 0), base, base + 1]);
    faces.push([at(n, 0), base + 1, at(n, n)]);
    (points, faces)
}
