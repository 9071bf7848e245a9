//! The compact splat file (`.asz`): layout 3 entropy codes the splats
//! ([`entropy`]); layouts 1 and 2 (fixed bit records, [`fixed`]) are still
//! read, and written on request.
use crate::error::{IoError, Result};
use asplat_core::SplatSet;
use std::io::Write;
use std::path::Path;

pub mod entropy;
pub mod fixed;
mod header;
mod morton;
mod predict;
mod quantise;
mod symbols;

pub use entropy::{patch_bound, Precision, DEFAULT_TOLERANCE};
pub use fixed::{record_bits, record_bytes, CLIP_RECORD_BYTES};

/// The magic bytes.
pub const MAGIC: &[u8; 8] = b"ASPLATZ\n";
/// The newest layout: the one written unless another is asked for.
pub const VERSION: u16 = entropy::VERSION;

/// How to write a compact file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Layout {
    /// Layout 2: fixed records, the body optionally through zstd.
    Fixed {
        /// The body through zstd.
        zstd: bool,
    },
    /// Layout 3: entropy coded.
    Entropy(Precision),
}

impl Default for Layout {
    fn default() -> Self {
        Layout::Entropy(Precision::default())
    }
}

impl Layout {
    /// The layout the `--zstd` flag asks for: zstd is layout 2's; layout 3
    /// is entropy coded already.
    pub fn from_zstd(zstd: bool) -> Self {
        match zstd {
            true => Layout::Fixed { zstd: true },
            false => Layout::default(),
        }
    }
}

/// Encodes a splat set as a compact file's bytes.
pub fn encode_as(set: &SplatSet, layout: &Layout) -> std::result::Result<Vec<u8>, String> {
    match layout {
        Layout::Fixed { zstd } => fixed::encode(set, *zstd),
        Layout::Entropy(p) => entropy::encode(set, p),
    }
}

/// Encodes a splat set in layout 2 (`zstd`: its body compressed).
pub fn encode(set: &SplatSet, zstd: bool) -> std::result::Result<Vec<u8>, String> {
    fixed::encode(set, zstd)
}

/// Decodes a compact file's bytes, any layout.
pub fn decode(bytes: &[u8]) -> std::result::Result<SplatSet, String> {
    if !bytes.starts_with(MAGIC) {
        return Err("not a compact splat file (no ASPLATZ magic)".into());
    }
    let version = bytes
        .get(8..10)
        .map(|b| u16::from_le_bytes([b[0], b[1]]))
        .ok_or("file is truncated (ends inside its header or body)")?;
    match version {
        1 | 2 => fixed::decode(bytes),
        3 => entropy::decode(bytes),
        _ => Err(format!(
            "compact splat file version {version}; this asplat reads 1 to {VERSION}"
        )),
    }
}

/// The layout of a compact file from its first bytes (None for another
/// file).
pub fn layout_of(head: &[u8]) -> Option<u16> {
    match head.starts_with(MAGIC) {
        true => head.get(8..10).map(|b| u16::from_le_bytes([b[0], b[1]])),
        false => None,
    }
}

/// Whether `head` starts a compact splat file.
pub fn is_compact(head: &[u8]) -> bool {
    head.starts_with(MAGIC)
}

/// Writes the compact file (atomically: no partial file on error).
pub fn write_compact(path: &Path, set: &SplatSet, layout: &Layout) -> Result<()> {
    let bytes = encode_as(set, layout).map_err(|m| IoError::format(path, m))?;
    // every file asplat writes is one it reads: decode before writing
    decode(&bytes).map_err(|m| IoError::format(path, format!("would not read back: {m}")))?;
    crate::atomic::write_atomic(path, |w| w.write_all(&bytes))
}
