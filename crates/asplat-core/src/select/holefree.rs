//! Hole-free selection with quality factor s (paper §2.3.2).
//!
//! Repeat until P is empty: take a point p_i at random (a permutation drawn
//! from `seed`, so the result is deterministic; random within runs of
//! consecutive points, which the pipeline keeps in spatial order), fit its
//! splat, and
//! discard every point that the splat represents. **Radius rule:**
//! R_i = s · h_i, the splat's disc radius and the discard radius alike, so
//! at s = 1 the splat radius equals the local feature size (paper: "at
//! s = 1, the radius of splat is equal to the local feature size"). The
//! pipeline then stores R_i plus the local sample spacing as the splat's
//! disc radius, so the discs cover the surface between the samples too.
//!
//! **Discard test.** The paper discards points "inside a circle of radius
//! s·h_i in p_i's parametric domain". Projected distance alone would let a
//! splat on one side of a thin sheet (a bunny ear, a plate) discard the
//! points of the other side, leaving a hole there. A point p_j is discarded
//! only if all three hold:
//! 1. its projection lies in the disc: u_j² + v_j² ≤ R_i²;
//! 2. it lies near the patch: first-order distance to w = g(u, v) at most
//!    τ_i = max(3 · rms_i, R_i / 4), rms_i the fit's weighted residual
//!    (so noise is tolerated, a second sheet is not);
//! 3. its oriented normal agrees with the patch normal there: cos ≥ 0.5
//!    (the two sides of a sheet face opposite ways).
//!
//! Every point of P therefore either becomes a splat or lies within the
//! disc (and near the patch) of a selected one: the representation is hole
//! free with respect to P by construction.
use crate::mls::{patch_distance_grad, PolyFit};
use crate::neighbors::{Neighbor, NeighborIndex};
use crate::poly;
use crate::Frame;
use glam::{DVec3, Vec3};
use rand::seq::SliceRandom;
use rand::SeedableRng;

/// Parameters of the hole-free selection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoleFreeConfig {
    /// Quality factor s (> 0): splat radius s · h.
    pub quality: f64,
    /// Seed of the random visiting order.
    pub seed: u64,
}

impl Default for HoleFreeConfig {
    fn default() -> Self {
        Self {
            quality: 1.0,
            seed: 0,
        }
    }
}

/// A selected point with its fitted patch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Selected {
    /// Index of the point in P.
    pub index: usize,
    /// Its oriented frame.
    pub frame: Frame,
    /// Its local feature size.
    pub h: f64,
    /// Its polynomial.
    pub poly: PolyFit,
    /// Disc radius R = s · h.
    pub radius: f64,
}

/// Runs the greedy selection. `splat_of(i)` fits point i's splat: its
/// oriented frame, h and polynomial (None where its neighbourhood is
/// degenerate: such a point is never selected but may be covered).
///
/// The tests of a discarded point are made with a margin of 10⁻⁵ (disc
/// radius and cylinder height), so that they still hold after the splat is
/// rounded to f32 for storage: the coverage check of [`crate::metrics`]
/// then finds every input point covered.
pub fn select_hole_free(
    positions: &[Vec3],
    normals: &[Vec3],
    index: &NeighborIndex,
    cfg: &HoleFreeConfig,
    splat_of: impl FnMut(usize) -> Option<(Frame, f64, PolyFit)>,
) -> Vec<Selected> {
    let covered = vec![false; positions.len()];
    select_hole_free_from(positions, normals, index, cfg, covered, splat_of)
}

/// [`select_hole_free`] over the points not yet `covered` (a repair pass
/// after splats were shrunk: only what they no longer cover is selected).
pub fn select_hole_free_from(
    positions: &[Vec3],
    normals: &[Vec3],
    index: &NeighborIndex,
    cfg: &HoleFreeConfig,
    covered: Vec<bool>,
    mut splat_of: impl FnMut(usize) -> Option<(Frame, f64, PolyFit)>,
) -> Vec<Selected> {
    select_grown_from(positions, normals, index, cfg.seed, covered, |i| {
        splat_of(i).map(|(f, h, p)| (f, h, p, cfg.quality * h))
    })
}

