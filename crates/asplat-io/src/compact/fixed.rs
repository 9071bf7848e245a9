//! Layouts 1 and 2 of the compact file: every splat quantised into a fixed
//! bit record, 24 bytes for a coloured quadric (the full file takes 71).
//!
//! # Layout, version 2 (all numbers little endian)
//!
//! | bytes | what |
//! |---|---|
//! | 8 | magic `ASPLATZ\n` |
//! | 2 | version (2; version 1, the same without the clip lines, is read too) |
//! | 1 | degree m (1–4) |
//! | 1 | flags: bit 0 colour, bit 1 body compressed with zstd |
//! | 4 | count N |
//! | 12 + 12 | position grid: `lo` (3 f32) and `step` (3 f32) |
//! | 4 + 4 | radius: `ln_lo`, `ln_step` (f32) |
//! | 4 + 4 | h / radius: `ln_lo`, `ln_step` (f32) |
//! | 4 K | coefficient scales s₀ … s_{K−1} (f32), K = (m+1)(m+2)/2 |
//! | 1 + 24 | source box present (u8), then lo and hi (6 f32) |
//! | 2 + 12 S | sensor count S (u16), then S positions (3 f32) |
//! | 4 | body length in bytes, as stored |
//! | … | body: N records (zstd-compressed when flag bit 1 is set) |
//! | 4 + 6 C | clip lines: count C (u32), then per clipped splat its index (u32), the line's angle θ (u8, θ = 2π q/256) and offset d (u8, d = q/256) |
//!
//! A record is `ceil(bits / 8)` bytes, its fields packed from the lowest
//! bit up, in this order:
//! * position: 3 × 16 bits, `o = lo + q · step` (a grid of 65,536 steps
//!   over the origins' box: within 1e-5 of its diagonal);
//! * normal: 2 × 12 bits, octahedral (Cigolle et al. 2014) over [−1, 1]²;
//! * radius: 12 bits, `R = exp(ln_lo + q · ln_step)`;
//! * h: 8 bits, `h = R · exp(ln_lo + q · ln_step)`;
//! * K coefficients, 12 bits each: a sign bit over 11 bits of `|q|`; the
//!   coefficient relative to the radius is `d = s · sign · (|q| / 2047)²`
//!   (square-law companding: fine steps near zero, where most are), and
//!   `c_ab = d / R^(a+b−1)`, the inverse of the scaling the renderer uses;
//! * colour: 3 × 8 bits, when flag bit 0 is set.
//!
//! A clipped splat ([`asplat_core::Clip`]) keeps a·u + b·v ≤ d·R in the
//! decoded frame, (a, b) = (cos θ, sin θ): the encoder re-expresses the line
//! in that frame about the decoded origin and rounds d up (the clipped edge
//! may stand out by R/256, never into the data).
//!
//! The tangent u is not stored: it is [`Frame::from_normal`]'s for the
//! decoded normal, and the coefficients are refitted (least squares on 37 samples
//! of the original patch) in that frame about the decoded origin, so the
//! quantised position, normal and tangent move the frame, not the surface.
//! Quadrics: 48 + 24 + 12 + 8 + 72 + 24 = 188 bits, 24 bytes.
use super::header::{put_f32s, put_frame_and_sensors, read_frame_and_sensors, Fields};
use super::quantise::{
    clip_of, frame_of, oct_decode, oct_quantise, oct_unq, quantise_clip, refit, Range,
};
use super::MAGIC;
use asplat_core::poly::{self, exponents, num_coeffs, MAX_COEFFS};
use asplat_core::{Splat, SplatSet};
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::io::Read;

/// The newest fixed-record layout.
pub const VERSION: u16 = 2;
const FLAG_COLOR: u8 = 1;
const FLAG_ZSTD: u8 = 2;
const COEFF_BITS: u32 = 12;
const COEFF_MAX: f64 = ((1 << (COEFF_BITS - 1)) - 1) as f64;
const OCT_BITS: u32 = 12;

/// Bits of one record.
pub fn record_bits(degree: usize, color: bool) -> usize {
    48 + 24 + 12 + 8 + COEFF_BITS as usize * num_coeffs(degree) + if color { 24 } else { 0 }
}

/// Bytes of one record.
pub fn record_bytes(degree: usize, color: bool) -> usize {
    record_bits(degree, color).div_ceil(8)
}

/// Bytes of one clip line's record: the splat's index, angle and offset.
pub const CLIP_RECORD_BYTES: usize = 6;

