//! `asplat bench`: the benchmarks of the project's issues, as medians over
//! repeated runs on this machine (`--only` picks some).
//!
//! * `mls-all`: every bunny point fitted (degree 2, k = 16, as PCL's
//!   `MovingLeastSquares` with a radius holding ~17 neighbours), in process;
//! * `fit-process`: `asplat fit bunny.ply` as a whole process: `--quality
//!   1`, no options, `--error 0.002`, `--bytes 60000`, interleaved;
//! * `lop`: LOP to 5 % of the bunny, in process, with the spacing evenness
//!   (coefficient of variation of nearest-neighbour distances) beside a
//!   random subset of the same size;
//! * `readers`: `asplat fit` as a whole process on each shared file, one
//!   per reader (LAS, LAZ, PCD, E57, PLY, OBJ, IFS, zip, XYZ): seconds and
//!   peak memory per input point, beside the process's fixed memory;
//! * `scaling`: a 2-million-point synthetic cloud fitted by a child process:
//!   seconds per point against the bunny's, and peak memory per point;
//! * `models`: the shared models' table (degrees, s, LOP; error figures;
//!   CPU frame time; PSNR, SSIM and holes against the mesh, three views);
//! * `render-scaling`: the bunny quadrics at 256² to 2048²;
//! * `export`: the bunny quadrics to 3DGS and to a mesh, and a 1-million
//!   splat set (the bunny's, tiled) to 3DGS, each written to a file;
//! * `gpu`: the GPU renderer on every shared model at 512² and 1080p beside
//!   the CPU and the paper's GTX 280 fps.
use crate::data::data_dir;
use crate::experiment::reference::mesh_pictures;
use crate::experiment::{camera, paper_row, time_frames, timed, Pick, VIEWS};
use crate::report::median;
use anyhow::{bail, Context, Result};
use asplat_core::neighbors::{all_knn, NeighborIndex};
use asplat_core::pipeline::NoProgress;
use asplat_core::{fit_cloud, FitConfig, PointCloud, Selection};
use asplat_gpu::{BackendChoice, Device};
use asplat_render::compare::compare;
use asplat_render::{Backend, Camera, Image, RenderConfig, SplatRenderer, View};
use serde_json::{json, Value};
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Arguments of `asplat bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Runs per measurement (the median is reported).
    #[arg(long, default_value_t = 9)]
    pub reps: usize,
    /// Only these benchmarks (mls-all, fit-process, scan-fit, readers, lop,
    /// scaling, models, export, render-scaling, synth-truth, gpu).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Points asked of the simulated scans of the scan-fit benchmark (the
    /// scans keep what a sensor sees: about 362,000 points, the size of the
    /// overlapping range scans of issue 10).
    #[arg(long, default_value_t = 664_000)]
    pub scan_points: usize,
    /// Points of the synthetic cloud of the scaling benchmark.
    #[arg(long, default_value_t = 2_000_000)]
    pub scale_points: usize,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// synth-truth: the fit without these stages (as `fit --without`), to
    /// measure each against the true surface.
    #[arg(long, default_value = "")]
    pub without: String,
}

/// Coefficient of variation of nearest-neighbour distances (lower = more
/// even), the `nn_cv` column of `shared/peers/cloud_stats.py`.
pub fn nn_cv(points: &[glam::Vec3]) -> f64 {
    let idx = NeighborIndex::new(points);
    let knn = all_knn(points, &idx, 2);
    let d: Vec<f64> = (0..points.len())
        .map(|i| {
            let j = knn[2 * i + 1] as usize;
            (points[j] - points[i]).length() as f64
        })
        .collect();
    let m = d.iter().sum::<f64>() / d.len() as f64;
    (d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / d.len() as f64).sqrt() / m
}

fn run_child<S: AsRef<OsStr>>(args: &[S]) -> Result<(f64, Value)> {
    let exe = std::env::current_exe()?;
    let t = Instant::now();
    let out = Command::new(&exe)
        .args(args)
        .output()
        .context("running asplat")?;
    let wall = t.elapsed().as_secs_f64();
    if !out.status.success() {
        let line: Vec<String> = args
            .iter()
            .map(|s| s.as_ref().to_string_lossy().into_owned())
            .collect();
        bail!(
            "asplat {}: {}",
            line.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let v: Value = serde_json::from_slice(&out.stdout).unwrap_or(Value::Null);
    Ok((wall, v))
}

/// `asplat fit INPUT -o OUT --json` and `extra`: the child command line of
/// the fit benchmarks.
fn fit_args<'a>(input: &'a OsStr, out: &'a Path, extra: &[&'a str]) -> Vec<&'a OsStr> {
    let mut args: Vec<&OsStr> = vec!["fit".as_ref(), input, "-o".as_ref(), out.as_os_str()];
    args.push("--json".as_ref());
    args.extend(extra.iter().map(|e| OsStr::new(*e)));
    args
}

/// What every benchmark reads: the bunny, a scratch folder, the options.
struct Bench<'a> {
    a: &'a BenchArgs,
    bunny: PointCloud,
    bunny_path: PathBuf,
    tmp: PathBuf,
    say: &'a dyn Fn(String),
}

/// Runs the benchmarks.
pub fn run(a: BenchArgs) -> Result<()> {
    let want = |n: &str| a.only.is_empty() || a.only.iter().any(|o| o == n);
    let dir = data_dir()
        .context("shared data not found: set ASPLAT_DATA to the folder holding bunny.ply")?;
    let bunny_path = dir.join("bunny.ply");
    let (bunny, _) = asplat_io::read_cloud(&bunny_path)?;
    // outputs stay here for scoring with shared/peers/cloud_stats.py
    let tmp = std::env::temp_dir().join("asplat-bench");
    std::fs::create_dir_all(&tmp)?;
    let say = |s: String| {
        if !a.json {
            println!("{s}");
        }
    };
    say(format!(
        "asplat bench: {} threads, {} reps, bunny {} points",
        rayon::current_num_threads(),
        a.reps,
        bunny.len()
    ));
    let b = Bench {
        a: &a,
        bunny,
        bunny_path,
        tmp,
        say: &say,
    };
    let mut report = serde_json::Map::new();
    type Run = fn(&Bench) -> Result<Value>;
    let benches: [(&str, &str, Run); 7] = [
        ("mls-all", "mls_all", bench_mls_all),
        ("fit-process", "fit_process", bench_fit_process),
        ("scan-fit", "scan_fit", bench_scan_fit),
        ("readers", "readers", bench_readers),
        ("lop", "lop", bench_lop),
        ("scaling", "scaling", bench_scaling),
        ("render-scaling", "render_scaling", bench_render_scaling),
    ];
    for (name, key, f) in benches {
        if name == "render-scaling" && want("models") {
            report.insert("models".into(), models_table(&dir, a.reps.max(20), &say)?);
        }
        if want(name) {
            report.insert(key.into(), f(&b)?);
        }
    }
    if want("export") {
        report.insert("export".into(), bench_export(&b)?);
    }
    if want("synth-truth") {
        report.insert("synth_truth".into(), truth_table(&say, &a.without)?);
    }
    if want("gpu") {
        report.insert("gpu".into(), gpu_table(&dir, a.reps.max(10), &say)?);
    }
    if a.json {
        println!("{}", serde_json::to_string(&Value::Object(report))?);
    }
    Ok(())
}

/// `mls-all`: every bunny point fitted (degree 2, k = 16).
fn bench_mls_all(b: &Bench) -> Result<Value> {
    let cfg = FitConfig {
        degree: 2,
        k: 16,
        k_normal: 16,
        selection: Selection::All,
        ..FitConfig::default()
    };
    let mut stages = Vec::new();
    let (t, last) = timed(b.a.reps, || -> Result<()> {
        stages.push(fit_cloud(&b.bunny, &cfg, &NoProgress)?.times);
        Ok(())
    });
    last?;
    let med = median(t.clone());
    let st =
        |f: fn(&asplat_core::pipeline::StageTimes) -> f64| median(stages.iter().map(f).collect());
    (b.say)(format!(
            "mls-all   every bunny point, degree 2, k 16: median {:.1} ms (min {:.1}) = neighbors {:.1} + normals/orientation {:.1} + splat fits {:.1} ms; {:.2} Mpoints/s",
            med * 1e3,
            t.iter().cloned().fold(f64::INFINITY, f64::min) * 1e3,
            st(|s| s.neighbors) * 1e3,
            st(|s| s.fit) * 1e3,
            st(|s| s.select) * 1e3,
            b.bunny.len() as f64 / med / 1e6
        ));
    Ok(
        json!({"median_s": med, "runs_s": t, "neighbors_s": st(|s| s.neighbors), "fit_s": st(|s| s.fit), "select_s": st(|s| s.select), "points": b.bunny.len()}),
    )
}

/// `fit-process`: `asplat fit bunny.ply` as a whole process, in four
/// modes interleaved.
fn bench_fit_process(b: &Bench) -> Result<Value> {
    let out = b.tmp.join("bunny_fit.ply");
    // the paper's mode, the default, and issue 11's two new modes (the
    // error bound, and a byte budget: about half the default file)
    let modes: [(&str, &[&str]); 4] = [
        ("--quality 1", &["--quality", "1"]),
        ("(no options)", &[]),
        ("--error 0.002", &["--error", "0.002"]),
        ("--bytes 60000", &["--bytes", "60000"]),
    ];
    let runs: Vec<Vec<&OsStr>> = modes
        .iter()
        .map(|(_, extra)| fit_args(b.bunny_path.as_os_str(), &out, extra))
        .collect();
    let mut walls = vec![Vec::new(); modes.len()];
    let mut last = vec![Value::Null; modes.len()];
    run_child(&runs[0])?;
    // the modes interleaved, so that the machine's load falls on all alike
    for _ in 0..b.a.reps {
        for (k, args) in runs.iter().enumerate() {
            let (w, v) = run_child(args)?;
            walls[k].push(w);
            last[k] = v;
        }
    }
    let mut rows = Vec::new();
    for (k, (name, _)) in modes.iter().enumerate() {
        let med = median(walls[k].clone());
        (b.say)(format!(
            "fit-process  asplat fit bunny.ply {name} (whole process, incl. error check): median {:.1} ms; {} splats ({:.2} %)",
            med * 1e3,
            last[k]["splats"],
            last[k]["percent"].as_f64().unwrap_or(0.0)
        ));
        rows.push(
            json!({"mode": name, "median_s": med, "runs_s": walls[k], "splats": last[k]["splats"]}),
        );
    }
    Ok(json!({"median_s": rows[0]["median_s"], "modes": rows}))
}

/// `scan-fit`: the whole `asplat fit` process, error check included, on
/// simulated overlapping range scans of the blob (noise σ = 0.5 spacing,
/// 1 % strays, 3 misregistered scans; `--scan-points`), and its peak RSS
/// per input point, beside the bunny's whole process in the same run.
fn bench_scan_fit(b: &Bench) -> Result<Value> {
    let out = b.tmp.join("scan.asp");
    let spec = format!("synth:scan-blob:{}", b.a.scan_points);
    let bunny = fit_args(b.bunny_path.as_os_str(), &out, &[]);
    let scan = fit_args(spec.as_ref(), &out, &[]);
    let (mut walls, mut bunny_walls, mut last) = (Vec::new(), Vec::new(), Value::Null);
    for _ in 0..b.a.reps.clamp(1, 5) {
        bunny_walls.push(run_child(&bunny)?.0);
        let (w, v) = run_child(&scan)?;
        walls.push(w);
        last = v;
    }
    let (med, bunny_med) = (median(walls.clone()), median(bunny_walls));
    let points = last["input_points"].as_f64().unwrap_or(f64::NAN);
    let rss = last["peak_rss_bytes"].as_f64().unwrap_or(f64::NAN);
    let s = &last["seconds"];
    (b.say)(format!(
        "scan-fit  asplat fit {spec} ({points} points, whole process incl. error check): median {med:.2} s \
         (neighbors {:.2}, fit {:.2}, select {:.2}, error {:.2} s in the last run); {} splats ({:.2} %); \
         peak RSS {:.0} bytes/point; bunny whole process {:.2} s",
        s["neighbors"].as_f64().unwrap_or(f64::NAN),
        s["fit"].as_f64().unwrap_or(f64::NAN),
        s["select"].as_f64().unwrap_or(f64::NAN),
        s["error"].as_f64().unwrap_or(f64::NAN),
        last["splats"],
        last["percent"].as_f64().unwrap_or(f64::NAN),
        rss / points,
        bunny_med
    ));
    Ok(
        json!({"points": points, "median_s": med, "runs_s": walls, "bunny_median_s": bunny_med,
              "peak_rss_bytes": rss, "bytes_per_point": rss / points, "splats": last["splats"],
              "seconds": last["seconds"]}),
    )
}

/// The shared files of [`bench_readers`], one or more per reader.
const READER_FILES: [&str; 10] = [
    "autzen_trim.las",
    "autzen_trim.laz",
    "table_scene_mug_stereo_textured.pcd",
    "e57/bunnyFloat.e57",
    "bunny.ply",
    "igea.ply",
    "armadillo.obj",
    "angel.ifs",
    "horse.zip",
    "armadillo_low.xyz",
];

/// `readers`: `asplat fit F` as a whole process on each of
/// [`READER_FILES`], the median wall time and peak RSS per input point;
/// beside them the peak RSS of a 1,000-point fit, what any process holds
/// (code, libraries, thread stacks), and each file's bytes per point above
/// it.
fn bench_readers(b: &Bench) -> Result<Value> {
    let dir = b.bunny_path.parent().unwrap_or(Path::new("."));
    let out = b.tmp.join("reader.asp");
    let reps = b.a.reps.clamp(1, 5);
    let peak = |args: &[&OsStr]| -> Result<(f64, f64, Value)> {
        let (mut walls, mut rss, mut last) = (Vec::new(), Vec::new(), Value::Null);
        for _ in 0..reps {
            let (w, v) = run_child(args)?;
            walls.push(w);
            rss.push(v["peak_rss_bytes"].as_f64().unwrap_or(f64::NAN));
            last = v;
        }
        Ok((median(walls), median(rss), last))
    };
    let (_, base, _) = peak(&fit_args("synth:sphere:1000".as_ref(), &out, &[]))?;
    (b.say)(format!(
        "readers   a 1,000-point fit's peak RSS (the fixed part): {:.1} MiB",
        base / MIB
    ));
    let mut rows = Vec::new();
    for name in READER_FILES {
        let path = dir.join(name);
        if !path.exists() {
            (b.say)(format!("readers   {name}: skipped, not in the shared data"));
            continue;
        }
        let (wall, rss, v) = peak(&fit_args(path.as_os_str(), &out, &[]))?;
        let points = v["input_points"].as_f64().unwrap_or(f64::NAN);
        (b.say)(format!(
            "readers   {name:<38} {points:>8} points  {wall:>5.2} s  peak RSS {:>5.1} MiB = {:>4.0} B/point ({:>4.0} above the fixed part)",
            rss / MIB,
            rss / points,
            (rss - base) / points
        ));
        rows.push(
            json!({"file": name, "points": points, "median_s": wall, "peak_rss_bytes": rss,
            "bytes_per_point": rss / points, "bytes_per_point_above_fixed": (rss - base) / points}),
        );
    }
    Ok(json!({"fixed_rss_bytes": base, "files": rows}))
}

/// Bytes in a MiB.
const MIB: f64 = 1024.0 * 1024.0;

/// `export`: 3DGS and mesh exports of the bunny quadrics, 3DGS of a
/// 1-million-splat set (the bunny's splats tiled side by side).
fn bench_export(b: &Bench) -> Result<Value> {
    use asplat_io::export::{export, ExportFormat, ExportOptions};
    let set = fit_cloud(&b.bunny, &FitConfig::default(), &NoProgress)?.splats;
    let (lo, hi) = set.bbox();
    let step = (hi - lo) * 1.1;
    let mut big = set.clone();
    big.splats.clear();
    let copies = 1_000_000usize.div_ceil(set.len());
    let side = (copies as f64).sqrt().ceil() as usize;
    for c in 0..copies {
        let shift = glam::Vec3::new((c % side) as f32 * step.x, (c / side) as f32 * step.y, 0.0);
        big.splats
            .extend(set.splats.iter().map(|s| asplat_core::Splat {
                origin: s.origin + shift,
                ..*s
            }));
    }
    big.splats.truncate(1_000_000);
    big.source_bbox = None;
    let opts = ExportOptions::default();
    let mut rows = serde_json::Map::new();
    for (name, what, format, file, reps) in [
        (
            "bunny_3dgs",
            &set,
            ExportFormat::Gaussians,
            "bunny.3dgs.ply",
            b.a.reps,
        ),
        (
            "bunny_mesh",
            &set,
            ExportFormat::Mesh,
            "bunny.mesh.ply",
            b.a.reps,
        ),
        (
            "million_3dgs",
            &big,
            ExportFormat::Gaussians,
            "million.3dgs.ply",
            b.a.reps.min(5),
        ),
    ] {
        let path = b.tmp.join(file);
        let (t, w) = timed(reps, || export(&path, what, format, &opts));
        let w = w?;
        let med = median(t.clone());
        (b.say)(format!(
            "export  {name}: {} splats -> {} {} in {:.1} ms (median of {reps}, file written)",
            what.len(),
            w.records,
            w.unit,
            med * 1e3
        ));
        rows.insert(
            name.into(),
            json!({"splats": what.len(), "records": w.records, "unit": w.unit, "median_s": med, "runs_s": t}),
        );
    }
    Ok(Value::Object(rows))
}

/// `lop`: LOP to 5 % of the bunny, with the spacing evenness.
fn bench_lop(b: &Bench) -> Result<Value> {
    let n = b.bunny.len();
    let m = (n as f64 * 0.05).round() as usize;
    let cfg = FitConfig {
        degree: 2,
        selection: Selection::Count(m),
        ..FitConfig::default()
    };
    let mut lop_times = Vec::new();
    let mut lop_only = Vec::new();
    let (t, out) = timed(b.a.reps, || -> Result<_> {
        let o = fit_cloud(&b.bunny, &cfg, &NoProgress)?;
        lop_times.push(o.times.select);
        lop_only.push(o.lop_seconds.unwrap_or(0.0));
        Ok(o)
    });
    let out = out?;
    let lop_only_s = median(lop_only);
    let med = median(t.clone());
    // evenness of the LOP points D (what CGAL's WLOP outputs) and of the
    // splat centres on their patches
    let cv = nn_cv(out.lop_points.as_deref().unwrap_or(&[]));
    let centres: Vec<glam::Vec3> = out
        .splats
        .splats
        .iter()
        .map(|s| s.surface_point(2, 0.0, 0.0).as_vec3())
        .collect();
    let cv_centres = nn_cv(&centres);
    let lop_s = median(lop_times.clone());
    let mut rng = asplat_core::synth::SplitMix::new(1);
    let mut idx: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        idx.swap(i, (rng.next_f64() * (i + 1) as f64) as usize);
    }
    let random: Vec<glam::Vec3> = idx[..m].iter().map(|&i| b.bunny.positions[i]).collect();
    let cv_rand = nn_cv(&random);
    let e = asplat_core::metrics::evaluate(&b.bunny.positions, &out.splats);
    (b.say)(format!(
            "lop       5 % of the bunny (M = {m}): LOP alone median {:.1} ms ({} iterations); whole fit {:.1} ms, of which LOP + splat fits {:.1} ms; nn_cv of D {:.3}, of splat centres {:.3} (random subset {:.3}); uncovered {}",
            lop_only_s * 1e3,
            out.lop_iterations.unwrap_or(0),
            med * 1e3,
            lop_s * 1e3,
            cv,
            cv_centres,
            cv_rand,
            e.uncovered
        ));
    let xyz = b.tmp.join("bunny_lop5.xyz");
    let text: String = out
        .lop_points
        .as_deref()
        .unwrap_or(&[])
        .iter()
        .map(|p| format!("{} {} {}\n", p.x, p.y, p.z))
        .collect();
    std::fs::write(&xyz, text)?;
    let lop_ply = b.tmp.join("bunny_lop5.ply");
    asplat_io::write_splats(&lop_ply, &out.splats)?;
    Ok(
        json!({"median_s": med, "runs_s": t, "lop_and_splats_median_s": lop_s, "lop_only_median_s": lop_only_s, "m": m, "iterations": out.lop_iterations, "nn_cv": cv, "nn_cv_centres": cv_centres, "nn_cv_random": cv_rand, "uncovered": e.uncovered, "file": lop_ply, "points_xyz": xyz}),
    )
}

/// `scaling`: a big synthetic cloud fitted by a child process.
fn bench_scaling(b: &Bench) -> Result<Value> {
    let fit_seconds = |v: &Value| -> f64 {
        let s = &v["seconds"];
        s["neighbors"].as_f64().unwrap_or(0.0)
            + s["fit"].as_f64().unwrap_or(0.0)
            + s["select"].as_f64().unwrap_or(0.0)
    };
    let out = b.tmp.join("scale.ply");
    let spec = format!("synth:blob-bare:{}", b.a.scale_points);
    let mut small = Vec::new();
    for _ in 0..3 {
        let args = fit_args(b.bunny_path.as_os_str(), &out, &["--no-error"]);
        let (_, v) = run_child(&args)?;
        small.push(fit_seconds(&v) / b.bunny.len() as f64);
    }
    let args = fit_args(spec.as_ref(), &out, &["--no-error"]);
    let (wall, v) = run_child(&args)?;
    let big = fit_seconds(&v) / b.a.scale_points as f64;
    let rss = v["peak_rss_bytes"].as_f64().unwrap_or(f64::NAN);
    let small = median(small);
    (b.say)(format!(
            "scaling   {} points: {:.2} µs/point vs bunny {:.2} µs/point (ratio {:.2}); peak RSS {:.0} MiB = {:.0} bytes/point; wall {:.1} s",
            b.a.scale_points,
            big * 1e6,
            small * 1e6,
            big / small,
            rss / MIB,
            rss / b.a.scale_points as f64,
            wall
        ));
    Ok(
        json!({"points": b.a.scale_points, "us_per_point": big * 1e6, "bunny_us_per_point": small * 1e6, "ratio": big / small, "peak_rss_bytes": rss, "bytes_per_point": rss / b.a.scale_points as f64, "splats": v["splats"]}),
    )
}

/// `render-scaling`: the bunny quadrics at 256² to 2048².
fn bench_render_scaling(b: &Bench) -> Result<Value> {
    let (bunny_q, _) = (fit_cloud(&b.bunny, &FitConfig::default(), &NoProgress)?, ());
    let set = bunny_q.splats;
    let mut r = SplatRenderer::new(&set);
    let (lo, hi) = set.bbox();
    let mut rows = Vec::new();
    for size in [256u32, 512, 1024, 2048] {
        let cam = Camera::framing(lo, hi, &View::default(), size, size);
        let mut img = Image::default();
        let (t, st) = timed(b.a.reps.max(20), || {
            r.render(&cam, &RenderConfig::default(), &mut img)
        });
        let med = median(t);
        (b.say)(format!(
                "render-scaling  bunny quadric {size}x{size}: {:.2} ms/frame ({:.0} fps), {} covered pixels, {:.1} M tests/frame",
                med * 1e3,
                1.0 / med,
                st.covered_pixels,
                st.tests as f64 / 1e6
            ));
        rows.push(json!({"size": size, "ms": med * 1e3, "covered_pixels": st.covered_pixels, "tests": st.tests}));
    }
    Ok(Value::Array(rows))
}

/// How far `synth-truth`'s floor row moves the true mesh's rims, in
/// sample spacings: the noise σ of the target case.
const RIM_SHIFT: f64 = 0.5;

/// `synth-truth`: simulated overlapping range scans of a sphere and of the
/// blob (noise σ = 0.5 spacing, 1 % strays up to 10 spacings away, 3 scans
/// misregistered by 0.3 spacing) fitted with the defaults, measured against
/// the true surface: splats %, RMS and max distance of the splat surface
/// (every patch sampled inside its disc) to the truth, in units of σ, and
/// PSNR against the true surface's mesh (the part the scans saw) from the
/// three views, with the share of each view's squared error that lies on
/// the silhouette and the holes (pixels one image covers and the other
/// does not) and the splats' excess cover there; and, as the floor of
/// those PSNR figures, the true mesh against itself with its rims moved
/// [`RIM_SHIFT`] spacings out.
fn truth_table(say: &dyn Fn(String), without: &str) -> Result<Value> {
    use asplat_core::synth::{scanned, ScanSim, Star};
    let sim = ScanSim::default();
    let mut rows = Vec::new();
    say("synth-truth  surface | points | splats % | outliers dropped | RMS / σ | max / σ | PSNR views (dB) vs the true mesh | error at the silhouette % | excess cover %".into());
    for (name, star) in [("sphere", Star::Sphere), ("blob", Star::Blob)] {
        let (cloud, spacing) = scanned(star, 60_000, &sim, 4);
        let sigma = sim.noise * spacing;
        let cfg =
            FitConfig::default().going_without(asplat_core::pipeline::Without::parse(without)?);
        let out = fit_cloud(&cloud, &cfg, &NoProgress)?;
        let samples = asplat_core::metrics::surface_samples(&out.splats, 3, 12);
        let d: Vec<f64> = samples.iter().map(|p| star.distance(*p)).collect();
        let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
        let max = d.iter().cloned().fold(0.0, f64::max);
        // the truth the scans saw: the mesh's faces some sensor faces
        let whole = star.mesh(256);
        let seen_part = |cos_min: f64| {
            let mut mesh = whole.clone();
            mesh.faces.retain(|f| {
                let c = f
                    .iter()
                    .map(|&i| whole.positions[i as usize])
                    .sum::<glam::Vec3>()
                    / 3.0;
                let n = star.normal(c.as_dvec3());
                cloud
                    .sensors
                    .iter()
                    .any(|s| (s.as_dvec3() - c.as_dvec3()).normalize_or_zero().dot(n) >= cos_min)
            });
            mesh
        };
        let mesh = seen_part(asplat_core::synth::SEEN_COS);
        let bb = mesh.bbox();
        let refs = mesh_pictures(&mesh, bb, &VIEWS);
        // the floor of these figures: the truth against itself with its
        // rims half a spacing out (the cosine bound lowered by that
        // distance over the radius, about 1), what a rim placed half a
        // spacing off would cost, splats or not
        let shifted = mesh_pictures(
            &seen_part(asplat_core::synth::SEEN_COS - RIM_SHIFT * spacing),
            bb,
            &VIEWS,
        );
        let mut floor = Vec::new();
        for (a, b) in refs.iter().zip(&shifted) {
            floor.push(compare(&a.rgb, &b.rgb, 512, 512)?.psnr);
        }
        let mut r = SplatRenderer::new(&out.splats);
        let mut img = Image::default();
        let (mut psnr, mut edge, mut excess) = (Vec::new(), Vec::new(), Vec::new());
        // the true mesh is open where no scan looked, and the mesh renderer
        // draws its back faces through that hole; the splats are drawn the
        // same way (no culling), so the hole is compared like for like
        let two_sided = RenderConfig {
            cull_back: false,
            ..RenderConfig::default()
        };
        for (k, &v) in VIEWS.iter().enumerate() {
            r.render(&camera(bb, v, 512, 512), &two_sided, &mut img);
            let c = compare(&refs[k].rgb, &img.rgb, 512, 512)?;
            psnr.push(c.psnr);
            edge.push(100.0 * c.silhouette_share);
            excess.push(100.0 * c.excess_fraction);
        }
        let pct = 100.0 * out.splats.len() as f64 / cloud.len() as f64;
        say(format!(
            "synth-truth  {name} | {} | {pct:.2} | {} | {:.3} | {:.2} | {:.1} / {:.1} / {:.1} | {:.0} / {:.0} / {:.0} | {:.2} / {:.2} / {:.2}",
            cloud.len(),
            out.outliers,
            rms / sigma,
            max / sigma,
            psnr[0],
            psnr[1],
            psnr[2],
            edge[0],
            edge[1],
            edge[2],
            excess[0],
            excess[1],
            excess[2]
        ));
        say(format!(
            "synth-truth  {name} floor: the true mesh with its rims {RIM_SHIFT} spacing out: {:.1} / {:.1} / {:.1} dB",
            floor[0], floor[1], floor[2]
        ));
        rows.push(json!({"surface": name, "points": cloud.len(), "splats": out.splats.len(), "percent": pct, "rim_shift_floor_psnr": floor,
            "outliers": out.outliers, "sigma": sigma, "rms_over_sigma": rms / sigma, "max_over_sigma": max / sigma, "psnr": psnr,
            "silhouette_share_percent": edge, "excess_percent": excess}));
    }
    Ok(Value::Array(rows))
}

/// The shared models the tables run on (the paper's, where shared/ has them).
const SHARED_MODELS: [&str; 6] = [
    "bunny.ply",
    "horse.zip",
    "igea.ply",
    "dragon_res3.ply",
    "armadillo.obj",
    "angel.ifs",
];

/// The GPU renderer on every shared model (and the paper's sphere), hole-free
/// quadrics and cubics at s = 1, at 512² and 1920×1080, three views each,
/// beside the CPU renderer at 512² in the same run. GPU time is the
/// timestamp-query span of the passes where the adapter has them (else the
/// wall time of a submitted frame).
fn gpu_table(dir: &Path, reps: usize, say: &dyn Fn(String)) -> Result<Value> {
    let device = match Device::open(BackendChoice::Gpu) {
        Ok(d) => d,
        Err(e) => {
            say(format!("gpu: skipped ({e})"));
            return Ok(Value::Null);
        }
    };
    let adapter = device.gpu().map(|c| c.describe()).unwrap_or_default();
    say(format!("gpu: {adapter}"));
    say("model | degree | splats | GPU 512² ms (fps) | GPU 1920x1080 ms (fps) | CPU 512² ms (fps) | paper fps (GTX 280, 512²)".into());
    let mut clouds: Vec<(String, String, PointCloud)> = Vec::new();
    for f in SHARED_MODELS {
        let stem = f.split('.').next().unwrap_or(f).to_string();
        clouds.push((f.into(), stem, asplat_io::read_cloud(&dir.join(f))?.0));
    }
    clouds.push((
        "sphere (3,200 points)".into(),
        "sphere".into(),
        asplat_core::synth::sphere(3200, 1.0, 1),
    ));
    let cfg = RenderConfig::default();
    let mut rows = Vec::new();
    for (name, stem, cloud) in &clouds {
        for degree in [2usize, 3] {
            let (set, _) = Pick::HoleFree(1.0).fit(cloud, degree)?;
            let bb = set.bbox();
            let mut gpu = device.backend(&set)?;
            let mut img = Image::default();
            // (device-or-wall median, wall median) over the three views
            let mut per = |be: &mut dyn Backend, w: u32, h: u32| -> Result<(f64, f64)> {
                let (mut g, mut wall) = (Vec::new(), Vec::new());
                for &v in &VIEWS {
                    let t = time_frames(be, &camera(bb, v, w, h), &cfg, &mut img, reps)?;
                    g.push(t.device_or_wall_ms());
                    wall.push(median(t.wall_ms));
                }
                Ok((median(g), median(wall)))
            };
            let (g512, w512) = per(gpu.as_mut(), 512, 512)?;
            let (g1080, w1080) = per(gpu.as_mut(), 1920, 1080)?;
            let (_, c512) = per(&mut SplatRenderer::new(&set), 512, 512)?;
            let paper = paper_row(stem).map(|p| if degree == 2 { p.fps[0] } else { p.fps[1] });
            say(format!(
                "{name} | {degree} | {} | {g512:.3} ({:.0}) | {g1080:.3} ({:.0}) | {c512:.2} ({:.0}) | {}",
                set.len(),
                1e3 / g512,
                1e3 / g1080,
                1e3 / c512,
                paper.map_or("–".into(), |p| p.to_string())
            ));
            rows.push(json!({
                "model": name, "degree": degree, "splats": set.len(),
                "gpu_ms_512": g512, "gpu_wall_ms_512": w512, "gpu_ms_1080p": g1080, "gpu_wall_ms_1080p": w1080,
                "cpu_ms_512": c512, "paper_fps": paper, "adapter": adapter,
            }));
        }
    }
    Ok(Value::Array(rows))
}

/// The shared models' table: hole-free fits of degree 1–3 at s = 1, linear
/// at s = 0.25 and LOP at 5 and 10 %, each with its error figures, and
/// rendered at 512² from three views against the mesh reference.
fn models_table(dir: &Path, frames: usize, say: &dyn Fn(String)) -> Result<Value> {
    let reps: [(&str, usize, Pick); 6] = [
        ("quadric s=1", 2, Pick::HoleFree(1.0)),
        ("cubic s=1", 3, Pick::HoleFree(1.0)),
        ("linear s=1", 1, Pick::HoleFree(1.0)),
        ("linear s=0.25", 1, Pick::HoleFree(0.25)),
        ("LOP 5% quadric", 2, Pick::Lop(0.05)),
        ("LOP 10% quadric", 2, Pick::Lop(0.10)),
    ];
    let mut rows = Vec::new();
    say("model | representation | points | splats | % | fit s | RMS/diag | max/diag | patches 99%/diag | patches max/diag | uncovered | ms/frame (median of views) | fps | PSNR | SSIM | holes %".into());
    for f in SHARED_MODELS {
        let path = dir.join(f);
        let (cloud, _) = asplat_io::read_cloud(&path)?;
        let bb = cloud.bbox();
        let refs = mesh_pictures(&cloud, bb, &VIEWS);
        for (name, degree, pick) in reps {
            let cfg = FitConfig {
                degree,
                selection: pick.selection(cloud.len()),
                ..FitConfig::default()
            };
            let t = Instant::now();
            let out = fit_cloud(&cloud, &cfg, &NoProgress)?;
            let fit_s = t.elapsed().as_secs_f64();
            let e = asplat_core::metrics::evaluate(&cloud.positions, &out.splats);
            let se = asplat_core::metrics::surface_error(
                &cloud.positions,
                &cloud.faces,
                &out.splats,
                &e,
            );
            let mut r = SplatRenderer::new(&out.splats);
            let mut img = Image::default();
            let (mut ms, mut psnr, mut ssim, mut holes) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for (k, &v) in VIEWS.iter().enumerate() {
                let cam = camera(bb, v, 512, 512);
                let t = time_frames(&mut r, &cam, &RenderConfig::default(), &mut img, frames)?;
                ms.push(median(t.wall_ms));
                let c = compare(&refs[k].rgb, &img.rgb, 512, 512)?;
                psnr.push(c.psnr);
                ssim.push(c.ssim);
                holes.push(c.hole_fraction);
            }
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let msm = median(ms.clone());
            say(format!(
                "{f} | {name} | {} | {} | {:.2} | {:.3} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {} | {:.2} | {:.0} | {:.2} | {:.4} | {:.3}",
                cloud.len(),
                out.splats.len(),
                100.0 * out.splats.len() as f64 / cloud.len() as f64,
                fit_s,
                e.rms_rel,
                e.max_rel,
                se.p99_rel,
                se.max_rel,
                e.uncovered,
                msm,
                1e3 / msm,
                mean(&psnr),
                mean(&ssim),
                100.0 * mean(&holes)
            ));
            rows.push(json!({
                "model": f, "representation": name, "points": cloud.len(), "splats": out.splats.len(),
                "percent": 100.0 * out.splats.len() as f64 / cloud.len() as f64, "fit_seconds": fit_s,
                "rms_error_rel": e.rms_rel, "max_error_rel": e.max_rel, "uncovered_points": e.uncovered, "phi": e.phi,
                "surface_p99_error_rel": se.p99_rel, "surface_p99_area_rel": se.p99_area_rel, "surface_max_error_rel": se.max_rel,
                "chamfer_rel": se.chamfer_rel, "hausdorff_rel": se.hausdorff_rel,
                "ms_per_frame": ms, "psnr": psnr, "ssim": ssim, "hole_fraction": holes,
            }));
        }
    }
    Ok(Value::Array(rows))
}
