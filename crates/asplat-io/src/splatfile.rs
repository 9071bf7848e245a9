//! The algebraic splat file: a binary little-endian PLY with one element
//! `splat`, so any PLY reader opens it and viewers show the centres as
//! oriented points.
//!
//! ```text
//! ply
//! format binary_little_endian 1.0
//! comment asplat splat file version 1
//! comment asplat degree 2
//! comment asplat coefficients c0..c5 multiply 1 u v u^2 uv v^2 ...
//! element splat N
//! property float x | y | z          origin o
//! property float nx | ny | nz       normal n
//! property float ux | uy | uz       tangent u (v = n x u)
//! property float radius             disc radius R
//! property float h                  local feature size
//! property float c0 ... c{K-1}      g(u,v) coefficients, K = 3, 6, 10, 15
//! property uchar red | green | blue (only when the input had colours)
//! element clip C                     (only when a disc is clipped)
//! property uint splat                the clipped splat's index
//! property float a | b | d           its clip line
//! end_header
//! ```
//! The patch is n = g(u, v) in the frame (o, u, v, n), for u² + v² ≤ R², in
//! model units; coefficient order as in [`asplat_core::poly`]. A splat
//! named by a `clip` record keeps only a·u + b·v ≤ d·R of its disc
//! ([`asplat_core::Clip`]: (a, b) a unit vector, d < 1); a reader that does
//! not know the element draws the whole discs.
use crate::atomic::write_atomic;
use crate::error::{IoError, Result};
use crate::ply::{self, BodyReader, Element, Header};
use asplat_core::poly::{exponents, num_coeffs, MAX_COEFFS};
use asplat_core::{Splat, SplatSet};
use glam::Vec3;
use std::io::{BufRead, Write};
use std::path::Path;

/// Format version written in the header.
pub const VERSION: u32 = 1;

fn monomial_name(i: usize) -> String {
    let (a, b) = exponents(i);
    let part = |s: &str, e: usize| match e {
        0 => String::new(),
        1 => s.to_string(),
        e => format!("{s}^{e}"),
    };
    let s = format!("{}{}", part("u", a), part("v", b));
    if s.is_empty() {
        "1".into()
    } else {
        s
    }
}

/// Writes `set` to `path` atomically (temporary file, then rename).
pub fn write_splats(path: &Path, set: &SplatSet) -> Result<()> {
    let k = set.coeff_count();
    // every file asplat writes is one it reads: the splats are checked as
    // the reader checks them, before any byte is written
    if let Some((i, m)) = set
        .splats
        .iter()
        .enumerate()
        .find_map(|(i, s)| validate(s, k).map(|m| (i, m)))
    {
        return Err(IoError::format(
            path,
            format!("splat {i} would not read back ({m}; the data's scale may be outside what f32 holds): nothing written"),
        ));
    }
    let hdr = header(set);
    write_atomic(path, |w| {
        w.write_all(hdr.as_bytes())?;
        let mut rec = Vec::with_capacity(4 * (11 + k) + 3);
        for s in &set.splats {
            rec.clear();
            for v in s
                .origin
                .to_array()
                .iter()
                .chain(&s.normal.to_array())
                .chain(&s.u.to_array())
            {
                rec.extend_from_slice(&v.to_le_bytes());
            }
            rec.extend_from_slice(&s.radius.to_le_bytes());
            rec.extend_from_slice(&s.h.to_le_bytes());
            for c in &s.coeffs[..k] {
                rec.extend_from_slice(&c.to_le_bytes());
            }
            if set.has_color {
                rec.extend_from_slice(&s.color);
            }
            w.write_all(&rec)?;
        }
        for (i, s) in set.splats.iter().enumerate().filter(|(_, s)| s.clip.cuts()) {
            w.write_all(&(i as u32).to_le_bytes())?;
            for v in [s.clip.dir[0], s.clip.dir[1], s.clip.offset] {
                w.write_all(&v.to_le_bytes())?;
            }
        }
        Ok(())
    })
}

/// The splat file's header for `set`.
fn header(set: &SplatSet) -> String {
    header_counting(set, set.len(), set.clipped())
}

