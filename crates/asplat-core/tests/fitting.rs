//! The fit on analytic shapes with known answers.
use asplat_core::metrics::evaluate;
use asplat_core::pipeline::NoProgress;
use asplat_core::{fit_cloud, synth, FitConfig, PointCloud, Selection};
use glam::{DVec3, Vec3};

use asplat_core::testing::fit_with as fit;

#[test]
fn sphere_splats_have_radial_normals_and_lie_on_it() {
    let cloud = synth::sphere(4000, 2.0, 7);
    for degree in 1..=4 {
        let out = fit(&cloud, degree, Selection::HoleFree { quality: 1.0 });
        for s in &out.splats.splats {
            let radial = s.origin.normalize();
            assert!(
                s.normal.dot(radial) > 0.999,
                "normal not radial/outward: {}",
                s.normal.dot(radial)
            );
            // the patch at its centre lies on the sphere
            let c = s.surface_point(degree, 0.0, 0.0);
            // a plane through a curved neighbourhood sits inside it by about
            // the sag of the neighbourhood; curved patches do not
            let tol = if degree == 1 { 0.05 } else { 1e-3 };
            assert!(
                (c.length() - 2.0).abs() < tol,
                "degree {degree}: |c| = {}",
                c.length()
            );
        }
        let e = evaluate(&cloud.positions, &out.splats);
        assert_eq!(e.uncovered, 0);
    }
}

#[test]
fn hole_free_covers_every_point_and_count_falls_with_s() {
    let cloud = synth::blob(20_000, 5);
    let mut last = usize::MAX;
    for s in [0.25, 0.5, 1.0, 2.0] {
        let out = fit(&cloud, 2, Selection::HoleFree { quality: s });
        let e = evaluate(&cloud.positions, &out.splats);
        assert_eq!(e.uncovered, 0, "s = {s}: {} points uncovered", e.uncovered);
        assert!(
            out.splats.len() < last,
            "s = {s}: {} splats, not fewer than {last}",
            out.splats.len()
        );
        last = out.splats.len();
    }
}

#[test]
fn selection_is_deterministic_for_a_seed() {
    let cloud = synth::blob(8_000, 5);
    let a = fit(&cloud, 2, Selection::HoleFree { quality: 1.0 });
    let b = fit(&cloud, 2, Selection::HoleFree { quality: 1.0 });
    assert_eq!(a.splats, b.splats);
    let cfg = FitConfig {
        seed: 99,
        ..FitConfig::default()
    };
    let c = fit_cloud(&cloud, &cfg, &NoProgress).unwrap();
    assert_ne!(a.splats, c.splats);
}

#[test]
fn higher_degree_fits_curved_shape_better() {
    let cloud = synth::blob(30_000, 4);
    let errs: Vec<f64> = (1..=3)
        .map(|d| {
            evaluate(
                &cloud.positions,
                &fit(&cloud, d, Selection::HoleFree { quality: 1.0 }).splats,
            )
            .rms
        })
        .collect();
    assert!(errs[1] < 0.5 * errs[0] && errs[2] < errs[1], "{errs:?}");
}