/// The greedy loop of [`select_hole_free_from`] with each splat's radius
/// R chosen by `splat_of` (frame, h, polynomial, R): the hole-free rule
/// R = s·h, or a radius grown as far as the patch stays within a
/// tolerance (the error-bound selection). Each splat discards the points
/// it [`Represents`].
pub fn select_grown_from(
    positions: &[Vec3],
    normals: &[Vec3],
    index: &NeighborIndex,
    seed: u64,
    covered: Vec<bool>,
    mut splat_of: impl FnMut(usize) -> Option<(Frame, f64, PolyFit, f64)>,
) -> Vec<Selected> {
    greedy(positions, normals, index, seed, covered, 1, |next| {
        next.iter()
            .map(|&i| splat_of(i).map(|(f, h, p, r)| (f, h, p, r, ())))
            .collect()
    })
    .into_iter()
    .map(|(s, ())| s)
    .collect()
}

/// The greedy loops' visiting order: random within runs of 4096
/// consecutive points, runs in order. The pipeline's points are in spatial
/// (Morton) order, so this is random locally while the sweep stays
/// cache-friendly on big clouds.
fn visiting_order(n: usize, seed: u64) -> Vec<u32> {
    let mut order: Vec<u32> = (0..n as u32).collect();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    for run in order.chunks_mut(4096) {
        run.shuffle(&mut rng);
    }
    order
}

/// Marks the selected splat's point, and every point it [`Represents`],
/// covered.
fn discard(
    positions: &[Vec3],
    normals: &[Vec3],
    index: &NeighborIndex,
    sel: &Selected,
    covered: &mut [bool],
    cand: &mut Vec<Neighbor>,
) {
    let rep = Represents::new(sel.frame, sel.poly, sel.radius);
    covered[sel.index] = true;
    index.within_into(positions[sel.index], rep.reach as f32, cand);
    for nb in cand.iter() {
        let j = nb.index as usize;
        if !covered[j] && rep.test(positions[j], normals[j]).is_some() {
            covered[j] = true;
        }
    }
}

/// [`select_grown_from`] with the splats fitted `batch` at a time in
/// parallel: the next `batch` points of the visiting order not yet
/// covered are fitted at once (`splat_of` may not depend on what is
/// covered, so a splat fitted ahead is the one the sequential loop would
/// fit), then taken in order, skipping those an earlier one of the batch
/// covered. The result is that of the sequential loop; the fits of the
/// skipped points are the price. `W` is each worker's scratch, `T` what
/// `splat_of` returns beside the splat.
pub fn select_grown_batched<W: Default + Send, T: Send>(
    positions: &[Vec3],
    normals: &[Vec3],
    index: &NeighborIndex,
    seed: u64,
    covered: Vec<bool>,
    batch: usize,
    splat_of: impl Fn(&mut W, usize) -> Option<(Frame, f64, PolyFit, f64, T)> + Sync,
) -> Vec<(Selected, T)> {
    use rayon::prelude::*;
    greedy(positions, normals, index, seed, covered, batch, |next| {
        next.par_iter()
            .map_init(W::default, |w, &i| splat_of(w, i))
            .collect()
    })
}

/// One point's splat (frame, h, polynomial, R) and what comes with it.
type Fitted<T> = Option<(Frame, f64, PolyFit, f64, T)>;

/// The greedy loop itself: `fit` fits the next `batch` points of the
/// visiting order not yet covered (any way it likes, but each point on
/// its own), and they are taken in order, skipping those an earlier one
/// covered.
fn greedy<T>(
    positions: &[Vec3],
    normals: &[Vec3],
    index: &NeighborIndex,
    seed: u64,
    mut covered: Vec<bool>,
    batch: usize,
    mut fit: impl FnMut(&[usize]) -> Vec<Fitted<T>>,
) -> Vec<(Selected, T)> {
    let n = positions.len();
    let order = visiting_order(n, seed);
    let mut out = Vec::new();
    let mut cand: Vec<Neighbor> = Vec::new();
    let mut at = 0;
    let mut next: Vec<usize> = Vec::with_capacity(batch.max(1));
    while at < n {
        next.clear();
        while at < n && next.len() < batch.max(1) {
            let i = order[at] as usize;
            at += 1;
            if !covered[i] {
                next.push(i);
            }
        }
        for (&i, fitted) in next.iter().zip(fit(&next)) {
            if covered[i] {
                continue;
            }
            let Some((frame, h, poly, radius, extra)) = fitted else {
                continue;
            };
            let sel = Selected {
                index: i,
                frame,
                h,
                poly,
                radius,
            };
            discard(positions, normals, index, &sel, &mut covered, &mut cand);
            out.push((sel, extra));
        }
    }
    out
}

