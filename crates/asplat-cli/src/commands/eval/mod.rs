//! `asplat eval`: the paper's experiments (Table 2, figs. 5, 6, 8, 9) on
//! any models, as a report folder.
//!
//! For each model every representation is fitted, measured (size, fit
//! time, geometric error, Φ), rendered from three views at 512² on the CPU
//! (and a hardware GPU when present) and compared with a reference picture:
//! the mesh itself where the input has faces, otherwise **a surfel
//! reference made from the input's own points** (every point a flat disc,
//! k = 16, radius h; the densest picture of the scan, drawn by the same
//! renderer). Each model's results go to `models/NAME.json` as soon as it
//! is done, so a rerun skips finished models (same settings, same file);
//! the report (`README.md`, `results.json`, `plots/`, `grids/`) is then
//! written from all of them.
//!
//! * [`measure`]: fitting, rendering and comparing one model;
//! * [`baseline`]: the input mesh decimated to each representation's
//!   bytes (meshoptimizer), the quality-per-byte baseline;
//! * [`draco`]: the same through Google's Draco, what a user would ship;
//! * [`plots`]: the PNG charts;
//! * [`grids`]: the picture grids;
//! * [`report`]: the Markdown report.
mod baseline;
mod draco;
mod grids;
mod measure;
mod plots;
mod report;
mod rows;

use crate::data::data_dir;
use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rows::{ModelResult, Results};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Arguments of `asplat eval`.
#[derive(clap::Args, Debug, Clone)]
pub struct EvalArgs {
    /// Models (files or folders); default: the shared data folder.
    pub inputs: Vec<PathBuf>,
    /// Report folder.
    #[arg(short, long)]
    pub output: PathBuf,
    /// A small subset (about 15 s here): s ∈ {0.5, 1}, degrees 1–3, LOP 5 %,
    /// and from the shared folder only the bunny and the angel.
    #[arg(long)]
    pub quick: bool,
    /// Recompute models whose results are already in the report folder.
    #[arg(long)]
    pub fresh: bool,
    /// Also time the GPU renderer on a software adapter (lavapipe).
    #[arg(long)]
    pub any_gpu: bool,
}

/// The experiment plan (what `--quick` shrinks).
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Hole-free quality factors.
    pub qualities: Vec<f64>,
    /// Hole-free degrees.
    pub degrees: Vec<usize>,
    /// LOP shares (fractions of the points) and their degrees.
    pub lop_shares: Vec<f64>,
    /// LOP degrees.
    pub lop_degrees: Vec<usize>,
    /// Error-bound tolerances (relative to the diagonal), quartics.
    pub error_tolerances: Vec<f64>,
    /// Timed frames per view.
    pub frames: usize,
    /// Square sizes for the frame time against resolution.
    pub resolutions: Vec<u32>,
}

impl Plan {
    fn new(quick: bool) -> Self {
        if quick {
            Self {
                qualities: vec![0.5, 1.0],
                degrees: vec![1, 2, 3],
                lop_shares: vec![0.05],
                lop_degrees: vec![2],
                error_tolerances: vec![0.002],
                frames: 2,
                resolutions: vec![256, 512],
            }
        } else {
            Self {
                // s = 3, not 0.25: with a mesh's faces' centroids s = 1
                // keeps about three times the vertices' share, and the
                // per-byte budgets' quarter needs s ≈ 2.5 (s = 0.25 was 16
                // times s = 1's splats, far past every budget)
                qualities: vec![0.5, 0.75, 1.0, 1.5, 2.0, 3.0],
                degrees: vec![1, 2, 3, 4],
                lop_shares: vec![0.05, 0.10],
                lop_degrees: vec![2, 3],
                error_tolerances: vec![0.0005, 0.001, 0.002, 0.004],
                frames: 5,
                resolutions: vec![256, 512, 1024],
            }
        }
    }

    /// As JSON (stored with the results).
    pub fn to_json(&self) -> Value {
        serde_json::json!({
            "qualities": self.qualities, "degrees": self.degrees,
            "lop_shares": self.lop_shares, "lop_degrees": self.lop_degrees,
            "error_tolerances": self.error_tolerances,
            "frames": self.frames, "resolutions": self.resolutions,
            "views": crate::experiment::VIEWS, "size": crate::experiment::SIZE,
        })
    }

    /// Representations per model (for the progress bar).
    fn count(&self) -> usize {
        self.qualities.len() * self.degrees.len()
            + self.lop_shares.len() * self.lop_degrees.len()
            + self.error_tolerances.len()
    }
}

const MODEL_EXTS: [&str; 6] = ["ply", "obj", "xyz", "ifs", "zip", "off"];
/// The shared models `--quick` keeps from the shared folder.
const QUICK_MODELS: [&str; 2] = ["bunny.ply", "angel.ifs"];

