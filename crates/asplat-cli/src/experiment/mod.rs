//! The experiment plumbing that `render`, `bench`, `eval` and `demo`
//! share, so no command imports another:
//!
//! * this file: the standard views and cameras, how a representation picks
//!   its splats ([`Pick`]), timing loops, the paper's Table 2;
//! * [`fitting`]: fit and measure one cloud, the fit summary (JSON, text);
//! * [`reference`]: reference pictures (the mesh, or surfels of the points);
//! * [`scene`]: what `render` draws (splats on a [`Backend`], or a mesh).
pub mod fitting;
pub mod reference;
pub mod scene;

use crate::report::median;
use anyhow::{Context, Result};
use asplat_core::pipeline::NoProgress;
use asplat_core::{fit_cloud, FitConfig, PointCloud, Selection, SplatSet};
use asplat_render::{Backend, Camera, Image, RenderConfig, UpAxis, View};
use glam::Vec3;
use std::time::Instant;

/// The views (azimuth, elevation) every representation is measured from.
pub const VIEWS: [(f32, f32); 3] = [(0.0, 15.0), (120.0, 15.0), (240.0, 30.0)];
/// Picture size of the measurements.
pub const SIZE: u32 = 512;

/// The camera of view (azimuth, elevation) framing the box `bb`.
pub fn camera(bb: (Vec3, Vec3), (az, el): (f32, f32), width: u32, height: u32) -> Camera {
    let view = View {
        azimuth: az,
        elevation: el,
        ..View::default()
    };
    Camera::framing(bb.0, bb.1, &view, width, height)
}

/// Parses `--up`.
pub fn parse_up(s: &str) -> Result<UpAxis> {
    UpAxis::parse(s).with_context(|| format!("--up {s}: expected x, y, z or -y"))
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
    /// The error-bound selection at this tolerance (relative).
    Error(f64),
}

impl Pick {
    /// "quadric s=1", "linear LOP 5%", …
    pub fn label(self, degree: usize) -> String {
        let d = ["", "linear", "quadric", "cubic", "quartic"][degree.min(4)];
        match self {
            Pick::HoleFree(s) => format!("{d} s={s}"),
            Pick::Lop(p) => format!("{d} LOP {}%", (p * 100.0).round()),
            Pick::Count(m) => format!("{d} LOP {m}"),
            Pick::Error(e) => format!("{d} E={}%", e * 100.0),
        }
    }

    /// The selection for a cloud of `n` points.
    pub fn selection(self, n: usize) -> Selection {
        match self {
            Pick::HoleFree(quality) => Selection::HoleFree { quality },
            Pick::Lop(share) => Selection::Count(((n as f64 * share).round() as usize).max(1)),
            Pick::Count(m) => Selection::Count(m.max(1)),
            Pick::Error(tolerance) => Selection::ErrorBound { tolerance },
        }
    }

    /// Fits `cloud` with the defaults at `degree` and this pick; also the
    /// fit's seconds.
    pub fn fit(self, cloud: &PointCloud, degree: usize) -> Result<(SplatSet, f64)> {
        let cfg = FitConfig {
            degree,
            selection: self.selection(cloud.len()),
            ..FitConfig::default()
        };
        let t = Instant::now();
        let out = fit_cloud(cloud, &cfg, &NoProgress)?;
        Ok((out.splats, t.elapsed().as_secs_f64()))
    }
}

/// Runs `f` once to warm up, then `reps` times; the seconds of each timed
/// run and the last result.
pub fn timed<T>(reps: usize, mut f: impl FnMut() -> T) -> (Vec<f64>, T) {
    let mut last = f();
    let mut t = Vec::with_capacity(reps);
    for _ in 0..reps {
        let s = Instant::now();
        last = f();
        t.push(s.elapsed().as_secs_f64());
    }
    (t, last)
}

/// Frame times of a back end from one camera: a warm-up frame, then
/// `frames` timed ones.
pub struct FrameTimes {
    /// Wall milliseconds per frame.
    pub wall_ms: Vec<f64>,
    /// Device milliseconds per frame (GPU timestamps), where there are any.
    pub gpu_ms: Vec<f64>,
}

impl FrameTimes {
    /// The median device time, else the median wall time.
    pub fn device_or_wall_ms(&self) -> f64 {
        if self.gpu_ms.is_empty() {
            median(self.wall_ms.clone())
        } else {
            median(self.gpu_ms.clone())
        }
    }
}

/// Times `frames` frames of `backend` from `cam` after one warm-up frame.
pub fn time_frames(
    backend: &mut dyn Backend,
    cam: &Camera,
    cfg: &RenderConfig,
    img: &mut Image,
    frames: usize,
) -> Result<FrameTimes> {
    backend.time_frame(cam, cfg, img)?;
    let mut out = FrameTimes {
        wall_ms: Vec::with_capacity(frames),
        gpu_ms: Vec::new(),
    };
    for _ in 0..frames {
        let f = backend.time_frame(cam, cfg, img)?;
        out.wall_ms.push(f.wall_ms);
        out.gpu_ms.extend(f.gpu_ms);
    }
    Ok(out)
}

/// One row of the paper's Table 2 (GTX 280, 512 × 512).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRow {
    /// Model name.
    pub model: &'static str,
    /// Quadric splats at s = 1.
    pub splats: u32,
    /// Their share of the points, %.
    pub percent: f64,
    /// Frames per second: quadric, cubic, linear (s = 0.25).
    pub fps: [u32; 3],
}

/// The paper's Table 2.
pub const PAPER_TABLE2: [PaperRow; 10] = {
    const fn r(model: &'static str, splats: u32, percent: f64, fps: [u32; 3]) -> PaperRow {
        PaperRow {
            model,
            splats,
            percent,
            fps,
        }
    }
    [
        r("david", 29_769, 0.8, [220, 135, 22]),
        r("angel", 7_270, 3.0, [390, 191, 92]),
        r("armadillo", 6_567, 3.8, [350, 186, 110]),
        r("bunny", 1_315, 3.6, [401, 190, 261]),
        r("dragon", 17_653, 4.0, [198, 119, 40]),
        r("buddha", 14_897, 2.7, [240, 159, 45]),
        r("horse", 2_983, 6.1, [460, 220, 260]),
        r("igea", 4_819, 3.6, [221, 148, 135]),
        r("lucy", 9_123, 3.5, [290, 143, 102]),
        r("sphere", 112, 3.5, [540, 341, 440]),
    ]
};

/// The paper's row for a model of the same name (the shared dragon is
/// `dragon_res3`; decimated variants such as `bunny_res2` have none).
pub fn paper_row(name: &str) -> Option<PaperRow> {
    let n = name.to_ascii_lowercase();
    let n = n
        .strip_suffix("_res3")
        .filter(|b| *b == "dragon")
        .unwrap_or(&n);
    PAPER_TABLE2.iter().copied().find(|p| n == p.model)
}
