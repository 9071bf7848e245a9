//! The fit's state, built stage by stage (paper §2.3): each stage is one
//! method, timed into [`StageTimes`], so each can be measured and replaced
//! on its own.
use super::order::spatial_sort;
use super::{
    FitConfig, FitOutput, PointFrames, Progress, Selection, StageTimes, ADAPT_RESIDUAL,
    HALVING_GAIN, INTERIOR_CENTROID, NOISE_RESIDUAL,
};
use crate::cloud::PointCloud;
use crate::error::CoreError;
use crate::frame::Frame;
use crate::mesh_distance::MeshDistance;
use crate::mls::{self, PolyFit};
use crate::neighbors::{Neighbor, NeighborIndex};
use crate::orient::orient_normals_with;
use crate::poly::{self, MAX_COEFFS};
use crate::select::{lop_project, select_grown_batched, LopConfig};
use crate::splat::{Splat, SplatSet};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Mutex;
use std::time::Instant;

mod budget;
mod error_bound;

use budget::Picked;
pub use error_bound::LADDER;

/// One fit in progress.
pub struct Fit<'a> {
    cfg: &'a FitConfig,
    /// the input in Morton order, and each sorted point's input index
    cloud: PointCloud,
    perm: Vec<u32>,
    index: NeighborIndex,
    /// the `stride − 1` nearest neighbours of every point, row by row
    /// (each row starts with the point itself; `u32::MAX` pads); emptied
    /// when the selection starts ([`Fit::drop_neighbor_table`])
    knn: Vec<u32>,
    stride: usize,
    /// neighbourhood size of a splat's fit, at most n − 1
    k_fit: usize,
    frames: PointFrames,
    /// each point's local spacing ([`Fit::local_spacing`]), computed once
    spacing_at: Vec<f64>,
    spacing: f64,
    /// the noise level σ: the median weighted RMS residual of a quadric
    /// fitted to each point's k_normal neighbours (curvature is fitted
    /// away; what is left is noise, and detail finer than the spacing)
    noise: f64,
    /// the same residual about each point: the median over its neighbour
    /// row (a scan's noise varies over it: foliage, water, a sensor's far
    /// range)
    local_noise: Vec<f32>,
    /// each point's median neighbour h, for the radius guard, taken from
    /// the neighbour table before it goes (empty until then, and without
    /// the guard)
    neighbor_h: Vec<f32>,
    degenerate: usize,
    times: StageTimes,
    /// the splats fitted so far, by point, while a budget search runs
    /// several selections over the same points (none otherwise)
    memo: Option<Mutex<Memo>>,
    /// the same for the error-bound selection's ladder steps
    step_memo: Option<Mutex<error_bound::StepMemo>>,
    /// whether the error-bound selection's support floor applies (not in
    /// the search over s it falls back to)
    error_floor: bool,
    /// the input is a mesh's vertices (its faces are not kept here)
    meshed: bool,
    /// the input mesh itself (its vertices and faces as given, before the
    /// densification and the Morton order), for the overhang trim's exact
    /// distance to the surface ([`Fit::with_surface`]): the fit's own, or
    /// the caller's over the same slices
    surface: Option<Surface<'a>>,
    /// the normals the hole-free discard test reads: zero at scatter
    /// ([`super::SCATTER_NOISE`]), taken once at the first selection
    discard_normals: std::sync::OnceLock<Vec<Vec3>>,
    /// the discs whose every ring-trim sample the trim found on the data
    /// ([`Fit::trimmed_radius`]): the clip line's samples of such a disc,
    /// the same points under the same test, stand off nowhere either, so
    /// [`Fit::clip_line`] passes it over (the clip lines took 30 ms of the
    /// bunny's `--error 0.002`, sampling again the discs the trim had left
    /// whole)
    whole: Mutex<std::collections::HashSet<WholeDisc>>,
    /// the selections a budget search has run
    trials: std::sync::atomic::AtomicUsize,
}

/// A disc exactly (every field's bits but the colour and the clip line,
/// which the overhang tests do not read) and whether its test measured to
/// the mesh: a key of [`Fit`]'s `whole`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct WholeDisc([u32; 26], bool);

impl WholeDisc {
    fn of(s: &Splat, exact: bool) -> Self {
        let mut k = [0u32; 26];
        let fields = s
            .origin
            .to_array()
            .into_iter()
            .chain(s.normal.to_array())
            .chain(s.u.to_array());
        for (slot, x) in k
            .iter_mut()
            .zip(fields.chain([s.radius, s.h]).chain(s.coeffs))
        {
            *slot = x.to_bits();
        }
        Self(k, exact)
    }
}

/// The input mesh a fit measures its overhang against.
enum Surface<'a> {
    Own(MeshDistance<'a>),
    Lent(&'a MeshDistance<'a>),
}

impl<'a> std::ops::Deref for Surface<'a> {
    type Target = MeshDistance<'a>;
    fn deref(&self) -> &Self::Target {
        match self {
            Surface::Own(m) => m,
            Surface::Lent(m) => m,
        }
    }
}

/// The splats fitted at (point, support) during a budget search.
type Memo = HashMap<(usize, usize), Option<SplatFit>>;

/// [`Fit::inset`]'s buffers: the neighbours of a disc, and the (u, v) and
/// index of those on its patch.
type InsetScratch = (Vec<Neighbor>, Vec<(f64, f64, usize)>);

/// The gap between sample rows across direction (wu, wv) in a disc's data
/// ((u, v, index) in its frame): the largest step between consecutive
/// projections onto the direction. Isotropic samples project densely
/// (steps well under a spacing); the scan lines of an aerial or
/// terrestrial scan running across the direction project in clusters a
/// line spacing apart, which the nearest-neighbour spacing (along the
/// line) does not see. Sorts `data`.
fn row_gap(data: &mut [(f64, f64, usize)], wu: f64, wv: f64) -> f64 {
    let along = |&(u, v, _): &(f64, f64, usize)| u * wu + v * wv;
    data.sort_unstable_by(|a, b| along(a).total_cmp(&along(b)));
    data.windows(2)
        .map(|w| along(&w[1]) - along(&w[0]))
        .fold(0.0, f64::max)
}

/// What [`Fit::clamp_and_repair`] did: discs clamped, trimmed (or inset)
/// and removed as redundant.
type Cleanup = (usize, usize, usize);

/// What [`Fit::clamp_and_repair`] does about overhang.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Trim {
    /// The ring trim only (the error-bound selection, LOP, and the
    /// hole-free selection below [`super::OVERHANG_MIN_QUALITY`]).
    Ring,
    /// The ring trim and the inset at open boundaries, then the global
    /// pass over the discs they touched (the hole-free selection).
    RingAndInset,
}

impl Trim {
    fn hole_free(quality: f64) -> Self {
        if quality >= super::OVERHANG_MIN_QUALITY {
            Trim::RingAndInset
        } else {
            Trim::Ring
        }
    }
}

/// What the splat at one point is made of before it is stored.
#[derive(Clone, Copy)]
struct SplatFit {
    frame: Frame,
    h: f64,
    poly: PolyFit,
    color: [u8; 3],
    /// the radius guard reduced h
    guarded: bool,
    /// detail halved the support (below the one asked)
    halved: bool,
}

/// The scratch of [`Fit::splat_at`], one per thread: the neighbours of
/// a support, their positions, and the first (largest) query of a
/// support halving, which the smaller levels take theirs from.
#[derive(Default)]
pub(super) struct FitScratch {
    nb: Vec<Neighbor>,
    buf: Vec<DVec3>,
    first: Vec<Neighbor>,
}

/// The offset `d` of a point from a data point of normal `n`, split into
/// its parts across the surface (along n) and along the tangent plane; all
/// across where the normal is unknown (zero).
pub(super) fn split_offset(d: DVec3, n: DVec3) -> (f64, f64) {
    let across = if n.length_squared() > 0.0 {
        d.dot(n).abs()
    } else {
        d.length()
    };
    (
        across,
        (d.length_squared() - across * across).max(0.0).sqrt(),
    )
}

/// A hole-free selection's discs, and what it took.
struct HoleFreeSet {
    splats: Vec<Splat>,
    /// fitted at a lower degree than asked
    lowered: usize,
    /// reduced by the radius guard
    guarded: usize,
    /// fitted over a support that detail halved
    halved: usize,
}

/// A splat of frame, h, radius, polynomial and colour, in f32.
pub(super) fn make_splat(
    frame: &Frame,
    h: f64,
    radius: f64,
    fit: &PolyFit,
    color: [u8; 3],
) -> Splat {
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
        clip: crate::Clip::NONE,
    }
}

impl<'a> Fit<'a> {
    /// Stage 1: the cloud in Morton order and every point's neighbours. A
    /// cloud handed over (a mesh's densified points, a filtered scan) goes
    /// once it is sorted: only the fit's copy stays. `meshed`: the points
    /// are a mesh's.
    pub fn neighbors(
        cloud: std::borrow::Cow<'_, PointCloud>,
        meshed: bool,
        cfg: &'a FitConfig,
        progress: &dyn Progress,
    ) -> Self {
        let t0 = Instant::now();
        let (sorted, perm) = spatial_sort(&cloud);
        drop(cloud);
        let cloud = sorted;
        let n = cloud.len();
        let stride = cfg.k_normal.min(n - 1) + 1;
        progress.start("neighbors", n as u64);
        let index = NeighborIndex::new(&cloud.positions);
        let knn = crate::neighbors::all_knn(&cloud.positions, &index, stride);
        progress.inc(n as u64);
        let times = StageTimes {
            neighbors: t0.elapsed().as_secs_f64(),
            ..StageTimes::default()
        };
        Self {
            cfg,
            perm,
            index,
            knn,
            stride,
            k_fit: cfg.k.min(n - 1),
            frames: PointFrames {
                normals: Vec::new(),
                offsets: Vec::new(),
                h: Vec::new(),
            },
            spacing_at: Vec::new(),
            spacing: 0.0,
            noise: 0.0,
            local_noise: Vec::new(),
            neighbor_h: Vec::new(),
            degenerate: 0,
            times,
            cloud,
            memo: None,
            step_memo: None,
            error_floor: matches!(
                cfg.selection,
                Selection::ErrorBound { .. } | Selection::ErrorBoundAtMost(_)
            ),
            meshed,
            surface: None,
            discard_normals: std::sync::OnceLock::new(),
            whole: Mutex::default(),
            trials: Default::default(),
        }
    }

