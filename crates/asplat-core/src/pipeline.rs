//! The whole fit (paper §2.3): a point cloud in, a [`SplatSet`] out.
//!
//! Stages, each timed:
//! 1. **neighbors**: one kd-tree over P, the k nearest neighbours of every
//!    point, queried in parallel;
//! 2. **fit**: the MLS plane and h at every point (parallel), consistent
//!    orientation ([`crate::orient`]), and the polynomial of every point
//!    that becomes a splat;
//! 3. **select**: hole-free (quality s), LOP (count M) or all points.
use crate::cloud::PointCloud;
use crate::error::CoreError;
use crate::frame::Frame;
use crate::linalg::sym3_eigen;
use crate::mls::{self, PolyFit};
use crate::neighbors::{Neighbor, NeighborIndex};
use crate::orient::orient_normals;
use crate::poly::MAX_COEFFS;
use crate::select::{lop_project, select_hole_free, HoleFreeConfig, LopConfig};
use crate::splat::{Splat, SplatSet};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::time::Instant;

/// Which points become splats.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Selection {
    /// Hole-free selection with quality factor s (paper §2.3.2).
    HoleFree {
        /// Quality factor s.
        quality: f64,
    },
    /// Exactly M splats placed by LOP (paper §2.3.3).
    Count(usize),
    /// Every point is a splat (the full MLS representation), R = h.
    All,
}

/// Parameters of [`fit_cloud`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitConfig {
    /// Polynomial degree 1–4.
    pub degree: usize,
    /// Neighbourhood size k of each splat's MLS fit (defines h and the
    /// polynomial's support).
    pub k: usize,
    /// Neighbourhood size of the per-point normals used for orientation and
    /// for the normal-agreement test of the selection.
    pub k_normal: usize,
    /// Selection method.
    pub selection: Selection,
    /// Seed for the random choices (visiting order, LOP start).
    pub seed: u64,
    /// LOP parameters (used by [`Selection::Count`]).
    pub lop: LopConfig,
}

/// Default neighbourhood size of a splat's fit.
///
/// k fixes h (the mean projected distance of the k neighbours), and h fixes
/// how many input points one splat stands for: with R = s·h the hole-free
/// selection keeps about 3.5/k–4.5/k of the points at s = 1 on any model,
/// whatever its resolution or units (measured: 19 % at k = 16, 12 % at 32,
/// 6.3 % at 64, 4.3 % at 100 on the bunny, the same within a few tenths on
/// the other models). The paper reports 2.7–6.1 % kept at s = 1, i.e. one
/// splat for 16–37 input points; k = 100 is that operating point. Use a
/// smaller k (or s < 1) for more, smaller, more local splats.
pub const DEFAULT_K: usize = 100;

/// Largest weighted RMS residual of a splat's fit, as a fraction of its h,
/// before its neighbourhood is halved (see the pipeline's splat fit).
pub const ADAPT_RESIDUAL: f64 = 0.05;

/// Default neighbourhood size of the per-point normals (as PCL, CGAL and
/// Open3D use for normal estimation).
pub const DEFAULT_K_NORMAL: usize = 16;

impl Default for FitConfig {
    fn default() -> Self {
        Self {
            degree: 2,
            k: DEFAULT_K,
            k_normal: DEFAULT_K_NORMAL,
            selection: Selection::HoleFree { quality: 1.0 },
            seed: 0,
            lop: LopConfig::default(),
        }
    }
}

/// Seconds spent in each stage.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimes {
    /// kd-tree and k-nearest-neighbour queries.
    pub neighbors: f64,
    /// Planes, orientation, polynomials.
    pub fit: f64,
    /// Selection (hole-free greedy or LOP iterations).
    pub select: f64,
}

/// What [`fit_cloud`] returns.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOutput {
    /// The splats.
    pub splats: SplatSet,
    /// Stage timings.
    pub times: StageTimes,
    /// Mean nearest-neighbour spacing of the input.
    pub spacing: f64,
    /// Points whose neighbourhood was degenerate (no plane).
    pub degenerate: usize,
    /// Splats whose degree fell back below the one asked for.
    pub lowered_degree: usize,
    /// LOP iterations (count selection only).
    pub lop_iterations: Option<usize>,
    /// The LOP points D before the splat fit (count selection only).
    pub lop_points: Option<Vec<Vec3>>,
    /// Seconds of the LOP iterations alone (count selection only).
    pub lop_seconds: Option<f64>,
}

