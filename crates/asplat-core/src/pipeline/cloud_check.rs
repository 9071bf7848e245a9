//! Whether a cloud can carry a surface at all, in coordinates the splat files hold.
use crate::error::CoreError;
use crate::linalg::sym3_eigen;
use glam::{DVec3, Vec3};

/// Largest coordinate (after re-centring) a splat file holds safely: the
/// renderers square lengths in f32, which overflows past about 1e19.
pub const MAX_COORD: f32 = 1e15;

/// Checks that the cloud can carry a surface at all, in coordinates the
/// splat files hold.
pub fn validate_cloud(positions: &[Vec3], k: usize) -> Result<(), CoreError> {
    let n = positions.len();
    if n < k + 1 || n < 3 {
        return Err(CoreError::TooFewPoints {
            have: n,
            need: (k + 1).max(3),
            k,
        });
    }
    let (lo, hi) = crate::cloud::bbox(positions);
    let m = lo.abs().max(hi.abs()).max_element();
    if !(m <= MAX_COORD) {
        return Err(CoreError::OutOfRange(m));
    }
    if (hi - lo).length() == 0.0 {
        return Err(CoreError::SinglePoint(n));
    }
    let c = positions.iter().fold(DVec3::ZERO, |a, p| a + p.as_dvec3()) / n as f64;
    let mut cov = [[0.0; 3]; 3];
    for p in positions {
        let d = (p.as_dvec3() - c).to_array();
        for r in 0..3 {
            for s in 0..3 {
                cov[r][s] += d[r] * d[s];
            }
        }
    }
    let (vals, _) = sym3_eigen(cov);
    if vals[1] <= 1e-12 * vals[2] {
        return Err(CoreError::Collinear(n));
    }
    Ok(())
}
