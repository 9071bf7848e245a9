//! Picture grids like the paper's figures: the reference, then each
//! representation, with the difference to the reference (×4) below.
use super::plots::caption;
use crate::experiment::SIZE;
use anyhow::Result;
use asplat_render::Image;
use std::path::Path;

/// One column of a grid.
pub struct Tile {
    /// Caption.
    pub label: String,
    /// RGB8 picture, SIZE × SIZE.
    pub rgb: Vec<u8>,
}

/// Tiles are shown at half size.
const T: usize = SIZE as usize / 2;
const CAPTION: usize = 22;

fn half(rgb: &[u8]) -> Vec<u8> {
    let s = SIZE as usize;
    let mut out = vec![0u8; 3 * T * T];
    for y in 0..T {
        for x in 0..T {
            for k in 0..3 {
                let at = |dx: usize, dy: usize| rgb[3 * ((2 * y + dy) * s + 2 * x + dx) + k] as u32;
                out[3 * (y * T + x) + k] =
                    ((at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1) + 2) / 4) as u8;
            }
        }
    }
    out
}

fn diff(a: &[u8], b: &[u8]) -> Vec<u8> {
    a.iter()
        .zip(b)
        .map(|(x, y)| ((*x as i32 - *y as i32).unsigned_abs() * 4).min(255) as u8)
        .collect()
}

/// Writes the grid PNG.
pub fn write(path: &Path, reference: &Image, tiles: &[Tile]) -> Result<()> {
    let cols = tiles.len() + 1;
    let (w, h) = (cols * T, 2 * (T + CAPTION));
    let mut buf = vec![255u8; 3 * w * h];
    let mut put = |col: usize, row: usize, rgb: &[u8]| {
        let small = half(rgb);
        let (x0, y0) = (col * T, row * (T + CAPTION) + CAPTION);
        for y in 0..T {
            let dst = 3 * ((y0 + y) * w + x0);
            buf[dst..dst + 3 * T].copy_from_slice(&small[3 * y * T..3 * (y + 1) * T]);
        }
    };
    put(0, 0, &reference.rgb);
    for (i, t) in tiles.iter().enumerate() {
        put(i + 1, 0, &t.rgb);
        put(i + 1, 1, &diff(&reference.rgb, &t.rgb));
    }
    let mut labels: Vec<(usize, usize, String)> = vec![(0, 0, "reference".into())];
    for (i, t) in tiles.iter().enumerate() {
        labels.push(((i + 1) * T, 0, t.label.clone()));
        labels.push(((i + 1) * T, T + CAPTION, "difference x4".into()));
    }
    caption(&mut buf, (w as u32, h as u32), &labels)?;
    asplat_io::write_png(path, w as u32, h as u32, &buf)?;
    Ok(())
}
