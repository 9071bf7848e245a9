//! Reference pictures to measure splats against: the input's own mesh
//! where it has faces, else one flat splat per input point (surfels).
use super::{camera, fitting::fit_and_measure, SIZE};
use crate::progress::Bars;
use anyhow::{Context, Result};
use asplat_core::{FitConfig, PointCloud, Selection, SplatSet};
use asplat_render::mesh::{render_mesh, vertex_normals};
use asplat_render::{Image, RenderConfig, SplatRenderer};
use glam::Vec3;

/// The reference for a cloud without faces: one flat splat (surfel) per
/// input point, k = 16, R = h: the densest representation of its own points.
pub fn surfel_reference(cloud: &PointCloud, spec: &str) -> Result<SplatSet> {
    let cfg = FitConfig {
        degree: 1,
        k: 16,
        selection: Selection::All,
        ..FitConfig::default()
    };
    Ok(
        fit_and_measure(cloud, &cfg, &Bars::new(cloud.len(), false), false)
            .with_context(|| spec.to_string())?
            .out
            .splats,
    )
}

/// The mesh of `cloud` drawn from each of `views` (SIZE², framing `bb`).
pub fn mesh_pictures(cloud: &PointCloud, bb: (Vec3, Vec3), views: &[(f32, f32)]) -> Vec<Image> {
    let normals = vertex_normals(&cloud.positions, &cloud.faces);
    let base = RenderConfig::default().base_color;
    views
        .iter()
        .map(|&v| {
            let cam = camera(bb, v, SIZE, SIZE);
            render_mesh(&cloud.positions, &normals, &cloud.faces, &cam, base)
        })
        .collect()
}

/// The reference pictures of a model from `views`: its mesh, or for a bare
/// cloud a surfel reference made from its own points; and which it is.
pub fn references(
    cloud: &PointCloud,
    spec: &str,
    bb: (Vec3, Vec3),
    views: &[(f32, f32)],
) -> Result<(Vec<Image>, &'static str)> {
    if !cloud.faces.is_empty() {
        return Ok((mesh_pictures(cloud, bb, views), "mesh"));
    }
    let set = surfel_reference(cloud, spec)?;
    let mut r = SplatRenderer::new(&set);
    let imgs = views
        .iter()
        .map(|&v| {
            let mut img = Image::default();
            r.render(
                &camera(bb, v, SIZE, SIZE),
                &RenderConfig::default(),
                &mut img,
            );
            img
        })
        .collect();
    Ok((imgs, "surfels from the input points"))
}
