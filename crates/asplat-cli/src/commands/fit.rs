//! `asplat fit`: cloud in, splat file out, with error figures.
use crate::input;
use crate::progress::Bars;
use crate::report::{check_writable, peak_rss_bytes};
use anyhow::{bail, Context, Result};
use asplat_core::metrics::{evaluate, ErrorReport};
use asplat_core::pipeline::DEFAULT_K;
use asplat_core::select::Repulsion;
use asplat_core::{fit_cloud, FitConfig, FitOutput, PointCloud, Selection};
use serde_json::{json, Value};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `asplat fit`.
#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("selection").args(["quality", "count", "percent", "all"])))]
pub struct FitArgs {
    /// Input cloud: .ply, .obj, .xyz, .ifs, a .zip of one, or synth:NAME[:N].
    pub input: String,
    /// Output splat file (binary PLY).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Polynomial degree of the splats (1 = flat, 2 = quadric, 3, 4).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(1..=4))]
    pub degree: u8,
    /// Hole-free selection with quality factor S (default 1; splat radius S·h).
    #[arg(long)]
    pub quality: Option<f64>,
    /// Exactly M splats, placed by LOP.
    #[arg(long)]
    pub count: Option<usize>,
    /// Like --count, as a percentage of the input points.
    #[arg(long)]
    pub percent: Option<f64>,
    /// Every point becomes a splat (the full MLS representation).
    #[arg(long)]
    pub all: bool,
    /// Neighbourhood size k.
    #[arg(long, default_value_t = DEFAULT_K)]
    pub k: usize,
    /// Seed for the random choices.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// With --count/--percent: WLOP density weights (Huang et al. 2009).
    #[arg(long)]
    pub wlop: bool,
    /// With --count/--percent: Lipman's original repulsion 1/(3r³).
    #[arg(long)]
    pub lipman: bool,
    /// Skip the error evaluation (faster; error fields become null).
    #[arg(long)]
    pub no_error: bool,
    /// Print one JSON object on stdout instead of the text summary.
    #[arg(long)]
    pub json: bool,
}

/// The figures of one fit, as printed.
pub struct Summary {
    /// Fit output.
    pub out: FitOutput,
    /// Error figures (None with --no-error).
    pub error: Option<ErrorReport>,
    /// Seconds evaluating the error.
    pub error_seconds: f64,
}

/// Builds the library config from the arguments.
pub fn config(a: &FitArgs, n_points: usize) -> Result<FitConfig> {
    let selection = if a.all {
        Selection::All
    } else if let Some(m) = a.count {
        if m == 0 {
            bail!("--count must be at least 1");
        }
        Selection::Count(m)
    } else if let Some(p) = a.percent {
        if !(p > 0.0 && p <= 100.0) {
            bail!("--percent must be in (0, 100], got {p}");
        }
        Selection::Count(((p / 100.0 * n_points as f64).round() as usize).max(1))
    } else {
        let q = a.quality.unwrap_or(1.0);
        if !(q > 0.0 && q.is_finite()) {
            bail!("--quality must be a positive number, got {q}");
        }
        Selection::HoleFree { quality: q }
    };
    let mut cfg = FitConfig {
        degree: a.degree as usize,
        k: a.k,
        selection,
        seed: a.seed,
        ..FitConfig::default()
    };
    cfg.lop.density_weights = a.wlop;
    if a.lipman {
        cfg.lop.repulsion = Repulsion::Lipman;
    }
    Ok(cfg)
}

/// Fits and (optionally) measures.
pub fn fit_and_measure(
    cloud: &PointCloud,
    cfg: &FitConfig,
    bars: &Bars,
    measure: bool,
) -> Result<Summary> {
    let out = fit_cloud(cloud, cfg, bars)?;
    bars.finish();
    let t = Instant::now();
    let error = measure.then(|| evaluate(&cloud.positions, &out.splats));
    Ok(Summary {
        out,
        error,
        error_seconds: t.elapsed().as_secs_f64(),
    })
}

/// Runs `asplat fit`.
pub fn run(a: FitArgs) -> Result<()> {
    let t_all = Instant::now();
    check_writable(&a.output)?;
    let t = Instant::now();
    let (cloud, dropped, _bytes) = input::load_cloud(&a.input)?;
    let read = t.elapsed().as_secs_f64();
    if dropped > 0 {
        eprintln!(
            "asplat: warning: {}: dropped {dropped} points with NaN or infinite coordinates",
            a.input
        );
    }
    let cfg = config(&a, cloud.len())?;
    let bars = Bars::new(cloud.len(), a.json);
    let s = fit_and_measure(&cloud, &cfg, &bars, !a.no_error).with_context(|| a.input.clone())?;
    let t = Instant::now();
    asplat_io::write_splats(&a.output, &s.out.splats)?;
    let write = t.elapsed().as_secs_f64();
    let total = t_all.elapsed().as_secs_f64();
    let v = summary_json(&a.input, &cloud, &cfg, &s, read, write, total, dropped);
    if a.json {
        println!("{}", serde_json::to_string(&v)?);
    } else {
        print_text(&v);
        println!("wrote {}", a.output.display());
    }
    Ok(())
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
        Selection::All => (Value::Null, Value::Null),
    };
    let e = s.error;
    json!({
        "input": input,
        "input_points": n,
        "dropped_points": dropped,
        "has_normals": cloud.normals.is_some(),
        "has_colors": cloud.colors.is_some(),
        "splats": m,
        "percent": 100.0 * m as f64 / n as f64,
        "degree": cfg.degree,
        "k": cfg.k,
        "selection": match cfg.selection { Selection::HoleFree{..} => "hole-free", Selection::Count(_) => "lop", Selection::All => "all" },
        "quality": quality,
        "count": count,
        "seed": cfg.seed,
        "spacing": s.out.spacing,
        "degenerate_points": s.out.degenerate,
        "lowered_degree_splats": s.out.lowered_degree,
        "lop_iterations": s.out.lop_iterations,
        "seconds": {
            "read": read,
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
        "peak_rss_bytes": peak_rss_bytes(),
    })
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
