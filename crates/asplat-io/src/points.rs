//! Point clouds and meshes from PLY, OBJ, XYZ and G3D IFS files.
use crate::error::{IoError, Result};
use crate::ply::{self, BodyReader, Element, Scalar};
use asplat_core::PointCloud;
use glam::Vec3;
use std::io::{BufRead, Read};
use std::path::Path;

/// Most records allocated ahead from a header's count (more grow as read).
pub const MAX_PREALLOC: usize = 1 << 22;

/// Reads `count` 12-byte records (IFS vertices or triangles) as they come,
/// so a corrupt count gives a truncation error instead of a huge allocation.
fn read_counted<R: Read>(r: &mut R, count: usize, path: &Path, what: &str) -> Result<Vec<u8>> {
    let bytes = count
        .checked_mul(12)
        .ok_or_else(|| IoError::format(path, format!("IFS {what} count too large")))?;
    let mut buf = Vec::with_capacity(bytes.min(12 * MAX_PREALLOC));
    r.take(bytes as u64)
        .read_to_end(&mut buf)
        .map_err(|e| IoError::os(path, e))?;
    if buf.len() < bytes {
        return Err(IoError::format(
            path,
            format!(
                "IFS file is truncated: {count} {what} declared, data ends after {}",
                buf.len() / 12
            ),
        ));
    }
    Ok(buf)
}

/// Normalises normals; zero (or non-finite) ones stay zero, meaning
/// unknown. Returns None when no normal is known at all.
pub fn clean_normals(normals: Vec<Vec3>) -> Option<Vec<Vec3>> {
    let mut any = false;
    let out: Vec<Vec3> = normals
        .into_iter()
        .map(|n| {
            let l = n.length();
            if l > 0.0 && l.is_finite() {
                any = true;
                n / l
            } else {
                Vec3::ZERO
            }
        })
        .collect();
    any.then_some(out)
}

/// Text colours to 8 bits: values all within [0, 1] are taken as unit
/// floats, anything else as 0–255.
pub fn colors_to_u8(col: &[[f64; 3]]) -> Vec<[u8; 3]> {
    let scale = if col.iter().all(|c| c.iter().all(|v| *v <= 1.0)) {
        255.0
    } else {
        1.0
    };
    col.iter()
        .map(|c| c.map(|v| (v * scale).round().clamp(0.0, 255.0) as u8))
        .collect()
}

fn color_scale(ty: Scalar) -> f64 {
    match ty {
        Scalar::U8 | Scalar::I8 => 1.0,
        Scalar::U16 | Scalar::I16 => 1.0 / 257.0,
        Scalar::U32 | Scalar::I32 => 1.0 / 16_843_009.0,
        Scalar::F32 | Scalar::F64 => 255.0,
    }
}

fn find_any(el: &Element, names: &[&str]) -> Option<(usize, Scalar)> {
    names
        .iter()
        .find_map(|n| Some((el.scalar_index(n)?, el.scalar_type(n)?)))
}

/// Reads a PLY point cloud (vertices, optional normals, colours, faces).
pub fn read_ply_cloud<R: BufRead>(r: &mut R, path: &Path) -> Result<PointCloud> {
    let hdr = ply::read_header(r, path)?;
    read_ply_cloud_body(r, path, &hdr)
}

