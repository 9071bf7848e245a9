//! PCL's PCD v0.7 (and v0.6 headers): `DATA ascii`, `binary` and
//! `binary_compressed` (LZF, fields stored one after another, [`crate::lzf`]).
//!
//! Fields used: `x y z`, `normal_x normal_y normal_z`, colour as `rgb`
//! (a float holding 0x00RRGGBB) or `rgba` (u32), `intensity`; others (and
//! `_` padding) are skipped. Organised clouds (HEIGHT > 1) keep their NaN
//! samples for the caller to drop and count. `VIEWPOINT tx ty tz qw qx qy
//! qz` is the sensor pose: its position becomes the cloud's sensor.
use crate::error::{IoError, Result};
use asplat_core::PointCloud;
use glam::Vec3;
use std::io::{BufRead, Read};
use std::path::Path;

/// The largest COUNT of one field (PCL's descriptors stay far below).
const MAX_COUNT: usize = 1 << 16;
/// The largest point record, in bytes.
const MAX_RECORD: usize = 1 << 20;

/// One FIELDS entry.
#[derive(Debug, Clone)]
struct Field {
    name: String,
    size: usize,
    kind: u8,
    count: usize,
}

/// What the header says.
#[derive(Debug)]
struct Header {
    fields: Vec<Field>,
    points: usize,
    viewpoint: Option<Vec3>,
    data: String,
}

impl Header {
    /// Bytes of one point record.
    fn record(&self) -> usize {
        self.fields.iter().map(|f| f.size * f.count).sum()
    }
}

fn read_header<R: BufRead>(r: &mut R, path: &Path) -> Result<Header> {
    let bad = |m: String| IoError::format(path, m);
    let (mut names, mut sizes, mut types, mut counts) = (vec![], vec![], vec![], vec![]);
    let (mut width, mut height, mut points, mut viewpoint) = (None, 1usize, None, None);
    let mut line = String::new();
    for lineno in 1.. {
        line.clear();
        if r.read_line(&mut line).map_err(|e| IoError::os(path, e))? == 0 {
            return Err(bad("header ends before its DATA line".into()));
        }
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let mut it = t.split_whitespace();
        let key = it.next().unwrap_or("").to_ascii_uppercase();
        let rest: Vec<&str> = it.collect();
        let num = |s: &str| -> Result<usize> {
            s.parse()
                .map_err(|_| bad(format!("header line {lineno}: `{s}` is not a count")))
        };
        match key.as_str() {
            "VERSION" => {}
            "FIELDS" => names = rest.iter().map(|s| s.to_string()).collect(),
            "SIZE" => sizes = rest.iter().map(|s| num(s)).collect::<Result<_>>()?,
            "TYPE" => {
                types = rest
                    .iter()
                    .map(|s| match *s {
                        "F" | "U" | "I" => Ok(s.as_bytes()[0]),
                        _ => Err(bad(format!(
                            "header line {lineno}: unknown field type `{s}` (expected F, U or I)"
                        ))),
                    })
                    .collect::<Result<_>>()?
            }
            "COUNT" => counts = rest.iter().map(|s| num(s)).collect::<Result<_>>()?,
            "WIDTH" => width = Some(num(rest.first().copied().unwrap_or(""))?),
            "HEIGHT" => height = num(rest.first().copied().unwrap_or(""))?,
            "POINTS" => points = Some(num(rest.first().copied().unwrap_or(""))?),
            "VIEWPOINT" => {
                let v: Vec<f32> = rest.iter().filter_map(|s| s.parse().ok()).collect();
                if v.len() != 7 {
                    return Err(bad(format!(
                        "header line {lineno}: VIEWPOINT needs 7 numbers"
                    )));
                }
                viewpoint = Some(Vec3::new(v[0], v[1], v[2]));
            }
            "DATA" => {
                let data = rest.first().copied().unwrap_or("").to_ascii_lowercase();
                if !matches!(data.as_str(), "ascii" | "binary" | "binary_compressed") {
                    return Err(bad(format!(
                        "DATA `{data}`: expected ascii, binary or binary_compressed"
                    )));
                }
                if counts.is_empty() {
                    counts = vec![1; names.len()];
                }
                if names.is_empty()
                    || sizes.len() != names.len()
                    || types.len() != names.len()
                    || counts.len() != names.len()
                {
                    return Err(bad("FIELDS, SIZE, TYPE and COUNT differ in length".into()));
                }
                let mut fields = Vec::new();
                for i in 0..names.len() {
                    let (size, kind) = (sizes[i], types[i]);
                    let ok = match kind {
                        b'F' => size == 4 || size == 8,
                        _ => matches!(size, 1 | 2 | 4 | 8),
                    };
                    if !ok || counts[i] == 0 || counts[i] > MAX_COUNT {
                        return Err(bad(format!(
                            "field `{}`: type {} of size {size} (count {}) is not supported",
                            names[i], kind as char, counts[i]
                        )));
                    }
                    fields.push(Field {
                        name: names[i].clone(),
                        size,
                        kind,
                        count: counts[i],
                    });
                }
                let record: usize = fields.iter().map(|f| f.size * f.count).sum();
                if record > MAX_RECORD {
                    return Err(bad(format!(
                        "a point record of {record} bytes is more than the {MAX_RECORD} this reader takes"
                    )));
                }
                let points = match (points, width) {
                    (Some(p), _) => p,
                    (None, Some(w)) => w.saturating_mul(height),
                    (None, None) => return Err(bad("header has neither POINTS nor WIDTH".into())),
                };
                for f in ["x", "y", "z"] {
                    if !fields.iter().any(|x| x.name == f) {
                        return Err(bad(format!("FIELDS has no `{f}`")));
                    }
                }
                return Ok(Header {
                    fields,
                    points,
                    viewpoint,
                    data,
                });
            }
            _ => {}
        }
    }
    unreachable!("the loop returns")
}

