//! Every point a splat (`--all`): the full MLS representation, R = h.
use super::{make_splat, Fit, FitScratch};
use crate::pipeline::Progress;
use crate::splat::Splat;
use rayon::prelude::*;

impl Fit<'_> {
    /// Every point a splat, R = h (plus the local spacing), in input order.
    pub(super) fn select_all(&self, progress: &dyn Progress) -> (Vec<Splat>, usize) {
        let n = self.cloud.len();
        progress.start("fit", n as u64);
        let out: Vec<Option<(Splat, bool)>> = (0..n)
            .into_par_iter()
            .map_init(FitScratch::default, |scratch, i| {
                let f = self.splat_at(i, self.k_fit, scratch)?;
                progress.inc(1);
                let r = f.h + self.local_spacing(i);
                Some((
                    make_splat(&f.frame, f.h, r, &f.poly, f.color),
                    f.poly.degree < self.cfg.degree,
                ))
            })
            .collect();
        let lowered = out.iter().flatten().filter(|s| s.1).count();
        let mut orig: Vec<Option<Splat>> = vec![None; n];
        for (s, o) in out.into_iter().zip(&self.perm) {
            orig[*o as usize] = s.map(|s| s.0);
        }
        (orig.into_iter().flatten().collect(), lowered)
    }
}
