//! The `asplat` binary end to end: its JSON interface and its errors.
mod common;

use serde_json::Value;
use std::path::{Path, PathBuf};

use common::{asplat, fails_cleanly, json_of, s};

fn tmp(name: &str) -> PathBuf {
    common::tmp_in("cli-tests", name)
}

#[test]
fn fit_json_has_the_documented_keys_and_a_consistent_file() {
    let out = tmp("sphere.ply");
    let v = json_of(&asplat(&[
        "fit",
        "synth:sphere:3200",
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]));
    for k in [
        "input_points",
        "splats",
        "percent",
        "degree",
        "k",
        "quality",
        "count",
        "seconds",
        "rms_error_rel",
        "max_error_rel",
        "uncovered_points",
        "phi",
        "peak_rss_bytes",
    ] {
        assert!(v.get(k).is_some(), "missing key {k}");
    }
    for k in ["read", "neighbors", "fit", "select", "write", "total"] {
        assert!(v["seconds"][k].as_f64().unwrap() >= 0.0, "seconds.{k}");
    }
    let n = v["input_points"].as_u64().unwrap();
    let m = v["splats"].as_u64().unwrap();
    assert_eq!(n, 3200);
    assert!((v["percent"].as_f64().unwrap() - 100.0 * m as f64 / n as f64).abs() < 1e-9);
    assert_eq!(v["uncovered_points"], 0);
    assert_eq!(v["quality"], 1.0);
    assert!(v["count"].is_null());
    assert!(
        v["rms_error_rel"].as_f64().unwrap() < 1e-4,
        "quadrics on a sphere: {}",
        v["rms_error_rel"]
    );

    let info = json_of(&asplat(&["info", out.to_str().unwrap(), "--json"]));
    assert_eq!(info["kind"], "splats");
    assert_eq!(info["count"].as_u64().unwrap(), m);
    assert_eq!(info["degree"], 4);
    let lo = info["bbox_min"].as_array().unwrap();
    assert!(lo.iter().all(|x| x.as_f64().unwrap() > -1.01));
}

/// `fit -o x.asz` writes layout 3 (entropy coded), `--layout 2` the fixed
/// records; `info` says which, and both hold the same splats.
#[test]
fn compact_outputs_say_their_layout() {
    let (l3, l2) = (tmp("layout3.asz"), tmp("layout2.asz"));
    let v = json_of(&asplat(&[
        "fit",
        "synth:sphere:3000",
        "-o",
        s(&l3),
        "--json",
    ]));
    asplat(&[
        "export",
        s(&l3),
        "--format",
        "compact",
        "--layout",
        "2",
        "-o",
        s(&l2),
    ]);
    let i3 = json_of(&asplat(&["info", s(&l3), "--json"]));
    let i2 = json_of(&asplat(&["info", s(&l2), "--json"]));
    assert_eq!(i3["layout"], 3);
    assert_eq!(i2["layout"], 2);
    assert_eq!(i3["count"], v["splats"]);
    assert_eq!(i2["count"], v["splats"]);
    assert!(i3["bytes"].as_u64() < i2["bytes"].as_u64(), "{i3} {i2}");
}

#[test]
fn count_and_percent_give_exactly_m() {
    let out = tmp("lop.ply");
    let v = json_of(&asplat(&[
        "fit",
        "synth:sphere:4000",
        "-o",
        out.to_str().unwrap(),
        "--count",
        "150",
        "--degree",
        "3",
        "--json",
    ]));
    assert_eq!(v["splats"], 150);
    assert_eq!(v["count"], 150);
    assert!(v["quality"].is_null());
    let v = json_of(&asplat(&[
        "fit",
        "synth:sphere:4000",
        "-o",
        out.to_str().unwrap(),
        "--percent",
        "5",
        "--json",
    ]));
    assert_eq!(v["splats"], 200);
    let v = json_of(&asplat(&[
        "fit",
        "synth:sphere:4000",
        "-o",
        out.to_str().unwrap(),
        "--all",
        "--k",
        "16",
        "--json",
    ]));
    assert_eq!(v["splats"], 4000);
}