    /// The input's mesh, for the overhang trim: a patch point's distance to
    /// the surface, not to the nearest vertex (a coarse mesh's vertices lie
    /// a spacing or more apart, so a point half a spacing past an open
    /// edge stood within the vertex test's 1.5 spacings).
    /// `lent`, where it indexes these very slices, is used in place of a
    /// mesh of the fit's own (the caller measures the error with it after:
    /// one index built, not two; 16 ms of the bunny's whole process).
    pub fn with_surface(
        mut self,
        points: &'a [Vec3],
        faces: &'a [[u32; 3]],
        lent: Option<&'a MeshDistance<'a>>,
    ) -> Self {
        if !faces.is_empty() {
            self.surface = Some(match lent.filter(|m| m.is_over(points, faces)) {
                Some(m) => Surface::Lent(m),
                None => Surface::Own(MeshDistance::new(points, faces)),
            });
        }
        self
    }

    /// The points the outlier filter finds strays (indices into this fit's
    /// Morton-ordered cloud), from the neighbour table already made.
    pub fn strays(&self, f: &super::OutlierFilter) -> Vec<bool> {
        super::outliers::strays_in(&self.cloud.positions, &self.knn, self.stride, f)
    }

    /// The fit's cloud without the points `drop` marks, and for each kept
    /// point its index in the input cloud.
    pub fn without(&self, drop: &[bool]) -> (PointCloud, Vec<u32>) {
        let keep: Vec<u32> = (0..self.cloud.len() as u32)
            .filter(|&i| !drop[i as usize])
            .collect();
        let input = keep.iter().map(|&i| self.perm[i as usize]).collect();
        (self.cloud.subset(&keep), input)
    }

    /// The neighbour row of point i (itself first).
    fn row(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        self.knn[i * self.stride..(i + 1) * self.stride]
            .iter()
            .filter(|&&j| j != u32::MAX)
            .map(|&j| j as usize)
    }

    /// Stage 2: the MLS plane and h at every point, their consistent
    /// orientation, and the spacing.
    pub fn planes(&mut self, progress: &dyn Progress) -> Result<(), CoreError> {
        let t1 = Instant::now();
        let n = self.cloud.len();
        progress.start("planes", n as u64);
        let pos = &self.cloud.positions;
        // kept in f32 as the frames are (half the transient memory)
        let planes: Vec<(Vec3, f32, f32, f32)> = (0..n)
            .into_par_iter()
            .map_init(Vec::new, |buf: &mut Vec<DVec3>, i| {
                buf.clear();
                buf.extend(self.row(i).map(|j| pos[j].as_dvec3()));
                let p = pos[i].as_dvec3();
                match mls::fit_plane(p, buf) {
                    Some(pl) => {
                        let (n, o) = (pl.frame.n, pl.frame.origin);
                        // the noise: what a quadric over the neighbourhood
                        // leaves (a plane's residual would count curvature)
                        let rms = mls::fit_poly_with(&pl.frame, pl.h, p, buf, 2, true).rms as f32;
                        (n.as_vec3(), n.dot(p - o) as f32, pl.h as f32, rms)
                    }
                    None => (Vec3::ZERO, 0.0, 0.0, f32::NAN),
                }
            })
            .collect();
        self.local_noise = (0..n)
            .into_par_iter()
            .map_init(Vec::new, |row: &mut Vec<f32>, i| {
                row.clear();
                row.extend(self.row(i).map(|j| planes[j].3).filter(|r| r.is_finite()));
                if row.is_empty() {
                    return 0.0;
                }
                let mid = row.len() / 2;
                *row.select_nth_unstable_by(mid, f32::total_cmp).1
            })
            .collect();
        let mut rms: Vec<f32> = planes
            .iter()
            .map(|p| p.3)
            .filter(|r| r.is_finite())
            .collect();
        if !rms.is_empty() {
            let mid = rms.len() / 2;
            self.noise = *rms.select_nth_unstable_by(mid, f32::total_cmp).1 as f64;
        }
        let mut normals: Vec<_> = planes.iter().map(|p| p.0).collect();
        let mut offsets: Vec<f32> = planes.iter().map(|p| p.1).collect();
        let h: Vec<f32> = planes.iter().map(|p| p.2).collect();
        drop(planes);
        self.degenerate = h.iter().filter(|h| **h <= 0.0).count();
        if self.degenerate == n {
            return Err(CoreError::Collinear(n));
        }
        // the hints borrow the cloud: scoped, so that `self` is free after
        let flipped = {
            let hint = super::orient_hint::hints(&self.cloud, self.cfg.orientation);
            orient_normals_with(
                pos,
                &mut normals,
                &self.knn,
                self.stride,
                hint.as_ref().map(|h| &*h.0),
                hint.as_ref().is_some_and(|h| h.1),
            )
        };
        for (o, f) in offsets.iter_mut().zip(flipped) {
            if f {
                *o = -*o;
            }
        }
        self.frames = PointFrames {
            normals,
            offsets,
            h,
        };
        self.measure_spacing();
        self.times.fit = t1.elapsed().as_secs_f64();
        Ok(())
    }

    /// Each point's nearest-neighbour distance (0 where all its neighbours
    /// coincide with it), their mean d_P, and each point's local spacing.
    fn measure_spacing(&mut self) {
        let pos = &self.cloud.positions;
        let nn_dist: Vec<f32> = (0..pos.len())
            .into_par_iter()
            .map(|i| {
                self.row(i)
                    .map(|j| (pos[j] - pos[i]).length())
                    .find(|d| *d > 0.0)
                    .unwrap_or(0.0)
            })
            .collect();
        let (s, c) = nn_dist
            .iter()
            .filter(|d| **d > 0.0)
            .fold((0.0f64, 0usize), |(s, c), d| (s + *d as f64, c + 1));
        self.spacing = if c > 0 { s / c as f64 } else { 0.0 };
        self.spacing_at = (0..pos.len())
            .into_par_iter()
            .map(|i| {
                let (sum, cnt) = self
                    .row(i)
                    .fold((0.0f64, 0usize), |(s, c), j| (s + nn_dist[j] as f64, c + 1));
                if cnt > 0 {
                    sum / cnt as f64
                } else {
                    0.0
                }
            })
            .collect();
    }

    /// The local sample spacing at point i: the mean nearest-neighbour
    /// distance over its normal neighbourhood. The stored splat radius is
    /// the discard radius s·h plus this: the discard rule puts every
    /// *input point* in a disc, and every surface point lies within about
    /// one spacing of an input point, so the discs then cover the surface
    /// between the samples too (no pinholes in the rendering).
    fn local_spacing(&self, i: usize) -> f64 {
        self.spacing_at[i]
    }

    /// The neighbours of the splat at i with support `k_fit`, into `nb`
    /// and their positions into `buf`. Neighbours whose oriented normal
    /// faces away from point i's are left out: on a sheet thinner than the
    /// neighbourhood (an ear, a plate) they belong to the other side.
    ///
    /// The levels of one point's support halving ([`Fit::splat_at`]) come
    /// largest first: the first query's neighbours are kept in `wide`
    /// (unfiltered; empty before it), and a later level takes the first
    /// `k_fit + 1` of them. Above [`crate::neighbors::BALL_FROM`],
    /// [`NeighborIndex::knn_into`] orders its neighbours totally (by
    /// distance, ties by index), so those are the ones a query of their own
    /// gives; each point is queried once.
    fn splat_neighbors(
        &self,
        i: usize,
        k_fit: usize,
        wide: &mut Vec<Neighbor>,
        nb: &mut Vec<Neighbor>,
        buf: &mut Vec<DVec3>,
    ) {
        let pos = &self.cloud.positions;
        let by_ball = k_fit >= self.stride && k_fit + 1 > crate::neighbors::BALL_FROM;
        if by_ball && wide.len() > k_fit {
            nb.clear();
            nb.extend_from_slice(&wide[..k_fit + 1]);
        } else if k_fit < self.stride && !self.knn.is_empty() {
            nb.clear();
            nb.extend(
                self.knn[i * self.stride..i * self.stride + k_fit + 1]
                    .iter()
                    .filter(|&&j| j != u32::MAX)
                    .map(|&j| Neighbor {
                        index: j,
                        dist2: 0.0,
                    }),
            );
        } else {
            self.index.knn_into(pos[i], k_fit + 1, nb);
            if by_ball && wide.is_empty() {
                wide.extend_from_slice(nb);
            }
        }
        let ni = self.frames.normals[i];
        nb.retain(|x| self.frames.normals[x.index as usize].dot(ni) >= 0.0);
        buf.clear();
        buf.extend(nb.iter().map(|x| pos[x.index as usize].as_dvec3()));
    }