/// The body part of [`read_ply_cloud`], for a header already read.
pub fn read_ply_cloud_body<R: BufRead>(
    r: &mut R,
    path: &Path,
    hdr: &ply::Header,
) -> Result<PointCloud> {
    let Some(vi) = hdr.elements.iter().position(|e| e.name == "vertex") else {
        return Err(IoError::format(path, "PLY file has no 'vertex' element"));
    };
    let vel = &hdr.elements[vi];
    let xyz = ["x", "y", "z"].map(|n| vel.scalar_index(n));
    let [Some(ix), Some(iy), Some(iz)] = xyz else {
        return Err(IoError::format(path, "PLY vertex element lacks x, y or z"));
    };
    let nrm = [
        find_any(vel, &["nx", "normal_x"]),
        find_any(vel, &["ny", "normal_y"]),
        find_any(vel, &["nz", "normal_z"]),
    ];
    let col = [
        find_any(vel, &["red", "r", "diffuse_red"]),
        find_any(vel, &["green", "g", "diffuse_green"]),
        find_any(vel, &["blue", "b", "diffuse_blue"]),
    ];
    let has_n = nrm.iter().all(|x| x.is_some());
    let has_c = col.iter().all(|x| x.is_some());
    let nv = vel.count;
    let mut cloud = PointCloud {
        // a header's count is not trusted for the allocation: a corrupt
        // one must give an error, not exhaust memory
        positions: Vec::with_capacity(nv.min(MAX_PREALLOC)),
        ..Default::default()
    };
    let mut normals = Vec::with_capacity(if has_n { nv.min(MAX_PREALLOC) } else { 0 });
    let mut colors = Vec::with_capacity(if has_c { nv.min(MAX_PREALLOC) } else { 0 });
    let mut body = BodyReader::new(r, path, hdr.format);
    let mut faces = Vec::new();
    for el in &hdr.elements {
        if el.name == "vertex" {
            body.read_element(el, |_, s, _| {
                cloud
                    .positions
                    .push(Vec3::new(s[ix] as f32, s[iy] as f32, s[iz] as f32));
                if has_n {
                    normals.push(Vec3::new(
                        s[nrm[0].unwrap().0] as f32,
                        s[nrm[1].unwrap().0] as f32,
                        s[nrm[2].unwrap().0] as f32,
                    ));
                }
                if has_c {
                    let c = col.map(|c| {
                        let (i, t) = c.unwrap();
                        (s[i] * color_scale(t)).round().clamp(0.0, 255.0) as u8
                    });
                    colors.push(c);
                }
                Ok(())
            })?;
        } else if el.name == "face" || el.name == "tristrips" {
            let li = el
                .props
                .iter()
                .filter(|p| matches!(p, ply::Property::List { .. }))
                .position(|p| p.name() == "vertex_indices" || p.name() == "vertex_index");
            let strips = el.name == "tristrips";
            body.read_element(el, |rec, _, lists| {
                let Some(li) = li else { return Ok(()) };
                let idx = &lists[li];
                let bad = |v: f64| {
                    IoError::format(
                        path,
                        format!("{} {rec} refers to vertex {v} (file has {nv})", el.name),
                    )
                };
                let check = |v: f64| -> Result<u32> {
                    if v >= 0.0 && (v as usize) < nv {
                        Ok(v as u32)
                    } else {
                        Err(bad(v))
                    }
                };
                if strips {
                    let mut run: Vec<u32> = Vec::new();
                    for &v in idx.iter().chain(std::iter::once(&-1.0)) {
                        if v < 0.0 {
                            for k in 2..run.len() {
                                let (a, b, c) = (run[k - 2], run[k - 1], run[k]);
                                if a != b && b != c && a != c {
                                    faces.push(if k % 2 == 0 { [a, b, c] } else { [b, a, c] });
                                }
                            }
                            run.clear();
                        } else {
                            run.push(check(v)?);
                        }
                    }
                } else if idx.len() >= 3 {
                    let a = check(idx[0])?;
                    for k in 1..idx.len() - 1 {
                        faces.push([a, check(idx[k])?, check(idx[k + 1])?]);
                    }
                }
                Ok(())
            })?;
        } else {
            body.read_element(el, |_, _, _| Ok(()))?;
        }
    }
    body.expect_end()?;
    cloud.faces = faces;
    if has_n {
        cloud.normals = clean_normals(normals);
    }
    if has_c {
        cloud.colors = Some(colors);
    }
    Ok(cloud)
}

