//! `asplat fit`: cloud in, splat file out, with error figures.
use crate::experiment::fitting::{
    fit_and_measure, fit_on, input_mesh, measure_fit, print_text, radius_ratio, summary_json,
};
use crate::experiment::{SIZE, VIEWS};
use crate::input;
use crate::progress::Bars;
use crate::report::check_writable;
use anyhow::{bail, Context, Result};
use asplat_core::pipeline::{Orientation, Stage, Without};
use asplat_core::pipeline::{DEFAULT_DEGREE, DEFAULT_K};
use asplat_core::select::Repulsion;
use asplat_core::{BudgetLop, FitConfig, Selection};
use asplat_io::compact::{Layout, Precision};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `asplat fit`.
#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("selection").args(["quality", "count", "percent", "all", "bytes", "error"])))]
pub struct FitArgs {
    /// Input clouds (merged): .ply, .obj, .xyz, .ifs, .las, .laz, .pcd,
    /// .e57, a scanalyze .conf, a .zip of one, or synth:NAME[:N].
    #[arg(required = true, num_args = 1..)]
    pub inputs: Vec<String>,
    /// Output splat file: binary PLY, or the compact file for `.asz`
    /// (default: the first input's name with `.asz`, in the current
    /// folder: the compact file is the best per byte).
    #[arg(short = 'o', long = "output", value_name = "OUTPUT")]
    pub output_arg: Option<PathBuf>,
    /// The output path (`-o`, or the default), set by [`run`].
    #[arg(skip)]
    pub output: PathBuf,
    /// How a `.asz` output is written.
    #[command(flatten)]
    pub compact: crate::compact_args::CompactArgs,
    /// Polynomial degree of the splats (1 = flat, 2 = quadric, 3, 4;
    /// default 4: the best per byte; 2 renders fastest).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=4))]
    pub degree: Option<u8>,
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
    /// The finest hole-free set whose output file takes at most B bytes
    /// (the smallest s that fits). With an
    /// `.asz` output the compact file's bytes, else the splat file's.
    #[arg(long)]
    pub bytes: Option<u64>,
    /// The fewest splats whose two-sided error stays under E times the
    /// bounding-box diagonal (e.g. 0.001): each splat grows as far as its
    /// patch stays within E of the data, then redundant splats go.
    #[arg(long, value_name = "E")]
    pub error: Option<f64>,
    /// With --bytes: what the budget search varies: the hole-free quality
    /// factor s, or the error tolerance E of the error-bound selection.
    #[arg(long, default_value = "quality", value_parser = ["quality", "error"], requires = "bytes")]
    pub search: String,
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
    /// Keep every point (no statistical outlier removal).
    #[arg(long)]
    pub keep_outliers: bool,
    /// Keep discs that stand past the data (no overhang trim).
    #[arg(long)]
    pub no_trim: bool,
    /// No clip lines: a disc that still stands past the data on one side
    /// after the trim stays whole.
    #[arg(long)]
    pub no_clip: bool,
    /// With a mesh input: fit its vertices only (no samples on its faces:
    /// neither every face's centroid nor a large face's grid).
    #[arg(long)]
    pub no_densify: bool,
    /// Normal orientation: auto (file normals, else toward the sensor,
    /// else up for aerial LiDAR, else the spanning tree), up, mst, or
    /// toward:X,Y,Z (one word; file coordinates).
    #[arg(long, default_value = "auto")]
    pub orient: String,
    /// Stages to go without, comma-separated, for measuring each (the
    /// names: `docs/method.md`; an unknown name lists them).
    #[arg(long, default_value = "")]
    pub without: String,
    /// Robust (reweighted, RIMLS-like) polynomial fits.
    #[arg(long)]
    pub robust: bool,
    /// Allow the output to replace one of the inputs.
    #[arg(long)]
    pub force: bool,
}

