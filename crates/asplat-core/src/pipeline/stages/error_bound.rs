//! The error-bound selection (issue 11, `fit --error E`): the fewest
//! splats keeping the two-sided error under a tolerance ε.
//!
//! The greedy loop is the hole-free one ([`select_grown_from`]), but each
//! splat's radius is grown rather than fixed at s·h: from s = 1 it climbs
//! the ladder [`LADDER`] (each step with the support that the wide-disc
//! rule gives that s, [`Fit::splat_at`], also below s = 1: a smaller disc
//! gets a more local fit) as long as the patch **stays
//! within ε of the data on both sides**:
//! 1. data → patch: every input point the disc represents lies within ε
//!    of the patch;
//! 2. patch → data: the patch, sampled inside its stored disc, lies within
//!    ε of the nearest input point's tangent plane, and no farther from
//!    that point along the plane than [`super::super::OVERHANG_SPACINGS`]
//!    local spacings: nothing stands past the data.
//!
//! Where s = 1 already fails, the splat steps down the ladder until it
//! passes (or takes the smallest s, so that its point stays covered; such
//! splats are counted, `fit --json`'s `over_tolerance_splats`: a tolerance
//! under the data's noise, or a point at an open rim). Then the global pass
//! ([`prune_redundant`], Wu & Kobbelt 2004) removes every splat whose
//! points others represent too. The discard test is the hole-free one, so
//! the set stays hole free with respect to the points.
use super::{make_splat, split_offset, Fit, FitScratch, SplatFit};
use crate::neighbors::Neighbor;
use crate::select::{prune_redundant, select_grown_batched, Represents};
use crate::splat::Splat;
use glam::DVec3;
use std::collections::HashMap;

/// The quality factors a splat's radius may take (R = s·h), a geometric
/// ladder of ratio √2 around s = 1.
pub const LADDER: [f64; 7] = [0.35, 0.5, 0.71, 1.0, 1.41, 2.0, 2.83];

/// Where on [`LADDER`] the growth starts (s = 1).
const START: usize = 3;

/// Rings and spokes of the patch samples of the surface-side test (the
/// two outer rings; the inner ones take half the spokes). A wide quartic
/// can rise between spokes at its rim: with 12 spokes on 4 rings a rim on
/// the blob stood 1.8 E off the surface.
const RINGS: usize = 6;
const SPOKES: usize = 32;

/// The spokes' directions (cos, sin) of the surface-side test: angle
/// 2π(a + ½·(k mod 2))/spokes on ring k, for the [`SPOKES`] of the outer
/// rings and the half of the inner ones, by the ring's parity.
type SpokeDirs = ([[(f64, f64); SPOKES]; 2], [[(f64, f64); SPOKES / 2]; 2]);
static SPOKE_DIRS: std::sync::LazyLock<SpokeDirs> = std::sync::LazyLock::new(|| {
    fn dirs<const N: usize>(odd: usize) -> [(f64, f64); N] {
        std::array::from_fn(|a| {
            let t = std::f64::consts::TAU * (a as f64 + 0.5 * odd as f64) / N as f64;
            (t.cos(), t.sin())
        })
    }
    ([dirs(0), dirs(1)], [dirs(0), dirs(1)])
});

/// The grown splats' two-sided errors by (point, ladder step), while a
/// budget search runs several error-bound selections over the same
/// points: the error, and whether it is exact (else a lower bound: the
/// measure stops once it passes the tolerance of its run).
pub(in crate::pipeline) type StepMemo = HashMap<(usize, usize), (f64, bool)>;

/// What the error-bound selection made.
pub(in crate::pipeline) struct ErrorBoundRun {
    /// The splats (radius R plus the local spacing, as the hole-free ones).
    pub splats: Vec<Splat>,
    /// Splats whose degree fell below the one asked for.
    pub lowered: usize,
    /// Splats the global pass removed.
    pub pruned: usize,
    /// Splats kept whose two-sided error stayed above the tolerance at the
    /// smallest disc.
    pub over: usize,
}

