//! Fit and measure one cloud, and the summary of a fit (the JSON object
//! of `fit --json`, and its text form).
use crate::progress::Bars;
use crate::report::peak_rss_bytes;
use anyhow::{Context, Result};
use asplat_core::mesh_distance::MeshDistance;
use asplat_core::metrics::{evaluate, surface_error, surface_error_on, ErrorReport, SurfaceError};
use asplat_core::{fit_cloud_on, FitConfig, FitOutput, PointCloud, Selection, SplatSet};
use serde_json::{json, Value};
use std::time::Instant;

/// The figures of one fit, as printed.
pub struct Summary {
    /// Fit output.
    pub out: FitOutput,
    /// Error figures, data → patches (None with --no-error).
    pub error: Option<ErrorReport>,
    /// Error figures, patches → data, and the symmetric ones.
    pub surface: Option<SurfaceError>,
    /// Seconds evaluating the error.
    pub error_seconds: f64,
}

/// The input's mesh indexed for the distance to its surface (None without
/// faces): lent to the fit's overhang trim, then to the error's surface
/// side, so that it is built once per input, however many fits it takes
/// (`fit --bytes` fits down to three degrees).
pub fn input_mesh(cloud: &PointCloud) -> Option<MeshDistance<'_>> {
    (!cloud.faces.is_empty()).then(|| MeshDistance::new(&cloud.positions, &cloud.faces))
}

/// Fits and (optionally) measures.
pub fn fit_and_measure(
    cloud: &PointCloud,
    cfg: &FitConfig,
    bars: &Bars,
    measure: bool,
) -> Result<Summary> {
    // the mesh's index counted with the error's time
    let t = Instant::now();
    let mesh = measure.then(|| input_mesh(cloud)).flatten();
    let mesh_seconds = t.elapsed().as_secs_f64();
    let out = fit_on(cloud, cfg, bars, mesh.as_ref())?;
    let mut s = measure_fit(cloud, out, mesh.as_ref(), measure);
    s.error_seconds += mesh_seconds;
    Ok(s)
}

/// Fits, with `mesh` (from [`input_mesh`]) lent to the fit.
pub fn fit_on<'a>(
    cloud: &'a PointCloud,
    cfg: &FitConfig,
    bars: &Bars,
    mesh: Option<&'a MeshDistance<'a>>,
) -> Result<FitOutput> {
    let out = fit_cloud_on(cloud, cfg, bars, mesh);
    bars.finish();
    Ok(out?)
}

/// The error figures of a fit of `cloud` (none unless `measure`); `mesh`
/// is [`input_mesh`]'s, or None to index the faces here.
pub fn measure_fit(
    cloud: &PointCloud,
    out: FitOutput,
    mesh: Option<&MeshDistance>,
    measure: bool,
) -> Summary {
    let t = Instant::now();
    // the error is measured on the points the fit kept: the strays the
    // outlier filter dropped, and a mesh's stray vertices, are counted
    // apart (`outlier_points`, `stray_vertices`); the other side goes to
    // the mesh where the input has faces, else to the kept points
    let (error, surface) = if measure {
        let kept: std::borrow::Cow<[glam::Vec3]> = match &out.kept {
            Some(k) => k.iter().map(|&i| cloud.positions[i as usize]).collect(),
            None => (&cloud.positions[..]).into(),
        };
        let e = evaluate(&kept, &out.splats);
        let se = match (mesh, cloud.faces.is_empty()) {
            (_, true) => surface_error(&kept, &[], &out.splats, &e),
            (Some(m), false) => surface_error_on(&kept, m, &out.splats, &e),
            (None, false) => surface_error(&cloud.positions, &cloud.faces, &out.splats, &e),
        };
        (Some(e), Some(se))
    } else {
        (None, None)
    };
    Summary {
        out,
        error,
        surface,
        error_seconds: t.elapsed().as_secs_f64(),
    }
}

