//! What the compact file's tests share: a fitted, coloured blob.
use asplat_core::testing::fit_hole_free;
use asplat_core::{synth, SplatSet};

/// The hole-free fit of a 4,000-point blob at `degree`, coloured by
/// position, with its source box and one sensor.
pub fn fitted(degree: usize) -> SplatSet {
    let mut cloud = synth::blob(4000, 7);
    if cloud.colors.is_none() {
        cloud.colors = Some(
            cloud
                .positions
                .iter()
                .map(|p| [(p.x * 100.0) as u8, (p.y * 100.0) as u8, 200])
                .collect(),
        );
    }
    let mut set = fit_hole_free(&cloud, degree);
    set.has_color = true;
    set.source_bbox = Some(cloud.bbox());
    set.sensors = vec![glam::Vec3::new(0.0, 0.0, 3.0)];
    set
}
