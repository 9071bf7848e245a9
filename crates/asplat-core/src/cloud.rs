//! The in-memory point cloud (and optional triangle faces) that readers
//! produce, with what scanners add: intensity, classification, where the
//! sensors stood, and the offset that places re-centred coordinates back.
use glam::{DVec3, Vec3};

/// See [`PointCloud::placement_loss`]: how far a cloud would be placed
/// from another's centre, f32's step there and the cloud's own spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacementLoss {
    /// The distance between the two clouds' offsets.
    pub distance: f64,
    /// f32's step at the farthest placed point.
    pub step: f64,
    /// The placed cloud's point spacing (estimated).
    pub spacing: f64,
}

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
    /// Added to every position to give the file's own coordinates: large
    /// georeferenced coordinates are re-centred (in f64) before they are
    /// rounded to f32.
    pub offset: DVec3,
    /// Per-point intensity (LAS, E57, PCD).
    pub intensity: Option<Vec<u16>>,
    /// Per-point classification (LAS).
    pub classification: Option<Vec<u8>>,
    /// Where each scan's sensor stood (in this cloud's frame).
    pub sensors: Vec<Vec3>,
    /// Per point, its scan's index into `sensors` (None: every point is of
    /// scan 0, or there is no sensor).
    pub scan: Option<Vec<u16>>,
    /// The direction surfaces face on the whole (aerial LiDAR: up, +z).
    pub up: Option<Vec3>,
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
        let drop: Vec<bool> = self.positions.iter().map(|p| !p.is_finite()).collect();
        self.remove(&drop)
    }
}

impl PointCloud {
    /// Keeps the points (and their attributes) where `keep` is true; the
    /// caller mends the faces.
    fn retain_points(&mut self, keep: &[bool]) {
        retain_by(&mut self.positions, keep);
        if let Some(v) = self.normals.as_mut() {
            retain_by(v, keep);
        }
        if let Some(v) = self.colors.as_mut() {
            retain_by(v, keep);
        }
        if let Some(v) = self.intensity.as_mut() {
            retain_by(v, keep);
        }
        if let Some(v) = self.classification.as_mut() {
            retain_by(v, keep);
        }
        if let Some(v) = self.scan.as_mut() {
            retain_by(v, keep);
        }
    }

    /// The points `idx` (in that order) with their attributes; no faces.
    pub fn subset(&self, idx: &[u32]) -> PointCloud {
        self.subset_with(idx, true)
    }

    /// [`PointCloud::subset`], with the scanner's intensity and
    /// classification only when `scanner` (a fit reads neither).
    pub fn subset_with(&self, idx: &[u32], scanner: bool) -> PointCloud {
        fn pick<T: Copy>(v: &Option<Vec<T>>, idx: &[u32]) -> Option<Vec<T>> {
            v.as_ref()
                .map(|v| idx.iter().map(|&i| v[i as usize]).collect())
        }
        PointCloud {
            positions: idx.iter().map(|&i| self.positions[i as usize]).collect(),
            normals: pick(&self.normals, idx),
            colors: pick(&self.colors, idx),
            faces: Vec::new(),
            offset: self.offset,
            intensity: scanner.then(|| pick(&self.intensity, idx)).flatten(),
            classification: scanner.then(|| pick(&self.classification, idx)).flatten(),
            sensors: self.sensors.clone(),
            scan: pick(&self.scan, idx),
            up: self.up,
        }
    }

    /// Removes the points where `drop` is true (and the faces that use
    /// them); returns how many went.
    pub fn remove(&mut self, drop: &[bool]) -> usize {
        let keep: Vec<bool> = drop.iter().map(|d| !d).collect();
        let gone = drop.iter().filter(|d| **d).count();
        if gone > 0 {
            let mut remap = vec![u32::MAX; keep.len()];
            let mut next = 0u32;
            for (i, k) in keep.iter().enumerate() {
                if *k {
                    remap[i] = next;
                    next += 1;
                }
            }
            self.retain_points(&keep);
            self.faces.retain(|f| f.iter().all(|&i| keep[i as usize]));
            for f in &mut self.faces {
                for i in f.iter_mut() {
                    *i = remap[*i as usize];
                }
            }
        }
        gone
    }

    /// The sensor of point i, if the cloud knows one.
    pub fn sensor_of(&self, i: usize) -> Option<Vec3> {
        let s = self.scan.as_ref().map_or(0, |v| v[i] as usize);
        self.sensors.get(s).copied()
    }

