//! The splat surface as triangles (mesh export): every patch triangulated
//! inside its disc on a polar grid.
//!
//! Splat j's patch, p(u, v) = o + u·û + v·v̂ + g(u, v)·n (SPEC §2), is
//! sampled at its centre and on `rings` circles of radius R·i/rings, each
//! with `spokes` = [`SPOKES_PER_RING`]·rings points at angles 2πk/spokes.
//! The centre joins the first ring as a fan; consecutive rings are joined
//! by two triangles per spoke. Triangles wind counter-clockwise seen from
//! the splat's normal (û → v̂ is counter-clockwise about n = û × v̂), so
//! mesh tools take the same side for the front. Each vertex carries the
//! patch normal there, (−g_u, −g_v, 1) in the splat frame, and the splat's
//! colour.
//!
//! By default ([`Trim::Owned`]) each patch keeps only the triangles near
//! the part of the surface its splat owns, so overlapping discs (the
//! hole-free selection makes them overlap, §2.3.2) give one layer; the
//! mesh is then one surface piece per splat, overlapping its neighbours by
//! about a triangle, rather than one stitched manifold. [`Trim::Whole`]
//! keeps every disc whole.
use crate::resample::Owners;
use crate::{PointCloud, SplatSet};
use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// Points on the outermost ring per ring of resolution: with the default
/// 4 rings, 16 spokes, whose polygon keeps 97.4 % of the disc's area.
pub const SPOKES_PER_RING: usize = 4;

/// The default number of rings.
pub const DEFAULT_RINGS: usize = 4;

/// Vertices one splat gets with `rings` rings.
pub fn vertices_per_splat(rings: usize) -> usize {
    1 + rings * spokes(rings)
}

/// Triangles one splat gets with `rings` rings: a fan of `spokes` round
/// the centre, then two per spoke between consecutive rings.
pub fn triangles_per_splat(rings: usize) -> usize {
    spokes(rings) * (2 * rings - 1)
}

fn spokes(rings: usize) -> usize {
    SPOKES_PER_RING * rings
}

/// A mesh vertex: position, normal, colour.
type Vertex = (Vec3, Vec3, [u8; 3]);

/// How much of each disc is triangulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Trim {
    /// Only the part of each patch its splat owns ([`Owners`]: the nearest
    /// origin facing its way), plus one ring step of slack: one layer, with
    /// a seam only where two cells meet. The default: a patch is most
    /// accurate near its own point (§2.3.1's weights peak there), and a
    /// z-buffer shows whole overlapping discs as crease lines at their
    /// rims, where the patches are least accurate.
    #[default]
    Owned,
    /// Every disc whole: a soup of overlapping patches, as the splats are.
    Whole,
}

/// The triangles of one splat's polar grid of `rings` rings and `ns`
/// spokes, counter-clockwise seen from its normal: a fan about the centre,
/// then two triangles per cell of each ring.
fn polar_pattern(rings: usize, ns: usize) -> Vec<[u32; 3]> {
    // the vertices' indices within one splat: centre 0, ring i (1-based)
    // spoke k at 1 + (i − 1)·spokes + k
    let local = |i: usize, k: usize| (1 + (i - 1) * ns + k % ns) as u32;
    let mut pattern = Vec::with_capacity(triangles_per_splat(rings));
    for k in 0..ns {
        pattern.push([0, local(1, k), local(1, k + 1)]);
    }
    for i in 1..rings {
        for k in 0..ns {
            let (a, b) = (local(i, k), local(i, k + 1));
            let (c, d) = (local(i + 1, k), local(i + 1, k + 1));
            pattern.push([a, c, d]);
            pattern.push([a, d, b]);
        }
    }
    pattern
}

