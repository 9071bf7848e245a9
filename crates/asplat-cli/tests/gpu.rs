//! The GPU back end through the binary: `render --backend gpu` against the
//! CPU picture, and the viewer under Xvfb.
//!
//! They need an adapter (a GPU, or lavapipe: `source ../shared/ci/gpu-sw.sh`)
//! and, for the viewer, `xvfb-run`. Without them they say SKIPPED, unless
//! `ASPLAT_REQUIRE_GPU=1` (CI), which makes that a failure.
mod common;

use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

use common::asplat;

fn tmp(name: &str) -> PathBuf {
    common::tmp_in("gpu-tests", name)
}

fn required() -> bool {
    std::env::var("ASPLAT_REQUIRE_GPU").is_ok_and(|v| v == "1")
}

fn skip(why: &str) {
    assert!(!required(), "ASPLAT_REQUIRE_GPU=1 but {why}");
    eprintln!("SKIPPED: {why}");
}

fn s(p: &std::path::Path) -> &str {
    p.to_str().unwrap()
}

/// A fitted blob for the tests.
fn blob() -> PathBuf {
    let f = tmp("blob.ply");
    if !f.exists() {
        let o = asplat(&["fit", "synth:blob", "-o", s(&f)]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    f
}

#[test]
fn gpu_backend_draws_the_cpu_picture() {
    let f = blob();
    let (g, c) = (tmp("gpu.png"), tmp("cpu.png"));
    let (gd, gn) = (tmp("gpu-depth.png"), tmp("gpu-normals.png"));
    let o = asplat(&[
        "render",
        s(&f),
        "-o",
        s(&g),
        "--backend",
        "gpu",
        "--frames",
        "2",
        "--json",
        "--depth",
        s(&gd),
        "--normals",
        s(&gn),
        "--azimuth",
        "40",
    ]);
    if !o.status.success() {
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("no GPU adapter"), "{err}");
        return skip(&err);
    }
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["backend"], "gpu");
    assert!(v["adapter"].as_str().is_some_and(|a| !a.is_empty()));
    assert!(v["ms_median"].as_f64().unwrap() > 0.0);
    assert!(gd.exists() && gn.exists());
    let o = asplat(&["render", s(&f), "-o", s(&c), "--json", "--azimuth", "40"]);
    let w: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(w["backend"], "cpu");
    // the same δ and nearly the same covered pixels
    assert_eq!(v["delta"], w["delta"]);
    let (cg, cc) = (
        v["covered_pixels"].as_f64().unwrap(),
        w["covered_pixels"].as_f64().unwrap(),
    );
    assert!((cg - cc).abs() <= 0.001 * 512.0 * 512.0, "{cg} vs {cc}");
    let o = asplat(&["compare", s(&c), s(&g), "--json"]);
    let cmp: Value = serde_json::from_slice(&o.stdout).unwrap();
    let psnr = cmp["psnr"].as_f64().unwrap_or(f64::INFINITY);
    assert!(psnr >= 40.0, "PSNR {psnr}");
}

#[test]
fn auto_backend_falls_back_to_the_cpu_without_a_hardware_gpu() {
    let f = blob();
    let out = tmp("auto.png");
    let o = asplat(&[
        "render",
        s(&f),
        "-o",
        s(&out),
        "--backend",
        "auto",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    match v["backend"].as_str().unwrap() {
        // a hardware adapter, never a software one
        "gpu" => assert!(!v["adapter"].as_str().unwrap().contains("(Cpu,")),
        b => assert_eq!(b, "cpu"),
    }
}

#[test]
fn viewer_shows_the_model_under_xvfb_and_quits_cleanly() {
    if Command::new("xvfb-run").arg("--help").output().is_err() {
        return skip("xvfb-run not found (apt-get install xvfb xauth)");
    }
    let f = blob();
    let shot = tmp("shot.png");
    let o = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1024x768x24"])
        .arg(env!("CARGO_BIN_EXE_asplat"))
        .args(["view", s(&f), "--width", "480", "--height", "360"])
        .args(["--screenshot", s(&shot), "--quit-after-screenshot"])
        .output()
        .expect("run xvfb-run");
    let err = String::from_utf8_lossy(&o.stderr);
    if !o.status.success() && err.contains("no GPU adapter") {
        return skip(&err);
    }
    assert!(o.status.success(), "viewer failed: {err}");
    assert!(!err.contains("panicked"), "{err}");
    let img = image_rgb(&shot);
    let (w, h) = (480usize, 360usize);
    assert_eq!(img.len(), 3 * w * h);
    // the corners show the window background, the centre the model
    let px = |x: usize, y: usize| &img[3 * (y * w + x)..3 * (y * w + x) + 3];
    let bg = px(0, 0).to_vec();
    for (x, y) in [(w - 1, 0), (0, h - 1), (w - 1, h - 1)] {
        assert_eq!(px(x, y), bg.as_slice());
    }
    assert_ne!(
        px(w / 2, h / 2),
        bg.as_slice(),
        "the centre shows the model"
    );
    let model = (0..w * h)
        .filter(|&i| img[3 * i..3 * i + 3] != bg[..])
        .count();
    assert!(
        model as f64 > 0.1 * (w * h) as f64,
        "only {model} pixels show the model"
    );
}

fn image_rgb(p: &std::path::Path) -> Vec<u8> {
    asplat_io::read_png(p).unwrap().2
}