/// Builds the library config from the arguments.
pub fn config(a: &FitArgs, n_points: usize) -> Result<FitConfig> {
    let selection = if let Some(b) = a.bytes {
        // the splat count is set from the file's layout in `run`
        if b == 0 {
            bail!("--bytes must be at least 1");
        }
        budget_selection(a, usize::MAX)
    } else if let Some(e) = a.error {
        if !(e > 0.0 && e.is_finite()) {
            bail!("--error must be a positive number, got {e}");
        }
        Selection::ErrorBound { tolerance: e }
    } else if a.all {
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
        degree: a.degree.map_or(DEFAULT_DEGREE, usize::from),
        k: a.k,
        selection,
        seed: a.seed,
        ..FitConfig::default()
    };
    cfg.lop.density_weights = a.wlop;
    cfg.robust = a.robust;
    // the older flags name one stage each to go without
    let mut without = Without::parse(&a.without)?;
    for (flag, stage) in [
        (a.no_trim, Stage::Trim),
        (a.no_clip, Stage::Clip),
        (a.no_densify, Stage::FaceSamples),
        (a.keep_outliers, Stage::Outliers),
    ] {
        if flag {
            without = without.and(stage);
        }
    }
    let mut cfg = cfg.going_without(without);
    if a.lipman {
        cfg.lop.repulsion = Repulsion::Lipman;
    }
    Ok(cfg)
}

/// The output without `-o`: the first input's file stem (a synthetic
/// model's name) with `.asz`, in the current folder.
fn default_output(inputs: &[String]) -> PathBuf {
    let first = inputs.first().map(String::as_str).unwrap_or("splats");
    let stem = match first.strip_prefix("synth:") {
        Some(rest) => rest.split(':').next().unwrap_or("synth").to_string(),
        None => Path::new(first)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "splats".into()),
    };
    PathBuf::from(format!("{stem}.asz"))
}

/// Runs `asplat fit`.
pub fn run(mut a: FitArgs) -> Result<()> {
    let t_all = Instant::now();
    a.output = a
        .output_arg
        .clone()
        .unwrap_or_else(|| default_output(&a.inputs));
    check_writable(&a.output)?;
    let t = Instant::now();
    if !a.force {
        crate::report::refuse_overwriting_inputs(&a.output, &a.inputs)?;
    }
    // the option's form checked before the inputs are read
    orientation(&a.orient, glam::DVec3::ZERO)?;
    let (cloud, parts, _bytes) = input::load_clouds(&a.inputs)?;
    let dropped: usize = parts.iter().map(|p| p.dropped).sum();
    let spec = a.inputs.join(" ");
    let read = t.elapsed().as_secs_f64();
    if dropped > 0 {
        eprintln!(
            "asplat: warning: {}: dropped {dropped} points with NaN or infinite coordinates",
            spec
        );
    }
    let mut cfg = config(&a, cloud.len())?;
    cfg.orientation = orientation(&a.orient, cloud.offset)?;
    let bars = Bars::new(cloud.len(), a.json);
    let (s, layout) = match a.bytes {
        None => (
            fit_and_measure(&cloud, &cfg, &bars, !a.no_error).with_context(|| spec.clone())?,
            a.compact.layout()?,
        ),
        Some(b) => fit_to_bytes(&cloud, &mut cfg, &a, b, &bars).with_context(|| spec.clone())?,
    };
    let t = Instant::now();
    asplat_io::write_splats_as(&a.output, &s.out.splats, &layout)?;
    let write = t.elapsed().as_secs_f64();
    let total = t_all.elapsed().as_secs_f64();
    let mut v = summary_json(&spec, &cloud, &cfg, &s, read, write, total, dropped);
    v["inputs"] = parts
        .iter()
        .map(|p| serde_json::json!({"file": p.spec, "format": p.format, "points": p.points, "dropped_points": p.dropped}))
        .collect();
    if a.json {
        // for the JSON only: the text summary does not show it
        v["max_radius_ratio"] = serde_json::json!(radius_ratio(&s.out.splats));
        println!("{}", serde_json::to_string(&v)?);
    } else {
        print_text(&v);
        println!("wrote {}", a.output.display());
    }
    Ok(())
}

