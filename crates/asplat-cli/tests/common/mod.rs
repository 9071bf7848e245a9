//! Helpers every end-to-end test file shares.
#![allow(dead_code)]
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `asplat` binary.
pub fn asplat(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_asplat"))
        .args(args)
        .output()
        .expect("run asplat")
}

/// A path in this test process's own temporary folder `asplat-TAG-PID`.
pub fn tmp_in(tag: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("asplat-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// The JSON object a successful run printed on stdout.
pub fn json_of(o: &Output) -> Value {
    assert!(
        o.status.success(),
        "asplat failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("one JSON object on stdout")
}

/// A temporary path as the command line takes it.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("temporary paths are UTF-8")
}

/// Runs `args`, which must fail with one error line mentioning every
/// string of `must_mention`, no panic, and no output file `out` nor its
/// temporary file left behind.
pub fn fails_cleanly(args: &[&str], out: &Path, must_mention: &[&str]) {
    let o = asplat(args);
    assert!(!o.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one error line, got: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for m in must_mention {
        assert!(err.contains(m), "error should mention '{m}': {err}");
    }
    assert!(
        !out.exists(),
        "no output file may be left: {}",
        out.display()
    );
    // the failed command's own temporary file (`.NAME.tmp-PID`; other tests
    // write theirs into the same folder at the same time)
    let dir = out.parent().unwrap();
    let prefix = format!(".{}.tmp-", out.file_name().unwrap().to_string_lossy());
    let stray: Vec<_> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .collect();
    assert!(stray.is_empty(), "temporary files left: {stray:?}");
}
