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
//!
//! Both tests run twice: the second round leaves the first round's strays
//! out of every neighbourhood and out of the statistics, so a stray that
//! another stray beside it shielded is found too. On the simulated scans
//! (`synth::scanned`: noise 0.5 spacing, 1 % strays 2–10 spacings off) one
//! round kept strays up to 5.2 spacings off (22 of 253 on the sphere, the
//! farthest became splats 10σ off the surface); two keep 9, none beyond 2
//! spacings, for 0.3 % more of the surface's own points dropped (its noise
//! tail).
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
    let none = vec![false; n];
    let (first, stats) = strays_round(positions, knn, k, f, &none, None);
    let (second, _) = strays_round(positions, knn, k, f, &first, Some(&stats));
    first.iter().zip(&second).map(|(a, b)| *a || *b).collect()
}

/// Per point: mean neighbour distance, nearest distance, distance from the
/// neighbours' plane and their RMS from it (NaN distances: no figure).
type Stats = Vec<(f64, f64, f64, f64)>;

/// One round of the two tests, with the points `gone` marks left out of
/// every neighbourhood (a first round's strays no longer shield a second
/// stray beside them, nor widen the statistics). `before`: the last
/// round's figures, kept where no neighbour went.
fn strays_round(
    positions: &[Vec3],
    knn: &[u32],
    k: usize,
    f: &OutlierFilter,
    gone: &[bool],
    before: Option<&Stats>,
) -> (Vec<bool>, Stats) {
    let n = positions.len();
    let k = k.min(f.k + 1);
    let stride = knn.len() / n.max(1);
    let stats: Stats = (0..n)
        .into_par_iter()
        .map(|i| {
            if gone[i] {
                return (f64::NAN, f64::NAN, 0.0, 0.0);
            }
            let row = &knn[i * stride..i * stride + k];
            if let Some(b) = before {
                if !row.iter().any(|&j| j != u32::MAX && gone[j as usize]) {
                    return b[i];
                }
            }
            let mut nb = [glam::DVec3::ZERO; 64];
            let mut len = 0;
            for &j in row {
                if j != u32::MAX && j as usize != i && !gone[j as usize] && len < nb.len() {
                    nb[len] = positions[j as usize].as_dvec3();
                    len += 1;
                }
            }
            if len < 3 {
                return (f64::NAN, f64::NAN, 0.0, 0.0);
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
    let mut mean: Vec<f64> = stats
        .iter()
        .map(|s| s.0)
        .filter(|d| d.is_finite())
        .collect();
    let mut near: Vec<f64> = stats
        .iter()
        .map(|s| s.1)
        .filter(|d| d.is_finite())
        .collect();
    let m = mean.len();
    if m == 0 {
        return (vec![false; n], stats);
    }
    let spacing = *near.select_nth_unstable_by(m / 2, f64::total_cmp).1;
    let mu = mean.iter().sum::<f64>() / m as f64;
    let var = mean.iter().map(|d| (d - mu) * (d - mu)).sum::<f64>() / m as f64;
    let med = *mean.select_nth_unstable_by(m / 2, f64::total_cmp).1;
    let limit = (mu + f.alpha * var.sqrt()).max(f.beta * med);
    let drop = stats
        .iter()
        .map(|&(d, _, off, rms)| d > limit || (off > 3.0 * rms && off > spacing))
        .collect();
    (drop, stats)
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

    #[test]
    fn strays_of_simulated_scans_go_and_the_surface_stays() {
        use crate::synth::{scanned, ScanSim, Star};
        // noise σ = 0.5 spacing, 1 % strays 2–10 spacings off, 3 scans
        for star in [Star::Sphere, Star::Blob] {
            let (c, spacing) = scanned(star, 60_000, &ScanSim::default(), 4);
            let drop = statistical_outliers(&c.positions, &OutlierFilter::default());
            let off: Vec<f64> = c
                .positions
                .iter()
                .map(|p| star.distance(p.as_dvec3()) / spacing)
                .collect();
            // a stray far off is never kept (the second round finds the
            // ones a first-round stray beside them shielded)
            let kept_far = (0..c.len()).filter(|&i| off[i] > 4.0 && !drop[i]).count();
            assert_eq!(kept_far, 0, "{star:?}: strays over 4 spacings off kept");
            let strays = (0..c.len()).filter(|&i| off[i] > 2.0).count();
            let caught = (0..c.len()).filter(|&i| off[i] > 2.0 && drop[i]).count();
            assert!(
                caught * 100 >= strays * 95,
                "{star:?}: {caught} of {strays} strays dropped"
            );
            // the surface's own points (within 3σ) mostly stay
            let surface = (0..c.len()).filter(|&i| off[i] <= 1.5).count();
            let lost = (0..c.len()).filter(|&i| off[i] <= 1.5 && drop[i]).count();
            assert!(
                lost * 100 <= surface * 3,
                "{star:?}: {lost} of {surface} surface points dropped"
            );
        }
    }
}
