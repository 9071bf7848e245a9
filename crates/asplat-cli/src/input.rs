//! Input specifications: a file path, or `synth:NAME[:N]` for a built-in
//! procedural model (sphere, blob, blob-bare, thin), so every command can run without
//! an input file.
use anyhow::{bail, Context, Result};
use asplat_core::{synth, PointCloud};
use asplat_io::Loaded;
use std::path::Path;

/// A loaded input and what reading it cost.
pub struct Input {
    /// The content.
    pub loaded: Loaded,
    /// Points dropped for NaN / infinite coordinates.
    pub dropped: usize,
    /// Bytes of the file (0 for synthetic inputs).
    pub bytes: u64,
}

/// The largest N of `synth:NAME:N` (points; for `thin`, 1/spacing).
const MAX_SYNTH: usize = 100_000_000;

/// Parses `synth:NAME[:N]`.
pub fn synthetic(spec: &str) -> Option<Result<PointCloud>> {
    let rest = spec.strip_prefix("synth:")?;
    let (name, n) = match rest.split_once(':') {
        Some((a, b)) => match b.parse::<usize>() {
            Ok(n) if (1..=MAX_SYNTH).contains(&n) => (a, Some(n)),
            _ => {
                return Some(Err(anyhow::anyhow!(
                    "{spec}: the count after the model's name must be a whole number from 1 to {MAX_SYNTH}"
                )))
            }
        },
        None => (rest, None),
    };
    Some(match name {
        "sphere" => Ok(synth::sphere(n.unwrap_or(3200), 1.0, 1)),
        "blob" => Ok(synth::blob(n.unwrap_or(60_000), 2)),
        // the blob's positions only, as a bare scan would come
        "blob-bare" => Ok(PointCloud::from_positions(
            synth::blob(n.unwrap_or(60_000), 2).positions,
        )),
        "thin" => Ok(synth::thin_plate(n.map_or(0.012, |s| 1.0 / s as f64), 0.018, 3).0),
        // simulated range scans with known truth (synth::ScanSim::default():
        // noise 0.5 spacing, 1 % strays, 3 scans misregistered by 0.3 spacing)
        "scan-sphere" => Ok(synth::scanned(synth::Star::Sphere, n.unwrap_or(60_000), &synth::ScanSim::default(), 4).0),
        "scan-blob" => Ok(synth::scanned(synth::Star::Blob, n.unwrap_or(60_000), &synth::ScanSim::default(), 4).0),
        _ => Err(anyhow::anyhow!(
            "{spec}: unknown synthetic model (sphere, blob, blob-bare, thin, scan-sphere, scan-blob)"
        )),
    })
}

/// Loads any input.
pub fn load(spec: &str) -> Result<Input> {
    if let Some(c) = synthetic(spec) {
        return Ok(Input {
            loaded: Loaded::Points(c?),
            dropped: 0,
            bytes: 0,
        });
    }
    let path = Path::new(spec);
    let bytes = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    let mut loaded = asplat_io::read_any(path)?;
    crate::trim_freed_memory();
    let mut dropped = 0;
    if let Loaded::Points(c) = &mut loaded {
        dropped = c.drop_non_finite();
        if c.is_empty() {
            bail!("{spec}: file holds no finite points");
        }
    }
    Ok(Input {
        loaded,
        dropped,
        bytes,
    })
}

/// One input file of a merged cloud, as `info` and `fit` report it.
#[derive(Debug, Clone)]
pub struct Part {
    /// The file (or `synth:` spec).
    pub spec: String,
    /// Its format.
    pub format: &'static str,
    /// Points read (after dropping non-finite ones).
    pub points: usize,
    /// Points dropped for NaN / infinite coordinates.
    pub dropped: usize,
}

/// The format of an input spec, in words.
pub fn format_of(spec: &str) -> &'static str {
    if spec.starts_with("synth:") {
        return "synthetic";
    }
    asplat_io::kind_of_path(Path::new(spec)).map_or("unknown", |k| k.name())
}

/// Loads one or more point clouds and merges them (each placed by its own
/// offset into the first one's frame; scans and sensors kept apart).
pub fn load_clouds(specs: &[String]) -> Result<(PointCloud, Vec<Part>, u64)> {
    let mut all = PointCloud::default();
    let mut parts = Vec::new();
    let mut bytes = 0;
    for spec in specs {
        let (c, dropped, b) = load_cloud(spec)?;
        parts.push(Part {
            spec: spec.clone(),
            format: format_of(spec),
            points: c.len(),
            dropped,
        });
        bytes += b;
        if let Some(l) = all.placement_loss(&c) {
            bail!(
                "{spec}: lies {:.0} units from {}'s centre, where f32 coordinates step by {:.2e}, \
                 over a tenth of its point spacing ({:.2e}); fit the files separately",
                l.distance,
                specs[0],
                l.step,
                l.spacing
            );
        }
        all.append(c);
    }
    Ok((all, parts, bytes))
}

/// Loads a point cloud, refusing splat files.
pub fn load_cloud(spec: &str) -> Result<(PointCloud, usize, u64)> {
    let i = load(spec)?;
    match i.loaded {
        Loaded::Points(c) => Ok((c, i.dropped, i.bytes)),
        Loaded::Splats(_) => Err(anyhow::anyhow!(
            "{spec}: is a splat file, not a point cloud"
        ))
        .context("fit"),
    }
}
