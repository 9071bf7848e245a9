//! The fit's state, built stage by stage (paper §2.3): each stage is one
//! method, timed into [`StageTimes`], so each can be measured and replaced
//! on its own.
use super::{FitConfig, PointFrames, StageTimes};
use crate::cloud::PointCloud;
use crate::frame::Frame;
use crate::mesh_distance::MeshDistance;
use crate::mls::PolyFit;
use crate::neighbors::{Neighbor, NeighborIndex};
use crate::poly::MAX_COEFFS;
use crate::splat::Splat;
use glam::{DVec3, Vec3};
use std::collections::HashMap;
use std::sync::Mutex;

mod all;
mod budget;
mod clip;
mod error_bound;
mod hole_free;
mod inset;
mod lop;
mod neighbours;
mod planes;
mod prune;
mod repair;
mod scatter;
mod select;
mod splat_fit;
#[cfg(test)]
mod tests;
mod trim;

use hole_free::BATCH_PER_THREAD;
use inset::InsetScratch;
use lop::LopRun;
use splat_fit::FREE_REACH;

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

/// What [`Fit::trim_and_repair`] did: discs clamped, trimmed (or inset)
/// and removed as redundant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct Cleanup {
    /// discs the trim or the inset shrank or moved
    trimmed: usize,
    /// discs the global pass removed
    pruned: usize,
}

/// What [`Fit::trim_and_repair`] does about overhang.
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
