//! Readers and the splat file against hand-made files.
use asplat_core::{Splat, SplatSet};
use asplat_io::{read_any, read_cloud, read_splats, write_splats, Loaded};
use glam::Vec3;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("asplat-io-tests-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn err_of(p: &Path) -> String {
    match read_any(p) {
        Ok(_) => panic!("{} should fail", p.display()),
        Err(e) => e.to_string(),
    }
}

const PTS: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.5],
    [1.0, 1.0, -0.25],
];

/// Binary PLY with property order z, conf, x, nx.., y, colours, in LE or BE.
fn binary_ply(big: bool) -> Vec<u8> {
    let fmt = if big {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let mut out = format!(
        "ply\nformat {fmt} 1.0\ncomment made by a test\nelement vertex 4\nproperty double z\nproperty float confidence\nproperty float x\nproperty float nx\nproperty float ny\nproperty float nz\nproperty float y\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement range_grid 2\nproperty list uchar int vertex_indices\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n"
    )
    .into_bytes();
    let f32b = |v: f32| {
        if big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    for (i, p) in PTS.iter().enumerate() {
        let z = p[2] as f64;
        out.extend(if big {
            z.to_be_bytes()
        } else {
            z.to_le_bytes()
        });
        out.extend(f32b(0.5));
        out.extend(f32b(p[0]));
        // non-unit normal (0, 0, 3); the last one zero
        let nz = if i == 3 { 0.0 } else { 3.0 };
        out.extend(f32b(0.0));
        out.extend(f32b(0.0));
        out.extend(f32b(nz));
        out.extend(f32b(p[1]));
        out.extend([10 * i as u8, 20, 30]);
    }
    // range_grid: one list of 1 item, one empty
    out.push(1);
    out.extend(if big {
        7i32.to_be_bytes()
    } else {
        7i32.to_le_bytes()
    });
    out.push(0);
    // one quad face
    out.push(4);
    for i in [0u32, 1, 3, 2] {
        out.extend(if big {
            i.to_be_bytes()
        } else {
            i.to_le_bytes()
        });
    }
    out
}

fn check_cloud(c: &asplat_core::PointCloud) {
    assert_eq!(c.len(), 4);
    for (p, q) in c.positions.iter().zip(PTS) {
        assert_eq!(p.to_array(), q);
    }
    let n = c.normals.as_ref().expect("normals");
    assert_eq!(n[0], Vec3::Z);
    assert_eq!(n[3], Vec3::ZERO, "zero normal stays unknown");
    assert_eq!(c.colors.as_ref().unwrap()[2], [20, 20, 30]);
    assert_eq!(c.faces, vec![[0, 1, 3], [0, 3, 2]]);
}

#[test]
fn binary_ply_both_endians_any_order_extra_elements() {
    for big in [false, true] {
        let p = write(&format!("b{big}.ply"), &binary_ply(big));
        let (c, dropped) = read_cloud(&p).unwrap();
        assert_eq!(dropped, 0);
        check_cloud(&c);
    }
}

#[test]
fn ascii_ply_with_tristrips_float_colours_and_nan() {
    let text = "ply\r\nformat ascii 1.0\r\nelement vertex 5\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\nproperty float red\r\nproperty float green\r\nproperty float blue\r\nelement tristrips 1\r\nproperty list int int vertex_indices\r\nend_header\r\n\
0 0 0 1 0 0\r\n1 0 0 0 1 0\r\n0 1 0.5 0 0 1\r\n1 1 -0.25 0.5 0.5 0.5\r\nnan 0 0 0 0 0\r\n6 0 1 2 3 -1 3\r\n";
    let p = write("a.ply", text.as_bytes());
    let (c, dropped) = read_cloud(&p).unwrap();
    assert_eq!(dropped, 1);
    assert_eq!(c.len(), 4);
    assert_eq!(c.colors.as_ref().unwrap()[0], [255, 0, 0]);
    assert_eq!(c.colors.as_ref().unwrap()[3], [128, 128, 128]);
    // strip 0 1 2 3: (0,1,2), (2,1,3); the lone 3 makes none
    assert_eq!(c.faces, vec![[0, 1, 2], [2, 1, 3]]);
}

#[test]
fn obj_and_xyz() {
    let obj = "# test\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0.5 0 0 1\nv 1 1 -0.25 1 1 1\nvn 0 0 2\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\nf 1/1/1 2/2/2 4/4/4 3/3/3\n";
    let (c, _) = read_cloud(&write("m.obj", obj.as_bytes())).unwrap();
    assert_eq!(c.len(), 4);
    assert_eq!(c.faces.len(), 2);
    assert_eq!(c.normals.as_ref().unwrap()[0], Vec3::Z);
    assert_eq!(c.colors.as_ref().unwrap()[3], [255, 255, 255]);
    let xyz = "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0.5 0 0 1\n";
    let (c, _) = read_cloud(&write("p.xyz", xyz.as_bytes())).unwrap();
    assert_eq!(c.len(), 3);
    assert!(c.normals.is_some());
    let xyzc = "0 0 0 255 0 0\n1 0 0 0 128 0\n0 1 0.5 0 0 9\n";
    let (c, _) = read_cloud(&write("c.xyz", xyzc.as_bytes())).unwrap();
    assert!(c.normals.is_none());
    assert_eq!(c.colors.as_ref().unwrap()[1], [0, 128, 0]);
}

#[test]
fn malformed_files_name_the_file_and_the_problem() {
    let full = binary_ply(false);
    let cut = write("cut.ply", &full[..full.len() - 30]);
    let e = err_of(&cut);
    assert!(e.contains("cut.ply") && e.contains("truncated"), "{e}");

    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n";
    let e = err_of(&write("short.ply", text.as_bytes()));
    assert!(e.contains("short.ply") && e.contains("ends early"), "{e}");

    let text = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n";
    let e = err_of(&write("long.ply", text.as_bytes()));
    assert!(e.contains("more data than the header declares"), "{e}");

    // absurd counts give an error, not an allocation failure
    let text = "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    let e = err_of(&write("huge.ply", text.as_bytes()));
    assert!(e.contains("truncated"), "{e}");
    let mut ifs = Vec::new();
    let push_str = |b: &mut Vec<u8>, s: &str| {
        b.extend((s.len() as u32 + 1).to_le_bytes());
        b.extend(s.as_bytes());
        b.push(0);
    };
    push_str(&mut ifs, "IFS");
    ifs.extend(1.0f32.to_le_bytes());
    push_str(&mut ifs, "m");
    push_str(&mut ifs, "VERTICES");
    ifs.extend(u32::MAX.to_le_bytes());
    ifs.extend([0u8; 24]);
    let e = err_of(&write("huge.ifs", &ifs));
    assert!(e.contains("truncated"), "{e}");

    let e = err_of(&write("empty.ply", b""));
    assert!(e.contains("empty"), "{e}");
    let e = err_of(&write("what.dat", b"hello world"));
    assert!(e.contains("unknown format"), "{e}");
    let e = err_of(&tmp("does-not-exist.ply"));
    assert!(e.contains("does-not-exist.ply"), "{e}");
    let e = err_of(&write(
        "noend.ply",
        b"ply\nformat ascii 1.0\nelement vertex 1\n",
    ));
    assert!(e.contains("end_header"), "{e}");
    let e = err_of(&write("bad.obj", b"v 0 0 x\n"));
    assert!(e.contains("line 1") && e.contains("'x'"), "{e}");
    let e = err_of(&write("bad.xyz", b"0 0 0\n1 1\n"));
    assert!(e.contains("line 2"), "{e}");
    let text = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n3 0 1 2\n";
    let e = err_of(&write("face.ply", text.as_bytes()));
    assert!(e.contains("refers to vertex"), "{e}");
}

fn sample_set(degree: usize, color: bool) -> SplatSet {
    let k = asplat_core::poly::num_coeffs(degree);
    let splats = (0..50)
        .map(|i| {
            let t = i as f32 * 0.37;
            let n = Vec3::new(t.sin(), t.cos(), 0.3).normalize();
            let u = n.any_orthonormal_vector();
            let mut coeffs = [0.0f32; 15];
            for (j, c) in coeffs.iter_mut().enumerate().take(k) {
                *c = (j as f32 + t).sin() * 10f32.powi(j as i32 % 4);
            }
            Splat {
                origin: Vec3::new(t, -t * 0.5, 1.0 / (1.0 + t)),
                normal: n,
                u,
                radius: 0.01 + t * 1e-3,
                h: 0.008 + t * 1e-3,
                coeffs,
                color: [i as u8, 2 * i as u8, 255 - i as u8],
                // every third disc clipped (the file's `clip` element)
                clip: match i % 3 {
                    0 => asplat_core::Clip {
                        dir: [(2.0 * t).cos(), (2.0 * t).sin()],
                        offset: 0.1 + 0.01 * i as f32,
                    },
                    _ => asplat_core::Clip::NONE,
                },
            }
        })
        .collect();
    SplatSet {
        degree,
        splats,
        has_color: color,
        source_bbox: Some((Vec3::new(-1.0, -2.0, -3.0), Vec3::new(1.0, 2.5, 3.25))),
        sensors: if color {
            vec![Vec3::new(0.5, 7.25, -3.0), Vec3::new(-1.0, 0.0, 2.0)]
        } else {
            Vec::new()
        },
    }
}

/// A byte budget's fixed part (`fixed_len`): with it and the records, a
/// file of up to `max` splats, clipped or not, is never larger than
/// counted, and for the splat file the count is tight to the digits its
/// counts can take; for the compact file (layout 2, whose records are of
/// one size) it is the file with no splat.
#[test]
fn fixed_part_and_records_bound_the_file() {
    let layout = asplat_io::compact::Layout::Fixed { zstd: false };
    for path in ["budget.ply", "budget.asz"] {
        let p = std::path::Path::new(path);
        assert!(asplat_io::fixed_records(p, &layout));
        for degree in [2, 4] {
            let set = sample_set(degree, true);
            let per = asplat_io::record_len(p, degree, true, &layout);
            let per_clip = asplat_io::clip_record_len(p, &layout);
            let fixed = asplat_io::fixed_len(p, &set, set.len(), &layout).unwrap();
            for n in [1, 9, 10, 50] {
                let part = SplatSet {
                    splats: set.splats[..n].to_vec(),
                    ..set.clone()
                };
                let bytes = asplat_io::encoded_len(p, &part, &layout).unwrap();
                let counted = fixed + n * per + part.clipped() * per_clip;
                assert!(
                    bytes <= counted,
                    "{path} degree {degree}, {n}: {bytes} > {counted}"
                );
                // the slack is the counts' digits (every part here holds a
                // clipped splat, so the clip table's header is counted)
                assert!(
                    counted - bytes <= 4,
                    "{path} degree {degree}, {n}: {bytes} of {counted}"
                );
            }
        }
    }
}

#[test]
fn splat_file_round_trip_is_exact() {
    for degree in 1..=4 {
        for color in [false, true] {
            let mut set = sample_set(degree, color);
            if !color {
                for s in &mut set.splats {
                    s.color = [0; 3];
                }
            }
            let p = tmp(&format!("s{degree}{color}.ply"));
            write_splats(&p, &set).unwrap();
            let back = read_splats(&p).unwrap();
            assert_eq!(back, set);
            match read_any(&p).unwrap() {
                Loaded::Splats(s) => assert_eq!(s.degree, degree),
                Loaded::Points(_) => panic!("splat file read as points"),
            }
            assert!(read_cloud(&p)
                .unwrap_err()
                .to_string()
                .contains("splat file"));
        }
    }
}

/// Writes a good quadric set without colours (17 floats a splat), then
/// overwrites float `field` of splat `i` with `v`: a file the writer would
/// refuse to make.
fn write_damaged(p: &Path, i: usize, field: usize, v: f32) {
    write_splats(p, &sample_set(2, false)).unwrap();
    let mut bytes = std::fs::read(p).unwrap();
    let body = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let at = body + (i * 17 + field) * 4;
    bytes[at..at + 4].copy_from_slice(&v.to_le_bytes());
    std::fs::write(p, bytes).unwrap();
}

#[test]
fn splat_file_validation() {
    // the writer refuses what the reader would refuse, and writes nothing
    let mut set = sample_set(2, false);
    set.splats[3].normal = Vec3::new(0.0, 0.0, 2.0);
    let p = tmp("refused.ply");
    let e = write_splats(&p, &set).unwrap_err().to_string();
    assert!(e.contains("splat 3") && e.contains("unit"), "{e}");
    assert!(!p.exists());

    let p = tmp("badn.ply");
    write_damaged(&p, 3, 5, 2.0); // n_z = 2
    let e = read_splats(&p).unwrap_err().to_string();
    assert!(e.contains("splat 3") && e.contains("unit"), "{e}");

    let p = tmp("badc.ply");
    write_damaged(&p, 1, 11 + 2, f32::NAN); // c2
    assert!(read_splats(&p)
        .unwrap_err()
        .to_string()
        .contains("non-finite"));

    // degree comment that disagrees with the coefficient count
    let set = sample_set(2, false);
    let p = tmp("badd.ply");
    write_splats(&p, &set).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    let s = String::from_utf8_lossy(&bytes).replacen("asplat degree 2", "asplat degree 3", 1);
    let mut fixed = s.as_bytes()[..s.find("end_header").unwrap()].to_vec();
    let body_at = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap();
    fixed.extend_from_slice(&bytes[body_at..]);
    std::fs::write(&p, fixed).unwrap();
    assert!(read_splats(&p)
        .unwrap_err()
        .to_string()
        .contains("degree 3"));
}

#[test]
fn failed_write_leaves_no_file() {
    let set = sample_set(2, false);
    let p = tmp("no-such-dir").join("out.ply");
    assert!(write_splats(&p, &set).is_err());
    assert!(!p.exists());
}

#[test]
fn shared_models_read_with_the_documented_counts() {
    let Some(dir) = asplat_core::testing::shared_data() else {
        return;
    };
    let dir = dir.as_path();
    // (file, vertices, faces) from shared/data/README.md
    for (f, nv, nf) in [
        ("bunny.ply", 35_947, 69_451),
        ("igea.ply", 134_345, 268_686),
        ("horse.zip", 48_485, 96_966),
        ("dragon_res3.ply", 22_998, 47_794),
        ("armadillo.obj", 49_990, 99_976),
        ("armadillo_low.xyz", 12_267, 0),
        ("angel.ifs", 9_849, 19_720),
    ] {
        let (c, dropped) = read_cloud(&dir.join(f)).unwrap();
        assert_eq!((c.len(), dropped), (nv, 0), "{f}");
        assert_eq!(c.faces.len(), nf, "{f}");
        if f.starts_with("horse") || f.starts_with("dragon") || f.ends_with(".xyz") {
            let n = c.normals.as_ref().expect(f);
            assert!(n
                .iter()
                .all(|v| v.length() == 0.0 || (v.length() - 1.0).abs() < 1e-5));
        }
    }
}

#[test]
fn scanner_formats_read_with_their_attributes() {
    use asplat_core::testing::shared_file;
    let (Some(las), Some(laz), Some(pcd)) = (
        shared_file("autzen_trim.las"),
        shared_file("autzen_trim.laz"),
        shared_file("table_scene_mug_stereo_textured.pcd"),
    ) else {
        return;
    };
    // LAS and LAZ hold the same points: same cloud, colours, offset
    let (a, _) = asplat_io::read_cloud(&las).unwrap();
    let (b, _) = asplat_io::read_cloud(&laz).unwrap();
    assert_eq!(a.len(), 110_000);
    assert_eq!(a.positions, b.positions);
    assert_eq!(a.colors, b.colors);
    assert_eq!(a.offset, b.offset);
    assert!(a.intensity.is_some() && a.classification.is_some());
    assert_eq!(a.up, Some(glam::Vec3::Z));
    // re-centred: georeferenced coordinates (~6e5 ft) come back exactly
    // enough to hold the file's 0.01 ft scale
    assert!(a.offset.x > 1e5, "offset {:?}", a.offset);
    let (lo, hi) = a.bbox();
    assert!(lo.abs().max(hi.abs()).max_element() < 1e4);
    // 16-bit colour scaled to 8 bits: not all dark
    let c = a.colors.as_ref().unwrap();
    assert!(c.iter().any(|x| x.iter().any(|&v| v > 100)));
    // PCD binary_compressed, organised 640 × 480 with NaN samples
    let (p, dropped) = asplat_io::read_cloud(&pcd).unwrap();
    assert_eq!(dropped, 97_920);
    assert_eq!(p.len(), 307_200 - 97_920);
    assert!(p.colors.is_some());
    assert_eq!(p.sensors, vec![glam::Vec3::ZERO], "VIEWPOINT 0 0 0 1 0 0 0");
}

/// A LAS or LAZ cut short (in its header, its point data) is an error
/// that names the file and says it is truncated.
#[test]
fn a_truncated_las_or_laz_says_so() {
    for name in ["autzen_trim.las", "autzen_trim.laz"] {
        let Some(file) = asplat_core::testing::shared_file(name) else {
            return;
        };
        let bytes = std::fs::read(file).unwrap();
        for cut in [300, 2_000, 3_000] {
            let p = write(&format!("cut{cut}_{name}"), &bytes[..cut]);
            let e = err_of(&p);
            assert!(e.contains(&format!("cut{cut}_{name}")), "{e}");
            assert!(e.contains("truncated"), "{e}");
        }
    }
}

/// A LAZ whose compressed points turn to 0xFF bytes asks the GPS time
/// decoder to switch sequences at every symbol; laz 0.13 recursed on each
/// switch and overflowed the stack, aborting the process (the vendored
/// laz bounds it). Now a clean error naming the file.
#[test]
fn a_laz_with_a_corrupt_gps_time_stream_is_an_error_not_a_crash() {
    let Some(laz) = asplat_core::testing::shared_file("autzen_trim.laz") else {
        return;
    };
    let mut bytes = std::fs::read(laz).unwrap();
    let offset = u32::from_le_bytes(bytes[96..100].try_into().unwrap()) as usize;
    let record = u16::from_le_bytes(bytes[105..107].try_into().unwrap()) as usize;
    // past the chunk table's offset and the first, raw point
    let start = offset + 8 + record + 200;
    let end = (start + 65_536).min(bytes.len() - 1_000);
    bytes[start..end].fill(0xFF);
    let p = write("corrupt_gps.laz", &bytes);
    let e = err_of(&p);
    assert!(e.contains("corrupt_gps.laz"), "{e}");
    assert!(e.contains("GPS time"), "{e}");
}

#[test]
fn e57_scans_read_and_a_bad_checksum_is_refused() {
    use asplat_core::testing::shared_file;
    let Some(bunny) = shared_file("e57/bunnyFloat.e57") else {
        return;
    };
    let dir = bunny.parent().unwrap();
    let (b, _) = asplat_io::read_cloud(&bunny).unwrap();
    assert_eq!(b.len(), 30_571);
    assert_eq!(b.sensors.len(), 1);
    let (rgb, _) = asplat_io::read_cloud(&dir.join("tinyCartesianFloatRgb.e57")).unwrap();
    assert!(rgb.colors.is_some() && !rgb.is_empty());
    // spherical coordinates come out Cartesian: every point at range ≤ 1
    let (sph, _) = asplat_io::read_cloud(&dir.join("tiny_spherical.e57")).unwrap();
    assert!(!sph.is_empty());
    for p in &sph.positions {
        let r = (p.as_dvec3() + sph.offset).length();
        assert!(r <= 1.0 + 1e-4, "range {r}");
    }
    let e = asplat_io::read_cloud(&dir.join("corrupt_crc.e57"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("corrupt_crc.e57") && e.contains("checksum"),
        "{e}"
    );
}

#[test]
fn pcd_ascii_and_binary_agree_and_corrupt_ones_are_errors() {
    let head = |data: &str| {
        format!("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 1 2 3 1 0 0 0\nPOINTS 3\nDATA {data}\n")
    };
    let pts = [[0.0f32, 1.0, 2.0], [3.0, 4.0, 5.0], [6.0, 7.0, 8.5]];
    let rgb = [0x00ff_0000u32, 0x0000_ff00, 0x0000_00ff];
    let mut ascii = head("ascii");
    for (p, c) in pts.iter().zip(rgb) {
        ascii += &format!("{} {} {} {:e}\n", p[0], p[1], p[2], f32::from_bits(c));
    }
    let mut bin = head("binary").into_bytes();
    for (p, c) in pts.iter().zip(rgb) {
        for v in p {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        bin.extend_from_slice(&c.to_le_bytes());
    }
    let d = tmp("pcd");
    std::fs::create_dir_all(&d).unwrap();
    let (pa, pb) = (d.join("a.pcd"), d.join("b.pcd"));
    std::fs::write(&pa, ascii).unwrap();
    std::fs::write(&pb, &bin).unwrap();
    let (a, _) = asplat_io::read_cloud(&pa).unwrap();
    let (b, _) = asplat_io::read_cloud(&pb).unwrap();
    assert_eq!(a.positions, b.positions);
    assert_eq!(a.positions[2], glam::Vec3::new(6.0, 7.0, 8.5));
    assert_eq!(a.colors, Some(vec![[255, 0, 0], [0, 255, 0], [0, 0, 255]]));
    assert_eq!(a.colors, b.colors);
    assert_eq!(a.sensors, vec![glam::Vec3::new(1.0, 2.0, 3.0)]);
    // truncated binary, an unknown field type: one-line errors naming the file
    std::fs::write(&pb, &bin[..bin.len() - 5]).unwrap();
    let e = asplat_io::read_cloud(&pb).unwrap_err().to_string();
    assert!(e.contains("b.pcd") && e.contains("truncated"), "{e}");
    std::fs::write(&pb, head("ascii").replace("TYPE F F F F", "TYPE F F F Q")).unwrap();
    let e = asplat_io::read_cloud(&pb).unwrap_err().to_string();
    assert!(e.contains("unknown field type"), "{e}");
}

#[test]
fn conf_places_every_scan_and_names_a_missing_one() {
    let d = tmp("conf");
    std::fs::create_dir_all(&d).unwrap();
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 0 0\n0 1 0\n0 0 1\n";
    std::fs::write(d.join("s.ply"), ply).unwrap();
    // the second scan turned 90° about z (q = (0, 0, sin 45°, cos 45°)) and moved
    std::fs::write(
        d.join("set.conf"),
        "camera 0 0 0 0 0 0 1\nbmesh s.ply 0 0 0 0 0 0 1\nbmesh s.ply 10 0 0 0 0 0.70710678 0.70710678\n",
    )
    .unwrap();
    let (c, _) = asplat_io::read_cloud(&d.join("set.conf")).unwrap();
    assert_eq!(c.len(), 6);
    // Rᵀ turns x to −y: (1, 0, 0) → (0, −1, 0) + (10, 0, 0)
    assert!(
        (c.positions[3] - glam::Vec3::new(10.0, -1.0, 0.0)).length() < 1e-5,
        "{}",
        c.positions[3]
    );
    std::fs::write(d.join("bad.conf"), "bmesh missing.ply 0 0 0 0 0 0 1\n").unwrap();
    let e = asplat_io::read_cloud(&d.join("bad.conf"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.conf") && e.contains("missing.ply"), "{e}");
}
