//! The budget selections of `fit --bytes B`: [`Selection::HoleFreeAtMost`]
//! and [`Selection::ErrorBoundAtMost`], the finest set whose size stays
//! within a budget of M splats, each clip line counted as
//! [`FitConfig::clip_cost`](crate::FitConfig::clip_cost) of a splat.
//! [`search_budget`] searches the quality factor s or the tolerance E;
//! where no s gives that few splats, LOP places exactly M (paper §2.3.3).
//! The clip lines are set once per set, not in every trial: on the sets a
//! search would stop at ([`Fit::settle`]), so that it goes on where their
//! lines take them over, and on the set kept ([`Fit::keep_within`]).
use super::{Cleanup, Fit, LopRun, Trim, FREE_REACH};
use crate::pipeline::{BudgetLop, Progress, Selection};
use crate::splat::Splat;
use std::collections::HashMap;
use std::sync::atomic::Ordering;
use std::sync::Mutex;

/// The largest support a budget search gives a splat, in multiples of k:
/// s goes no higher than [`FREE_REACH`]·√8 ≈ 3.5 ([`Fit::splat_at`]'s wide
/// discs). Past it the count falls slowly while each fit takes ever more
/// neighbours: on the bunny at `--bytes 30000` (a tenth of the default
/// file) the search went to s = 40, every fit over the whole cloud, for 46
/// s, and still ended in LOP; the hole-free sets it found there render at
/// 21–23 dB, no better than LOP's.
const MAX_WIDE_SUPPORT: f64 = 8.0;

/// A set whose clip lines take it over its budget is searched again at
/// most this many times ([`Fit::keep_within`]).
const BUDGET_REDOS: usize = 3;

/// What a trial aims at, as a share of the budget.
const TARGET: f64 = 0.985;

/// A search stops once a feasible trial holds this share of the budget.
const STOP: f64 = 0.97;

/// The count laws the searches start from: n ∝ s^−2 (the hole-free
/// selection, paper §4) and n ∝ E^−0.8 (the error-bound selection,
/// measured on the shared models between E = 0.05 % and 0.2 %). Past
/// s = [`FREE_REACH`] a hole-free trial tells its own law
/// ([`Fit::select_hole_free_at_most`]).
const QUALITY_LAW: f64 = 2.0;
const ERROR_LAW: f64 = 0.8;

/// How a budget selection met its count; a search again at a smaller
/// count goes the same way.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Way {
    Quality,
    Error,
    Lop,
}

/// A selection's discs (with their clip lines once `clipped`), and what
/// it took.
pub(super) struct Picked {
    pub splats: Vec<Splat>,
    pub lowered: usize,
    pub lop: Option<LopRun>,
    pub cleanup: Cleanup,
    /// the s or E (relative) a budget search chose
    pub chosen: Option<f64>,
    /// removed as redundant by the error-bound selection's global pass
    pub pruned: usize,
    /// the error-bound selection's splats over the tolerance
    pub over: Option<usize>,
    /// an error-bound budget met by the search over s
    pub fell_back: bool,
    /// the same search's other sets within the budget, the largest first
    pub spare: Vec<Picked>,
    /// its clip lines are set (a budget search settles its last sets)
    pub clipped: bool,
}

impl Picked {
    /// The set of a selection that searches nothing.
    pub fn plain(
        splats: Vec<Splat>,
        lowered: usize,
        lop: Option<LopRun>,
        cleanup: Cleanup,
    ) -> Self {
        Picked {
            splats,
            lowered,
            lop,
            cleanup,
            chosen: None,
            pruned: 0,
            over: None,
            fell_back: false,
            spare: Vec::new(),
            clipped: false,
        }
    }
}

