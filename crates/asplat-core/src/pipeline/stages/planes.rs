//! Stage 2, the planes (paper §2.3.1): the MLS plane and h at every point, the
//! noise level, their orientation and the local spacing.
use super::Fit;
use crate::error::CoreError;
use crate::mls;
use crate::orient::orient_normals_with;
use crate::pipeline::{PointFrames, Progress, Selection};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::time::Instant;

impl Fit<'_> {
    /// Whether a stage after the planes reads the noise level: every
    /// selection but `--all`, which reads it only to halve a support (one
    /// above k_normal), to lower a cubic or quartic, or in the robust fit.
    /// Without, the per-point MLS (`--all --degree 2 --k 16`) is one
    /// quadric per point, as PCL's is, not two.
    fn uses_noise(&self) -> bool {
        self.cfg.selection != Selection::All
            || self.cfg.robust
            || self.cfg.degree > 2
            || self.k_fit > self.min_support()
    }

    /// Stage 2: the MLS plane and h at every point, their consistent
    /// orientation, and the spacing.
    pub fn planes(&mut self, progress: &dyn Progress) -> Result<(), CoreError> {
        let t1 = Instant::now();
        let n = self.cloud.len();
        progress.start("planes", n as u64);
        let pos = &self.cloud.positions;
        let noise = self.uses_noise();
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
                        let rms = match noise {
                            true => mls::fit_poly_with(&pl.frame, pl.h, p, buf, 2, true).rms as f32,
                            false => f32::NAN,
                        };
                        (n.as_vec3(), n.dot(p - o) as f32, pl.h as f32, rms)
                    }
                    None => (Vec3::ZERO, 0.0, 0.0, f32::NAN),
                }
            })
            .collect();
        // empty where nothing reads it
        self.local_noise = match noise {
            true => (0..n)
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
                .collect(),
            false => Vec::new(),
        };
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
            let hint = crate::pipeline::orient_hint::hints(&self.cloud, self.cfg.orientation);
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
    pub(super) fn measure_spacing(&mut self) {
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
    pub(super) fn local_spacing(&self, i: usize) -> f64 {
        self.spacing_at[i]
    }
}
