//! `fit --bytes B` and `fit --error E` end to end: the file fits its budget, the error its tolerance.
mod common;

use common::{asplat, fails_cleanly, json_of, s};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    common::tmp_in("budget-tests", name)
}

/// `fit --bytes B`: the written file fits in B and uses most of it, for
/// the compact file and the splat file alike; quartics unless told; a
/// budget below one splat is refused with nothing written.
#[test]
fn fit_to_a_byte_budget() {
    for (name, budget, degree) in [
        ("blob.asz", 20_000u64, None),
        ("blob.ply", 60_000, Some("2")),
    ] {
        let out = tmp(&format!("budget-{name}"));
        let mut args = vec!["fit", "synth:blob:8000", "-o", s(&out), "--bytes"];
        let b = budget.to_string();
        args.push(&b);
        args.extend(["--json", "--no-error"]);
        if let Some(d) = degree {
            args.extend(["--degree", d]);
        }
        let v = json_of(&asplat(&args));
        let bytes = std::fs::metadata(&out).unwrap().len();
        assert!(bytes <= budget, "{name}: {bytes} bytes over {budget}");
        assert!(
            bytes as f64 >= 0.9 * budget as f64,
            "{name}: only {bytes} of {budget}"
        );
        assert_eq!(
            v["degree"].as_u64(),
            Some(degree.map_or(4, |d| d.parse().unwrap()))
        );
        assert!(v["quality"].as_f64().unwrap() > 0.0);
    }
    let out = tmp("budget-tiny.asz");
    fails_cleanly(
        &["fit", "synth:blob:2000", "-o", s(&out), "--bytes", "100"],
        &out,
        &["--bytes 100", "per splat"],
    );
}

/// `fit --bytes B` on simulated scans, whose discs at the rims of what the
/// sensors saw get clip lines: the file, clip records included, fits in B
/// and still uses most of it (the fit counts each line's record).
#[test]
fn a_byte_budget_holds_the_clip_records() {
    for name in ["scans.ply", "scans.asz"] {
        let out = tmp(&format!("budget-{name}"));
        let budget = 30_000u64;
        let b = budget.to_string();
        let v = json_of(&asplat(&[
            "fit",
            "synth:scan-sphere:20000",
            "-o",
            s(&out),
            "--bytes",
            &b,
            "--json",
            "--no-error",
        ]));
        assert!(v["clipped_splats"].as_u64().unwrap() > 0, "{name}: {v}");
        let bytes = std::fs::metadata(&out).unwrap().len();
        assert!(bytes <= budget, "{name}: {bytes} bytes over {budget}");
        assert!(
            bytes as f64 >= 0.9 * budget as f64,
            "{name}: only {bytes} of {budget}"
        );
    }
}

/// `asplat fit INPUT --bytes BUDGET --json [--degree D] EXTRA…` into the
/// temporary file `NAME-D.EXT` (`any` for D without `--degree`): its JSON
/// and the file's bytes, once these are checked to fit.
fn fit_within(
    input: &Path,
    name: &str,
    ext: &str,
    budget: u64,
    degree: Option<&str>,
    extra: &[&str],
) -> (Value, u64) {
    let out = tmp(&format!("{name}-{}.{ext}", degree.unwrap_or("any")));
    let b = budget.to_string();
    let mut args = vec!["fit", s(input), "-o", s(&out), "--bytes", &b, "--json"];
    if let Some(d) = degree {
        args.extend(["--degree", d]);
    }
    args.extend_from_slice(extra);
    let v = json_of(&asplat(&args));
    let bytes = std::fs::metadata(&out).unwrap().len();
    assert!(bytes <= budget, "{name}: {bytes} bytes over {budget}");
    (v, bytes)
}

/// `fit --bytes B` below every hole-free set of the asked degree: unless
/// `--degree` is given, a lower degree's hole-free set fits the budget
/// before LOP is taken, and on a mesh the fit without its faces'
/// centroids after those (dragon_res3 at a quarter of its default file:
/// with the centroids every degree's count stays over the budget at every
/// s; the cubic without them fits).
#[test]
fn a_byte_budget_lowers_the_degree_before_lop() {
    let Some(dragon) = asplat_core::testing::shared_file("dragon_res3.ply") else {
        return;
    };
    let budget = 41_357u64;
    let fit = |degree| {
        fit_within(
            &dragon,
            "budget-dragon",
            "asz",
            budget,
            degree,
            &["--no-error"],
        )
        .0
    };
    let quartic = fit(Some("4"));
    let any = fit(None);
    assert_eq!(any["selection"], "hole-free", "{any}");
    if quartic["selection"] == "lop" {
        // LOP with the centroids where no try fits, and the same sampling
        assert_eq!(quartic["face_centroids"], true, "{quartic}");
        let lowered = any["degree"].as_u64().unwrap() < 4;
        assert!(lowered || any["face_centroids"] == false, "{any}");
    } else {
        assert_eq!(any["degree"].as_u64(), Some(4));
    }
}

