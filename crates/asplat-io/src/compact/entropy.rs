//! Layout 3 of the compact file: splats in Morton order, each attribute
//! coded as its residual from the splat before, through rANS with one
//! static model per channel ([`super::symbols`]).
//!
//! # Layout, version 3 (all numbers little endian)
//!
//! | bytes | what |
//! |---|---|
//! | 8 | magic `ASPLATZ\n` |
//! | 2 | version (3) |
//! | 1 | degree m (1–4) |
//! | 1 | flags: bit 0 colour |
//! | 4 | count N |
//! | 12 + 4 | position grid: `lo` (3 f32) and its step `δ` (f32) |
//! | 1 | normal bits b (octahedral, per axis) |
//! | 4 + 4 | steps of ln R and of ln (h / R) (f32) |
//! | 4 | tolerance ε (f32, model units) |
//! | 1 + 24 | source box present (u8), then lo and hi (6 f32) |
//! | 2 + 12 S | sensor count S (u16), then S positions (3 f32) |
//! | … | per channel: its symbol count A (u8), then A probabilities (LEB128, summing to 2^12) |
//! | 4 + 2 W | rANS words: count W (u32), then W u16 |
//! | 4 + B | raw bits: count B of bytes (u32), then B bytes |
//!
//! Per splat, in Morton order of its grid cell, residuals against the
//! splat before (the first against a flat patch through `lo`, facing +z;
//! [`super::predict`]), one channel each:
//! * the grid cell, 3 channels: `o = lo + q δ`; the two coordinates across
//!   the normal of the splat before against its cell, the third against
//!   the cell where its patch lies over them;
//! * the octahedral code, 2 channels (b bits per axis), against the code
//!   of the normal of the patch before at the decoded origin;
//! * `round(ln R / step)`, then `round(ln (h / R) / step)` (R decoded);
//! * each of the K coefficients as `q = round(d R / ε_j)`, d relative to
//!   the radius as in layout 2 (`c_ab = q ε_j / R^(a+b)`): the height it
//!   adds at the rim, in steps of ε_j (below), against zero (the splat
//!   before predicts no better: measured on the bunny);
//! * colour (flag bit 0): 3 channels, residuals modulo 256;
//! * clip: a flag channel, then, where set, the angle and offset codes
//!   (layout 2's) on two channels, each against zero.
//!
//! Coefficient j's step is ε over the RMS of its monomial on the unit disc
//! (so each moves the patch by the same RMS height, ε/√12, and the higher
//! terms, small over most of the disc, take coarser steps).
//!
//! As in layout 2, the tangent is not stored and the coefficients are
//! refitted in the decoded frame about the decoded origin, so δ and b move
//! the frame, not the surface, and ε alone bounds how far the patch moves
//! ([`patch_bound`]: half of the steps' sum, anywhere on the disc).
use super::header::{put_f32s, put_frame_and_sensors, read_frame_and_sensors, Fields};
use super::predict::{coefficients, oct_round, Before};
use super::quantise::{clip_of, frame_of, oct_decode, oct_quantise, oct_unq, quantise_clip, refit};
use super::symbols::{SymbolReader, SymbolWriter};
use super::MAGIC;
use asplat_core::poly::{self, exponents, num_coeffs, MAX_COEFFS};
use asplat_core::{Clip, Splat, SplatSet};
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// The layout this module writes.
pub const VERSION: u16 = 3;
const FLAG_COLOR: u8 = 1;

/// How finely layout 3 quantises: the error bound and the steps that
/// follow from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Precision {
    /// The tolerance ε in model units (each coefficient moves the patch by
    /// ε/√12 RMS; [`patch_bound`] at most); `None`: [`DEFAULT_TOLERANCE`]
    /// of the median radius (`tolerance_ratio`).
    pub tolerance: Option<f32>,
    /// ε over the median radius where `tolerance` is `None`.
    pub tolerance_ratio: f32,
    /// The position grid's step over the median radius.
    pub position: f32,
    /// Octahedral bits per axis of the normal.
    pub normal_bits: u32,
}

