//! `asplat fit`: cloud in, splat file out, with error figures.
use crate::experiment::fitting::{fit_and_measure, print_text, summary_json};
use crate::input;
use crate::progress::Bars;
use crate::report::check_writable;
use anyhow::{bail, Context, Result};
use asplat_core::pipeline::DEFAULT_K;
use asplat_core::select::Repulsion;
use asplat_core::{FitConfig, Selection};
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