    /// The splat at point i (paper §2.3.1): its own k-neighbourhood gives
    /// the plane, h and the polynomial; the frame is turned to agree with
    /// the oriented per-point normal.
    ///
    /// Adaptive support (degrees 2–4): the patch must represent its
    /// neighbourhood to within 5 % of h (weighted RMS residual); where it
    /// cannot (detail finer than the neighbourhood, a fold, a thin part),
    /// the neighbourhood is halved, down to k_normal. This is the local
    /// feature size adapting to the data, so a coarse scan of a detailed
    /// model gets smaller splats where it needs them.
    ///
    /// Wide discs: a disc of radius s·h over a patch fitted with weights of
    /// scale h would extrapolate the polynomial past its support, and a
    /// quartic there leaves the surface within a fraction of h (measured:
    /// the bunny at a quarter of the default bytes, s = 3.3, rendered as
    /// spikes at 12 dB). So past s = [`FREE_REACH`] the support grows with
    /// the disc: `k_wide` = k·(s/FREE_REACH)² neighbours, whose h′ is about
    /// s/FREE_REACH times h, and the h reported is h′·FREE_REACH/s; the
    /// disc R = s·h then ends at FREE_REACH·h′ of the final support (also
    /// where detail halved it).
    fn splat_at(&self, i: usize, k_wide: usize, scratch: &mut FitScratch) -> Option<SplatFit> {
        let FitScratch { nb, buf, first } = scratch;
        first.clear();
        let cfg = self.cfg;
        let pos = &self.cloud.positions;
        let p = pos[i].as_dvec3();
        let k_wide = k_wide.clamp(self.min_support().min(self.k_fit), self.cloud.len() - 1);
        let wide = (k_wide as f64 / self.k_fit as f64).sqrt();
        let mut k_try = k_wide;
        // the level above, while halving: its support, frame, h and fit,
        // and whether its neighbourhood is interior
        let mut above: Option<(usize, Frame, f64, PolyFit, bool)> = None;
        let (frame, h, poly) = loop {
            self.splat_neighbors(i, k_try, first, nb, buf);
            let (frame, h) = self.splat_plane(i, k_try, buf)?;
            let smaller = (k_try / 2).max(self.min_support().min(k_wide));
            // the residual decides the support below and the hole-free
            // discard tolerance; --all at the smallest support needs neither
            let need_rms =
                !matches!(cfg.selection, Selection::All) || (cfg.degree >= 2 && smaller < k_try);
            let fit = if cfg.robust {
                mls::fit_poly_robust(&frame, h, p, buf, cfg.degree, self.noise)
            } else {
                mls::fit_poly_with(&frame, h, p, buf, cfg.degree, need_rms)
            };
            if let Some((ka, fa, ha, pa, interior)) = above {
                if interior && self.noise_like(i, pa.rms, fit.rms) {
                    self.splat_neighbors(i, ka, first, nb, buf);
                    k_try = ka;
                    break (fa, ha, self.noise_degree(&fa, ha, p, buf, pa));
                }
            }
            // planes (degree 1) keep the paper's fixed support: a plane's
            // residual over a curved neighbourhood is large by nature, and
            // its splat size is what s is for
            let detail = fit.rms > ADAPT_RESIDUAL * h && fit.rms > NOISE_RESIDUAL * self.noise;
            if cfg.degree < 2 || !detail || smaller >= k_try {
                break (frame, h, self.noise_degree(&frame, h, p, buf, fit));
            }
            above = Some((k_try, frame, h, fit, interior(&frame, p, buf)));
            k_try = smaller;
        };
        let color = self.color_at(p, h, nb, buf);
        let guard = self.radius_guard(i);
        Some(SplatFit {
            frame,
            h: h * guard / wide,
            poly,
            color,
            guarded: guard < 1.0,
            halved: k_try < k_wide,
        })
    }

    /// Whether halving the support at point i took the residual from
    /// `above` only to `halved` the way noise does, not the way detail
    /// does: by less than [`HALVING_GAIN`] of it, from a residual within
    /// [`NOISE_RESIDUAL`] times the noise about the point. A surface's
    /// detail, once the support resolves it, leaves a residual that falls
    /// with h as h² or faster (a halved k takes h down by √2, the residual
    /// by half or more); a scan's scatter (foliage, a stereo camera's
    /// grain) leaves about σ at every support. The spread of that noise
    /// varies over a scan, so it is the local estimate that counts here.
    fn noise_like(&self, i: usize, above: f64, halved: f64) -> bool {
        let sigma = self.noise.max(self.local_noise[i] as f64);
        halved > HALVING_GAIN * above && above <= NOISE_RESIDUAL * sigma
    }

    /// The degree the noise allows (above 2): where a quadric over the same
    /// neighbours leaves no more than [`NOISE_RESIDUAL`] times the cloud's
    /// noise, the higher terms would only follow the noise (a scan's
    /// grain, as bumps between splats), so the quadric is kept, zero-padded
    /// to the file's degree. On clean data the noise estimate is the
    /// residual of 16-neighbour quadrics, far under what a quadric leaves
    /// over a splat's support, and the asked degree stays.
    fn noise_degree(
        &self,
        frame: &Frame,
        h: f64,
        p: DVec3,
        buf: &[DVec3],
        fit: PolyFit,
    ) -> PolyFit {
        if fit.degree <= 2 || self.noise <= 0.0 || !fit.rms.is_finite() {
            return fit;
        }
        // the quadric is the least-squares fit of a subspace under the same
        // weights, so its residual is no smaller than the fit's: a fit over
        // the bound keeps its degree without it (not so for the robust
        // fit's reweighting)
        if !self.cfg.robust && fit.rms > NOISE_RESIDUAL * self.noise {
            return fit;
        }
        let quadric = mls::fit_poly_with(frame, h, p, buf, 2, true);
        if quadric.degree == 2 && quadric.rms <= NOISE_RESIDUAL * self.noise {
            quadric
        } else {
            fit
        }
    }

    /// The smallest support the adaptive halving goes down to: k_normal,
    /// and for the error-bound selection at least
    /// [`super::SUPPORT_PER_COEFF`] neighbours per coefficient.
    fn min_support(&self) -> usize {
        if self.error_floor {
            let c = crate::poly::num_coeffs(self.cfg.degree);
            self.cfg.k_normal.max(super::SUPPORT_PER_COEFF * c)
        } else {
            self.cfg.k_normal
        }
    }

    /// [`Fit::splat_at`], remembered while a budget search runs (the fit
    /// at a point depends on s only through its support `k_wide`, so the
    /// memo is keyed by both).
    fn splat_at_memo(&self, i: usize, k_wide: usize, scratch: &mut FitScratch) -> Option<SplatFit> {
        let Some(memo) = &self.memo else {
            return self.splat_at(i, k_wide, scratch);
        };
        if let Some(f) = memo.lock().expect("no panics while held").get(&(i, k_wide)) {
            return *f;
        }
        let f = self.splat_at(i, k_wide, scratch);
        memo.lock()
            .expect("no panics while held")
            .insert((i, k_wide), f);
        f
    }

    /// The radius guard's factor at point i (1 where it does not act): its
    /// own h over [`super::RADIUS_GUARD`] times the median h of its
    /// neighbours, when that exceeds one.
    fn radius_guard(&self, i: usize) -> f64 {
        let Some(g) = self.cfg.radius_guard else {
            return 1.0;
        };
        let hi = self.frames.h[i] as f64;
        if hi <= 0.0 {
            return 1.0;
        }
        // taken for every point before the selection (`drop_neighbor_table`)
        let med = self.neighbor_h[i];
        if med.is_nan() {
            return 1.0;
        }
        let bound = g * med as f64;
        if hi > bound {
            bound / hi
        } else {
            1.0
        }
    }

    /// The median h of point i's neighbours (itself left out, degenerate
    /// ones too), NaN where there is none.
    fn median_neighbor_h(&self, i: usize) -> f32 {
        // on the stack (a row holds at most k_normal + 1)
        let mut buf = [0.0f32; 64];
        let mut len = 0;
        for j in self.row(i).filter(|&j| j != i) {
            let h = self.frames.h[j];
            if h > 0.0 && len < buf.len() {
                buf[len] = h;
                len += 1;
            }
        }
        if len == 0 {
            return f32::NAN;
        }
        let hs = &mut buf[..len];
        let mid = len / 2;
        *hs.select_nth_unstable_by(mid, f32::total_cmp).1
    }

    /// Frees the neighbour table before the selection, which needs of it
    /// only what is taken here: the radius guard's median neighbour h and
    /// the discard normals; a support of k_normal asks the kd-tree instead
    /// (the same neighbours but at exact distance ties, which it may order
    /// or cut otherwise: the stereo mug's quantised depth kept 11,003
    /// splats, not 11,004).
    /// The table was a quarter of an aerial scan's peak memory, held
    /// through the selection for nothing else.
    fn drop_neighbor_table(&mut self) {
        if self.cfg.radius_guard.is_some() {
            self.neighbor_h = (0..self.cloud.len())
                .into_par_iter()
                .map(|i| self.median_neighbor_h(i))
                .collect();
        }
        self.discard_normals();
        self.knn = Vec::new();
    }

    /// The plane and h of the splat at i over `buf` (support `k_try`): the
    /// per-point plane where the neighbourhood is the same, else a new fit
    /// oriented like the per-point normal.
    fn splat_plane(&self, i: usize, k_try: usize, buf: &[DVec3]) -> Option<(Frame, f64)> {
        let pos = &self.cloud.positions;
        if k_try + 1 == self.stride {
            return self.frames.get(pos, i);
        }
        match mls::fit_plane(pos[i].as_dvec3(), buf) {
            Some(plane) => {
                let mut frame = plane.frame;
                let ni = self.frames.normals[i].as_dvec3();
                if ni.length_squared() > 0.0 && frame.n.dot(ni) < 0.0 {
                    frame = Frame::from_normal(frame.origin, -frame.n);
                }
                Some((frame, plane.h))
            }
            None => self.frames.get(pos, i),
        }
    }

