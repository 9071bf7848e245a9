//! ASPRS LAS 1.0–1.4 and LAZ (the `las` crate, with its `laz` feature).
//!
//! Coordinates are scaled integers; they are read in f64, re-centred on the
//! header's bounding-box centre (rounded to a whole unit, recorded in the
//! cloud's `offset`) and only then rounded to f32, so georeferenced
//! coordinates of millions of units keep their millimetres. Colour (8- or
//! 16-bit: 16-bit when any channel exceeds 255), intensity and
//! classification are kept. Aerial LiDAR sees surfaces from above: the
//! cloud's `up` is +z, which the orientation uses.
//!
//! Points are read in chunks, so memory is the cloud itself.
use crate::error::{IoError, Result};
use asplat_core::PointCloud;
use glam::{DVec3, Vec3};
use std::path::Path;

/// Points read per chunk.
const CHUNK: u64 = 1 << 16;

/// Reads a LAS or LAZ file.
pub fn read_las(path: &Path) -> Result<PointCloud> {
    let bad = |e: las::Error| IoError::format(path, format!("bad LAS/LAZ file: {e}"));
    let mut reader = las::Reader::from_path(path).map_err(bad)?;
    let header = reader.header().clone();
    let declared = header.number_of_points();
    let b = header.bounds();
    let centre = DVec3::new(
        (0.5 * (b.min.x + b.max.x)).round(),
        (0.5 * (b.min.y + b.max.y)).round(),
        (0.5 * (b.min.z + b.max.z)).round(),
    );
    let offset = if centre.is_finite() {
        centre
    } else {
        DVec3::ZERO
    };
    let has_color = header.point_format().has_color;
    let cap = (declared as usize).min(crate::points::MAX_PREALLOC);
    let mut positions = Vec::with_capacity(cap);
    let mut rgb16: Vec<[u16; 3]> = Vec::with_capacity(if has_color { cap } else { 0 });
    let mut intensity = Vec::with_capacity(cap);
    let mut class = Vec::with_capacity(cap);
    let mut data = las::PointDataBuilder::new().for_header(&header).build();
    loop {
        let got = reader.fill_points(CHUNK, &mut data).map_err(bad)?;
        if got == 0 {
            break;
        }
        for ((x, y), z) in data.x().zip(data.y()).zip(data.z()) {
            positions.push((DVec3::new(x, y, z) - offset).as_vec3());
        }
        intensity.extend(data.intensity());
        class.extend(data.classification());
        if let Some(c) = data.rgb() {
            rgb16.extend(c.map(|(r, g, b)| [r, g, b]));
        }
    }
    if (positions.len() as u64) < declared {
        return Err(IoError::format(
            path,
            format!(
                "file is truncated: the header declares {declared} points, {} were read",
                positions.len()
            ),
        ));
    }
    if positions.is_empty() {
        return Err(IoError::format(path, "file holds no points"));
    }
    let colors = (has_color && rgb16.len() == positions.len()).then(|| {
        // 16-bit channels when any value needs them, else 8-bit stored wide
        let wide = rgb16.iter().any(|c| c.iter().any(|&v| v > 255));
        rgb16
            .iter()
            .map(|c| c.map(|v| if wide { (v >> 8) as u8 } else { v as u8 }))
            .collect()
    });
    Ok(PointCloud {
        positions,
        colors,
        offset,
        intensity: Some(intensity),
        classification: Some(class),
        up: Some(Vec3::Z),
        ..PointCloud::default()
    })
}