/// The discard test of one splat (the module doc's three conditions).
#[derive(Debug, Clone, Copy)]
pub struct Represents {
    frame: Frame,
    fit: PolyFit,
    /// R with the f32 margin
    r_in: f64,
    /// τ: the patch distance tolerated
    tau: f64,
    /// every point the splat represents lies within this of its origin
    pub reach: f64,
}

impl Represents {
    /// The test of the splat (frame, polynomial) with disc radius `r`.
    pub fn new(frame: Frame, fit: PolyFit, r: f64) -> Self {
        let tau = (3.0 * fit.rms).max(r / 4.0);
        let bound = poly::abs_bound(fit.degree, &fit.coeffs, r);
        let reach = (r * r + (bound + tau) * (bound + tau)).sqrt().min(2.0 * r);
        Self {
            frame,
            fit,
            r_in: r * (1.0 - 1e-5),
            tau,
            reach,
        }
    }

    /// The patch distance of the point at `p` with oriented normal `n`
    /// (zero: unknown) if the splat represents it, else None.
    pub fn test(&self, p: Vec3, n: Vec3) -> Option<f64> {
        let (frame, fit, r_in) = (&self.frame, &self.fit, self.r_in);
        let l = frame.to_local(p.as_dvec3());
        if l.x * l.x + l.y * l.y > r_in * r_in || l.z.abs() > r_in {
            return None;
        }
        let (d, gu, gv) = patch_distance_grad(fit.degree, &fit.coeffs, l);
        if d > self.tau {
            return None;
        }
        let np = (frame.n - frame.u * gu - frame.v * gv).normalize();
        let nj: DVec3 = n.as_dvec3();
        if nj.length_squared() > 0.0 && np.dot(nj) < 0.5 * nj.length() {
            return None;
        }
        Some(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poly::MAX_COEFFS;

    /// Fitting ahead in batches picks exactly the splats of the sequential
    /// loop, whatever the batch size.
    #[test]
    fn batched_selection_is_the_sequential_one() {
        let pts: Vec<Vec3> = crate::synth::fibonacci_sphere(3000, 0.3, 4)
            .iter()
            .map(|p| p.as_vec3())
            .collect();
        let normals: Vec<Vec3> = pts.iter().map(|p| p.normalize()).collect();
        let index = NeighborIndex::new(&pts);
        // a flat splat tangent to the unit sphere, its radius varying by
        // point so that the result depends on the visiting order
        let splat = |i: usize| {
            let n = normals[i].as_dvec3();
            let frame = Frame::from_normal(pts[i].as_dvec3(), n);
            let fit = PolyFit {
                degree: 1,
                coeffs: [0.0; MAX_COEFFS],
                rms: 0.0,
            };
            let r = 0.05 + 0.05 * ((i * 7919) % 13) as f64 / 13.0;
            (frame, r, fit, r)
        };
        let seq: Vec<usize> =
            select_grown_from(&pts, &normals, &index, 3, vec![false; 3000], |i| {
                Some(splat(i))
            })
            .iter()
            .map(|s| s.index)
            .collect();
        assert!(seq.len() > 50);
        for batch in [1, 7, 64] {
            let got: Vec<usize> = select_grown_batched(
                &pts,
                &normals,
                &index,
                3,
                vec![false; 3000],
                batch,
                |_: &mut (), i| {
                    let (f, h, p, r) = splat(i);
                    Some((f, h, p, r, ()))
                },
            )
            .iter()
            .map(|(s, _)| s.index)
            .collect();
            assert_eq!(got, seq, "batch {batch}");
        }
    }
}