    /// Colour of the splat at p: the Gaussian-weighted mean of its
    /// neighbours' colours (black where the cloud has none).
    fn color_at(&self, p: DVec3, h: f64, nb: &[Neighbor], buf: &[DVec3]) -> [u8; 3] {
        let Some(cols) = self.cloud.colors.as_ref() else {
            return [0; 3];
        };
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

    /// Stage 3: the selection, and the polynomials of the chosen points.
    pub fn select(mut self, progress: &dyn Progress) -> Result<FitOutput, CoreError> {
        let t2 = Instant::now();
        self.drop_neighbor_table();
        let picked = match self.cfg.selection {
            Selection::HoleFree { quality } => {
                let mut set = self.select_hole_free(quality, progress);
                let repair = |cov| self.select_hole_free_over(quality, cov).splats;
                let ct =
                    self.clamp_and_repair(&mut set.splats, Some(&repair), Trim::hole_free(quality));
                Picked::plain(set.splats, set.lowered, set.guarded, None, ct)
            }
            Selection::ErrorBound { tolerance } => {
                progress.start("select", 0);
                let (lo, hi) = self.cloud.bbox();
                let tol = tolerance * (hi - lo).length() as f64;
                let (run, ct) = self.error_bound_repaired(tol);
                Picked {
                    pruned: run.pruned,
                    over: Some(run.over),
                    ..Picked::plain(run.splats, run.lowered, run.guarded, None, ct)
                }
            }
            Selection::HoleFreeAtMost(m) | Selection::ErrorBoundAtMost(m) => self
                .select_at_most(m, None, progress)
                .and_then(|p| self.keep_within(m, p, progress))
                .ok_or(CoreError::NoBudgetSet(m))?,
            Selection::All => {
                let (s, l, g) = self.select_all(progress);
                Picked::plain(s, l, g, None, (0, 0, 0))
            }
            Selection::Count(m) => {
                let (s, l, lop, ct) = self.select_count_clamped(m, progress);
                Picked::plain(s, l, 0, Some(lop), ct)
            }
        };
        // the clip lines change no count: set once on the final discs, not
        // in every trial of a budget search (`--bytes`: 3–8 selections;
        // there `Fit::keep_within` set them, on the sets it counts)
        let mut picked = picked;
        if !matches!(
            self.cfg.selection,
            Selection::All | Selection::HoleFreeAtMost(_) | Selection::ErrorBoundAtMost(_)
        ) {
            self.clip_picked(&mut picked);
        }
        let Picked {
            splats,
            lowered,
            guarded,
            lop,
            cleanup: (clamped, trimmed, cover_pruned),
            chosen: chosen_quality,
            pruned,
            over,
            fell_back,
            spare: _,
            clipped: _,
        } = picked;
        let guarded = guarded + clamped;
        let pruned = pruned + cover_pruned;
        self.times.select = t2.elapsed().as_secs_f64();
        let n = self.cloud.len();
        if splats.is_empty() {
            return Err(CoreError::NoSplats(n));
        }
        let (lop_iterations, lop_points, lop_seconds) = match lop {
            Some(l) => (Some(l.iterations), Some(l.points), Some(l.seconds)),
            None => (None, None, None),
        };
        Ok(FitOutput {
            splats: SplatSet {
                degree: self.cfg.degree,
                splats,
                has_color: self.cloud.colors.is_some(),
                source_bbox: None,
                sensors: Vec::new(),
            },
            times: self.times,
            spacing: self.spacing,
            degenerate: self.degenerate,
            lowered_degree: lowered,
            lop_iterations,
            lop_points,
            lop_seconds,
            outliers: 0,
            stray_vertices: 0,
            kept: None,
            guarded,
            trimmed,
            chosen_quality,
            pruned,
            over_tolerance: over,
            budget_by_quality: fell_back,
            budget_selections: matches!(
                self.cfg.selection,
                Selection::HoleFreeAtMost(_) | Selection::ErrorBoundAtMost(_)
            )
            .then(|| self.trials.load(std::sync::atomic::Ordering::Relaxed)),
        })
    }

    /// The error-bound selection with tolerance `tol` (model units), its
    /// trim, clamp and repair (the repair's splats grown the same way,
    /// their count over the tolerance added to the run's).
    fn error_bound_repaired(&self, tol: f64) -> (error_bound::ErrorBoundRun, Cleanup) {
        let mut run = self.select_error_bound(tol, vec![false; self.cloud.len()]);
        let over = std::cell::Cell::new(0);
        let repair = |cov| {
            let more = self.select_error_bound(tol, cov);
            over.set(over.get() + more.over);
            more.splats
        };
        let ct = self.clamp_and_repair(&mut run.splats, Some(&repair), Trim::Ring);
        run.over += over.get();
        (run, ct)
    }

    /// The overhang trim and the inset at open boundaries, the radius clamp
    /// ([`super::RADIUS_CLAMP`]), then, for the hole-free and error-bound
    /// selections, a repair: the points the shrunk discs no longer cover
    /// are selected again (`repair` runs the selection over the points not
    /// yet covered), up to [`super::REPAIR_ROUNDS`] rounds. Where the inset
    /// runs on a point cloud the trim keeps the coverage ([`Fit::trim_kept`]);
    /// there the repair's discs are shrunk to the points they were added
    /// for ([`Fit::fit_to_claims`]), elsewhere not. They are inset at open
    /// boundaries (in every round but the last) and clamped with the rest.
    /// The coverage is checked only after a step that shrank something
    /// (the selection is hole free by construction otherwise); LOP has no
    /// repair. `--all` (R = h at every point) has no selection to guard.
    /// The inset only for the hole-free selection ([`Trim`]): the
    /// error-bound discs already end where their patch leaves the data (inset, `fit --bytes B --search error` lost 5.9 dB
    /// summed over the six models' three budgets), and LOP has no repair
    /// for what an inset uncovers. Returns the discs clamped and trimmed
    /// (inset included).
    fn clamp_and_repair(
        &self,
        splats: &mut Vec<Splat>,
        repair: Option<&dyn Fn(Vec<bool>) -> Vec<Splat>>,
        trim: Trim,
    ) -> Cleanup {
        // the surface test on a mesh only where the repair fills what it
        // cuts back, and for curved patches ([`Fit::trimmed_radius`])
        let exact = self.exact_surface(repair.is_some());
        let inset = trim == Trim::RingAndInset;
        // the discs as selected: the global pass considers only those the
        // steps below changed or added
        let selected = if inset { splats.clone() } else { Vec::new() };
        // the trim keeps the coverage of a scan where the inset runs (the
        // repair then fills what the inset and the clamp leave); see
        // `Fit::trim_kept` for where it does not
        let keep = inset && !self.meshed;
        let mut trimmed = self.trim_overhang(splats, inset, keep, exact);
        let mut clamped = clamp_to_neighbours(splats, super::RADIUS_CLAMP);
        let (Some(repair), mut last) = (repair, clamped + trimmed) else {
            return (clamped, trimmed, 0);
        };
        // the coverage at the last check, and the discs it was taken on
        let mut checked: Option<(Vec<bool>, Vec<Splat>)> = None;
        for round in 0..super::REPAIR_ROUNDS {
            if last == 0 {
                break;
            }
            let set = self.bare_set(std::mem::take(splats));
            // after the surface trim, a point counts as covered only on a
            // patch ([`super::ON_PATCH_SPACINGS`]): a trimmed thin part's
            // points can stay inside a larger disc's cylinder, its patch far
            // off (the angel: one left 0.094, 3.8 % of the diagonal, from
            // every patch, and the repair added nothing)
            let slack = 3.0 * self.noise;
            let tol = |j: usize| match exact {
                true => super::ON_PATCH_SPACINGS * self.local_spacing(j) + slack,
                false => f64::INFINITY,
            };
            let cov = match checked.take() {
                None => crate::metrics::points_on_patches(&self.cloud.positions, &set, tol),
                Some((cov, before)) => self.coverage_since(cov, &before, &set, tol),
            };
            if cov.iter().all(|c| *c) {
                *splats = set.splats;
                break;
            }
            checked = Some((cov.clone(), set.splats.clone()));
            *splats = set.splats;
            let mut more = repair(cov);
            // the repair's discs are sized to fill the holes: inset at open
            // boundaries (that keeps the data side covered) in every round
            // but the last, then, with `keep`, shrunk to the points they
            // were added for (each kept inside its disc's cylinder: a ring
            // trim alone left a noisy point whose patch passes beside it
            // uncovered, and the rounds did not converge: autzen kept 134
            // points uncovered and the angel lost 3 dB)
            last = 0;
            if exact && round + 1 < super::REPAIR_ROUNDS {
                last = self.trim_repair(splats, &mut more);
                trimmed += last;
            }
            if inset && round + 1 < super::REPAIR_ROUNDS {
                let t = self.inset_all(&mut more);
                last += t;
                trimmed += t;
            }
            let from = splats.len();
            splats.extend(more);
            if keep {
                trimmed += self.fit_to_claims(splats, from);
            }
            let c = clamp_to_neighbours(splats, super::RADIUS_CLAMP);
            clamped += c;
            last += c;
        }
        let pruned = if inset {
            let touched: Vec<bool> = (0..splats.len())
                .map(|i| selected.get(i) != Some(&splats[i]))
                .collect();
            let pruned = self.prune_covered(splats, &touched);
            if pruned > 0 {
                // a disc's neighbours gone, its clamp is taken again
                clamped += clamp_to_neighbours(splats, super::RADIUS_CLAMP);
            }
            pruned
        } else {
            0
        };
        (clamped, trimmed, pruned)
    }

    /// The global pass over the final hole-free discs (Wu & Kobbelt 2004,
    /// §4, as [`crate::select::prune_redundant`] is for the error-bound
    /// selection's): a disc goes when every point on its patch (inside the
    /// disc, within [`super::OVERHANG_SPACINGS`] local spacings plus 3σ of
    /// the patch: a point a giant disc passes far from is not on it; its
    /// normal on the patch normal's side: nor is a thin part's far side) lies on
    /// the patches of [`super::PRUNE_OTHERS`] other discs kept, and every
    /// point in its bounding cylinder in another's, so the set stays hole
    /// free; the discs with the fewest points go first. Only the discs
    /// `touched` (trimmed, inset, clamped or added by the repair) may go:
    /// those steps leave such discs behind (a repair disc over a trimmed
    /// one), while the selection's own overlap is its design (at s < 1 the
    /// radius adds a spacing to the discard radius for the blending; pruned
    /// too, `fit --bytes` at the angel's full-file size fell from 36.2 to
    /// 31.6 dB). Returns how many were removed.
    fn prune_covered(&self, splats: &mut Vec<Splat>, touched: &[bool]) -> usize {
        let m = self.cfg.degree;
        let pos = &self.cloud.positions;
        let n = pos.len() as u32;
        let slack = 3.0 * self.noise;
        let normals = self.discard_normals();
        // per disc, one set over 2n elements: the points on its patch (j),
        // then those in its bounding cylinder (u² + v² ≤ R², |w| ≤ R: what
        // `uncovered_points` counts; n + j), and how many are on it
        let sets: Vec<(Vec<u32>, usize)> = splats
            .par_iter()
            .map_init(Vec::new, |nb: &mut Vec<Neighbor>, s| {
                let r = s.radius as f64;
                let frame = s.frame();
                let c = s.coeffs_f64();
                self.index.within_into(s.origin, (r * 1.5) as f32, nb);
                let mut cyl = Vec::new();
                let mut set: Vec<u32> = Vec::new();
                for q in nb.iter() {
                    let j = q.index as usize;
                    let l = frame.to_local(pos[j].as_dvec3());
                    if !s.keeps(l.x, l.y) {
                        continue;
                    }
                    if l.z.abs() <= r {
                        cyl.push(n + q.index);
                    }
                    let tol = super::OVERHANG_SPACINGS * self.local_spacing(j) + slack;
                    let (g, gu, gv) = poly::eval_grad(m, &c, l.x, l.y);
                    // facing the same way: a thin part's other side is not
                    // on it (scatter, with no normal, faces every way)
                    let np = frame.n - frame.u * gu - frame.v * gv;
                    let nj = normals[j].as_dvec3();
                    let facing = nj == DVec3::ZERO || np.dot(nj) > 0.0;
                    if (l.z - g).abs() <= tol && facing {
                        set.push(q.index);
                    }
                }
                let on = set.len();
                set.extend(cyl);
                (set, on)
            })
            .collect();
        let mut order: Vec<usize> = (0..splats.len()).filter(|&a| touched[a]).collect();
        order.sort_by_key(|&a| (sets[a].1, a));
        let sets: Vec<Vec<u32>> = sets.into_iter().map(|(s, _)| s).collect();
        let on_need = 1 + super::PRUNE_OTHERS;
        let keep = crate::select::drop_redundant(2 * pos.len(), &sets, order, |e| {
            if e < n {
                on_need
            } else {
                2
            }
        });
        let mut k = keep.iter();
        splats.retain(|_| *k.next().unwrap_or(&true));
        keep.iter().filter(|k| !**k).count()
    }

    /// No overhang (issue 11): the discs whose patch reaches farther than
    /// [`super::OVERHANG_SPACINGS`] local spacings, or a quarter of their
    /// radius if more (plus 3σ), from every input point are shrunk to the last ring of
    /// samples (R·k/6, 16 spokes) that stays within it, but never below one
    /// spacing (with `keep`, grown back where that uncovers a point:
    /// [`Fit::trim_kept`]); then, with `inset`, every disc is inset at an
    /// open boundary ([`Fit::inset`]). Returns how many were shrunk or inset.
    fn trim_overhang(&self, splats: &mut [Splat], inset: bool, keep: bool, exact: bool) -> usize {
        if self.cfg.overhang.is_none() {
            return 0;
        }
        let mut moved = self.trim_kept(splats, keep, exact);
        if inset {
            splats.par_iter_mut().zip(&mut moved).for_each_init(
                InsetScratch::default,
                |scratch, (s, m)| {
                    *m |= self.inset(s, scratch);
                },
            );
        }
        moved.iter().filter(|m| **m).count()
    }

    /// The ring trim ([`Fit::trimmed_radius`]) of every disc;
    /// with `keep`, one that keeps the coverage: a point that only a trimmed
    /// part held grows its disc back to reach it and [`super::KEEP_MARGIN`]
    /// spacings more ([`crate::metrics::keep_coverage`]; the repair would
    /// otherwise add a disc for every few such points at a scan's rim).
    /// `keep` holds for the hole-free selection at s ≥ 1 on a point cloud
    /// (the inset's cases; the repair's discs are then sized to their
    /// points, [`Fit::fit_to_claims`]).
    /// Not on a mesh's vertices: there a point the trim uncovers is surface
    /// the trimmed disc missed, not scatter, and the repair's fresh disc
    /// there carries it (kept, `asplat eval` lost up to 1.7 dB at s = 1.5–2
    /// with 2–5 % fewer splats). Not below s = 1 (there the small discs
    /// grown back left holes between the points: the angel's s = 0.5 cells
    /// 0.9 dB down), nor for the error-bound discs or LOP (LOP gained 2 dB
    /// on the bunny and lost 2.5 on the dragon).
    /// Per disc, whether it ended smaller.
    fn trim_kept(&self, splats: &mut [Splat], keep: bool, exact: bool) -> Vec<bool> {
        let before: Vec<f32> = splats.iter().map(|s| s.radius).collect();
        let trimmed: Vec<f32> = splats
            .par_iter()
            .map_init(Vec::new, |buf, s| self.trimmed_radius(s, exact, buf) as f32)
            .collect();
        if trimmed.iter().zip(&before).all(|(t, r)| t >= r) {
            return vec![false; before.len()];
        }
        // the discs as they were, for the regrowth
        let whole = keep.then(|| self.bare_set(splats.to_vec()));
        for (s, &t) in splats.iter_mut().zip(&trimmed) {
            s.radius = t;
        }
        if let Some(whole) = whole {
            let radii =
                crate::metrics::keep_coverage(&self.cloud.positions, &whole, &trimmed, |i| {
                    (super::KEEP_MARGIN * self.local_spacing(i)) as f32
                });
            for (s, r) in splats.iter_mut().zip(radii) {
                s.radius = r;
            }
        }
        splats
            .iter()
            .zip(&before)
            .map(|(s, &b)| s.radius < b)
            .collect()
    }

    /// The coverage of [`Fit::clamp_and_repair`]'s check (on patches,
    /// within `tol`) on `set`, from `cov`, the check's on `before` (the
    /// same discs first, the repair's after): only the points `cov` left
    /// uncovered and those in the cylinder of a disc of `before` that has
    /// changed since are measured again. Between checks the repair only
    /// adds discs and shrinks old ones (the clamp), so a point that an
    /// unchanged disc held is still held, and one a shrunk disc held lies
    /// in its former cylinder, within R·√2 of its centre. The same answer
    /// as measuring every point (a round of the bunny's repair measured
    /// its 106 k samples again for the few hundred that could change).
    fn coverage_since(
        &self,
        mut cov: Vec<bool>,
        before: &[Splat],
        set: &SplatSet,
        tol: impl Fn(usize) -> f64 + Sync,
    ) -> Vec<bool> {
        let uncovered = (0..cov.len() as u32).filter(|&i| !cov[i as usize]);
        let changed = before.iter().zip(&set.splats).filter(|(b, s)| b != s);
        let (again, points) = self.points_in_cylinders(uncovered, changed.map(|(b, _)| b));
        let now = crate::metrics::points_on_patches(&points, set, |k| tol(again[k] as usize));
        for (&i, c) in again.iter().zip(now) {
            cov[i as usize] = c;
        }
        cov
    }

    /// The points `also` and those in the bounding cylinder of one of
    /// `discs` (a superset: within R·√2 of its centre), as sorted indices
    /// without repeats and their positions.
    fn points_in_cylinders<'s>(
        &self,
        also: impl Iterator<Item = u32>,
        discs: impl Iterator<Item = &'s Splat>,
    ) -> (Vec<u32>, Vec<Vec3>) {
        let mut ids: Vec<u32> = also.collect();
        let mut buf = Vec::new();
        for s in discs {
            let reach = s.radius * std::f32::consts::SQRT_2 * (1.0 + 1e-5);
            self.index.within_into(s.origin, reach, &mut buf);
            ids.extend(buf.iter().map(|n| n.index));
        }
        ids.sort_unstable();
        ids.dedup();
        let points = ids
            .iter()
            .map(|&i| self.cloud.positions[i as usize])
            .collect();
        (ids, points)
    }

