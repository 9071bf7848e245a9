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
//! θ(r) = exp(−4 r²/h²) cut off at r ≤ h (CGAL's WLOP uses the same θ; with
//! Lipman's narrower exp(−16 r²/h²) at this support the repulsion is
//! dominated by the nearest point and the iteration oscillates).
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
//! * start: M distinct points of P spread by a greedy Poisson-disk pass
//!   (radius tuned so about M survive, then topped up or thinned at random
//!   to exactly M; seeded). The paper notes LOP converges in fewer
//!   iterations from a set close to the cloud; a spread start also avoids
//!   the clumps a uniform random subset has;
//! * stop when the mean move of an iteration is below `tolerance` · d_M,
//!   or after `max_iters`.
//!
//! Each point keeps its list of P-neighbours within h + d_M/2 and
//! refreshes it only after moving d_M/4 since, so most iterations make no
//! kd-tree query against P.
//!
//! **Sides** (not in the paper): with P's oriented normals, each x_i
//! carries a normal (its seed's, then at every list refresh that of the
//! nearest listed point on its side) and is attracted only by the points
//! of P, and repelled only by those of X, whose normals lie on its side
//! (n_j · n_i > 0); the start's Poisson-disk pass likewise removes only
//! the points on its side. Where a thin part is thinner than h (an ear,
//! a plate), plain LOP's L1 median falls between the two sheets, and the
//! splats fitted there stand off both.
use crate::neighbors::{Neighbor, NeighborIndex};
use glam::{DVec3, Vec3};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rayon::prelude::*;
use wide::{f32x8, CmpLe};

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
            max_iters: 40,
            tolerance: 1e-2,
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
    /// Each point's normal (its side of the surface), where P's normals
    /// were given; empty otherwise.
    pub normals: Vec<Vec3>,
}

/// Projects M points onto P with LOP. `spacing` is P's mean
/// nearest-neighbour distance d_P; `normals`, P's oriented normals where
/// known, keep each point to its side of the surface (see the module doc).
pub fn lop_project(
    points: &[Vec3],
    normals: Option<&[Vec3]>,
    index: &NeighborIndex,
    m: usize,
    spacing: f64,
    cfg: &LopConfig,
) -> LopResult {
    let n = points.len();
    let m = m.min(n).max(1);
    let d_m = spacing * (n as f64 / m as f64).sqrt();
    let h = cfg.support * d_m;
    let inv = 4.0 / (h * h);
    let theta = |r2: f64| crate::math::exp_neg(-r2 * inv);
    let cut = h;
    let slack = 0.25 * d_m;
    let seeds = spread_subset(points, normals, index, m, d_m, cfg.seed);
    let mut x: Vec<DVec3> = seeds.iter().map(|&i| points[i].as_dvec3()).collect();
    // each point's side: its seed's normal (zero, on every side, without
    // normals)
    let mut nx: Vec<Vec3> = match normals {
        Some(nr) => seeds.iter().map(|&i| nr[i]).collect(),
        None => vec![Vec3::ZERO; m],
    };

    // WLOP density of P (fixed)
    let v: Option<Vec<f64>> = cfg.density_weights.then(|| {
        (0..n)
            .into_par_iter()
            .map_init(Vec::new, |buf: &mut Vec<Neighbor>, j| {
                index.within_into(points[j], cut as f32, buf);
                1.0 + buf.iter().map(|nb| theta(nb.dist2 as f64)).sum::<f64>()
            })
            .collect()
    });

    // cached P-neighbour lists and where they were built
    let mut lists: Vec<(DVec3, Vec<u32>)> = vec![(DVec3::splat(f64::INFINITY), Vec::new()); m];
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
                    xi.within_into(xf[i], cut as f32, buf);
                    buf.iter().map(|nb| theta(nb.dist2 as f64)).sum::<f64>()
                })
                .collect()
        });
        refresh_lists(&mut lists, &mut nx, &x, &xf, index, normals, cut, slack);
        let k = Kernel {
            cut,
            inv,
            d_m,
            mu: cfg.mu,
            repulsion: cfg.repulsion,
        };
        let next: Vec<DVec3> = (0..m)
            .into_par_iter()
            .map_init(
                || (Vec::<Neighbor>::new(), Scratch::default()),
                |(buf, scratch), i| {
                    let attract =
                        k.attraction(points, &lists[i].1, x[i], xf[i], v.as_deref(), scratch);
                    xi.within_into(xf[i], cut as f32, buf);
                    if normals.is_some() {
                        buf.retain(|nb| same_side(nx[nb.index as usize], nx[i]));
                    }
                    k.step(i, &x, buf, w.as_deref(), attract)
                },
            )
            .collect();
        last_move = x
            .iter()
            .zip(&next)
            .map(|(a, b)| (*a - *b).length())
            .sum::<f64>()
            / (m as f64 * d_m);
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
        normals: if normals.is_some() { nx } else { Vec::new() },
    }
}

