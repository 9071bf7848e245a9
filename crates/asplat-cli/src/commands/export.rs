//! `asplat export`: splats to the files other tools read.
use crate::experiment::fitting::fit_default;
use crate::input;
use crate::report::check_writable;
use anyhow::{bail, Result};
use asplat_io::export::{ExportFormat, ExportOptions};
use asplat_io::Loaded;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `asplat export`.
#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    /// A splat file (.ply or .asz), or a cloud, fitted first with the
    /// defaults.
    pub input: String,
    /// Output file.
    #[arg(short, long)]
    pub output: PathBuf,
    /// 3dgs: the 3D Gaussian Splatting PLY (SuperSplat, brush, gsplat,
    /// web viewers); mesh: every patch triangulated inside its disc (.ply,
    /// .obj or .glb, by OUT's extension); points: the surface resampled as
    /// a dense cloud; compact: asplat's quantised `.asz`.
    #[arg(long, value_enum)]
    pub format: Format,
    /// Spherical-harmonic degree of the 3DGS colours (only 0: the splats
    /// carry one colour each).
    #[arg(long, default_value_t = 0)]
    pub sh: u8,
    /// With --format mesh: rings of the polar grid on each disc (4 spokes
    /// per ring on the outermost: the default 4 gives 65 vertices and 112
    /// triangles a splat).
    #[arg(long, default_value_t = asplat_core::tessellate::DEFAULT_RINGS)]
    pub resolution: usize,
    /// With --format mesh: every disc whole (overlapping patches, as the
    /// splats are) instead of each patch's own cell on the blended surface.
    #[arg(long)]
    pub whole_discs: bool,
    /// With --format points: the samples' spacing in model units (default:
    /// a third of the mean splat radius).
    #[arg(long)]
    pub spacing: Option<f64>,
    /// With --format compact: how the file is written.
    #[command(flatten)]
    pub compact: crate::compact_args::CompactArgs,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Export formats.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// 3D Gaussian Splatting PLY.
    #[value(name = "3dgs")]
    Gaussians,
    /// Every patch triangulated inside its disc: PLY, OBJ or glTF binary
    /// (by the output's extension), with normals and colours.
    Mesh,
    /// asplat's compact splat file.
    Compact,
    /// The surface resampled as a dense point cloud (PLY, with normals and
    /// colours).
    Points,
}

impl From<Format> for ExportFormat {
    fn from(f: Format) -> Self {
        match f {
            Format::Gaussians => ExportFormat::Gaussians,
            Format::Mesh => ExportFormat::Mesh,
            Format::Compact => ExportFormat::Compact,
            Format::Points => ExportFormat::Points,
        }
    }
}

/// Runs `asplat export`.
pub fn run(a: ExportArgs) -> Result<()> {
    if a.sh != 0 {
        bail!("--sh {}: only 0 is written (a splat has one colour)", a.sh);
    }
    let opts = ExportOptions {
        resolution: a.resolution,
        whole_discs: a.whole_discs,
        spacing: a.spacing,
        layout: a.compact.layout()?,
    };
    let format = ExportFormat::from(a.format);
    asplat_io::export::check(&a.output, format, &opts)?;
    check_writable(&a.output)?;
    let set = match input::load(&a.input)?.loaded {
        Loaded::Splats(s) => s,
        Loaded::Points(c) => fit_default(&c, &a.input)?,
    };
    let t = Instant::now();
    let w = asplat_io::export::export(&a.output, &set, format, &opts)?;
    let secs = t.elapsed().as_secs_f64();
    let bytes = std::fs::metadata(&a.output).map(|m| m.len()).unwrap_or(0);
    if a.json {
        let v = json!({
            "input": a.input,
            "output": a.output,
            "splats": set.len(),
            "written": w.records,
            "records": w.unit,
            "vertices": w.vertices,
            "bytes": bytes,
            "seconds": secs,
        });
        println!("{}", serde_json::to_string(&v)?);
    } else {
        println!(
            "{}: {} splats -> {} ({} {}, {} bytes, {:.1} ms)",
            a.input,
            set.len(),
            a.output.display(),
            w.records,
            w.unit,
            bytes,
            secs * 1e3
        );
    }
    Ok(())
}