#[test]
fn info_on_points() {
    let p = tmp("pts.xyz");
    std::fs::write(&p, "0 0 0\n1 0 0\n0 2 0\n0 0 3\n").unwrap();
    let v = json_of(&asplat(&["info", p.to_str().unwrap(), "--json"]));
    assert_eq!(v["kind"], "points");
    assert_eq!(v["count"], 4);
    assert_eq!(v["bbox_max"], serde_json::json!([1.0, 2.0, 3.0]));
}

#[test]
fn bad_inputs_fail_with_one_line_and_no_output() {
    let out = tmp("never.ply");
    let o = out.to_str().unwrap();
    let missing = tmp("missing.ply");
    fails_cleanly(
        &["fit", missing.to_str().unwrap(), "-o", o],
        &out,
        &["missing.ply"],
    );

    let empty = tmp("empty.ply");
    std::fs::write(&empty, b"").unwrap();
    fails_cleanly(
        &["fit", empty.to_str().unwrap(), "-o", o],
        &out,
        &["empty.ply", "empty"],
    );

    let trunc = tmp("trunc.ply");
    write_truncated_ply(&trunc);
    fails_cleanly(
        &["fit", trunc.to_str().unwrap(), "-o", o],
        &out,
        &["trunc.ply", "truncated"],
    );

    let count = tmp("count.ply");
    std::fs::write(&count, "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n").unwrap();
    fails_cleanly(
        &["fit", count.to_str().unwrap(), "-o", o],
        &out,
        &["count.ply"],
    );

    let unknown = tmp("cloud.weird");
    std::fs::write(&unknown, "hello").unwrap();
    fails_cleanly(
        &["fit", unknown.to_str().unwrap(), "-o", o],
        &out,
        &["cloud.weird", "unknown format"],
    );

    let few = tmp("few.xyz");
    std::fs::write(&few, "0 0 0\n1 0 0\n0 1 0\n1 1 0.1\n").unwrap();
    fails_cleanly(
        &["fit", few.to_str().unwrap(), "-o", o],
        &out,
        &["few.xyz", "points"],
    );

    let line = tmp("line.xyz");
    let text: String = (0..300)
        .map(|i| format!("{} {} {}\n", i, 2 * i, 3 * i))
        .collect();
    std::fs::write(&line, text).unwrap();
    fails_cleanly(
        &["fit", line.to_str().unwrap(), "-o", o],
        &out,
        &["line.xyz", "line"],
    );

    let spot = tmp("spot.xyz");
    std::fs::write(&spot, "1 1 1\n".repeat(300)).unwrap();
    fails_cleanly(
        &["fit", spot.to_str().unwrap(), "-o", o],
        &out,
        &["spot.xyz", "one spot"],
    );

    // an output folder that does not exist
    let nowhere = tmp("no-such-folder").join("out.ply");
    fails_cleanly(
        &["fit", "synth:sphere:2000", "-o", nowhere.to_str().unwrap()],
        &nowhere,
        &["out.ply"],
    );
}

#[test]
fn nan_points_are_dropped_with_a_warning() {
    let p = tmp("nan.xyz");
    let mut text: String = asplat_core::synth::sphere(2000, 1.0, 3)
        .positions
        .iter()
        .map(|q| format!("{} {} {}\n", q.x, q.y, q.z))
        .collect();
    text.push_str("nan nan nan\ninf 0 0\n");
    std::fs::write(&p, text).unwrap();
    let out = tmp("nan.ply");
    let o = asplat(&[
        "fit",
        p.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]);
    let v = json_of(&o);
    assert_eq!(v["input_points"], 2000);
    assert_eq!(v["dropped_points"], 2);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("dropped 2 points"), "{err}");
}