/// `--bytes B`: the finest hole-free set whose output file fits in B
/// bytes ([`fit_to_bytes_at`]). Where no hole-free set of the default
/// degree is that small (LOP placed the count) and `--degree` was not
/// given, the next lower degree is tried, down to quadrics: its records
/// are smaller and its discs grow as far, so a hole-free set may fit.
/// On a mesh whose faces' centroids were sampled, each degree is tried
/// with them and then on its vertices and large faces alone: the
/// centroids make three samples a vertex, so the supports' floor of
/// k_normal samples (where detail halves them) and the widest support
/// span a third of the surface they did. On the dragon_res3 at a quarter
/// of the default bytes no degree's hole-free set is that small with them
/// (the cubic without them is, at 26.88 dB, where LOP gives 18.89), nor
/// the bunny's quartics at `--bytes 60000` with a splat file (without
/// them at 32.47 dB; a widest support of 8 k vertices' worth of samples
/// instead found one at s = 4.96, at 30.57 dB, after 2.6 s). Where none
/// does, the first try's configuration is fitted once more at the lowest
/// degree tried (quadrics unless `--degree` was given), its count placed
/// by LOP at once ([`BudgetLop::Only`]), so LOP runs only where its set is
/// kept. LOP's quadrics beat its quartics there (more splats in the
/// budget), and the planes' hole-free set too (the horse's `--bytes
/// 60000` with a splat file, worst view: LOP quartics 24.80 dB, planes
/// 25.97, LOP quadrics 26.23). Each try
/// is a whole fit (neighbours and planes again); the tries after the
/// first run only where it found no set that small. The input mesh is
/// indexed once for all of them, and the error measured only on the set
/// kept.
fn fit_to_bytes(
    cloud: &asplat_core::PointCloud,
    cfg: &mut asplat_core::FitConfig,
    a: &FitArgs,
    budget: u64,
    bars: &Bars,
) -> Result<(crate::experiment::fitting::Summary, Layout)> {
    let t = Instant::now();
    let mesh = (!a.no_error).then(|| input_mesh(cloud)).flatten();
    let mesh_seconds = t.elapsed().as_secs_f64();
    let layout = a.compact.layout()?;
    // the rate–distortion choice (layout 3 with no tolerance given): each
    // tolerance's best set in the budget, decoded and drawn against the
    // input's reference; the best worst view is kept
    let ratios: &[f32] = match layout {
        Layout::Entropy(p)
            if p.tolerance.is_none()
                && a.output
                    .extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case("asz")) =>
        {
            &RD_RATIOS
        }
        _ => &[0.0],
    };
    let refs = match ratios.len() > 1 {
        true => Some(
            crate::experiment::reference::references(cloud, "the input", cloud.bbox(), &VIEWS)?.0,
        ),
        false => None,
    };
    // each tolerance's tries start from the configured degree and sampling;
    // the kept fit's are left in `cfg` for the summary
    let start = (cfg.degree, cfg.face_centroids);
    let mut best: Option<(f64, asplat_core::FitOutput, Layout, (usize, bool))> = None;
    for &ratio in ratios {
        (cfg.degree, cfg.face_centroids) = start;
        let layout = match layout {
            Layout::Entropy(p) if ratio > 0.0 => Layout::Entropy(Precision {
                tolerance_ratio: ratio,
                ..p
            }),
            l => l,
        };
        let out = budget_fit(cloud, cfg, a, budget, bars, mesh.as_ref(), &layout)?;
        let score = match &refs {
            Some(refs) => decoded_worst_view(&out.splats, &layout, refs, cloud.bbox())?,
            None => 0.0,
        };
        if best.as_ref().is_none_or(|b| score > b.0) {
            best = Some((score, out, layout, (cfg.degree, cfg.face_centroids)));
        }
    }
    let (_, out, layout, kept) = best.expect("at least one tolerance");
    (cfg.degree, cfg.face_centroids) = kept;
    let mut s = measure_fit(cloud, out, mesh.as_ref(), !a.no_error);
    s.error_seconds += mesh_seconds;
    Ok((s, layout))
}

