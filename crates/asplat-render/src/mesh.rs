//! The reference renderer: z-buffered triangles with smooth vertex normals
//! (area-weighted face normals), the same camera and shading as the splat
//! renderer, so a mesh's picture is the ground truth for its splats'.
use crate::camera::{shade, Camera};
use crate::image::{write_rgb8, Image};
use glam::Vec3;

/// Smooth per-vertex normals: the sum of the adjacent faces' area-weighted
/// normals, normalised.
pub fn vertex_normals(pos: &[Vec3], faces: &[[u32; 3]]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; pos.len()];
    for f in faces {
        let [a, b, c] = f.map(|i| pos[i as usize]);
        let fnrm = (b - a).cross(c - a);
        for &i in f {
            n[i as usize] += fnrm;
        }
    }
    n.into_iter().map(|v| v.normalize_or_zero()).collect()
}

/// Renders the mesh (`pos`, `faces`) with per-vertex `normals`.
pub fn render_mesh(
    pos: &[Vec3],
    normals: &[Vec3],
    faces: &[[u32; 3]],
    cam: &Camera,
    color: Vec3,
) -> Image {
    let (w, h) = (cam.width as usize, cam.height as usize);
    let mut img = Image::new(cam.width, cam.height);
    let proj: Vec<Option<(f32, f32, f32)>> = pos.iter().map(|p| cam.project(*p)).collect();
    for f in faces {
        let [Some(a), Some(b), Some(c)] = f.map(|i| proj[i as usize]) else {
            continue;
        };
        let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
        if area == 0.0 || !area.is_finite() {
            continue;
        }
        let x0 = a.0.min(b.0).min(c.0).floor().max(0.0) as i64;
        let x1 = a.0.max(b.0).max(c.0).ceil().min(w as f32 - 1.0) as i64;
        let y0 = a.1.min(b.1).min(c.1).floor().max(0.0) as i64;
        let y1 = a.1.max(b.1).max(c.1).ceil().min(h as f32 - 1.0) as i64;
        let [na, nb, nc] = f.map(|i| normals[i as usize]);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (x as f32, y as f32);
                // barycentrics in screen space
                let w0 = ((b.0 - px) * (c.1 - py) - (b.1 - py) * (c.0 - px)) / area;
                let w1 = ((c.0 - px) * (a.1 - py) - (c.1 - py) * (a.0 - px)) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                // perspective-correct: interpolate 1/z
                let iz = w0 / a.2 + w1 / b.2 + w2 / c.2;
                let z = 1.0 / iz;
                let p = (y as usize) * w + x as usize;
                if z >= img.depth[p] {
                    continue;
                }
                let (p0, p1, p2) = (w0 / a.2 * z, w1 / b.2 * z, w2 / c.2 * z);
                let n = (na * p0 + nb * p1 + nc * p2).normalize_or_zero();
                img.depth[p] = z;
                let view = cam.ray_dir(px, py).normalize();
                img.normal[p] = if n.dot(view) > 0.0 { -n } else { n };
                let col = shade(color, n, view);
                write_rgb8(&mut img.rgb[3 * p..3 * p + 3], col);
            }
        }
    }
    img
}