/// Every patch of `set` triangulated with `rings` (≥ 1) rings, trimmed as
/// `trim` says: positions, normals, colours (where the set has them) and
/// faces; only vertices a triangle uses are kept.
pub fn tessellate(set: &SplatSet, rings: usize, trim: Trim) -> PointCloud {
    let rings = rings.max(1);
    let ns = spokes(rings);
    let nv = vertices_per_splat(rings);
    let m = set.degree;
    let dirs: Vec<(f64, f64)> = (0..ns)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / ns as f64;
            (t.cos(), t.sin())
        })
        .collect();
    let pattern = polar_pattern(rings, ns);
    let owners = Owners::new(set);
    let blend = Blend::new(set, &owners);
    // per splat: its vertices, and the triangles it keeps (local indices)
    let pieces: Vec<(Vec<Vertex>, Vec<[u32; 3]>)> = set
        .splats
        .par_iter()
        .enumerate()
        .map_init(Vec::new, |buf, (j, s)| {
            let f = s.frame();
            let c = s.coeffs_f64();
            let r = s.radius as f64;
            let point = |u: f64, v: f64| {
                let q = f.patch_at(m, &c, u, v);
                (q.point.as_vec3(), q.normal.as_vec3(), s.color)
            };
            let mut verts = Vec::with_capacity(nv);
            verts.push(point(0.0, 0.0));
            for i in 1..=rings {
                let rho = r * i as f64 / rings as f64;
                verts.extend(dirs.iter().map(|&(cu, su)| point(rho * cu, rho * su)));
            }
            // a clip line keeps the triangles whose centroid it keeps
            let unit = |i: u32| match i as usize {
                0 => (0.0, 0.0),
                i => {
                    let (cu, su) = dirs[(i - 1) % dirs.len()];
                    let rho = ((i - 1) / dirs.len() + 1) as f64 / rings as f64;
                    (rho * cu, rho * su)
                }
            };
            let kept = |t: &[u32; 3]| {
                let (a, b, c) = (unit(t[0]), unit(t[1]), unit(t[2]));
                s.clip
                    .keeps_unit((a.0 + b.0 + c.0) / 3.0, (a.1 + b.1 + c.1) / 3.0)
            };
            let tris: Vec<[u32; 3]> = match trim {
                Trim::Whole => pattern.iter().copied().filter(kept).collect(),
                Trim::Owned => {
                    // a triangle stays where its splat owns some point of
                    // it: with c its centroid and e its farthest corner
                    // from c, a point q of it owned by j has, for every
                    // rival i, |c − o_j| ≤ |q − o_j| + e ≤ |q − o_i| + e ≤
                    // |c − o_i| + 2e; so the test at c with slack 2e keeps
                    // every triangle that may hold a point of j's cell, and
                    // the kept triangles cover the cell whatever its size
                    pattern
                        .iter()
                        .copied()
                        .filter(kept)
                        .filter(|t| {
                            let [a, b, c] = t.map(|i| verts[i as usize]);
                            let p = (a.0 + b.0 + c.0) / 3.0;
                            let e = p.distance(a.0).max(p.distance(b.0)).max(p.distance(c.0));
                            owners.owns(j, p, a.1 + b.1 + c.1, 2.0 * e, buf)
                        })
                        .collect()
                }
            };
            if trim == Trim::Owned {
                // only the vertices of kept triangles move
                let mut used = vec![false; verts.len()];
                for &i in tris.iter().flatten() {
                    used[i as usize] = true;
                }
                for (v, u) in verts.iter_mut().zip(used) {
                    if u {
                        *v = blend.at(j, v.0, v.1, buf);
                    }
                }
            }
            (verts, tris)
        })
        .collect();
    let mut out = PointCloud::default();
    let mut normals = Vec::new();
    let mut colors = Vec::new();
    let mut remap = vec![u32::MAX; nv];
    for (verts, tris) in pieces {
        // only the vertices a kept triangle uses
        remap.fill(u32::MAX);
        for &i in tris.iter().flatten() {
            if remap[i as usize] == u32::MAX {
                remap[i as usize] = out.positions.len() as u32;
                out.positions.push(verts[i as usize].0);
                normals.push(verts[i as usize].1);
                colors.push(verts[i as usize].2);
            }
        }
        out.faces
            .extend(tris.iter().map(|t| t.map(|i| remap[i as usize])));
    }
    out.normals = Some(normals);
    out.colors = set.has_color.then_some(colors);
    out.sensors = set.sensors.clone();
    out
}

/// The surface the splat renderer draws where splats overlap (SPEC §5,
/// pass 2): at a point, the patches whose discs hold it, on its side,
/// weighted by α = exp(−ρ²/σ²) (ρ its distance from each splat's centre
/// over R, σ = [`BLEND_WIDTH`], the renderer's default), blended in
/// position, normal and colour. Moving the kept vertices of every cell
/// onto it makes the patches meet where the cells do, and shade there as
/// the splats do.
struct Blend<'a> {
    set: &'a SplatSet,
    owners: &'a Owners<'a>,
    max_radius: f32,
}

/// σ of the blending weights, as the renderer's default `blend_width`.
pub const BLEND_WIDTH: f64 = 0.6;

impl<'a> Blend<'a> {
    fn new(set: &'a SplatSet, owners: &'a Owners<'a>) -> Self {
        let max_radius = set.splats.iter().map(|s| s.radius).fold(0.0, f32::max);
        Self {
            set,
            owners,
            max_radius,
        }
    }