impl Fit<'_> {
    /// The error-bound selection over the points not yet `covered`, with
    /// tolerance `tol` (model units).
    pub(in crate::pipeline) fn select_error_bound(
        &self,
        tol: f64,
        covered: Vec<bool>,
    ) -> ErrorBoundRun {
        let pos = &self.cloud.positions;
        let normals = &self.frames.normals;
        let batch = super::BATCH_PER_THREAD * rayon::current_num_threads();
        type Scratch = (FitScratch, Vec<Neighbor>);
        let chosen = select_grown_batched(
            pos,
            normals,
            &self.index,
            self.cfg.seed,
            covered,
            batch,
            |(scratch, near): &mut Scratch, i| {
                let (f, r, met) = self.grown_splat(i, tol, scratch, near)?;
                Some((f.frame, f.h, f.poly, r, (f, met)))
            },
        );
        let (chosen, pruned) = prune_redundant(pos, normals, &self.index, chosen);
        let mut out = ErrorBoundRun {
            splats: Vec::with_capacity(chosen.len()),
            lowered: 0,
            pruned,
            over: 0,
        };
        for (s, (f, met)) in &chosen {
            out.over += !met as usize;
            out.lowered += (s.poly.degree < self.cfg.degree) as usize;
            let r = s.radius + self.local_spacing(s.index);
            out.splats
                .push(make_splat(&s.frame, s.h, r, &s.poly, f.color));
        }
        out
    }

    /// The splat at point i grown along [`LADDER`] while it stays within
    /// `tol` of the data (the module doc); its fit, disc radius R and
    /// whether it met `tol`.
    fn grown_splat(
        &self,
        i: usize,
        tol: f64,
        scratch: &mut FitScratch,
        near: &mut Vec<Neighbor>,
    ) -> Option<(SplatFit, f64, bool)> {
        let mut at = |step: usize| self.step_error(i, step, tol, scratch, near);
        let (f, r, e) = at(START)?;
        let mut best = (f, r, e <= tol);
        if e <= tol {
            for step in START + 1..LADDER.len() {
                match at(step) {
                    Some((f, r, e)) if e <= tol => best = (f, r, true),
                    _ => break,
                }
            }
        } else {
            for step in (0..START).rev() {
                let Some((f, r, e)) = at(step) else { break };
                best = (f, r, e <= tol);
                if e <= tol {
                    break;
                }
            }
        }
        Some(best)
    }

    /// The splat at point i at ladder step `step`: its fit, disc radius R
    /// and [`Fit::two_sided_error`], exact up to `tol` (past it, a lower
    /// bound above `tol`); the fits and errors are remembered while a
    /// budget search runs.
    fn step_error(
        &self,
        i: usize,
        step: usize,
        tol: f64,
        scratch: &mut FitScratch,
        near: &mut Vec<Neighbor>,
    ) -> Option<(SplatFit, f64, f64)> {
        let q = LADDER[step];
        let f = self.splat_at_memo(i, self.support_at(q), scratch)?;
        let r = q * f.h;
        let Some(memo) = &self.step_memo else {
            return Some((f, r, self.two_sided_error(i, &f, r, near, tol).0));
        };
        let known = memo
            .lock()
            .expect("no panics while held")
            .get(&(i, step))
            .copied();
        // an exact error, or a lower bound that already fails this tol
        if let Some((e, _)) = known.filter(|&(e, exact)| exact || e > tol) {
            return Some((f, r, e));
        }
        let (e, exact) = self.two_sided_error(i, &f, r, near, tol);
        memo.lock()
            .expect("no panics while held")
            .insert((i, step), (e, exact));
        Some((f, r, e))
    }

    /// The support of a splat grown to quality s: the wide-disc rule
    /// k·(s/FREE_REACH)² on both sides of FREE_REACH (a small disc gets a
    /// local fit, so it can follow detail a k-neighbour patch smooths),
    /// down to [`Fit::min_support`].
    fn support_at(&self, quality: f64) -> usize {
        let f = (quality / super::FREE_REACH).powi(2);
        ((self.k_fit as f64 * f).round() as usize).max(self.min_support())
    }

    /// The two-sided error of the splat (fit `f`, disc radius `r`) at
    /// point i (the module doc's two tests): the largest patch distance of
    /// an input point it represents, and of a patch sample inside its
    /// stored disc to the nearest input point's tangent plane; infinite
    /// where a sample lies farther from that point along the plane than
    /// the overhang bound (the disc stands past the data). The measure
    /// stops once the error passes `stop`; the flag says whether it ran to
    /// the end (the error is exact).
    fn two_sided_error(
        &self,
        i: usize,
        f: &SplatFit,
        r: f64,
        near: &mut Vec<Neighbor>,
        stop: f64,
    ) -> (f64, bool) {
        let pos = &self.cloud.positions;
        let normals = &self.frames.normals;
        let rep = Represents::new(f.frame, f.poly, r);
        self.index.within_into(pos[i], rep.reach as f32, near);
        let mut err = near
            .iter()
            .filter_map(|x| {
                let j = x.index as usize;
                rep.test(pos[j], normals[j])
            })
            .fold(0.0, f64::max);
        if err > stop {
            return (err, false);
        }
        let rs = r + self.local_spacing(i);
        // the patch as stored (f32), its frame and coefficients taken once
        // (`Splat::surface_point` per sample, without the conversions)
        let s = make_splat(&f.frame, f.h, rs, &f.poly, [0; 3]);
        let (frame, c) = (s.frame(), s.coeffs_f64());
        let m = self.cfg.degree;
        let mult = super::super::OVERHANG_SPACINGS;
        // the rim first: where a disc fails, it is there; the inner rings
        // lie among the points the data side has measured, so they are
        // sampled more sparsely
        for k in (0..=RINGS).rev() {
            let rr = rs * k as f64 / RINGS as f64;
            let spokes: &[(f64, f64)] = match k {
                0 => &[(1.0, 0.0)],
                k if k + 2 > RINGS => &SPOKE_DIRS.0[k % 2],
                _ => &SPOKE_DIRS.1[k % 2],
            };
            for &(cos, sin) in spokes {
                let (u, v) = (rr * cos, rr * sin);
                let q = frame.to_world(DVec3::new(u, v, crate::poly::eval(m, &c, u, v)));
                let Some(x) = self.index.nearest(q.as_vec3()) else {
                    continue;
                };
                let j = x.index as usize;
                let (along, lateral) = split_offset(q - pos[j].as_dvec3(), normals[j].as_dvec3());
                if lateral > mult * self.local_spacing(j) {
                    return (f64::INFINITY, true);
                }
                err = err.max(along);
                if err > stop {
                    return (err, false);
                }
            }
        }
        (err, true)
    }
}
