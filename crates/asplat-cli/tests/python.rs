//! The Python package's pytest suite (crates/asplat-py/tests), run against
//! this build's `asplat` binary. `$ASPLAT_PYTHON` names an interpreter with
//! the package, pytest, pillow and trimesh installed (`.ci/run` makes one);
//! without it the suite is skipped, saying so.
use std::path::Path;
use std::process::Command;

#[test]
fn pytest_suite_of_the_python_package() {
    let Some(python) = std::env::var_os("ASPLAT_PYTHON") else {
        eprintln!("SKIPPED: ASPLAT_PYTHON is not set (.ci/run installs the Python package)");
        return;
    };
    let tests = Path::new(env!("CARGO_MANIFEST_DIR")).join("../asplat-py/tests");
    let out = Command::new(python)
        .args(["-m", "pytest", "-q", "-rs"])
        .arg(&tests)
        .env("ASPLAT_BIN", env!("CARGO_BIN_EXE_asplat"))
        .output()
        .expect("run pytest");
    let text = String::from_utf8_lossy(&out.stdout);
    eprintln!("{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "pytest failed");
    assert!(!text.contains("skipped"), "pytest skipped tests");
}
