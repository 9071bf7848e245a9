//! The overhang tests on small made-up surfaces: the ring trim and the clip
//! line.
use super::MAX_COEFFS;

/// The ring trim on a mesh measures to the surface: a flat disc lifted
/// 0.1 (one spacing) off a flat grid mesh of spacing 0.1 stands past it
/// by more than [`super::super::MESH_OVERHANG_SPACINGS`] spacings and
/// shrinks to the one-spacing floor, while the nearest-vertex test (the
/// same points without faces) finds every sample within 1.5 spacings
/// of a vertex (at most √(0.1² + 0.0707²) = 0.122) and keeps it whole.
#[test]
fn a_disc_off_a_coarse_mesh_is_trimmed_by_its_distance_to_the_surface() {
    use crate::cloud::PointCloud;
    use crate::pipeline::{FitConfig, NoProgress};
    use crate::splat::Splat;
    use glam::Vec3;
    let n = 21;
    let positions: Vec<Vec3> = (0..n * n)
        .map(|i| Vec3::new((i % n) as f32 * 0.1, (i / n) as f32 * 0.1, 0.0))
        .collect();
    let mut faces = Vec::new();
    for y in 0..n - 1 {
        for x in 0..n - 1 {
            let a = (y * n + x) as u32;
            let (b, c, d) = (a + 1, a + n as u32, a + n as u32 + 1);
            faces.extend([[a, b, d], [a, d, c]]);
        }
    }
    let mesh = PointCloud {
        positions,
        faces,
        ..Default::default()
    };
    let cfg = FitConfig::default();
    let disc = Splat {
        origin: Vec3::new(1.0, 1.0, 0.1),
        normal: Vec3::Z,
        u: Vec3::X,
        radius: 0.6,
        h: 0.6,
        coeffs: [0.0; MAX_COEFFS],
        color: [0; 3],
        clip: crate::Clip::NONE,
    };
    let radius = |faces: bool| {
        let mut fit =
            super::Fit::neighbors(std::borrow::Cow::Borrowed(&mesh), true, &cfg, &NoProgress);
        if faces {
            fit = fit.with_surface(&mesh.positions, &mesh.faces, None);
        }
        fit.planes(&NoProgress).unwrap();
        assert!((fit.spacing - 0.1).abs() < 1e-3, "spacing {}", fit.spacing);
        (
            fit.trimmed_radius(&disc, true, &mut Vec::new()),
            fit.spacing,
        )
    };
    let (to_surface, spacing) = radius(true);
    assert!(
        (to_surface - spacing).abs() < 1e-9,
        "trimmed to the floor: {to_surface}"
    );
    let (to_vertices, _) = radius(false);
    assert!(
        (to_vertices - 0.6).abs() < 1e-6,
        "kept whole: {to_vertices}"
    );
}

/// A square sheet of 31 × 31 points at spacing 0.1 in the plane z = 0
/// (no faces).
fn sheet() -> crate::cloud::PointCloud {
    let n = 31;
    crate::cloud::PointCloud {
        positions: (0..n * n)
            .map(|i| glam::Vec3::new((i % n) as f32 * 0.1, (i / n) as f32 * 0.1, 0.0))
            .collect(),
        ..Default::default()
    }
}

/// The overhang test on a cloud with noise σ: a sample past the rim
/// along the plane by more than the tolerance plus σ stands off, one
/// inside the data within 3σ across it does not.
#[test]
fn past_a_noisy_rim_along_the_plane_stands_off_and_across_it_does_not() {
    use crate::pipeline::{FitConfig, NoProgress};
    use glam::DVec3;
    // the sheet ends at x = 3; its noise taken as σ = 0.5 spacing
    let sheet = sheet();
    let cfg = FitConfig::default();
    let mut f = super::Fit::neighbors(std::borrow::Cow::Borrowed(&sheet), false, &cfg, &NoProgress);
    f.planes(&NoProgress).unwrap();
    f.noise = 0.05;
    let mult = cfg.overhang.expect("on by default");
    let off = |q: DVec3| f.stands_off(q, mult, 0.2, false, &mut Vec::new());
    // 2.5 spacings past the rim in the plane: within 1.5 spacings + 3σ
    // of the last point, yet past the rim by more than 1.5 + σ
    assert!(off(DVec3::new(3.25, 1.5, 0.0)));
    assert!(!off(DVec3::new(3.15, 1.5, 0.0)));
    // inside, 1.2 spacings off the sheet (within its 3σ scatter)
    assert!(!off(DVec3::new(1.55, 1.55, 0.12)));
    // 3σ and more off the sheet
    assert!(off(DVec3::new(1.5, 1.5, 0.31)));
}

/// The clip line skips the discs the ring trim left whole
/// (`Fit::whole`): on a sheet of points (no faces), discs at random
/// spots and sizes, many reaching past its edges, get the same clip
/// line from a fit that trimmed them first (the whole ones remembered)
/// as from one that did not, and every disc remembered has no line.
#[test]
fn a_disc_the_trim_left_whole_gets_the_clip_line_its_samples_give() {
    use crate::pipeline::{FitConfig, NoProgress};
    use crate::splat::Splat;
    use glam::Vec3;
    let sheet = sheet();
    let cfg = FitConfig::default();
    let fit = |_| {
        let mut f =
            super::Fit::neighbors(std::borrow::Cow::Borrowed(&sheet), false, &cfg, &NoProgress);
        f.planes(&NoProgress).unwrap();
        f
    };
    let (trimmed, fresh) = (fit(0), fit(1));
    let mut rng = crate::synth::SplitMix::new(7);
    let (mut remembered, mut lines) = (0, 0);
    for _ in 0..200 {
        let disc = Splat {
            origin: Vec3::new(
                rng.next_f64() as f32 * 3.0,
                rng.next_f64() as f32 * 3.0,
                0.0,
            ),
            normal: Vec3::Z,
            u: Vec3::X,
            radius: 0.1 + rng.next_f64() as f32 * 0.6,
            h: 0.2,
            coeffs: [0.0; MAX_COEFFS],
            color: [0; 3],
            clip: crate::Clip::NONE,
        };
        let mult = cfg.overhang.expect("on by default");
        let line = |f: &super::Fit| {
            f.clip_line(
                &disc,
                mult,
                false,
                &mut Vec::new(),
                &mut Vec::new(),
                &mut Vec::new(),
            )
        };
        trimmed.trimmed_radius(&disc, false, &mut Vec::new());
        let whole = trimmed
            .whole
            .lock()
            .unwrap()
            .contains(&super::WholeDisc::of(&disc, false));
        let (a, b) = (line(&trimmed), line(&fresh));
        assert_eq!(a, b, "{disc:?}");
        if whole {
            assert_eq!(b, crate::Clip::NONE);
        }
        remembered += whole as usize;
        lines += b.cuts() as usize;
    }
    assert!(
        remembered > 20 && lines > 20,
        "{remembered} whole, {lines} clipped"
    );
}
