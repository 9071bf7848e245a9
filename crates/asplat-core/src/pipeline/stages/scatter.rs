//! Scatter has no normal: the hole-free discard test waives its normal
//! condition at a point cloud's scatter.
use super::Fit;
use crate::pipeline::Stage;
use glam::Vec3;
use rayon::prelude::*;

impl Fit<'_> {
    /// The oriented normals, zero at the scatter points of a point cloud
    /// ([`crate::pipeline::SCATTER_NOISE`]), for the hole-free discard test and the
    /// global pass ([`Fit::prune_covered`]); a mesh's own.
    pub(super) fn discard_normals(&self) -> &[Vec3] {
        if self.meshed || self.cfg.without.has(Stage::Scatter) {
            return &self.frames.normals;
        }
        self.discard_normals.get_or_init(|| {
            let normals = &self.frames.normals;
            (0..normals.len())
                .into_par_iter()
                .map(|i| {
                    let ni = normals[i];
                    let noisy = self.local_noise.get(i).is_some_and(|&r| {
                        r as f64 > crate::pipeline::SCATTER_NOISE * self.local_spacing(i)
                    });
                    if !noisy {
                        return ni;
                    }
                    let (sum, n) = self.row(i).filter(|&j| j != i).fold((0.0, 0), |(s, n), j| {
                        (s + normals[j].dot(ni).abs() as f64, n + 1)
                    });
                    if n > 0 && sum < crate::pipeline::SCATTER_COHERENCE * n as f64 {
                        Vec3::ZERO
                    } else {
                        ni
                    }
                })
                .collect()
        })
    }
}