/// ε as a fraction of the median radius, by default.
pub const DEFAULT_TOLERANCE: f32 = 1.0 / 1024.0;

impl Default for Precision {
    fn default() -> Self {
        Precision {
            tolerance: None,
            tolerance_ratio: DEFAULT_TOLERANCE,
            position: 1.0 / 64.0,
            normal_bits: 8,
        }
    }
}

/// Steps of ln R and ln (h / R).
const LN_R_STEP: f32 = 1.0 / 128.0;
const LN_H_STEP: f32 = 1.0 / 32.0;

/// The channels of a file: position 3, normal 2, radius, h, K
/// coefficients, colour 3 (when present), clip flag, angle and offset.
fn channels(k: usize, color: bool) -> usize {
    3 + 2 + 2 + k + if color { 3 } else { 0 } + 3
}

/// A splat's codes in the file, before the residuals.
#[derive(Clone, Copy)]
struct Codes {
    q: [u32; 3],
    oct: (u32, u32),
    kr: i32,
    kh: i32,
    c: [i32; MAX_COEFFS],
    clip: Option<(u8, u8)>,
}

fn median_radius(set: &SplatSet) -> f32 {
    let mut r: Vec<f32> = set.splats.iter().map(|s| s.radius).collect();
    if r.is_empty() {
        return 1.0;
    }
    let mid = r.len() / 2;
    *r.select_nth_unstable_by(mid, f32::total_cmp).1
}

/// The RMS of u^a v^b over the unit disc: a coefficient's step is ε over
/// it, so that every coefficient moves the patch by the same RMS height
/// (the higher terms, small over most of the disc, get coarser steps).
fn monomial_rms(a: u32, b: u32) -> f64 {
    // (2n − 1)!!, with (−1)!! = 1
    let odd = |n: u32| (1..=n).map(|i| (2 * i - 1) as f64).product::<f64>();
    // the mean of cos^2a sin^2b over a turn, then of r^(2a+2b) over the disc
    let even = (1..=a + b).map(|i| (2 * i) as f64).product::<f64>();
    let angular = odd(a) * odd(b) / even;
    let radial = 2.0 / (2 * (a + b) + 2) as f64;
    (angular * radial).sqrt()
}

/// The steps of the K coefficients for tolerance ε.
fn coeff_steps(k: usize, eps: f64) -> [f64; MAX_COEFFS] {
    std::array::from_fn(|j| match j < k {
        true => {
            let (a, b) = exponents(j);
            eps / monomial_rms(a as u32, b as u32)
        }
        false => 1.0,
    })
}

/// The most the coefficients' rounding moves a patch of `degree` anywhere
/// on its disc at tolerance ε: half of each step (every monomial is at
/// most 1 on the unit disc).
pub fn patch_bound(degree: usize, tolerance: f64) -> f64 {
    let k = num_coeffs(degree);
    coeff_steps(k, tolerance)[..k].iter().sum::<f64>() / 2.0
}

/// A quantity's code on a grid of `step`, within i32.
fn code(x: f64, step: f64) -> i32 {
    (x / step).round().clamp(i32::MIN as f64, i32::MAX as f64) as i32
}

