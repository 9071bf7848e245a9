//! The in-memory point cloud (and optional triangle faces) that readers produce.
use glam::Vec3;

/// A point cloud: positions, optional normals and colours, optional faces.
///
/// Normals, when present, are unit length or zero (zero means "unknown at
/// this point"); readers normalise them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointCloud {
    /// Point positions.
    pub positions: Vec<Vec3>,
    /// Per-point normals (unit, or zero where unknown).
    pub normals: Option<Vec<Vec3>>,
    /// Per-point RGB colours.
    pub colors: Option<Vec<[u8; 3]>>,
    /// Triangles (indices into `positions`), when the file had faces.
    pub faces: Vec<[u32; 3]>,
}

impl PointCloud {
    /// A cloud of positions only.
    pub fn from_positions(positions: Vec<Vec3>) -> Self {
        Self {
            positions,
            ..Self::default()
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there are no points.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Axis-aligned bounding box (min, max); zeros for an empty cloud.
    pub fn bbox(&self) -> (Vec3, Vec3) {
        bbox(&self.positions)
    }

    /// Drops points with a NaN or infinite coordinate (organised scans mark
    /// missing samples so) and faces that use them; returns how many went.
    pub fn drop_non_finite(&mut self) -> usize {
        let n = self.positions.len();
        let keep: Vec<bool> = self.positions.iter().map(|p| p.is_finite()).collect();
        let dropped = keep.iter().filter(|k| !**k).count();
        if dropped == 0 {
            return 0;
        }
        let mut remap = vec![u32::MAX; n];
        let mut next = 0u32;
        for (i, k) in keep.iter().enumerate() {
            if *k {
                remap[i] = next;
                next += 1;
            }
        }
        retain_by(&mut self.positions, &keep);
        if let Some(ns) = self.normals.as_mut() {
            retain_by(ns, &keep);
        }
        if let Some(cs) = self.colors.as_mut() {
            retain_by(cs, &keep);
        }
        self.faces.retain(|f| f.iter().all(|&i| keep[i as usize]));
        for f in &mut self.faces {
            for i in f.iter_mut() {
                *i = remap[*i as usize];
            }
        }
        dropped
    }
}

fn retain_by<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut i = 0;
    v.retain(|_| {
        let k = keep[i];
        i += 1;
        k
    });
}

/// Axis-aligned bounding box of a slice of points; zeros when empty.
pub fn bbox(points: &[Vec3]) -> (Vec3, Vec3) {
    if points.is_empty() {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    points.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}