/// One value of a field as f64 from its little-endian bytes.
fn value(b: &[u8], f: &Field) -> f64 {
    let mut x = [0u8; 8];
    x[..f.size].copy_from_slice(&b[..f.size]);
    let (w4, w8) = ([x[0], x[1], x[2], x[3]], u64::from_le_bytes(x));
    match (f.kind, f.size) {
        (b'F', 4) => f32::from_le_bytes(w4) as f64,
        (b'F', _) => f64::from_bits(w8),
        (b'U', _) => w8 as f64,
        (_, 1) => x[0] as i8 as f64,
        (_, 2) => i16::from_le_bytes([x[0], x[1]]) as f64,
        (_, 4) => i32::from_le_bytes(w4) as f64,
        _ => w8 as i64 as f64,
    }
}

/// The packed colour of an `rgb`/`rgba` field's bytes (0x00RRGGBB).
fn packed_rgb(b: &[u8]) -> [u8; 3] {
    let v = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    [(v >> 16) as u8, (v >> 8) as u8, v as u8]
}

/// Where the fields the cloud keeps sit: (field index) by role.
struct Roles {
    xyz: [usize; 3],
    normal: Option<[usize; 3]>,
    rgb: Option<usize>,
    intensity: Option<usize>,
}

impl Roles {
    fn of(h: &Header) -> Self {
        let find = |n: &str| h.fields.iter().position(|f| f.name == n);
        let xyz = [find("x"), find("y"), find("z")].map(|i| i.unwrap_or(0));
        let normal = match (find("normal_x"), find("normal_y"), find("normal_z")) {
            (Some(a), Some(b), Some(c)) => Some([a, b, c]),
            _ => None,
        };
        let rgb = find("rgb")
            .or_else(|| find("rgba"))
            .filter(|&i| h.fields[i].size == 4);
        Self {
            xyz,
            normal,
            rgb,
            intensity: find("intensity"),
        }
    }
}

/// Reads a PCD file.
pub fn read_pcd<R: BufRead>(r: &mut R, path: &Path) -> Result<PointCloud> {
    let h = read_header(r, path)?;
    let roles = Roles::of(&h);
    let n = h.points;
    // per point, the bytes of each field (a record in file order)
    let mut cloud = PointCloud::default();
    let cap = n.min(crate::points::MAX_PREALLOC);
    cloud.positions.reserve(cap);
    let mut normals = Vec::new();
    let mut colors = Vec::new();
    let mut intensity = Vec::new();
    let mut take = |get: Get<'_>| {
        let v = |i: usize| value(get(i), &h.fields[i]) as f32;
        cloud
            .positions
            .push(Vec3::new(v(roles.xyz[0]), v(roles.xyz[1]), v(roles.xyz[2])));
        if let Some([a, b, c]) = roles.normal {
            normals.push(Vec3::new(v(a), v(b), v(c)).normalize_or_zero());
        }
        if let Some(c) = roles.rgb {
            colors.push(packed_rgb(get(c)));
        }
        if let Some(i) = roles.intensity {
            intensity.push(v(i).clamp(0.0, 65535.0) as u16);
        }
    };
    match h.data.as_str() {
        "ascii" => read_ascii(r, path, &h, &mut take)?,
        "binary" => read_binary(r, path, &h, &mut take)?,
        _ => read_compressed(r, path, &h, &mut take)?,
    }
    cloud.normals = roles.normal.map(|_| normals);
    cloud.colors = roles.rgb.map(|_| colors);
    cloud.intensity = roles.intensity.map(|_| intensity);
    cloud.sensors = h.viewpoint.into_iter().collect();
    Ok(cloud)
}

