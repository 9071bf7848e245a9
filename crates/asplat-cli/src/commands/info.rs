//! `asplat info`: what a file holds.
use crate::input;
use anyhow::Result;
use asplat_io::Loaded;
use serde_json::json;

/// Arguments of `asplat info`.
#[derive(clap::Args, Debug)]
pub struct InfoArgs {
    /// A point cloud, mesh or splat file (or synth:NAME[:N]).
    pub file: String,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// The layout of the compact file at `path`, from its first ten bytes.
fn compact_layout(path: &str) -> Option<u16> {
    use std::io::Read;
    let mut head = [0u8; 10];
    let mut f = std::fs::File::open(path).ok()?;
    f.read_exact(&mut head).ok()?;
    asplat_io::compact::layout_of(&head)
}

/// Runs `asplat info`.
pub fn run(a: InfoArgs) -> Result<()> {
    let i = input::load(&a.file)?;
    let v = match &i.loaded {
        Loaded::Points(c) => {
            let (lo, hi) = c.bbox();
            json!({
                "file": a.file,
                "kind": "points",
                "format": input::format_of(&a.file),
                "count": c.len(),
                "faces": c.faces.len(),
                "has_normals": c.normals.is_some(),
                "has_colors": c.colors.is_some(),
                "has_intensity": c.intensity.is_some(),
                "has_classification": c.classification.is_some(),
                "sensors": c.sensors.iter().map(|s| (s.as_dvec3() + c.offset).to_array()).collect::<Vec<_>>(),
                "scans": c.sensors.len().max(1),
                "offset": c.offset.to_array(),
                "dropped_non_finite": i.dropped,
                "bbox_min": lo.to_array(),
                "bbox_max": hi.to_array(),
                "diagonal": (hi - lo).length(),
                "bytes": i.bytes,
            })
        }
        Loaded::Splats(s) => {
            let (lo, hi) = s.bbox();
            let mean_r = s.mean_radius();
            json!({
                "file": a.file,
                "kind": "splats",
                "format": match input::format_of(&a.file) {
                    "PLY" => "asplat splat file (PLY)",
                    f => f,
                },
                "count": s.len(),
                "bytes_per_splat": i.bytes as f64 / s.len().max(1) as f64,
                "sensors": s.sensors.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
                "degree": s.degree,
                "coefficients": s.coeff_count(),
                "has_colors": s.has_color,
                "mean_radius": mean_r,
                "bbox_min": lo.to_array(),
                "bbox_max": hi.to_array(),
                "diagonal": (hi - lo).length(),
                "bytes": i.bytes,
            })
        }
    };
    let mut v = v;
    // a compact file's layout (3: entropy coded; 1 and 2: fixed records)
    if let Some(l) = compact_layout(&a.file) {
        v["layout"] = json!(l);
    }
    if a.json {
        println!("{}", serde_json::to_string(&v)?);
    } else {
        println!(
            "{}: {} {}",
            a.file,
            v["count"],
            v["kind"].as_str().unwrap_or("")
        );
        for (k, val) in v.as_object().unwrap() {
            if k != "file" {
                println!("  {k}: {val}");
            }
        }
    }
    Ok(())
}
