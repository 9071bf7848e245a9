//! One band of 16 rows, traced by one thread (paper §3–4, SPEC §5): pass 1
//! intersects the band's splats and keeps, per pixel, the nearest hit
//! depth pushed back by δ; pass 2 accumulates (αC, α) and α·n over the hits
//! no farther than that, α = exp(−ρ²/σ²); the final pass normalises and
//! lights the blended normal once per pixel. Both passes share one
//! intersection per (pixel, splat): pass 1 records the hits, pass 2 reads
//! them back.
use super::scalar::{intersect_local_before, LocalHit};
use super::setup::{row_span, Prep};
use super::simd::{cubic8, cylinder_mask, quadric8};
use crate::camera::{shade, Camera};
use crate::ray_poly::patch_grad;
use crate::scene::{PackedScene, PackedSplat};
use glam::Vec3;

/// Band height (rows) of the parallel work split.
pub const BAND: usize = 16;

/// One hit recorded in pass 1.
#[derive(Debug, Clone, Copy)]
struct Hit {
    pix: u32,
    splat: u32,
    t: f32,
    rho2: f32,
    gu: f32,
    gv: f32,
}

/// A band's scratch memory, kept between frames.
#[derive(Default)]
pub(super) struct BandWork {
    hits: Vec<Hit>,
    zbuf: Vec<f32>,
    accum: Vec<[f32; 4]>,
    nacc: Vec<Vec3>,
    /// columns drawn in the last frame (to clear), empty when (1, 0)
    pub prev_cols: (usize, usize),
    pub tests: u64,
    pub nhits: u64,
}

/// The rows of the output image a band writes.
pub(super) struct BandRows<'a> {
    pub rgb: &'a mut [u8],
    pub depth: &'a mut [f32],
    pub normal: &'a mut [Vec3],
}

/// What every band of a frame reads.
pub(super) struct FrameInputs<'a> {
    pub cam: &'a Camera,
    pub scene: &'a PackedScene,
    pub prep: &'a [Prep],
    pub delta: f32,
    pub inv_s2: f32,
    pub blend: bool,
    pub base: Vec3,
}

impl BandWork {
    /// An empty band (nothing drawn last frame).
    pub fn fresh() -> Self {
        Self {
            prev_cols: (1, 0),
            ..Self::default()
        }
    }

    /// Traces band `band` (its splats `bin`, front to back) into `out`.
    pub fn trace(&mut self, f: &FrameInputs, band: usize, bin: &[u32], mut out: BandRows) {
        let w = f.cam.width as usize;
        let rows = out.depth.len() / w;
        // only the columns some splat of this band can reach are touched:
        // cost follows the splats' footprints, not the window
        let (mut cx0, mut cx1) = (usize::MAX, 0usize);
        for &si in bin {
            let pr = &f.prep[si as usize];
            cx0 = cx0.min(pr.x0 as usize);
            cx1 = cx1.max(pr.x1 as usize);
        }
        self.reset(w, rows, (cx0, cx1), &mut out);
        let y_base = band * BAND;
        for &si in bin {
            self.pass1_splat(f, si, y_base, rows);
        }
        self.nhits = self.hits.len() as u64;
        self.pass2(f, out.depth);
        self.resolve(f, y_base, rows, (cx0, cx1), &mut out);
    }

    /// Clears what the last frame drew here, and the scratch over the
    /// columns `cols` this frame touches.
    fn reset(&mut self, w: usize, rows: usize, cols: (usize, usize), out: &mut BandRows) {
        let (px0, px1) = self.prev_cols;
        self.prev_cols = cols;
        if px0 <= px1 {
            for y in 0..rows {
                for x in px0..=px1.min(w - 1) {
                    let p = y * w + x;
                    out.rgb[3 * p..3 * p + 3].copy_from_slice(&[0, 0, 0]);
                    out.depth[p] = f32::INFINITY;
                    out.normal[p] = Vec3::ZERO;
                }
            }
        }
        let npix = rows * w;
        self.hits.clear();
        self.zbuf.resize(npix, f32::INFINITY);
        self.accum.resize(npix, [0.0; 4]);
        self.nacc.resize(npix, Vec3::ZERO);
        let (cx0, cx1) = cols;
        if cx0 <= cx1 {
            for y in 0..rows {
                let r = y * w + cx0..=y * w + cx1;
                self.zbuf[r.clone()].fill(f32::INFINITY);
                self.accum[r.clone()].fill([0.0; 4]);
                self.nacc[r].fill(Vec3::ZERO);
            }
        }
        self.tests = 0;
        self.nhits = 0;
    }

    /// Pass 1 for splat `si`: intersect its rows of the band, record the
    /// hits, keep the offset depth.
    fn pass1_splat(&mut self, f: &FrameInputs, si: u32, y_base: usize, rows: usize) {
        let w = f.cam.width as usize;
        let pr = &f.prep[si as usize];
        let s = &f.scene.splats[si as usize];
        let y0 = (pr.y0 as usize).max(y_base);
        let y1 = (pr.y1 as usize).min(y_base + rows - 1);
        for y in y0..=y1 {
            let dy = pr.d00 + pr.dy * y as f32;
            let Some((x0, x1)) = row_span(pr, dy) else {
                continue;
            };
            let row_pix = (y - y_base) * w;
            let mut x = x0;
            while x <= x1 {
                let lanes = (x1 + 1 - x).min(8);
                self.tests += lanes as u64;
                self.pass1_lanes(f, si, s, pr, dy, x, lanes, row_pix);
                x += 8;
            }
        }
    }