/// Per-point plane fits, compact: normal, offset of o along n, h.
pub struct PointFrames {
    /// Oriented unit normals (zero where degenerate).
    pub normals: Vec<Vec3>,
    /// o = p − n · offset.
    pub offsets: Vec<f32>,
    /// Local feature size (0 where degenerate).
    pub h: Vec<f32>,
}

impl PointFrames {
    /// Frame and h of point i, if its neighbourhood was not degenerate.
    pub fn get(&self, positions: &[Vec3], i: usize) -> Option<(Frame, f64)> {
        let h = self.h[i];
        if h <= 0.0 {
            return None;
        }
        let n = self.normals[i].as_dvec3();
        let o = positions[i].as_dvec3() - n * self.offsets[i] as f64;
        Some((Frame::from_normal(o, n), h as f64))
    }
}

/// Checks that the cloud can carry a surface at all.
pub fn validate_cloud(positions: &[Vec3], k: usize) -> Result<(), CoreError> {
    let n = positions.len();
    if n < k + 1 || n < 3 {
        return Err(CoreError::TooFewPoints {
            have: n,
            need: (k + 1).max(3),
            k,
        });
    }
    let (lo, hi) = crate::cloud::bbox(positions);
    if (hi - lo).length() == 0.0 {
        return Err(CoreError::SinglePoint(n));
    }
    let c = positions.iter().fold(DVec3::ZERO, |a, p| a + p.as_dvec3()) / n as f64;
    let mut cov = [[0.0; 3]; 3];
    for p in positions {
        let d = (p.as_dvec3() - c).to_array();
        for r in 0..3 {
            for s in 0..3 {
                cov[r][s] += d[r] * d[s];
            }
        }
    }
    let (vals, _) = sym3_eigen(cov);
    if vals[1] <= 1e-12 * vals[2] {
        return Err(CoreError::Collinear(n));
    }
    Ok(())
}

/// Progress reporting hook (the CLI draws bars with it).
pub trait Progress: Sync {
    /// A stage with `total` units of work starts.
    fn start(&self, _stage: &str, _total: u64) {}
    /// `n` more units are done.
    fn inc(&self, _n: u64) {}
}

/// A [`Progress`] that reports nothing.
pub struct NoProgress;
impl Progress for NoProgress {}

