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
mod cloud_check;
mod config;
pub mod densify;
mod lop_fit;
mod order;
pub mod orient_hint;
pub mod outliers;
mod output;
mod progress;
pub mod stages;
pub mod stray_vertices;
pub mod switches;
pub mod tuning;

pub use orient_hint::Orientation;
pub use outliers::OutlierFilter;

pub use cloud_check::{validate_cloud, MAX_COORD};
pub use config::{BudgetLop, FitConfig, Selection, BUDGET_TRIALS};
pub use output::{FitOutput, PointFrames, StageTimes};
pub use progress::{NoProgress, Progress};
pub use switches::{Stage, Without};
pub use tuning::*;

use crate::cloud::PointCloud;
use crate::error::CoreError;
use stages::Fit;
use std::borrow::Cow;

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
    let unused = stray_vertices::unused_vertices(&cloud.positions, &cloud.faces)
        .filter(|_| !cfg.without.has(Stage::StrayVertices));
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