/// Reads a text XYZ cloud: `x y z [nx ny nz] [r g b]` a line; `#` comments.
pub fn read_xyz<R: BufRead>(r: &mut R, path: &Path) -> Result<PointCloud> {
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    let mut col = Vec::new();
    let mut cols_seen: Option<usize> = None;
    let mut line = String::new();
    let mut lineno = 0;
    let mut vals = Vec::with_capacity(9);
    loop {
        line.clear();
        if r.read_line(&mut line).map_err(|e| IoError::os(path, e))? == 0 {
            break;
        }
        lineno += 1;
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') || t.starts_with("//") {
            continue;
        }
        vals.clear();
        for tok in t
            .split(|c: char| c.is_ascii_whitespace() || c == ',')
            .filter(|s| !s.is_empty())
        {
            vals.push(tok.parse::<f64>().map_err(|_| {
                IoError::format(path, format!("line {lineno}: '{tok}' is not a number"))
            })?);
        }
        let nc = vals.len();
        if !matches!(nc, 3 | 6 | 9) {
            return Err(IoError::format(
                path,
                format!(
                    "line {lineno}: {nc} values; expected 3 (x y z), 6 (+ normal or colour) or 9"
                ),
            ));
        }
        match cols_seen {
            None => cols_seen = Some(nc),
            Some(c) if c != nc => {
                return Err(IoError::format(
                    path,
                    format!("line {lineno}: {nc} values, earlier lines have {c}"),
                ));
            }
            _ => {}
        }
        pos.push(Vec3::new(vals[0] as f32, vals[1] as f32, vals[2] as f32));
        if nc >= 6 {
            nrm.push(Vec3::new(vals[3] as f32, vals[4] as f32, vals[5] as f32));
        }
        if nc == 9 {
            col.push([vals[6], vals[7], vals[8]]);
        }
    }
    if pos.is_empty() {
        return Err(IoError::format(path, "file holds no points"));
    }
    // six values: normals, unless they look like 0–255 colours
    let six_are_colors = cols_seen == Some(6)
        && nrm
            .iter()
            .all(|n| n.min_element() >= 0.0 && n.max_element() > 1.5 && n.max_element() <= 255.0);
    let mut cloud = PointCloud::from_positions(pos);
    if six_are_colors {
        col = nrm
            .iter()
            .map(|n| [n.x as f64, n.y as f64, n.z as f64])
            .collect();
    } else if !nrm.is_empty() {
        cloud.normals = clean_normals(nrm);
    }
    if !col.is_empty() {
        cloud.colors = Some(colors_to_u8(&col));
    }
    Ok(cloud)
}

/// Reads a Wavefront OBJ: `v x y z [r g b]`, `vn`, and `f` (polygons
/// fan-triangulated; `v/vt/vn` forms and negative indices understood).
/// Normals are taken per vertex when the file has exactly one `vn` per `v`.
pub fn read_obj<R: BufRead>(r: &mut R, path: &Path) -> Result<PointCloud> {
    let mut pos = Vec::new();
    let mut col = Vec::new();
    let mut nrm = Vec::new();
    let mut faces = Vec::new();
    let mut line = String::new();
    let mut lineno = 0;
    let mut poly: Vec<u32> = Vec::new();
    loop {
        line.clear();
        if r.read_line(&mut line).map_err(|e| IoError::os(path, e))? == 0 {
            break;
        }
        lineno += 1;
        let mut it = line.split_ascii_whitespace();
        let Some(tag) = it.next() else { continue };
        let num = |t: Option<&str>| -> Result<f64> {
            let t =
                t.ok_or_else(|| IoError::format(path, format!("line {lineno}: too few values")))?;
            t.parse::<f64>()
                .map_err(|_| IoError::format(path, format!("line {lineno}: '{t}' is not a number")))
        };
        match tag {
            "v" => {
                let x = num(it.next())?;
                let y = num(it.next())?;
                let z = num(it.next())?;
                pos.push(Vec3::new(x as f32, y as f32, z as f32));
                let rest: Vec<&str> = it.collect();
                if rest.len() >= 3 {
                    let c = [
                        num(Some(rest[0]))?,
                        num(Some(rest[1]))?,
                        num(Some(rest[2]))?,
                    ];
                    col.push(c);
                }
            }
            "vn" => {
                let x = num(it.next())?;
                let y = num(it.next())?;
                let z = num(it.next())?;
                nrm.push(Vec3::new(x as f32, y as f32, z as f32));
            }
            "f" => {
                poly.clear();
                for t in it {
                    let first = t.split('/').next().unwrap_or("");
                    let v: i64 = first.parse().map_err(|_| {
                        IoError::format(path, format!("line {lineno}: bad face index '{t}'"))
                    })?;
                    let n = pos.len() as i64;
                    let idx = if v < 0 { n + v } else { v - 1 };
                    if idx < 0 || idx >= n {
                        return Err(IoError::format(
                            path,
                            format!(
                                "line {lineno}: face refers to vertex {v} ({n} defined so far)"
                            ),
                        ));
                    }
                    poly.push(idx as u32);
                }
                for k in 1..poly.len().saturating_sub(1) {
                    faces.push([poly[0], poly[k], poly[k + 1]]);
                }
            }
            _ => {}
        }
    }
    if pos.is_empty() {
        return Err(IoError::format(
            path,
            "OBJ file has no vertices ('v' lines)",
        ));
    }
    let mut cloud = PointCloud::from_positions(pos);
    cloud.faces = faces;
    if nrm.len() == cloud.len() {
        cloud.normals = clean_normals(nrm);
    }
    if col.len() == cloud.len() {
        cloud.colors = Some(colors_to_u8(&col));
    }
    Ok(cloud)
}

