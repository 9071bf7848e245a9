//! The baseline a user ships: the input mesh decimated (meshoptimizer) and
//! coded by Google's Draco (`draco_encoder` from Debian's `draco`, its
//! default 11-bit positions, normals left out as the peers' script does),
//! the most triangles whose `.drc` fits the bytes, decoded by
//! `draco_decoder` and drawn as the decimated mesh is. Absent where Draco
//! is not installed.
use super::baseline::{compact, decimate_to_triangles, Decimated};
use anyhow::{bail, Context, Result};
use asplat_core::PointCloud;
use std::io::Write;
use std::path::Path;
use std::process::Command;

/// Whether `draco_encoder` and `draco_decoder` run.
pub fn available() -> bool {
    ["draco_encoder", "draco_decoder"].iter().all(|t| {
        Command::new(t)
            .arg("-h")
            .output()
            .is_ok_and(|o| !o.stdout.is_empty() || !o.stderr.is_empty())
    })
}

/// A binary PLY of `d` (f32 positions, int32 faces: what Draco reads).
fn write_ply(path: &Path, d: &Decimated) -> Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    write!(
        f,
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\n\
         property float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        d.positions.len(),
        d.faces.len()
    )?;
    for p in &d.positions {
        for x in p.to_array() {
            f.write_all(&x.to_le_bytes())?;
        }
    }
    for t in &d.faces {
        f.write_all(&[3])?;
        for i in t {
            f.write_all(&(*i as i32).to_le_bytes())?;
        }
    }
    f.flush()?;
    Ok(())
}

/// A fresh folder for one call's files: the process id and a counter, so
/// that calls on other threads never share one.
fn scratch_dir() -> Result<std::path::PathBuf> {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("asplat-draco-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    Ok(dir)
}

fn run(cmd: &mut Command) -> Result<()> {
    let o = cmd.output().with_context(|| format!("{cmd:?}"))?;
    if !o.status.success() {
        bail!("{cmd:?}: {}", String::from_utf8_lossy(&o.stderr).trim());
    }
    Ok(())
}

/// The `.drc` bytes of `mesh` decimated to `target` triangles, the file
/// left at `drc`.
fn encode(mesh: &PointCloud, target: usize, dir: &Path, drc: &Path) -> Result<u64> {
    let ply = dir.join("d.ply");
    write_ply(&ply, &decimate_to_triangles(mesh, target))?;
    run(Command::new("draco_encoder")
        .arg("-i")
        .arg(&ply)
        .arg("-o")
        .arg(drc)
        .args(["--skip", "NORMAL"]))?;
    Ok(std::fs::metadata(drc)?.len())
}

/// Bytes of Draco's coding of `cloud`'s points (positions at its default
/// 11 bits, and colours where the cloud has them): the compressed points
/// a user would ship instead of a scan's surface.
pub fn draco_points_bytes(cloud: &PointCloud) -> Result<u64> {
    let dir = scratch_dir()?;
    let (ply, drc) = (dir.join("p.ply"), dir.join("p.drc"));
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&ply)?);
        let rgb = cloud.colors.as_ref();
        write!(
            f,
            "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\n\
             property float z\n{}end_header\n",
            cloud.len(),
            if rgb.is_some() {
                "property uchar red\nproperty uchar green\nproperty uchar blue\n"
            } else {
                ""
            }
        )?;
        for (i, p) in cloud.positions.iter().enumerate() {
            for x in p.to_array() {
                f.write_all(&x.to_le_bytes())?;
            }
            if let Some(c) = rgb {
                f.write_all(&c[i])?;
            }
        }
        f.flush()?;
    }
    run(Command::new("draco_encoder")
        .arg("-point_cloud")
        .arg("-i")
        .arg(&ply)
        .arg("-o")
        .arg(&drc))?;
    let bytes = std::fs::metadata(&drc)?.len();
    std::fs::remove_dir_all(&dir).ok();
    Ok(bytes)
}

/// `mesh` at most `budget` bytes as Draco codes it (bisection on the
/// triangle count), decoded; its `bytes` the `.drc` file's. None where no
/// decimation fits.
pub fn draco_at_bytes(mesh: &PointCloud, budget: u64) -> Result<Option<Decimated>> {
    let dir = scratch_dir()?;
    let (drc, best) = (dir.join("d.drc"), dir.join("best.drc"));
    let (mut lo, mut hi) = (8usize, mesh.faces.len());
    let mut fit: Option<u64> = None;
    if encode(mesh, hi, &dir, &drc)? <= budget {
        std::fs::rename(&drc, &best)?;
        fit = Some(std::fs::metadata(&best)?.len());
    } else {
        while hi - lo > (mesh.faces.len() / 2000).max(8) {
            let mid = (lo + hi) / 2;
            let b = encode(mesh, mid, &dir, &drc)?;
            if b <= budget {
                std::fs::rename(&drc, &best)?;
                fit = Some(b);
                lo = mid;
            } else {
                hi = mid;
            }
        }
    }
    let Some(bytes) = fit else {
        std::fs::remove_dir_all(&dir).ok();
        return Ok(None);
    };
    let back = dir.join("back.ply");
    run(Command::new("draco_decoder")
        .arg("-i")
        .arg(&best)
        .arg("-o")
        .arg(&back))?;
    let (cloud, _) = asplat_io::read_cloud(&back)?;
    std::fs::remove_dir_all(&dir).ok();
    let indices: Vec<u32> = cloud.faces.iter().flatten().copied().collect();
    Ok(Some(Decimated {
        bytes,
        ..compact(&cloud, &indices)
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Within the budget, using most of it (the bisection's last step is
    /// 1/2000 of the faces), and read back as a mesh; SKIPPED without
    /// Draco.
    #[test]
    fn draco_baseline_meets_the_budget() {
        if !available() {
            eprintln!("SKIPPED: draco_encoder / draco_decoder not installed");
            return;
        }
        let mesh = asplat_core::synth::Star::Blob.mesh(60);
        let whole = draco_at_bytes(&mesh, u64::MAX).unwrap().unwrap();
        // Draco drops the grid's degenerate triangles at the poles
        assert!(whole.faces.len() * 100 >= mesh.faces.len() * 98);
        for share in [0.5, 0.25] {
            let budget = (whole.bytes as f64 * share) as u64;
            let d = draco_at_bytes(&mesh, budget).unwrap().unwrap();
            assert!(d.bytes <= budget, "{} over {budget}", d.bytes);
            assert!(
                d.bytes as f64 > 0.8 * budget as f64,
                "{} of {budget}",
                d.bytes
            );
            assert_eq!(d.normals.len(), d.positions.len());
        }
        assert!(draco_at_bytes(&mesh, 10).unwrap().is_none());
        // the points alone: fewer bytes than their 12 B each
        let b = draco_points_bytes(&mesh).unwrap();
        assert!(b > 0 && b < 12 * mesh.len() as u64, "{b}");
    }
}
