//! The two-sided error, the overhang trim, the clip lines and the inset on made-up surfaces.
use asplat_core::metrics::evaluate;
use asplat_core::pipeline::NoProgress;
use asplat_core::{fit_cloud, synth, FitConfig, Selection};
use glam::Vec3;

use asplat_core::testing::fit_with as fit;

/// The unit square in z = 0 as two triangles.
fn unit_square() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let points = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    (points, vec![[0, 1, 2], [0, 2, 3]])
}

/// A flat disc (degree 1, no coefficients) facing +z.
fn flat_disc(origin: Vec3, radius: f32) -> asplat_core::Splat {
    asplat_core::Splat {
        origin,
        normal: Vec3::Z,
        u: Vec3::X,
        radius,
        h: radius,
        coeffs: [0.0; 15],
        color: [0; 3],
        clip: asplat_core::Clip::NONE,
    }
}

/// The two-sided error's oracle: a flat disc of radius 0.5 centred on the
/// right edge of the unit square mesh (z = 0) stands 0.5 past it; its
/// samples inside the square lie on it. So the surface side's maximum is
/// exactly 0.5 / diagonal, every sample is within it, and the report
/// names that disc and its farthest sample (a disc inside the square
/// comes first).
#[test]
fn surface_error_measures_a_disc_past_a_mesh_edge() {
    use asplat_core::metrics::{surface_error, ErrorReport};
    use asplat_core::SplatSet;
    let (points, faces) = unit_square();
    let flat = |x: f32, radius: f32| flat_disc(Vec3::new(x, 0.5, 0.0), radius);
    let set = SplatSet {
        degree: 1,
        // a disc inside the square first: the maximum is the second's
        splats: vec![flat(0.4, 0.3), flat(1.0, 0.5)],
        ..Default::default()
    };
    let data = ErrorReport {
        diagonal: 2f64.sqrt(),
        ..Default::default()
    };
    let e = surface_error(&points, &faces, &set, &data);
    assert!(e.to_mesh);
    assert_eq!(e.samples, 2 * 65);
    let want = 0.5 / 2f64.sqrt();
    assert!((e.max_rel - want).abs() < 1e-6, "{} vs {want}", e.max_rel);
    assert!((e.hausdorff_rel - want).abs() < 1e-6);
    // the farthest sample: the second disc's rim point (1.5, 0.5, 0)
    let (at, p) = e.max_at.expect("samples were measured");
    assert_eq!(at, 1);
    assert!(
        (p[0] - 1.5).abs() < 1e-6 && (p[1] - 0.5).abs() < 1e-6 && p[2].abs() < 1e-6,
        "{p:?}"
    );
    // over half the samples are on the square: the mean is below half the max
    assert!(e.mean_rel < 0.5 * want && e.mean_rel > 0.0);
}

/// The two-sided error per area: over the unit square mesh (z = 0), a
/// flat disc of radius 0.4 on it and one of radius 0.03 at height 0.1.
/// Per sample, half the samples are 0.1 off, so the 99th percentile is
/// 0.1; per area, the small disc is 0.0009 / 0.1609 of the patches' area
/// (under 1 %), so the 99th percentile is 0 and the RMS is 0.1 times the
/// square root of that share. A disc's sample areas sum to π r².
#[test]
fn surface_error_per_area_weighs_a_disc_by_its_area() {
    use asplat_core::metrics::{sample_area, surface_error, ErrorReport};
    use asplat_core::SplatSet;
    let (points, faces) = unit_square();
    let flat = flat_disc;
    let set = SplatSet {
        degree: 1,
        splats: vec![
            flat(Vec3::new(0.5, 0.5, 0.0), 0.4),
            flat(Vec3::new(0.3, 0.3, 0.1), 0.03),
        ],
        ..Default::default()
    };
    let data = ErrorReport {
        diagonal: 1.0,
        ..Default::default()
    };
    let e = surface_error(&points, &faces, &set, &data);
    assert!((e.p99_rel - 0.1).abs() < 1e-6, "per sample {}", e.p99_rel);
    assert!(e.p99_area_rel.abs() < 1e-9, "per area {}", e.p99_area_rel);
    let share = 0.03f64.powi(2) / (0.4f64.powi(2) + 0.03f64.powi(2));
    let want = 0.1 * share.sqrt();
    assert!(
        (e.rms_area_rel - want).abs() < 1e-6 * want.max(1.0),
        "{} vs {want}",
        e.rms_area_rel
    );
    for (rings, spokes) in [(4, 16), (6, 16), (1, 5)] {
        let sum = sample_area(2.0, 0, rings, spokes)
            + (1..=rings)
                .map(|k| spokes as f64 * sample_area(2.0, k, rings, spokes))
                .sum::<f64>();
        assert!((sum - 4.0 * std::f64::consts::PI).abs() < 1e-12, "{sum}");
    }
}

