//! Fitting, rendering and comparing one model for `asplat eval`.
use super::baseline::decimate_to_bytes;
use super::draco::draco_at_bytes;
use super::grids::{self, Tile};
use super::rows::{MeshRow, ModelResult, RepRow, ResolutionRow};
use super::Plan;
use crate::experiment::reference::references;
use crate::experiment::{camera, time_frames, Pick, SIZE, VIEWS};
use crate::report::median;
use anyhow::Result;
use asplat_core::{PointCloud, SplatSet};
use asplat_gpu::{BackendChoice, Device};
use asplat_render::compare::compare;
use asplat_render::{Image, RenderConfig, SplatRenderer};
use glam::Vec3;
use indicatif::ProgressBar;
use serde_json::{json, Value};
use std::path::Path;

/// Whether Draco's coders run here (asked once).
fn draco_installed() -> bool {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ONCE.get_or_init(super::draco::available)
}

/// The device the GPU timings use, when one is.
pub struct Gpu {
    device: Device,
}

impl Gpu {
    /// A hardware adapter, or with `any` also a software one.
    pub fn open(any: bool) -> Option<Self> {
        let choice = if any {
            BackendChoice::Gpu
        } else {
            BackendChoice::Auto
        };
        let device = Device::open(choice).ok()?;
        device.gpu()?;
        Some(Self { device })
    }

    /// The adapter in words.
    pub fn describe(&self) -> String {
        self.device.gpu().map(|c| c.describe()).unwrap_or_default()
    }
}

/// One fitted representation with its measurements.
struct Rep {
    pick: Pick,
    degree: usize,
    set: SplatSet,
    row: RepRow,
    /// the picture from the first view
    first: Image,
}

struct Ctx<'a> {
    cloud: &'a PointCloud,
    bb: (Vec3, Vec3),
    refs: &'a [Image],
    plan: &'a Plan,
    gpu: Option<&'a Gpu>,
}

fn measure(c: &Ctx, degree: usize, pick: Pick) -> Result<Rep> {
    let (set, fit_s) = pick.fit(c.cloud, degree)?;
    let e = asplat_core::metrics::evaluate(&c.cloud.positions, &set);
    let se = asplat_core::metrics::surface_error(&c.cloud.positions, &c.cloud.faces, &set, &e);
    // the file sizes counted and the compact file decoded in memory
    let bytes = asplat_io::splatfile::encoded_len(&set) as u64;
    let layout = asplat_io::compact::Layout::default();
    let asz = asplat_io::compact::encode_as(&set, &layout).map_err(anyhow::Error::msg)?;
    let compact_bytes = asz.len() as u64;
    let decoded = asplat_io::compact::decode(&asz).map_err(anyhow::Error::msg)?;
    let compact_psnr_views = psnr_views(c, |cam| {
        let mut img = Image::default();
        SplatRenderer::new(&decoded).render(cam, &RenderConfig::default(), &mut img);
        img
    })?;
    // the baseline: the input mesh decimated to each of those sizes
    let mesh_at = |budget: u64| -> Result<Option<MeshRow>> {
        if c.cloud.faces.is_empty() {
            return Ok(None);
        }
        let d = decimate_to_bytes(c.cloud, budget);
        Ok(Some(MeshRow {
            bytes: d.bytes,
            triangles: d.faces.len(),
            psnr_views: psnr_views(c, |cam| d.render(cam))?,
        }))
    };
    let mesh_at_file = mesh_at(bytes)?;
    let mesh_at_compact = mesh_at(compact_bytes)?;
    // what a user would ship instead of the compact file
    let draco_at_compact = match !c.cloud.faces.is_empty() && draco_installed() {
        true => match draco_at_bytes(c.cloud, compact_bytes)? {
            Some(d) => Some(MeshRow {
                bytes: d.bytes,
                triangles: d.faces.len(),
                psnr_views: psnr_views(c, |cam| d.render(cam))?,
            }),
            None => None,
        },
        false => None,
    };
    let cfg = RenderConfig::default();
    let mut r = SplatRenderer::new(&set);
    let mut gpu = match c.gpu {
        Some(g) => Some(g.device.backend(&set)?),
        None => None,
    };
    let mut img = Image::default();
    let (mut ms, mut gpu_ms, mut psnr, mut ssim, mut holes) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut first = Image::default();
    for (k, &v) in VIEWS.iter().enumerate() {
        let cam = camera(c.bb, v, SIZE, SIZE);
        let t = time_frames(&mut r, &cam, &cfg, &mut img, c.plan.frames)?;
        ms.push(median(t.wall_ms));
        if let Some(g) = &mut gpu {
            let mut scratch = Image::default();
            let t = time_frames(g.as_mut(), &cam, &cfg, &mut scratch, c.plan.frames)?;
            gpu_ms.push(t.device_or_wall_ms());
        }
        let cmp = compare(&c.refs[k].rgb, &img.rgb, SIZE as usize, SIZE as usize)?;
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
        Pick::Error(e) => ("error", e),
    };
    let row = RepRow {
        label: pick.label(degree),
        kind: kind.into(),
        param,
        degree,
        splats: set.len(),
        percent: 100.0 * set.len() as f64 / c.cloud.len() as f64,
        fit_seconds: fit_s,
        file_bytes: bytes,
        rms_error_rel: e.rms_rel,
        max_error_rel: e.max_rel,
        uncovered_points: e.uncovered,
        surface_p99_error_rel: se.p99_rel,
        surface_p99_area_rel: se.p99_area_rel,
        surface_max_error_rel: se.max_rel,
        hausdorff_rel: se.hausdorff_rel,
        phi: e.phi,
        cpu_ms: median(ms.clone()),
        cpu_ms_views: ms,
        gpu_ms: (!gpu_ms.is_empty()).then(|| median(gpu_ms.clone())),
        psnr: mean(&psnr),
        ssim: mean(&ssim),
        hole_fraction: mean(&holes),
        psnr_views: psnr,
        compact_bytes,
        compact_psnr_views,
        mesh_at_file,
        mesh_at_compact,
        draco_at_compact,
    };
    Ok(Rep {
        pick,
        degree,
        set,
        row,
        first,
    })
}

