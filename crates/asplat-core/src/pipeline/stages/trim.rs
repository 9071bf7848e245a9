//! The ring trim: a disc whose patch stands past the data is shrunk to its last
//! ring of samples on the data.
use super::{split_offset, Fit, InsetScratch, WholeDisc};
use crate::neighbors::Neighbor;
use crate::splat::Splat;
use glam::DVec3;
use rayon::prelude::*;

impl Fit<'_> {
    /// No overhang (issue 11): the discs whose patch reaches farther than
    /// [`crate::pipeline::OVERHANG_SPACINGS`] local spacings, or a quarter of their
    /// radius if more (plus 3σ), from every input point are shrunk to the last ring of
    /// samples (R·k/6, 16 spokes) that stays within it, but never below one
    /// spacing (with `keep`, grown back where that uncovers a point:
    /// [`Fit::trim_kept`]); then, with `inset`, every disc is inset at an
    /// open boundary ([`Fit::inset`]). Returns how many were shrunk or inset.
    pub(super) fn trim_overhang(
        &self,
        splats: &mut [Splat],
        inset: bool,
        keep: bool,
        exact: bool,
    ) -> usize {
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
    /// part held grows its disc back to reach it and [`crate::pipeline::KEEP_MARGIN`]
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
    pub(super) fn trim_kept(&self, splats: &mut [Splat], keep: bool, exact: bool) -> Vec<bool> {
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
                    (crate::pipeline::KEEP_MARGIN * self.local_spacing(i)) as f32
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

    /// The radius of [`Fit::trim_overhang`]'s ring trim: the last ring of
    /// samples whose every sample stays within the overhang tolerance of
    /// the data, never below one spacing (the radius itself when the trim
    /// is off or nothing stands past the data). On a point cloud a sample's
    /// distance is to the nearest point, within the overhang multiple of
    /// the local spacing or a quarter of the radius; on a mesh, with
    /// `exact`, it is to the surface, within [`crate::pipeline::MESH_OVERHANG_SPACINGS`]:
    /// for curved patches (degree 2 and up) of a selection with a repair.
    /// Not for LOP, which has no repair (its trimmed discs leave holes:
    /// `asplat eval`'s LOP rows lost 1.0–2.9 dB on average), nor for planes,
    /// which leave a curved surface by their sagitta (the linear rows at
    /// s ≥ 0.75 lost 0.35–0.9 dB) while every hole-free and error-bound row
    /// of degree 2–4 gained 0.5–1.3 dB. `buf` is scratch for the mesh's
    /// index queries.
    pub(super) fn trimmed_radius(&self, s: &Splat, exact: bool, buf: &mut Vec<Neighbor>) -> f64 {
        use crate::pipeline::{OVERHANG_RINGS as RINGS, OVERHANG_SPOKES as SPOKES};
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
    /// than [`crate::pipeline::MESH_OVERHANG_SPACINGS`] plus 3σ.
    pub(super) fn stands_off(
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
                let tol = crate::pipeline::MESH_OVERHANG_SPACINGS * spacing + slack;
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
    pub(super) fn exact_surface(&self, repaired: bool) -> bool {
        repaired && self.cfg.degree >= 2 && self.surface.is_some()
    }
}