/// Fits `cloud` as configured.
pub fn fit_cloud(
    cloud: &PointCloud,
    cfg: &FitConfig,
    progress: &dyn Progress,
) -> Result<FitOutput, CoreError> {
    if !(1..=4).contains(&cfg.degree) {
        return Err(CoreError::InvalidParameter(format!(
            "degree {} (must be 1 to 4)",
            cfg.degree
        )));
    }
    if cfg.k < 3 {
        return Err(CoreError::InvalidParameter(format!(
            "k = {} (must be at least 3)",
            cfg.k
        )));
    }
    if let Selection::HoleFree { quality } = cfg.selection {
        if !(quality > 0.0 && quality.is_finite()) {
            return Err(CoreError::InvalidParameter(format!(
                "quality {quality} (must be positive)"
            )));
        }
    }
    if cfg.k_normal < 3 {
        return Err(CoreError::InvalidParameter(format!(
            "k_normal = {} (must be at least 3)",
            cfg.k_normal
        )));
    }
    validate_cloud(&cloud.positions, cfg.k.min(cfg.k_normal).max(3))?;
    // Work on a spatially sorted copy (Morton order): neighbours then sit
    // near each other in memory, which keeps large clouds fast.
    let (sorted, perm) = spatial_sort(cloud);
    let cloud = &sorted;
    let pos = &cloud.positions;
    let n = pos.len();
    let k_fit = cfg.k.min(n - 1);
    let stride = cfg.k_normal.min(n - 1) + 1;
    let mut times = StageTimes::default();

    // 1. neighbours
    let t0 = Instant::now();
    progress.start("neighbors", n as u64);
    let index = NeighborIndex::new(pos);
    let knn = crate::neighbors::all_knn(pos, &index, stride);
    progress.inc(n as u64);
    times.neighbors = t0.elapsed().as_secs_f64();

    // 2a. planes and h at every point
    let t1 = Instant::now();
    progress.start("planes", n as u64);
    let gather = |i: usize, buf: &mut Vec<DVec3>| {
        buf.clear();
        buf.extend(
            knn[i * stride..(i + 1) * stride]
                .iter()
                .filter(|&&j| j != u32::MAX)
                .map(|&j| pos[j as usize].as_dvec3()),
        );
    };
    let planes: Vec<(DVec3, f64, f64)> = (0..n)
        .into_par_iter()
        .map_init(Vec::new, |buf, i| {
            gather(i, buf);
            let p = pos[i].as_dvec3();
            match mls::fit_plane(p, buf) {
                Some(pl) => (pl.frame.n, pl.frame.n.dot(p - pl.frame.origin), pl.h),
                None => (DVec3::ZERO, 0.0, 0.0),
            }
        })
        .collect();
    let mut normals: Vec<Vec3> = planes.iter().map(|p| p.0.as_vec3()).collect();
    let mut offsets: Vec<f32> = planes.iter().map(|p| p.1 as f32).collect();
    let hs: Vec<f32> = planes.iter().map(|p| p.2 as f32).collect();
    drop(planes);
    let degenerate = hs.iter().filter(|h| **h <= 0.0).count();
    if degenerate == n {
        return Err(CoreError::Collinear(n));
    }
    let flipped = orient_normals(pos, &mut normals, &knn, stride, cloud.normals.as_deref());
    for (o, f) in offsets.iter_mut().zip(flipped) {
        if f {
            *o = -*o;
        }
    }
    let frames = PointFrames {
        normals,
        offsets,
        h: hs,
    };
    // each point's distance to its nearest other point (0 where all its
    // neighbours coincide with it): the mean spacing d_P, and the local
    // spacing added to the splat radii below
    let nn_dist: Vec<f32> = (0..n)
        .into_par_iter()
        .map(|i| {
            knn[i * stride..(i + 1) * stride]
                .iter()
                .filter(|&&j| j != u32::MAX)
                .map(|&j| (pos[j as usize] - pos[i]).length())
                .find(|d| *d > 0.0)
                .unwrap_or(0.0)
        })
        .collect();
    let spacing = {
        let (s, c) = nn_dist
            .iter()
            .filter(|d| **d > 0.0)
            .fold((0.0f64, 0usize), |(s, c), d| (s + *d as f64, c + 1));
        if c > 0 {
            s / c as f64
        } else {
            0.0
        }
    };
    // The splat at point i (paper §2.3.1): its own k-neighbourhood gives
    // the plane, h and the polynomial; the frame is turned to agree with the
    // oriented per-point normal.
    // Neighbours whose oriented normal faces away from point i's are left
    // out of its fit: on a sheet thinner than the neighbourhood (an ear, a
    // plate) they belong to the other side.
    let splat_nbrs = |i: usize, k_fit: usize, nb: &mut Vec<Neighbor>, buf: &mut Vec<DVec3>| {
        if k_fit < stride {
            nb.clear();
            nb.extend(
                knn[i * stride..i * stride + k_fit + 1]
                    .iter()
                    .filter(|&&j| j != u32::MAX)
                    .map(|&j| Neighbor {
                        index: j,
                        dist2: 0.0,
                    }),
            );
        } else {
            index.knn_into(pos[i], k_fit + 1, nb);
        }
        let ni = frames.normals[i];
        nb.retain(|x| frames.normals[x.index as usize].dot(ni) >= 0.0);
        buf.clear();
        buf.extend(nb.iter().map(|x| pos[x.index as usize].as_dvec3()));
    };
    let splat_of = |i: usize,
                    nb: &mut Vec<Neighbor>,
                    buf: &mut Vec<DVec3>|
     -> Option<(Frame, f64, PolyFit, [u8; 3])> {
        // Adaptive support (degrees 2–4): the patch must represent its
        // neighbourhood to within 5 % of h (weighted RMS residual); where it
        // cannot (detail
        // finer than the neighbourhood, a fold, a thin part), the
        // neighbourhood is halved, down to k_normal. This is the local
        // feature size adapting to the data, so a coarse scan of a detailed
        // model gets smaller splats where it needs them.
        let p = pos[i].as_dvec3();
        let mut k_try = k_fit;
        let (frame, h, fit) = loop {
            splat_nbrs(i, k_try, nb, buf);
            // the same neighbourhood as the per-point normals: reuse that plane
            let (frame, h) = if k_try + 1 == stride {
                frames.get(pos, i)?
            } else {
                match mls::fit_plane(p, buf) {
                    Some(plane) => {
                        let mut frame = plane.frame;
                        let ni = frames.normals[i].as_dvec3();
                        if ni.length_squared() > 0.0 && frame.n.dot(ni) < 0.0 {
                            frame = Frame::from_normal(frame.origin, -frame.n);
                        }
                        (frame, plane.h)
                    }
                    None => frames.get(pos, i)?,
                }
            };
            let smaller = (k_try / 2).max(cfg.k_normal.min(k_fit));
            // the residual decides the support below and the hole-free
            // discard tolerance; --all at the smallest support needs neither
            let need_rms =
                !matches!(cfg.selection, Selection::All) || (cfg.degree >= 2 && smaller < k_try);
            let fit = mls::fit_poly_with(&frame, h, p, buf, cfg.degree, need_rms);
            // planes (degree 1) keep the paper's fixed support: a plane's
            // residual over a curved neighbourhood is large by nature, and
            // its splat size is what s is for
            if cfg.degree < 2 || fit.rms <= ADAPT_RESIDUAL * h || smaller >= k_try {
                break (frame, h, fit);
            }
            k_try = smaller;
        };
        // colour: Gaussian-weighted mean of the neighbours' colours
        let color = match cloud.colors.as_ref() {
            None => [0; 3],
            Some(cols) => {
                let mut acc = [0.0f64; 3];
                let mut ws = 0.0;
                for (x, q) in nb.iter().zip(buf.iter()) {
                    let w = mls::theta((*q - p).length_squared(), h);
                    for (a, c) in acc.iter_mut().zip(cols[x.index as usize]) {
                        *a += w * c as f64;
                    }
                    ws += w;
                }
                acc.map(|a| (a / ws).round().clamp(0.0, 255.0) as u8)
            }
        };
        Some((frame, h, fit, color))
    };
    // The stored splat radius is the discard radius s·h plus the local
    // sample spacing (the mean nearest-neighbour distance of the point's
    // normal neighbourhood): the discard rule puts every *input point* in a
    // disc, and every surface point lies within about one spacing of an
    // input point, so the discs then cover the surface between the samples
    // too (no pinholes in the rendering).
    let local_spacing = |i: usize| -> f64 {
        let row = &knn[i * stride..(i + 1) * stride];
        let (sum, cnt) = row
            .iter()
            .filter(|&&j| j != u32::MAX)
            .fold((0.0f64, 0usize), |(s, c), &j| {
                (s + nn_dist[j as usize] as f64, c + 1)
            });
        if cnt > 0 {
            sum / cnt as f64
        } else {
            0.0
        }
    };
    let make = |frame: &Frame, h: f64, radius: f64, fit: &PolyFit, color: [u8; 3]| -> Splat {
        let mut c = [0.0f32; MAX_COEFFS];
        for (d, s) in c.iter_mut().zip(fit.coeffs.iter()) {
            *d = *s as f32;
        }
        Splat {
            origin: frame.origin.as_vec3(),
            normal: frame.n.as_vec3(),
            u: frame.u.as_vec3(),
            radius: radius as f32,
            h: h as f32,
            coeffs: c,
            color,
        }
    };
    times.fit = t1.elapsed().as_secs_f64();

    // 3. selection (and the polynomials of the chosen points)
    let t2 = Instant::now();
    let lowered;
    let mut lop_iterations = None;
    let mut lop_points = None;
    let mut lop_seconds = None;
    let splats: Vec<Splat> = match cfg.selection {
        Selection::HoleFree { quality } => {
            progress.start("select", 0);
            let hf = HoleFreeConfig {
                quality,
                seed: cfg.seed,
            };
            let (mut nb, mut buf) = (Vec::new(), Vec::new());
            let mut colors = Vec::new();
            let chosen = select_hole_free(pos, &frames.normals, &index, &hf, |i| {
                let (f, h, fit, c) = splat_of(i, &mut nb, &mut buf)?;
                colors.push(c);
                Some((f, h, fit))
            });
            lowered = chosen.iter().filter(|s| s.poly.degree < cfg.degree).count();
            chosen
                .iter()
                .zip(colors)
                .map(|(s, c)| make(&s.frame, s.h, s.radius + local_spacing(s.index), &s.poly, c))
                .collect()
        }
        Selection::All => {
            progress.start("fit", n as u64);
            let out: Vec<Option<(Splat, bool)>> = (0..n)
                .into_par_iter()
                .map_init(
                    || (Vec::new(), Vec::new()),
                    |(nb, buf), i| {
                        let (f, h, fit, c) = splat_of(i, nb, buf)?;
                        progress.inc(1);
                        Some((
                            make(&f, h, h + local_spacing(i), &fit, c),
                            fit.degree < cfg.degree,
                        ))
                    },
                )
                .collect();
            lowered = out.iter().flatten().filter(|s| s.1).count();
            // back in input order
            let mut orig: Vec<Option<Splat>> = vec![None; n];
            for (s, o) in out.into_iter().zip(&perm) {
                orig[*o as usize] = s.map(|s| s.0);
            }
            orig.into_iter().flatten().collect()
        }
        Selection::Count(m) => {
            if m == 0 {
                return Err(CoreError::InvalidParameter("count 0".into()));
            }
            progress.start("lop", 0);
            let lcfg = LopConfig {
                seed: cfg.seed,
                ..cfg.lop
            };
            let tl = Instant::now();
            let res = lop_project(pos, &index, m, spacing, &lcfg);
            lop_seconds = Some(tl.elapsed().as_secs_f64());
            lop_iterations = Some(res.iterations);
            lop_points = Some(res.points.iter().map(|p| p.as_vec3()).collect());
            let (s, low) = fit_lop_splats(cloud, &frames, &index, &res.points, cfg);
            lowered = low;
            s
        }
    };
    times.select = t2.elapsed().as_secs_f64();
    if splats.is_empty() {
        return Err(CoreError::Collinear(n));
    }
    Ok(FitOutput {
        splats: SplatSet {
            degree: cfg.degree,
            splats,
            has_color: cloud.colors.is_some(),
        },
        times,
        spacing,
        degenerate,
        lowered_degree: lowered,
        lop_iterations,
        lop_points,
        lop_seconds,
    })
}

