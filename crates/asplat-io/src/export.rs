//! `export`: a splat set to the files other tools read, one entry point for
//! the CLI's `asplat export` and the Python package's `SplatSet.export`.
use crate::error::{IoError, Result};
use crate::mesh::MeshFormat;
use asplat_core::tessellate::{tessellate, Trim, DEFAULT_RINGS};
use asplat_core::SplatSet;
use std::path::Path;

/// What to export.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// The 3D Gaussian Splatting PLY ([`crate::gaussians`]).
    Gaussians,
    /// Every patch triangulated inside its disc ([`asplat_core::tessellate`]):
    /// PLY, OBJ or glTF binary by the path's extension ([`crate::mesh`]).
    Mesh,
    /// The surface resampled as a dense point cloud, PLY with normals and
    /// colours ([`asplat_core::resample`]).
    Points,
    /// asplat's compact splat file ([`crate::compact`]).
    Compact,
}

impl ExportFormat {
    /// The names the CLI and Python take: `3dgs`, `mesh`, `points`,
    /// `compact`.
    pub const NAMES: [&'static str; 4] = ["3dgs", "mesh", "points", "compact"];

    /// The format called `name` (see [`ExportFormat::NAMES`]).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "3dgs" => Some(Self::Gaussians),
            "mesh" => Some(Self::Mesh),
            "points" => Some(Self::Points),
            "compact" => Some(Self::Compact),
            _ => None,
        }
    }
}

/// Options of the formats that take any.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportOptions {
    /// Mesh: rings of the polar grid on each disc.
    pub resolution: usize,
    /// Mesh: every disc whole instead of its own cell.
    pub whole_discs: bool,
    /// Points: the samples' spacing in model units (None: a third of the
    /// mean splat radius).
    pub spacing: Option<f64>,
    /// Compact: the layout (3, entropy coded, unless asked otherwise).
    pub layout: crate::compact::Layout,
}

impl Default for ExportOptions {
    fn default() -> Self {
        Self {
            resolution: DEFAULT_RINGS,
            whole_discs: false,
            spacing: None,
            layout: crate::compact::Layout::default(),
        }
    }
}

/// Most rings `resolution` takes.
pub const MAX_RESOLUTION: usize = 64;

/// What an export wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Exported {
    /// Records written, in the format's own unit ([`Exported::unit`]).
    pub records: usize,
    /// `gaussians`, `triangles`, `points` or `splats`.
    pub unit: &'static str,
    /// Mesh: its vertices.
    pub vertices: Option<usize>,
}

/// Checks what `export` would refuse before any work is done: the
/// options, and for a mesh the path's extension.
pub fn check(path: &Path, format: ExportFormat, opts: &ExportOptions) -> Result<()> {
    if format == ExportFormat::Mesh {
        if MeshFormat::of_path(path).is_none() {
            return Err(IoError::format(
                path,
                "a mesh is written as .ply, .obj or .glb; the extension names none of them",
            ));
        }
        if !(1..=MAX_RESOLUTION).contains(&opts.resolution) {
            return Err(IoError::format(
                path,
                format!(
                    "resolution {}: must be 1 to {MAX_RESOLUTION} rings",
                    opts.resolution
                ),
            ));
        }
    }
    if let Some(s) = opts.spacing {
        if !(s > 0.0 && s.is_finite()) {
            return Err(IoError::format(
                path,
                format!("spacing {s}: must be a positive length"),
            ));
        }
    }
    Ok(())
}

/// Writes `set` to `path` as `format` (atomically, as every writer here).
pub fn export(
    path: &Path,
    set: &SplatSet,
    format: ExportFormat,
    opts: &ExportOptions,
) -> Result<Exported> {
    check(path, format, opts)?;
    let done = |records, unit| Exported {
        records,
        unit,
        vertices: None,
    };
    Ok(match format {
        ExportFormat::Gaussians => done(crate::gaussians::write_3dgs(path, set)?, "gaussians"),
        ExportFormat::Mesh => {
            let trim = if opts.whole_discs {
                Trim::Whole
            } else {
                Trim::Owned
            };
            let mesh = tessellate(set, opts.resolution, trim);
            crate::mesh::write_mesh(path, &mesh)?;
            Exported {
                vertices: Some(mesh.len()),
                ..done(mesh.faces.len(), "triangles")
            }
        }
        ExportFormat::Points => {
            let spacing = opts.spacing.unwrap_or(set.mean_radius() / 3.0);
            if !(spacing > 0.0) {
                return Err(IoError::format(path, "no splats to resample"));
            }
            let cloud = asplat_core::resample::resample(set, spacing);
            crate::points::write_ply_cloud(path, &cloud)?;
            done(cloud.len(), "points")
        }
        ExportFormat::Compact => {
            crate::compact::write_compact(path, set, &opts.layout)?;
            done(set.len(), "splats")
        }
    })
}