/// The splat file's header for `set`'s kind (degree, colour, source box,
/// sensors) with `n` splats, `clipped` of them with a clip line.
fn header_counting(set: &SplatSet, n: usize, clipped: usize) -> String {
    let k = set.coeff_count();
    let mut hdr = String::new();
    hdr.push_str("ply\nformat binary_little_endian 1.0\n");
    hdr.push_str(&format!("comment asplat splat file version {VERSION}\n"));
    hdr.push_str(&format!("comment asplat degree {}\n", set.degree));
    if let Some((lo, hi)) = set.source_bbox {
        hdr.push_str(&format!(
            "comment asplat source bbox {} {} {} {} {} {}\n",
            lo.x, lo.y, lo.z, hi.x, hi.y, hi.z
        ));
    }
    for c in &set.sensors {
        hdr.push_str(&format!("comment asplat sensor {} {} {}\n", c.x, c.y, c.z));
    }
    let names: Vec<String> = (0..k).map(monomial_name).collect();
    hdr.push_str(&format!(
        "comment asplat coefficients c0..c{} multiply {}\n",
        k - 1,
        names.join(" ")
    ));
    hdr.push_str(
        "comment asplat patch: n = g(u,v) in frame (o; u, v = n x u, n), u^2+v^2 <= radius^2\n",
    );
    hdr.push_str(&format!("element splat {n}\n"));
    for p in [
        "x", "y", "z", "nx", "ny", "nz", "ux", "uy", "uz", "radius", "h",
    ] {
        hdr.push_str(&format!("property float {p}\n"));
    }
    for i in 0..k {
        hdr.push_str(&format!("property float c{i}\n"));
    }
    if set.has_color {
        hdr.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    }
    if clipped > 0 {
        hdr.push_str(&format!("element clip {clipped}\nproperty uint splat\n"));
        hdr.push_str("property float a\nproperty float b\nproperty float d\n");
    }
    hdr.push_str("end_header\n");
    hdr
}

/// Bytes of one splat record: 11 + K floats, and 3 colour bytes.
pub fn record_bytes(degree: usize, color: bool) -> usize {
    4 * (11 + asplat_core::poly::num_coeffs(degree)) + if color { 3 } else { 0 }
}

/// Bytes of one clip record: the splat's index and the line's 3 floats.
pub const CLIP_RECORD_BYTES: usize = 16;

/// Bytes of `set`'s splat file, without writing it.
pub fn encoded_len(set: &SplatSet) -> usize {
    header(set).len()
        + set.len() * record_bytes(set.degree, set.has_color)
        + set.clipped() * CLIP_RECORD_BYTES
}

/// The most bytes of a splat file of `set`'s kind other than its splat
/// and clip records, for any count up to `max` splats: the header with
/// both counts at `max` (the counts are decimal) and the clip table's.
pub fn fixed_len(set: &SplatSet, max: usize) -> usize {
    header_counting(set, max, max.max(1)).len()
}

/// True when a PLY header describes a splat file.
pub fn is_splat_header(h: &Header) -> bool {
    h.elements.iter().any(|e| e.name == "splat")
}

/// Reads and validates a splat file body after its header.
pub fn read_splats_body<R: BufRead>(r: &mut R, path: &Path, hdr: &Header) -> Result<SplatSet> {
    let el = hdr
        .elements
        .iter()
        .find(|e| e.name == "splat")
        .ok_or_else(|| IoError::format(path, "no 'splat' element: not an asplat splat file"))?;
    let idx = |n: &str| {
        el.scalar_index(n)
            .ok_or_else(|| IoError::format(path, format!("splat element lacks property '{n}'")))
    };
    let base: Vec<usize> = [
        "x", "y", "z", "nx", "ny", "nz", "ux", "uy", "uz", "radius", "h",
    ]
    .iter()
    .map(|n| idx(n))
    .collect::<Result<_>>()?;
    let (k, degree) = coefficient_count(el, hdr, path)?;
    let source_bbox = source_bbox(hdr);
    let sensors = sensors(hdr);
    let ci: Vec<usize> = (0..k)
        .map(|i| idx(&format!("c{i}")))
        .collect::<Result<_>>()?;
    let col = ["red", "green", "blue"].map(|n| el.scalar_index(n));
    let has_color = col.iter().all(|c| c.is_some());
    let mut splats = Vec::with_capacity(el.count.min(crate::points::MAX_PREALLOC));
    let mut body = BodyReader::new(r, path, hdr.format);
    let mut err: Option<IoError> = None;
    let mut clips: Vec<(f64, asplat_core::Clip)> = Vec::new();
    for e in &hdr.elements {
        if e.name == "clip" {
            let (Some(i), Some(a), Some(b), Some(d)) = (
                e.scalar_index("splat"),
                e.scalar_index("a"),
                e.scalar_index("b"),
                e.scalar_index("d"),
            ) else {
                return Err(IoError::format(
                    path,
                    "clip element lacks property splat, a, b or d",
                ));
            };
            body.read_element(e, |_, s, _| {
                let dir = [s[a] as f32, s[b] as f32];
                clips.push((
                    s[i],
                    asplat_core::Clip {
                        dir,
                        offset: s[d] as f32,
                    },
                ));
                Ok(())
            })?;
            continue;
        }
        if e.name != "splat" {
            body.read_element(e, |_, _, _| Ok(()))?;
            continue;
        }
        body.read_element(e, |rec, s, _| {
            let v = |i: usize| s[base[i]] as f32;
            let mut coeffs = [0.0f32; MAX_COEFFS];
            for (c, &i) in coeffs.iter_mut().zip(&ci) {
                *c = s[i] as f32;
            }
            let sp = Splat {
                origin: Vec3::new(v(0), v(1), v(2)),
                normal: Vec3::new(v(3), v(4), v(5)),
                u: Vec3::new(v(6), v(7), v(8)),
                radius: v(9),
                h: v(10),
                coeffs,
                color: if has_color {
                    col.map(|c| s[c.unwrap()].clamp(0.0, 255.0) as u8)
                } else {
                    [0; 3]
                },
                clip: asplat_core::Clip::NONE,
            };
            if err.is_none() {
                if let Some(m) = validate(&sp, k) {
                    err = Some(IoError::format(path, format!("splat {rec}: {m}")));
                }
            }
            splats.push(sp);
            Ok(())
        })?;
    }
    body.expect_end()?;
    if let Some(e) = err {
        return Err(e);
    }
    for (i, clip) in clips {
        let Some(s) = (i >= 0.0 && i.fract() == 0.0)
            .then(|| splats.get_mut(i as usize))
            .flatten()
        else {
            return Err(IoError::format(
                path,
                format!("clip record for splat {i}: no such splat"),
            ));
        };
        s.clip = clip;
        if let Some(m) = validate(s, k) {
            return Err(IoError::format(path, format!("splat {i}: {m}")));
        }
    }
    Ok(SplatSet {
        degree,
        splats,
        has_color,
        source_bbox,
        sensors,
    })
}