/// The two-sided error's distance to a mesh is exact however unequal its
/// triangles: a flat disc at height 0.05 over the coarse half of a strip
/// (two triangles there, a fine grid of 800 beside them) has every sample
/// exactly 0.05 from the mesh, though the nearest triangle centroids are
/// the fine grid's, 0.4 or more away.
#[test]
fn surface_error_is_exact_over_unequal_triangles() {
    use asplat_core::metrics::{surface_error, ErrorReport};
    use asplat_core::{Splat, SplatSet};
    let (points, faces) = asplat_core::testing::grid_beside_two_triangles(
        20,
        |_, _| 0.0,
        [Vec3::new(2.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 0.0)],
    );
    let set = SplatSet {
        degree: 1,
        splats: vec![Splat {
            origin: Vec3::new(1.6, 0.5, 0.05),
            normal: Vec3::Z,
            u: Vec3::X,
            radius: 0.3,
            h: 0.3,
            coeffs: [0.0; 15],
            color: [0; 3],
            clip: asplat_core::Clip::NONE,
        }],
        ..Default::default()
    };
    let data = ErrorReport {
        diagonal: 1.0,
        ..Default::default()
    };
    let e = surface_error(&points, &faces, &set, &data);
    assert!(e.to_mesh);
    assert!((e.max_rel - 0.05).abs() < 1e-6, "max {}", e.max_rel);
    assert!((e.mean_rel - 0.05).abs() < 1e-6, "mean {}", e.mean_rel);
}

/// No overhang: on an open square patch the trim shrinks the border discs,
/// the farthest reach of any patch from the data drops, and the repair
/// leaves no point uncovered.
#[test]
fn overhang_trim_keeps_discs_on_an_open_patch() {
    use asplat_core::metrics::surface_error;
    let cloud = synth::height_field(60, |x, y| 0.1 * (x * x - y * y), 3);
    let run = |overhang: Option<f64>| {
        let cfg = FitConfig {
            overhang,
            ..FitConfig::default()
        };
        let out = fit_cloud(&cloud, &cfg, &NoProgress).unwrap();
        let data = evaluate(&cloud.positions, &out.splats);
        let surf = surface_error(&cloud.positions, &[], &out.splats, &data);
        (out, data, surf)
    };
    let (trimmed, data, surf) = run(Some(asplat_core::pipeline::OVERHANG_SPACINGS));
    let (plain, _, plain_surf) = run(None);
    assert!(trimmed.trimmed > 0, "border discs are trimmed");
    assert_eq!(plain.trimmed, 0);
    assert_eq!(data.uncovered, 0, "the repair covers every point");
    // measured: 0.024 against 0.088 untrimmed (the corners)
    assert!(
        surf.max_rel < plain_surf.max_rel,
        "the trim lowers the farthest reach: {} vs {}",
        surf.max_rel,
        plain_surf.max_rel
    );
}

/// Clip lines on an open patch: the fit cuts some discs along the rim, no
/// point loses its cover, and no patch sample reaches farther past the
/// square than without them (the samples beyond a line are not part of
/// the surface).
#[test]
fn clip_lines_cut_rim_discs_and_keep_the_cover() {
    use asplat_core::metrics::surface_samples;
    let side = 60;
    let step = 2.0 / (side - 1) as f64;
    let cloud = synth::height_field(side, |x, y| 0.1 * (x * x - y * y), 5);
    let run = |clip: bool| {
        let cfg = FitConfig {
            clip,
            ..FitConfig::default()
        };
        let out = fit_cloud(&cloud, &cfg, &NoProgress).unwrap();
        let reach = surface_samples(&out.splats, 6, 32)
            .iter()
            .map(|p| (p.x.abs() - 1.0).max(p.y.abs() - 1.0).max(0.0) / step)
            .fold(0.0, f64::max);
        (out, reach)
    };
    let (clipped, reach) = run(true);
    let (whole, whole_reach) = run(false);
    assert!(clipped.splats.clipped() > 0, "rim discs are clipped");
    assert_eq!(whole.splats.clipped(), 0);
    assert_eq!(clipped.splats.len(), whole.splats.len());
    assert_eq!(evaluate(&cloud.positions, &clipped.splats).uncovered, 0);
    assert!(
        reach <= whole_reach,
        "reach past the square {reach} steps, {whole_reach} without clip lines"
    );
    // every line lies past the data it keeps: each point is on the kept
    // side of every disc whose cylinder (without the line) holds it
    for s in &clipped.splats.splats {
        let f = s.frame();
        let whole_disc = asplat_core::Splat {
            clip: asplat_core::Clip::NONE,
            ..*s
        };
        for p in &cloud.positions {
            if whole_disc.cylinder_holds(&f, p.as_dvec3()) {
                assert!(
                    s.cylinder_holds(&f, p.as_dvec3()),
                    "a line cuts a point off"
                );
            }
        }
    }
}

