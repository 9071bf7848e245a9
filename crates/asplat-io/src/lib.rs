//! # asplat-io: files in and out
//!
//! * [`read_cloud`]: point clouds and meshes from PLY (ascii, binary LE/BE),
//!   OBJ, XYZ, G3D IFS, or any of those inside a `.zip`; scanner data from
//!   LAS/LAZ ([`las`]), PCD ([`pcd`]), E57 ([`mod@e57`]) and registered range
//!   scans (a scanalyze `.conf`, [`conf`]);
//! * [`splatfile`]: the algebraic splat file (binary PLY), read and written;
//! * [`compact`]: the compact splat file (`.asz`: layout 3 entropy coded,
//!   layouts 1 and 2 fixed records), read and written; [`write_splats_as`]
//!   picks by name;
//! * [`gaussians`]: export to the 3D Gaussian Splatting PLY;
//! * [`mesh`]: triangle meshes out (binary PLY, OBJ, glTF binary), for
//!   the mesh export;
//! * [`export`]: one entry point for every export format;
//! * [`read_any`]: either kind, told apart by content.
//!
//! Errors ([`IoError`]) always name the file and what is wrong. Writers go
//! through a temporary file and a rename, so no partial output is left.

pub mod atomic;
pub mod compact;
pub mod conf;
pub mod e57;
pub mod error;
pub mod export;
pub mod gaussians;
pub mod las;
mod lzf;
pub mod mesh;
pub mod pcd;
pub mod ply;
pub mod png;
pub mod points;
pub mod splatfile;

pub use error::{IoError, Result};
pub use png::{read_png, write_png};
pub use splatfile::{read_splats, write_splats};

use asplat_core::{PointCloud, SplatSet};
use std::io::{BufRead, BufReader, Cursor, Read};
use std::path::Path;

/// What a file held.
#[derive(Debug, Clone, PartialEq)]
pub enum Loaded {
    /// A point cloud or mesh.
    Points(PointCloud),
    /// An algebraic splat set.
    Splats(SplatSet),
}

/// Input formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// PLY
    Ply,
    /// OBJ
    Obj,
    /// XYZ text
    Xyz,
    /// G3D IFS
    Ifs,
    /// ZIP archive holding one of the others
    Zip,
    /// LAS or LAZ (ASPRS)
    Las,
    /// PCD (PCL)
    Pcd,
    /// E57 (ASTM)
    E57,
    /// Stanford scanalyze `.conf` (registered range scans)
    Conf,
    /// asplat's compact splat file
    Compact,
}

impl Kind {
    /// The format's name, as `info` prints it.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Ply => "PLY",
            Kind::Obj => "OBJ",
            Kind::Xyz => "XYZ",
            Kind::Ifs => "IFS",
            Kind::Zip => "ZIP",
            Kind::Las => "LAS/LAZ",
            Kind::Pcd => "PCD",
            Kind::E57 => "E57",
            Kind::Conf => "scanalyze .conf",
            Kind::Compact => "asplat compact splat file (.asz)",
        }
    }
}

/// The format of `path` by its name and first bytes, if asplat reads it.
pub fn kind_of_path(path: &Path) -> Option<Kind> {
    let mut head = [0u8; 8];
    let n = std::fs::File::open(path)
        .and_then(|mut f| f.read(&mut head))
        .unwrap_or(0);
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    kind_of(&name, &head[..n])
}

fn kind_of(name: &str, head: &[u8]) -> Option<Kind> {
    let ext = name
        .rsplit_once('.')
        .map(|x| x.1.to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "ply" => Some(Kind::Ply),
        "obj" => Some(Kind::Obj),
        "xyz" | "xyzn" | "xyzrgb" | "pts" | "txt" => Some(Kind::Xyz),
        "ifs" => Some(Kind::Ifs),
        "zip" => Some(Kind::Zip),
        "las" | "laz" => Some(Kind::Las),
        "pcd" => Some(Kind::Pcd),
        "e57" => Some(Kind::E57),
        "conf" => Some(Kind::Conf),
        "asz" => Some(Kind::Compact),
        _ if compact::is_compact(head) => Some(Kind::Compact),
        _ if head.starts_with(b"ply") => Some(Kind::Ply),
        _ if head.starts_with(b"LASF") => Some(Kind::Las),
        _ if head.starts_with(b"ASTM-E57") => Some(Kind::E57),
        _ if head.starts_with(b"PK\x03\x04") => Some(Kind::Zip),
        _ if head.len() >= 7 && &head[4..7] == b"IFS" => Some(Kind::Ifs),
        _ => None,
    }
}