/// Packs fields from the lowest bit up.
struct BitWriter<'a> {
    out: &'a mut [u8],
    bit: usize,
}

impl BitWriter<'_> {
    /// Writes the low `bits` bits of `v` (at most 32), least significant
    /// first, a byte's worth at a time.
    fn put(&mut self, v: u32, bits: u32) {
        let mut v = v as u64 & ((1u64 << bits) - 1);
        let mut left = bits as usize;
        while left > 0 {
            let (byte, off) = (self.bit / 8, self.bit % 8);
            let take = (8 - off).min(left);
            self.out[byte] |= ((v & ((1 << take) - 1)) << off) as u8;
            v >>= take;
            self.bit += take;
            left -= take;
        }
    }
}

struct BitReader<'a> {
    data: &'a [u8],
    bit: usize,
}

impl BitReader<'_> {
    /// Reads `bits` bits (at most 32), least significant first, a byte's
    /// worth at a time.
    fn get(&mut self, bits: u32) -> u32 {
        let mut v = 0u64;
        let mut got = 0;
        while got < bits as usize {
            let (byte, off) = (self.bit / 8, self.bit % 8);
            let take = (8 - off).min(bits as usize - got);
            let part = (self.data[byte] >> off) as u64 & ((1 << take) - 1);
            v |= part << got;
            self.bit += take;
            got += take;
        }
        v as u32
    }
}

/// A splat's codes before its record is written: position, normal and
/// radius codes, the coefficients refitted in the decoded frame, the clip
/// line's codes.
struct Pre {
    q: [u32; 3],
    oct: (u32, u32),
    qr: u32,
    d: [f64; MAX_COEFFS],
    clip: Option<(u8, u8)>,
}

/// A coefficient's code: sign and square-law magnitude against `scale`.
fn coeff_code(d: f64, scale: f64) -> u32 {
    let t = if scale > 0.0 {
        (d.abs() / scale).sqrt()
    } else {
        0.0
    };
    let mag = (t * COEFF_MAX).round().min(COEFF_MAX) as u32;
    let sign = (d < 0.0 && mag > 0) as u32;
    mag | sign << (COEFF_BITS - 1)
}

/// Coefficient `j` from its code `v` against `scale`, about a disc of
/// radius `r` (the inverse of [`coeff_code`], relative to the radius).
fn coeff_value(v: u32, scale: f64, r: f64, j: usize) -> f32 {
    let t = (v & ((1 << (COEFF_BITS - 1)) - 1)) as f64 / COEFF_MAX;
    let sign = if v >> (COEFF_BITS - 1) == 1 {
        -1.0
    } else {
        1.0
    };
    let d = sign * scale * t * t;
    let (a, b) = exponents(j);
    (d / r.powi(a as i32 + b as i32 - 1)) as f32
}

