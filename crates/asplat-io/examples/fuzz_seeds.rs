//! Writes the fuzzers' seed files: small, valid files of every format
//! asplat reads, made by the formats' own writers where one exists (the
//! `las` crate for LAS/LAZ, the `e57` crate for E57, `zip` for archives,
//! asplat's splat writer) and by hand otherwise. No shared model is copied:
//! the points are a small synthetic patch.
//!
//! `cargo run -p asplat-io --example fuzz_seeds -- fuzz/corpus`
use asplat_core::{Splat, SplatSet};
use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};

/// A 6×5 grid on a gentle paraboloid, with colours.
fn patch() -> Vec<([f32; 3], [u8; 3])> {
    let mut v = Vec::new();
    for i in 0..6 {
        for j in 0..5 {
            let (x, y) = (i as f32 * 0.1, j as f32 * 0.1);
            let c = [(40 * i) as u8, (50 * j) as u8, 200];
            v.push(([x, y, 0.3 * (x * x + y * y)], c));
        }
    }
    v
}

fn put(dir: &Path, target: &str, name: &str, bytes: &[u8]) -> std::io::Result<()> {
    let d = dir.join(target);
    std::fs::create_dir_all(&d)?;
    std::fs::write(d.join(name), bytes)
}

fn ply_ascii() -> Vec<u8> {
    let p = patch();
    let mut s = format!(
        "ply\nformat ascii 1.0\ncomment seed\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n",
        p.len()
    );
    for (q, c) in &p {
        s += &format!(
            "{} {} {} 0 0 1 {} {} {}\n",
            q[0], q[1], q[2], c[0], c[1], c[2]
        );
    }
    s += "3 0 1 5\n3 1 6 5\n";
    s.into_bytes()
}

