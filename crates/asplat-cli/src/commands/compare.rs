//! `asplat compare`: PSNR, SSIM, hole and excess fractions of two PNGs,
//! and the share of the error at the silhouette.
use anyhow::{bail, Result};
use asplat_render::compare::compare;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `asplat compare`.
#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    /// The reference image (e.g. the mesh rendering).
    pub a: PathBuf,
    /// The image to judge.
    pub b: PathBuf,
    /// Write |A − B| (×4) as a PNG.
    #[arg(long)]
    pub diff: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Runs `asplat compare`.
pub fn run(a: CompareArgs) -> Result<()> {
    let (wa, ha, pa) = asplat_io::read_png(&a.a)?;
    let (wb, hb, pb) = asplat_io::read_png(&a.b)?;
    if (wa, ha) != (wb, hb) {
        bail!(
            "{}: is {wb}x{hb}, but {} is {wa}x{ha}",
            a.b.display(),
            a.a.display()
        );
    }
    let c = compare(&pa, &pb, wa as usize, ha as usize)?;
    if let Some(d) = &a.diff {
        let diff: Vec<u8> = pa
            .iter()
            .zip(&pb)
            .map(|(x, y)| ((*x as i32 - *y as i32).unsigned_abs() * 4).min(255) as u8)
            .collect();
        asplat_io::write_png(d, wa, ha, &diff)?;
    }
    let psnr = if c.psnr.is_finite() {
        json!(c.psnr)
    } else {
        json!(null)
    };
    let v = json!({"a": a.a, "b": a.b, "width": wa, "height": ha, "psnr": psnr, "identical": !c.psnr.is_finite(), "ssim": c.ssim, "hole_fraction": c.hole_fraction, "reference_pixels": c.reference_pixels,
        "excess_fraction": c.excess_fraction, "silhouette_share": c.silhouette_share});
    if a.json {
        println!("{}", serde_json::to_string(&v)?);
    } else {
        println!(
            "PSNR {:.2} dB, SSIM {:.4}, holes {:.4} % and excess {:.4} % of {} reference pixels; {:.1} % of the squared error at the silhouette",
            c.psnr,
            c.ssim,
            100.0 * c.hole_fraction,
            100.0 * c.excess_fraction,
            c.reference_pixels,
            100.0 * c.silhouette_share
        );
    }
    Ok(())
}
