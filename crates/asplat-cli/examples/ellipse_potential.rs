//! How much an elliptical cut could cover over a circular one (issue 11's
//! "elliptical splats with two radii"), measured on the default fit before
//! building one: per splat, along 16 directions of its tangent plane, how
//! far its patch stays within E of the input mesh (steps of R/16 out to
//! 4 R); the largest centred disc and the largest centred ellipse (16
//! orientations, axis ratios 1 to 0.2) inside that star; their areas.
//! `cargo run --release --example ellipse_potential MODEL|sphere E_REL [DEGREE]`
use asplat_core::mesh_distance::MeshDistance;
use asplat_core::pipeline::NoProgress;
use asplat_core::{fit_cloud, FitConfig};
use rayon::prelude::*;
use std::f64::consts::PI;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    // `sphere`: a control, the unit sphere's UV mesh (a quadric patch's
    // reach there is the same in every direction but for the facets)
    let cloud = match args[1].as_str() {
        "sphere" => asplat_core::synth::Star::Sphere.mesh(128),
        path => asplat_io::read_cloud(std::path::Path::new(path)).unwrap().0,
    };
    let e_rel: f64 = args[2].parse().unwrap();
    let mut cfg = FitConfig::default();
    if let Some(d) = args.get(3) {
        cfg.degree = d.parse().unwrap();
    }
    let out = fit_cloud(&cloud, &cfg, &NoProgress).unwrap();
    let (lo, hi) = cloud.bbox();
    let diag = (hi - lo).length() as f64;
    let e = e_rel * diag;
    let mesh = MeshDistance::new(&cloud.positions, &cloud.faces);
    let set = &out.splats;
    const K: usize = 16;
    let rows: Vec<Option<(f64, f64, f64)>> = set
        .splats
        .par_iter()
        .map_init(Vec::new, |buf, s| {
            let r0 = s.radius as f64;
            let dr = r0 / 16.0;
            let mut reach = [0.0f64; K];
            for (k, rk) in reach.iter_mut().enumerate() {
                let t = 2.0 * PI * k as f64 / K as f64;
                let mut r = dr;
                while r <= 4.0 * r0 {
                    let q = s.surface_point(set.degree, r * t.cos(), r * t.sin());
                    if mesh.distance(q, buf) > e {
                        break;
                    }
                    *rk = r;
                    r += dr;
                }
            }
            let disc = reach.iter().cloned().fold(f64::INFINITY, f64::min);
            if disc <= 0.0 {
                return None;
            }
            let mut best = disc * disc;
            for p in 0..16 {
                let phi = PI * p as f64 / 16.0;
                for qi in 2..=10 {
                    let q = qi as f64 / 10.0;
                    let a = (0..K)
                        .map(|k| {
                            let t = 2.0 * PI * k as f64 / K as f64 - phi;
                            let rho = q / ((q * t.cos()).powi(2) + t.sin().powi(2)).sqrt();
                            reach[k] / rho
                        })
                        .fold(f64::INFINITY, f64::min);
                    best = best.max(a * a * q);
                }
            }
            Some((disc * disc, best, r0 * r0))
        })
        .collect();
    let ok: Vec<_> = rows.iter().flatten().collect();
    let disc: f64 = ok.iter().map(|r| r.0).sum();
    let ell: f64 = ok.iter().map(|r| r.1).sum();
    let now: f64 = ok.iter().map(|r| r.2).sum();
    let mut ratios: Vec<f64> = ok.iter().map(|r| r.1 / r.0).collect();
    ratios.sort_by(f64::total_cmp);
    println!(
        "{} splats (degree {}), {} with no reach at E; area sums over the stored discs: disc reach {:.2}, ellipse reach {:.2}; ellipse / disc {:.3} (per splat median {:.3}, p90 {:.3})",
        set.len(),
        set.degree,
        rows.len() - ok.len(),
        disc / now,
        ell / now,
        ell / disc,
        ratios[ratios.len() / 2],
        ratios[ratios.len() * 9 / 10]
    );
}
