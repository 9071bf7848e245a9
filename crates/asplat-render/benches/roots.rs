//! The ray-polynomial root finder (SPEC §5): first roots of cubics and
//! quartics with three real roots in [−1, 1], as a splat's ray gives them
//! (`cargo bench -p asplat-render`).
// criterion_group! defines an undocumented function
#![allow(missing_docs)]
use asplat_render::roots::first_root_in;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

/// Coefficients (lowest first) of ∏ (s − r_i) for roots spread in [−1, 1].
fn polys(degree: usize, n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| {
            let mut c = vec![1.0];
            for j in 0..degree {
                let r = -0.9 + 1.8 * (((i * 7 + j * 13) % 97) as f64 / 96.0);
                let mut next = vec![0.0; c.len() + 1];
                for (k, a) in c.iter().enumerate() {
                    next[k] -= r * a;
                    next[k + 1] += a;
                }
                c = next;
            }
            c
        })
        .collect()
}

fn roots(c: &mut Criterion) {
    for degree in [3, 4] {
        let ps = polys(degree, 1024);
        c.bench_function(
            &format!("roots/first root, degree {degree}, 1024 rays"),
            |b| {
                b.iter(|| {
                    let mut sum = 0.0;
                    for p in &ps {
                        if let Some(r) = first_root_in(p, -1.0, 1.0, 1e-9, |_| true) {
                            sum += r;
                        }
                    }
                    black_box(sum)
                })
            },
        );
    }
}

criterion_group!(benches, roots);
criterion_main!(benches);