/// PSNR against the references of the pictures `draw` makes from each
/// view.
fn psnr_views(c: &Ctx, draw: impl Fn(&asplat_render::Camera) -> Image) -> Result<Vec<f64>> {
    VIEWS
        .iter()
        .enumerate()
        .map(|(k, &v)| {
            let img = draw(&camera(c.bb, v, SIZE, SIZE));
            Ok(compare(&c.refs[k].rgb, &img.rgb, SIZE as usize, SIZE as usize)?.psnr)
        })
        .collect()
}

fn ms_at(set: &SplatSet, bb: (Vec3, Vec3), size: u32, frames: usize) -> Result<f64> {
    let cam = camera(bb, VIEWS[0], size, size);
    let mut img = Image::default();
    let t = time_frames(
        &mut SplatRenderer::new(set),
        &cam,
        &RenderConfig::default(),
        &mut img,
        frames.max(1),
    )?;
    Ok(median(t.wall_ms))
}

/// Everything measured on one model, as stored in `models/NAME.json`.
pub fn model(
    file: &Path,
    name: &str,
    plan: &Plan,
    gpu: Option<&Gpu>,
    dir: &Path,
    bar: &ProgressBar,
) -> Result<ModelResult> {
    let spec = file.display().to_string();
    let (cloud, dropped) = asplat_io::read_cloud(file)?;
    if cloud.len() < 20 {
        anyhow::bail!("{spec}: only {} points", cloud.len());
    }
    let bb = cloud.bbox();
    let (refs, reference) = references(&cloud, &spec, bb, &VIEWS)?;
    let c = Ctx {
        cloud: &cloud,
        bb,
        refs: &refs,
        plan,
        gpu,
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
    for &e in &plan.error_tolerances {
        picks.push((asplat_core::pipeline::DEFAULT_DEGREE, Pick::Error(e)));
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
                resolution.push(ResolutionRow {
                    label: r.pick.label(d),
                    size,
                    ms: ms_at(&r.set, bb, size, plan.frames)?,
                });
            }
        }
    }
    let grids = pictures(&c, &reps, name, dir)?;
    Ok(ModelResult {
        name: name.into(),
        file: spec,
        points: cloud.len(),
        faces: cloud.faces.len(),
        dropped_points: dropped,
        reference: reference.into(),
        bbox_diagonal: (bb.1 - bb.0).length() as f64,
        representations: reps.into_iter().map(|r| r.row).collect(),
        resolution,
        grids,
        draco_points_bytes: match cloud.faces.is_empty() && draco_installed() {
            true => Some(super::draco::draco_points_bytes(&cloud)?),
            false => None,
        },
        fingerprint: Value::Null,
    })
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
            &camera(c.bb, VIEWS[0], SIZE, SIZE),
            &RenderConfig::default(),
            &mut img,
        );
        img
    };
    let psnr_of = |img: &Image| {
        compare(&reference.rgb, &img.rgb, SIZE as usize, SIZE as usize).map_or(f64::NAN, |c| c.psnr)
    };
    // equal count: the quadric s = 1 count, placed by LOP for every degree
    let anchor = reps
        .iter()
        .find(|r| r.degree == 2 && r.pick == Pick::HoleFree(1.0))
        .or_else(|| reps.iter().find(|r| r.degree == 2));
    if let Some(a) = anchor {
        let m = a.set.len();
        let mut tiles = Vec::new();
        for d in 1..=3 {
            let (set, _) = Pick::Count(m).fit(c.cloud, d)?;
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
        let target = a.row.psnr;
        let mut tiles = Vec::new();
        let mut chosen = Vec::new();
        for d in 1..=3 {
            if let Some(r) = reps
                .iter()
                .filter(|r| r.degree == d && matches!(r.pick, Pick::HoleFree(_)))
                .min_by(|x, y| {
                    let dx = (x.row.psnr - target).abs();
                    let dy = (y.row.psnr - target).abs();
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
            None => render_first(&pick.fit(c.cloud, 2)?.0),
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