/// Reads a G3D IFS 1.0 binary mesh: length-prefixed strings "IFS", a f32
/// version, the name, "VERTICES" + u32 count + f32 xyz, "TRIANGLES" + u32
/// count + u32 index triples (little endian).
pub fn read_ifs<R: Read>(r: &mut R, path: &Path) -> Result<PointCloud> {
    let trunc = |_| IoError::format(path, "IFS file is truncated");
    let u32_ = |r: &mut R| -> Result<u32> {
        let mut b = [0u8; 4];
        r.read_exact(&mut b).map_err(trunc)?;
        Ok(u32::from_le_bytes(b))
    };
    let string = |r: &mut R| -> Result<String> {
        let mut b = [0u8; 4];
        r.read_exact(&mut b).map_err(trunc)?;
        let n = u32::from_le_bytes(b) as usize;
        if n > 4096 {
            return Err(IoError::format(path, "not an IFS file (bad string length)"));
        }
        let mut s = vec![0u8; n];
        r.read_exact(&mut s).map_err(trunc)?;
        Ok(String::from_utf8_lossy(&s)
            .trim_end_matches('\0')
            .to_string())
    };
    if string(r)? != "IFS" {
        return Err(IoError::format(path, "not an IFS file (no 'IFS' magic)"));
    }
    let _version = u32_(r)?;
    let _name = string(r)?;
    if string(r)? != "VERTICES" {
        return Err(IoError::format(path, "IFS file: expected 'VERTICES'"));
    }
    let nv = u32_(r)? as usize;
    let buf = read_counted(r, nv, path, "vertices")?;
    let pos: Vec<Vec3> = buf
        .chunks_exact(12)
        .map(|c| {
            let f = |i: usize| f32::from_le_bytes(c[i..i + 4].try_into().unwrap());
            Vec3::new(f(0), f(4), f(8))
        })
        .collect();
    let mut faces = Vec::new();
    if let Ok(tag) = string(r) {
        if tag == "TRIANGLES" {
            let nt = u32_(r)? as usize;
            let buf = read_counted(r, nt, path, "triangles")?;
            for (t, c) in buf.chunks_exact(12).enumerate() {
                let f = |i: usize| u32::from_le_bytes(c[i..i + 4].try_into().unwrap());
                let tri = [f(0), f(4), f(8)];
                if tri.iter().any(|&i| i as usize >= nv) {
                    return Err(IoError::format(
                        path,
                        format!("IFS triangle {t} refers to a vertex beyond {nv}"),
                    ));
                }
                faces.push(tri);
            }
        }
    }
    if pos.is_empty() {
        return Err(IoError::format(path, "IFS file has no vertices"));
    }
    let mut cloud = PointCloud::from_positions(pos);
    cloud.faces = faces;
    Ok(cloud)
}

/// Writes a point cloud as binary little-endian PLY (`x y z`, then `nx ny
/// nz` and `red green blue` where it has them), atomically.
pub fn write_ply_cloud(path: &Path, cloud: &PointCloud) -> Result<()> {
    use std::io::Write;
    let n = cloud.positions.len();
    let normals = cloud.normals.as_ref().filter(|v| v.len() == n);
    let colors = cloud.colors.as_ref().filter(|v| v.len() == n);
    let mut head = format!(
        "ply\nformat binary_little_endian 1.0\ncomment asplat resampled surface\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
    );
    if normals.is_some() {
        head += "property float nx\nproperty float ny\nproperty float nz\n";
    }
    if colors.is_some() {
        head += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    }
    head += "end_header\n";
    crate::atomic::write_atomic(path, |w| {
        w.write_all(head.as_bytes())?;
        for i in 0..n {
            for x in cloud.positions[i].to_array() {
                w.write_all(&x.to_le_bytes())?;
            }
            if let Some(ns) = normals {
                for x in ns[i].to_array() {
                    w.write_all(&x.to_le_bytes())?;
                }
            }
            if let Some(cs) = colors {
                w.write_all(&cs[i])?;
            }
        }
        Ok(())
    })
}