    /// The ring trim of the repair's new discs `more` on a mesh (the
    /// surface test), in every round but the last: a disc the repair adds
    /// at a rim or over one of the mesh's holes stood past the surface, and
    /// held the two-sided maximum (the bunny's base, 0.83 % of the
    /// diagonal). Each trimmed disc then grows back only for a point that
    /// its trimmed part alone held, no disc of `kept` nor any other new one
    /// holding it, to reach it and [`super::REPAIR_MARGIN`] local spacings
    /// more ([`crate::metrics::keep_coverage`]); without that the trimmed
    /// discs covered few of the points they were added for, the last
    /// round's whole discs were clamped by their small neighbours, and 7–9
    /// of the bunny's points stayed uncovered. Returns how many the trim
    /// shrank.
    fn trim_repair(&self, kept: &[Splat], more: &mut [Splat]) -> usize {
        // only a point in a new disc's cylinder (within R·√2 of its centre)
        // can claim: a point in a kept disc's is covered already (the kept
        // discs keep their radii), so the regrowth asks only those
        let (near, points) = self.points_in_cylinders(std::iter::empty(), more.iter());
        let whole: Vec<Splat> = kept.iter().chain(more.iter()).cloned().collect();
        let shrunk = self.trim_kept(more, false, true);
        let floor: Vec<f32> = kept.iter().chain(more.iter()).map(|s| s.radius).collect();
        let radii = crate::metrics::keep_coverage(&points, &self.bare_set(whole), &floor, |k| {
            (super::REPAIR_MARGIN * self.local_spacing(near[k] as usize)) as f32
        });
        for (s, r) in more.iter_mut().zip(&radii[kept.len()..]) {
            s.radius = *r;
        }
        shrunk.iter().filter(|m| **m).count()
    }