/// The bytes of field i of the current point (from its first byte on).
type Get<'a> = &'a dyn Fn(usize) -> &'a [u8];
/// What takes each point.
type Take<'t> = dyn for<'a> FnMut(Get<'a>) + 't;

/// Offsets of each field's first byte in a record.
fn offsets(h: &Header) -> Vec<usize> {
    let mut o = 0;
    h.fields
        .iter()
        .map(|f| {
            let at = o;
            o += f.size * f.count;
            at
        })
        .collect()
}

fn read_binary<R: Read>(r: &mut R, path: &Path, h: &Header, take: &mut Take<'_>) -> Result<()> {
    let rec = h.record();
    let offs = offsets(h);
    let mut buf = vec![0u8; rec];
    for _ in 0..h.points {
        r.read_exact(&mut buf).map_err(|e| IoError::os(path, e))?;
        take(&|i| &buf[offs[i]..]);
    }
    Ok(())
}

fn read_compressed<R: Read>(r: &mut R, path: &Path, h: &Header, take: &mut Take<'_>) -> Result<()> {
    let mut sizes = [0u8; 8];
    r.read_exact(&mut sizes).map_err(|e| IoError::os(path, e))?;
    let packed = u32::from_le_bytes([sizes[0], sizes[1], sizes[2], sizes[3]]) as usize;
    let unpacked = u32::from_le_bytes([sizes[4], sizes[5], sizes[6], sizes[7]]) as usize;
    let want = h
        .points
        .checked_mul(h.record())
        .filter(|w| *w == unpacked)
        .ok_or_else(|| {
            IoError::format(
                path,
                format!(
                    "compressed data declares {unpacked} bytes; {} points of {} bytes need {}",
                    h.points,
                    h.record(),
                    h.points.saturating_mul(h.record())
                ),
            )
        })?;
    // never allocate from the header alone: read what is there first
    let mut input = Vec::with_capacity(packed.min(1 << 26));
    r.take(packed as u64)
        .read_to_end(&mut input)
        .map_err(|e| IoError::os(path, e))?;
    if input.len() < packed {
        return Err(IoError::format(
            path,
            "file is truncated (ends inside the compressed data)",
        ));
    }
    let data = crate::lzf::decompress(&input, want)
        .map_err(|m| IoError::format(path, format!("corrupt compressed data: {m}")))?;
    drop(input);
    // fields one after another: field i of point p at start_i + p · size_i · count_i
    let mut starts = Vec::with_capacity(h.fields.len());
    let mut o = 0;
    for f in &h.fields {
        starts.push(o);
        o += h.points * f.size * f.count;
    }
    for p in 0..h.points {
        take(&|i| {
            let f = &h.fields[i];
            &data[starts[i] + p * f.size * f.count..]
        });
    }
    Ok(())
}

fn read_ascii<R: BufRead>(r: &mut R, path: &Path, h: &Header, take: &mut Take<'_>) -> Result<()> {
    let offs = offsets(h);
    let mut buf = vec![0u8; h.record()];
    let mut line = String::new();
    let mut read = 0usize;
    while read < h.points {
        line.clear();
        if r.read_line(&mut line).map_err(|e| IoError::os(path, e))? == 0 {
            return Err(IoError::format(
                path,
                format!("file is truncated: {read} of {} points", h.points),
            ));
        }
        let vals: Vec<&str> = line.split_whitespace().collect();
        if vals.is_empty() {
            continue;
        }
        let mut k = 0;
        for (i, f) in h.fields.iter().enumerate() {
            for c in 0..f.count {
                let s = vals.get(k).ok_or_else(|| {
                    IoError::format(
                        path,
                        format!(
                            "point {}: {} values, the fields need more",
                            read + 1,
                            vals.len()
                        ),
                    )
                })?;
                k += 1;
                let at = offs[i] + c * f.size;
                encode(s, f, &mut buf[at..at + f.size]).ok_or_else(|| {
                    IoError::format(path, format!("point {}: `{s}` is not a number", read + 1))
                })?;
            }
        }
        take(&|i| &buf[offs[i]..]);
        read += 1;
    }
    Ok(())
}

/// An ascii value written as the field's binary form (so every DATA kind
/// shares one decoder). `rgb` floats keep their bits.
fn encode(s: &str, f: &Field, out: &mut [u8]) -> Option<()> {
    match (f.kind, f.size) {
        (b'F', 4) => out.copy_from_slice(&s.parse::<f32>().ok()?.to_le_bytes()),
        (b'F', _) => out.copy_from_slice(&s.parse::<f64>().ok()?.to_le_bytes()),
        (b'U', _) => {
            let v: u64 = s.parse().ok()?;
            out.copy_from_slice(&v.to_le_bytes()[..f.size]);
        }
        _ => {
            let v: i64 = s.parse().ok()?;
            out.copy_from_slice(&v.to_le_bytes()[..f.size]);
        }
    }
    Some(())
}