fn read_kind<R: BufRead>(r: &mut R, path: &Path, kind: Kind) -> Result<Loaded> {
    match kind {
        Kind::Ply => {
            let hdr = ply::read_header(r, path)?;
            if splatfile::is_splat_header(&hdr) {
                Ok(Loaded::Splats(splatfile::read_splats_body(r, path, &hdr)?))
            } else {
                Ok(Loaded::Points(points::read_ply_cloud_body(r, path, &hdr)?))
            }
        }
        Kind::Obj => Ok(Loaded::Points(points::read_obj(r, path)?)),
        Kind::Xyz => Ok(Loaded::Points(points::read_xyz(r, path)?)),
        Kind::Ifs => Ok(Loaded::Points(points::read_ifs(r, path)?)),
        Kind::Pcd => Ok(Loaded::Points(pcd::read_pcd(r, path)?)),
        Kind::Compact => {
            let mut bytes = Vec::new();
            r.read_to_end(&mut bytes)
                .map_err(|e| IoError::os(path, e))?;
            let set = compact::decode(&bytes).map_err(|m| IoError::format(path, m))?;
            Ok(Loaded::Splats(set))
        }
        Kind::Zip | Kind::Las | Kind::E57 | Kind::Conf => Err(IoError::format(
            path,
            format!(
                "a {} file inside a zip archive is not supported",
                kind.name()
            ),
        )),
    }
}

/// Reads a point cloud or a splat file, whichever `path` holds.
pub fn read_any(path: &Path) -> Result<Loaded> {
    let f = std::fs::File::open(path).map_err(|e| IoError::os(path, e))?;
    if f.metadata().map(|m| m.is_dir()).unwrap_or(false) {
        return Err(IoError::format(path, "is a directory, not a file"));
    }
    let mut r = BufReader::with_capacity(1 << 20, f);
    let head = r.fill_buf().map_err(|e| IoError::os(path, e))?.to_vec();
    if head.is_empty() {
        return Err(IoError::format(path, "file is empty"));
    }
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let kind = kind_of(&name, &head).ok_or_else(|| {
        IoError::format(
            path,
            "unknown format (expected .ply, .obj, .xyz, .ifs, .las, .laz, .pcd, .e57, .conf, .asz, or a .zip of one)",
        )
    })?;
    match kind {
        Kind::Las => return Ok(Loaded::Points(las::read_las(path)?)),
        Kind::E57 => return Ok(Loaded::Points(e57::read_e57(path)?)),
        Kind::Conf => return Ok(Loaded::Points(conf::read_conf(path)?)),
        _ => {}
    }
    if kind != Kind::Zip {
        return read_kind(&mut r, path, kind);
    }
    read_zip(r, path)
}

/// The first entry of a zip archive that asplat reads.
fn read_zip<R: Read + std::io::Seek>(r: R, path: &Path) -> Result<Loaded> {
    let mut zip = zip::ZipArchive::new(r)
        .map_err(|e| IoError::format(path, format!("bad zip archive: {e}")))?;
    for i in 0..zip.len() {
        let mut entry = zip
            .by_index(i)
            .map_err(|e| IoError::format(path, format!("bad zip entry: {e}")))?;
        let ename = entry.name().to_string();
        if entry.is_dir() {
            continue;
        }
        let Some(k) = kind_of(&ename, b"").filter(|k| *k != Kind::Zip) else {
            continue;
        };
        let cap = (entry.size() as usize).min(points::MAX_PREALLOC);
        let mut bytes = Vec::with_capacity(cap);
        entry
            .read_to_end(&mut bytes)
            .map_err(|e| IoError::format(path, format!("zip entry {ename}: {e}")))?;
        let inner = path.join(&ename);
        return read_kind(&mut Cursor::new(bytes), &inner, k);
    }
    Err(IoError::format(
        path,
        "zip archive holds no .ply, .obj, .xyz or .ifs file",
    ))
}

/// Reads a file held in memory, its format told by `name` and its first
/// bytes, as [`read_any`] does for a file on disk (the fuzz targets and
/// the corpus replay test go through here). A `.conf` names other files,
/// so only its text is parsed: the result is an error naming what it
/// would read.
pub fn read_bytes(name: &str, bytes: &[u8]) -> Result<Loaded> {
    let path = Path::new(name);
    if bytes.is_empty() {
        return Err(IoError::format(path, "file is empty"));
    }
    let head = &bytes[..bytes.len().min(8)];
    let kind = kind_of(name, head).ok_or_else(|| IoError::format(path, "unknown format"))?;
    match kind {
        Kind::Las => Ok(Loaded::Points(las::read_las_from(
            Cursor::new(bytes.to_vec()),
            path,
        )?)),
        Kind::E57 => Ok(Loaded::Points(e57::read_e57_from(
            Cursor::new(bytes),
            path,
        )?)),
        Kind::Conf => {
            let text = std::str::from_utf8(bytes)
                .map_err(|_| IoError::format(path, "a .conf must be text"))?;
            let scans = conf::parse_conf(text, path)?;
            Err(IoError::format(
                path,
                format!("names {} scans on disk; read it with read_any", scans.len()),
            ))
        }
        Kind::Zip => read_zip(Cursor::new(bytes), path),
        _ => read_kind(&mut Cursor::new(bytes), path, kind),
    }
}