impl Fit<'_> {
    /// A budget selection at `m` splats: the first search when `prev` is
    /// None (for [`Selection::ErrorBoundAtMost`] over E, and where no E
    /// reaches that few, over s), else the way `prev` went, starting from
    /// its s or E moved along the count law to the smaller count. LOP
    /// where no hole-free set is that small (detail keeps the supports,
    /// and so the discs, from growing), or at once with
    /// [`BudgetLop::Only`]; None there with [`BudgetLop::Never`].
    pub(super) fn select_at_most(
        &mut self,
        m: usize,
        prev: Option<&Picked>,
        progress: &dyn Progress,
    ) -> Option<Picked> {
        let by_error = matches!(self.cfg.selection, Selection::ErrorBoundAtMost(_));
        let way = match prev {
            _ if self.cfg.budget_lop == BudgetLop::Only => Way::Lop,
            None if by_error => Way::Error,
            None => Way::Quality,
            Some(p) if p.lop.is_some() => Way::Lop,
            Some(p) if p.fell_back || !by_error => Way::Quality,
            Some(_) => Way::Error,
        };
        if prev.is_none() {
            progress.start("select", 0);
            self.memo = Some(Mutex::new(HashMap::new()));
            if by_error {
                self.step_memo = Some(Mutex::new(HashMap::new()));
            }
        }
        let hint = |law: f64| {
            let p = prev?;
            let n = p.splats.len().max(1) as f64;
            Some(p.chosen? * (n / (TARGET * m as f64)).powf(1.0 / law))
        };
        if way == Way::Error {
            if let Some(p) = with_spares(self.select_error_bound_at_most(m, hint(ERROR_LAW))) {
                return Some(p);
            }
            // no tolerance reaches that few splats (the ladder's top bounds
            // the discs): the quality factor's search, which grows them
            // further, fitting as `--bytes --search quality` does (the plain
            // support floor, and so none of the error search's fits)
            self.error_floor = false;
            self.memo = Some(Mutex::new(HashMap::new()));
        }
        if way != Way::Lop {
            let hint = if way == Way::Quality {
                hint(QUALITY_LAW)
            } else {
                None
            };
            if let Some(p) = with_spares(self.select_hole_free_at_most(m, hint, by_error)) {
                return Some(p);
            }
        }
        if self.cfg.budget_lop == BudgetLop::Never {
            return None;
        }
        let (s, l, lop, ct) = self.select_count_clamped(m, progress);
        Some(Picked::plain(s, l, Some(lop), ct))
    }

    /// The budget `p` takes: its splats, and each clip line as
    /// `clip_cost` of one.
    fn budget_cost(&self, p: &Picked) -> usize {
        let clipped = p.splats.iter().filter(|s| s.clip.cuts()).count();
        p.splats.len() + (self.cfg.clip_cost * clipped as f64).ceil() as usize
    }

    /// Sets the clip lines of `p` ([`Fit::clip_overhang`]) unless set.
    pub(super) fn clip_picked(&self, p: &mut Picked) {
        if self.cfg.clip && !p.clipped {
            self.clip_overhang(&mut p.splats, self.exact_surface(p.lop.is_none()));
            p.clipped = true;
        }
    }

    /// Keeps a budget selection's set `p` within `m` splats, clip lines
    /// set and counted ([`Fit::budget_cost`]): the search settles the sets
    /// it would stop at ([`search_budget`]'s `settle`), so this acts only
    /// where it ended otherwise. While the set is over, the search's next
    /// smaller set takes its place, and where none is left the selection
    /// runs again (the way it went, [`Fit::select_at_most`]) at the count
    /// whose splats and lines, in the same proportion, fit, up to
    /// [`BUDGET_REDOS`] times (None where that finds no set without LOP).
    pub(super) fn keep_within(
        &mut self,
        m: usize,
        mut p: Picked,
        progress: &dyn Progress,
    ) -> Option<Picked> {
        self.clip_picked(&mut p);
        let mut spare = std::mem::take(&mut p.spare).into_iter();
        let mut redos = 0;
        loop {
            let cost = self.budget_cost(&p);
            if cost <= m {
                return Some(p);
            }
            let next = match spare.next() {
                Some(q) => q,
                None if redos < BUDGET_REDOS && p.splats.len() > 1 => {
                    redos += 1;
                    let share = cost as f64 / p.splats.len() as f64;
                    // LOP places exactly the count asked, but its clip
                    // lines come out a few more or fewer: room for twice
                    // their count's spread (√n), so that one redo fits
                    // (the bunny's --bytes 30000 took three LOP runs)
                    let spread = match p.lop {
                        Some(_) => {
                            let clipped = p.splats.iter().filter(|s| s.clip.cuts()).count();
                            2.0 * self.cfg.clip_cost * (clipped as f64).sqrt()
                        }
                        None => 0.0,
                    };
                    let at = (((m as f64 - spread) / share) as usize).clamp(1, p.splats.len() - 1);
                    let mut q = self.select_at_most(at, Some(&p), progress)?;
                    spare = std::mem::take(&mut q.spare).into_iter();
                    q
                }
                None => return Some(p),
            };
            p = next;
            self.clip_picked(&mut p);
        }
    }

    /// [`search_budget`]'s `settle`: sets the clip lines of a set the
    /// search would stop at and returns what the set takes of the budget
    /// ([`Fit::budget_cost`]); its count `n` alone where clip lines cost
    /// nothing.
    fn settle(&self, n: usize, p: &mut Picked) -> usize {
        if self.cfg.clip_cost == 0.0 {
            return n;
        }
        self.clip_picked(p);
        self.budget_cost(p)
    }

    /// [`Selection::HoleFreeAtMost`]: the hole-free selections (clamped,
    /// trimmed and repaired) whose count is at most `m` that the search
    /// over s found ([`search_budget`], n ∝ s^−2, s at most
    /// [`FREE_REACH`]·√[`MAX_WIDE_SUPPORT`]; the first s `first`, else from
    /// the hole-free law n ≈ 0.05 N / s², the paper's 5–7 % of the points
    /// at s = 1, §4), the largest first; none when no trial fits.
    ///
    /// Past s = FREE_REACH a trial gives the search the law it sees:
    /// n ∝ s^−e with e = 2·(1 − d)², d the share of its discs whose
    /// support detail halved. Those discs keep the scale of the detail
    /// (the halving stops where the patch follows it) while the others
    /// grow with s, and the share d itself grows with s, hence the square.
    /// Measured on the first two trials (e, then 2·(1 − d)²): the bunny at
    /// s = 1.78 (d = 0.31) 1.02 and 0.95, the horse at 1.49 (0.24) 1.01
    /// and 1.15, at 2.11 (0.48) 0.61 and 0.55, the dragon_res3 at 1.43
    /// (0.76) 0.24 and 0.12; the law n ∝ s^−2 took one to two trials more
    /// to reach the budget. Below FREE_REACH every disc grows with s
    /// (R = s·h), and the law holds.
    /// `by_error`: an error-bound budget falls back to it.
    fn select_hole_free_at_most(
        &self,
        m: usize,
        first: Option<f64>,
        by_error: bool,
    ) -> Vec<Picked> {
        let first = first.unwrap_or_else(|| {
            (0.05 * self.cloud.len() as f64 / m as f64)
                .sqrt()
                .clamp(0.05, 20.0)
        });
        let max = FREE_REACH * MAX_WIDE_SUPPORT.sqrt();
        let trial = |q| {
            self.trials.fetch_add(1, Ordering::Relaxed);
            let mut set = self.select_hole_free_over(q, vec![false; self.cloud.len()]);
            let detail = set.halved as f64 / set.splats.len().max(1) as f64;
            let repair = |cov| self.select_hole_free_over(q, cov).splats;
            let ct = self.trim_and_repair(&mut set.splats, Some(&repair), Trim::hole_free(q));
            let picked = Picked {
                chosen: Some(q),
                fell_back: by_error,
                ..Picked::plain(set.splats, set.lowered, None, ct)
            };
            let law = (q > FREE_REACH).then(|| QUALITY_LAW * (1.0 - detail).powi(2));
            (picked.splats.len(), law, picked)
        };
        let sets = search_budget(m, first, QUALITY_LAW, max, trial, |n, p| self.settle(n, p));
        sets.into_iter().map(|(_, p)| p).collect()
    }

    /// [`Selection::ErrorBoundAtMost`]: the error-bound selections whose
    /// count is at most `m` that the search over the tolerance found
    /// ([`search_budget`], n ∝ E^−0.8, measured on the shared models
    /// between E = 0.05 % and 0.2 %; the first E `first`, else 0.1 %), the
    /// largest first. The ladder steps' errors are remembered across the
    /// trials.
    fn select_error_bound_at_most(&self, m: usize, first: Option<f64>) -> Vec<Picked> {
        let (lo, hi) = self.cloud.bbox();
        let diag = (hi - lo).length() as f64;
        let first = first.unwrap_or(1e-3);
        let trial = |e| {
            self.trials.fetch_add(1, Ordering::Relaxed);
            let (run, ct) = self.error_bound_repaired(e * diag);
            let picked = Picked {
                chosen: Some(e),
                pruned: run.pruned,
                over: Some(run.over),
                ..Picked::plain(run.splats, run.lowered, None, ct)
            };
            (picked.splats.len(), None, picked)
        };
        let sets = search_budget(m, first, ERROR_LAW, f64::INFINITY, trial, |n, p| {
            self.settle(n, p)
        });
        sets.into_iter().map(|(_, p)| p).collect()
    }
}

