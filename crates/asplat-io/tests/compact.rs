//! The compact splat file (`.asz`): its size, and how close what it
//! decodes to is to the full splats (positions, normals, the surface).
mod common;

use asplat_io::compact::{decode, encode, record_bytes};
use asplat_io::{read_any, write_splats_as, Loaded};
use common::fitted;
use glam::DVec3;

/// A coloured quadric is 24 bytes; the header is small next to it.
#[test]
fn records_are_as_documented() {
    assert_eq!(record_bytes(2, true), 24);
    assert_eq!(record_bytes(2, false), 21);
    assert_eq!(record_bytes(1, true), 19);
    assert_eq!(record_bytes(4, true), 37);
    let set = fitted(2);
    let bytes = encode(&set, false).unwrap();
    // header: 16 + 24 (grid) + 16 (radius, h) + 4·6 (scales) + 25 (box)
    // + 2 + 12 (one sensor) + 4 (body length) = 123 bytes, then the clip
    // lines: a count and 6 bytes each
    let tail = 4 + 6 * set.clipped();
    assert_eq!(
        bytes.len(),
        123 + 24 * set.len() + tail,
        "{} splats",
        set.len()
    );
}

/// A clip line decodes to within its quantisation of the full one, on the
/// kept side: every point the full disc keeps by 0.02 R (the angle's step,
/// 1.4°, moves the line by 0.012 R at the rim) the decoded one keeps, and
/// every point it cuts by R/256 more (d rounds up) stays cut.
#[test]
fn clip_lines_decode_to_the_same_cut() {
    let mut set = fitted(2);
    for (i, s) in set.splats.iter_mut().enumerate() {
        let t = i as f32 * 0.7;
        s.clip = asplat_core::Clip {
            dir: [t.cos(), t.sin()],
            offset: (i % 7) as f32 / 8.0,
        };
    }
    let back = decode(&encode(&set, true).unwrap()).unwrap();
    assert_eq!(back.clipped(), set.clipped());
    for (a, b) in set.splats.iter().zip(&back.splats) {
        let (fa, fb) = (a.frame(), b.frame());
        let r = a.radius as f64;
        let line = |s: &asplat_core::Splat, l: DVec3| {
            s.clip.dir[0] as f64 * l.x + s.clip.dir[1] as f64 * l.y
                - s.clip.offset as f64 * s.radius as f64
        };
        for j in 0..200 {
            let (x, y) = (
                ((j * 37) % 200) as f64 / 100.0 - 1.0,
                (j % 20) as f64 / 10.0 - 1.0,
            );
            let p = fa.to_world(DVec3::new(0.9 * r * x, 0.9 * r * y, 0.0));
            let (la, lb) = (fa.to_local(p), fb.to_local(p));
            if line(a, la) < -0.02 * r {
                assert!(line(b, lb) <= 1e-9 * r, "a kept point is cut");
            }
            if line(a, la) > (0.02 + 1.0 / 256.0) * r {
                assert!(line(b, lb) > 0.0, "a cut point is kept");
            }
        }
    }
}

/// Decoded origins within 1e-4 of the diagonal (the grid gives 1e-5),
/// normals within 0.1°, radius within 0.1 %, colours exact, and every
/// point of every original patch (sampled on its disc) within 1e-3 of the
/// radius of the decoded patch, for every degree.
#[test]
fn decoded_splats_stay_on_the_full_ones() {
    for degree in 1..=4 {
        let set = fitted(degree);
        let diag = {
            let (lo, hi) = set.bbox();
            (hi - lo).length()
        };
        for zstd in [false, true] {
            let back = decode(&encode(&set, zstd).unwrap()).unwrap();
            assert_eq!(back.len(), set.len());
            assert_eq!(back.degree, degree);
            assert_eq!(back.source_bbox, set.source_bbox);
            assert_eq!(back.sensors, set.sensors);
            let mut worst = 0.0f64;
            for (a, b) in set.splats.iter().zip(&back.splats) {
                let d = (a.origin - b.origin).length() / diag;
                assert!(
                    d < 1e-4,
                    "degree {degree}: origin off by {d:e} of the diagonal"
                );
                let ang = a.normal.dot(b.normal).clamp(-1.0, 1.0).acos().to_degrees();
                assert!(ang < 0.1, "normal off by {ang}°");
                assert!((a.radius / b.radius - 1.0).abs() < 1e-3);
                assert_eq!(a.color, b.color);
                let fb = b.frame();
                let cb = b.coeffs_f64();
                for ring in [0.0, 0.5, 0.95] {
                    for j in 0..8 {
                        let t = std::f64::consts::TAU * j as f64 / 8.0;
                        let r = a.radius as f64 * ring;
                        let p = a.surface_point(degree, r * t.cos(), r * t.sin());
                        let l: DVec3 = fb.to_local(p);
                        let h = asplat_core::poly::eval(degree, &cb, l.x, l.y);
                        worst = worst.max((l.z - h).abs() / a.radius as f64);
                    }
                }
            }
            assert!(
                worst < 1e-3,
                "degree {degree}: surface off by {worst:e} radii"
            );
        }
    }
}

/// Written by name, read back by content; a damaged file is an error.
#[test]
fn asz_files_round_trip_and_damage_is_refused() {
    let dir = std::env::temp_dir().join(format!("asplat-compact-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("s.asz");
    let set = fitted(2);
    write_splats_as(&p, &set, &asplat_io::compact::Layout::Fixed { zstd: true }).unwrap();
    let Loaded::Splats(back) = read_any(&p).unwrap() else {
        panic!("an .asz file reads as splats");
    };
    assert_eq!(back.len(), set.len());
    let bytes = std::fs::read(&p).unwrap();
    for cut in [4, 40, bytes.len() - 1] {
        assert!(decode(&bytes[..cut]).is_err(), "truncated at {cut}");
    }
    let mut bad = bytes.clone();
    bad[8] = 9; // version 9
    assert!(decode(&bad).unwrap_err().contains("version 9"));
    let mut extra = bytes.clone();
    extra.push(0);
    assert!(decode(&extra).is_err());
    std::fs::remove_dir_all(&dir).ok();
}
