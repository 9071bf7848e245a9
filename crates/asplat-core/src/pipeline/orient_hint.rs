//! Where the orientation's hints come from (before the spanning tree of
//! [`crate::orient`] carries them to every point): normals in the file
//! (unless `--orient up` or `toward` asks for a direction); else the sensor that saw each point (PCD `VIEWPOINT`, E57 poses, one per
//! scan); else the cloud's up direction (aerial LiDAR: +z); else none.
use crate::cloud::PointCloud;
use crate::orient::Hint;
use glam::Vec3;

/// How normals are oriented.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Orientation {
    /// The best hint the data has (see the module doc).
    #[default]
    Auto,
    /// Up: the cloud's up direction, else +z (over the file's normals).
    Up,
    /// The spanning tree alone (file normals still count).
    Mst,
    /// Toward this point (in the cloud's frame, offset removed; over the
    /// file's normals).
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

/// A point's hint (see [`hints`]).
type Hints<'c> = Box<Hint<'c>>;

/// The hint of each point for [`crate::orient::orient_normals_with`],
/// asked point by point with its estimated normal (zero where it has
/// none), and whether it is the file's normals (then the inside-out check
/// applies); None when there is no hint at all.
pub fn hints<'c>(cloud: &'c PointCloud, how: Orientation) -> Option<(Hints<'c>, bool)> {
    // an explicit direction (up, toward a point) is what the user asked
    // for, over the file's normals (which may be the ones gone wrong)
    let asked = matches!(how, Orientation::Up | Orientation::Toward(_));
    if let Some(file) = cloud.normals.as_ref().filter(|_| !asked) {
        return Some((Box::new(move |i, _| file[i]), true));
    }
    let pos = &cloud.positions;
    let along = |up: Vec3| -> Hints<'c> { Box::new(move |_, n| hint(n, up)) };
    let h: Hints<'c> = match how {
        Orientation::Mst => return None,
        Orientation::Toward(p) => Box::new(move |i, n| hint(n, p - pos[i])),
        Orientation::Up => along(cloud.up.unwrap_or(Vec3::Z)),
        Orientation::Auto if !cloud.sensors.is_empty() => Box::new(move |i, n| {
            cloud
                .sensor_of(i)
                .map_or(Vec3::ZERO, |t| hint(n, t - pos[i]))
        }),
        Orientation::Auto => along(cloud.up?),
    };
    Some((h, false))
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
