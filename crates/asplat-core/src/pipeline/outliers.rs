//! Statistical outlier removal, as PCL's `StatisticalOutlierRemoval`: a
//! point whose mean distance to its k nearest neighbours exceeds μ + α·σ
//! of that figure over the whole cloud is a stray (a reflection, a mixed
//! pixel at a depth edge, dust) and is dropped before the fit, so it never
//! becomes a splat of its own. Unlike PCL, a point must also stand beyond
//! β times the *median* of the figure: a real scan's sparse rims give the
//! distribution a long tail that moves μ + α·σ into genuine data (on the
//! clean bunny μ + 3σ alone drops 1.5 % of the points), while a stray
//! stands several spacings off.
//!
//! A stray near a dense surface (one or two spacings off, among overlapping
//! scans) has neighbours as close as anyone's, so a second test looks at
//! where it stands: its distance from the plane of its k neighbours (itself
//! left out) beyond 3× those neighbours' own RMS distance from that plane
//! (the local noise) and beyond the cloud's median spacing. Noise and
//! curvature move a point and its neighbours alike; a sharp edge raises the
//! neighbours' RMS with the point's distance; only a point off the surface
//! stands out on both counts.
use crate::neighbors::{all_knn, NeighborIndex};
use glam::Vec3;
use rayon::prelude::*;

/// Parameters of the outlier filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutlierFilter {
    /// Neighbours of each point's mean distance.
    pub k: usize,
    /// Points beyond μ + α·σ are strays. PCL's tutorial uses α = 1 with
    /// k = 50, which drops 5–15 % of the genuine points of a real scan
    /// (every sparse rim); α = 3 keeps those and still drops the strays
    /// that stand several spacings off the surface.
    pub alpha: f64,
    /// And beyond β times the median of the mean distances.
    pub beta: f64,
}

impl Default for OutlierFilter {
    fn default() -> Self {
        Self {
            k: 16,
            alpha: 3.0,
            beta: 3.0,
        }
    }
}

/// Which points are strays (true = drop).
pub fn statistical_outliers(positions: &[Vec3], f: &OutlierFilter) -> Vec<bool> {
    let n = positions.len();
    let k = (f.k + 1).min(n);
    if n < 3 || k < 2 {
        return vec![false; n];
    }
    let index = NeighborIndex::new(positions);
    let knn = all_knn(positions, &index, k);
    strays_in(positions, &knn, k, f)
}

/// [`statistical_outliers`] over a neighbour table already made: row i of
/// `knn` (`k` entries, `u32::MAX` pads) holds point i's nearest points,
/// itself among them (the fit's own neighbour stage).
pub fn strays_in(positions: &[Vec3], knn: &[u32], k: usize, f: &OutlierFilter) -> Vec<bool> {
    let n = positions.len();
    let k = k.min(f.k + 1);
    let stride = knn.len() / n.max(1);
    // per point: mean neighbour distance, nearest distance, and the
    // off-surface test (distance from the neighbours' plane, their RMS)
    let stats: Vec<(f64, f64, f64, f64)> = (0..n)
        .into_par_iter()
        .map(|i| {
            let row = &knn[i * stride..i * stride + k];
            // the neighbours (itself left out), on the stack
            let mut nb = [glam::DVec3::ZERO; 64];
            let mut len = 0;
            for &j in row {
                if j != u32::MAX && j as usize != i && len < nb.len() {
                    nb[len] = positions[j as usize].as_dvec3();
                    len += 1;
                }
            }
            if len == 0 {
                return (0.0, 0.0, 0.0, 0.0);
            }
            let nb = &nb[..len];
            let p = positions[i].as_dvec3();
            let (mut mean, mut nearest) = (0.0, f64::INFINITY);
            for q in nb {
                let d = (*q - p).length();
                mean += d;
                nearest = nearest.min(d);
            }
            let (off, rms) = plane_distance(p, nb);
            (mean / len as f64, nearest, off, rms)
        })
        .collect();
    let mean: Vec<f64> = stats.iter().map(|s| s.0).collect();
    let mut near: Vec<f64> = stats.iter().map(|s| s.1).collect();
    let spacing = *near.select_nth_unstable_by(n / 2, f64::total_cmp).1;
    let mu = mean.iter().sum::<f64>() / n as f64;
    let var = mean.iter().map(|d| (d - mu) * (d - mu)).sum::<f64>() / n as f64;
    let mut sorted = mean.clone();
    let mid = n / 2;
    let (_, med, _) = sorted.select_nth_unstable_by(mid, f64::total_cmp);
    let limit = (mu + f.alpha * var.sqrt()).max(f.beta * *med);
    stats
        .iter()
        .map(|&(d, _, off, rms)| d > limit || (off > 3.0 * rms && off > spacing))
        .collect()
}

/// The distance of `p` from the least-squares plane of `nb`, and `nb`'s RMS
/// distance from it.
fn plane_distance(p: glam::DVec3, nb: &[glam::DVec3]) -> (f64, f64) {
    let c = nb.iter().fold(glam::DVec3::ZERO, |a, q| a + *q) / nb.len() as f64;
    let mut cov = [[0.0; 3]; 3];
    for q in nb {
        let d = (*q - c).to_array();
        for r in 0..3 {
            for s in 0..3 {
                cov[r][s] += d[r] * d[s];
            }
        }
    }
    let (lambda, n) = crate::linalg::sym3_smallest(cov);
    let n = glam::DVec3::from_array(n);
    let rms = (lambda[0].max(0.0) / nb.len() as f64).sqrt();
    ((p - c).dot(n).abs(), rms)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strays_off_a_plane_are_found_and_the_plane_kept() {
        let mut rng = crate::testing::Rng::new(3);
        let mut pts: Vec<Vec3> = (0..4000)
            .map(|_| Vec3::new(rng.next_f64() as f32, rng.next_f64() as f32, 0.0))
            .collect();
        // 20 strays 0.2–0.5 off the plane (the spacing is about 0.008)
        for i in 0..20 {
            let t = i as f32 / 20.0;
            pts.push(Vec3::new(t, 1.0 - t, 0.2 + 0.3 * t));
        }
        let drop = statistical_outliers(&pts, &OutlierFilter::default());
        assert!(drop[4000..].iter().all(|d| *d), "every stray dropped");
        let lost = drop[..4000].iter().filter(|d| **d).count();
        assert!(lost <= 8, "{lost} plane points dropped");
    }
}
