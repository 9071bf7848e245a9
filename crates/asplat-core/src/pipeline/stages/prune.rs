//! The global pass over the final hole-free discs (Wu & Kobbelt 2004, §4):
//! discs whose points other discs hold go.
use super::Fit;
use crate::neighbors::Neighbor;
use crate::poly;
use crate::splat::Splat;
use glam::DVec3;
use rayon::prelude::*;

impl Fit<'_> {
    /// The global pass over the final hole-free discs (Wu & Kobbelt 2004,
    /// §4, as [`crate::select::prune_redundant`] is for the error-bound
    /// selection's): a disc goes when every point on its patch (inside the
    /// disc, within [`crate::pipeline::OVERHANG_SPACINGS`] local spacings plus 3σ of
    /// the patch: a point a giant disc passes far from is not on it; its
    /// normal on the patch normal's side: nor is a thin part's far side) lies on
    /// the patches of [`crate::pipeline::PRUNE_OTHERS`] other discs kept, and every
    /// point in its bounding cylinder in another's, so the set stays hole
    /// free; the discs with the fewest points go first. Only the discs
    /// `touched` (trimmed, inset, clamped or added by the repair) may go:
    /// those steps leave such discs behind (a repair disc over a trimmed
    /// one), while the selection's own overlap is its design (at s < 1 the
    /// radius adds a spacing to the discard radius for the blending; pruned
    /// too, `fit --bytes` at the angel's full-file size fell from 36.2 to
    /// 31.6 dB). Returns how many were removed.
    pub(super) fn prune_covered(&self, splats: &mut Vec<Splat>, touched: &[bool]) -> usize {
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
                    let tol = crate::pipeline::OVERHANG_SPACINGS * self.local_spacing(j) + slack;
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
        let on_need = 1 + crate::pipeline::PRUNE_OTHERS;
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
}