/// Writes a splat set in the format its name asks for: the compact file
/// for `.asz` (in `layout`), else the full splat file.
pub fn write_splats_as(path: &Path, set: &SplatSet, layout: &compact::Layout) -> Result<()> {
    if is_compact_path(path) {
        compact::write_compact(path, set, layout)
    } else {
        write_splats(path, set)
    }
}

/// Bytes `set` takes in the splat file `write_splats_as` would write to
/// `path` (the compact file for `.asz`, encoded to count; else the PLY
/// splat file, counted).
pub fn encoded_len(
    path: &Path,
    set: &SplatSet,
    layout: &compact::Layout,
) -> std::result::Result<usize, String> {
    if is_compact_path(path) {
        Ok(compact::encode_as(set, layout)?.len())
    } else {
        Ok(splatfile::encoded_len(set))
    }
}

/// Bytes of one splat record in the file `write_splats_as` writes to
/// `path` (before any zstd). Layout 3's records vary: a third of layout
/// 2's, its design aim, as a first guess that the caller measures.
pub fn record_len(path: &Path, degree: usize, color: bool, layout: &compact::Layout) -> usize {
    match (is_compact_path(path), layout) {
        (true, compact::Layout::Fixed { .. }) => compact::record_bytes(degree, color),
        (true, compact::Layout::Entropy(_)) => compact::record_bytes(degree, color).div_ceil(3),
        (false, _) => splatfile::record_bytes(degree, color),
    }
}

/// Whether the file `write_splats_as` writes to `path` has records of one
/// size (a budget computed from [`record_len`] is then exact).
pub fn fixed_records(path: &Path, layout: &compact::Layout) -> bool {
    !is_compact_path(path) || matches!(layout, compact::Layout::Fixed { zstd: false })
}

/// The most bytes the file `write_splats_as` writes to `path` for a set of
/// `set`'s kind (its splats aside) takes besides its splat and clip
/// records, for up to `max` splats: what a byte budget holds before its
/// first splat. For a compact file the empty file's bytes (its clip table
/// is a count and its records; with zstd or layout 3 the records are
/// coded too, so this is a guide, not a bound).
pub fn fixed_len(
    path: &Path,
    set: &SplatSet,
    max: usize,
    layout: &compact::Layout,
) -> std::result::Result<usize, String> {
    if is_compact_path(path) {
        let empty = SplatSet {
            degree: set.degree,
            splats: Vec::new(),
            has_color: set.has_color,
            source_bbox: set.source_bbox,
            sensors: set.sensors.clone(),
        };
        Ok(compact::encode_as(&empty, layout)?.len())
    } else {
        Ok(splatfile::fixed_len(set, max))
    }
}

/// Bytes of one clip line's record in the file `write_splats_as` writes
/// to `path` (before any zstd; layout 3: about two).
pub fn clip_record_len(path: &Path, layout: &compact::Layout) -> usize {
    match (is_compact_path(path), layout) {
        (true, compact::Layout::Fixed { .. }) => compact::CLIP_RECORD_BYTES,
        (true, compact::Layout::Entropy(_)) => 2,
        (false, _) => splatfile::CLIP_RECORD_BYTES,
    }
}

fn is_compact_path(path: &Path) -> bool {
    let ext = path.extension().map(|e| e.to_ascii_lowercase());
    ext.as_deref() == Some(std::ffi::OsStr::new("asz"))
}

/// Reads a point cloud (or mesh); a splat file is refused with a clear error.
/// Points with NaN or infinite coordinates are dropped; the count is returned.
pub fn read_cloud(path: &Path) -> Result<(PointCloud, usize)> {
    match read_any(path)? {
        Loaded::Points(mut c) => {
            let dropped = c.drop_non_finite();
            if c.is_empty() {
                return Err(IoError::format(path, "file holds no finite points"));
            }
            Ok((c, dropped))
        }
        Loaded::Splats(_) => Err(IoError::format(path, "is a splat file, not a point cloud")),
    }
}