/// `fit --bytes B` below every quadric's hole-free set: LOP places the
/// count as quadrics unless `--degree` is given (the bunny at 30,000 bytes
/// of splat file: more splats in the budget than the quartics', fewer
/// points left uncovered), and the file uses most of the budget.
#[test]
fn a_byte_budget_below_every_hole_free_set_ends_in_lop_quadrics() {
    let Some(bunny) = asplat_core::testing::shared_file("bunny.ply") else {
        return;
    };
    let budget = 30_000u64;
    let fit = |degree| {
        let (v, bytes) = fit_within(&bunny, "budget-bunny", "ply", budget, degree, &[]);
        assert!(
            bytes as f64 >= 0.9 * budget as f64,
            "only {bytes} of {budget}"
        );
        v
    };
    let quartic = fit(Some("4"));
    assert_eq!(quartic["selection"], "lop", "{quartic}");
    assert_eq!(quartic["degree"].as_u64(), Some(4), "{quartic}");
    let any = fit(None);
    assert_eq!(any["selection"], "lop", "{any}");
    assert_eq!(any["degree"].as_u64(), Some(2), "{any}");
    let n = |v: &serde_json::Value, k: &str| v[k].as_u64().unwrap();
    assert!(n(&any, "splats") > n(&quartic, "splats"), "{any}");
    assert!(
        n(&any, "uncovered_points") < n(&quartic, "uncovered_points"),
        "{any}\n{quartic}"
    );
}

/// `fit --error E`: the JSON names the selection and its tolerance, the
/// data side stays under E (the input points to their patches), every
/// point is covered, and a tenfold looser E gives fewer splats; `--bytes
/// --search error` meets its budget; a tolerance that is not positive is
/// refused with nothing written.
#[test]
fn fit_to_an_error_tolerance() {
    let mut counts = Vec::new();
    for e in ["0.0005", "0.005"] {
        let out = tmp(&format!("error-{e}.asz"));
        let v = json_of(&asplat(&[
            "fit",
            "synth:blob:8000",
            "-o",
            s(&out),
            "--error",
            e,
            "--json",
        ]));
        assert_eq!(v["selection"], "error-bound");
        let tol: f64 = e.parse().unwrap();
        assert_eq!(v["error_tolerance"].as_f64(), Some(tol));
        assert_eq!(v["uncovered_points"].as_u64(), Some(0));
        let max = v["max_error_rel"].as_f64().unwrap();
        assert!(max <= tol, "E = {e}: a point {max} from its patch");
        assert!(v["redundant_splats"].as_u64().is_some());
        let over = v["over_tolerance_splats"].as_u64().unwrap();
        assert!(over < v["splats"].as_u64().unwrap());
        counts.push(v["splats"].as_u64().unwrap());
    }
    assert!(
        counts[1] < counts[0],
        "splats at E = 0.0005, 0.005: {counts:?}"
    );
    // a byte budget met by searching E
    let out = tmp("error-budget.asz");
    let v = json_of(&asplat(&[
        "fit",
        "synth:blob:8000",
        "-o",
        s(&out),
        "--bytes",
        "20000",
        "--search",
        "error",
        "--json",
        "--no-error",
    ]));
    let bytes = std::fs::metadata(&out).unwrap().len();
    assert!(bytes <= 20_000, "{bytes} bytes over 20000");
    assert_eq!(v["selection"], "error-bound");
    assert!(v["error_tolerance"].as_f64().unwrap() > 0.0);
    let out = tmp("error-zero.asz");
    fails_cleanly(
        &["fit", "synth:blob:2000", "-o", s(&out), "--error", "0"],
        &out,
        &["--error"],
    );
}

/// `--bytes --search error` below what any tolerance reaches (the angel's
/// thin folds keep its discs small, and the ladder's top bounds them; in
/// layout 2, whose records are of one size: layout 3 holds more splats in
/// these bytes) falls back to the quality factor's search: a
/// hole-free set within the budget, every point covered, its s in
/// `quality`.
#[test]
fn an_error_budget_no_tolerance_meets_falls_back_to_the_quality_search() {
    let Some(angel) = asplat_core::testing::shared_file("angel.ifs") else {
        return;
    };
    let out = tmp("angel-error-budget.asz");
    let fit = |search: &str| {
        json_of(&asplat(&[
            "fit",
            s(&angel),
            "-o",
            s(&out),
            "--bytes",
            "18828",
            "--layout",
            "2",
            "--search",
            search,
            "--json",
        ]))
    };
    let v = fit("error");
    assert!(std::fs::metadata(&out).unwrap().len() <= 18_828);
    assert_eq!(v["selection"], "hole-free");
    assert!(v["quality"].as_f64().unwrap() > 0.0);
    assert!(v["error_tolerance"].is_null());
    assert_eq!(v["uncovered_points"].as_u64(), Some(0));
    // the fallback is the quality search itself (its support floor too):
    // the same s and the same splats as `--search quality`
    let q = fit("quality");
    assert_eq!(v["quality"], q["quality"]);
    assert_eq!(v["splats"], q["splats"]);
}
