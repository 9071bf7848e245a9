//! Fitting, rendering and comparing one model for `asplat eval`.
use super::grids::{self, Tile};
use super::Plan;
use crate::commands::render::surfel_reference;
use crate::report::median;
use anyhow::Result;
use asplat_core::pipeline::NoProgress;
use asplat_core::{fit_cloud, FitConfig, PointCloud, Selection, SplatSet};
use asplat_gpu::{AdapterChoice, GpuContext, GpuRenderer};
use asplat_render::compare::compare;
use asplat_render::mesh::{render_mesh, vertex_normals};
use asplat_render::{Camera, Image, RenderConfig, SplatRenderer, View};
use glam::Vec3;
use indicatif::ProgressBar;
use serde_json::{json, Value};
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The views (azimuth, elevation) every representation is measured from.
pub const VIEWS: [(f32, f32); 3] = [(0.0, 15.0), (120.0, 15.0), (240.0, 30.0)];
/// Picture size of the measurements.
pub const SIZE: u32 = 512;

/// The GPU renderer's device, when one is used.
pub struct Gpu {
    ctx: Arc<GpuContext>,
}

impl Gpu {
    /// A hardware adapter, or with `any` also a software one.
    pub fn open(any: bool) -> Option<Self> {
        let choice = if any {
            AdapterChoice::Any
        } else {
            AdapterChoice::Hardware
        };
        GpuContext::new(choice)
            .ok()
            .map(|c| Self { ctx: Arc::new(c) })
    }

    /// The adapter in words.
    pub fn describe(&self) -> String {
        self.ctx.describe()
    }
}

/// How a representation picks its splats.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pick {
    /// Hole-free selection with quality s.
    HoleFree(f64),
    /// LOP to this share of the points.
    Lop(f64),
    /// LOP to exactly this many splats (the equal-count grid).
    Count(usize),
}

impl Pick {
    fn label(self, degree: usize) -> String {
        let d = ["", "linear", "quadric", "cubic", "quartic"][degree.min(4)];
        match self {
            Pick::HoleFree(s) => format!("{d} s={s}"),
            Pick::Lop(p) => format!("{d} LOP {}%", (p * 100.0).round()),
            Pick::Count(m) => format!("{d} LOP {m}"),
        }
    }
}

fn camera(bb: (Vec3, Vec3), (az, el): (f32, f32), size: u32) -> Camera {
    let view = View {
        azimuth: az,
        elevation: el,
        ..View::default()
    };
    Camera::framing(bb.0, bb.1, &view, size, size)
}

/// One fitted representation with its measurements.
struct Rep {
    pick: Pick,
    degree: usize,
    set: SplatSet,
    row: Value,
    /// the picture from the first view
    first: Image,
}

struct Ctx<'a> {
    cloud: &'a PointCloud,
    bb: (Vec3, Vec3),
    refs: &'a [Image],
    plan: &'a Plan,
    gpu: Option<&'a Gpu>,
    tmp: &'a Path,
}

fn fit(cloud: &PointCloud, degree: usize, pick: Pick) -> Result<(SplatSet, f64)> {
    let selection = match pick {
        Pick::HoleFree(quality) => Selection::HoleFree { quality },
        Pick::Lop(share) => {
            Selection::Count(((cloud.len() as f64 * share).round() as usize).max(1))
        }
        Pick::Count(m) => Selection::Count(m.max(1)),
    };
    let cfg = FitConfig {
        degree,
        selection,
        ..FitConfig::default()
    };
    let t = Instant::now();
    let out = fit_cloud(cloud, &cfg, &NoProgress)?;
    Ok((out.splats, t.elapsed().as_secs_f64()))
}

