//! Where the shared models live: `$ASPLAT_DATA`, else `../shared/data`
//! beside the working folder, else beside the source tree.
use std::path::PathBuf;

/// The shared data folder, if one exists.
pub fn data_dir() -> Option<PathBuf> {
    if let Ok(d) = std::env::var("ASPLAT_DATA") {
        return Some(PathBuf::from(d));
    }
    let cands = [
        PathBuf::from("../shared/data"),
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data")),
    ];
    cands.into_iter().find(|p| p.join("bunny.ply").exists())
}
