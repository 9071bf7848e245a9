//! Helpers every end-to-end test file shares.
#![allow(dead_code)]
use std::path::PathBuf;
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