/// Each LOP point's cached list of input points within `cut` (plus twice
/// `slack`, so that a list serves until its point moves `slack`), on its
/// own side of the surface where there are normals: rebuilt for the points
/// that moved more than `slack` since their list was made.
fn refresh_lists(
    lists: &mut [(DVec3, Vec<u32>)],
    nx: &mut [Vec3],
    x: &[DVec3],
    xf: &[Vec3],
    index: &NeighborIndex,
    normals: Option<&[Vec3]>,
    cut: f64,
    slack: f64,
) {
    lists
        .par_iter_mut()
        .zip(nx.par_iter_mut())
        .enumerate()
        .for_each_init(
            Vec::new,
            |buf: &mut Vec<Neighbor>, (i, ((at, list), side))| {
                if (x[i] - *at).length() > slack {
                    index.within_into(xf[i], (cut + 2.0 * slack) as f32, buf);
                    list.clear();
                    match normals {
                        Some(nr) => {
                            // the side follows the surface: the normal
                            // of the nearest point on it
                            let was = *side;
                            if let Some(near) = buf
                                .iter()
                                .filter(|nb| same_side(nr[nb.index as usize], was))
                                .min_by(|a, b| a.dist2.total_cmp(&b.dist2))
                            {
                                *side = nr[near.index as usize];
                            }
                            let now = *side;
                            list.extend(
                                buf.iter()
                                    .filter(|nb| same_side(nr[nb.index as usize], now))
                                    .map(|nb| nb.index),
                            );
                        }
                        None => list.extend(buf.iter().map(|nb| nb.index)),
                    }
                    *at = x[i];
                }
            },
        );
}

/// The LOP operator's weights for one iteration (paper §2.3.3, Lipman et
/// al. 2007 eq. 2–3): θ(r) = exp(−4r²/h²) cut at h.
struct Kernel {
    cut: f64,
    inv: f64,
    d_m: f64,
    mu: f64,
    repulsion: Repulsion,
}

/// Per-thread scratch of the attraction term (struct-of-arrays lanes).
#[derive(Default)]
struct Scratch {
    dx: Vec<f32>,
    dy: Vec<f32>,
    dz: Vec<f32>,
    vw: Vec<f32>,
}

impl Kernel {
    fn theta(&self, r2: f64) -> f64 {
        crate::math::exp_neg(-r2 * self.inv)
    }

    /// Attraction: the weighted L1 median of P's points `list` around
    /// x_i, in f32 relative to x_i so the loop vectorises (explicit 8-wide
    /// SIMD with `wide`: the compiler does not vectorise this reduction).
    fn attraction(
        &self,
        points: &[Vec3],
        list: &[u32],
        xi_p: DVec3,
        xf_i: Vec3,
        v: Option<&[f64]>,
        s: &mut Scratch,
    ) -> DVec3 {
        let Scratch { dx, dy, dz, vw } = s;
        dx.clear();
        dy.clear();
        dz.clear();
        vw.clear();
        for &j in list {
            let d = points[j as usize] - xf_i;
            dx.push(d.x);
            dy.push(d.y);
            dz.push(d.z);
            vw.push(v.map_or(1.0, |v| 1.0 / v[j as usize] as f32));
        }
        let (cut2, inv32, eps) = (
            (self.cut * self.cut) as f32,
            self.inv as f32,
            (1e-9 * self.d_m) as f32,
        );
        while dx.len() % 8 != 0 {
            dx.push(0.0);
            dy.push(0.0);
            dz.push(0.0);
            vw.push(0.0);
        }
        let (cut2, inv8, eps8, zero) = (
            f32x8::splat(cut2),
            f32x8::splat(inv32),
            f32x8::splat(eps),
            f32x8::ZERO,
        );
        let (mut sx, mut sy, mut sz, mut sw) = (zero, zero, zero, zero);
        let lane = |v: &[f32]| f32x8::new(std::array::from_fn(|l| v[l]));
        for j in (0..dx.len()).step_by(8) {
            let (cx, cy, cz, cw) = (
                lane(&dx[j..j + 8]),
                lane(&dy[j..j + 8]),
                lane(&dz[j..j + 8]),
                lane(&vw[j..j + 8]),
            );
            let r2 = cx * cx + cy * cy + cz * cz;
            let r = r2.sqrt().max(eps8);
            let a = (-(r2 * inv8)).exp() / r * r2.cmp_le(cut2).blend(cw, zero);
            sx += cx * a;
            sy += cy * a;
            sz += cz * a;
            sw += a;
        }
        let (ax, ay, az, aw) = (
            sx.reduce_add(),
            sy.reduce_add(),
            sz.reduce_add(),
            sw.reduce_add(),
        );
        let acc = xi_p * aw as f64 + DVec3::new(ax as f64, ay as f64, az as f64);
        let wsum = aw as f64;
        if wsum > 0.0 {
            acc / wsum
        } else {
            xi_p
        }
    }