#[test]
fn demo_runs_without_input_and_writes_pictures() {
    let dir = tmp("demo");
    let o = asplat(&["demo", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("synth:sphere") && s.contains("synth:blob"));
    assert!(s.contains("0 uncovered points"));
    for f in ["sphere_d2.ply", "blob_d3.ply", "blob_d2.png"] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    // the picture shows the model: a good share of surface pixels
    let (w, h, px) = asplat_io::read_png(&dir.join("blob_d2.png")).unwrap();
    let surface = px.chunks_exact(3).filter(|p| *p != [0, 0, 0]).count();
    assert!(surface > (w * h) as usize / 10, "{surface} surface pixels");
}

#[test]
fn shared_models_hole_free_at_s1() {
    let Some(dir) = asplat_core::testing::shared_data() else {
        return;
    };
    for f in ["bunny.ply", "horse.zip", "dragon_res3.ply", "angel.ifs"] {
        let out = tmp(&format!("{f}.splats.ply"));
        let v = json_of(&asplat(&[
            "fit",
            Path::new(&dir).join(f).to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--json",
        ]));
        assert_eq!(
            v["uncovered_points"], 0,
            "{f}: hole-free must cover every point"
        );
        let pct = v["percent"].as_f64().unwrap();
        // a few percent of the samples fitted, as in the paper: a mesh's
        // vertices and its faces' centroids, about 3 a vertex, so up to
        // three times that share of the vertices; more on the coarse
        // dragon, whose detail is finer than the default neighbourhood
        // (adaptive support)
        assert!((2.0..20.0).contains(&pct), "{f}: {pct} % kept");
        assert!(
            v["max_error_rel"].as_f64().unwrap() < 0.03,
            "{f}: {}",
            v["max_error_rel"]
        );
    }
}

/// A binary PLY whose header promises 100 vertices and whose body holds 60.
fn write_truncated_ply(path: &Path) {
    let mut bytes = b"ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\nproperty float z\nend_header\n".to_vec();
    bytes.extend(vec![0u8; 12 * 60]);
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn view_and_eval_fail_cleanly_on_bad_input() {
    let shot = tmp("view-never.png");
    let missing = tmp("view-missing.ply");
    fails_cleanly(
        &[
            "view",
            missing.to_str().unwrap(),
            "--screenshot",
            shot.to_str().unwrap(),
        ],
        &shot,
        &["view-missing.ply", "no such file"],
    );
    let report = tmp("eval-never");
    let readme = report.join("README.md");
    fails_cleanly(
        &[
            "eval",
            missing.to_str().unwrap(),
            "-o",
            report.to_str().unwrap(),
        ],
        &readme,
        &["view-missing.ply"],
    );
    // a model that fails to read stops the run before any report is written
    let trunc = tmp("eval-trunc.ply");
    write_truncated_ply(&trunc);
    fails_cleanly(
        &[
            "eval",
            "--quick",
            trunc.to_str().unwrap(),
            "-o",
            report.to_str().unwrap(),
        ],
        &readme,
        &["eval-trunc.ply", "truncated"],
    );
    assert!(!report.join("results.json").exists());
}

#[test]
fn fit_refuses_to_replace_an_input_unless_forced() {
    let scan = tmp("own-scan.xyz");
    let pts: String = (0..400)
        .map(|i| {
            let (x, y) = ((i % 20) as f32 * 0.05, (i / 20) as f32 * 0.05);
            format!("{x} {y} {}\n", 0.1 * (3.0 * x).sin())
        })
        .collect();
    std::fs::write(&scan, &pts).unwrap();
    let link = tmp("own-scan-link.xyz");
    let _ = std::fs::remove_file(&link);
    std::fs::hard_link(&scan, &link).unwrap();
    for out in [&scan, &link] {
        let o = asplat(&["fit", s(&scan), "-o", s(out), "--k", "16"]);
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            e.contains("is also an input") && e.contains("--force"),
            "{e}"
        );
        assert_eq!(
            std::fs::read_to_string(&scan).unwrap(),
            pts,
            "the scan is untouched"
        );
    }
    let o = asplat(&["fit", s(&scan), "-o", s(&scan), "--k", "16", "--force"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn huge_coordinates_are_refused_before_any_file_is_written() {
    let f = tmp("huge.xyz");
    let pts: String = (0..200)
        .map(|i| {
            format!(
                "{:e} {:e} {}\n",
                (i % 15) as f64 * 7e28,
                (i / 15) as f64 * 7e28,
                i % 3
            )
        })
        .collect();
    std::fs::write(&f, pts).unwrap();
    let out = tmp("huge.splats.ply");
    fails_cleanly(
        &["fit", s(&f), "-o", s(&out), "--k", "16"],
        &out,
        &["huge.xyz", "f32"],
    );
}

#[test]
fn inputs_merge_and_the_outlier_filter_reports_its_strays() {
    let out = tmp("merged.ply");
    let v = json_of(&asplat(&[
        "fit",
        "synth:scan-sphere:20000",
        "synth:sphere:3000",
        "-o",
        s(&out),
        "--json",
    ]));
    let inputs = v["inputs"].as_array().unwrap();
    assert_eq!(inputs.len(), 2);
    let n: u64 = inputs.iter().map(|i| i["points"].as_u64().unwrap()).sum();
    assert_eq!(v["input_points"].as_u64(), Some(n));
    // the simulated scans hold 1 % strays: the filter finds most of them
    assert!(v["outlier_points"].as_u64().unwrap() > 50, "{v}");
    assert_eq!(v["uncovered_points"], 0);
    let kept = json_of(&asplat(&[
        "fit",
        "synth:scan-sphere:20000",
        "-o",
        s(&out),
        "--json",
        "--keep-outliers",
    ]));
    assert_eq!(kept["outlier_points"], 0);
}

/// Issue 10's "say clearly when coordinates are outside what f32 splat
/// files can hold": an aerial scan and a desk-top capture merged lie
/// hundreds of kilometres apart in the scan's frame, where f32 cannot hold
/// the capture's millimetre spacing; refused up front, naming the file.
#[test]
fn inputs_too_far_apart_for_f32_are_refused() {
    let (Some(las), Some(pcd)) = (
        asplat_core::testing::shared_file("autzen_trim.las"),
        asplat_core::testing::shared_file("table_scene_mug_stereo_textured.pcd"),
    ) else {
        return;
    };
    let out = tmp("far-apart.splat");
    fails_cleanly(
        &["fit", s(&las), s(&pcd), "-o", s(&out)],
        &out,
        &[
            "table_scene_mug_stereo_textured.pcd",
            "f32",
            "fit the files separately",
        ],
    );
}

/// Issue 11's two-sided targets on the bunny's default fit: no patch
/// sample and no input point farther than 0.5 % of the diagonal from the
/// other side, 99 % of the patches' area within 0.05 %, and every point
/// covered. The maximum sat on a repair disc over the base's holes (0.83 %)
/// until the repair's discs were trimmed too (`Fit::trim_repair`).
#[test]
fn the_bunny_default_fit_meets_the_two_sided_targets() {
    let Some(bunny) = asplat_core::testing::shared_file("bunny.ply") else {
        return;
    };
    let out = tmp("bunny-two-sided.asz");
    let v = json_of(&asplat(&["fit", s(&bunny), "-o", s(&out), "--json"]));
    assert_eq!(v["uncovered_points"], 0, "{v}");
    let f = |k: &str| v[k].as_f64().unwrap();
    assert!(f("surface_max_error_rel") <= 0.005, "{v}");
    assert!(f("max_error_rel") <= 0.005, "{v}");
    assert!(f("surface_p99_area_rel") <= 0.0005, "{v}");
    assert!(f("surface_p99_area_rel") <= f("surface_max_error_rel"));
}

#[test]
fn aerial_lidar_is_read_directly_and_seen_from_above() {
    let Some(las) = asplat_core::testing::shared_file("autzen_trim.las") else {
        return;
    };
    let out = tmp("autzen.splats.ply");
    let v = json_of(&asplat(&["fit", s(&las), "-o", s(&out), "--json"]));
    assert_eq!(v["has_colors"], true);
    assert_eq!(v["uncovered_points"], 0, "{v}");
    // issue 10's target: at most 8 % of the points as splats (7.94 %; the
    // trees' scatter is discarded without its normals)
    assert!(v["percent"].as_f64().unwrap() <= 8.0, "{v}");
    // from above (elevation 90 around the z axis) with back faces culled the
    // ground is there: normals point up
    let (a, b) = (tmp("autzen-cull.png"), tmp("autzen-nocull.png"));
    let cull = json_of(&asplat(&[
        "render",
        s(&out),
        "-o",
        s(&a),
        "--up",
        "z",
        "--elevation",
        "89",
        "--json",
    ]));
    let all = json_of(&asplat(&[
        "render",
        s(&out),
        "-o",
        s(&b),
        "--up",
        "z",
        "--elevation",
        "89",
        "--no-cull",
        "--json",
    ]));
    let (c, n) = (
        cull["covered_pixels"].as_f64().unwrap(),
        all["covered_pixels"].as_f64().unwrap(),
    );
    assert!(c >= 0.99 * n, "culled {c} of {n} pixels");
}

/// `render --from-sensor`: the camera stands where the scan's sensor stood
/// (kept in the splat file by `fit`). Sensor 0 of `synth:scan-sphere` is 3
/// units from the centre of the unit sphere, so the sphere's silhouette is
/// a disc of half-angle asin(1/3): with a 60° field of view it covers
/// π·(tan 19.47° / tan 30°)² / 4 = 29.5 % of a square picture; the
/// splats add a rim (noise, and discs at the limb reaching past it: about
/// 11 % more), and a camera 0.2 units nearer or farther would change the
/// share by ±15 %.
#[test]
fn render_from_sensor_puts_the_camera_at_the_sensor() {
    let splats = tmp("sensor-sphere.ply");
    let o = asplat(&[
        "fit",
        "synth:scan-sphere:20000",
        "-o",
        splats.to_str().unwrap(),
        "--no-error",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = tmp("sensor-sphere.png");
    let v = json_of(&asplat(&[
        "render",
        splats.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--from-sensor",
        "--fov",
        "60",
        "--no-cull",
        "--json",
    ]));
    let covered = v["covered_pixels"].as_f64().unwrap() / (512.0 * 512.0);
    let t = (1.0f64 / 3.0).asin().tan() / 30f64.to_radians().tan();
    let want = std::f64::consts::PI * t * t / 4.0;
    assert!(
        covered > 0.97 * want && covered < 1.2 * want,
        "covered {covered:.4} of the picture, the sphere seen from its sensor covers {want:.4}"
    );
    // a sensor that is not there is a clean error
    let bad = tmp("sensor-none.png");
    fails_cleanly(
        &[
            "render",
            splats.to_str().unwrap(),
            "-o",
            bad.to_str().unwrap(),
            "--from-sensor",
            "7",
        ],
        &bad,
        &["--from-sensor 7", "3 sensors"],
    );
}

/// The 3DGS export read by a real client, PlayCanvas's `splat-transform`
/// (`$ASPLAT_SPLAT_TRANSFORM`, which `.ci/run` installs): the count, the
/// bounding box and the colours it reports are what was written, and it
/// converts the file to `.spz`.
#[test]
fn splat_transform_reads_the_3dgs_export() {
    let Some(st) = std::env::var_os("ASPLAT_SPLAT_TRANSFORM") else {
        eprintln!("SKIPPED: ASPLAT_SPLAT_TRANSFORM is not set (.ci/run installs splat-transform)");
        return;
    };
    let out = tmp("blob-3dgs.ply");
    let v = json_of(&asplat(&[
        "export",
        "synth:blob:6000",
        "-o",
        s(&out),
        "--format",
        "3dgs",
        "--json",
    ]));
    let written = v["written"].as_u64().unwrap();
    let o = std::process::Command::new(&st)
        .args([s(&out), "--stats", "json", "null"])
        .output()
        .expect("splat-transform runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let stats: Value = serde_json::from_str(&text[text.find('{').unwrap()..]).unwrap();
    assert_eq!(stats["numGaussians"].as_u64(), Some(written));
    let st0 = &stats["stats"][0];
    let cols: Vec<&str> = st0["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    let col = |name: &str, what: &str| {
        let i = cols.iter().position(|c| *c == name).unwrap();
        st0["data"][what][i].as_f64().unwrap()
    };
    // our own reading of the same file: the box of the centres, the colours
    let Ok(asplat_io::Loaded::Points(c)) = asplat_io::read_any(&out) else {
        panic!("the export reads back as points");
    };
    let (lo, hi) = c.bbox();
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        assert!((col(axis, "min") - lo[k] as f64).abs() < 1e-5, "{axis} min");
        assert!((col(axis, "max") - hi[k] as f64).abs() < 1e-5, "{axis} max");
    }
    // the colours as written: f_dc · C0 + 0.5 of each record's fields 6–8
    let bytes = std::fs::read(&out).unwrap();
    let body = &bytes[bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11..];
    let c0 = asplat_io::gaussians::SH_C0 as f64;
    for (k, ch) in ["f_dc_0", "f_dc_1", "f_dc_2"].iter().enumerate() {
        let vals: Vec<f64> = body
            .chunks_exact(68)
            .map(|r| {
                let at = 4 * (6 + k);
                f32::from_le_bytes(r[at..at + 4].try_into().unwrap()) as f64 * c0 + 0.5
            })
            .collect();
        let (mn, mx) = vals
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        assert!(
            (col(ch, "min") - mn).abs() < 1e-4,
            "{ch} min {} vs {mn}",
            col(ch, "min")
        );
        assert!(
            (col(ch, "max") - mx).abs() < 1e-4,
            "{ch} max {} vs {mx}",
            col(ch, "max")
        );
    }
    let spz = tmp("blob.spz");
    let o = std::process::Command::new(&st)
        .args([s(&out), s(&spz)])
        .output()
        .expect("splat-transform runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::metadata(&spz).unwrap().len() > 0);
}

/// The mesh export of the bunny's quadrics, drawn by asplat's own mesh
/// renderer, matches the splats' own rendering against the bunny's mesh:
/// every view within 1 dB of the splats' PSNR or better. Its OBJ and glTF
/// forms hold the same triangles.
#[test]
fn the_mesh_export_draws_as_the_splats_do() {
    let Some(bunny) = asplat_core::testing::shared_file("bunny.ply") else {
        return;
    };
    let bunny = s(&bunny);
    let splats = tmp("bunny-mesh-src.ply");
    json_of(&asplat(&[
        "fit",
        bunny,
        "-o",
        s(&splats),
        "--json",
        "--no-error",
    ]));
    let mut triangles = None;
    for ext in ["ply", "obj", "glb"] {
        let mesh = tmp(&format!("bunny-mesh.{ext}"));
        let v = json_of(&asplat(&[
            "export",
            s(&splats),
            "-o",
            s(&mesh),
            "--format",
            "mesh",
            "--json",
        ]));
        assert_eq!(v["records"], "triangles");
        let t = v["written"].as_u64().unwrap();
        assert_eq!(
            *triangles.get_or_insert(t),
            t,
            "{ext} holds other triangles"
        );
        if ext != "glb" {
            let Ok(asplat_io::Loaded::Points(m)) = asplat_io::read_any(&mesh) else {
                panic!("{ext} reads back as a mesh");
            };
            assert_eq!(m.faces.len() as u64, t);
            assert_eq!(Some(m.len() as u64), v["vertices"].as_u64());
        }
    }
    let mesh = tmp("bunny-mesh.ply");
    for (az, el) in [("0", "15"), ("120", "15"), ("240", "30")] {
        let view = |input: &Path, reference: bool, name: &str| {
            let out = tmp(&format!("bunny-mesh-{name}-{az}.png"));
            let mut args = vec!["render", s(input), "-o", s(&out)];
            args.extend(["--azimuth", az, "--elevation", el, "--frame-from", bunny]);
            if reference {
                args.push("--reference");
            }
            assert!(asplat(&args).status.success(), "render {name}");
            out
        };
        let truth = view(Path::new(bunny), true, "truth");
        let psnr = |img: &Path| {
            json_of(&asplat(&["compare", s(&truth), s(img), "--json"]))["psnr"]
                .as_f64()
                .unwrap()
        };
        let (p_splats, p_mesh) = (
            psnr(&view(&splats, false, "splats")),
            psnr(&view(&mesh, true, "mesh")),
        );
        eprintln!("view {az}: splats {p_splats:.2} dB, mesh export {p_mesh:.2} dB");
        assert!(
            p_mesh >= p_splats - 1.0,
            "view {az}: the mesh export {p_mesh:.2} dB against the splats' {p_splats:.2} dB"
        );
    }
    fails_cleanly(
        &[
            "export",
            s(&splats),
            "-o",
            s(&tmp("m.stl")),
            "--format",
            "mesh",
        ],
        &tmp("m.stl"),
        &["m.stl", ".glb"],
    );
}

/// Without `-o`, `fit` writes the compact file named after the first
/// input into the current folder: the same splats as `-o NAME.asz`.
#[test]
fn fit_without_an_output_writes_the_inputs_compact_file_here() {
    let dir = tmp("default-out.asz").with_file_name("default-out");
    std::fs::create_dir_all(&dir).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_asplat"))
        .args(["fit", "synth:blob:3000", "--json"])
        .current_dir(&dir)
        .output()
        .expect("run asplat");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let written = dir.join("blob.asz");
    let Ok(asplat_io::Loaded::Splats(set)) = asplat_io::read_any(&written) else {
        panic!("{} is not a splat file asplat reads", written.display());
    };
    assert_eq!(set.len() as u64, v["splats"].as_u64().unwrap());
    let named = tmp("named.asz");
    assert!(asplat(&["fit", "synth:blob:3000", "-o", s(&named)])
        .status
        .success());
    assert_eq!(
        std::fs::read(&written).unwrap(),
        std::fs::read(&named).unwrap()
    );
}

/// Output into a pipe whose reader has gone (`asplat info FILE | head -1`)
/// ends the process quietly: no panic, no backtrace on stderr.
#[test]
fn a_closed_output_pipe_ends_the_process_without_a_panic() {
    let set = tmp("pipe.splat");
    assert!(asplat(&["fit", "synth:sphere:2000", "-o", s(&set)])
        .status
        .success());
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_asplat"))
        .args(["info", s(&set)])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run asplat");
    // the reader leaves before the first line is written
    drop(child.stdout.take());
    let o = child.wait_with_output().expect("asplat ends");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.is_empty(), "{err}");
}

/// A synthetic model's count that is not a whole number from 1 up is
/// refused, naming the input (it was silently taken for the default).
#[test]
fn a_synthetic_models_bad_count_is_refused() {
    for spec in [
        "synth:blob:abc",
        "synth:blob:0",
        "synth:sphere:-5",
        "synth:thin:1e3",
    ] {
        let o = asplat(&["info", spec]);
        assert!(!o.status.success(), "{spec} accepted");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(spec) && err.contains("whole number"), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

/// `render` writes PNG only: an output, depth or normal picture named
/// otherwise is refused before the work, and nothing is written.
#[test]
fn render_refuses_a_picture_name_that_is_not_png() {
    for (flag, name) in [
        ("-o", "out.jpg"),
        ("--depth", "depth.txt"),
        ("--normals", "n.bmp"),
    ] {
        let bad = tmp(name);
        let good = tmp(&format!("ok-{name}.png"));
        let mut args = vec!["render", "synth:sphere:2000", "-o", s(&good)];
        if flag == "-o" {
            args[3] = s(&bad);
        } else {
            args.extend([flag, s(&bad)]);
        }
        let o = asplat(&args);
        assert!(!o.status.success(), "{name} accepted");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(name) && err.contains("PNG"), "{err}");
        assert!(!bad.exists() && !good.exists());
    }
}

/// `--orient toward:X,Y,Z` turns every normal to face the point (the
/// sphere's centre: all inward), and the two-word form is refused before
/// the inputs are read (its point was taken for an input file).
#[test]
fn orient_toward_a_point_faces_every_normal_to_it() {
    let out = tmp("toward.splat");
    let o = asplat(&[
        "fit",
        "synth:sphere:3000",
        "-o",
        s(&out),
        "--orient",
        "toward:0,0,0",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let set = asplat_io::read_splats(&out).unwrap();
    assert!(set.splats.iter().all(|s| s.normal.dot(s.origin) < 0.0));
    let o = asplat(&[
        "fit",
        "synth:sphere:3000",
        "-o",
        s(&out),
        "--orient",
        "toward",
        "1,2,3",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("toward:X,Y,Z"), "{err}");
}
