//! The fit's kernels on a 36,000-point blob (the bunny's size): the bulk
//! k-nearest-neighbour table, one MLS plane and quadric per point, and the
//! hole-free selection with everything before it (`cargo bench -p
//! asplat-core`). Whole-process figures are `asplat bench`'s.
// criterion_group! defines an undocumented function
#![allow(missing_docs)]
use asplat_core::neighbors::{all_knn, NeighborIndex};
use asplat_core::pipeline::{fit_cloud, FitConfig, NoProgress, Selection};
use asplat_core::{mls, synth};
use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use std::hint::black_box;

const POINTS: usize = 36_000;

fn knn(c: &mut Criterion) {
    let cloud = synth::blob(POINTS, 1);
    let index = NeighborIndex::new(&cloud.positions);
    c.bench_function("knn/all_knn k=17", |b| {
        b.iter(|| black_box(all_knn(&cloud.positions, &index, 17)))
    });
}

fn mls_fits(c: &mut Criterion) {
    let cloud = synth::blob(POINTS, 1);
    let index = NeighborIndex::new(&cloud.positions);
    let rows = all_knn(&cloud.positions, &index, 17);
    let pos = &cloud.positions;
    c.bench_function("mls/plane and quadric per point, k=16", |b| {
        b.iter(|| {
            let mut buf: Vec<DVec3> = Vec::with_capacity(17);
            let mut sum = 0.0;
            for (i, row) in rows.chunks_exact(17).enumerate() {
                buf.clear();
                buf.extend(row.iter().map(|&j| pos[j as usize].as_dvec3()));
                let p = pos[i].as_dvec3();
                if let Some(pl) = mls::fit_plane(p, &buf) {
                    sum += mls::fit_poly_with(&pl.frame, pl.h, p, &buf, 2, false).coeffs[0];
                }
            }
            black_box(sum)
        })
    });
}

fn selection(c: &mut Criterion) {
    let cloud = synth::blob(POINTS, 1);
    let mut group = c.benchmark_group("fit");
    group.sample_size(10);
    for (name, degree, selection) in [
        (
            "hole-free s=1 quadrics",
            2,
            Selection::HoleFree { quality: 1.0 },
        ),
        ("all, quadrics, k=16", 2, Selection::All),
    ] {
        let cfg = FitConfig {
            degree,
            selection,
            k: if selection == Selection::All { 16 } else { 100 },
            ..FitConfig::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| black_box(fit_cloud(&cloud, &cfg, &NoProgress).unwrap().splats.len()))
        });
    }
    group.finish();
}

criterion_group!(benches, knn, mls_fits, selection);
criterion_main!(benches);