    /// `splats` as a set of the fit's degree (no colours, source box or
    /// sensors: for the coverage tests of the cleanup).
    fn bare_set(&self, splats: Vec<Splat>) -> SplatSet {
        SplatSet {
            degree: self.cfg.degree,
            splats,
            has_color: false,
            source_bbox: None,
            sensors: Vec::new(),
        }
    }

    /// The repair's discs `splats[from..]` on a scan, each shrunk to reach
    /// the points that no other disc covers and it holds, plus
    /// [`super::REPAIR_MARGIN`] local spacings, and no narrower than that
    /// ([`crate::metrics::keep_coverage`] from that floor; the other discs
    /// keep their radii). Returns how many shrank.
    fn fit_to_claims(&self, splats: &mut [Splat], from: usize) -> usize {
        let margin = |i: usize| (super::REPAIR_MARGIN * self.local_spacing(i)) as f32;
        // the others keep their radii: only the new discs ask the tree
        let mut floor: Vec<f32> = splats.iter().map(|s| s.radius).collect();
        for (f, s) in floor[from..].iter_mut().zip(&splats[from..]) {
            if let Some(q) = self.index.nearest(s.origin) {
                *f = margin(q.index as usize).min(s.radius);
            }
        }
        let whole = self.bare_set(splats.to_vec());
        let radii = crate::metrics::keep_coverage(&self.cloud.positions, &whole, &floor, margin);
        let mut shrunk = 0;
        for (s, r) in splats.iter_mut().zip(radii).skip(from) {
            shrunk += (r < s.radius) as usize;
            s.radius = r;
        }
        shrunk
    }

    /// The radius of [`Fit::trim_overhang`]'s ring trim: the last ring of
    /// samples whose every sample stays within the overhang tolerance of
    /// the data, never below one spacing (the radius itself when the trim
    /// is off or nothing stands past the data). On a point cloud a sample's
    /// distance is to the nearest point, within the overhang multiple of
    /// the local spacing or a quarter of the radius; on a mesh, with
    /// `exact`, it is to the surface, within [`super::MESH_OVERHANG_SPACINGS`]:
    /// for curved patches (degree 2 and up) of a selection with a repair.
    /// Not for LOP, which has no repair (its trimmed discs leave holes:
    /// `asplat eval`'s LOP rows lost 1.0–2.9 dB on average), nor for planes,
    /// which leave a curved surface by their sagitta (the linear rows at
    /// s ≥ 0.75 lost 0.35–0.9 dB) while every hole-free and error-bound row
    /// of degree 2–4 gained 0.5–1.3 dB. `buf` is scratch for the mesh's
    /// index queries.
    fn trimmed_radius(&self, s: &Splat, exact: bool, buf: &mut Vec<Neighbor>) -> f64 {
        use super::{OVERHANG_RINGS as RINGS, OVERHANG_SPOKES as SPOKES};
        let r = s.radius as f64;
        let Some(mult) = self.cfg.overhang else {
            return r;
        };
        let m = self.cfg.degree;
        // the last ring inside: the one before the first sample off
        let off = crate::splat::ring_points(r, RINGS, SPOKES)
            .find(|&(_, x, y)| self.stands_off(s.surface_point(m, x, y), mult, r, exact, buf));
        let Some((k, _, _)) = off else {
            self.whole
                .lock()
                .expect("no panics while held")
                .insert(WholeDisc::of(s, exact));
            return r;
        };
        (r * (k - 1) as f64 / RINGS as f64).max(self.spacing).min(r)
    }

    /// Whether the patch sample q of a disc of radius `r` stands off the
    /// data (the ring trim's test): on a point cloud, farther from the
    /// nearest point than `mult` local spacings or a quarter of `r`, if
    /// more (sampling that is sparser across scan lines than along them,
    /// aerial LiDAR, leaves gaps wider than the mean spacing inside the
    /// data), plus 3σ, or along the nearest point's tangent plane farther
    /// than that plus σ; on a mesh, with `exact`, farther from the surface
    /// than [`super::MESH_OVERHANG_SPACINGS`] plus 3σ.
    fn stands_off(
        &self,
        q: DVec3,
        mult: f64,
        r: f64,
        exact: bool,
        buf: &mut Vec<Neighbor>,
    ) -> bool {
        let Some(nb) = self.index.nearest(q.as_vec3()) else {
            return false;
        };
        let slack = 3.0 * self.noise;
        let spacing = self.local_spacing(nb.index as usize);
        let near = (nb.dist2 as f64).sqrt();
        match self.surface.as_ref().filter(|_| exact) {
            // the surface is no farther than the nearest vertex: the exact
            // distance only where that is over (most samples of a dense
            // mesh's patches are not)
            Some(mesh) => {
                let tol = super::MESH_OVERHANG_SPACINGS * spacing + slack;
                near > tol && !mesh.within(q, tol, buf)
            }
            None => {
                let tol = (mult * spacing).max(0.25 * r);
                if near > tol + slack {
                    return true;
                }
                // past the data along the nearest point's tangent plane:
                // the rim of noisy data lies about σ out, where the 3σ of
                // the test above is for the patch's scatter across it (the
                // simulated scans' σ = 0.5 spacing let a disc reach 3
                // spacings or more past their open rims)
                let j = nb.index as usize;
                let d = q - self.cloud.positions[j].as_dvec3();
                let (_, lateral) = split_offset(d, self.frames.normals[j].as_dvec3());
                lateral > tol + self.noise
            }
        }
    }

    /// Whether the overhang tests measure to the surface of a mesh: for
    /// curved patches (degree 2 and up) of a selection with a repair
    /// ([`Fit::trimmed_radius`]).
    fn exact_surface(&self, repaired: bool) -> bool {
        repaired && self.cfg.degree >= 2 && self.surface.is_some()
    }

    /// Clip lines ([`crate::Clip`]; issue 11's "no overhang", beside the
    /// ring trim and the inset): after the trim, the repair and the global
    /// pass, a disc whose patch still stands off the data on one side
    /// (the ring trim's samples and test, [`Fit::stands_off`]) is cut by a
    /// line across that side. Its normal is the mean direction of the
    /// samples that stand off; it lies [`super::INSET_MARGIN`] local
    /// spacings past the farthest point the disc covers (in its cylinder
    /// and, with `exact`, within [`super::ON_PATCH_SPACINGS`] of its patch:
    /// the repair's coverage), so no point loses its cover. A disc stays
    /// whole where such a line would cut off no sample that stands off
    /// (off all round: a thin tip's disc, which the trim has shrunk).
    /// Returns how many were clipped.
    fn clip_overhang(&self, splats: &mut [Splat], exact: bool) -> usize {
        let Some(mult) = self.cfg.overhang else {
            return 0;
        };
        splats
            .par_iter_mut()
            .map_init(
                || (Vec::new(), Vec::new(), Vec::new()),
                |(nb, buf, off), s| {
                    s.clip = self.clip_line(s, mult, exact, nb, buf, off);
                    s.clip.cuts() as usize
                },
            )
            .sum()
    }