/// Encodes a splat set as a layout 3 compact file's bytes.
pub fn encode(set: &SplatSet, p: &Precision) -> Result<Vec<u8>, String> {
    let m = set.degree;
    if !(1..=poly::MAX_DEGREE).contains(&m) {
        return Err(format!("degree {m} is not 1 to 4"));
    }
    if !(1..=16).contains(&p.normal_bits) {
        return Err(format!("{} normal bits (1 to 16)", p.normal_bits));
    }
    let n = set.splats.len();
    if n > u32::MAX as usize {
        return Err("more than 2^32 splats".into());
    }
    let k = num_coeffs(m);
    let color = set.has_color;
    let r_med = median_radius(set);
    let eps = p.tolerance.unwrap_or(p.tolerance_ratio * r_med);
    if !(eps.is_finite() && eps > 0.0) {
        return Err(format!("tolerance {eps}: not a positive number"));
    }
    let (lo, hi) = set.bbox();
    // the grid's step, coarsened where the box would need over 30 bits
    let extent = (hi - lo).max_element().max(f32::MIN_POSITIVE);
    let delta = (p.position * r_med).max(extent / (1u32 << 30) as f32);
    let bits = 32 - ((extent / delta).ceil() as u32).leading_zeros();
    let nb = p.normal_bits;
    let steps = coeff_steps(k, eps as f64);
    let codes: Vec<(u64, Codes)> = set
        .splats
        .par_iter()
        .map(|s| {
            let q: [u32; 3] =
                std::array::from_fn(|i| ((s.origin[i] - lo[i]) / delta).round().max(0.0) as u32);
            let o = lo + Vec3::new(q[0] as f32, q[1] as f32, q[2] as f32) * delta;
            let oct = oct_quantise(s.normal, nb);
            let nq = oct_decode(Vec2::new(oct_unq(oct.0, nb), oct_unq(oct.1, nb)));
            let kr = code(
                s.radius.max(f32::MIN_POSITIVE).ln() as f64,
                LN_R_STEP as f64,
            );
            let r = (kr as f32 * LN_R_STEP).exp();
            let kh = code(
                (s.h / r).max(f32::MIN_POSITIVE).ln() as f64,
                LN_H_STEP as f64,
            );
            let frame = frame_of(o, nq);
            let d = refit(s, m, &frame, r as f64);
            let c = std::array::from_fn(|j| match j < k {
                true => code(d[j] * r as f64, steps[j]),
                false => 0,
            });
            let clip = quantise_clip(s, &frame, r as f64);
            let codes = Codes {
                q,
                oct,
                kr,
                kh,
                c,
                clip,
            };
            (super::morton::key(q, bits), codes)
        })
        .collect();
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.par_sort_by_key(|&i| codes[i as usize].0);
    let mut w = SymbolWriter::new(channels(k, color));
    let mut prev = Codes {
        q: [0; 3],
        oct: (0, 0),
        kr: 0,
        kh: 0,
        c: [0; MAX_COEFFS],
        clip: None,
    };
    let mut prev_color = [0u8; 3];
    let mut before = Before::first(lo);
    for &i in &order {
        let c = &codes[i as usize].1;
        let axis = before.axis();
        let [a0, a1] = others(axis);
        w.put(0, c.q[a0].wrapping_sub(prev.q[a0]) as i32);
        w.put(1, c.q[a1].wrapping_sub(prev.q[a1]) as i32);
        let origin = cell(lo, delta, c.q);
        w.put(
            2,
            c.q[axis].wrapping_sub(predicted_cell(&before, axis, lo, delta, c.q)) as i32,
        );
        let normal = oct_decode(Vec2::new(oct_unq(c.oct.0, nb), oct_unq(c.oct.1, nb)));
        let guess = oct_round(before.normal_at(origin.as_dvec3()), nb);
        w.put(3, c.oct.0 as i32 - guess.0 as i32);
        w.put(4, c.oct.1 as i32 - guess.1 as i32);
        w.put(5, c.kr.wrapping_sub(prev.kr));
        w.put(6, c.kh.wrapping_sub(prev.kh));
        for j in 0..k {
            w.put(7 + j, c.c[j]);
        }
        let mut ch = 7 + k;
        if color {
            let col = set.splats[i as usize].color;
            for (a, (&x, &y)) in col.iter().zip(&prev_color).enumerate() {
                w.put(ch + a, x.wrapping_sub(y) as i8 as i32);
            }
            prev_color = col;
            ch += 3;
        }
        w.put(ch, c.clip.is_some() as i32);
        if let Some((qa, qd)) = c.clip {
            w.put(ch + 1, qa as i32);
            w.put(ch + 2, qd as i32);
        }
        let r = (c.kr as f32 * LN_R_STEP).exp();
        let coeffs = coefficients(&c.c, &steps, r, m);
        before = Before::of(frame_of(origin, normal), r, m, coeffs);
        prev = Codes { clip: None, ..*c };
    }
    let (tables, words, raw) = w.finish()?;
    let mut out = Vec::with_capacity(tables.len() + 2 * words.len() + raw.len() + 200);
    out.extend_from_slice(MAGIC);
    out.extend(VERSION.to_le_bytes());
    out.push(m as u8);
    out.push(if color { FLAG_COLOR } else { 0 });
    out.extend((n as u32).to_le_bytes());
    put_f32s(&mut out, &[lo.x, lo.y, lo.z, delta]);
    out.push(nb as u8);
    put_f32s(&mut out, &[LN_R_STEP, LN_H_STEP, eps]);
    put_frame_and_sensors(&mut out, set);
    out.extend(tables);
    out.extend((words.len() as u32).to_le_bytes());
    for x in words {
        out.extend(x.to_le_bytes());
    }
    out.extend((raw.len() as u32).to_le_bytes());
    out.extend(raw);
    Ok(out)
}

