//! Layout 3 of the compact file (entropy coded): what it decodes to stays
//! within its quantisation of the full splats, it is smaller than layout
//! 2, and a damaged file is an error, never a panic.
mod common;

use asplat_core::SplatSet;
use asplat_io::compact::{decode, encode, encode_as, patch_bound, Layout, Precision};
use common::fitted;
use glam::DVec3;

/// [`fitted`], every third splat clipped where `clipped`.
fn fitted_clipped(degree: usize, clipped: bool) -> SplatSet {
    let mut set = fitted(degree);
    if clipped {
        for (i, s) in set
            .splats
            .iter_mut()
            .enumerate()
            .filter(|(i, _)| i % 3 == 0)
        {
            let t = i as f32 * 0.7;
            s.clip = asplat_core::Clip {
                dir: [t.cos(), t.sin()],
                offset: (i % 7) as f32 / 8.0,
            };
        }
    }
    set
}

fn median_radius(set: &SplatSet) -> f32 {
    let mut r: Vec<f32> = set.splats.iter().map(|s| s.radius).collect();
    r.sort_by(f32::total_cmp);
    r[r.len() / 2]
}

/// Each decoded splat (the file reorders them) matched to the full one of
/// the nearest origin: the origin within the grid's half diagonal, the
/// normal within the octahedral step, the radius within half its log
/// step, the colour and clip exact in count, and every sampled point of
/// the full patch within [`patch_bound`] (plus the refit's 1e-3 R) of the
/// decoded patch, for every degree.
#[test]
fn layout3_stays_within_its_quantisation() {
    for degree in 1..=4 {
        let set = fitted_clipped(degree, true);
        let r_med = median_radius(&set);
        let p = Precision {
            tolerance: Some(r_med / 1024.0),
            ..Precision::default()
        };
        let back = decode(&encode_as(&set, &Layout::Entropy(p)).unwrap()).unwrap();
        assert_eq!(back.len(), set.len());
        assert_eq!(back.degree, degree);
        assert_eq!(back.source_bbox, set.source_bbox);
        assert_eq!(back.sensors, set.sensors);
        assert_eq!(back.clipped(), set.clipped());
        let grid = p.position * r_med;
        let bound = patch_bound(degree, (r_med / 1024.0) as f64);
        let mut worst = 0.0f64;
        for b in &back.splats {
            let a = set
                .splats
                .iter()
                .min_by(|x, y| {
                    (x.origin - b.origin)
                        .length_squared()
                        .total_cmp(&(y.origin - b.origin).length_squared())
                })
                .unwrap();
            let d = (a.origin - b.origin).length();
            assert!(d <= 0.87 * grid * 1.001, "origin off by {d} (grid {grid})");
            let ang = a.normal.dot(b.normal).clamp(-1.0, 1.0).acos().to_degrees();
            assert!(ang < 0.6, "normal off by {ang}°");
            assert!((a.radius / b.radius).ln().abs() <= 0.5 / 128.0 + 1e-5);
            assert_eq!(a.color, b.color);
            let (fb, cb) = (b.frame(), b.coeffs_f64());
            for ring in [0.0, 0.5, 0.95] {
                for j in 0..8 {
                    let t = std::f64::consts::TAU * j as f64 / 8.0;
                    let r = a.radius as f64 * ring;
                    let q = a.surface_point(degree, r * t.cos(), r * t.sin());
                    let l: DVec3 = fb.to_local(q);
                    let h = asplat_core::poly::eval(degree, &cb, l.x, l.y);
                    worst = worst.max((l.z - h).abs() - bound - 1e-3 * a.radius as f64);
                }
            }
        }
        assert!(
            worst <= 0.0,
            "degree {degree}: patch off by {worst:e} past the bound"
        );
    }
}

/// Layout 3 takes fewer bytes than layout 2 for the same splats, at every
/// degree, and a finer tolerance takes more.
#[test]
fn layout3_is_smaller_than_layout2() {
    for degree in 1..=4 {
        let set = fitted_clipped(degree, false);
        let l2 = encode(&set, false).unwrap().len();
        let l3 = encode_as(&set, &Layout::default()).unwrap().len();
        assert!(l3 * 3 < l2 * 2, "degree {degree}: {l3} bytes against {l2}");
        let fine = Precision {
            tolerance: Some(median_radius(&set) / 8192.0),
            ..Precision::default()
        };
        let l3f = encode_as(&set, &Layout::Entropy(fine)).unwrap().len();
        assert!(l3f > l3, "degree {degree}: finer {l3f}, default {l3}");
    }
}

/// Every truncation, every flipped byte and a trailing byte give an error
/// or a set of valid splats, never a panic; the truncations and the
/// trailing byte, errors.
#[test]
fn damaged_layout3_is_refused() {
    let set = fitted_clipped(2, true);
    let bytes = encode_as(&set, &Layout::default()).unwrap();
    for cut in 0..bytes.len() {
        assert!(decode(&bytes[..cut]).is_err(), "truncated at {cut}");
    }
    let mut extra = bytes.clone();
    extra.push(0);
    assert!(decode(&extra).is_err());
    for i in 0..bytes.len() {
        for flip in [0x01u8, 0x80, 0xff] {
            let mut bad = bytes.clone();
            bad[i] ^= flip;
            if let Ok(s) = decode(&bad) {
                assert!(s
                    .splats
                    .iter()
                    .all(|s| s.radius > 0.0 && s.normal.is_finite()));
            }
        }
    }
}