/// The first of a search's sets, carrying the others as its spares.
fn with_spares(mut sets: Vec<Picked>) -> Option<Picked> {
    if sets.is_empty() {
        return None;
    }
    let mut best = sets.remove(0);
    best.spare = sets;
    Some(best)
}

/// The budget search of [`Selection::HoleFreeAtMost`] and
/// [`Selection::ErrorBoundAtMost`]: the smallest parameter x found (s or
/// E, where a larger x gives fewer splats) whose `trial` gives at most `m`
/// splats (and, where it knows one, the exponent of the count's law about
/// its x). Each trial predicts x by the law n ∝ x^−e: e = the first
/// trial's own, else `law`, for the second trial, then the secant in log space through the last two
/// trials (a secant, not only the bracket's ends: the law's exponent
/// drifts with x, 2 near s = 1 and about 1.2 near s = 2 on the bunny),
/// kept strictly inside the bracket once both ends are known. The search
/// stops once a feasible set holds 97 % of the budget, after at most
/// [`crate::pipeline::BUDGET_TRIALS`] trials, or when the count has stopped falling:
/// two infeasible trials in a row whose secant exponent is below
/// [`PLATEAU_EXPONENT`] (the discs cannot grow further: the supports and
/// the radius clamp bound them), confirmed once by a trial at twice the
/// largest x tried. No trial goes past `max`: one there that is still
/// over the budget ends the search. A trial the search would stop at (in
/// the budget, at 97 % or more of it) is first settled: `settle` gives the
/// count it really takes (its clip lines set and counted,
/// [`Fit::settle`]); from then on the search counts each splat at that
/// trial's share of the budget, and goes on if it was over.
/// Returns every trial that fits, the
/// largest count first (the set to keep; the others are spares for a
/// budget their clip lines break, [`Fit::keep_within`]); none when no
/// trial fits.
fn search_budget<T>(
    m: usize,
    first: f64,
    law: f64,
    max: f64,
    mut trial: impl FnMut(f64) -> (usize, Option<f64>, T),
    mut settle: impl FnMut(usize, &mut T) -> usize,
) -> Vec<(f64, T)> {
    // (x, count) of the nearest feasible and infeasible trials, and the last
    type Trial = Option<(f64, usize)>;
    let (mut lo, mut hi, mut last): (Trial, Trial, Trial) = (None, None, None);
    let mut feasible_trials: Vec<(f64, usize, T)> = Vec::new();
    let mut stall_checked = false;
    let mut q = first.min(max);
    // the budget a trial's splats take each (its clip lines' share, from
    // the last settled trial): the search counts splats against m / share
    let mut share = 1.0;
    let ln_n = |n: usize| (n.max(1) as f64).ln();
    for _ in 0..crate::pipeline::BUDGET_TRIALS {
        let (n, local_law, mut t) = trial(q);
        let mut feasible = n as f64 <= m as f64 / share;
        if feasible && n as f64 >= STOP * m as f64 / share {
            let cost = settle(n, &mut t);
            share = cost as f64 / n.max(1) as f64;
            feasible = cost <= m;
        }
        let budget = m as f64 / share;
        let at_max = q >= max;
        if feasible {
            if lo.is_none_or(|(lq, _)| q < lq) {
                lo = Some((q, n));
            }
            feasible_trials.push((q, n, t));
            if n as f64 >= STOP * budget {
                break;
            }
        } else {
            if hi.is_none_or(|(hq, _)| q > hq) {
                hi = Some((q, n));
            }
            if at_max {
                break;
            }
        }
        // the exponent of the secant through this trial and the last
        let e = match last {
            Some((q0, n0)) if q0 != q => (ln_n(n0) - ln_n(n)) / (q / q0).ln(),
            _ => local_law.unwrap_or(law),
        };
        if !feasible && last.is_some_and(|(_, n0)| n0 as f64 > budget) && e < PLATEAU_EXPONENT {
            // a stall is confirmed by one trial at twice the largest x:
            // a count that falls slowly near the budget (the dragon_res3's
            // 1240 splats at s = 1.5, 1154 at s = 2, a budget of 1174)
            // still reaches it there
            // (with a feasible trial known, the best of them is returned)
            if stall_checked || lo.is_some() {
                break;
            }
            stall_checked = true;
            last = Some((q, n));
            q = (2.0 * hi.map_or(q, |(hq, _)| hq.max(q))).min(max);
            continue;
        }
        last = Some((q, n));
        let target = TARGET * budget;
        let mut next = q * ((ln_n(n) - target.ln()) / e.clamp(0.25 * law, 4.0 * law)).exp();
        match (lo, hi) {
            (Some((q0, _)), Some((q1, _))) if q0 > q1 => {
                next = next.clamp(q1 + 0.1 * (q0 - q1), q0 - 0.1 * (q0 - q1));
            }
            (None, Some((q1, _))) => next = next.max(q1 * 1.05),
            _ => {}
        }
        if !(next.is_finite() && next > 0.0) {
            break;
        }
        q = next.min(max);
    }
    // the largest count first (the smaller x of two equal counts)
    feasible_trials.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.total_cmp(&b.0)));
    feasible_trials
        .into_iter()
        .map(|(q, _, t)| (q, t))
        .collect()
}

