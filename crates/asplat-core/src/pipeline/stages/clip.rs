//! Clip lines: a disc still standing past the data on one side is cut by a line
//! across that side.
use super::{Fit, WholeDisc};
use crate::neighbors::Neighbor;
use crate::poly;
use crate::splat::Splat;
use rayon::prelude::*;

impl Fit<'_> {
    /// Clip lines ([`crate::Clip`]; issue 11's "no overhang", beside the
    /// ring trim and the inset): after the trim, the repair and the global
    /// pass, a disc whose patch still stands off the data on one side
    /// (the ring trim's samples and test, [`Fit::stands_off`]) is cut by a
    /// line across that side. Its normal is the mean direction of the
    /// samples that stand off; it lies [`crate::pipeline::INSET_MARGIN`] local
    /// spacings past the farthest point the disc covers (in its cylinder
    /// and, with `exact`, within [`crate::pipeline::ON_PATCH_SPACINGS`] of its patch:
    /// the repair's coverage), so no point loses its cover. A disc stays
    /// whole where such a line would cut off no sample that stands off
    /// (off all round: a thin tip's disc, which the trim has shrunk).
    /// Returns how many were clipped.
    pub(super) fn clip_overhang(&self, splats: &mut [Splat], exact: bool) -> usize {
        let Some(mult) = self.cfg.overhang else {
            return 0;
        };
        splats
            .par_iter_mut()
            .map_init(
                || (Vec::new(), Vec::new(), Vec::new()),
                |(nb, buf, off), s| {
                    s.clip = self.clip_line(s, mult, exact, nb, buf, off);
                    s.clip.cuts() as usize
                },
            )
            .sum()
    }

    /// [`Fit::clip_overhang`]'s line for one disc (`nb`, `buf` and `off`
    /// are scratch).
    pub(super) fn clip_line(
        &self,
        s: &Splat,
        mult: f64,
        exact: bool,
        nb: &mut Vec<Neighbor>,
        buf: &mut Vec<Neighbor>,
        off: &mut Vec<(f64, f64)>,
    ) -> crate::Clip {
        use crate::pipeline::{OVERHANG_RINGS as RINGS, OVERHANG_SPOKES as SPOKES};
        let whole = WholeDisc::of(s, exact);
        if self
            .whole
            .lock()
            .expect("no panics while held")
            .contains(&whole)
        {
            return crate::Clip::NONE;
        }
        let m = self.cfg.degree;
        let r = s.radius as f64;
        off.clear();
        off.extend(
            crate::splat::ring_points(r, RINGS, SPOKES)
                .filter(|&(_, x, y)| self.stands_off(s.surface_point(m, x, y), mult, r, exact, buf))
                .map(|(_, x, y)| (x, y)),
        );
        let (su, sv) = off.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
            (a + x / x.hypot(*y), b + y / x.hypot(*y))
        });
        let len = su.hypot(sv);
        if off.is_empty() || len < f64::EPSILON {
            return crate::Clip::NONE;
        }
        let (wu, wv) = (su / len, sv / len);
        // the farthest point along w that the disc covers
        let frame = s.frame();
        let c = s.coeffs_f64();
        let slack = 3.0 * self.noise;
        self.index
            .within_into(s.origin, (r * std::f64::consts::SQRT_2) as f32, nb);
        let far = nb
            .iter()
            .filter_map(|q| {
                let j = q.index as usize;
                let l = s.in_cylinder(&frame, self.cloud.positions[j].as_dvec3())?;
                let on = crate::pipeline::ON_PATCH_SPACINGS * self.local_spacing(j) + slack;
                let near = !exact || (l.z - poly::eval(m, &c, l.x, l.y)).abs() <= on;
                near.then_some((l.x * wu + l.y * wv, j))
            })
            .fold(None, |a: Option<(f64, usize)>, x| match a {
                Some(a) if a.0 >= x.0 => Some(a),
                _ => Some(x),
            });
        let Some((b, at)) = far else {
            return crate::Clip::NONE;
        };
        let d = b + crate::pipeline::INSET_MARGIN * self.local_spacing(at);
        if d >= r || !off.iter().any(|(x, y)| x * wu + y * wv > d) {
            return crate::Clip::NONE;
        }
        crate::Clip {
            dir: [wu as f32, wv as f32],
            offset: (d / r) as f32,
        }
    }
}
