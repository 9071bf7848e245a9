//! `asplat render`: splats (or a mesh / cloud) to a PNG, timed.
use crate::experiment::parse_up;
use crate::experiment::scene::{Framing, Scene};
use crate::input;
use crate::report::{check_writable, median};
use anyhow::{bail, Result};
use asplat_gpu::BackendChoice;
use asplat_render::{Camera, Image, RenderConfig, View};
use glam::Vec3;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Arguments of `asplat render`.
#[derive(clap::Args, Debug, Clone)]
pub struct RenderArgs {
    /// A splat file; or a mesh / point cloud (fitted with the defaults
    /// first, or drawn by the reference renderer with --reference).
    pub input: String,
    /// Output PNG.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Image width.
    #[arg(long, default_value_t = 512)]
    pub width: u32,
    /// Image height.
    #[arg(long, default_value_t = 512)]
    pub height: u32,
    /// Degrees around the up axis.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub azimuth: f32,
    /// Degrees above the horizon.
    #[arg(long, default_value_t = 15.0, allow_hyphen_values = true)]
    pub elevation: f32,
    /// Vertical field of view, degrees.
    #[arg(long, default_value_t = 30.0)]
    pub fov: f32,
    /// Distance from the model's centre in bounding radii (default: fit).
    #[arg(long)]
    pub distance: Option<f32>,
    /// Up axis: x, y, z or -y.
    #[arg(long, default_value = "y", allow_hyphen_values = true)]
    pub up: String,
    /// Frame the view on this file's bounding box instead of INPUT's.
    #[arg(long)]
    pub frame_from: Option<String>,
    /// Put the camera where the source's sensor N stood (0: the first),
    /// looking at the box's centre: a PCD's VIEWPOINT, an E57 scan's pose,
    /// a simulated scan's sensor (kept in the splat file by `fit`).
    #[arg(long, num_args = 0..=1, default_missing_value = "0", value_name = "N")]
    pub from_sensor: Option<usize>,
    /// Depth offset δ of pass 1, as a fraction of depth (default: half the
    /// mean splat radius over the viewing distance).
    #[arg(long)]
    pub delta: Option<f32>,
    /// σ of the blending Gaussian, in splat radii.
    #[arg(long, default_value_t = 0.6)]
    pub blend_width: f32,
    /// Nearest hit only, no blending.
    #[arg(long)]
    pub no_blend: bool,
    /// Keep back-facing splats (for clouds whose orientation is unreliable).
    #[arg(long)]
    pub no_cull: bool,
    /// Draw a mesh or point cloud with the reference renderer.
    #[arg(long)]
    pub reference: bool,
    /// Render N timed frames after a warm-up and report their times.
    #[arg(long, default_value_t = 0)]
    pub frames: usize,
    /// Render N views around the model (OUT_000.png …).
    #[arg(long, default_value_t = 0)]
    pub turntable: usize,
    /// Also write the depth (near = bright) as a PNG.
    #[arg(long)]
    pub depth: Option<PathBuf>,
    /// Also write the normals ((n + 1)/2 as RGB) as a PNG.
    #[arg(long)]
    pub normals: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Renderer: cpu, gpu (any adapter, lavapipe included) or auto (a
    /// hardware GPU when there is one, else the CPU).
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    pub backend: Backend,
}

/// Which renderer draws splats.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// The CPU ray tracer.
    Cpu,
    /// The wgpu ray tracer on any adapter.
    Gpu,
    /// A hardware GPU if present, else the CPU.
    Auto,
}

impl From<Backend> for BackendChoice {
    fn from(b: Backend) -> Self {
        match b {
            Backend::Cpu => BackendChoice::Cpu,
            Backend::Gpu => BackendChoice::Gpu,
            Backend::Auto => BackendChoice::Auto,
        }
    }
}

fn write_aux(img: &Image, depth: Option<&Path>, normals: Option<&Path>) -> Result<()> {
    if let Some(p) = depth {
        let fin: Vec<f32> = img
            .depth
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .collect();
        let (lo, hi) = fin
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &d| {
                (a.min(d), b.max(d))
            });
        let rgb: Vec<u8> = img
            .depth
            .iter()
            .flat_map(|&d| {
                let v = if d.is_finite() {
                    (255.0 * (1.0 - 0.8 * (d - lo) / (hi - lo).max(1e-30))) as u8
                } else {
                    0
                };
                [v, v, v]
            })
            .collect();
        asplat_io::write_png(p, img.width, img.height, &rgb)?;
    }
    if let Some(p) = normals {
        let rgb: Vec<u8> = img
            .normal
            .iter()
            .flat_map(|n| {
                if *n == Vec3::ZERO {
                    [0, 0, 0]
                } else {
                    let c = (*n * 0.5 + 0.5) * 255.0;
                    [c.x as u8, c.y as u8, c.z as u8]
                }
            })
            .collect();
        asplat_io::write_png(p, img.width, img.height, &rgb)?;
    }
    Ok(())
}

/// Builds the view from the arguments.
fn view_of(a: &RenderArgs) -> Result<View> {
    let up = parse_up(&a.up)?;
    if !(a.fov > 1.0 && a.fov < 179.0) {
        bail!("--fov must be between 1 and 179 degrees");
    }
    if a.width == 0 || a.height == 0 || a.width > 16384 || a.height > 16384 {
        bail!("--width and --height must be 1 to 16384");
    }
    Ok(View {
        azimuth: a.azimuth,
        elevation: a.elevation,
        fov: a.fov,
        distance: a.distance,
        up,
    })
}