/// The secant exponent below which [`search_budget`] takes the count for
/// stalled: doubling x would remove less than 16 % of the splats.
const PLATEAU_EXPONENT: f64 = 0.25;

#[cfg(test)]
mod tests {
    use super::search_budget;

    /// Runs the search on a count law, returning the chosen x, its count
    /// and the number of trials.
    fn run(
        m: usize,
        first: f64,
        law: f64,
        count: impl Fn(f64) -> usize,
    ) -> Option<(f64, usize, usize)> {
        let mut trials = 0;
        let r = search_budget(
            m,
            first,
            law,
            f64::INFINITY,
            |x| {
                trials += 1;
                let n = count(x);
                (n, None, n)
            },
            |n, _| n,
        );
        r.into_iter().next().map(|(x, n)| (x, n, trials))
    }

    #[test]
    fn power_laws_are_met_within_the_budget_in_few_trials() {
        // the law's exponent off the search's first guess of it both ways
        for e in [0.8, 1.2, 2.0, 3.0] {
            for m in [300, 1_000, 5_000] {
                let count = |x: f64| (1e4 * x.powf(-e)).round() as usize;
                let (x, n, trials) = run(m, 1.5, 2.0, count).expect("a power law is met");
                assert!(n <= m && n as f64 >= 0.97 * m as f64, "e {e} m {m}: {n}");
                assert_eq!(count(x), n);
                assert!(trials <= 4, "e {e} m {m}: {trials} trials");
            }
        }
    }