/// Encodes a splat set as a layout 2 compact file's bytes.
pub fn encode(set: &SplatSet, zstd: bool) -> std::result::Result<Vec<u8>, String> {
    let m = set.degree;
    if !(1..=poly::MAX_DEGREE).contains(&m) {
        return Err(format!("degree {m} is not 1 to 4"));
    }
    let k = num_coeffs(m);
    let n = set.splats.len();
    if n > u32::MAX as usize {
        return Err("more than 2^32 splats".into());
    }
    let (lo, hi) = set.bbox();
    let grid: [Range; 3] = std::array::from_fn(|i| Range::over(lo[i], hi[i], 16));
    let ln_r = |s: &Splat| s.radius.max(f32::MIN_POSITIVE).ln();
    let ln_h = |s: &Splat| (s.h / s.radius).max(f32::MIN_POSITIVE).ln();
    let span = |f: &dyn Fn(&Splat) -> f32| {
        set.splats
            .iter()
            .map(f)
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            })
    };
    let (r_lo, r_hi) = if n == 0 { (0.0, 0.0) } else { span(&ln_r) };
    let (h_lo, h_hi) = if n == 0 { (0.0, 0.0) } else { span(&ln_h) };
    let rad = Range::over(r_lo, r_hi, 12);
    let hr = Range::over(h_lo, h_hi, 8);
    // first pass: decoded position, normal, radius; coefficients refitted
    // and the clip line re-expressed in the decoded frame
    let pre: Vec<Pre> = set
        .splats
        .par_iter()
        .map(|s| {
            let q = std::array::from_fn(|i| grid[i].q(s.origin[i], 16));
            let o = Vec3::new(grid[0].at(q[0]), grid[1].at(q[1]), grid[2].at(q[2]));
            let oct = oct_quantise(s.normal, OCT_BITS);
            let nq = oct_decode(Vec2::new(
                oct_unq(oct.0, OCT_BITS),
                oct_unq(oct.1, OCT_BITS),
            ));
            let qr = rad.q(ln_r(s), 12);
            let r = rad.at(qr).exp() as f64;
            let frame = frame_of(o, nq);
            Pre {
                q,
                oct,
                qr,
                d: refit(s, m, &frame, r),
                clip: quantise_clip(s, &frame, r),
            }
        })
        .collect();
    let mut scales = [0.0f32; MAX_COEFFS];
    for p in &pre {
        for i in 0..k {
            scales[i] = scales[i].max(p.d[i].abs() as f32);
        }
    }
    let color = set.has_color;
    let rb = record_bytes(m, color);
    let mut body = vec![0u8; rb * n];
    for ((p, s), rec) in pre.iter().zip(&set.splats).zip(body.chunks_exact_mut(rb)) {
        let mut w = BitWriter { out: rec, bit: 0 };
        for q in p.q {
            w.put(q, 16);
        }
        w.put(p.oct.0, 12);
        w.put(p.oct.1, 12);
        w.put(p.qr, 12);
        w.put(hr.q(ln_h(s), 8), 8);
        for i in 0..k {
            w.put(coeff_code(p.d[i], scales[i] as f64), COEFF_BITS);
        }
        if color {
            for c in s.color {
                w.put(c as u32, 8);
            }
        }
    }
    let body = if zstd {
        zstd::bulk::compress(&body, 19).map_err(|e| format!("zstd: {e}"))?
    } else {
        body
    };
    let clips: Vec<(u32, u8, u8)> = pre
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.clip.map(|(a, d)| (i as u32, a, d)))
        .collect();
    let mut out = Vec::with_capacity(body.len() + 200);
    out.extend_from_slice(MAGIC);
    out.extend(VERSION.to_le_bytes());
    out.push(m as u8);
    out.push(if color { FLAG_COLOR } else { 0 } | if zstd { FLAG_ZSTD } else { 0 });
    out.extend((n as u32).to_le_bytes());
    put_f32s(&mut out, &[lo.x, lo.y, lo.z]);
    put_f32s(&mut out, &[grid[0].step, grid[1].step, grid[2].step]);
    put_f32s(&mut out, &[rad.lo, rad.step, hr.lo, hr.step]);
    put_f32s(&mut out, &scales[..k]);
    put_frame_and_sensors(&mut out, set);
    out.extend((body.len() as u32).to_le_bytes());
    out.extend(body);
    out.extend((clips.len() as u32).to_le_bytes());
    for (i, a, d) in clips {
        out.extend(i.to_le_bytes());
        out.extend([a, d]);
    }
    Ok(out)
}

