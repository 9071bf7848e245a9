//! Export to the 3D Gaussian Splatting PLY (Kerbl et al. 2023), the file
//! SuperSplat, brush, gsplat and the web viewers read.
//!
//! The file: binary little endian, one `element vertex N`, float
//! properties `x y z nx ny nz f_dc_0 f_dc_1 f_dc_2 opacity scale_0 scale_1
//! scale_2 rot_0 rot_1 rot_2 rot_3`, no comments. Values are stored before
//! activation, as the viewers expect: opacity as a logit, scales as logs,
//! the rotation as a quaternion (w, x, y, z), colour as the degree-0
//! spherical-harmonic coefficient `f_dc = (rgb − 0.5) / C0`, C0 =
//! 0.28209479177387814.
//!
//! Each Gaussian is flat: its scale along its normal is [`THICKNESS`] of
//! its tangent scale (as 2D Gaussian exports do), so it reads as a piece of
//! surface. A splat becomes:
//! * **degree 1** (a flat disc): one Gaussian at the centre, tangent σ =
//!   R/2, so the disc's rim sits at 2σ and neighbouring discs, which
//!   overlap by construction (the hole-free selection), blend without
//!   holes or visible rims;
//! * **degree ≥ 2** (a curved patch): [`CURVED_PIECES`] flat Gaussians
//!   that follow the patch: one at the centre and six on the ring at 0.6 R,
//!   each at its patch point, turned to the patch's normal there, with
//!   tangent σ = 0.3 R. Seven pieces of σ = 0.3 R cover the disc as one
//!   of σ = R/2 does, and a flat piece of that width departs from a quadric
//!   of curvature κ by about κ(0.6σ)², a ninth of what one flat Gaussian
//!   over the whole disc would, so the curvature shows in a viewer that
//!   only knows Gaussians. A piece whose centre lies beyond the splat's
//!   clip line ([`asplat_core::Clip`]) is left out.
use crate::error::{IoError, Result};
use asplat_core::SplatSet;
use glam::{DVec3, Mat3, Quat, Vec3};
use rayon::prelude::*;
use std::io::Write;
use std::path::Path;

/// The degree-0 spherical harmonic's constant.
pub const SH_C0: f32 = 0.282_094_8;
/// Scale along the normal, as a fraction of the tangent scale.
pub const THICKNESS: f32 = 0.02;
/// Opacity of every Gaussian (stored as its logit).
pub const OPACITY: f32 = 0.95;
/// Gaussians per curved splat.
pub const CURVED_PIECES: usize = 7;
/// The colour of a splat set without colours.
pub const GREY: [u8; 3] = [180, 180, 180];

/// One Gaussian, activated values (the writer stores logit and logs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Gaussian {
    /// Centre.
    pub center: Vec3,
    /// Unit normal.
    pub normal: Vec3,
    /// Colour, 0–1.
    pub rgb: Vec3,
    /// Opacity, 0–1.
    pub opacity: f32,
    /// Standard deviations along the rotation's x, y (tangent) and z
    /// (normal) axes.
    pub scale: Vec3,
    /// Rotation taking the Gaussian's axes to the world.
    pub rotation: Quat,
    /// The splat it came from.
    pub splat: u32,
}

/// The Gaussians of a splat set (see the module notes).
pub fn gaussians(set: &SplatSet) -> Vec<Gaussian> {
    let m = set.degree;
    let curved = m >= 2;
    let per = if curved { CURVED_PIECES } else { 1 };
    let mut out = vec![Gaussian::default(); set.len() * per];
    out.par_chunks_mut(per)
        .zip(set.splats.par_iter())
        .enumerate()
        .for_each(|(j, (slot, s))| {
            let c = s.coeffs_f64();
            let f = s.frame();
            let r = s.radius as f64;
            let col = if set.has_color { s.color } else { GREY };
            let rgb = Vec3::new(col[0] as f32, col[1] as f32, col[2] as f32) / 255.0;
            let mut next = 0;
            let mut piece = |u: f64, v: f64, sigma: f64| {
                if curved && !s.keeps(u, v) {
                    // left out below (an opacity of 0 marks it)
                    next += 1;
                    return;
                }
                let q = f.patch_at(m, &c, u, v);
                // tangents and normal of the patch at (u, v), in world space
                let tu = f.to_world_dir(DVec3::new(1.0, 0.0, q.grad.0)).normalize();
                let n = q.normal;
                let tv = n.cross(tu);
                let rot =
                    Quat::from_mat3(&Mat3::from_cols(tu.as_vec3(), tv.as_vec3(), n.as_vec3()))
                        .normalize();
                let sg = sigma as f32;
                slot[next] = Gaussian {
                    center: q.point.as_vec3(),
                    normal: n.as_vec3(),
                    rgb,
                    opacity: OPACITY,
                    scale: Vec3::new(sg, sg, sg * THICKNESS),
                    rotation: rot,
                    splat: j as u32,
                };
                next += 1;
            };
            if curved {
                piece(0.0, 0.0, 0.3 * r);
                for k in 0..6 {
                    let a = std::f64::consts::TAU * k as f64 / 6.0;
                    piece(0.6 * r * a.cos(), 0.6 * r * a.sin(), 0.3 * r);
                }
            } else {
                piece(0.0, 0.0, 0.5 * r);
            }
        });
    if set.splats.iter().any(|s| s.clip.cuts()) {
        out.retain(|g| g.opacity > 0.0);
    }
    out
}

/// The 3DGS PLY's bytes.
pub fn encode_3dgs(gs: &[Gaussian]) -> Vec<u8> {
    let props = [
        "x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0",
        "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3",
    ];
    let mut out = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\n",
        gs.len()
    );
    for p in props {
        out += &format!("property float {p}\n");
    }
    out += "end_header\n";
    let mut b = out.into_bytes();
    let head = b.len();
    let rec = 4 * props.len();
    b.resize(head + gs.len() * rec, 0);
    let logit = |p: f32| (p / (1.0 - p)).ln();
    b[head..]
        .par_chunks_mut(rec)
        .zip(gs.par_iter())
        .for_each(|(r, g)| {
            let dc = (g.rgb - 0.5) / SH_C0;
            let q = g.rotation;
            for (i, x) in [
                g.center.x,
                g.center.y,
                g.center.z,
                g.normal.x,
                g.normal.y,
                g.normal.z,
                dc.x,
                dc.y,
                dc.z,
                logit(g.opacity),
                g.scale.x.ln(),
                g.scale.y.ln(),
                g.scale.z.ln(),
                q.w,
                q.x,
                q.y,
                q.z,
            ]
            .iter()
            .enumerate()
            {
                r[4 * i..4 * i + 4].copy_from_slice(&x.to_le_bytes());
            }
        });
    b
}

/// Writes the 3DGS PLY of a splat set (atomically); returns the count.
pub fn write_3dgs(path: &Path, set: &SplatSet) -> Result<usize> {
    let gs = gaussians(set);
    if let Some(i) = gs
        .iter()
        .position(|g| !(g.center.is_finite() && g.scale.min_element() > 0.0))
    {
        return Err(IoError::format(
            path,
            format!("splat {} gives a degenerate Gaussian", gs[i].splat),
        ));
    }
    let bytes = encode_3dgs(&gs);
    crate::atomic::write_atomic(path, |w| w.write_all(&bytes))?;
    Ok(gs.len())
}