    /// [`Fit::clip_overhang`]'s line for one disc (`nb`, `buf` and `off`
    /// are scratch).
    fn clip_line(
        &self,
        s: &Splat,
        mult: f64,
        exact: bool,
        nb: &mut Vec<Neighbor>,
        buf: &mut Vec<Neighbor>,
        off: &mut Vec<(f64, f64)>,
    ) -> crate::Clip {
        use super::{OVERHANG_RINGS as RINGS, OVERHANG_SPOKES as SPOKES};
        let whole = WholeDisc::of(s, exact);
        if self
            .whole
            .lock()
            .expect("no panics while held")
            .contains(&whole)
        {
            return crate::Clip::NONE;
        }
        let m = self.cfg.degree;
        let r = s.radius as f64;
        off.clear();
        off.extend(
            crate::splat::ring_points(r, RINGS, SPOKES)
                .filter(|&(_, x, y)| self.stands_off(s.surface_point(m, x, y), mult, r, exact, buf))
                .map(|(_, x, y)| (x, y)),
        );
        let (su, sv) = off.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
            (a + x / x.hypot(*y), b + y / x.hypot(*y))
        });
        let len = su.hypot(sv);
        if off.is_empty() || len < f64::EPSILON {
            return crate::Clip::NONE;
        }
        let (wu, wv) = (su / len, sv / len);
        // the farthest point along w that the disc covers
        let frame = s.frame();
        let c = s.coeffs_f64();
        let slack = 3.0 * self.noise;
        self.index
            .within_into(s.origin, (r * std::f64::consts::SQRT_2) as f32, nb);
        let far = nb
            .iter()
            .filter_map(|q| {
                let j = q.index as usize;
                let l = s.in_cylinder(&frame, self.cloud.positions[j].as_dvec3())?;
                let on = super::ON_PATCH_SPACINGS * self.local_spacing(j) + slack;
                let near = !exact || (l.z - poly::eval(m, &c, l.x, l.y)).abs() <= on;
                near.then_some((l.x * wu + l.y * wv, j))
            })
            .fold(None, |a: Option<(f64, usize)>, x| match a {
                Some(a) if a.0 >= x.0 => Some(a),
                _ => Some(x),
            });
        let Some((b, at)) = far else {
            return crate::Clip::NONE;
        };
        let d = b + super::INSET_MARGIN * self.local_spacing(at);
        if d >= r || !off.iter().any(|(x, y)| x * wu + y * wv > d) {
            return crate::Clip::NONE;
        }
        crate::Clip {
            dir: [wu as f32, wv as f32],
            offset: (d / r) as f32,
        }
    }

    /// [`Fit::inset`] on every disc; returns how many moved.
    fn inset_all(&self, splats: &mut [Splat]) -> usize {
        if self.cfg.overhang.is_none() {
            return 0;
        }
        splats
            .par_iter_mut()
            .map_init(InsetScratch::default, |scratch, s| {
                self.inset(s, scratch) as usize
            })
            .sum()
    }

    /// Open boundaries (issue 10's scan rims, issue 11's "no overhang"):
    /// the input points on a disc's patch (within its radius, and a quarter
    /// of it plus 3σ of the patch) whose tangential centroid lies off
    /// centre by more than [`super::INSET_CENTROID`] of the radius have
    /// an edge in the opposite direction w. When the disc reaches farther
    /// along w than the farthest of them plus [`super::INSET_MARGIN`]
    /// spacings (the larger of the local spacing and the data's gap
    /// between rows across w, [`row_gap`]), it is moved inward along −w and narrowed so that it ends
    /// there, its inner edge where it was: R' = (R + b + margin)/2, the
    /// origin moved by R − R' in the tangent plane and the patch re-expressed
    /// about it ([`poly::translate`]; the same surface). A ring trim can
    /// only shrink a disc about its own point, which stays at the rim; the
    /// inset keeps the disc's reach over its data. Discs narrower than
    /// [`super::INSET_MIN_SPACINGS`] local spacings stay (inset, the small
    /// discs of s = 0.25 took pinholes into the interiors: the armadillo's
    /// quadrics fell from 35.4 to 31.3 dB, now 34.2; at 3 spacings the
    /// simulated scans' rims stood 6.1σ off). Returns whether it moved.
    fn inset(&self, s: &mut Splat, (nb, data): &mut InsetScratch) -> bool {
        let m = self.cfg.degree;
        let r = s.radius as f64;
        match self.index.nearest(s.origin) {
            Some(q) if r >= super::INSET_MIN_SPACINGS * self.local_spacing(q.index as usize) => {}
            _ => return false,
        }
        let frame = s.frame();
        let c = s.coeffs_f64();
        let tol = 0.25 * r + 3.0 * self.noise;
        self.index.within_into(s.origin, r as f32, nb);
        // the disc's data in its frame: (u, v) of each point on the patch
        data.clear();
        data.extend(nb.iter().filter_map(|q| {
            let l = frame.to_local(self.cloud.positions[q.index as usize].as_dvec3());
            let on = s.keeps(l.x, l.y) && (l.z - poly::eval(m, &c, l.x, l.y)).abs() <= tol;
            on.then_some((l.x, l.y, q.index as usize))
        }));
        let n = data.len();
        let (cu, cv) = data
            .iter()
            .fold((0.0, 0.0), |(a, b), (u, v, _)| (a + u, b + v));
        let off = cu.hypot(cv) / n.max(1) as f64;
        if n < 4 || off <= super::INSET_CENTROID * r {
            return false;
        }
        let (wu, wv) = (-cu / (off * n as f64), -cv / (off * n as f64));
        // the farthest point along w, and the spacing about it
        let (b, at) = data
            .iter()
            .map(|&(u, v, i)| (u * wu + v * wv, i))
            .fold((f64::MIN, 0), |a, x| if x.0 > a.0 { x } else { a });
        // the row gap (a sort) only where the spacing alone would inset
        if b + super::INSET_MARGIN * self.local_spacing(at) >= r {
            return false;
        }
        let reach = b + super::INSET_MARGIN * self.local_spacing(at).max(row_gap(data, wu, wv));
        if reach >= r {
            return false;
        }
        let r_new = 0.5 * (r + reach);
        let (du, dv) = (-(r - r_new) * wu, -(r - r_new) * wv);
        let mut q = [0.0; MAX_COEFFS];
        poly::translate(m, &c, du, dv, &mut q);
        s.origin = frame.to_world(DVec3::new(du, dv, 0.0)).as_vec3();
        for (t, o) in s.coeffs.iter_mut().zip(q) {
            *t = o as f32;
        }
        s.radius = r_new as f32;
        true
    }

    /// Hole-free selection with quality s (paper §2.3.2).
    fn select_hole_free(&self, quality: f64, progress: &dyn Progress) -> HoleFreeSet {
        progress.start("select", 0);
        self.select_hole_free_over(quality, vec![false; self.cloud.len()])
    }

    /// The oriented normals, zero at the scatter points of a point cloud
    /// ([`super::SCATTER_NOISE`]), for the hole-free discard test and the
    /// global pass ([`Fit::prune_covered`]); a mesh's own.
    fn discard_normals(&self) -> &[Vec3] {
        if self.meshed {
            return &self.frames.normals;
        }
        self.discard_normals.get_or_init(|| {
            let normals = &self.frames.normals;
            (0..normals.len())
                .into_par_iter()
                .map(|i| {
                    let ni = normals[i];
                    let noisy = self
                        .local_noise
                        .get(i)
                        .is_some_and(|&r| r as f64 > super::SCATTER_NOISE * self.local_spacing(i));
                    if !noisy {
                        return ni;
                    }
                    let (sum, n) = self.row(i).filter(|&j| j != i).fold((0.0, 0), |(s, n), j| {
                        (s + normals[j].dot(ni).abs() as f64, n + 1)
                    });
                    if n > 0 && sum < super::SCATTER_COHERENCE * n as f64 {
                        Vec3::ZERO
                    } else {
                        ni
                    }
                })
                .collect()
        })
    }

    /// The support of a splat at quality s: k, times (s/[`FREE_REACH`])²
    /// past FREE_REACH ([`Fit::splat_at`]).
    fn wide_support(&self, quality: f64) -> usize {
        let f = (quality / FREE_REACH).max(1.0).powi(2);
        (self.k_fit as f64 * f).round().min(u32::MAX as f64) as usize
    }

    /// The hole-free selection over the points not yet `covered`.
    fn select_hole_free_over(&self, quality: f64, covered: Vec<bool>) -> HoleFreeSet {
        let k_wide = self.wide_support(quality);
        let pos = &self.cloud.positions;
        let batch = BATCH_PER_THREAD * rayon::current_num_threads();
        let chosen = select_grown_batched(
            pos,
            self.discard_normals(),
            &self.index,
            self.cfg.seed,
            covered,
            batch,
            |scratch: &mut FitScratch, i| {
                let f = self.splat_at_memo(i, k_wide, scratch)?;
                Some((
                    f.frame,
                    f.h,
                    f.poly,
                    quality * f.h,
                    (f.color, f.guarded, f.halved),
                ))
            },
        );
        let lowered = chosen
            .iter()
            .filter(|(s, _)| s.poly.degree < self.cfg.degree)
            .count();
        let guarded = chosen.iter().filter(|(_, (_, g, _))| *g).count();
        let halved = chosen.iter().filter(|(_, (_, _, d))| *d).count();
        let splats = chosen
            .iter()
            .map(|(s, (c, _, _))| {
                let r = s.radius + self.local_spacing(s.index);
                make_splat(&s.frame, s.h, r, &s.poly, *c)
            })
            .collect();
        HoleFreeSet {
            splats,
            lowered,
            guarded,
            halved,
        }
    }

    /// Every point a splat, R = h (plus the local spacing), in input order.
    fn select_all(&self, progress: &dyn Progress) -> (Vec<Splat>, usize, usize) {
        let n = self.cloud.len();
        progress.start("fit", n as u64);
        let out: Vec<Option<(Splat, bool, bool)>> = (0..n)
            .into_par_iter()
            .map_init(FitScratch::default, |scratch, i| {
                let f = self.splat_at(i, self.k_fit, scratch)?;
                progress.inc(1);
                let r = f.h + self.local_spacing(i);
                Some((
                    make_splat(&f.frame, f.h, r, &f.poly, f.color),
                    f.poly.degree < self.cfg.degree,
                    f.guarded,
                ))
            })
            .collect();
        let lowered = out.iter().flatten().filter(|s| s.1).count();
        let guarded = out.iter().flatten().filter(|s| s.2).count();
        let mut orig: Vec<Option<Splat>> = vec![None; n];
        for (s, o) in out.into_iter().zip(&self.perm) {
            orig[*o as usize] = s.map(|s| s.0);
        }
        (orig.into_iter().flatten().collect(), lowered, guarded)
    }

    /// [`Fit::select_count`] with the radius clamp (no repair: LOP is not
    /// hole free by construction); also the budget search's fallback.
    fn select_count_clamped(
        &self,
        m: usize,
        progress: &dyn Progress,
    ) -> (Vec<Splat>, usize, LopRun, Cleanup) {
        let (mut s, l, lop) = self.select_count(m, progress);
        let ct = self.clamp_and_repair(&mut s, None, Trim::Ring);
        (s, l, lop, ct)
    }

    /// Exactly M splats placed by LOP (paper §2.3.3).
    fn select_count(&self, m: usize, progress: &dyn Progress) -> (Vec<Splat>, usize, LopRun) {
        progress.start("lop", 0);
        let lcfg = LopConfig {
            seed: self.cfg.seed,
            ..self.cfg.lop
        };
        let tl = Instant::now();
        let res = lop_project(
            &self.cloud.positions,
            Some(&self.frames.normals),
            &self.index,
            m,
            self.spacing,
            &lcfg,
        );
        let run = LopRun {
            seconds: tl.elapsed().as_secs_f64(),
            iterations: res.iterations,
            points: res.points.iter().map(|p| p.as_vec3()).collect(),
        };
        let (s, low) =
            super::lop_fit::fit_lop_splats(&self.cloud, &self.frames, &self.index, &res, self.cfg);
        (s, low, run)
    }
}

/// The radius clamp: no disc's radius above `limit` times the median
/// radius of its 8 nearest splats (by origin), so no splat stands far
/// bigger than its surroundings; returns how many were clamped.
fn clamp_to_neighbours(splats: &mut [Splat], limit: f64) -> usize {
    if splats.len() < 9 {
        return 0;
    }
    let medians = crate::metrics::neighbour_median_radius(splats);
    let mut n = 0;
    for (s, med) in splats.iter_mut().zip(medians) {
        let cap = limit as f32 * med;
        if s.radius > cap {
            s.radius = cap;
            n += 1;
        }
    }
    n
}