    /// What placing `other` into this cloud's frame would cost it, where
    /// f32 cannot hold its points apart there: its positions move by the
    /// offsets' difference, and at the farthest of them f32 steps by more
    /// than a tenth of `other`'s point spacing (taken as its box diagonal
    /// over √n, a surface's). An aerial scan and a desk-top capture merged
    /// are hundreds of kilometres apart in the aerial scan's frame, where
    /// f32 steps by centimetres: the capture's millimetre spacing collapses
    /// and its splats degenerate. None where the placement is harmless
    /// (always, for clouds of one frame: the step is then about 10⁻⁷ of
    /// the extent).
    pub fn placement_loss(&self, other: &PointCloud) -> Option<PlacementLoss> {
        if self.is_empty() || other.is_empty() {
            return None;
        }
        let shift = other.offset - self.offset;
        let (lo, hi) = other.bbox();
        let far = (shift + lo.as_dvec3())
            .abs()
            .max((shift + hi.as_dvec3()).abs())
            .max_element();
        let step = far * f32::EPSILON as f64;
        let spacing = (hi - lo).length() as f64 / (other.len() as f64).sqrt();
        // a cloud at one spot has no spacing to lose (the fit refuses it
        // on its own terms)
        (spacing > 0.0 && step > 0.1 * spacing).then_some(PlacementLoss {
            distance: shift.length(),
            step,
            spacing,
        })
    }

    /// Appends `other` (placed by its own offset into this cloud's frame);
    /// attributes only one side has are filled (zero normals, grey,
    /// intensity 0, class 0), faces re-indexed, scans renumbered.
    pub fn append(&mut self, mut other: PointCloud) {
        let n0 = self.len();
        if n0 == 0 && self.sensors.is_empty() {
            *self = other;
            return;
        }
        let shift = (other.offset - self.offset).as_vec3();
        for p in &mut other.positions {
            *p += shift;
        }
        let n1 = other.len();
        fn join<T: Copy>(a: &mut Option<Vec<T>>, b: Option<Vec<T>>, n0: usize, n1: usize, fill: T) {
            match (a.as_mut(), b) {
                (None, None) => {}
                (Some(a), Some(b)) => a.extend(b),
                (Some(a), None) => a.extend(std::iter::repeat_n(fill, n1)),
                (None, Some(b)) => {
                    let mut v = vec![fill; n0];
                    v.extend(b);
                    *a = Some(v);
                }
            }
        }
        // scans: this cloud's points keep theirs (scan 0 when unnumbered)
        let base = self.sensors.len() as u16;
        let mine = self.sensors.is_empty() && other.sensors.is_empty();
        if !mine {
            let theirs: Vec<u16> = match other.scan.take() {
                Some(v) => v.into_iter().map(|s| s + base).collect(),
                None if other.sensors.is_empty() => vec![u16::MAX; n1],
                None => vec![base; n1],
            };
            if self.scan.is_none() {
                let own = if self.sensors.is_empty() { u16::MAX } else { 0 };
                self.scan = Some(vec![own; n0]);
            }
            if let Some(s) = self.scan.as_mut() {
                s.extend(theirs);
            }
            self.sensors
                .extend(other.sensors.iter().map(|s| *s + shift));
        }
        self.positions.extend(other.positions);
        join(&mut self.normals, other.normals, n0, n1, Vec3::ZERO);
        join(&mut self.colors, other.colors, n0, n1, [128, 128, 128]);
        join(&mut self.intensity, other.intensity, n0, n1, 0);
        join(&mut self.classification, other.classification, n0, n1, 0);
        self.faces
            .extend(other.faces.iter().map(|f| f.map(|i| i + n0 as u32)));
        if self.up != other.up {
            self.up = None;
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1 m square of 100 × 100 points (spacing 1 cm) at `offset`.
    fn square(offset: DVec3) -> PointCloud {
        let mut c = PointCloud::from_positions(
            (0..10_000)
                .map(|i| Vec3::new((i % 100) as f32 * 0.01, (i / 100) as f32 * 0.01, 0.0))
                .collect(),
        );
        c.offset = offset;
        c
    }

    /// Placed 5,000 km away, where f32 steps by about 0.6 m, the square's
    /// 1 cm spacing is lost; 10 m away (a step of about 1 µm) it is not.
    #[test]
    fn a_cloud_placed_where_f32_cannot_hold_its_spacing_is_reported() {
        let home = square(DVec3::ZERO);
        let far = home.placement_loss(&square(DVec3::new(6e5, 5e6, 0.0)));
        let l = far.expect("5,000 km away the spacing is lost");
        assert!((l.distance - 5.036e6).abs() < 1e3, "{l:?}");
        assert!(l.step > 0.1 && l.step > 10.0 * l.spacing, "{l:?}");
        assert!((l.spacing - 0.014).abs() < 1e-3, "{l:?}");
        assert_eq!(
            home.placement_loss(&square(DVec3::new(10.0, 0.0, 0.0))),
            None
        );
        assert_eq!(home.placement_loss(&home), None);
        // one point, however far: no spacing to lose
        let mut spot = PointCloud::from_positions(vec![Vec3::ONE]);
        spot.offset = DVec3::new(6e5, 5e6, 0.0);
        assert_eq!(home.placement_loss(&spot), None);
        assert_eq!(PointCloud::default().placement_loss(&home), None);
    }
}
