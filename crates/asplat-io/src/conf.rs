//! Stanford scanalyze `.conf` files: a registered set of range scans, one
//! line per scan, `bmesh FILE tx ty tz qx qy qz qw` (FILE relative to the
//! `.conf`). A point p of a scan goes to R(q)ᵀ·p + t, R(q) the rotation of
//! the unit quaternion (x, y, z, w) as written (the rule that makes the
//! Stanford scans overlap: with R(q)·p + t they do not). Other lines
//! (`camera`, `mesh`) are skipped. Every listed scan is read and placed.
//! The scans carry no sensor position (scanalyze does not say where the
//! scanner stood in a scan's frame), so they are oriented by the spanning
//! tree.
use crate::error::{IoError, Result};
use asplat_core::PointCloud;
use glam::{DQuat, DVec3};
use std::path::Path;

/// One `bmesh` line: the scan file and its pose.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfScan {
    /// The scan's file, resolved against the `.conf`'s folder.
    pub file: std::path::PathBuf,
    /// Translation t.
    pub t: DVec3,
    /// Rotation q (x, y, z, w as written, normalised).
    pub q: DQuat,
}

/// Parses a `.conf` file's text.
pub fn parse_conf(text: &str, path: &Path) -> Result<Vec<ConfScan>> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut scans = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.first() != Some(&"bmesh") {
            continue;
        }
        let bad = || {
            IoError::format(
                path,
                format!("line {}: expected `bmesh FILE tx ty tz qx qy qz qw`", k + 1),
            )
        };
        if w.len() != 9 {
            return Err(bad());
        }
        let v: Vec<f64> = w[2..]
            .iter()
            .map(|s| s.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| bad())?;
        let q = DQuat::from_xyzw(v[3], v[4], v[5], v[6]);
        if !(q.length() > 0.5 && q.length() < 2.0 && v.iter().all(|x| x.is_finite())) {
            return Err(IoError::format(
                path,
                format!("line {}: the quaternion is not a rotation", k + 1),
            ));
        }
        scans.push(ConfScan {
            file: dir.join(w[1]),
            t: DVec3::new(v[0], v[1], v[2]),
            q: q.normalize(),
        });
    }
    if scans.is_empty() {
        return Err(IoError::format(
            path,
            "no `bmesh` line: not a scanalyze .conf",
        ));
    }
    Ok(scans)
}

/// Reads every scan a `.conf` lists, placed, as one cloud.
pub fn read_conf(path: &Path) -> Result<PointCloud> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::os(path, e))?;
    let mut all = PointCloud::default();
    for (k, s) in parse_conf(&text, path)?.into_iter().enumerate() {
        if !s.file.is_file() {
            return Err(IoError::format(
                path,
                format!(
                    "scan {} names {}, which does not exist",
                    k + 1,
                    s.file.display()
                ),
            ));
        }
        let (mut scan, _) = crate::read_cloud(&s.file)?;
        // Rᵀ p = q̄ p q (the conjugate rotation), then + t
        let inv = s.q.conjugate();
        for p in &mut scan.positions {
            *p = (inv * (p.as_dvec3() + scan.offset) + s.t).as_vec3();
        }
        if let Some(ns) = scan.normals.as_mut() {
            for n in ns {
                *n = (inv * n.as_dvec3()).as_vec3();
            }
        }
        scan.offset = DVec3::ZERO;
        scan.faces.clear();
        all.append(scan);
    }
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bmesh_lines_are_parsed_and_the_rest_skipped() {
        let text = "camera 0 0 0 0 0 0 1\nbmesh a.ply 0 0 0 0 0 0 1\nbmesh sub/b.ply 1 2 3 0 0.7071068 0 0.7071068\n";
        let s = parse_conf(text, Path::new("/data/x.conf")).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!(s[1].file, Path::new("/data/sub/b.ply"));
        assert_eq!(s[1].t, DVec3::new(1.0, 2.0, 3.0));
        // R(q) turns x to −z (90° about y); Rᵀ turns x to +z
        let p = s[1].q.conjugate() * DVec3::X;
        assert!((p - DVec3::Z).length() < 1e-6, "{p}");
        assert!(parse_conf("bmesh a.ply 1 2 3\n", Path::new("x.conf")).is_err());
        assert!(parse_conf("camera 0 0 0 0 0 0 1\n", Path::new("x.conf")).is_err());
    }
}