fn ply_binary(big: bool) -> Vec<u8> {
    let p = patch();
    let fmt = if big {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let mut b = format!(
        "ply\nformat {fmt} 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n",
        p.len()
    )
    .into_bytes();
    let f32b = |x: f32| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    for (q, c) in &p {
        for x in q {
            b.extend(f32b(*x));
        }
        b.extend(c);
    }
    b.push(3);
    for i in [0i32, 1, 5] {
        b.extend(if big {
            i.to_be_bytes()
        } else {
            i.to_le_bytes()
        });
    }
    b
}

fn obj() -> Vec<u8> {
    let mut s = String::from("# seed\n");
    for (q, _) in patch() {
        s += &format!("v {} {} {}\n", q[0], q[1], q[2]);
    }
    s += "vn 0 0 1\nf 1//1 2//1 6//1\nf 2/1/1 7/1/1 6/1/1\nf -1 -2 -3\n";
    s.into_bytes()
}

fn xyz() -> Vec<u8> {
    let mut s = String::new();
    for (q, c) in patch() {
        s += &format!(
            "{} {} {} 0 0 1 {} {} {}\n",
            q[0], q[1], q[2], c[0], c[1], c[2]
        );
    }
    s.into_bytes()
}

fn ifs() -> Vec<u8> {
    let string = |b: &mut Vec<u8>, s: &str| {
        b.extend((s.len() as u32 + 1).to_le_bytes());
        b.extend(s.as_bytes());
        b.push(0);
    };
    let p = patch();
    let mut b = Vec::new();
    string(&mut b, "IFS");
    b.extend(1.0f32.to_le_bytes());
    string(&mut b, "seed");
    string(&mut b, "VERTICES");
    b.extend((p.len() as u32).to_le_bytes());
    for (q, _) in &p {
        for x in q {
            b.extend(x.to_le_bytes());
        }
    }
    string(&mut b, "TRIANGLES");
    b.extend(2u32.to_le_bytes());
    for i in [0u32, 1, 5, 1, 6, 5] {
        b.extend(i.to_le_bytes());
    }
    b
}

/// PCD: `rgb` as a float holding 0x00RRGGBB, as PCL writes it.
fn pcd(data: &str) -> Vec<u8> {
    let p = patch();
    let mut b = format!(
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH {}\nHEIGHT 1\nVIEWPOINT 0 0 2 1 0 0 0\nPOINTS {}\nDATA {data}\n",
        p.len(),
        p.len()
    )
    .into_bytes();
    let rgb = |c: [u8; 3]| f32::from_bits(u32::from_be_bytes([0, c[0], c[1], c[2]]));
    match data {
        "ascii" => {
            for (q, c) in &p {
                b.extend(format!("{} {} {} {:e}\n", q[0], q[1], q[2], rgb(*c)).as_bytes());
            }
        }
        "binary" => {
            for (q, c) in &p {
                for x in q.iter().chain([rgb(*c)].iter()) {
                    b.extend(x.to_le_bytes());
                }
            }
        }
        _ => {
            // binary_compressed: fields one after another, LZF literals only
            let mut raw = Vec::new();
            for k in 0..4 {
                for (q, c) in &p {
                    let x = if k < 3 { q[k] } else { rgb(*c) };
                    raw.extend(x.to_le_bytes());
                }
            }
            let mut lzf = Vec::new();
            for run in raw.chunks(32) {
                lzf.push(run.len() as u8 - 1);
                lzf.extend(run);
            }
            b.extend((lzf.len() as u32).to_le_bytes());
            b.extend((raw.len() as u32).to_le_bytes());
            b.extend(lzf);
        }
    }
    b
}

fn las(version: (u8, u8), format: u8, compressed: bool) -> Vec<u8> {
    let mut builder = las::Builder::from(version);
    let mut f = las::point::Format::new(format).expect("point format");
    f.is_compressed = compressed;
    builder.point_format = f;
    let header = builder.into_header().expect("LAS header");
    let mut w = las::Writer::new(Cursor::new(Vec::new()), header).expect("LAS writer");
    for (k, (q, c)) in patch().into_iter().enumerate() {
        let pf = *w.header().point_format();
        let color = pf
            .has_color
            .then(|| las::Color::new(c[0] as u16 * 257, c[1] as u16 * 257, c[2] as u16 * 257));
        w.write_point(las::Point {
            x: 1000.0 + q[0] as f64,
            y: 2000.0 + q[1] as f64,
            z: q[2] as f64,
            intensity: k as u16 * 100,
            classification: las::point::Classification::Ground,
            color,
            gps_time: pf.has_gps_time.then_some(k as f64),
            ..Default::default()
        })
        .expect("LAS point");
    }
    w.into_inner().expect("LAS close").into_inner()
}

fn e57_bytes(spherical: bool) -> Vec<u8> {
    use e57::{E57Writer, Record, RecordValue};
    let mut sink = Cursor::new(Vec::new());
    let mut w = E57Writer::new(&mut sink, "seed-file").expect("E57 writer");
    {
        let proto = if spherical {
            vec![
                Record::SPHERICAL_AZIMUTH_F32,
                Record::SPHERICAL_ELEVATION_F32,
                Record::SPHERICAL_RANGE_F32,
            ]
        } else {
            vec![
                Record::CARTESIAN_X_F32,
                Record::CARTESIAN_Y_F32,
                Record::CARTESIAN_Z_F32,
                Record::COLOR_RED_U8,
                Record::COLOR_GREEN_U8,
                Record::COLOR_BLUE_U8,
            ]
        };
        let mut pc = w.add_pointcloud("seed-scan", proto).expect("E57 scan");
        pc.set_transform(Some(e57::Transform {
            rotation: e57::Quaternion {
                w: 1.0,
                x: 0.0,
                y: 0.0,
                z: 0.0,
            },
            translation: e57::Translation {
                x: 0.5,
                y: 0.0,
                z: 2.0,
            },
        }));
        for (q, c) in patch() {
            let v: Vec<RecordValue> = if spherical {
                vec![
                    RecordValue::Single(q[0]),
                    RecordValue::Single(q[1]),
                    RecordValue::Single(1.0 + q[2]),
                ]
            } else {
                let mut v: Vec<_> = q.iter().map(|x| RecordValue::Single(*x)).collect();
                v.extend(c.iter().map(|x| RecordValue::Integer(*x as i64)));
                v
            };
            pc.add_point(v).expect("E57 point");
        }
        pc.finalize().expect("E57 scan end");
    }
    w.finalize().expect("E57 end");
    drop(w);
    sink.into_inner()
}

fn zip(name: &str, inner: &[u8]) -> Vec<u8> {
    let mut z = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    z.start_file(name, opts).expect("zip entry");
    z.write_all(inner).expect("zip data");
    z.finish().expect("zip end").into_inner()
}

fn splat_set() -> SplatSet {
    let mut set = SplatSet {
        degree: 2,
        splats: Vec::new(),
        has_color: true,
        source_bbox: Some((glam::Vec3::ZERO, glam::Vec3::ONE)),
        sensors: Vec::new(),
    };
    for (q, c) in patch().into_iter().step_by(7) {
        let mut coeffs = [0.0; asplat_core::poly::MAX_COEFFS];
        coeffs[3] = 0.3;
        coeffs[5] = 0.3;
        set.splats.push(Splat {
            origin: glam::Vec3::from(q),
            normal: glam::Vec3::Z,
            u: glam::Vec3::X,
            radius: 0.15,
            h: 0.05,
            coeffs,
            color: c,
            clip: asplat_core::Clip::NONE,
        });
    }
    set
}

/// [`splat_set`] with clip lines on its second and fourth splats (the
/// splat file's `clip` element, the compact file's clip records).
fn clipped_set() -> SplatSet {
    let mut set = splat_set();
    set.splats[1].clip = asplat_core::Clip {
        dir: [0.6, 0.8],
        offset: 0.3,
    };
    set.splats[3].clip = asplat_core::Clip {
        dir: [-1.0, 0.0],
        offset: 0.55,
    };
    set
}

fn splats(dir: &Path, set: &SplatSet) -> std::io::Result<Vec<u8>> {
    let tmp = dir.join("seed-splats.ply");
    asplat_io::write_splats(&tmp, set).map_err(std::io::Error::other)?;
    let b = std::fs::read(&tmp)?;
    std::fs::remove_file(&tmp)?;
    Ok(b)
}

fn main() -> std::io::Result<()> {
    let dir: PathBuf = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("fuzz/corpus"));
    std::fs::create_dir_all(&dir)?;
    put(&dir, "ply", "ascii.ply", &ply_ascii())?;
    put(&dir, "ply", "le.ply", &ply_binary(false))?;
    put(&dir, "ply", "be.ply", &ply_binary(true))?;
    put(&dir, "obj", "patch.obj", &obj())?;
    put(&dir, "xyz", "patch.xyz", &xyz())?;
    put(&dir, "ifs", "patch.ifs", &ifs())?;
    for d in ["ascii", "binary", "binary_compressed"] {
        put(&dir, "pcd", &format!("{d}.pcd"), &pcd(d))?;
    }
    put(&dir, "las", "v12_f0.las", &las((1, 2), 0, false))?;
    put(&dir, "las", "v12_f3.las", &las((1, 2), 3, false))?;
    put(&dir, "las", "v14_f7.las", &las((1, 4), 7, false))?;
    put(&dir, "las", "v12_f3.laz", &las((1, 2), 3, true))?;
    put(&dir, "e57", "cartesian.e57", &e57_bytes(false))?;
    put(&dir, "e57", "spherical.e57", &e57_bytes(true))?;
    put(
        &dir,
        "zip",
        "ply.zip",
        &zip("patch.ply", &ply_binary(false)),
    )?;
    put(&dir, "zip", "obj.zip", &zip("patch.obj", &obj()))?;
    put(&dir, "conf", "scans.conf", b"camera 0 0 0 0 0 0 1\nbmesh a.ply 0 0 0 0 0 0 1\nbmesh b.ply 0.1 0 0 0 0.7071068 0 0.7071068\n")?;
    put(&dir, "splats", "quadrics.ply", &splats(&dir, &splat_set())?)?;
    put(
        &dir,
        "splats",
        "clipped.ply",
        &splats(&dir, &clipped_set())?,
    )?;
    for (name, set, zstd) in [
        ("quadrics.asz", splat_set(), false),
        ("quadrics-zstd.asz", splat_set(), true),
        ("clipped.asz", clipped_set(), false),
    ] {
        let b = asplat_io::compact::encode(&set, zstd).map_err(std::io::Error::other)?;
        put(&dir, "compact", name, &b)?;
    }
    // layout 3, entropy coded
    for (name, set) in [
        ("quadrics-v3.asz", splat_set()),
        ("clipped-v3.asz", clipped_set()),
    ] {
        let layout = asplat_io::compact::Layout::default();
        let b = asplat_io::compact::encode_as(&set, &layout).map_err(std::io::Error::other)?;
        put(&dir, "compact", name, &b)?;
    }
    Ok(())
}