/// A splat budget that counts the clip lines (`clip_cost`: `fit --bytes`
/// charges each clip record's bytes) holds for the clipped set: splats
/// plus the clip lines' share stay within it, the cover stays whole, and
/// the dearer the lines the fewer the splats.
#[test]
fn a_splat_budget_counts_the_clip_lines() {
    let cloud = synth::height_field(60, |x, y| 0.1 * (x * x - y * y), 5);
    let m = fit(&cloud, 4, Selection::HoleFree { quality: 1.0 })
        .splats
        .len();
    let run = |clip_cost: f64| {
        let cfg = FitConfig {
            selection: Selection::HoleFreeAtMost(m),
            clip_cost,
            ..FitConfig::default()
        };
        let out = fit_cloud(&cloud, &cfg, &NoProgress).unwrap();
        let used = out.splats.len() + (clip_cost * out.splats.clipped() as f64).ceil() as usize;
        assert!(out.splats.clipped() > 0, "rim discs are clipped");
        assert!(used <= m, "{used} of {m} at a clip cost {clip_cost}");
        assert!(used as f64 >= 0.9 * m as f64, "only {used} of {m}");
        assert_eq!(evaluate(&cloud.positions, &out.splats).uncovered, 0);
        out.splats.len()
    };
    let free = run(0.0);
    let dear = run(1.0);
    assert!(
        dear < free,
        "{dear} splats with a clip costing a splat, {free} free"
    );
}

/// Below [`asplat_core::pipeline::OVERHANG_MIN_QUALITY`] the hole-free
/// selection's discs get the ring trim only: no inset (every disc stays on
/// its own point), no global pass over inset discs (none removed), and the
/// set stays hole free; at s = 1 the same open patch has discs moved off
/// their points by the inset.
#[test]
fn small_quality_discs_are_not_inset() {
    let cloud = synth::height_field(60, |x, y| 0.1 * (x * x - y * y), 3);
    let at = |quality: f64| {
        let cfg = FitConfig {
            selection: Selection::HoleFree { quality },
            ..FitConfig::default()
        };
        fit_cloud(&cloud, &cfg, &NoProgress).unwrap()
    };
    // how many discs lie off every sample by a third of a sample step (the
    // clean height field's MLS projections lie on their points)
    let step = 2.0 / 59.0;
    let index = asplat_core::neighbors::NeighborIndex::new(&cloud.positions);
    let moved = |out: &asplat_core::pipeline::FitOutput| {
        out.splats
            .splats
            .iter()
            .filter(|s| {
                index
                    .nearest(s.origin)
                    .is_some_and(|q| (q.dist2 as f64).sqrt() > step / 3.0)
            })
            .count()
    };
    const { assert!(asplat_core::pipeline::OVERHANG_MIN_QUALITY > 0.5) };
    let small = at(0.5);
    assert_eq!(small.pruned, 0);
    assert_eq!(moved(&small), 0);
    assert_eq!(evaluate(&cloud.positions, &small.splats).uncovered, 0);
    let one = at(1.0);
    // measured: 33 of 174
    assert!(moved(&one) > 0, "s = 1: discs are inset");
}

/// Open boundaries: on a square patch the discs along its edges are moved
/// inward (the inset), so the patches end near the last sample row, and
/// every point stays covered. Measured in sample steps past the square:
/// the farthest reach 1.94 (a corner) and the mean reach of the discs that
/// pass it 0.83 (174 discs; with the trim alone and its repair 1.87 and
/// 0.84 over 193); without the inset (the ring trim about each disc's own
/// point, and untrimmed repair discs) 6.68 and 2.47.
#[test]
fn border_discs_end_near_the_last_sample_row() {
    use asplat_core::metrics::surface_samples;
    let side = 60;
    let step = 2.0 / (side - 1) as f64;
    let cloud = synth::height_field(side, |x, y| 0.1 * (x * x - y * y), 5);
    let out = fit_cloud(&cloud, &FitConfig::default(), &NoProgress).unwrap();
    assert_eq!(evaluate(&cloud.positions, &out.splats).uncovered, 0);
    // how far past the square a disc's patch reaches, in steps
    let reach = |s: &asplat_core::Splat| {
        let one = asplat_core::SplatSet {
            splats: vec![*s],
            ..out.splats.clone()
        };
        surface_samples(&one, 6, 32)
            .iter()
            .map(|p| (p.x.abs() - 1.0).max(p.y.abs() - 1.0).max(0.0) / step)
            .fold(0.0, f64::max)
    };
    let past: Vec<f64> = out
        .splats
        .splats
        .iter()
        .map(reach)
        .filter(|r| *r > 0.0)
        .collect();
    let max = past.iter().cloned().fold(0.0, f64::max);
    let mean = past.iter().sum::<f64>() / past.len().max(1) as f64;
    assert!(max < 2.5, "farthest reach past the square {max} steps");
    assert!(mean < 1.2, "mean reach past the square {mean} steps");
}
