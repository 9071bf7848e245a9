//! The splat surface resampled as a dense point cloud (as PCL's MLS
//! upsampling does): every patch sampled on a square grid of the given
//! spacing inside its disc, each sample kept only by the splat that owns it
//! ([`Owners`]), so overlapping discs give one layer, not several. Normals
//! are the patch's at the sample; colours are the splat's.
use crate::neighbors::{Neighbor, NeighborIndex};
use crate::{PointCloud, SplatSet};
use glam::Vec3;
use rayon::prelude::*;

/// Samples of `set`'s surface about `spacing` apart (model units).
pub fn resample(set: &SplatSet, spacing: f64) -> PointCloud {
    if set.is_empty() || !(spacing > 0.0) {
        return PointCloud::default();
    }
    let owners = Owners::new(set);
    let m = set.degree;
    let per: Vec<Vec<(Vec3, Vec3, [u8; 3])>> = set
        .splats
        .par_iter()
        .enumerate()
        .map_init(Vec::new, |buf, (j, s)| {
            let r = s.radius as f64;
            let n = (r / spacing).floor() as i64;
            let f = s.frame();
            let c = s.coeffs_f64();
            let mut out = Vec::new();
            for a in -n..=n {
                for b in -n..=n {
                    let (u, v) = (a as f64 * spacing, b as f64 * spacing);
                    if !s.keeps(u, v) {
                        continue;
                    }
                    let q = f.patch_at(m, &c, u, v);
                    let (p, nrm) = (q.point.as_vec3(), q.normal.as_vec3());
                    if !owners.owns(j, p, nrm, 0.0, buf) {
                        continue; // a nearer splat owns this part
                    }
                    out.push((p, nrm, s.color));
                }
            }
            out
        })
        .collect();
    let mut cloud = PointCloud::default();
    let mut normals = Vec::new();
    let mut colors = Vec::new();
    for (p, n, c) in per.into_iter().flatten() {
        cloud.positions.push(p);
        normals.push(n);
        colors.push(c);
    }
    cloud.normals = Some(normals);
    cloud.colors = set.has_color.then_some(colors);
    cloud.sensors = set.sensors.clone();
    cloud
}

/// Which splat a point of the splat surface belongs to, so overlapping
/// patches give one layer: the splat whose origin is nearest, among those
/// facing the point's way (normals less than 90° apart). Splats of the
/// far side of a thin part (an ear, a sheet) face the other way, so they
/// never take the near side's points.
pub struct Owners<'a> {
    set: &'a SplatSet,
    index: NeighborIndex,
}

impl<'a> Owners<'a> {
    /// The owners of `set`'s surface.
    pub fn new(set: &'a SplatSet) -> Self {
        let origins: Vec<Vec3> = set.splats.iter().map(|s| s.origin).collect();
        Self {
            set,
            index: NeighborIndex::new(&origins),
        }
    }

    /// The index over the splats' origins.
    pub fn index(&self) -> &NeighborIndex {
        &self.index
    }

    /// True when splat `j` owns the point `p` of its patch (normal `n`)
    /// within `slack`: no splat facing `n`'s way has its origin nearer to
    /// `p` than |p − o_j| − slack. `buf` is scratch space.
    pub fn owns(&self, j: usize, p: Vec3, n: Vec3, slack: f32, buf: &mut Vec<Neighbor>) -> bool {
        let r = p.distance(self.set.splats[j].origin) - slack;
        if r <= 0.0 {
            return true;
        }
        self.index.within_into(p, r, buf);
        !buf.iter().any(|nb| {
            let i = nb.index as usize;
            i != j && nb.dist2 < r * r && self.set.splats[i].normal.dot(n) > 0.0
        })
    }
}
