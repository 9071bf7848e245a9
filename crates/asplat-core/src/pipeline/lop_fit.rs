//! The splats of a LOP selection (paper §2.3.3 steps 3–4).
use super::stages::make_splat;
use super::{FitConfig, PointFrames};
use crate::cloud::PointCloud;
use crate::frame::Frame;
use crate::mls;
use crate::neighbors::{Neighbor, NeighborIndex};
use crate::select::{same_side, LopResult};
use crate::splat::Splat;
use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// Fits a splat at every LOP point d ∈ D against P ∪ D, with h from D
/// (paper §2.3.3 steps 3–4): h_d is the mean projected distance of d's six
/// nearest neighbours in D; the plane and polynomial use the points of P ∪ D
/// within 1.5 h_d; R = h_d; the normal is oriented like d's side
/// ([`LopResult::normals`], else that of the nearest point of P). With
/// the sides known, d's neighbours in D and its support in P ∪ D are the
/// points on its side only (n · n_d > 0): across a part thinner than
/// 1.5 h_d (an ear) the other sheet's points would bend the plane and the
/// polynomial between the two.
pub(super) fn fit_lop_splats(
    cloud: &PointCloud,
    frames: &PointFrames,
    p_index: &NeighborIndex,
    lop: &LopResult,
    cfg: &FitConfig,
) -> (Vec<Splat>, usize) {
    const KD: usize = 6;
    let d = &lop.points;
    let pos = &cloud.positions;
    let df: Vec<Vec3> = d.iter().map(|p| p.as_vec3()).collect();
    let mut union = pos.clone();
    union.extend_from_slice(&df);
    let sides = !lop.normals.is_empty();
    // the side of every point of P ∪ D (zero: any side)
    let union_n: Vec<Vec3> = match sides {
        true => frames.normals.iter().chain(&lop.normals).copied().collect(),
        false => Vec::new(),
    };
    let on_side = |j: usize, n: Vec3| !sides || same_side(union_n[j], n);
    let u_index = NeighborIndex::new(&union);
    let d_index = NeighborIndex::new(&df);
    let out: Vec<Option<(Splat, bool)>> = (0..d.len())
        .into_par_iter()
        .map_init(
            || (Vec::<Neighbor>::new(), Vec::<DVec3>::new()),
            |(nb, pts), i| {
                let c = d[i];
                p_index.knn_into(df[i], 1, nb);
                let near = nb.first()?.index as usize;
                let side = match sides {
                    true => lop.normals[i],
                    false => frames.normals[near],
                };
                // d's KD nearest on its side (more asked where sides are
                // known, so that the other sheet's leave enough); where
                // fewer than KD of them are on its side, the KD nearest
                // (the paper's): a point alone on its side among the other
                // side's (the dragon at 2 %: 2 of its 18 nearest) took a
                // disc of 8 % of the diagonal
                d_index.knn_into(df[i], if sides { 3 * KD + 1 } else { KD + 1 }, nb);
                let others = nb.iter().filter(|x| x.index as usize != i);
                let mut dn: Vec<DVec3> = others
                    .clone()
                    .filter(|x| on_side(pos.len() + x.index as usize, side))
                    .take(KD)
                    .map(|x| d[x.index as usize])
                    .collect();
                if dn.len() < KD {
                    dn = others.take(KD).map(|x| d[x.index as usize]).collect();
                }
                let h0 = dn.iter().map(|q| (*q - c).length()).sum::<f64>() / dn.len().max(1) as f64;
                if !(h0 > 0.0) {
                    return None;
                }
                u_index.within_into(df[i], (1.5 * h0) as f32, nb);
                pts.clear();
                pts.extend(
                    nb.iter()
                        .filter(|x| on_side(x.index as usize, side))
                        .map(|x| union[x.index as usize].as_dvec3()),
                );
                // too few on its side for a plane: the whole ball (the paper's)
                let plane = match mls::fit_plane(c, pts) {
                    Some(plane) => plane,
                    None => {
                        pts.clear();
                        pts.extend(nb.iter().map(|x| union[x.index as usize].as_dvec3()));
                        mls::fit_plane(c, pts)?
                    }
                };
                let mut frame = plane.frame;
                if frame.n.dot(side.as_dvec3()) < 0.0 {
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