/// The tolerances (over the median radius) that `--bytes` chooses from in
/// layout 3: the plain fit's, and 4× coarser, since a finer set at coarser
/// steps can look better in the same bytes (the sweep that chose them:
/// `docs/measurements/compact-layout3.md`).
const RD_RATIOS: [f32; 2] = [
    asplat_io::compact::DEFAULT_TOLERANCE,
    4.0 * asplat_io::compact::DEFAULT_TOLERANCE,
];

/// The worst of the three views of `set` written in `layout` and decoded,
/// against `refs` (PSNR, dB).
fn decoded_worst_view(
    set: &asplat_core::SplatSet,
    layout: &Layout,
    refs: &[asplat_render::Image],
    bb: (glam::Vec3, glam::Vec3),
) -> Result<f64> {
    let bytes = asplat_io::compact::encode_as(set, layout).map_err(anyhow::Error::msg)?;
    let decoded = asplat_io::compact::decode(&bytes).map_err(anyhow::Error::msg)?;
    let mut r = asplat_render::SplatRenderer::new(&decoded);
    let mut worst = f64::INFINITY;
    for (&v, reference) in VIEWS.iter().zip(refs) {
        let mut img = asplat_render::Image::default();
        let cam = crate::experiment::camera(bb, v, SIZE, SIZE);
        r.render(&cam, &asplat_render::RenderConfig::default(), &mut img);
        let c = asplat_render::compare::compare(
            &reference.rgb,
            &img.rgb,
            SIZE as usize,
            SIZE as usize,
        )?;
        worst = worst.min(c.psnr);
    }
    Ok(worst)
}

/// The budget fit's tries (see [`fit_to_bytes`]) in `layout`.
fn budget_fit<'a>(
    cloud: &'a asplat_core::PointCloud,
    cfg: &mut asplat_core::FitConfig,
    a: &FitArgs,
    budget: u64,
    bars: &Bars,
    mesh: Option<&'a asplat_core::mesh_distance::MeshDistance<'a>>,
    layout: &Layout,
) -> Result<asplat_core::FitOutput> {
    let asked = cfg.degree;
    let lowest = if a.degree.is_some() {
        asked
    } else {
        asked.min(2)
    };
    let centroids = cfg.face_centroids;
    let samplings = if cfg.samples_centroids(cloud) {
        &[true, false][..]
    } else {
        &[centroids][..]
    };
    let mut kept = None;
    let caller_lop = cfg.budget_lop;
    cfg.budget_lop = BudgetLop::Never;
    'tries: for degree in (lowest..=asked).rev() {
        cfg.degree = degree;
        for &with in samplings {
            cfg.face_centroids = with;
            match fit_to_bytes_at(cloud, cfg, a, budget, bars, mesh, layout) {
                Err(e) if no_budget_set(&e) => continue,
                r => {
                    kept = Some(r?);
                    break 'tries;
                }
            }
        }
    }
    let out = match kept {
        Some(out) => out,
        None => {
            (cfg.degree, cfg.face_centroids, cfg.budget_lop) = (lowest, centroids, BudgetLop::Only);
            fit_to_bytes_at(cloud, cfg, a, budget, bars, mesh, layout)?
        }
    };
    cfg.budget_lop = caller_lop;
    Ok(out)
}