/// A copy of `cloud` (without faces) in Morton order of a 2¹⁰ grid over its
/// bounding box, and for each sorted point its index in `cloud`.
fn spatial_sort(cloud: &PointCloud) -> (PointCloud, Vec<u32>) {
    let (lo, hi) = cloud.bbox();
    let scale = 1023.0 / (hi - lo).max_element().max(f32::MIN_POSITIVE);
    let spread = |v: u32| -> u64 {
        let mut x = v as u64 & 0x3ff;
        x = (x | (x << 16)) & 0x0300_00ff;
        x = (x | (x << 8)) & 0x0300_f00f;
        x = (x | (x << 4)) & 0x030c_30c3;
        (x | (x << 2)) & 0x0924_9249
    };
    let mut keyed: Vec<(u64, u32)> = cloud
        .positions
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let q = ((*p - lo) * scale).as_uvec3();
            (spread(q.x) | spread(q.y) << 1 | spread(q.z) << 2, i as u32)
        })
        .collect();
    keyed.par_sort_unstable();
    let perm: Vec<u32> = keyed.into_iter().map(|k| k.1).collect();
    let pick = |i: &u32| *i as usize;
    let sorted = PointCloud {
        positions: perm.iter().map(|i| cloud.positions[pick(i)]).collect(),
        normals: cloud
            .normals
            .as_ref()
            .map(|v| perm.iter().map(|i| v[pick(i)]).collect()),
        colors: cloud
            .colors
            .as_ref()
            .map(|v| perm.iter().map(|i| v[pick(i)]).collect()),
        faces: Vec::new(),
    };
    (sorted, perm)
}

/// Fits a splat at every LOP point d ∈ D against P ∪ D, with h from D
/// (paper §2.3.3 steps 3–4): h_d is the mean projected distance of d's six
/// nearest neighbours in D; the plane and polynomial use the points of P ∪ D
/// within 1.5 h_d; R = h_d; the normal is oriented like that of the nearest
/// point of P.
fn fit_lop_splats(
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
                let mut cs = [0.0f32; MAX_COEFFS];
                for (a, b) in cs.iter_mut().zip(fit.coeffs) {
                    *a = b as f32;
                }
                Some((
                    Splat {
                        origin: frame.origin.as_vec3(),
                        normal: frame.n.as_vec3(),
                        u: frame.u.as_vec3(),
                        radius: h as f32,
                        h: h as f32,
                        coeffs: cs,
                        color,
                    },
                    fit.degree < cfg.degree,
                ))
            },
        )
        .collect();
    let lowered = out.iter().flatten().filter(|s| s.1).count();
    (out.into_iter().flatten().map(|s| s.0).collect(), lowered)
}