/// The model files of the inputs: files as given, folders' model files
/// sorted by name.
fn model_files(inputs: &[PathBuf], quick: bool) -> Result<Vec<PathBuf>> {
    let inputs = if inputs.is_empty() {
        vec![data_dir().context(
            "no models given and the shared data folder was not found (set ASPLAT_DATA)",
        )?]
    } else {
        inputs.to_vec()
    };
    let mut out = Vec::new();
    for i in &inputs {
        if i.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(i)
                .with_context(|| i.display().to_string())?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.extension()
                        .and_then(|e| e.to_str())
                        .is_some_and(|e| MODEL_EXTS.contains(&e.to_ascii_lowercase().as_str()))
                })
                .collect();
            files.sort();
            if quick {
                let keep: Vec<PathBuf> = files
                    .iter()
                    .filter(|p| {
                        p.file_name()
                            .and_then(|n| n.to_str())
                            .is_some_and(|n| QUICK_MODELS.contains(&n))
                    })
                    .cloned()
                    .collect();
                if !keep.is_empty() {
                    files = keep;
                } else {
                    files.truncate(2);
                }
            }
            out.extend(files);
        } else if i.is_file() {
            out.push(i.clone());
        } else {
            bail!("{}: no such file or folder", i.display());
        }
    }
    if out.is_empty() {
        bail!(
            "no model files found (extensions: {})",
            MODEL_EXTS.join(", ")
        );
    }
    Ok(out)
}

/// A short unique name per model file (its stem; repeated stems numbered).
fn names(files: &[PathBuf]) -> Vec<String> {
    let mut seen = std::collections::HashMap::<String, usize>::new();
    files
        .iter()
        .map(|f| {
            let stem = f
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "model".into());
            let stem: String = stem
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            let k = seen.entry(stem.clone()).or_insert(0);
            *k += 1;
            if *k == 1 {
                stem
            } else {
                format!("{stem}-{k}")
            }
        })
        .collect()
}

/// Size and modification time (seconds) of a file, where readable.
fn stamp(path: &Path) -> (Option<u64>, Option<u64>) {
    let meta = std::fs::metadata(path).ok();
    (
        meta.as_ref().map(|m| m.len()),
        meta.and_then(|m| m.modified().ok())
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map(|d| d.as_secs()),
    )
}

/// What makes stored results reusable: the plan, the input file and the
/// program that measured them (a rebuilt `asplat` measures again).
fn fingerprint(plan: &Plan, file: &Path, gpu: bool) -> Value {
    let (bytes, modified) = stamp(file);
    let exe = std::env::current_exe().ok().map(|e| stamp(&e));
    serde_json::json!({
        "version": env!("CARGO_PKG_VERSION"),
        "plan": plan.to_json(),
        "gpu": gpu,
        "file_bytes": bytes,
        "file_modified": modified,
        "program": exe.map(|(b, m)| serde_json::json!([b, m])),
    })
}

/// Runs `asplat eval`.
pub fn run(a: EvalArgs) -> Result<()> {
    let plan = Plan::new(a.quick);
    let files = model_files(&a.inputs, a.quick)?;
    let names = names(&files);
    let dir = &a.output;
    for sub in ["models", "plots", "grids"] {
        std::fs::create_dir_all(dir.join(sub))
            .with_context(|| format!("{}: cannot create the report folder", dir.display()))?;
    }
    let gpu = measure::Gpu::open(a.any_gpu);
    let bar = ProgressBar::new((files.len() * plan.count()) as u64).with_style(
        ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} ({elapsed}, eta {eta})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let mut models = Vec::new();
    for (file, name) in files.iter().zip(&names) {
        let store = dir.join("models").join(format!("{name}.json"));
        let fp = fingerprint(&plan, file, gpu.is_some());
        if !a.fresh {
            if let Some(v) = std::fs::read(&store)
                .ok()
                .and_then(|b| serde_json::from_slice::<ModelResult>(&b).ok())
                .filter(|v| v.fingerprint == fp)
            {
                bar.inc(plan.count() as u64);
                eprintln!("{name}: results kept from {}", store.display());
                models.push(v);
                continue;
            }
        }
        bar.set_message(name.clone());
        let v = measure::model(file, name, &plan, gpu.as_ref(), dir, &bar)
            .with_context(|| file.display().to_string())?;
        let mut v = v;
        v.fingerprint = fp;
        asplat_io::atomic::write_atomic(&store, |w| {
            serde_json::to_writer_pretty(w, &v).map_err(std::io::Error::other)
        })?;
        models.push(v);
    }
    bar.finish_and_clear();
    let results = Results {
        plan: plan.to_json(),
        gpu_adapter: gpu.as_ref().map(|g| g.describe()),
        threads: rayon::current_num_threads(),
        models,
    };
    asplat_io::atomic::write_atomic(&dir.join("results.json"), |w| {
        serde_json::to_writer_pretty(w, &results).map_err(std::io::Error::other)
    })?;
    let plots = plots::all(&results, &dir.join("plots"))?;
    let grids: Vec<String> = results
        .models
        .iter()
        .flat_map(|m| {
            m.grids
                .iter()
                .filter_map(|g| g["file"].as_str().map(String::from))
        })
        .collect();
    report::write(&results, &plots, &grids, &dir.join("README.md"))?;
    println!(
        "{}: {} models, {} representations each; README.md, results.json, {} plots, {} picture grids",
        dir.display(),
        results.models.len(),
        plan.count(),
        plots.len(),
        grids.len()
    );
    Ok(())
}