#[test]
fn thin_sheet_keeps_both_sides() {
    // a closed plate 0.036 thick, sampled at spacing 0.012 (no normals in
    // the input): at s = 2 the splats are wider than the plate, so a test
    // by projected distance alone would let one face discard the other.
    let (cloud, truth) = synth::thin_plate(0.012, 0.018, 3);
    for quality in [1.0, 2.0] {
        let out = fit(&cloud, 2, Selection::HoleFree { quality });
        let mean_r =
            out.splats.splats.iter().map(|s| s.radius).sum::<f32>() / out.splats.len() as f32;
        if quality == 2.0 {
            assert!(
                mean_r > 0.036,
                "test needs splats wider than the plate, got R = {mean_r}"
            );
        }
        let up = out
            .splats
            .splats
            .iter()
            .filter(|s| s.normal.z > 0.9)
            .count();
        let down = out
            .splats
            .splats
            .iter()
            .filter(|s| s.normal.z < -0.9)
            .count();
        assert!(up > 50 && down > 50, "s {quality}: up {up}, down {down}");
        assert!(
            (up as f64 / down as f64 - 1.0).abs() < 0.25,
            "s {quality}: up {up}, down {down}"
        );
        // every point is represented by a splat on its own side
        let e = evaluate(&cloud.positions, &out.splats);
        assert_eq!(e.uncovered, 0);
        let flat: Vec<Vec3> = cloud
            .positions
            .iter()
            .copied()
            .filter(|p| p.x * p.x + p.y * p.y < 0.8)
            .collect();
        let e_flat = evaluate(&flat, &out.splats);
        assert!(
            e_flat.max < 0.002,
            "s {quality}: max error on the faces {} (plate 0.036 thick)",
            e_flat.max
        );
    }
    // per-point orientation came out outward without file normals: check
    // the splats of the --all representation against the true normals
    let out = fit(&cloud, 2, Selection::All);
    let agree = out
        .splats
        .splats
        .iter()
        .zip(&truth)
        .filter(|(s, t)| s.normal.dot(**t) > 0.0)
        .count();
    assert!(
        agree as f64 > 0.99 * cloud.len() as f64,
        "{agree} of {} oriented outward",
        cloud.len()
    );
}