    #[test]
    fn a_count_that_stops_falling_ends_the_search_early() {
        // the count levels off at 320 whatever x: no budget below is met
        let count = |x: f64| 320 + (1e4 * x.powf(-2.0)).round() as usize;
        let mut trials = 0;
        let r = search_budget(
            280,
            2.5,
            2.0,
            f64::INFINITY,
            |x| {
                trials += 1;
                (count(x), None, ())
            },
            |n, _| n,
        );
        assert!(r.is_empty());
        assert!(trials < crate::pipeline::BUDGET_TRIALS, "{trials} trials");
    }

    #[test]
    fn a_slow_fall_near_the_budget_is_followed_past_the_stall() {
        // the count falls 0.3 % from x = 1 to 1.02 (a secant exponent of
        // 0.05, a stall), yet meets the budget at twice that x
        let count = |x: f64| (1100.0 + 60.0 / x).round() as usize;
        let (x, n, trials) = run(1135, 1.0, 2.0, count).expect("x = 2 fits");
        assert!(n <= 1135 && count(x) == n, "{x}: {n}");
        assert!(trials <= 4, "{trials} trials");
    }

    #[test]
    fn the_largest_feasible_count_is_kept() {
        // counts in steps of 100: no trial gives 97 % of a budget of 950,
        // so the search runs on and must return its best feasible trial
        // first, then the other feasible ones (the spares), largest first
        let count = |x: f64| ((1e4 * x.powf(-2.0)) / 100.0).round() as usize * 100;
        let mut tried = Vec::new();
        let sets = search_budget(
            950,
            2.0,
            2.0,
            f64::INFINITY,
            |x| {
                tried.push(count(x));
                (count(x), None, count(x))
            },
            |n, _| n,
        );
        let n = sets.first().expect("x ≥ 3.3 fits").1;
        assert!(tried.len() > 1);
        assert_eq!(Some(n), tried.iter().copied().filter(|&c| c <= 950).max());
        let counts: Vec<usize> = sets.iter().map(|s| s.1).collect();
        let mut feasible: Vec<usize> = tried.into_iter().filter(|&c| c <= 950).collect();
        feasible.sort_unstable_by(|a, b| b.cmp(a));
        assert_eq!(counts, feasible);
    }