fn measure(c: &Ctx, degree: usize, pick: Pick) -> Result<Rep> {
    let (set, fit_s) = fit(c.cloud, degree, pick)?;
    let e = asplat_core::metrics::evaluate(&c.cloud.positions, &set);
    asplat_io::write_splats(c.tmp, &set)?;
    let bytes = std::fs::metadata(c.tmp).map(|m| m.len()).unwrap_or(0);
    let _ = std::fs::remove_file(c.tmp);
    let cfg = RenderConfig::default();
    let mut r = SplatRenderer::new(&set);
    let mut gpu = match c.gpu {
        Some(g) => Some(GpuRenderer::new(g.ctx.clone(), &set)?),
        None => None,
    };
    let mut img = Image::default();
    let (mut ms, mut gpu_ms, mut psnr, mut ssim, mut holes) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut first = Image::default();
    for (k, &v) in VIEWS.iter().enumerate() {
        let cam = camera(c.bb, v, SIZE);
        r.render(&cam, &cfg, &mut img);
        let mut t = Vec::new();
        for _ in 0..c.plan.frames {
            let s = Instant::now();
            r.render(&cam, &cfg, &mut img);
            t.push(s.elapsed().as_secs_f64() * 1e3);
        }
        ms.push(median(t));
        if let Some(g) = &mut gpu {
            g.render(&cam, &cfg)?;
            let mut t = Vec::new();
            for _ in 0..c.plan.frames {
                let f = g.render(&cam, &cfg)?;
                t.push(f.gpu_ms.unwrap_or(f.wall_ms));
            }
            gpu_ms.push(median(t));
        }
        let cmp = compare(&c.refs[k].rgb, &img.rgb, SIZE as usize, SIZE as usize);
        psnr.push(cmp.psnr);
        ssim.push(cmp.ssim);
        holes.push(cmp.hole_fraction);
        if k == 0 {
            first = img.clone();
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (kind, param) = match pick {
        Pick::HoleFree(s) => ("holefree", s),
        Pick::Lop(p) => ("lop", p * 100.0),
        Pick::Count(m) => ("count", m as f64),
    };
    let row = json!({
        "label": pick.label(degree), "kind": kind, "param": param, "degree": degree,
        "splats": set.len(), "percent": 100.0 * set.len() as f64 / c.cloud.len() as f64,
        "fit_seconds": fit_s, "file_bytes": bytes,
        "rms_error_rel": e.rms_rel, "max_error_rel": e.max_rel, "uncovered_points": e.uncovered, "phi": e.phi,
        "cpu_ms": median(ms.clone()), "cpu_ms_views": ms,
        "gpu_ms": if gpu_ms.is_empty() { None } else { Some(median(gpu_ms.clone())) },
        "psnr": mean(&psnr), "ssim": mean(&ssim), "hole_fraction": mean(&holes),
        "psnr_views": psnr,
    });
    Ok(Rep {
        pick,
        degree,
        set,
        row,
        first,
    })
}

/// The reference pictures of a model: its mesh, or for a bare cloud a
/// surfel reference made from its own points.
fn references(
    cloud: &PointCloud,
    name: &str,
    bb: (Vec3, Vec3),
) -> Result<(Vec<Image>, &'static str)> {
    let base = RenderConfig::default().base_color;
    if !cloud.faces.is_empty() {
        let n = vertex_normals(&cloud.positions, &cloud.faces);
        let imgs = VIEWS
            .iter()
            .map(|&v| {
                render_mesh(
                    &cloud.positions,
                    &n,
                    &cloud.faces,
                    &camera(bb, v, SIZE),
                    base,
                )
            })
            .collect();
        return Ok((imgs, "mesh"));
    }
    let set = surfel_reference(cloud, name)?;
    let mut r = SplatRenderer::new(&set);
    let imgs = VIEWS
        .iter()
        .map(|&v| {
            let mut img = Image::default();
            r.render(&camera(bb, v, SIZE), &RenderConfig::default(), &mut img);
            img
        })
        .collect();
    Ok((imgs, "surfels from the input points"))
}

fn ms_at(set: &SplatSet, bb: (Vec3, Vec3), size: u32, frames: usize) -> f64 {
    let cam = camera(bb, VIEWS[0], size);
    let cfg = RenderConfig::default();
    let mut r = SplatRenderer::new(set);
    let mut img = Image::default();
    r.render(&cam, &cfg, &mut img);
    let t: Vec<f64> = (0..frames.max(1))
        .map(|_| {
            let s = Instant::now();
            r.render(&cam, &cfg, &mut img);
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    median(t)
}

/// Everything measured on one model, as stored in `models/NAME.json`.
pub fn model(
    file: &Path,
    name: &str,
    plan: &Plan,
    gpu: Option<&Gpu>,
    dir: &Path,
    bar: &ProgressBar,
) -> Result<Value> {
    let spec = file.display().to_string();
    let (cloud, dropped) = asplat_io::read_cloud(file)?;
    if cloud.len() < 20 {
        anyhow::bail!("{spec}: only {} points", cloud.len());
    }
    let bb = cloud.bbox();
    let (refs, reference) = references(&cloud, &spec, bb)?;
    let tmp = dir.join("models").join(format!(".{name}.tmp.ply"));
    let c = Ctx {
        cloud: &cloud,
        bb,
        refs: &refs,
        plan,
        gpu,
        tmp: &tmp,
    };
    let mut reps = Vec::new();
    let mut picks: Vec<(usize, Pick)> = Vec::new();
    for &s in &plan.qualities {
        for &d in &plan.degrees {
            picks.push((d, Pick::HoleFree(s)));
        }
    }
    for &p in &plan.lop_shares {
        for &d in &plan.lop_degrees {
            picks.push((d, Pick::Lop(p)));
        }
    }
    for (d, p) in picks {
        bar.set_message(format!("{name} {}", p.label(d)));
        reps.push(measure(&c, d, p)?);
        bar.inc(1);
    }
    // frame time against resolution: quadric s = 1 and the densest linear
    let find = |d: usize, p: Pick| reps.iter().find(|r| r.degree == d && r.pick == p);
    let s_min = plan.qualities.iter().cloned().fold(f64::INFINITY, f64::min);
    let mut resolution = Vec::new();
    for (d, p) in [(2, Pick::HoleFree(1.0)), (1, Pick::HoleFree(s_min))] {
        if let Some(r) = find(d, p) {
            for &size in &plan.resolutions {
                resolution.push(json!({
                    "label": r.pick.label(d), "size": size,
                    "ms": ms_at(&r.set, bb, size, plan.frames),
                }));
            }
        }
    }
    let grids = pictures(&c, &reps, name, dir)?;
    Ok(json!({
        "name": name,
        "file": spec,
        "points": cloud.len(),
        "faces": cloud.faces.len(),
        "dropped_points": dropped,
        "reference": reference,
        "bbox_diagonal": (bb.1 - bb.0).length(),
        "representations": reps.iter().map(|r| r.row.clone()).collect::<Vec<_>>(),
        "resolution": resolution,
        "grids": grids,
    }))
}

/// The picture grids of figs. 5/6 (equal count), 8 (equal quality) and 9
/// (LOP at 2, 5, 10 %).
fn pictures(c: &Ctx, reps: &[Rep], name: &str, dir: &Path) -> Result<Vec<Value>> {
    let reference = &c.refs[0];
    let mut out = Vec::new();
    let tile = |label: String, img: &Image| Tile {
        label,
        rgb: img.rgb.clone(),
    };
    let render_first = |set: &SplatSet| {
        let mut img = Image::default();
        SplatRenderer::new(set).render(
            &camera(c.bb, VIEWS[0], SIZE),
            &RenderConfig::default(),
            &mut img,
        );
        img
    };
    let psnr_of =
        |img: &Image| compare(&reference.rgb, &img.rgb, SIZE as usize, SIZE as usize).psnr;
    // equal count: the quadric s = 1 count, placed by LOP for every degree
    let anchor = reps
        .iter()
        .find(|r| r.degree == 2 && r.pick == Pick::HoleFree(1.0))
        .or_else(|| reps.iter().find(|r| r.degree == 2));
    if let Some(a) = anchor {
        let m = a.set.len();
        let mut tiles = Vec::new();
        for d in 1..=3 {
            let (set, _) = fit(c.cloud, d, Pick::Count(m))?;
            let img = render_first(&set);
            tiles.push(tile(
                format!(
                    "{} {} splats, {:.1} dB",
                    Pick::Count(m).label(d).split(' ').next().unwrap_or(""),
                    m,
                    psnr_of(&img)
                ),
                &img,
            ));
        }
        let file = format!("{name}_equal_count.png");
        grids::write(&dir.join("grids").join(&file), reference, &tiles)?;
        out.push(json!({"kind": "equal_count", "file": file, "splats": m}));
        // equal quality: per degree, the hole-free setting closest to the anchor's PSNR
        let target = a.row["psnr"].as_f64().unwrap_or(0.0);
        let mut tiles = Vec::new();
        let mut chosen = Vec::new();
        for d in 1..=3 {
            if let Some(r) = reps
                .iter()
                .filter(|r| r.degree == d && matches!(r.pick, Pick::HoleFree(_)))
                .min_by(|x, y| {
                    let dx = (x.row["psnr"].as_f64().unwrap_or(0.0) - target).abs();
                    let dy = (y.row["psnr"].as_f64().unwrap_or(0.0) - target).abs();
                    dx.total_cmp(&dy)
                })
            {
                tiles.push(tile(
                    format!(
                        "{}: {} splats, {:.1} dB",
                        r.pick.label(d),
                        r.set.len(),
                        psnr_of(&r.first)
                    ),
                    &r.first,
                ));
                chosen.push(json!({"label": r.pick.label(d), "splats": r.set.len()}));
            }
        }
        let file = format!("{name}_equal_quality.png");
        grids::write(&dir.join("grids").join(&file), reference, &tiles)?;
        out.push(
            json!({"kind": "equal_quality", "file": file, "target_psnr": target, "chosen": chosen}),
        );
    }
    // LOP sampling at 2, 5 and 10 % (quadrics)
    let mut tiles = Vec::new();
    for share in [0.02, 0.05, 0.10] {
        let pick = Pick::Lop(share);
        let img = match reps.iter().find(|r| r.degree == 2 && r.pick == pick) {
            Some(r) => r.first.clone(),
            None => render_first(&fit(c.cloud, 2, pick)?.0),
        };
        tiles.push(tile(
            format!("{}, {:.1} dB", pick.label(2), psnr_of(&img)),
            &img,
        ));
    }
    let file = format!("{name}_lop.png");
    grids::write(&dir.join("grids").join(&file), reference, &tiles)?;
    out.push(json!({"kind": "lop", "file": file}));
    Ok(out)
}