#[test]
fn lop_gives_exactly_m_points_on_the_surface_spread_evenly() {
    let cloud = synth::sphere(20_000, 1.0, 11);
    let m = 1000;
    let out = fit(&cloud, 2, Selection::Count(m));
    assert_eq!(out.splats.len(), m);
    for s in &out.splats.splats {
        let c = s.surface_point(2, 0.0, 0.0).length();
        assert!((c - 1.0).abs() < 1e-3, "LOP splat off the sphere: {c}");
    }
    // evenness: coefficient of variation of nearest-neighbour distances,
    // against a random subset of the same size
    let cv = |pts: &[DVec3]| {
        let d: Vec<f64> = pts
            .iter()
            .enumerate()
            .map(|(i, p)| {
                pts.iter()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .map(|(_, q)| (*p - *q).length())
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / d.len() as f64).sqrt() / mean
    };
    let lop: Vec<DVec3> = out
        .splats
        .splats
        .iter()
        .map(|s| s.origin.as_dvec3())
        .collect();
    let mut rng = synth::SplitMix::new(5);
    let mut idx: Vec<usize> = (0..cloud.len()).collect();
    for i in (1..idx.len()).rev() {
        let j = (rng.next_f64() * (i + 1) as f64) as usize;
        idx.swap(i, j);
    }
    let random: Vec<DVec3> = idx[..m]
        .iter()
        .map(|&i| cloud.positions[i].as_dvec3())
        .collect();
    let (a, b) = (cv(&lop), cv(&random));
    assert!(a < 0.5 * b, "LOP nn-distance CV {a} vs random {b}");
    let e = evaluate(&cloud.positions, &out.splats);
    assert_eq!(e.uncovered, 0);
}

/// LOP on a plate thinner than its support (two sheets 0.03 apart facing
/// away, LOP's support h = 2 d_M about 0.2): with the points' normals every
/// projected point stays on its sheet and takes its side, where plain LOP's
/// L1 median falls between the sheets; each sheet keeps about half of
/// them, and the splats fitted there lie on their sheets, facing out.
#[test]
fn lop_keeps_each_point_on_its_side_of_a_thin_plate() {
    use asplat_core::neighbors::NeighborIndex;
    use asplat_core::select::{lop_project, LopConfig};
    let (n, t) = (60usize, 0.03f32);
    let (mut pos, mut nor) = (Vec::new(), Vec::new());
    for (z, nz) in [(0.0, -1.0), (t, 1.0)] {
        for i in 0..n {
            for j in 0..n {
                let g = |k: usize| k as f32 / (n - 1) as f32;
                pos.push(Vec3::new(g(i), g(j), z));
                nor.push(Vec3::new(0.0, 0.0, nz));
            }
        }
    }
    let t = t as f64;
    let off = |p: DVec3| p.z.abs().min((p.z - t).abs());
    let index = NeighborIndex::new(&pos);
    let (m, spacing) = (200, 1.0 / (n - 1) as f64);
    let plain = lop_project(&pos, None, &index, m, spacing, &LopConfig::default());
    let mut d: Vec<f64> = plain.points.iter().map(|p| off(*p)).collect();
    d.sort_by(f64::total_cmp);
    assert!(
        d[m / 2] > 0.25 * t,
        "plain LOP's median {} off a sheet",
        d[m / 2]
    );
    let sided = lop_project(&pos, Some(&nor), &index, m, spacing, &LopConfig::default());
    assert_eq!(sided.normals.len(), m);
    for (p, nn) in sided.points.iter().zip(&sided.normals) {
        assert!(off(*p) < 0.05 * t, "{p} off its sheet");
        assert_eq!(
            p.z > 0.5 * t,
            nn.z > 0.0,
            "{p} has the other side's normal {nn}"
        );
    }
    let top = sided.normals.iter().filter(|nn| nn.z > 0.0).count();
    assert!((80..=120).contains(&top), "{top} of {m} on the top sheet");
    let mut cloud = PointCloud::from_positions(pos);
    cloud.normals = Some(nor);
    let out = fit(&cloud, 2, Selection::Count(m));
    assert_eq!(out.splats.len(), m);
    // away from the plate's open rim, where the two sheets end without
    // joining (no real part does) and the points' own normals tilt
    let inner = |c: DVec3| c.x.min(c.y).min(1.0 - c.x).min(1.0 - c.y) > 2.0 * plain.d_m;
    let mut inside = 0;
    for s in &out.splats.splats {
        let c = s.surface_point(2, 0.0, 0.0);
        if !inner(c) {
            continue;
        }
        inside += 1;
        assert!(off(c) < 0.05 * t, "splat centre {c} off its sheet");
        assert_eq!(
            c.z > 0.5 * t,
            s.normal.z > 0.0,
            "splat at {c} faces {}",
            s.normal
        );
    }
    assert!(inside > m / 5, "{inside} splats inside the rim");
}

#[test]
fn all_keeps_every_point_and_plane_is_exact() {
    let cloud = synth::height_field(40, |x, y| 0.3 * x - 0.2 * y + 0.1, 2);
    for degree in 1..=4 {
        let out = fit(&cloud, degree, Selection::All);
        assert_eq!(out.splats.len(), cloud.len());
        let e = evaluate(&cloud.positions, &out.splats);
        assert!(e.max < 1e-5, "degree {degree}: max {}", e.max);
    }
}

#[test]
fn degenerate_clouds_are_errors_not_panics() {
    let line = PointCloud::from_positions(
        (0..500)
            .map(|i| Vec3::new(i as f32, 2.0 * i as f32, 0.0))
            .collect(),
    );
    let e = fit_cloud(&line, &FitConfig::default(), &NoProgress).unwrap_err();
    assert!(e.to_string().contains("line"), "{e}");
    let spot = PointCloud::from_positions(vec![Vec3::ONE; 500]);
    let e = fit_cloud(&spot, &FitConfig::default(), &NoProgress).unwrap_err();
    assert!(e.to_string().contains("one spot"), "{e}");
    let few = PointCloud::from_positions(vec![Vec3::ZERO, Vec3::X]);
    let e = fit_cloud(&few, &FitConfig::default(), &NoProgress).unwrap_err();
    assert!(e.to_string().contains("at least"), "{e}");
    // many exact duplicates on a real surface: still fine
    let mut c = synth::sphere(3000, 1.0, 1);
    let dup: Vec<Vec3> = c.positions.iter().take(1000).copied().collect();
    c.positions.extend(dup.iter().copied());
    c.positions.extend(dup);
    c.normals = None;
    let out = fit_cloud(&c, &FitConfig::default(), &NoProgress).unwrap();
    assert_eq!(evaluate(&c.positions, &out.splats).uncovered, 0);
}

#[test]
fn inside_out_file_normals_are_turned_outward_but_an_open_cap_keeps_its_own() {
    // a closed sphere whose file normals all point inward (a mesh wound
    // inside out, like the shared horse)
    let mut cloud = synth::sphere(4000, 2.0, 7);
    cloud.normals = cloud.normals.map(|n| n.iter().map(|v| -*v).collect());
    let out = fit(&cloud, 2, Selection::HoleFree { quality: 1.0 });
    assert!(out
        .splats
        .splats
        .iter()
        .all(|s| s.normal.dot(s.origin.normalize()) > 0.999));
    // an open cap (z > 0.3) with inward normals: its rim's normals are
    // not inward along −z, so the file's orientation is kept
    let mut cap = synth::sphere(8000, 2.0, 7);
    let keep: Vec<usize> = (0..cap.len())
        .filter(|&i| cap.positions[i].z > 0.6)
        .collect();
    cap.positions = keep.iter().map(|&i| cap.positions[i]).collect();
    cap.normals = cap.normals.map(|n| keep.iter().map(|&i| -n[i]).collect());
    let out = fit(&cap, 2, Selection::HoleFree { quality: 1.0 });
    assert!(out
        .splats
        .splats
        .iter()
        .all(|s| s.normal.dot(s.origin.normalize()) < -0.99));
}

/// The surface resampled (export --format points): on the sphere of radius
/// 2 every sample lies on it and its normal is radial, and the count is the
/// area over the spacing squared (one layer: overlapping discs would
/// multiply it).
#[test]
fn resampled_sphere_is_one_layer_on_the_surface() {
    let cloud = synth::sphere(4000, 2.0, 7);
    let set = fit(&cloud, 2, Selection::HoleFree { quality: 1.0 }).splats;
    let spacing = 0.05;
    let pts = asplat_core::resample::resample(&set, spacing);
    let normals = pts.normals.as_ref().unwrap();
    for (p, n) in pts.positions.iter().zip(normals) {
        assert!((p.length() - 2.0).abs() < 2e-3, "|p| = {}", p.length());
        assert!(n.dot(p.normalize()) > 0.995, "normal not radial");
    }
    let want = 4.0 * std::f64::consts::PI * 4.0 / (spacing * spacing);
    let got = pts.len() as f64;
    assert!(
        (got / want - 1.0).abs() < 0.1,
        "{got} samples, the area gives {want:.0}"
    );
}

/// A splat budget: the search finds a hole-free set of at most M splats,
/// using most of the budget, covering every point, with s between those of
/// its neighbours' counts; a budget below what any hole-free set reaches
/// (detail keeps the supports from growing) gets M points placed by LOP.
#[test]
fn a_splat_budget_gives_the_finest_hole_free_set_within_it() {
    let cloud = synth::blob(6000, 3);
    let at = |s: f64| {
        fit(&cloud, 2, Selection::HoleFree { quality: s })
            .splats
            .len()
    };
    let n1 = at(1.0);
    for m in [n1 * 2, n1, n1 / 2] {
        let out = fit(&cloud, 2, Selection::HoleFreeAtMost(m));
        let n = out.splats.len();
        assert!(n <= m, "{n} splats for a budget of {m}");
        assert!(n as f64 >= 0.9 * m as f64, "only {n} of {m}");
        assert_eq!(evaluate(&cloud.positions, &out.splats).uncovered, 0);
        // the chosen s gives that very set when asked for directly
        let q = out.chosen_quality.expect("the search reports its s");
        assert_eq!(at(q), n, "s = {q}");
    }
    // two splats cannot cover the blob hole free: LOP places them
    let out = fit(&cloud, 2, Selection::HoleFreeAtMost(2));
    assert!(out.splats.len() <= 2 && !out.splats.is_empty());
    assert!(out.chosen_quality.is_none() && out.lop_iterations.is_some());
    // without LOP (`fit --bytes` trying a lower degree) that budget is an
    // error of its own, and a budget a hole-free set meets is unchanged
    let no_lop = |m: usize| FitConfig {
        degree: 2,
        selection: Selection::HoleFreeAtMost(m),
        budget_lop: asplat_core::BudgetLop::Never,
        ..FitConfig::default()
    };
    assert!(matches!(
        fit_cloud(&cloud, &no_lop(2), &NoProgress),
        Err(asplat_core::CoreError::NoBudgetSet(2))
    ));
    let with = fit(&cloud, 2, Selection::HoleFreeAtMost(n1));
    let without = fit_cloud(&cloud, &no_lop(n1), &NoProgress).unwrap();
    assert_eq!(with.splats.splats, without.splats.splats);
    // LOP at once (`fit --bytes`'s last resort, once every try failed) is
    // the set the failed search falls back to, with no search trial run
    let only = FitConfig {
        budget_lop: asplat_core::BudgetLop::Only,
        ..no_lop(2)
    };
    let at_once = fit_cloud(&cloud, &only, &NoProgress).unwrap();
    assert_eq!(at_once.splats.splats, out.splats.splats);
    assert_eq!(at_once.budget_selections, Some(0));
    assert!(out.budget_selections.unwrap() > 0);
    let cfg = FitConfig {
        degree: 2,
        selection: Selection::HoleFreeAtMost(0),
        ..FitConfig::default()
    };
    assert!(fit_cloud(&cloud, &cfg, &NoProgress).is_err());
}

/// Wide discs (s well above 1) keep their patches on the surface: the
/// support grows with the disc, so no quartic is evaluated far past the
/// neighbourhood it was fitted to (before, s = 3.3 on the bunny drew
/// spikes).
#[test]
fn wide_quartic_discs_stay_on_the_surface() {
    use asplat_core::synth::Star;
    let cloud = synth::blob(8000, 5);
    let (lo, hi) = cloud.bbox();
    let diag = (hi - lo).length() as f64;
    for s in [1.0, 2.0, 3.3] {
        let out = fit(&cloud, 4, Selection::HoleFree { quality: s });
        let samples = asplat_core::metrics::surface_samples(&out.splats, 3, 12);
        let mut d: Vec<f64> = samples
            .iter()
            .map(|p| Star::Blob.distance(*p) / diag)
            .collect();
        d.sort_by(f64::total_cmp);
        let p99 = d[d.len() * 99 / 100];
        assert!(p99 < 0.01, "s = {s}: p99 {p99:.4} of the diagonal");
        assert_eq!(evaluate(&cloud.positions, &out.splats).uncovered, 0);
    }
}

/// The error-bound selection (`fit --error E`) keeps both sides of the
/// error under E on a clean surface: every patch sample lies within E of
/// the true blob (10 % slack: the fit checks its patches at 6 rings of
/// samples, 32 on the outer two, against the nearest point's tangent
/// plane, and a wide quartic can rise a little between those samples;
/// with 12 spokes at the rim, a rim stood 1.8 E off), every input point lies within
/// E of its patch and is covered, no splat is left over E, and a looser E
/// needs fewer splats.
#[test]
fn error_bound_splats_stay_within_the_tolerance() {
    use asplat_core::synth::Star;
    let cloud = synth::blob(30000, 5);
    let (lo, hi) = cloud.bbox();
    let diag = (hi - lo).length() as f64;
    let mut counts = Vec::new();
    for e in [0.004, 0.001] {
        let out = fit(&cloud, 4, Selection::ErrorBound { tolerance: e });
        // on a clean closed surface every splat meets E
        assert_eq!(out.over_tolerance, Some(0), "E = {e}");
        let samples = asplat_core::metrics::surface_samples(&out.splats, 4, 16);
        let worst = samples
            .iter()
            .map(|p| Star::Blob.distance(*p) / diag)
            .fold(0.0, f64::max);
        assert!(
            worst <= 1.1 * e,
            "E = {e}: a patch {worst:.5} from the blob"
        );
        let data = evaluate(&cloud.positions, &out.splats);
        assert_eq!(data.uncovered, 0, "E = {e}");
        assert!(
            data.max_rel <= e,
            "E = {e}: a point {:.5} from its patch",
            data.max_rel
        );
        counts.push(out.splats.len());
    }
    assert!(
        counts[0] < counts[1],
        "splats at E = 0.004, 0.001: {counts:?}"
    );
}

/// On a smooth surface the error-bound selection at the two-sided error
/// of a hole-free set needs fewer splats than it: the splats grow where
/// the surface lets them (measured: 391 splats against the hole-free
/// s = 1.5 set's 599, both at 0.085 % of the diagonal).
#[test]
fn error_bound_needs_fewer_splats_than_hole_free_at_its_own_error() {
    use asplat_core::synth::Star;
    let cloud = synth::blob(30000, 5);
    let (lo, hi) = cloud.bbox();
    let diag = (hi - lo).length() as f64;
    let hf = fit(&cloud, 4, Selection::HoleFree { quality: 1.5 });
    // the hole-free set's two-sided error: its worst patch sample against
    // the true blob, and its worst input point
    let hf_err = asplat_core::metrics::surface_samples(&hf.splats, 4, 16)
        .iter()
        .map(|p| Star::Blob.distance(*p) / diag)
        .fold(evaluate(&cloud.positions, &hf.splats).max_rel, f64::max);
    let eb = fit(&cloud, 4, Selection::ErrorBound { tolerance: hf_err });
    assert!(
        4 * eb.splats.len() <= 3 * hf.splats.len(),
        "error bound {} splats against hole-free {} (E = {hf_err:.5})",
        eb.splats.len(),
        hf.splats.len()
    );
}

/// Simulated overlapping range scans (noise σ = 0.5 spacing, 1 % strays, 3
/// scans misregistered by 0.3 spacing), the default fit: the splats face
/// out (the sensor hints are trusted only away from grazing), the noise is
/// not fitted (the quartic's higher terms are dropped where a quadric
/// explains the neighbourhood to the noise), so the patches lie within σ/2
/// RMS of the true surface, and within 2σ everywhere (issue 10's bound).
#[test]
fn simulated_scans_fit_outward_and_within_half_the_noise() {
    use synth::{scanned, ScanSim, Star};
    let sim = ScanSim::default();
    for star in [Star::Sphere, Star::Blob] {
        let (cloud, spacing) = scanned(star, 60_000, &sim, 4);
        let sigma = sim.noise * spacing;
        let out = fit_cloud(&cloud, &FitConfig::default(), &NoProgress).unwrap();
        let set = &out.splats;
        // a star-shaped surface's outward normal has a positive radial part
        let inward = set
            .splats
            .iter()
            .filter(|s| s.normal.dot(s.origin.normalize()) < 0.0)
            .count();
        assert!(
            inward * 200 <= set.len(),
            "{star:?}: {inward} of {} splats face in",
            set.len()
        );
        let lowered = out.lowered_degree;
        assert!(
            lowered * 2 >= set.len(),
            "{star:?}: only {lowered} of {} splats lowered",
            set.len()
        );
        let d: Vec<f64> = asplat_core::metrics::surface_samples(set, 3, 12)
            .iter()
            .map(|p| star.distance(*p))
            .collect();
        let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
        assert!(rms <= 0.5 * sigma, "{star:?}: RMS {:.3}σ", rms / sigma);
        // no disc stands far past the scans' rims (the inset there, the
        // trim that keeps the coverage, the repair's discs sized to their
        // points, the global pass over the redundant discs): measured
        // 1.68σ (sphere) and 1.90σ (blob); with the repair's discs
        // ring-trimmed 1.68σ and 2.49σ, untrimmed 1.95σ and 3.58σ, before
        // the inset 6.15σ and 9.30σ
        let max = d.iter().cloned().fold(0.0, f64::max);
        assert!(max <= 2.0 * sigma, "{star:?}: max {:.2}σ", max / sigma);
    }
}

/// A side × side grid over [−1, 1]², each point jittered by 0.3 of the
/// step, at height `z(x, y, step, rng)`; the step, and the generator to
/// go on with.
fn jittered_plane(
    side: usize,
    seed: u64,
    mut z: impl FnMut(f64, f64, f64, &mut synth::SplitMix) -> f64,
) -> (Vec<Vec3>, f64, synth::SplitMix) {
    let step = 2.0 / (side - 1) as f64;
    let mut rng = synth::SplitMix::new(seed);
    let mut pos = Vec::new();
    for i in 0..side {
        for j in 0..side {
            let x = -1.0 + step * (i as f64 + 0.3 * rng.sym());
            let y = -1.0 + step * (j as f64 + 0.3 * rng.sym());
            let h = z(x, y, step, &mut rng);
            pos.push(Vec3::new(x as f32, y as f32, h as f32));
        }
    }
    (pos, step, rng)
}

/// Noise is not detail (issue 10): on a plane of which one quadrant is
/// scattered (a scan's grain there, σ ≈ 0.35 spacings) and one carries
/// bumps 1.5 spacings high, 10 spacings apart, the scattered quadrant
/// keeps splats about as large as the clean flat one's, while the bumps,
/// which halving resolves, still get smaller ones.
#[test]
fn scatter_keeps_its_support_and_detail_still_halves_it() {
    let (pos, _, _) = jittered_plane(100, 11, |x, y, step, rng| match (x < 0.0, y < 0.0) {
        (true, true) => 0.6 * step * rng.sym(),
        (false, true) => {
            let w = std::f64::consts::TAU / (10.0 * step);
            1.5 * step * (w * x).sin() * (w * y).sin()
        }
        _ => 0.0,
    });
    let cloud = PointCloud::from_positions(pos);
    let out = fit(&cloud, 2, Selection::HoleFree { quality: 1.0 });
    // splats whose centre lies well inside each quadrant
    let count = |qx: bool, qy: bool| {
        out.splats
            .splats
            .iter()
            .filter(|s| {
                let (x, y) = (s.origin.x as f64, s.origin.y as f64);
                (x < -0.1) == qx && (y < -0.1) == qy && (x > 0.1) != qx && (y > 0.1) != qy
            })
            .count()
    };
    let (scatter, bumps, flat) = (count(true, true), count(false, true), count(false, false));
    assert!(
        (scatter as f64) < 1.6 * flat as f64,
        "scatter keeps the flat support: {scatter} splats against {flat}"
    );
    assert!(
        bumps as f64 > 2.0 * flat as f64,
        "detail halves the support: {bumps} splats against {flat}"
    );
}

/// Scatter has no normal (issue 10): a tree's points over clean ground
/// (a ball of volumetric scatter, as an aerial scan's foliage) are
/// discarded by the patches passing within τ of them whatever their
/// normals say: measured 421 splats for the tree's 2500 points, 604 with
/// the normal test kept there; the set stays hole free.
#[test]
fn scatter_is_discarded_without_its_normals() {
    let (mut pos, step, mut rng) = jittered_plane(90, 5, |_, _, _, _| 0.0);
    let ground = pos.len();
    // the tree: a ball of radius 8 steps, 12 steps above the ground, about
    // as many points per step² of its silhouette as the ground has
    let (c, r) = (DVec3::new(0.3, 0.2, 12.0 * step), 8.0 * step);
    while pos.len() < ground + 2500 {
        let p = DVec3::new(rng.sym(), rng.sym(), rng.sym());
        if p.length_squared() <= 1.0 {
            pos.push((c + p * r).as_vec3());
        }
    }
    let cloud = PointCloud::from_positions(pos.clone());
    let out = fit(&cloud, 2, Selection::HoleFree { quality: 1.0 });
    let report = evaluate(&pos, &out.splats);
    assert_eq!(report.uncovered, 0);
    let in_tree = out
        .splats
        .splats
        .iter()
        .filter(|s| (s.origin.as_dvec3() - c).length() < r + step)
        .count();
    assert!(
        in_tree < 500,
        "the tree keeps {in_tree} splats for 2500 points"
    );
}

/// A mesh is fitted as the surface its faces make, not as its vertices
/// (`pipeline::densify`): on a coarse sphere mesh (a 48 × 24 grid, faces
/// about 0.13 across) patches through the vertices stand outside the flat
/// faces by up to their sagitta; with every face's centroid in the fit
/// their mean distance to the mesh falls at least 2.5 times.
#[test]
fn a_coarse_mesh_is_fitted_to_its_faces_not_its_vertices() {
    use asplat_core::metrics::surface_error;
    let mesh = synth::Star::Sphere.mesh(24);
    let mean_to_mesh = |densify: bool| {
        let cfg = FitConfig {
            selection: Selection::HoleFree { quality: 1.0 },
            densify,
            ..FitConfig::default()
        };
        let out = fit_cloud(&mesh, &cfg, &NoProgress).expect("the sphere fits");
        let e = evaluate(&mesh.positions, &out.splats);
        surface_error(&mesh.positions, &mesh.faces, &out.splats, &e).mean_rel
    };
    let (vertices, faces) = (mean_to_mesh(false), mean_to_mesh(true));
    eprintln!("mean distance to the mesh: vertices {vertices:.3e}, with centroids {faces:.3e}");
    assert!(faces * 2.5 < vertices, "{faces} vs {vertices}");
}

/// A mesh's stray vertex (no face uses it, two spacings above the faces)
/// is left out of the fit and counted, while an unused vertex on the
/// faces is kept: a flat 30×30 grid mesh, z = 0. Every patch then lies
/// on the plane (the stray, fitted, bent the patches about it up towards
/// it), and the data side is measured without the stray.
#[test]
fn a_mesh_vertex_no_face_uses_off_the_faces_is_left_out() {
    let n = 30u32;
    let step = 1.0 / (n - 1) as f32;
    let mut points: Vec<Vec3> = (0..n * n)
        .map(|k| Vec3::new((k % n) as f32 * step, (k / n) as f32 * step, 0.0))
        .collect();
    let mut faces = Vec::new();
    for y in 0..n - 1 {
        for x in 0..n - 1 {
            let a = y * n + x;
            faces.extend([[a, a + 1, a + n + 1], [a, a + n + 1, a + n]]);
        }
    }
    let (stray, on) = (points.len() as u32, points.len() as u32 + 1);
    points.push(Vec3::new(0.51, 0.52, 2.0 * step));
    points.push(Vec3::new(0.31, 0.42, 0.0));
    let mut cloud = PointCloud::from_positions(points);
    cloud.faces = faces;
    let out = fit(&cloud, 2, Selection::HoleFree { quality: 1.0 });
    assert_eq!(out.stray_vertices, 1);
    let kept = out.kept.as_ref().expect("the stray is left out");
    assert_eq!(kept.len(), cloud.len() - 1);
    assert!(!kept.contains(&stray) && kept.contains(&on));
    let kept: Vec<Vec3> = kept.iter().map(|&i| cloud.positions[i as usize]).collect();
    let data = evaluate(&kept, &out.splats);
    assert_eq!(data.uncovered, 0);
    assert!(data.max < 1e-4, "data side {}", data.max);
    for s in &out.splats.splats {
        let r = s.radius as f64;
        for k in 0..=8 {
            let a = k as f64 * std::f64::consts::TAU / 8.0;
            let q = s.surface_point(2, r * a.cos(), r * a.sin());
            assert!(q.z.abs() < 1e-4, "a patch at {} bends to {}", s.origin, q.z);
        }
    }
}