    /// x_i's next position: `attract` plus μ times the weighted repulsion
    /// from its neighbours `near` in X (density weights `w` for WLOP).
    fn step(
        &self,
        i: usize,
        x: &[DVec3],
        near: &[Neighbor],
        w: Option<&[f64]>,
        attract: DVec3,
    ) -> DVec3 {
        let xi_p = x[i];
        let mut rep = DVec3::ZERO;
        let mut bsum = 0.0;
        for nb in near {
            let k = nb.index as usize;
            if k == i {
                continue;
            }
            let d = xi_p - x[k];
            let r = d.length().max(1e-6 * self.d_m);
            let mut b = match self.repulsion {
                Repulsion::Linear => self.theta(r * r) / r,
                Repulsion::Lipman => self.theta(r * r) / (r * r * r * r * r),
            };
            if let Some(w) = w {
                b *= w[k];
            }
            rep += d * b;
            bsum += b;
        }
        if bsum > 0.0 {
            attract + rep * (self.mu / bsum)
        } else {
            attract
        }
    }
}

/// Whether two oriented normals face the same side (n_a · n_b > 0); an
/// unknown (zero) normal is on every side.
pub(crate) fn same_side(a: Vec3, b: Vec3) -> bool {
    a.dot(b) > 0.0 || a == Vec3::ZERO || b == Vec3::ZERO
}

/// Exactly `m` distinct indices of P, spread out: a greedy Poisson-disk pass
/// over a seeded random order with radius r (every kept point removes the
/// points within r), r rescaled once so the count lands near m, then random
/// extras added or surplus dropped to make it exact. With `normals`, a
/// kept point removes only the points on its side.
fn spread_subset(
    points: &[Vec3],
    normals: Option<&[Vec3]>,
    index: &NeighborIndex,
    m: usize,
    d_m: f64,
    seed: u64,
) -> Vec<usize> {
    let n = points.len();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.shuffle(&mut rng);
    let pass = |r: f64| -> Vec<usize> {
        let mut taken = vec![false; n];
        let mut out = Vec::new();
        let mut buf = Vec::new();
        for &i in &order {
            let i = i as usize;
            if taken[i] {
                continue;
            }
            out.push(i);
            index.within_into(points[i], r as f32, &mut buf);
            for nb in &buf {
                let j = nb.index as usize;
                if normals.is_none_or(|nr| same_side(nr[j], nr[i])) {
                    taken[j] = true;
                }
            }
        }
        out
    };
    // random sequential packing keeps ~0.70 A / r² points; A ≈ m d_M²
    let r0 = 0.85 * d_m;
    let first = pass(r0);
    let r1 = r0 * (first.len() as f64 / m as f64).sqrt();
    let mut sel = pass(r1);
    if sel.len() > m {
        sel.shuffle(&mut rng);
        sel.truncate(m);
    } else if sel.len() < m {
        let mut used = vec![false; n];
        for &i in &sel {
            used[i] = true;
        }
        let mut rest: Vec<usize> = (0..n).filter(|&i| !used[i]).collect();
        rest.shuffle(&mut rng);
        sel.extend(rest.into_iter().take(m - sel.len()));
    }
    sel.sort_unstable();
    sel
}