/// The default fit of a cloud (what `render` and `view` do with a cloud).
pub fn fit_default(cloud: &PointCloud, spec: &str) -> Result<SplatSet> {
    let bars = Bars::new(cloud.len(), false);
    Ok(fit_and_measure(cloud, &FitConfig::default(), &bars, false)
        .with_context(|| spec.to_string())?
        .out
        .splats)
}

/// The JSON object of a fit (documented keys; see the README).
#[allow(clippy::too_many_arguments)]
pub fn summary_json(
    input: &str,
    cloud: &PointCloud,
    cfg: &FitConfig,
    s: &Summary,
    read: f64,
    write: f64,
    total: f64,
    dropped: usize,
) -> Value {
    let n = cloud.len();
    let m = s.out.splats.len();
    let (quality, count) = match cfg.selection {
        Selection::HoleFree { quality } => (json!(quality), Value::Null),
        Selection::Count(c) => (Value::Null, json!(c)),
        Selection::All | Selection::ErrorBound { .. } => (Value::Null, Value::Null),
        Selection::ErrorBoundAtMost(c) => match s.out.chosen_quality {
            Some(q) if s.out.budget_by_quality => (json!(q), Value::Null),
            Some(_) => (Value::Null, Value::Null),
            None => (Value::Null, json!(c)),
        },
        Selection::HoleFreeAtMost(c) => match s.out.chosen_quality {
            Some(q) => (json!(q), Value::Null),
            // no hole-free set was that small: LOP placed the budget's count
            None => (Value::Null, json!(c)),
        },
    };
    let lop = s.out.lop_iterations.is_some();
    let e = s.error;
    let max_at = s.surface.and_then(|x| x.max_at);
    let mut v = json!({
        "input": input,
        "input_points": n,
        "dropped_points": dropped,
        "has_normals": cloud.normals.is_some(),
        "has_colors": cloud.colors.is_some(),
        "splats": m,
        "percent": 100.0 * m as f64 / n as f64,
        "degree": cfg.degree,
        "k": cfg.k,
        "selection": match cfg.selection { _ if lop => "lop", Selection::HoleFree{..} | Selection::HoleFreeAtMost(_) => "hole-free", Selection::Count(_) => "lop", Selection::All => "all", Selection::ErrorBoundAtMost(_) if s.out.budget_by_quality => "hole-free", Selection::ErrorBound{..} | Selection::ErrorBoundAtMost(_) => "error-bound" },
        "error_tolerance": match cfg.selection { Selection::ErrorBound { tolerance } => json!(tolerance), Selection::ErrorBoundAtMost(_) if !s.out.budget_by_quality => json!(s.out.chosen_quality), _ => Value::Null },
        "redundant_splats": s.out.pruned,
        "over_tolerance_splats": s.out.over_tolerance,
        "quality": quality,
        "count": count,
        "seed": cfg.seed,
        "spacing": s.out.spacing,
        "degenerate_points": s.out.degenerate,
        "lowered_degree_splats": s.out.lowered_degree,
        "lop_iterations": s.out.lop_iterations,
        "outlier_points": s.out.outliers,
        "offset": cloud.offset.to_array(),
        "seconds": {
            "read": read,
            "outliers": s.out.times.outliers,
            "neighbors": s.out.times.neighbors,
            "fit": s.out.times.fit,
            "select": s.out.times.select,
            "error": s.error_seconds,
            "write": write,
            "total": total,
        },
        "rms_error_rel": e.map(|e| e.rms_rel),
        "max_error_rel": e.map(|e| e.max_rel),
        "rms_error": e.map(|e| e.rms),
        "max_error": e.map(|e| e.max),
        "uncovered_points": e.map(|e| e.uncovered),
        "phi": e.map(|e| e.phi),
        "diagonal": e.map(|e| e.diagonal),
        "surface_error_to": s.surface.map(|x| if x.to_mesh { "mesh" } else { "points" }),
        "surface_rms_error_rel": s.surface.map(|x| x.rms_rel),
        "surface_p99_error_rel": s.surface.map(|x| x.p99_rel),
        "surface_max_error_rel": s.surface.map(|x| x.max_rel),
        "chamfer_rel": s.surface.map(|x| x.chamfer_rel),
        "hausdorff_rel": s.surface.map(|x| x.hausdorff_rel),
        "trimmed_splats": s.out.trimmed,
        "clipped_splats": s.out.splats.clipped(),
        "peak_rss_bytes": peak_rss_bytes(),
    });
    // (a second object: one json! of every key passes the macro's recursion limit)
    v["surface_max_error_splat"] = json!(max_at.map(|(i, _)| i));
    v["surface_rms_area_rel"] = json!(s.surface.map(|x| x.rms_area_rel));
    v["surface_p99_area_rel"] = json!(s.surface.map(|x| x.p99_area_rel));
    v["stray_vertices"] = json!(s.out.stray_vertices);
    v["surface_max_error_at"] = json!(max_at.map(|(_, p)| p));
    v["budget_selections"] = json!(s.out.budget_selections);
    v["without"] = json!(cfg.without.names());
    // whether a mesh was fitted with its faces' centroids
    // (`pipeline::densify`; `fit --bytes` may go without)
    v["face_centroids"] = json!(cfg.samples_centroids(cloud));
    v
}