/// [`fit_to_bytes`] at the configured degree. The splat budget comes from
/// the output's layout: its fixed part (`asplat_io::fixed_len`: the
/// header at the most digits its counts can take, the clip table's
/// included) and each record's (the splat file's, layout 2's, or a first
/// guess at layout 3's); a clip line counts as its record's share of a
/// splat's (`FitConfig::clip_cost`), so the fit keeps the clipped set
/// within the budget itself. A coded file (layout 3, zstd) is measured,
/// not computed: the budget is aimed again at the bytes a splat took,
/// and the largest file within the budget is kept.
fn fit_to_bytes_at<'a>(
    cloud: &'a asplat_core::PointCloud,
    cfg: &mut asplat_core::FitConfig,
    a: &FitArgs,
    budget: u64,
    bars: &Bars,
    mesh: Option<&'a asplat_core::mesh_distance::MeshDistance<'a>>,
    layout: &Layout,
) -> Result<asplat_core::FitOutput> {
    let probe = asplat_core::SplatSet {
        degree: cfg.degree,
        splats: Vec::new(),
        has_color: cloud.colors.is_some(),
        source_bbox: Some(cloud.bbox()),
        sensors: cloud.sensors.clone(),
    };
    let size = |set: &asplat_core::SplatSet| -> Result<u64> {
        Ok(asplat_io::encoded_len(&a.output, set, layout).map_err(anyhow::Error::msg)? as u64)
    };
    let per = asplat_io::record_len(&a.output, cfg.degree, probe.has_color, layout) as u64;
    let per_clip = asplat_io::clip_record_len(&a.output, layout) as u64;
    let most = (budget / per) as usize;
    let fixed =
        asplat_io::fixed_len(&a.output, &probe, most, layout).map_err(anyhow::Error::msg)? as u64;
    if budget < fixed + per {
        bail!(
            "--bytes {budget}: the file takes {fixed} bytes with no splat and {per} more per splat"
        );
    }
    cfg.clip_cost = per_clip as f64 / per as f64;
    let exact = asplat_io::fixed_records(&a.output, layout);
    let mut m = ((budget - fixed) / per) as usize;
    let mut best: Option<(u64, asplat_core::FitOutput)> = None;
    for _ in 0..4 {
        cfg.selection = budget_selection(a, m);
        let out = fit_on(cloud, cfg, bars, mesh)?;
        let got = size(&out.splats)?;
        let len = out.splats.splats.len().max(1) as f64;
        // the bytes a splat took in this file, its clip lines' included
        let took = (got.saturating_sub(fixed) as f64 / len).max(1.0);
        let fits = got <= budget;
        if fits && best.as_ref().is_none_or(|b| got > b.0) {
            best = Some((got, out));
        }
        // within 2 % of the budget is as close as a coded file's aim gets
        if fits && (exact || budget - got <= budget / 50) {
            break;
        }
        let aim = ((budget - fixed) as f64 / took * if fits { 1.0 } else { 0.99 }) as usize;
        if aim == m {
            break;
        }
        m = aim.max(1);
    }
    match best {
        Some((_, out)) => Ok(out),
        None => bail!("--bytes {budget}: no hole-free set was found to fit"),
    }
}

/// Whether `e` says a budget fit without LOP found no set that small.
fn no_budget_set(e: &anyhow::Error) -> bool {
    matches!(
        e.downcast_ref::<asplat_core::CoreError>(),
        Some(asplat_core::CoreError::NoBudgetSet(_))
    )
}

/// The selection of `--bytes` at a budget of `m` splats (`--search`).
fn budget_selection(a: &FitArgs, m: usize) -> Selection {
    match a.search.as_str() {
        "error" => Selection::ErrorBoundAtMost(m),
        _ => Selection::HoleFreeAtMost(m),
    }
}

/// Parses `--orient` (a `toward` point in file coordinates is moved into
/// the cloud's re-centred frame).
fn orientation(s: &str, offset: glam::DVec3) -> Result<Orientation> {
    Ok(match s {
        "auto" => Orientation::Auto,
        "up" => Orientation::Up,
        "mst" => Orientation::Mst,
        _ => {
            let p: Vec<f64> = s
                .strip_prefix("toward")
                .map(|r| r.trim_start_matches([' ', '=', ':']))
                .unwrap_or("")
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .unwrap_or_default();
            if p.len() != 3 || !p.iter().all(|x| x.is_finite()) {
                bail!("--orient {s}: expected auto, up, mst or toward:X,Y,Z (one word)");
            }
            Orientation::Toward((glam::DVec3::new(p[0], p[1], p[2]) - offset).as_vec3())
        }
    })
}
