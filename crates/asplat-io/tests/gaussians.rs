//! The 3DGS export: the file's layout, and Gaussians that sit on their
//! patches and span their discs.
use asplat_core::testing::fit_hole_free;
use asplat_core::{poly, synth};
use asplat_io::gaussians::{encode_3dgs, gaussians, CURVED_PIECES, SH_C0, THICKNESS};

#[test]
fn the_header_is_the_de_facto_layout_with_no_comments() {
    let set = fit_hole_free(&synth::blob(3000, 2), 2);
    let gs = gaussians(&set);
    let b = encode_3dgs(&gs);
    let end = b.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    let head = std::str::from_utf8(&b[..end]).unwrap();
    let mut want = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\n",
        gs.len()
    );
    for p in "x y z nx ny nz f_dc_0 f_dc_1 f_dc_2 opacity scale_0 scale_1 scale_2 rot_0 rot_1 rot_2 rot_3".split(' ') {
        want += &format!("property float {p}\n");
    }
    want += "end_header\n";
    assert_eq!(head, want);
    assert_eq!(b.len(), end + gs.len() * 17 * 4);
    // the first record, stored before activation
    let f = |i: usize| f32::from_le_bytes(b[end + 4 * i..end + 4 * i + 4].try_into().unwrap());
    let g = gs[0];
    assert_eq!(f(0), g.center.x);
    assert!((f(6) - (g.rgb.x - 0.5) / SH_C0).abs() < 1e-6);
    assert!(
        (1.0 / (1.0 + (-f(9)).exp()) - g.opacity).abs() < 1e-6,
        "opacity is a logit"
    );
    assert!((f(10).exp() - g.scale.x).abs() < 1e-7, "scales are logs");
    let q = glam::Quat::from_xyzw(f(14), f(15), f(16), f(13));
    assert!(q.angle_between(g.rotation) < 1e-5, "rotation is w, x, y, z");
}

/// Every centre lies on its splat's patch (to 1e-5 of the diagonal), its
/// normal is the patch's, its thin axis is that normal, and the pieces of
/// one splat reach its rim: 2σ past the farthest centre covers the disc.
#[test]
fn gaussians_follow_their_patches() {
    for degree in 1..=3 {
        let set = fit_hole_free(&synth::blob(3000, 2), degree);
        let diag = {
            let (lo, hi) = set.bbox();
            (hi - lo).length() as f64
        };
        let gs = gaussians(&set);
        let per = if degree == 1 { 1 } else { CURVED_PIECES };
        assert_eq!(gs.len(), per * set.len());
        for (j, s) in set.splats.iter().enumerate() {
            let f = s.frame();
            let c = s.coeffs_f64();
            let mut reach = 0.0f64;
            for g in &gs[j * per..(j + 1) * per] {
                assert_eq!(g.splat as usize, j);
                let l = f.to_local(g.center.as_dvec3());
                let off = (l.z - poly::eval(degree, &c, l.x, l.y)).abs();
                assert!(off < 1e-5 * diag, "centre {off:e} off its patch");
                let thin = g.rotation * glam::Vec3::Z;
                assert!(thin.dot(g.normal) > 0.9999, "the thin axis is the normal");
                assert!((g.scale.z / g.scale.x - THICKNESS).abs() < 1e-6);
                reach = reach.max((l.x * l.x + l.y * l.y).sqrt() + 2.0 * g.scale.x as f64);
            }
            assert!(
                reach >= 0.999 * s.radius as f64,
                "splat {j}: pieces reach {reach}, R {}",
                s.radius
            );
        }
    }
}
