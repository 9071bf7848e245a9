//! The GPU renderer against the CPU one: same splat file, same view, the
//! same picture (PSNR ≥ 40 dB, hole fractions within 0.1 %).
//!
//! Needs an adapter: a GPU, or Mesa's lavapipe (`source
//! ../shared/ci/gpu-sw.sh`). Without one the tests say they were skipped,
//! unless `ASPLAT_REQUIRE_GPU=1`, which makes a missing adapter a failure
//! (CI sets it).
use asplat_core::{synth, PointCloud, SplatSet};
use asplat_gpu::{AdapterChoice, GpuContext, GpuRenderer};
use asplat_render::compare::compare;
use asplat_render::mesh::{render_mesh, vertex_normals};
use asplat_render::{Camera, Image, RenderConfig, SplatRenderer, View};
use std::path::Path;
use std::sync::Arc;

fn context() -> Option<Arc<GpuContext>> {
    match GpuContext::new(AdapterChoice::Any) {
        Ok(c) => {
            eprintln!("adapter: {}", c.describe());
            Some(Arc::new(c))
        }
        Err(e) => {
            if std::env::var("ASPLAT_REQUIRE_GPU").is_ok_and(|v| v == "1") {
                panic!("ASPLAT_REQUIRE_GPU=1 but {e}");
            }
            eprintln!("SKIPPED: {e} (install lavapipe: source ../shared/ci/gpu-sw.sh)");
            None
        }
    }
}

use asplat_core::testing::{fit_hole_free as fit, shared_file as data};

/// Renders `set` on both back ends from three views and checks they agree;
/// hole fractions are measured against `mesh`'s picture where given.
fn agree(
    ctx: &Arc<GpuContext>,
    name: &str,
    set: &SplatSet,
    cfg: &RenderConfig,
    mesh: Option<&PointCloud>,
) {
    let mut cpu = SplatRenderer::new(set);
    let mut gpu = GpuRenderer::new(ctx.clone(), set).unwrap();
    let (lo, hi) = set.bbox();
    for (az, el) in [(0.0, 15.0), (120.0, 15.0), (240.0, 30.0)] {
        let view = View {
            azimuth: az,
            elevation: el,
            ..View::default()
        };
        let cam = Camera::framing(lo, hi, &view, 256, 256);
        let mut a = Image::default();
        cpu.render(&cam, cfg, &mut a);
        let mut b = Image::default();
        gpu.render(&cam, cfg).unwrap();
        gpu.read_image(&cam, cfg, &mut b, true, true).unwrap();
        let c = compare(&a.rgb, &b.rgb, 256, 256).expect("same size");
        let n = (256 * 256) as f64;
        let (ca, cb) = (a.covered() as f64 / n, b.covered() as f64 / n);
        eprintln!(
            "{name} degree {} az {az}: PSNR {:.2} dB, SSIM {:.4}, covered CPU {:.4} GPU {:.4}",
            set.degree, c.psnr, c.ssim, ca, cb
        );
        if let Ok(dir) = std::env::var("ASPLAT_GPU_TEST_DUMP") {
            let f = |k: &str| {
                format!(
                    "{dir}/{}_{}_{az}_{k}.png",
                    name.replace(' ', "_"),
                    set.degree
                )
            };
            asplat_io::write_png(Path::new(&f("cpu")), 256, 256, &a.rgb).unwrap();
            asplat_io::write_png(Path::new(&f("gpu")), 256, 256, &b.rgb).unwrap();
        }
        assert!(c.psnr >= 40.0, "{name} az {az}: PSNR {:.2} dB", c.psnr);
        let reference = match mesh {
            Some(m) => {
                let nrm = vertex_normals(&m.positions, &m.faces);
                render_mesh(&m.positions, &nrm, &m.faces, &cam, cfg.base_color).rgb
            }
            None => a.rgb.clone(),
        };
        let ha = compare(&reference, &a.rgb, 256, 256)
            .expect("same size")
            .hole_fraction;
        let hb = compare(&reference, &b.rgb, 256, 256)
            .expect("same size")
            .hole_fraction;
        eprintln!("  holes CPU {ha:.5} GPU {hb:.5}");
        assert!(
            (ha - hb).abs() <= 0.001,
            "{name} az {az}: holes {ha} vs {hb}"
        );
        assert!(
            (ca - cb).abs() <= 0.001,
            "{name} az {az}: coverage {ca} vs {cb}"
        );
        // depth and normals agree where both see surface, but at a few
        // pixels: at a depth step (a rim over the surface behind it) the
        // two back ends' f32 rays may take different sides (one pixel of
        // 65,536 in one of the bunny's cubic views)
        let mut bad_depths = 0;
        let mut bad_normals = 0;
        for i in 0..a.depth.len() {
            if a.depth[i].is_finite() && b.depth[i].is_finite() {
                if (a.depth[i] - b.depth[i]).abs() / a.depth[i] >= 0.05 {
                    bad_depths += 1;
                }
                if a.normal[i].dot(b.normal[i]) < 0.99 {
                    bad_normals += 1;
                }
            }
        }
        eprintln!("  depths off by 5 % or more: {bad_depths}, normals off: {bad_normals}");
        assert!(
            bad_depths as f64 <= 0.0002 * n,
            "{name}: {bad_depths} depths differ by 5 % or more"
        );
        assert!(
            bad_normals as f64 <= 0.002 * n,
            "{name}: {bad_normals} normals differ"
        );
    }
}

