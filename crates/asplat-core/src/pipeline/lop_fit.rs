//! The splats of a LOP selection (paper §2.3.3 steps 3–4).
use super::stages::make_splat;
use super::{FitConfig, PointFrames};
use crate::cloud::PointCloud;
use crate::frame::Frame;
use crate::mls;
use crate::neighbors::{Neighbor, NeighborIndex};
use crate::splat::Splat;
use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// Fits a splat at every LOP point d ∈ D against P ∪ D, with h from D
/// (paper §2.3.3 steps 3–4): h_d is the mean projected distance of d's six
/// nearest neighbours in D; the plane and polynomial use the points of P ∪ D
/// within 1.5 h_d; R = h_d; the normal is oriented like that of the nearest
/// point of P.
pub(super) fn fit_lop_splats(
    cloud: &PointCloud,
    frames: &PointFrames,
    p_index: &NeighborIndex,
    d: &[DVec3],
    cfg: &FitConfig,
) -> (Vec<Splat>, usize) {
    const KD: usize = 6;
    let pos = &cloud.positions;
    let df: Vec<Vec3> = d.iter().map(|p| p.as_vec3()).collect();
    let mut union = pos.clone();
    union.extend_from_slice(&df);
    let u_index = NeighborIndex::new(&union);
    let d_index = NeighborIndex::new(&df);
    let out: Vec<Option<(Splat, bool)>> = (0..d.len())
        .into_par_iter()
        .map_init(
            || (Vec::<Neighbor>::new(), Vec::<DVec3>::new()),
            |(nb, pts), i| {
                let c = d[i];
                d_index.knn_into(df[i], KD + 1, nb);
                let dn: Vec<DVec3> = nb
                    .iter()
                    .filter(|x| x.index as usize != i)
                    .map(|x| d[x.index as usize])
                    .collect();
                let h0 = dn.iter().map(|q| (*q - c).length()).sum::<f64>() / dn.len().max(1) as f64;
                if !(h0 > 0.0) {
                    return None;
                }
                u_index.within_into(df[i], (1.5 * h0) as f32, nb);
                pts.clear();
                pts.extend(nb.iter().map(|x| union[x.index as usize].as_dvec3()));
                let plane = mls::fit_plane(c, pts)?;
                let mut frame = plane.frame;
                p_index.knn_into(df[i], 1, nb);
                let near = nb.first()?.index as usize;
                let ref_n = frames.normals[near].as_dvec3();
                if frame.n.dot(ref_n) < 0.0 {
                    frame = Frame::from_normal(frame.origin, -frame.n);
                }
                let h = dn
                    .iter()
                    .map(|q| {
                        let l = frame.to_local(*q);
                        (l.x * l.x + l.y * l.y).sqrt()
                    })
                    .sum::<f64>()
                    / dn.len() as f64;
                let fit = mls::fit_poly(&frame, h, c, pts, cfg.degree);
                let color = match cloud.colors.as_ref() {
                    Some(cols) => cols[near],
                    None => [0; 3],
                };
                Some((
                    make_splat(&frame, h, h, &fit, color),
                    fit.degree < cfg.degree,
                ))
            },
        )
        .collect();
    let lowered = out.iter().flatten().filter(|s| s.1).count();
    (out.into_iter().flatten().map(|s| s.0).collect(), lowered)
}
