//! ASTM E57 (the `e57` crate): every scan of the file with its pose
//! applied, Cartesian or spherical coordinates (converted), colour and
//! intensity where present. Each scan's pose translation is where its
//! sensor stood: it becomes the cloud's sensor for that scan's points.
//! Page checksums are verified as the data is read: a corrupt page is an
//! error naming the file.
use crate::error::{IoError, Result};
use asplat_core::PointCloud;
use e57::{CartesianCoordinate, E57Reader};
use glam::{DVec3, Vec3};
use std::io::{Read, Seek};
use std::path::Path;

/// Reads an E57 file.
pub fn read_e57(path: &Path) -> Result<PointCloud> {
    let f = std::fs::File::open(path).map_err(|e| IoError::os(path, e))?;
    read_e57_from(std::io::BufReader::new(f), path)
}

/// Reads E57 from any seekable source; `path` names it in errors.
pub fn read_e57_from<R: Read + Seek>(source: R, path: &Path) -> Result<PointCloud> {
    let bad = |e: e57::Error| IoError::format(path, format!("bad E57 file: {e}"));
    let mut reader = E57Reader::new(source).map_err(bad)?;
    let scans = reader.pointclouds();
    if scans.is_empty() {
        return Err(IoError::format(path, "E57 file holds no point cloud"));
    }
    let mut world: Vec<DVec3> = Vec::new();
    let mut colors: Vec<[u8; 3]> = Vec::new();
    let mut intensity: Vec<u16> = Vec::new();
    let mut scan_of: Vec<u16> = Vec::new();
    let mut sensors: Vec<DVec3> = Vec::new();
    let (mut any_color, mut any_intensity) = (false, false);
    for (k, pc) in scans.iter().enumerate() {
        let t = pc.transform.as_ref().map_or(DVec3::ZERO, |t| {
            DVec3::new(t.translation.x, t.translation.y, t.translation.z)
        });
        sensors.push(t);
        any_color |= pc.has_color();
        any_intensity |= pc.has_intensity();
        let mut it = reader.pointcloud_simple(pc).map_err(bad)?;
        it.spherical_to_cartesian(true);
        it.apply_pose(true);
        for p in it {
            let p = p.map_err(bad)?;
            let CartesianCoordinate::Valid { x, y, z } = p.cartesian else {
                continue; // a direction only, or no coordinate: no point
            };
            world.push(DVec3::new(x, y, z));
            let c = p.color.map_or([128; 3], |c| {
                [c.red, c.green, c.blue].map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
            });
            colors.push(c);
            intensity.push(
                p.intensity
                    .map_or(0, |v| (v.clamp(0.0, 1.0) * 65535.0) as u16),
            );
            scan_of.push(k.min(u16::MAX as usize) as u16);
        }
    }
    if world.is_empty() {
        return Err(IoError::format(path, "E57 file holds no valid point"));
    }
    // re-centre in f64 before f32, as for LAS
    let (lo, hi) = world.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(l, h), p| (l.min(*p), h.max(*p)),
    );
    let offset = ((lo + hi) * 0.5).round();
    let f = |p: DVec3| -> Vec3 { (p - offset).as_vec3() };
    Ok(PointCloud {
        positions: world.into_iter().map(f).collect(),
        colors: any_color.then_some(colors),
        intensity: any_intensity.then_some(intensity),
        sensors: sensors.into_iter().map(f).collect(),
        scan: (scans.len() > 1).then_some(scan_of),
        offset,
        ..PointCloud::default()
    })
}
