//! Where the orientation's hints come from (before the spanning tree of
//! [`crate::orient`] carries them to every point): normals in the file;
//! else the sensor that saw each point (PCD `VIEWPOINT`, E57 poses, one per
//! scan); else the cloud's up direction (aerial LiDAR: +z); else none.
use crate::cloud::PointCloud;
use glam::Vec3;
use rayon::prelude::*;

/// How normals are oriented.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Orientation {
    /// The best hint the data has (see the module doc).
    #[default]
    Auto,
    /// Up: the cloud's up direction, else +z.
    Up,
    /// The spanning tree alone (file normals still count).
    Mst,
    /// Toward this point (in the cloud's frame, offset removed).
    Toward(Vec3),
}

/// A hint is trusted where the estimated normal is at least this far
/// (cosine) from perpendicular to it, 60°; nearer grazing, the spanning
/// tree decides (a wall seen from above, a surface seen edge-on, a scan's
/// grazing rim). A noisy per-point normal (16 neighbours) can be tilted
/// 20° or more, so a hint at a grazing angle may point to the wrong side:
/// on the simulated scans (noise 0.5 spacing) a cosine of 0.2 left 68 of
/// 31,190 normals inward, all at scan rims, and the hole-free set 34
/// inward splats of 1,421 (culled, they showed as holes); 0.5 leaves 5,
/// as the spanning tree alone does.
const MIN_COS: f32 = 0.5;

/// The reference normals for `orient_normals` (zero where a point has no
/// hint), and whether they are the file's own (then the inside-out check
/// applies); None when there is no hint at all.
pub fn reference(
    cloud: &PointCloud,
    normals: &[Vec3],
    how: Orientation,
) -> Option<(Vec<Vec3>, bool)> {
    if let Some(file) = cloud.normals.as_ref() {
        return Some((file.clone(), true));
    }
    let pos = &cloud.positions;
    let toward = |target: &(dyn Fn(usize) -> Option<Vec3> + Sync)| -> Vec<Vec3> {
        (0..pos.len())
            .into_par_iter()
            .map(|i| match target(i) {
                Some(t) => hint(normals[i], t - pos[i]),
                None => Vec3::ZERO,
            })
            .collect()
    };
    let along = |up: Vec3| -> Vec<Vec3> { normals.par_iter().map(|n| hint(*n, up)).collect() };
    let r = match how {
        Orientation::Mst => return None,
        Orientation::Toward(p) => toward(&|_| Some(p)),
        Orientation::Up => along(cloud.up.unwrap_or(Vec3::Z)),
        Orientation::Auto if !cloud.sensors.is_empty() => toward(&|i| cloud.sensor_of(i)),
        Orientation::Auto => along(cloud.up?),
    };
    Some((r, false))
}

/// `dir` (normalised) where the normal `n` is not near perpendicular to it.
fn hint(n: Vec3, dir: Vec3) -> Vec3 {
    let d = dir.normalize_or_zero();
    if n.dot(d).abs() >= MIN_COS {
        d
    } else {
        Vec3::ZERO
    }
}
