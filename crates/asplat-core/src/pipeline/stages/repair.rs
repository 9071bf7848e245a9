//! The hole repair: after the trim and inset shrank discs, the points no patch
//! covers any more are selected again, round by round.
use super::{error_bound, Cleanup, Fit, Trim};
use crate::pipeline::{Stage, REPAIR_ROUNDS};
use crate::splat::{Splat, SplatSet};
use glam::Vec3;

impl Fit<'_> {
    /// The error-bound selection with tolerance `tol` (model units), its
    /// trim, clamp and repair (the repair's splats grown the same way,
    /// their count over the tolerance added to the run's).
    pub(super) fn error_bound_repaired(&self, tol: f64) -> (error_bound::ErrorBoundRun, Cleanup) {
        let mut run = self.select_error_bound(tol, vec![false; self.cloud.len()]);
        let over = std::cell::Cell::new(0);
        let repair = |cov| {
            let more = self.select_error_bound(tol, cov);
            over.set(over.get() + more.over);
            more.splats
        };
        let ct = self.trim_and_repair(&mut run.splats, Some(&repair), Trim::Ring);
        run.over += over.get();
        (run, ct)
    }

    /// The overhang trim and the inset at open boundaries, then, for the hole-free and error-bound
    /// selections, a repair: the points the shrunk discs no longer cover
    /// are selected again (`repair` runs the selection over the points not
    /// yet covered), up to [`crate::pipeline::REPAIR_ROUNDS`] rounds. Where the inset
    /// runs on a point cloud the trim keeps the coverage ([`Fit::trim_kept`]);
    /// there the repair's discs are shrunk to the points they were added
    /// for ([`Fit::fit_to_claims`]), elsewhere not. They are inset at open
    /// boundaries (in every round but the last).
    /// The coverage is checked only after a step that shrank something
    /// (the selection is hole free by construction otherwise); LOP has no
    /// repair. `--all` (R = h at every point) has no selection to guard.
    /// The inset only for the hole-free selection ([`Trim`]): the
    /// error-bound discs already end where their patch leaves the data (inset, `fit --bytes B --search error` lost 5.9 dB
    /// summed over the six models' three budgets), and LOP has no repair
    /// for what an inset uncovers. Returns the discs clamped and trimmed
    /// (inset included).
    pub(super) fn trim_and_repair(
        &self,
        splats: &mut Vec<Splat>,
        repair: Option<&dyn Fn(Vec<bool>) -> Vec<Splat>>,
        trim: Trim,
    ) -> Cleanup {
        // the surface test on a mesh only where the repair fills what it
        // cuts back, and for curved patches ([`Fit::trimmed_radius`])
        let exact = self.exact_surface(repair.is_some());
        let off = |s| self.cfg.without.has(s);
        let hole_free = trim == Trim::RingAndInset;
        let inset = hole_free && !off(Stage::Inset);
        let prune = hole_free && !off(Stage::Prune);
        let rounds = if off(Stage::Repair) { 0 } else { REPAIR_ROUNDS };
        // the discs as selected: the global pass considers only those the
        // steps below changed or added
        let selected = if prune { splats.clone() } else { Vec::new() };
        // the trim keeps the coverage of a scan where the inset runs (the
        // repair then fills what the inset and the clamp leave); see
        // `Fit::trim_kept` for where it does not
        let keep = hole_free && !self.meshed;
        let mut trimmed = self.trim_overhang(splats, inset, keep, exact);
        let (Some(repair), mut last) = (repair, trimmed) else {
            return Cleanup { trimmed, pruned: 0 };
        };
        // the coverage at the last check, and the discs it was taken on
        let mut checked: Option<(Vec<bool>, Vec<Splat>)> = None;
        for round in 0..rounds {
            if last == 0 {
                break;
            }
            let set = self.bare_set(std::mem::take(splats));
            // after the surface trim, a point counts as covered only on a
            // patch ([`crate::pipeline::ON_PATCH_SPACINGS`]): a trimmed thin part's
            // points can stay inside a larger disc's cylinder, its patch far
            // off (the angel: one left 0.094, 3.8 % of the diagonal, from
            // every patch, and the repair added nothing)
            let slack = 3.0 * self.noise;
            let tol = |j: usize| match exact {
                true => crate::pipeline::ON_PATCH_SPACINGS * self.local_spacing(j) + slack,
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
            if exact && round + 1 < rounds {
                last = self.trim_repair(splats, &mut more);
                trimmed += last;
            }
            if inset && round + 1 < rounds {
                let t = self.inset_all(&mut more);
                last += t;
                trimmed += t;
            }
            let from = splats.len();
            splats.extend(more);
            if keep {
                trimmed += self.fit_to_claims(splats, from);
            }
        }
        let pruned = if prune {
            let touched: Vec<bool> = (0..splats.len())
                .map(|i| selected.get(i) != Some(&splats[i]))
                .collect();
            self.prune_covered(splats, &touched)
        } else {
            0
        };
        Cleanup { trimmed, pruned }
    }

    /// The coverage of [`Fit::trim_and_repair`]'s check (on patches,
    /// within `tol`) on `set`, from `cov`, the check's on `before` (the
    /// same discs first, the repair's after): only the points `cov` left
    /// uncovered and those in the cylinder of a disc of `before` that has
    /// changed since are measured again. Between checks the repair only
    /// adds discs and shrinks old ones (the clamp), so a point that an
    /// unchanged disc held is still held, and one a shrunk disc held lies
    /// in its former cylinder, within R·√2 of its centre. The same answer
    /// as measuring every point (a round of the bunny's repair measured
    /// its 106 k samples again for the few hundred that could change).
    pub(super) fn coverage_since(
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
    pub(super) fn points_in_cylinders<'s>(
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
    /// holding it, to reach it and [`crate::pipeline::REPAIR_MARGIN`] local spacings
    /// more ([`crate::metrics::keep_coverage`]); without that the trimmed
    /// discs covered few of the points they were added for, the last
    /// round's whole discs were clamped by their small neighbours, and 7–9
    /// of the bunny's points stayed uncovered. Returns how many the trim
    /// shrank.
    pub(super) fn trim_repair(&self, kept: &[Splat], more: &mut [Splat]) -> usize {
        // only a point in a new disc's cylinder (within R·√2 of its centre)
        // can claim: a point in a kept disc's is covered already (the kept
        // discs keep their radii), so the regrowth asks only those
        let (near, points) = self.points_in_cylinders(std::iter::empty(), more.iter());
        let whole: Vec<Splat> = kept.iter().chain(more.iter()).cloned().collect();
        let shrunk = self.trim_kept(more, false, true);
        let floor: Vec<f32> = kept.iter().chain(more.iter()).map(|s| s.radius).collect();
        let radii = crate::metrics::keep_coverage(&points, &self.bare_set(whole), &floor, |k| {
            (crate::pipeline::REPAIR_MARGIN * self.local_spacing(near[k] as usize)) as f32
        });
        for (s, r) in more.iter_mut().zip(&radii[kept.len()..]) {
            s.radius = *r;
        }
        shrunk.iter().filter(|m| **m).count()
    }

    /// `splats` as a set of the fit's degree (no colours, source box or
    /// sensors: for the coverage tests of the cleanup).
    pub(super) fn bare_set(&self, splats: Vec<Splat>) -> SplatSet {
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
    /// [`crate::pipeline::REPAIR_MARGIN`] local spacings, and no narrower than that
    /// ([`crate::metrics::keep_coverage`] from that floor; the other discs
    /// keep their radii). Returns how many shrank.
    pub(super) fn fit_to_claims(&self, splats: &mut [Splat], from: usize) -> usize {
        let margin = |i: usize| (crate::pipeline::REPAIR_MARGIN * self.local_spacing(i)) as f32;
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
}
