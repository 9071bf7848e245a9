//! Small helpers for reports: peak memory, output-path checks.
use anyhow::{bail, Result};
use std::path::Path;

/// Median of some timings (NaN when there are none).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// Peak resident set size of this process (VmHWM), if the OS tells.
pub fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Fails early, before any work, if `path` cannot be written: its folder
/// must exist and take a new file, and `path` must not be a folder.
pub fn check_writable(path: &Path) -> Result<()> {
    if path.is_dir() {
        bail!("{}: is a directory", path.display());
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    if !dir.is_dir() {
        bail!(
            "{}: cannot write: folder {} does not exist",
            path.display(),
            dir.display()
        );
    }
    let probe = dir.join(format!(".asplat-probe-{}", std::process::id()));
    match std::fs::File::create(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => bail!("{}: cannot write: {e}", path.display()),
    }
}

/// Refuses an output that is one of the inputs (the same file, also
/// through links or another spelling of its path): fitting a scan onto
/// itself would replace the user's data with splats.
pub fn refuse_overwriting_inputs(output: &Path, inputs: &[String]) -> Result<()> {
    let Ok(out) = std::fs::metadata(output) else {
        return Ok(()); // the output does not exist yet
    };
    let same = |p: &str| -> bool {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            std::fs::metadata(p).is_ok_and(|m| m.dev() == out.dev() && m.ino() == out.ino())
        }
        #[cfg(not(unix))]
        {
            std::fs::canonicalize(p).ok() == std::fs::canonicalize(output).ok()
        }
    };
    for i in inputs {
        if same(i) {
            bail!(
                "{}: is also an input; refusing to replace it with splats (pass --force to allow)",
                output.display()
            );
        }
    }
    Ok(())
}
