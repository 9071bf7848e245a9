//! The splat surface resampled as a dense point cloud (as PCL's MLS
//! upsampling does): every patch sampled on a square grid of the given
//! spacing inside its disc, each sample kept only by the splat whose origin
//! is nearest to it, so overlapping discs give one layer, not several.
//! Normals are the patch's at the sample; colours are the splat's.
use crate::neighbors::NeighborIndex;
use crate::poly;
use crate::{PointCloud, SplatSet};
use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// Samples of `set`'s surface about `spacing` apart (model units).
pub fn resample(set: &SplatSet, spacing: f64) -> PointCloud {
    if set.is_empty() || !(spacing > 0.0) {
        return PointCloud::default();
    }
    let origins: Vec<Vec3> = set.splats.iter().map(|s| s.origin).collect();
    let index = NeighborIndex::new(&origins);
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
                    if u * u + v * v > r * r {
                        continue;
                    }
                    let (g, gu, gv) = poly::eval_grad(m, &c, u, v);
                    let p = f.to_world(DVec3::new(u, v, g)).as_vec3();
                    index.knn_into(p, 1, buf);
                    if buf.first().map(|nb| nb.index as usize) != Some(j) {
                        continue; // a nearer splat owns this part
                    }
                    let nrm = f.to_world_dir(DVec3::new(-gu, -gv, 1.0)).normalize();
                    out.push((p, nrm.as_vec3(), s.color));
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
