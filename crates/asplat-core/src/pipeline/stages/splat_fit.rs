//! The splat at one point (paper §2.3.1): its support (adaptive where detail
//! needs it, wider for wide discs), plane, polynomial and colour.
use super::{Fit, FitScratch, SplatFit};
use crate::frame::Frame;
use crate::mls;
use crate::mls::PolyFit;
use crate::neighbors::Neighbor;
use crate::pipeline::{
    Selection, Stage, ADAPT_RESIDUAL, HALVING_GAIN, INTERIOR_CENTROID, NOISE_RESIDUAL,
};
use glam::DVec3;

impl Fit<'_> {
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
    pub(super) fn splat_neighbors(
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
    pub(super) fn splat_at(
        &self,
        i: usize,
        k_wide: usize,
        scratch: &mut FitScratch,
    ) -> Option<SplatFit> {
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
            let fixed = cfg.without.has(Stage::AdaptiveSupport);
            if cfg.degree < 2 || !detail || smaller >= k_try || fixed {
                break (frame, h, self.noise_degree(&frame, h, p, buf, fit));
            }
            above = Some((k_try, frame, h, fit, interior(&frame, p, buf)));
            k_try = smaller;
        };
        let color = self.color_at(p, h, nb, buf);
        Some(SplatFit {
            frame,
            h: h / wide,
            poly,
            color,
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
    pub(super) fn noise_like(&self, i: usize, above: f64, halved: f64) -> bool {
        let sigma = self.noise.max(self.local_noise[i] as f64);
        halved > HALVING_GAIN * above && above <= NOISE_RESIDUAL * sigma
    }

    /// The degree the noise allows on a point cloud (above 2): where a quadric over the same
    /// neighbours leaves no more than [`NOISE_RESIDUAL`] times the cloud's
    /// noise, the higher terms would only follow the noise (a scan's
    /// grain, as bumps between splats), so the quadric is kept, zero-padded
    /// to the file's degree. On clean data the noise estimate is the
    /// residual of 16-neighbour quadrics, far under what a quadric leaves
    /// over a splat's support, and the asked degree stays.
    pub(super) fn noise_degree(
        &self,
        frame: &Frame,
        h: f64,
        p: DVec3,
        buf: &[DVec3],
        fit: PolyFit,
    ) -> PolyFit {
        // a mesh's vertices are a surface: what the noise estimate sees
        // there is detail finer than 16 neighbours, not noise
        // (`docs/method.md`, *Lowered degree*)
        let off = self.cfg.without.has(Stage::LoweredDegree) || self.meshed;
        if fit.degree <= 2 || self.noise <= 0.0 || !fit.rms.is_finite() || off {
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
    /// [`crate::pipeline::SUPPORT_PER_COEFF`] neighbours per coefficient.
    pub(super) fn min_support(&self) -> usize {
        if self.error_floor {
            let c = crate::poly::num_coeffs(self.cfg.degree);
            self.cfg
                .k_normal
                .max(crate::pipeline::SUPPORT_PER_COEFF * c)
        } else {
            self.cfg.k_normal
        }
    }

    /// [`Fit::splat_at`], remembered while a budget search runs (the fit
    /// at a point depends on s only through its support `k_wide`, so the
    /// memo is keyed by both).
    pub(super) fn splat_at_memo(
        &self,
        i: usize,
        k_wide: usize,
        scratch: &mut FitScratch,
    ) -> Option<SplatFit> {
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

    /// The plane and h of the splat at i over `buf` (support `k_try`): the
    /// per-point plane where the neighbourhood is the same, else a new fit
    /// oriented like the per-point normal.
    pub(super) fn splat_plane(
        &self,
        i: usize,
        k_try: usize,
        buf: &[DVec3],
    ) -> Option<(Frame, f64)> {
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
    pub(super) fn color_at(&self, p: DVec3, h: f64, nb: &[Neighbor], buf: &[DVec3]) -> [u8; 3] {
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

    /// The support of a splat at quality s: k, times (s/[`FREE_REACH`])²
    /// past FREE_REACH ([`Fit::splat_at`]).
    pub(super) fn wide_support(&self, quality: f64) -> usize {
        let f = (quality / FREE_REACH).max(1.0).powi(2);
        (self.k_fit as f64 * f).round().min(u32::MAX as f64) as usize
    }
}

/// How far a disc may reach past its weights' scale h before the support
/// grows ([`Fit::splat_at`]).
pub(super) const FREE_REACH: f64 = 1.25;

/// Whether point p's neighbourhood `buf` surrounds it: the mean of the
/// neighbours' offsets in the tangent plane of `frame` lies within
/// [`INTERIOR_CENTROID`] of the neighbourhood's tangential radius (at an
/// open edge, half a disc of neighbours puts it at 4/(3π) ≈ 0.42). At
/// edges and thin tips a smaller support keeps the disc from standing
/// past the data whatever the residual says, so halving is kept there.
pub(super) fn interior(frame: &Frame, p: DVec3, buf: &[DVec3]) -> bool {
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