/// The largest ratio of a splat's radius to the median radius of its 8
/// nearest splats (by origin): how much bigger than its surroundings the
/// biggest disc stands.
pub fn radius_ratio(set: &SplatSet) -> f64 {
    if set.len() < 3 {
        return 1.0;
    }
    let medians = asplat_core::metrics::neighbour_median_radius(&set.splats);
    set.splats
        .iter()
        .zip(medians)
        .map(|(s, m)| {
            if m > 0.0 {
                s.radius as f64 / m as f64
            } else {
                1.0
            }
        })
        .fold(0.0, f64::max)
}

/// Prints the summary for people.
pub fn print_text(v: &Value) {
    let f = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    println!(
        "{}: {} points -> {} splats ({:.2} %), degree {}, k {}, {}",
        v["input"].as_str().unwrap_or(""),
        v["input_points"],
        v["splats"],
        f("percent"),
        v["degree"],
        v["k"],
        match v["selection"].as_str() {
            Some("hole-free") => format!("hole-free s = {}", v["quality"]),
            Some("lop") => format!(
                "LOP M = {} ({} iterations)",
                v["count"], v["lop_iterations"]
            ),
            Some("error-bound") => format!(
                "error-bound E = {} ({} splats over it at their smallest disc)",
                v["error_tolerance"], v["over_tolerance_splats"]
            ),
            _ => "all points".into(),
        }
    );
    if !v["rms_error_rel"].is_null() {
        println!(
            "  error: RMS {:.3e}, max {:.3e} of the diagonal; {} uncovered points; Phi {:.4e}",
            f("rms_error_rel"),
            f("max_error_rel"),
            v["uncovered_points"],
            f("phi")
        );
        println!(
            "  patches to the {}: RMS {:.3e}, 99 % {:.3e} (per area: {:.3e}, {:.3e}), max {:.3e}; Chamfer {:.3e}, Hausdorff {:.3e}",
            v["surface_error_to"].as_str().unwrap_or("data"),
            f("surface_rms_error_rel"),
            f("surface_p99_error_rel"),
            f("surface_rms_area_rel"),
            f("surface_p99_area_rel"),
            f("surface_max_error_rel"),
            f("chamfer_rel"),
            f("hausdorff_rel")
        );
    }
    let s = &v["seconds"];
    let g = |k: &str| s[k].as_f64().unwrap_or(0.0);
    println!(
        "  seconds: read {:.3}, neighbors {:.3}, fit {:.3}, select {:.3}, error {:.3}, write {:.3}, total {:.3}",
        g("read"),
        g("neighbors"),
        g("fit"),
        g("select"),
        g("error"),
        g("write"),
        g("total")
    );
}
