//! Pictures with known answers.
use asplat_core::{synth, SplatSet};
use asplat_render::{Camera, Image, RenderConfig, SplatRenderer, View};
use glam::Vec3;

fn render(set: &SplatSet, cam: &Camera) -> Image {
    let mut r = SplatRenderer::new(set);
    let mut img = Image::default();
    r.render(cam, &RenderConfig::default(), &mut img);
    img
}

use asplat_core::testing::fit_hole_free as fit;

#[test]
fn sphere_silhouette_matches_the_analytic_one_within_a_pixel() {
    let cloud = synth::sphere(20_000, 1.0, 5);
    let set = fit(&cloud, 2);
    let cam = Camera::framing(
        Vec3::splat(-1.0),
        Vec3::splat(1.0),
        &View::default(),
        200,
        160,
    );
    let img = render(&set, &cam);
    let (w, h) = (200usize, 160usize);
    // analytic: does the pixel's ray hit the unit sphere?
    let inside = |x: i64, y: i64| -> bool {
        let d = cam.ray_dir(x as f32, y as f32).normalize();
        let oc = cam.eye;
        let b = oc.dot(d);
        b * b - (oc.length_squared() - 1.0) >= 0.0
    };
    let mut bad = 0;
    let mut mismatched = 0;
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            let ours = img.depth[y as usize * w + x as usize].is_finite();
            let want = inside(x, y);
            if ours != want {
                mismatched += 1;
                // allowed only on the analytic silhouette: a neighbour differs
                let edge = (-1..=1).any(|dy| (-1..=1).any(|dx| inside(x + dx, y + dy) != want));
                if !edge {
                    bad += 1;
                    eprintln!("pixel ({x}, {y}): ours {ours}, analytic {want}");
                }
            }
        }
    }
    assert_eq!(
        bad, 0,
        "{mismatched} pixels differ, {bad} of them off the silhouette"
    );
}

#[test]
fn a_plane_renders_alike_for_every_degree() {
    let cloud = synth::height_field(60, |x, y| 0.2 * x - 0.1 * y, 3);
    let view = View {
        azimuth: 20.0,
        elevation: 50.0,
        up: asplat_render::UpAxis::Z,
        ..View::default()
    };
    let (lo, hi) = cloud.bbox();
    let cam = Camera::framing(lo, hi, &view, 160, 120);
    let base = render(&fit(&cloud, 1), &cam);
    for degree in 2..=4 {
        let img = render(&fit(&cloud, degree), &cam);
        let cov_a = base.covered();
        let cov_b = img.covered();
        assert!(
            (cov_a as i64 - cov_b as i64).abs() as f64 <= 0.001 * cov_a as f64,
            "degree {degree}: {cov_a} vs {cov_b} pixels"
        );
        let maxdiff = base
            .rgb
            .iter()
            .zip(&img.rgb)
            .map(|(a, b)| (*a as i32 - *b as i32).abs())
            .max()
            .unwrap();
        let c = asplat_render::compare::compare(&base.rgb, &img.rgb, 160, 120).expect("same size");
        assert!(
            c.psnr > 45.0,
            "degree {degree}: PSNR {} (max diff {maxdiff})",
            c.psnr
        );
    }
}

#[test]
fn output_is_the_same_whatever_the_thread_count() {
    let cloud = synth::blob(20_000, 9);
    let set = fit(&cloud, 3);
    let (lo, hi) = set.bbox();
    let cam = Camera::framing(lo, hi, &View::default(), 128, 96);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| render(&set, &cam));
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap()
        .install(|| render(&set, &cam));
    assert!(one.covered() > 1000);
    assert_eq!(one, three);
}

#[test]
fn blob_matches_its_golden_image() {
    let cloud = synth::blob(20_000, 9);
    let set = fit(&cloud, 2);
    let (lo, hi) = set.bbox();
    let cam = Camera::framing(
        lo,
        hi,
        &View {
            azimuth: 35.0,
            ..View::default()
        },
        96,
        96,
    );
    let img = render(&set, &cam);
    let golden = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/blob_d2_96.rgb");
    if std::env::var("ASPLAT_BLESS").is_ok() {
        std::fs::write(golden, &img.rgb).unwrap();
    }
    let want = std::fs::read(golden).expect("golden image (ASPLAT_BLESS=1 writes it)");
    let c = asplat_render::compare::compare(&want, &img.rgb, 96, 96).expect("same size");
    // threshold set on this x86-64 CPU; other CPUs may round a few pixels differently
    assert!(
        c.psnr > 40.0 && c.hole_fraction < 0.002,
        "PSNR {} holes {}",
        c.psnr,
        c.hole_fraction
    );
}
