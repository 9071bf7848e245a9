//! Times the neighbour stage's parts on a synthetic cloud.
use asplat_core::neighbors::{all_knn, NeighborIndex};
use std::time::Instant;
fn main() {
    let c = asplat_core::synth::blob(36_000, 1);
    for _ in 0..3 {
        let t = Instant::now();
        let idx = NeighborIndex::new(&c.positions);
        let t1 = t.elapsed();
        let k = all_knn(&c.positions, &idx, 17);
        let t2 = t.elapsed();
        let t3 = Instant::now();
        use rayon::prelude::*;
        let tot: usize = (0..c.positions.len()).into_par_iter().map_init(Vec::new, |b, i| { idx.knn_into(c.positions[i], 17, b); b.len() }).sum();
        println!("kiddo {:?} {tot}", t3.elapsed());
        println!("build {:?} all_knn {:?} ({})", t1, t2 - t1, k.len());
    }
}
#[allow(dead_code)]
fn kiddo_only() {}
