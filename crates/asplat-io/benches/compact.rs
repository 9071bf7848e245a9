//! The compact file's coders on one core: layout 3 (entropy coded) and
//! layout 2 (fixed records) encoding and decoding 100,000 coloured
//! quadrics and quartics (a fitted blob tiled 10 × 10), `cargo bench -p
//! asplat-io --bench compact`; splats a second are the count over the
//! median time.
// criterion_group! defines an undocumented function
#![allow(missing_docs)]
use asplat_core::testing::fit_hole_free;
use asplat_core::{synth, SplatSet};
use asplat_io::compact::{decode, encode_as, Layout};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;

/// A blob's hole-free fit, coloured, tiled to at least `n` splats.
fn tiled(degree: usize, n: usize) -> SplatSet {
    let mut cloud = synth::blob(8000, 3);
    cloud.colors = Some(
        cloud
            .positions
            .iter()
            .map(|p| [(p.x * 90.0 + 100.0) as u8, (p.y * 90.0 + 100.0) as u8, 180])
            .collect(),
    );
    let one = fit_hole_free(&cloud, degree);
    let mut set = one.clone();
    set.splats.clear();
    let mut i = 0;
    while set.splats.len() < n {
        let shift = glam::Vec3::new((i % 10) as f32 * 2.5, (i / 10) as f32 * 2.5, 0.0);
        set.splats
            .extend(one.splats.iter().map(|s| asplat_core::Splat {
                origin: s.origin + shift,
                ..*s
            }));
        i += 1;
    }
    set.splats.truncate(n);
    set
}

fn coders(c: &mut Criterion) {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let n = 100_000;
    for degree in [2, 4] {
        let set = tiled(degree, n);
        let mut g = c.benchmark_group(format!("compact/degree {degree}"));
        g.throughput(Throughput::Elements(n as u64));
        g.sample_size(10);
        for (name, layout) in [
            ("layout 3", Layout::default()),
            ("layout 2", Layout::Fixed { zstd: false }),
        ] {
            let bytes = encode_as(&set, &layout).unwrap();
            g.bench_function(format!("{name} encode"), |b| {
                b.iter(|| one.install(|| black_box(encode_as(&set, &layout).unwrap())))
            });
            g.bench_function(format!("{name} decode"), |b| {
                b.iter(|| black_box(decode(&bytes).unwrap()))
            });
        }
        g.finish();
    }
}

criterion_group!(benches, coders);
criterion_main!(benches);