/// The two axes besides `axis`.
fn others(axis: usize) -> [usize; 2] {
    [(axis + 1) % 3, (axis + 2) % 3]
}

/// The origin of grid cell `q`.
fn cell(lo: Vec3, delta: f32, q: [u32; 3]) -> Vec3 {
    lo + Vec3::new(q[0] as f32, q[1] as f32, q[2] as f32) * delta
}

/// The cell coordinate along `axis` that the patch before predicts for
/// the cell `q` (whose other two coordinates are known).
fn predicted_cell(before: &Before, axis: usize, lo: Vec3, delta: f32, q: [u32; 3]) -> u32 {
    let mut at = q;
    at[axis] = 0;
    let x = cell(lo, delta, at).as_dvec3();
    let t = (before.along(axis, x) - lo[axis] as f64) / delta as f64;
    t.round().clamp(0.0, u32::MAX as f64) as u32
}

/// A header step: finite and positive.
fn step(c: &mut Fields, what: &str) -> Result<f32, String> {
    let s = c.f32()?;
    if s > 0.0 {
        Ok(s)
    } else {
        Err(format!("{what} step {s} is not positive"))
    }
}

/// Decodes a layout 3 compact file's bytes.
pub fn decode(bytes: &[u8]) -> Result<SplatSet, String> {
    let mut c = Fields { b: bytes, at: 10 };
    let m = c.u8()? as usize;
    if !(1..=poly::MAX_DEGREE).contains(&m) {
        return Err(format!("degree {m} is not 1 to 4"));
    }
    let flags = c.u8()?;
    if flags & !FLAG_COLOR != 0 {
        return Err(format!("unknown flags {flags:#04x}"));
    }
    let color = flags & FLAG_COLOR != 0;
    let n = c.u32()? as usize;
    let lo = c.vec3()?;
    let delta = step(&mut c, "position")?;
    let nb = c.u8()? as u32;
    if !(1..=16).contains(&nb) {
        return Err(format!("{nb} normal bits (1 to 16)"));
    }
    let (ln_r, ln_h, eps) = (
        step(&mut c, "ln R")?,
        step(&mut c, "ln h")?,
        step(&mut c, "coefficient")?,
    );
    let (source_bbox, sensors) = read_frame_and_sensors(&mut c)?;
    let k = num_coeffs(m);
    let nch = channels(k, color);
    // the tables come before the streams: parsed into the reader below
    let tables_at = c.at;
    skip_tables(&mut c, nch)?;
    let nw = c.u32()? as usize;
    let words: Vec<u16> = c
        .take(nw.checked_mul(2).ok_or("too many rANS words")?)?
        .chunks_exact(2)
        .map(|b| u16::from_le_bytes([b[0], b[1]]))
        .collect();
    let nr = c.u32()? as usize;
    let raw = c.take(nr)?;
    if c.at != bytes.len() {
        return Err(format!("{} bytes after the raw bits", bytes.len() - c.at));
    }
    // a channel whose symbol never changes costs no bits, so a count is
    // bounded by the file's size alone: no real file takes under half a
    // bit a splat
    if n > 16 * bytes.len() {
        return Err(format!("{n} splats in {} bytes", bytes.len()));
    }
    let mut t = Fields {
        b: bytes,
        at: tables_at,
    };
    let mut r = SymbolReader::new(&mut t, nch, words, raw)?;
    let mut splats = Vec::with_capacity(n);
    let (mut q, mut oct, mut kr, mut kh) = ([0u32; 3], [0u32; 2], 0i32, 0i32);
    let mut cq = [0i32; MAX_COEFFS];
    let steps = coeff_steps(k, eps as f64);
    let mut col = [0u8; 3];
    let top = (1u32 << nb) - 1;
    let mut before = Before::first(lo);
    for i in 0..n {
        let axis = before.axis();
        let [a0, a1] = others(axis);
        q[a0] = q[a0].wrapping_add(r.get(0)? as u32);
        q[a1] = q[a1].wrapping_add(r.get(1)? as u32);
        q[axis] = predicted_cell(&before, axis, lo, delta, q).wrapping_add(r.get(2)? as u32);
        let origin = cell(lo, delta, q);
        let guess = oct_round(before.normal_at(origin.as_dvec3()), nb);
        for (a, (x, g)) in oct.iter_mut().zip([guess.0, guess.1]).enumerate() {
            *x = g.wrapping_add(r.get(3 + a)? as u32);
            if *x > top {
                return Err(format!("splat {i}: a normal code past {nb} bits"));
            }
        }
        kr = kr.wrapping_add(r.get(5)?);
        kh = kh.wrapping_add(r.get(6)?);
        let normal = oct_decode(Vec2::new(oct_unq(oct[0], nb), oct_unq(oct[1], nb)));
        let radius = (kr as f32 * ln_r).exp();
        let h = radius * (kh as f32 * ln_h).exp();
        for (j, x) in cq.iter_mut().enumerate().take(k) {
            *x = r.get(7 + j)?;
        }
        let c64 = coefficients(&cq, &steps, radius, m);
        let coeffs = c64.map(|x| x as f32);
        let mut ch = 7 + k;
        if color {
            for (a, x) in col.iter_mut().enumerate() {
                *x = x.wrapping_add(r.get(ch + a)? as u8);
            }
            ch += 3;
        }
        let clip = match r.get(ch)? {
            0 => Clip::NONE,
            1 => {
                let (qa, qd) = (r.get(ch + 1)?, r.get(ch + 2)?);
                if !(0..256).contains(&qa) || !(0..256).contains(&qd) {
                    return Err(format!("splat {i}: a clip code past 8 bits"));
                }
                clip_of(qa as u8, qd as u8)
            }
            f => return Err(format!("splat {i}: clip flag {f}")),
        };
        let frame = frame_of(origin, normal);
        let s = Splat {
            origin,
            normal,
            u: frame.u.as_vec3(),
            radius,
            h,
            coeffs,
            color: if color { col } else { [0; 3] },
            clip,
        };
        if let Some(msg) = crate::splatfile::validate(&s, k) {
            return Err(format!("splat {i} decodes to a bad splat: {msg}"));
        }
        before = Before::of(frame, radius, m, c64);
        splats.push(s);
    }
    if !r.done() {
        return Err("the streams hold more than the splats".into());
    }
    Ok(SplatSet {
        degree: m,
        splats,
        has_color: color,
        source_bbox,
        sensors,
    })
}

/// Steps over the channel tables (their contents are checked by the
/// reader).
fn skip_tables(c: &mut Fields, channels: usize) -> Result<(), String> {
    for _ in 0..channels {
        let a = c.u8()? as usize;
        for _ in 0..a {
            while c.u8()? & 0x80 != 0 {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monomial_rms_over_the_disc() {
        // 1 over the disc; u: E[r² cos²] = 1/4; u²: E[r⁴ cos⁴] = 1/8; uv: 1/24
        assert!((monomial_rms(0, 0) - 1.0).abs() < 1e-12);
        assert!((monomial_rms(1, 0) - 0.5).abs() < 1e-12);
        assert!((monomial_rms(2, 0) - (1.0f64 / 8.0).sqrt()).abs() < 1e-12);
        assert!((monomial_rms(1, 1) - (1.0f64 / 24.0).sqrt()).abs() < 1e-12);
    }
}