    /// The blended point, normal and colour at `p` (normal `n`) of splat
    /// `j`'s patch.
    fn at(&self, j: usize, p: Vec3, n: Vec3, buf: &mut Vec<crate::neighbors::Neighbor>) -> Vertex {
        let m = self.set.degree;
        let inv_s2 = 1.0 / (BLEND_WIDTH * BLEND_WIDTH);
        self.owners.index().within_into(p, self.max_radius, buf);
        let (mut wp, mut wn, mut wc, mut ws) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, 0.0);
        let pd = p.as_dvec3();
        for nb in buf.iter() {
            let i = nb.index as usize;
            let s = &self.set.splats[i];
            if i != j && s.normal.dot(n) <= 0.0 {
                continue; // the other side of a thin part
            }
            let f = s.frame();
            let l = f.to_local(pd);
            let r = s.radius as f64;
            if !s.keeps(l.x, l.y) {
                continue;
            }
            let rho2 = (l.x * l.x + l.y * l.y) / (r * r);
            let q = f.patch_at(m, &s.coeffs_f64(), l.x, l.y);
            // a patch that passes far above or below the point is another
            // sheet, not an overlap (the renderer's depth offset δ)
            if (q.point - pd).dot(f.n).abs() > 0.25 * r && i != j {
                continue;
            }
            let w = (-rho2 * inv_s2).exp();
            wp += w * q.point;
            wn += w * q.normal;
            wc += w * DVec3::new(s.color[0] as f64, s.color[1] as f64, s.color[2] as f64);
            ws += w;
        }
        if !(ws > 0.0) {
            return (p, n, self.set.splats[j].color);
        }
        let c = (wc / ws).round().clamp(DVec3::ZERO, DVec3::splat(255.0));
        (
            (wp / ws).as_vec3(),
            wn.normalize().as_vec3(),
            [c.x as u8, c.y as u8, c.z as u8],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poly;
    use crate::Splat;

    fn one_splat(degree: usize, coeffs: &[f32]) -> SplatSet {
        let mut s = Splat {
            origin: Vec3::new(1.0, 2.0, 3.0),
            normal: Vec3::Z,
            u: Vec3::X,
            radius: 0.5,
            h: 0.5,
            coeffs: [0.0; crate::poly::MAX_COEFFS],
            color: [10, 20, 30],
            clip: crate::Clip::NONE,
        };
        s.coeffs[..coeffs.len()].copy_from_slice(coeffs);
        SplatSet {
            degree,
            splats: vec![s],
            ..SplatSet::default()
        }
    }

    #[test]
    fn counts_follow_the_rings() {
        let set = one_splat(1, &[0.0, 0.0, 0.0]);
        for rings in 1..6 {
            let m = tessellate(&set, rings, Trim::Whole);
            assert_eq!(m.positions.len(), vertices_per_splat(rings));
            assert_eq!(m.faces.len(), triangles_per_splat(rings));
            // every vertex is used
            let mut used = vec![false; m.positions.len()];
            for f in &m.faces {
                for &i in f {
                    used[i as usize] = true;
                }
            }
            assert!(used.iter().all(|u| *u));
        }
    }

    #[test]
    fn a_flat_disc_tiles_its_polygon_facing_its_normal() {
        let set = one_splat(1, &[0.0, 0.0, 0.0]);
        let m = tessellate(&set, 4, Trim::Whole);
        let (mut area, n) = (0.0f64, 16.0f64);
        for f in &m.faces {
            let [a, b, c] = f.map(|i| m.positions[i as usize]);
            let cr = (b - a).cross(c - a);
            // counter-clockwise about the normal: every face faces +z
            assert!(cr.z > 0.0, "face {f:?} winds the wrong way");
            area += cr.length() as f64 / 2.0;
        }
        // the 16-gon inscribed in the disc of radius 0.5
        let polygon = 0.5 * n * 0.25 * (std::f64::consts::TAU / n).sin();
        assert!(
            (area - polygon).abs() < 1e-5 * polygon,
            "{area} vs {polygon}"
        );
        for p in &m.positions {
            assert!((p.z - 3.0).abs() < 1e-6);
            assert!(p.truncate().distance(glam::Vec2::new(1.0, 2.0)) <= 0.5 + 1e-6);
        }
    }

    #[test]
    fn vertices_lie_on_the_patch_with_its_normal() {
        // g = 0.1 + 0.3u − 0.2v + 0.8u² + 0.1uv − 0.5v²
        let set = one_splat(2, &[0.1, 0.3, -0.2, 0.8, 0.1, -0.5]);
        let s = &set.splats[0];
        let m = tessellate(&set, 3, Trim::Whole);
        let c = s.coeffs_f64();
        for (p, n) in m.positions.iter().zip(m.normals.as_ref().unwrap()) {
            let l = *p - s.origin;
            let (u, v, w) = (l.x as f64, l.y as f64, l.z as f64);
            let (g, gu, gv) = poly::eval_grad(2, &c, u, v);
            assert!((w - g).abs() < 1e-6, "off the patch by {}", w - g);
            let want = DVec3::new(-gu, -gv, 1.0).normalize().as_vec3();
            assert!(n.dot(want) > 1.0 - 1e-6);
        }
    }

    /// The nearest hit of the ray o + t·d (t > 0) on the mesh, by
    /// Möller–Trumbore over every triangle.
    fn first_hit(m: &PointCloud, o: Vec3, d: Vec3) -> Option<(f32, usize)> {
        let mut best: Option<(f32, usize)> = None;
        for (k, f) in m.faces.iter().enumerate() {
            let [a, b, c] = f.map(|i| m.positions[i as usize]);
            let (e1, e2) = (b - a, c - a);
            let pv = d.cross(e2);
            let det = e1.dot(pv);
            if det.abs() < 1e-12 {
                continue;
            }
            let tv = o - a;
            let u = tv.dot(pv) / det;
            let qv = tv.cross(e1);
            let v = d.dot(qv) / det;
            let t = e2.dot(qv) / det;
            if u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0 && best.is_none_or(|b| t < b.0) {
                best = Some((t, k));
            }
        }
        best
    }

    fn area(m: &PointCloud) -> f64 {
        m.faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| m.positions[i as usize]);
                (b - a).cross(c - a).length() as f64 / 2.0
            })
            .sum()
    }

    #[test]
    fn owned_patches_close_a_sphere_and_tend_to_one_layer() {
        let set = crate::testing::fit_hole_free(&crate::synth::sphere(3000, 1.0, 3), 2);
        let sphere = 4.0 * std::f64::consts::PI;
        let whole = area(&tessellate(&set, 4, Trim::Whole)) / sphere;
        // the layers over the sphere: whole discs overlap several deep;
        // owned cells overlap by the triangles along their seams, fewer
        // the finer the grid
        let layers: Vec<f64> = [4, 8, 16]
            .map(|r| area(&tessellate(&set, r, Trim::Owned)) / sphere)
            .to_vec();
        assert!(whole > 2.5, "whole discs cover {whole:.2} times");
        assert!(layers[0] < 0.85 * whole, "{layers:?} vs whole {whole:.2}");
        assert!(layers[0] > layers[1] && layers[1] > layers[2], "{layers:?}");
        assert!((layers[2] - 1.0).abs() < 0.25, "{layers:?}");
        // and no holes: every ray from the centre meets it
        let owned = tessellate(&set, 4, Trim::Owned);
        let dirs = crate::synth::fibonacci_sphere(1500, 0.0, 1);
        let missed = dirs
            .iter()
            .filter(|d| first_hit(&owned, Vec3::ZERO, d.as_vec3()).is_none())
            .count();
        assert_eq!(missed, 0, "{missed} of {} rays pass through", dirs.len());
    }

    #[test]
    fn the_far_side_of_a_thin_plate_never_takes_the_near_side() {
        // faces 0.04 apart with points 0.05 apart: the far face's origins
        // are often nearer than the near face's own
        let (mut cloud, normals) = crate::synth::thin_plate(0.05, 0.02, 4);
        cloud.normals = Some(normals);
        let set = crate::testing::fit_hole_free(&cloud, 2);
        let m = tessellate(&set, 4, Trim::Owned);
        let mut rng = crate::synth::SplitMix::new(9);
        for _ in 0..400 {
            let (x, y) = (0.8 * rng.sym() as f32, 0.8 * rng.sym() as f32);
            if x * x + y * y > 0.64 {
                continue;
            }
            let (t, k) = first_hit(&m, Vec3::new(x, y, 2.0), -Vec3::Z)
                .unwrap_or_else(|| panic!("the ray at ({x}, {y}) passes through"));
            let z = 2.0 - t;
            assert!(
                z > 0.0,
                "at ({x}, {y}) the first hit is the far face (z {z})"
            );
            let f = m.faces[k].map(|i| m.positions[i as usize]);
            assert!(
                (f[1] - f[0]).cross(f[2] - f[0]).z > 0.0,
                "a back-facing triangle"
            );
        }
    }
}
