//! The cloud in Morton order: neighbours then sit near each other in
//! memory, which keeps large clouds fast.
use crate::cloud::PointCloud;
use rayon::prelude::*;

/// A copy of `cloud` (without faces, intensity or classification: the fit
/// reads none of them) in Morton order of a 2¹⁰ grid over its bounding
/// box, and for each sorted point its index in `cloud`.
pub(super) fn spatial_sort(cloud: &PointCloud) -> (PointCloud, Vec<u32>) {
    let (lo, hi) = cloud.bbox();
    let scale = 1023.0 / (hi - lo).max_element().max(f32::MIN_POSITIVE);
    let spread = |v: u32| -> u64 {
        let mut x = v as u64 & 0x3ff;
        x = (x | (x << 16)) & 0x0300_00ff;
        x = (x | (x << 8)) & 0x0300_f00f;
        x = (x | (x << 4)) & 0x030c_30c3;
        (x | (x << 2)) & 0x0924_9249
    };
    let mut keyed: Vec<(u64, u32)> = cloud
        .positions
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let q = ((*p - lo) * scale).as_uvec3();
            (spread(q.x) | spread(q.y) << 1 | spread(q.z) << 2, i as u32)
        })
        .collect();
    keyed.par_sort_unstable();
    let perm: Vec<u32> = keyed.into_iter().map(|k| k.1).collect();
    let sorted = cloud.subset_with(&perm, false);
    (sorted, perm)
}
