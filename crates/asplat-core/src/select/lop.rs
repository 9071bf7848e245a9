//! Fixed-count decimation by the Locally Optimal Projection operator
//! (paper §2.3.3; Lipman, Cohen-Or, Levin, Tal-Ezer, SIGGRAPH 2007), with
//! the weighted variant of Huang et al. (WLOP, SIGGRAPH Asia 2009) as an
//! option.
//!
//! One iteration moves every x_i of X (M points) to
//!
//! x_i ← Σ_j p_j α_ij / Σ_j α_ij  +  μ Σ_i' (x_i − x_i') β_ii' / Σ_i' β_ii'
//!
//! with α_ij = θ(‖x_i − p_j‖)/‖x_i − p_j‖ (attraction to P, an L1 median),
//! β_ii' = θ(r) |η'(r)| / r at r = ‖x_i − x_i'‖ (repulsion within X) and
//! θ(r) = exp(−16 r²/h²) cut off at r ≤ h.
//!
//! **Parameters** (derived from the data, never absolute):
//! * support h = 2 · d_M, where d_M = d_P · √(N/M) is the spacing M points
//!   would have on the surface the input covers at spacing d_P (its mean
//!   nearest-neighbour distance);
//! * μ = 0.45 (Lipman: μ ∈ [0, ½));
//! * repulsion η(r) = −r (Huang et al.: β = θ(r)/r, gentler and more even
//!   than Lipman's η = 1/(3r³); that one is [`Repulsion::Lipman`]);
//! * density weights (WLOP): attraction divided by v_j = 1 + Σ θ(‖p_j − p_j'‖)
//!   and repulsion multiplied by w_i' = 1 + Σ θ(‖x_i' − x_i''‖);
//! * start: M distinct random points of P (seeded); stop when no point
//!   moved more than 10⁻³ d_M in an iteration, or after `max_iters`.
use crate::neighbors::{Neighbor, NeighborIndex};
use glam::{DVec3, Vec3};
use rand::seq::index::sample;
use rand::SeedableRng;
use rayon::prelude::*;

/// Which repulsion term.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Repulsion {
    /// η(r) = −r (Huang et al. 2009), the default.
    Linear,
    /// η(r) = 1/(3r³) (Lipman et al. 2007).
    Lipman,
}

/// LOP parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LopConfig {
    /// Support radius h as a multiple of d_M.
    pub support: f64,
    /// Repulsion weight μ.
    pub mu: f64,
    /// Iteration cap.
    pub max_iters: usize,
    /// Stop when the largest move is below this multiple of d_M.
    pub tolerance: f64,
    /// Repulsion term.
    pub repulsion: Repulsion,
    /// WLOP density weights.
    pub density_weights: bool,
    /// Seed of the initial subset.
    pub seed: u64,
}

impl Default for LopConfig {
    fn default() -> Self {
        Self {
            support: 2.0,
            mu: 0.45,
            max_iters: 60,
            tolerance: 1e-3,
            repulsion: Repulsion::Linear,
            density_weights: false,
            seed: 0,
        }
    }
}

/// Output of [`lop_project`].
#[derive(Debug, Clone, PartialEq)]
pub struct LopResult {
    /// The M projected points D.
    pub points: Vec<DVec3>,
    /// Iterations run.
    pub iterations: usize,
    /// Largest move in the last iteration, in units of d_M.
    pub last_move: f64,
    /// The spacing d_M used.
    pub d_m: f64,
}

/// Projects M points onto P with LOP. `spacing` is P's mean
/// nearest-neighbour distance d_P.
pub fn lop_project(
    points: &[Vec3],
    index: &NeighborIndex,
    m: usize,
    spacing: f64,
    cfg: &LopConfig,
) -> LopResult {
    let n = points.len();
    let m = m.min(n).max(1);
    let d_m = spacing * (n as f64 / m as f64).sqrt();
    let h = cfg.support * d_m;
    let inv = 16.0 / (h * h);
    let theta = |r2: f64| (-r2 * inv).exp();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(cfg.seed);
    let mut x: Vec<DVec3> = sample(&mut rng, n, m)
        .into_iter()
        .map(|i| points[i].as_dvec3())
        .collect();
    x.sort_by(|a, b| a.x.total_cmp(&b.x));

    // WLOP density of P (fixed)
    let v: Option<Vec<f64>> = cfg.density_weights.then(|| {
        (0..n)
            .into_par_iter()
            .map_init(Vec::new, |buf: &mut Vec<Neighbor>, j| {
                index.within_into(points[j], h as f32, buf);
                1.0 + buf.iter().map(|nb| theta(nb.dist2 as f64)).sum::<f64>()
            })
            .collect()
    });

    let mut iterations = 0;
    let mut last_move = f64::INFINITY;
    while iterations < cfg.max_iters {
        iterations += 1;
        let xf: Vec<Vec3> = x.iter().map(|p| p.as_vec3()).collect();
        let xi = NeighborIndex::new(&xf);
        let w: Option<Vec<f64>> = cfg.density_weights.then(|| {
            (0..m)
                .into_par_iter()
                .map_init(Vec::new, |buf: &mut Vec<Neighbor>, i| {
                    xi.within_into(xf[i], h as f32, buf);
                    buf.iter().map(|nb| theta(nb.dist2 as f64)).sum::<f64>()
                })
                .collect()
        });
        let next: Vec<DVec3> = (0..m)
            .into_par_iter()
            .map_init(Vec::new, |buf: &mut Vec<Neighbor>, i| {
                let xi_p = x[i];
                // attraction (L1 median of P around x_i)
                index.within_into(xf[i], h as f32, buf);
                let mut acc = DVec3::ZERO;
                let mut wsum = 0.0;
                for nb in buf.iter() {
                    let p = points[nb.index as usize].as_dvec3();
                    let r = (xi_p - p).length().max(1e-9 * d_m);
                    let mut a = theta(r * r) / r;
                    if let Some(v) = v.as_ref() {
                        a /= v[nb.index as usize];
                    }
                    acc += p * a;
                    wsum += a;
                }
                let attract = if wsum > 0.0 { acc / wsum } else { xi_p };
                // repulsion within X
                xi.within_into(xf[i], h as f32, buf);
                let mut rep = DVec3::ZERO;
                let mut bsum = 0.0;
                for nb in buf.iter() {
                    let k = nb.index as usize;
                    if k == i {
                        continue;
                    }
                    let d = xi_p - x[k];
                    let r = d.length().max(1e-6 * d_m);
                    let mut b = match cfg.repulsion {
                        Repulsion::Linear => theta(r * r) / r,
                        Repulsion::Lipman => theta(r * r) / (r * r * r * r * r),
                    };
                    if let Some(w) = w.as_ref() {
                        b *= w[k];
                    }
                    rep += d * b;
                    bsum += b;
                }
                if bsum > 0.0 {
                    attract + rep * (cfg.mu / bsum)
                } else {
                    attract
                }
            })
            .collect();
        last_move = x
            .iter()
            .zip(&next)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f64::max)
            / d_m;
        x = next;
        if last_move < cfg.tolerance {
            break;
        }
    }
    LopResult {
        points: x,
        iterations,
        last_move,
        d_m,
    }
}