/// The splat element's coefficient count K and the degree it gives, checked
/// against the header's `asplat degree` comment.
fn coefficient_count(el: &Element, hdr: &Header, path: &Path) -> Result<(usize, usize)> {
    let mut k = 0;
    while el.scalar_index(&format!("c{k}")).is_some() {
        k += 1;
    }
    let degree = asplat_core::poly::degree_of_count(k)
        .filter(|d| *d >= 1)
        .ok_or_else(|| {
            IoError::format(
                path,
                format!("{k} coefficients c0..: must be 3, 6, 10 or 15 (degree 1-4)"),
            )
        })?;
    if let Some(d) = hdr.comments.iter().find_map(|c| {
        c.strip_prefix("asplat degree ")
            .and_then(|d| d.trim().parse::<usize>().ok())
    }) {
        if d != degree {
            return Err(IoError::format(
                path,
                format!(
                    "header says degree {d} but has {k} coefficients (degree {degree} needs {})",
                    num_coeffs(d)
                ),
            ));
        }
    }
    Ok((k, degree))
}

/// The source's box from the header's `asplat source bbox` comment.
fn source_bbox(hdr: &Header) -> Option<(Vec3, Vec3)> {
    // the source's box (optional; a malformed one is ignored, not fatal:
    // it only frames the camera)
    hdr.comments.iter().find_map(|c| {
        let v: Vec<f32> = c
            .strip_prefix("asplat source bbox ")?
            .split_whitespace()
            .map(|x| x.parse::<f32>())
            .collect::<std::result::Result<_, _>>()
            .ok()?;
        if v.len() != 6 {
            return None;
        }
        let (lo, hi) = (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]));
        (lo.is_finite() && hi.is_finite() && lo.cmple(hi).all()).then_some((lo, hi))
    })
}

/// The sensor positions from the header's `asplat sensor` comments.
fn sensors(hdr: &Header) -> Vec<Vec3> {
    // the sensors, likewise optional
    hdr.comments
        .iter()
        .filter_map(|c| {
            let v: Vec<f32> = c
                .strip_prefix("asplat sensor ")?
                .split_whitespace()
                .map(|x| x.parse::<f32>().ok())
                .collect::<Option<_>>()?;
            let p = (v.len() == 3).then(|| Vec3::new(v[0], v[1], v[2]))?;
            p.is_finite().then_some(p)
        })
        .collect()
}

/// What is wrong with a splat read from a file (`k` coefficients), if
/// anything: non-finite numbers, axes not unit or not orthogonal, a radius
/// or h not positive.
pub(crate) fn validate(s: &Splat, k: usize) -> Option<String> {
    let finite = s.origin.is_finite()
        && s.normal.is_finite()
        && s.u.is_finite()
        && s.radius.is_finite()
        && s.h.is_finite()
        && s.coeffs[..k].iter().all(|c| c.is_finite())
        && s.clip.dir.iter().all(|c| c.is_finite())
        && s.clip.offset.is_finite();
    if !finite {
        return Some("non-finite number".into());
    }
    if (s.normal.length() - 1.0).abs() > 1e-3 || (s.u.length() - 1.0).abs() > 1e-3 {
        return Some("axes n and u must be unit length".into());
    }
    if s.normal.dot(s.u).abs() > 1e-3 {
        return Some("axes n and u are not orthogonal".into());
    }
    if !(s.radius > 0.0) || !(s.h > 0.0) {
        return Some("radius and h must be positive".into());
    }
    if s.clip.cuts() && (s.clip.dir[0].hypot(s.clip.dir[1]) - 1.0).abs() > 1e-3 {
        return Some("its clip line's (a, b) must be unit length".into());
    }
    None
}

/// Reads a splat file.
pub fn read_splats(path: &Path) -> Result<SplatSet> {
    let f = std::fs::File::open(path).map_err(|e| IoError::os(path, e))?;
    let mut r = std::io::BufReader::with_capacity(1 << 20, f);
    let hdr = ply::read_header(&mut r, path)?;
    read_splats_body(&mut r, path, &hdr)
}
