//! The radius guard (h bounded by the neighbours' median h before the selection) and the radius clamp (a disc bounded by its neighbours' median radius after it).
use super::*;

impl Fit<'_> {
    /// The radius guard's factor at point i (1 where it does not act): its
    /// own h over [`crate::pipeline::RADIUS_GUARD`] times the median h of its
    /// neighbours, when that exceeds one.
    pub(super) fn radius_guard(&self, i: usize) -> f64 {
        let Some(g) = self.cfg.radius_guard else {
            return 1.0;
        };
        let hi = self.frames.h[i] as f64;
        if hi <= 0.0 {
            return 1.0;
        }
        // taken for every point before the selection (`drop_neighbor_table`)
        let med = self.neighbor_h[i];
        if med.is_nan() {
            return 1.0;
        }
        let bound = g * med as f64;
        if hi > bound {
            bound / hi
        } else {
            1.0
        }
    }

    /// The median h of point i's neighbours (itself left out, degenerate
    /// ones too), NaN where there is none.
    pub(super) fn median_neighbor_h(&self, i: usize) -> f32 {
        // on the stack (a row holds at most k_normal + 1)
        let mut buf = [0.0f32; 64];
        let mut len = 0;
        for j in self.row(i).filter(|&j| j != i) {
            let h = self.frames.h[j];
            if h > 0.0 && len < buf.len() {
                buf[len] = h;
                len += 1;
            }
        }
        if len == 0 {
            return f32::NAN;
        }
        let hs = &mut buf[..len];
        let mid = len / 2;
        *hs.select_nth_unstable_by(mid, f32::total_cmp).1
    }
}

/// The radius clamp: no disc's radius above `limit` times the median
/// radius of its 8 nearest splats (by origin), so no splat stands far
/// bigger than its surroundings; returns how many were clamped.
pub(super) fn clamp_to_neighbours(splats: &mut [Splat], limit: f64) -> usize {
    if splats.len() < 9 {
        return 0;
    }
    let medians = crate::metrics::neighbour_median_radius(splats);
    let mut n = 0;
    for (s, med) in splats.iter_mut().zip(medians) {
        let cap = limit as f32 * med;
        if s.radius > cap {
            s.radius = cap;
            n += 1;
        }
    }
    n
}