/// The views to draw and where each goes: one, or a turntable.
fn views_of(a: &RenderArgs, view: View) -> Vec<(View, PathBuf)> {
    if a.turntable == 0 {
        return vec![(view, a.output.clone())];
    }
    let stem = a
        .output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    (0..a.turntable)
        .map(|i| {
            let v = View {
                azimuth: view.azimuth + 360.0 * i as f32 / a.turntable as f32,
                ..view
            };
            (v, a.output.with_file_name(format!("{stem}_{i:03}.png")))
        })
        .collect()
}

/// Runs `asplat render`.
pub fn run(a: RenderArgs) -> Result<()> {
    let view = view_of(&a)?;
    check_writable(&a.output)?;
    asplat_io::png::check_png_name(&a.output)?;
    for p in [&a.depth, &a.normals].into_iter().flatten() {
        asplat_io::png::check_png_name(p)?;
    }
    let (mut scene, mut framing) = Scene::load(&a.input, a.reference, a.backend.into())?;
    if let Some(f) = &a.frame_from {
        framing = Framing::of(&input::load(f)?.loaded);
    }
    let bb = framing.bbox;
    let sensor = match a.from_sensor {
        None => None,
        Some(k) => match framing.sensors.get(k) {
            Some(p) => Some(*p),
            None if framing.sensors.is_empty() => bail!(
                "--from-sensor: {} records no sensor position",
                a.frame_from.as_deref().unwrap_or(&a.input)
            ),
            None => bail!(
                "--from-sensor {k}: there are {} sensors (0 to {})",
                framing.sensors.len(),
                framing.sensors.len() - 1
            ),
        },
    };
    let camera = |v: &View| match sensor {
        Some(eye) => Camera::looking_at(eye, (bb.0 + bb.1) * 0.5, v, a.width, a.height),
        None => Camera::framing(bb.0, bb.1, v, a.width, a.height),
    };
    let cfg = RenderConfig {
        delta: a.delta,
        blend_width: a.blend_width,
        blend: !a.no_blend,
        cull_back: !a.no_cull,
        ..RenderConfig::default()
    };
    let mut img = Image::default();
    let mut times = Vec::new();
    let mut gpu_times = Vec::new();
    let mut stats = asplat_render::FrameStats::default();
    for (v, path) in &views_of(&a, view) {
        let cam = camera(v);
        stats = scene.draw(&cam, &cfg, &mut img, a.depth.is_some(), a.normals.is_some())?;
        if a.frames > 0 {
            let t = scene.time(&cam, &cfg, &mut img, a.frames)?;
            times.extend(t.wall_ms.iter().map(|ms| ms / 1e3));
            gpu_times.extend(t.gpu_ms.iter().map(|ms| ms / 1e3));
        }
        asplat_io::write_png(path, img.width, img.height, &img.rgb)?;
    }
    write_aux(&img, a.depth.as_deref(), a.normals.as_deref())?;
    let backend = scene.backend();
    let gpu = backend.filter(|b| b.name() == "gpu");
    let adapter = gpu.and_then(|b| b.adapter());
    let (splats, degree) = backend.map_or((0, None), |b| (b.len(), Some(b.degree())));
    let ms_med = median(times.clone()) * 1e3;
    let ms_min = times.iter().cloned().fold(f64::INFINITY, f64::min) * 1e3;
    let ms_max = times.iter().cloned().fold(f64::NEG_INFINITY, f64::max) * 1e3;
    let delta = backend.map(|b| b.delta(&camera(&view), &cfg));
    let v = json!({
        "input": a.input,
        "output": a.output,
        "width": a.width,
        "height": a.height,
        "splats": splats,
        "degree": degree,
        "frames": times.len(),
        "ms_median": if times.is_empty() { None } else { Some(ms_med) },
        "ms_min": if times.is_empty() { None } else { Some(ms_min) },
        "ms_max": if times.is_empty() { None } else { Some(ms_max) },
        "fps": if times.is_empty() { None } else { Some(1e3 / ms_med) },
        "backend": if gpu.is_some() { "gpu" } else { "cpu" },
        "adapter": adapter,
        "gpu_ms_median": if gpu_times.is_empty() { None } else { Some(median(gpu_times.clone()) * 1e3) },
        "tests_per_frame": if gpu.is_some() { None } else { Some(stats.tests) },
        "hits_per_frame": if gpu.is_some() { None } else { Some(stats.hits) },
        "tests_per_second": if times.is_empty() || gpu.is_some() { None } else { Some(stats.tests as f64 / (ms_med / 1e3)) },
        "covered_pixels": stats.covered_pixels,
        "delta": delta,
        "blend_width": a.blend_width,
        "threads": rayon::current_num_threads(),
    });
    if a.json {
        println!("{}", serde_json::to_string(&v)?);
    } else {
        print!(
            "{}: {} splats -> {} ({}x{}, {} covered pixels)",
            a.input,
            splats,
            a.output.display(),
            a.width,
            a.height,
            stats.covered_pixels
        );
        if let Some(ad) = &adapter {
            print!(" on {ad}");
        }
        if !times.is_empty() {
            print!("; {:.2} ms/frame median ({:.0} fps)", ms_med, 1e3 / ms_med);
            if gpu.is_none() {
                print!(", {:.1} M tests/s", stats.tests as f64 / ms_med / 1e3);
            }
            if !gpu_times.is_empty() {
                print!(", GPU {:.2} ms", median(gpu_times.clone()) * 1e3);
            }
        }
        println!();
    }
    Ok(())
}
