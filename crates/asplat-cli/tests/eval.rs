//! `asplat eval --quick` on small shared models: the report's files exist,
//! its numbers are what `asplat fit / render / compare` give by hand on the
//! same settings, and a rerun keeps finished models.
mod common;

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Output;

fn asplat(args: &[&str]) -> Output {
    let o = common::asplat(args);
    assert!(
        o.status.success(),
        "asplat {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn json(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

fn tmp(name: &str) -> PathBuf {
    common::tmp_in("eval-tests", name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn quick_report_agrees_with_the_commands_run_by_hand() {
    let (Some(angel), Some(bare)) = (
        asplat_core::testing::shared_file("angel.ifs"),
        asplat_core::testing::shared_file("armadillo_low.xyz"),
    ) else {
        return;
    };
    let out = tmp("report");
    asplat(&["eval", "--quick", s(&angel), s(&bare), "-o", s(&out)]);
    for f in [
        "README.md",
        "results.json",
        "models/angel.json",
        "models/armadillo_low.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let results: Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    let models = results["models"].as_array().unwrap();
    assert_eq!(models.len(), 2);
    // every plot and grid the report names is a PNG of pictures
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    let pngs: Vec<&str> = readme
        .lines()
        .filter_map(|l| l.strip_prefix("![").and_then(|r| r.split("](").nth(1)))
        .map(|r| r.trim_end_matches(')'))
        .collect();
    assert!(
        pngs.iter().filter(|p| p.starts_with("plots/")).count() >= 4,
        "{pngs:?}"
    );
    assert_eq!(
        pngs.iter().filter(|p| p.starts_with("grids/")).count(),
        6,
        "{pngs:?}"
    );
    for p in &pngs {
        let (w, h, rgb) = asplat_io::read_png(&out.join(p)).unwrap();
        assert!(w >= 400 && h >= 300, "{p}: {w}x{h}");
        assert!(
            rgb.iter().any(|&b| b < 128) && rgb.iter().any(|&b| b > 128),
            "{p} is blank"
        );
    }
    assert!(
        readme.contains("| angel | 9849 |"),
        "Table 2 row for the angel"
    );
    // the faceless scan is measured against a reference made of its own points
    assert_eq!(models[1]["faces"], 0);
    assert_eq!(models[1]["reference"], "surfels from the input points");
    // the quadric s = 1 row, redone by hand
    let row = models[0]["representations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["kind"] == "holefree" && r["degree"] == 2 && r["param"] == 1.0)
        .expect("quadric s = 1 in --quick")
        .clone();
    let splats = tmp("angel-q.ply");
    let fit = json(&asplat(&[
        "fit",
        s(&angel),
        "--degree",
        "2",
        "--quality",
        "1",
        "--json",
        "-o",
        s(&splats),
    ]));
    assert_eq!(fit["splats"], row["splats"]);
    assert_eq!(fit["rms_error_rel"], row["rms_error_rel"]);
    assert_eq!(fit["max_error_rel"], row["max_error_rel"]);
    assert_eq!(fit["uncovered_points"], row["uncovered_points"]);
    assert_eq!(
        std::fs::metadata(&splats).unwrap().len(),
        row["file_bytes"].as_u64().unwrap()
    );
    let (a, r) = (tmp("angel-q.png"), tmp("angel-ref.png"));
    let view = [
        "--width",
        "512",
        "--height",
        "512",
        "--azimuth",
        "0",
        "--elevation",
        "15",
    ];
    let mut args = vec!["render", s(&splats), "-o", s(&a), "--frame-from", s(&angel)];
    args.extend(view);
    asplat(&args);
    let mut args = vec!["render", s(&angel), "--reference", "-o", s(&r)];
    args.extend(view);
    asplat(&args);
    let c = json(&asplat(&["compare", s(&r), s(&a), "--json"]));
    let want = row["psnr_views"][0].as_f64().unwrap();
    let got = c["psnr"].as_f64().unwrap();
    assert!(
        (got - want).abs() < 1e-6,
        "PSNR by hand {got}, in the report {want}"
    );
    // a rerun keeps both models
    let before = std::fs::metadata(out.join("models/angel.json"))
        .unwrap()
        .modified()
        .unwrap();
    let o = asplat(&["eval", "--quick", s(&angel), s(&bare), "-o", s(&out)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("results kept").count(), 2, "{err}");
    let after = std::fs::metadata(out.join("models/angel.json"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(before, after);
}