#[test]
fn sphere_renders_alike_on_gpu_and_cpu_for_every_degree() {
    let Some(ctx) = context() else { return };
    let cloud = synth::sphere(20_000, 1.0, 5);
    for degree in 1..=4 {
        agree(
            &ctx,
            "sphere",
            &fit(&cloud, degree),
            &RenderConfig::default(),
            None,
        );
    }
}

#[test]
fn sphere_without_blending_or_culling_renders_alike() {
    let Some(ctx) = context() else { return };
    let set = fit(&synth::sphere(20_000, 1.0, 5), 2);
    let cfg = RenderConfig {
        blend: false,
        cull_back: false,
        ..RenderConfig::default()
    };
    agree(&ctx, "sphere (nearest hit)", &set, &cfg, None);
}

/// Clip lines ([`asplat_core::Clip`]) cut the same part of every disc on
/// both back ends: every disc of the sphere's quadrics clipped to the part
/// a·u + b·v ≤ 0.5·R, in directions that turn from disc to disc, so the
/// sphere shows holes; the two pictures agree on them, and cover less than
/// the whole discs do.
#[test]
fn clipped_discs_render_alike() {
    let Some(ctx) = context() else { return };
    let whole = fit(&synth::sphere(20_000, 1.0, 5), 2);
    let mut set = whole.clone();
    for (i, s) in set.splats.iter_mut().enumerate() {
        let t = i as f32 * 2.4;
        s.clip = asplat_core::Clip {
            dir: [t.cos(), t.sin()],
            offset: 0.5,
        };
    }
    agree(&ctx, "clipped sphere", &set, &RenderConfig::default(), None);
    let cam = Camera::framing(set.bbox().0, set.bbox().1, &View::default(), 256, 256);
    let covered = |set: &SplatSet| {
        let mut img = Image::default();
        SplatRenderer::new(set).render(&cam, &RenderConfig::default(), &mut img);
        img.covered()
    };
    let (a, b) = (covered(&set), covered(&whole));
    assert!(a < b, "clipped discs cover {a} pixels, whole ones {b}");
}

#[test]
fn bunny_and_igea_render_alike_on_gpu_and_cpu() {
    let Some(ctx) = context() else { return };
    for (file, degrees) in [("bunny.ply", &[2usize, 3][..]), ("igea.ply", &[2][..])] {
        let Some(p) = data(file) else { return };
        let (cloud, _) = asplat_io::read_cloud(&p).unwrap();
        for &d in degrees {
            agree(
                &ctx,
                file,
                &fit(&cloud, d),
                &RenderConfig::default(),
                Some(&cloud),
            );
        }
    }
}

#[test]
fn an_empty_set_renders_background() {
    let Some(ctx) = context() else { return };
    let set = SplatSet {
        degree: 2,
        ..SplatSet::default()
    };
    let mut gpu = GpuRenderer::new(ctx, &set).unwrap();
    let cam = Camera::framing(
        glam::Vec3::splat(-1.0),
        glam::Vec3::splat(1.0),
        &View::default(),
        64,
        48,
    );
    let cfg = RenderConfig::default();
    gpu.render(&cam, &cfg).unwrap();
    let mut img = Image::default();
    gpu.read_image(&cam, &cfg, &mut img, true, false).unwrap();
    assert_eq!((img.width, img.height), (64, 48));
    assert!(img.rgb.iter().all(|&b| b == 0));
    assert_eq!(img.covered(), 0);
}