    #[test]
    fn a_settled_trial_over_the_budget_moves_the_search_on() {
        // each splat takes 3 % more once settled (its clip lines): the set
        // kept was settled, fits so, and holds 97 % of the budget
        let count = |x: f64| (1e4 * x.powf(-2.0)).round() as usize;
        let cost = |n: usize| (n as f64 * 1.03).ceil() as usize;
        for m in [300, 1_000, 5_000] {
            let mut settled = Vec::new();
            let sets = search_budget(
                m,
                1.5,
                2.0,
                f64::INFINITY,
                |x| (count(x), None, count(x)),
                |n, _| {
                    settled.push(n);
                    cost(n)
                },
            );
            let n = sets.first().expect("a power law is met").1;
            assert!(settled.contains(&n), "m {m}: the set kept was settled");
            assert!(cost(n) <= m, "m {m}: {} over", cost(n));
            assert!(cost(n) as f64 >= 0.97 * m as f64, "m {m}: {}", cost(n));
        }
    }

    #[test]
    fn a_trial_s_own_law_sets_the_second_guess() {
        // n ∝ x^−1 where the search's law says x^−2: told the law by the
        // first trial, the second meets the budget
        let count = |x: f64| (1e4 / x).round() as usize;
        for (told, most) in [(Some(1.0), 2), (None, usize::MAX)] {
            let mut trials = 0;
            let sets = search_budget(
                2_000,
                1.0,
                2.0,
                f64::INFINITY,
                |x| {
                    trials += 1;
                    (count(x), told, count(x))
                },
                |n, _| n,
            );
            let n = sets.first().expect("a power law is met").1;
            assert!((1_940..=2_000).contains(&n), "{n}");
            assert!(trials <= most, "{trials} trials");
            if told.is_none() {
                assert!(trials > 2, "{trials} trials");
            }
        }
    }

    #[test]
    fn no_trial_goes_past_the_largest_x() {
        // the count falls slowly all the way: the budget is met only past
        // x = 40; with x at most 5 the search stops there, empty-handed
        let count = |x: f64| (1000.0 * x.powf(-0.3)).round() as usize;
        let mut tried = Vec::new();
        let r = search_budget(
            330,
            2.0,
            2.0,
            5.0,
            |x| {
                tried.push(x);
                (count(x), None, ())
            },
            |n, _| n,
        );
        assert!(r.is_empty());
        assert!(tried.iter().all(|&x| x <= 5.0), "{tried:?}");
        assert!(tried.contains(&5.0), "{tried:?}");
        assert!(tried.len() < crate::pipeline::BUDGET_TRIALS, "{tried:?}");
    }
}
