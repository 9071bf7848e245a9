//! PNG images in and out (RGB8), written atomically like every output.
use crate::atomic::write_atomic;
use crate::error::{IoError, Result};
use std::path::Path;

/// Refuses a picture's name with an extension other than `.png` (none is
/// allowed): a file named .jpg or .txt would hold PNG bytes under that
/// name. Commands check before their work; [`write_png`] again.
pub fn check_png_name(path: &Path) -> Result<()> {
    match path.extension() {
        Some(ext) if !ext.eq_ignore_ascii_case("png") => Err(IoError::format(
            path,
            format!(
                "pictures are written as PNG: name the file .png, not .{}",
                ext.to_string_lossy()
            ),
        )),
        _ => Ok(()),
    }
}

/// Writes an RGB8 image.
pub fn write_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<()> {
    check_png_name(path)?;
    let img = image::RgbImage::from_raw(width, height, rgb.to_vec())
        .ok_or_else(|| IoError::format(path, "image buffer does not match its size"))?;
    write_atomic(path, |w| {
        img.write_to(w, image::ImageFormat::Png)
            .map_err(|e| std::io::Error::other(e.to_string()))
    })
}

/// Reads any PNG as RGB8: (width, height, pixels).
pub fn read_png(path: &Path) -> Result<(u32, u32, Vec<u8>)> {
    let bytes = std::fs::read(path).map_err(|e| IoError::os(path, e))?;
    if bytes.is_empty() {
        return Err(IoError::format(path, "file is empty"));
    }
    let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .map_err(|e| IoError::format(path, format!("not a readable PNG: {e}")))?
        .to_rgb8();
    let (w, h) = img.dimensions();
    Ok((w, h, img.into_raw()))
}