/// Points fitted ahead per worker thread by the greedy selections
/// ([`select_grown_batched`]; 2, 4 and 8 measured on the bunny's error
/// bound: 0.36, 0.30 and 0.31 s of selection on 2 threads).
const BATCH_PER_THREAD: usize = 4;

/// How far a disc may reach past its weights' scale h before the support
/// grows ([`Fit::splat_at`]).
const FREE_REACH: f64 = 1.25;

/// What the LOP iterations gave.
struct LopRun {
    seconds: f64,
    iterations: usize,
    points: Vec<glam::Vec3>,
}

/// Whether point p's neighbourhood `buf` surrounds it: the mean of the
/// neighbours' offsets in the tangent plane of `frame` lies within
/// [`INTERIOR_CENTROID`] of the neighbourhood's tangential radius (at an
/// open edge, half a disc of neighbours puts it at 4/(3π) ≈ 0.42). At
/// edges and thin tips a smaller support keeps the disc from standing
/// past the data whatever the residual says, so halving is kept there.
fn interior(frame: &Frame, p: DVec3, buf: &[DVec3]) -> bool {
    let mut c = DVec3::ZERO;
    let mut rho2: f64 = 0.0;
    for q in buf {
        let d = *q - p;
        let t = d - frame.n * d.dot(frame.n);
        c += t;
        rho2 = rho2.max(t.length_squared());
    }
    let c = c / buf.len().max(1) as f64;
    c.length() <= INTERIOR_CENTROID * rho2.sqrt()
}

#[cfg(test)]
mod tests {
    use super::{row_gap, MAX_COEFFS};

    #[test]
    fn row_gap_sees_scan_lines_across_the_direction_and_not_along_it() {
        // lines x = 0.9 j, samples 0.2 apart along y, each jittered
        let mut lines: Vec<(f64, f64, usize)> = (0..5)
            .flat_map(|j| {
                (0..20).map(move |i| (0.9 * j as f64 + 0.01 * (i % 3) as f64, 0.2 * i as f64, 0))
            })
            .collect();
        // across the lines (along x): the line spacing less the jitter
        let g = row_gap(&mut lines, 1.0, 0.0);
        assert!((g - 0.88).abs() < 1e-9, "{g}");
        // along the lines: the sample spacing
        let g = row_gap(&mut lines, 0.0, 1.0);
        assert!((g - 0.2).abs() < 1e-9, "{g}");
        // a square grid of spacing 0.2 seen along its diagonal projects
        // densely: steps of 0.2 / √2
        let mut grid: Vec<(f64, f64, usize)> = (0..100)
            .map(|i| (0.2 * (i % 10) as f64, 0.2 * (i / 10) as f64, i))
            .collect();
        let d = std::f64::consts::FRAC_1_SQRT_2;
        let g = row_gap(&mut grid, d, d);
        assert!((g - 0.2 * d).abs() < 1e-9, "{g}");
    }

    /// The ring trim on a mesh measures to the surface: a flat disc lifted
    /// 0.1 (one spacing) off a flat grid mesh of spacing 0.1 stands past it
    /// by more than [`super::super::MESH_OVERHANG_SPACINGS`] spacings and
    /// shrinks to the one-spacing floor, while the nearest-vertex test (the
    /// same points without faces) finds every sample within 1.5 spacings
    /// of a vertex (at most √(0.1² + 0.0707²) = 0.122) and keeps it whole.
    #[test]
    fn a_disc_off_a_coarse_mesh_is_trimmed_by_its_distance_to_the_surface() {
        use crate::cloud::PointCloud;
        use crate::pipeline::{FitConfig, NoProgress};
        use crate::splat::Splat;
        use glam::Vec3;
        let n = 21;
        let positions: Vec<Vec3> = (0..n * n)
            .map(|i| Vec3::new((i % n) as f32 * 0.1, (i / n) as f32 * 0.1, 0.0))
            .collect();
        let mut faces = Vec::new();
        for y in 0..n - 1 {
            for x in 0..n - 1 {
                let a = (y * n + x) as u32;
                let (b, c, d) = (a + 1, a + n as u32, a + n as u32 + 1);
                faces.extend([[a, b, d], [a, d, c]]);
            }
        }
        let mesh = PointCloud {
            positions,
            faces,
            ..Default::default()
        };
        let cfg = FitConfig::default();
        let disc = Splat {
            origin: Vec3::new(1.0, 1.0, 0.1),
            normal: Vec3::Z,
            u: Vec3::X,
            radius: 0.6,
            h: 0.6,
            coeffs: [0.0; MAX_COEFFS],
            color: [0; 3],
            clip: crate::Clip::NONE,
        };
        let radius = |faces: bool| {
            let mut fit =
                super::Fit::neighbors(std::borrow::Cow::Borrowed(&mesh), true, &cfg, &NoProgress);
            if faces {
                fit = fit.with_surface(&mesh.positions, &mesh.faces, None);
            }
            fit.planes(&NoProgress).unwrap();
            assert!((fit.spacing - 0.1).abs() < 1e-3, "spacing {}", fit.spacing);
            (
                fit.trimmed_radius(&disc, true, &mut Vec::new()),
                fit.spacing,
            )
        };
        let (to_surface, spacing) = radius(true);
        assert!(
            (to_surface - spacing).abs() < 1e-9,
            "trimmed to the floor: {to_surface}"
        );
        let (to_vertices, _) = radius(false);
        assert!(
            (to_vertices - 0.6).abs() < 1e-6,
            "kept whole: {to_vertices}"
        );
    }

    /// A square sheet of 31 × 31 points at spacing 0.1 in the plane z = 0
    /// (no faces).
    fn sheet() -> crate::cloud::PointCloud {
        let n = 31;
        crate::cloud::PointCloud {
            positions: (0..n * n)
                .map(|i| glam::Vec3::new((i % n) as f32 * 0.1, (i / n) as f32 * 0.1, 0.0))
                .collect(),
            ..Default::default()
        }
    }

    /// The overhang test on a cloud with noise σ: a sample past the rim
    /// along the plane by more than the tolerance plus σ stands off, one
    /// inside the data within 3σ across it does not.
    #[test]
    fn past_a_noisy_rim_along_the_plane_stands_off_and_across_it_does_not() {
        use crate::pipeline::{FitConfig, NoProgress};
        use glam::DVec3;
        // the sheet ends at x = 3; its noise taken as σ = 0.5 spacing
        let sheet = sheet();
        let cfg = FitConfig::default();
        let mut f =
            super::Fit::neighbors(std::borrow::Cow::Borrowed(&sheet), false, &cfg, &NoProgress);
        f.planes(&NoProgress).unwrap();
        f.noise = 0.05;
        let mult = cfg.overhang.expect("on by default");
        let off = |q: DVec3| f.stands_off(q, mult, 0.2, false, &mut Vec::new());
        // 2.5 spacings past the rim in the plane: within 1.5 spacings + 3σ
        // of the last point, yet past the rim by more than 1.5 + σ
        assert!(off(DVec3::new(3.25, 1.5, 0.0)));
        assert!(!off(DVec3::new(3.15, 1.5, 0.0)));
        // inside, 1.2 spacings off the sheet (within its 3σ scatter)
        assert!(!off(DVec3::new(1.55, 1.55, 0.12)));
        // 3σ and more off the sheet
        assert!(off(DVec3::new(1.5, 1.5, 0.31)));
    }

    /// The clip line skips the discs the ring trim left whole
    /// (`Fit::whole`): on a sheet of points (no faces), discs at random
    /// spots and sizes, many reaching past its edges, get the same clip
    /// line from a fit that trimmed them first (the whole ones remembered)
    /// as from one that did not, and every disc remembered has no line.
    #[test]
    fn a_disc_the_trim_left_whole_gets_the_clip_line_its_samples_give() {
        use crate::pipeline::{FitConfig, NoProgress};
        use crate::splat::Splat;
        use glam::Vec3;
        let sheet = sheet();
        let cfg = FitConfig::default();
        let fit = |_| {
            let mut f =
                super::Fit::neighbors(std::borrow::Cow::Borrowed(&sheet), false, &cfg, &NoProgress);
            f.planes(&NoProgress).unwrap();
            f
        };
        let (trimmed, fresh) = (fit(0), fit(1));
        let mut rng = crate::synth::SplitMix::new(7);
        let (mut remembered, mut lines) = (0, 0);
        for _ in 0..200 {
            let disc = Splat {
                origin: Vec3::new(
                    rng.next_f64() as f32 * 3.0,
                    rng.next_f64() as f32 * 3.0,
                    0.0,
                ),
                normal: Vec3::Z,
                u: Vec3::X,
                radius: 0.1 + rng.next_f64() as f32 * 0.6,
                h: 0.2,
                coeffs: [0.0; MAX_COEFFS],
                color: [0; 3],
                clip: crate::Clip::NONE,
            };
            let mult = cfg.overhang.expect("on by default");
            let line = |f: &super::Fit| {
                f.clip_line(
                    &disc,
                    mult,
                    false,
                    &mut Vec::new(),
                    &mut Vec::new(),
                    &mut Vec::new(),
                )
            };
            trimmed.trimmed_radius(&disc, false, &mut Vec::new());
            let whole = trimmed
                .whole
                .lock()
                .unwrap()
                .contains(&super::WholeDisc::of(&disc, false));
            let (a, b) = (line(&trimmed), line(&fresh));
            assert_eq!(a, b, "{disc:?}");
            if whole {
                assert_eq!(b, crate::Clip::NONE);
            }
            remembered += whole as usize;
            lines += b.cuts() as usize;
        }
        assert!(
            remembered > 20 && lines > 20,
            "{remembered} whole, {lines} clipped"
        );
    }
}