/// Decodes a layout 1 or 2 compact file's bytes.
pub fn decode(bytes: &[u8]) -> std::result::Result<SplatSet, String> {
    let mut c = Fields { b: bytes, at: 0 };
    if c.take(8)? != MAGIC {
        return Err("not a compact splat file (no ASPLATZ magic)".into());
    }
    let version = c.u16()?;
    if !(1..=VERSION).contains(&version) {
        return Err(format!(
            "compact splat file version {version}; this asplat reads 1 to {VERSION}"
        ));
    }
    let m = c.u8()? as usize;
    if !(1..=poly::MAX_DEGREE).contains(&m) {
        return Err(format!("degree {m} is not 1 to 4"));
    }
    let flags = c.u8()?;
    if flags & !(FLAG_COLOR | FLAG_ZSTD) != 0 {
        return Err(format!("unknown flags {flags:#04x}"));
    }
    let color = flags & FLAG_COLOR != 0;
    let n = c.u32()? as usize;
    let lo = c.vec3()?;
    let step = c.vec3()?;
    let rad = Range {
        lo: c.f32()?,
        step: c.f32()?,
    };
    let hr = Range {
        lo: c.f32()?,
        step: c.f32()?,
    };
    if step.min_element() < 0.0 || rad.step < 0.0 || hr.step < 0.0 {
        return Err("a negative quantisation step".into());
    }
    let k = num_coeffs(m);
    let mut scales = [0.0f64; MAX_COEFFS];
    for s in scales.iter_mut().take(k) {
        *s = c.f32()? as f64;
    }
    let (source_bbox, sensors) = read_frame_and_sensors(&mut c)?;
    let stored = c.u32()? as usize;
    let body = c.take(stored)?;
    let clips = if version >= 2 {
        read_clips(&mut c, n)?
    } else {
        Vec::new()
    };
    if c.at != bytes.len() {
        return Err(format!("{} bytes after the body", bytes.len() - c.at));
    }
    let rb = record_bytes(m, color);
    let want = n.checked_mul(rb).ok_or("splat count too large")?;
    let body = inflate(body, flags & FLAG_ZSTD != 0, want)?;
    if body.len() != want {
        return Err(format!(
            "body holds {} bytes; {n} splats of {rb} bytes need {want}",
            body.len()
        ));
    }
    let mut splats = Vec::with_capacity(n);
    let mut next_clip = 0;
    for (i, rec) in body.chunks_exact(rb).enumerate() {
        let mut r = BitReader { data: rec, bit: 0 };
        let q = [r.get(16), r.get(16), r.get(16)];
        let origin = lo + Vec3::new(q[0] as f32, q[1] as f32, q[2] as f32) * step;
        let (ox, oy) = (r.get(12), r.get(12));
        let normal = oct_decode(Vec2::new(oct_unq(ox, OCT_BITS), oct_unq(oy, OCT_BITS)));
        let radius = rad.at(r.get(12)).exp();
        let h = radius * hr.at(r.get(8)).exp();
        let mut coeffs = [0.0f32; MAX_COEFFS];
        for j in 0..k {
            coeffs[j] = coeff_value(r.get(COEFF_BITS), scales[j], radius as f64, j);
        }
        let col = if color {
            [r.get(8) as u8, r.get(8) as u8, r.get(8) as u8]
        } else {
            [0; 3]
        };
        let s = Splat {
            origin,
            normal,
            u: frame_of(origin, normal).u.as_vec3(),
            radius,
            h,
            coeffs,
            color: col,
            clip: asplat_core::Clip::NONE,
        };
        let s = match clips.get(next_clip) {
            Some(&(j, qa, qd)) if j as usize == i => {
                next_clip += 1;
                Splat {
                    clip: clip_of(qa, qd),
                    ..s
                }
            }
            _ => s,
        };
        if let Some(m) = crate::splatfile::validate(&s, k) {
            return Err(format!("splat {i} decodes to a bad splat: {m}"));
        }
        splats.push(s);
    }
    Ok(SplatSet {
        degree: m,
        splats,
        has_color: color,
        source_bbox,
        sensors,
    })
}

/// The clip lines after the records (layout 2): a count, then per line
/// the splat's index (increasing, below `n`), angle and offset codes.
fn read_clips(c: &mut Fields, n: usize) -> std::result::Result<Vec<(u32, u8, u8)>, String> {
    let nc = c.u32()? as usize;
    if nc > n {
        return Err(format!("{nc} clip lines for {n} splats"));
    }
    // each line takes 6 bytes: a count the file cannot hold is refused
    // before anything is allocated for it
    if nc > (c.b.len() - c.at) / 6 {
        return Err(format!("{nc} clip lines, but the file ends before them"));
    }
    let mut clips: Vec<(u32, u8, u8)> = Vec::with_capacity(nc);
    for _ in 0..nc {
        let i = c.u32()?;
        let q = c.take(2)?;
        if i as usize >= n || clips.last().is_some_and(|&(j, _, _)| j >= i) {
            return Err(format!("clip line for splat {i}: out of range or order"));
        }
        clips.push((i, q[0], q[1]));
    }
    Ok(clips)
}

/// The records' bytes: the body itself, or inflated from zstd (`want`
/// bytes expected).
fn inflate(
    body: &[u8],
    zstd: bool,
    want: usize,
) -> std::result::Result<std::borrow::Cow<'_, [u8]>, String> {
    if zstd {
        // streamed: memory grows with what the data holds, never past what
        // the header's count asks for (plus one byte, to see a longer body)
        let mut raw = Vec::new();
        zstd::stream::read::Decoder::new(body)
            .and_then(|d| d.take(want as u64 + 1).read_to_end(&mut raw))
            .map_err(|e| format!("zstd body: {e}"))?;
        Ok(std::borrow::Cow::Owned(raw))
    } else {
        Ok(std::borrow::Cow::Borrowed(body))
    }
}