    /// Pass 1 for eight pixels x .. x+7 of a row (local ray `dy + x · dx`):
    /// the SIMD kernels settle what they can (exact quadrics; cubics where
    /// a hit or a miss is proved); the rest go one by one through the exact
    /// path after the SIMD cylinder/slab pre-test.
    #[inline]
    fn pass1_lanes(
        &mut self,
        f: &FrameInputs,
        si: u32,
        s: &PackedSplat,
        pr: &Prep,
        dy: Vec3,
        x: usize,
        lanes: usize,
        row_pix: usize,
    ) {
        let m = f.scene.degree;
        let live = (1u32 << lanes) - 1;
        // a clipped disc (a few at open rims) takes the exact path, which
        // skips a root beyond its clip line as one outside the disc
        let (fast, slow, res) = if s.clipped() {
            (
                0,
                cylinder_mask(pr, s.hb, dy, x as f32) & live,
                [[0.0f32; 8]; 3],
            )
        } else if m <= 3 {
            let mut tmax = [f32::INFINITY; 8];
            tmax[..lanes].copy_from_slice(&self.zbuf[row_pix + x..row_pix + x + lanes]);
            if m <= 2 {
                let (hit, unsure, r) = quadric8(&s.c, pr.o, dy, pr.dx, x as f32, &tmax);
                (hit & live, unsure & live, r)
            } else {
                let (hit, open, r) = cubic8(&s.c, pr.o, dy, pr.dx, x as f32, &tmax);
                let open = open & live;
                let slow = if open != 0 {
                    cylinder_mask(pr, s.hb, dy, x as f32) & open
                } else {
                    0
                };
                (hit & live, slow, r)
            }
        } else {
            (
                0,
                cylinder_mask(pr, s.hb, dy, x as f32) & live,
                [[0.0f32; 8]; 3],
            )
        };
        let mut bits = fast | slow;
        while bits != 0 {
            let l = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let pix = row_pix + x + l;
            let hit = if fast & (1 << l) != 0 {
                let (u, v) = (res[1][l], res[2][l]);
                let (gu, gv) = patch_grad(m, &s.c, u, v);
                LocalHit {
                    t: res[0][l],
                    u,
                    v,
                    gu,
                    gv,
                }
            } else {
                let d = dy + pr.dx * (x + l) as f32;
                let tmax = self.zbuf[pix];
                match intersect_local_before(m, &s.c, s.hb, pr.o, d, pr.cyl_c, tmax, &s.clip) {
                    Some(h) => h,
                    None => continue,
                }
            };
            self.record(f, si, pix, &hit);
        }
    }

    /// Keeps a pass-1 hit: the pushed-back depth (the hit's own depth
    /// without blending) and the hit for pass 2.
    #[inline]
    fn record(&mut self, f: &FrameInputs, si: u32, pix: usize, hit: &LocalHit) {
        let zb = &mut self.zbuf[pix];
        if f.blend {
            let z = hit.t * (1.0 + f.delta);
            if z < *zb {
                *zb = z;
            }
        } else if hit.t < *zb {
            *zb = hit.t;
        }
        self.hits.push(Hit {
            pix: pix as u32,
            splat: si,
            t: hit.t,
            rho2: hit.u * hit.u + hit.v * hit.v,
            gu: hit.gu,
            gv: hit.gv,
        });
    }

    /// Pass 2: accumulate (αC, α) and α·n of the hits near the front.
    fn pass2(&mut self, f: &FrameInputs, depth: &mut [f32]) {
        let has_color = f.scene.has_color;
        for hit in &self.hits {
            let p = hit.pix as usize;
            let zb = self.zbuf[p];
            let keep = if f.blend { hit.t <= zb } else { hit.t == zb };
            if !keep {
                continue;
            }
            let s = &f.scene.splats[hit.splat as usize];
            let nrm = (s.n - s.u * hit.gu - s.v * hit.gv).normalize_or_zero();
            let col = if has_color { s.color } else { f.base };
            let alpha = if f.blend {
                asplat_core::math::exp_neg_f32(-hit.rho2 * f.inv_s2)
            } else {
                1.0
            };
            let acc = &mut self.accum[p];
            acc[0] += alpha * col.x;
            acc[1] += alpha * col.y;
            acc[2] += alpha * col.z;
            acc[3] += alpha;
            self.nacc[p] += nrm * alpha;
            if hit.t < depth[p] {
                depth[p] = hit.t;
            }
        }
    }

    /// The final pass: normalise, light, write bytes and normals.
    fn resolve(
        &self,
        f: &FrameInputs,
        y_base: usize,
        rows: usize,
        cols: (usize, usize),
        out: &mut BandRows,
    ) {
        let w = f.cam.width as usize;
        let (cx0, cx1) = cols;
        if cx0 > cx1 {
            return;
        }
        for y in 0..rows {
            for xx in cx0..=cx1 {
                let p = y * w + xx;
                let a = self.accum[p];
                if !(out.depth[p].is_finite() && a[3] > 0.0) {
                    continue;
                }
                let view = f.cam.ray_dir(xx as f32, (y_base + y) as f32).normalize();
                let mut nrm = self.nacc[p].normalize_or_zero();
                if nrm.dot(view) > 0.0 {
                    nrm = -nrm;
                }
                out.normal[p] = nrm;
                let col = shade(Vec3::new(a[0], a[1], a[2]) / a[3], nrm, view);
                crate::image::write_rgb8(&mut out.rgb[3 * p..3 * p + 3], col);
            }
        }
    }
}
