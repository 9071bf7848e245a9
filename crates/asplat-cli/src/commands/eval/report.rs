//! The Markdown report of `asplat eval`.
use crate::experiment::paper_row;
use anyhow::Result;
use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;

/// The paper's row as (model, splats, %, quadric, cubic, linear fps).
fn paper(name: &str) -> Option<(&'static str, u32, f64, u32, u32, u32)> {
    paper_row(name).map(|p| (p.model, p.splats, p.percent, p.fps[0], p.fps[1], p.fps[2]))
}

fn reps(m: &Value) -> &[Value] {
    m["representations"]
        .as_array()
        .map_or(&[], |v| v.as_slice())
}

fn find<'a>(m: &'a Value, kind: &str, degree: usize, param: f64) -> Option<&'a Value> {
    reps(m).iter().find(|r| {
        r["kind"] == kind
            && r["degree"] == degree
            && (r["param"].as_f64().unwrap_or(f64::NAN) - param).abs() < 1e-9
    })
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn fps(r: Option<&Value>) -> String {
    r.map_or("–".into(), |r| format!("{:.0}", 1e3 / f(&r["cpu_ms"])))
}

/// Splats a degree's hole-free curve needs to reach `psnr` (log-linear
/// interpolation between its measured settings), or None when out of range.
fn splats_for(m: &Value, degree: usize, psnr: f64) -> Option<f64> {
    let mut p: Vec<(f64, f64)> = reps(m)
        .iter()
        .filter(|r| r["kind"] == "holefree" && r["degree"] == degree)
        .map(|r| (f(&r["splats"]), f(&r["psnr"])))
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in p.windows(2) {
        let ((n0, q0), (n1, q1)) = (w[0], w[1]);
        if (q0 - psnr) * (q1 - psnr) <= 0.0 && q0 != q1 {
            let t = (psnr - q0) / (q1 - q0);
            return Some((n0.ln() + t * (n1.ln() - n0.ln())).exp());
        }
    }
    None
}

/// Writes README.md.
pub fn write(results: &Value, plots: &[String], grids: &[String], path: &Path) -> Result<()> {
    let models = results["models"]
        .as_array()
        .map_or(&[][..], |v| v.as_slice());
    let plan = &results["plan"];
    let mut s = String::new();
    let _ = writeln!(s, "# asplat evaluation report\n");
    let _ = writeln!(
        s,
        "Made by `asplat eval`. Each model is fitted hole-free at s ∈ {} for degrees {} and by LOP at {} % for degrees {}; \
         each representation is rendered on the CPU ({} threads) at {}² from {} views and compared with a reference picture \
         (the mesh where the model has faces, else one flat splat per input point, k = 16, radius h). \
         Errors are relative to the bounding-box diagonal. GPU: {}.\n",
        plan["qualities"], plan["degrees"], plan["lop_shares"].as_array().map_or(String::new(), |v| v.iter().map(|x| format!("{:.0}", f(x) * 100.0)).collect::<Vec<_>>().join(", ")),
        plan["lop_degrees"], results["threads"], plan["size"], plan["views"].as_array().map_or(0, |v| v.len()),
        results["gpu_adapter"].as_str().unwrap_or("none used (no hardware adapter)"),
    );
    // Table 2
    let _ = writeln!(s, "## Table 2: hole-free splats at s = 1 and frame rates\n");
    let _ = writeln!(
        s,
        "Ours: CPU, 512², median over the views. Paper: GTX 280, 512².\n"
    );
    let _ = writeln!(s, "| model | points | quadric splats (%) | paper splats (%) | quadric fps | cubic fps | linear s=0.25 fps | paper fps quadric / cubic / linear |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for m in models {
        let name = m["name"].as_str().unwrap_or("");
        let q = find(m, "holefree", 2, 1.0);
        let p = paper(name);
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {} | {} | {} | {} |",
            m["points"],
            q.map_or("–".into(), |r| format!(
                "{} ({:.1})",
                r["splats"],
                f(&r["percent"])
            )),
            p.map_or("–".into(), |p| format!("{} ({:.1})", p.1, p.2)),
            fps(q),
            fps(find(m, "holefree", 3, 1.0)),
            fps(find(m, "holefree", 1, 0.25)),
            p.map_or("–".into(), |p| format!("{} / {} / {}", p.3, p.4, p.5)),
        );
    }
    // findings
    let _ = writeln!(s, "\n## Findings\n");
    for m in models {
        let name = m["name"].as_str().unwrap_or("");
        let mut lines = Vec::new();
        if let Some(q) = find(m, "holefree", 2, 1.0) {
            let target = f(&q["psnr"]);
            match splats_for(m, 1, target) {
                Some(n) => lines.push(format!(
                    "linear splats need about {:.0} splats to reach the quadrics' {:.1} dB at s = 1 ({} splats): {:.1}× as many",
                    n, target, q["splats"], n / f(&q["splats"])
                )),
                None => lines.push(format!(
                    "linear splats do not reach the quadrics' {target:.1} dB (s = 1, {} splats) at any measured s",
                    q["splats"]
                )),
            }
            if let Some(l) = find(m, "holefree", 1, 0.25) {
                let d = f(&l["psnr"]) - target;
                lines.push(format!(
                    "linear at s = 0.25 ({} splats) is {:.1} dB {} quadrics at s = 1 (the paper: about equal)",
                    l["splats"],
                    d.abs(),
                    if d >= 0.0 { "above" } else { "below" }
                ));
            }
        }
        if let (Some(c), Some(q4)) = (find(m, "holefree", 3, 1.0), find(m, "holefree", 4, 1.0)) {
            lines.push(format!(
                "quartics at s = 1 differ from cubics by {:+.2} dB and take {:.1}× their frame time (the paper: alike, slower)",
                f(&q4["psnr"]) - f(&c["psnr"]),
                f(&q4["cpu_ms"]) / f(&c["cpu_ms"])
            ));
        }
        if !lines.is_empty() {
            let _ = writeln!(s, "- **{name}**: {}.", lines.join("; "));
        }
    }
    // plots and grids
    let _ = writeln!(s, "\n## Plots\n");
    for p in plots {
        let _ = writeln!(s, "![{p}](plots/{p})\n");
    }
    let _ = writeln!(
        s,
        "## Picture grids\n\nFirst view of each model; top row the reference and the representations, bottom row the difference to the reference ×4. \
         `equal_count`: linear / quadric / cubic at the quadric s = 1 splat count, placed by LOP (figs. 5, 6); \
         `equal_quality`: per degree the hole-free setting closest to the quadric s = 1 PSNR (fig. 8); `lop`: LOP quadrics at 2, 5 and 10 % (fig. 9).\n"
    );
    for g in grids {
        let _ = writeln!(s, "![{g}](grids/{g})\n");
    }
    // every number
    let _ = writeln!(s, "## All representations\n");
    for m in models {
        let _ = writeln!(
            s,
            "### {} ({} points, {} faces, reference: {})\n",
            m["name"].as_str().unwrap_or(""),
            m["points"],
            m["faces"],
            m["reference"].as_str().unwrap_or("")
        );
        let _ = writeln!(s, "| representation | splats | % | fit s | file KiB | RMS | max | uncovered | Φ | CPU ms | GPU ms | PSNR | SSIM | holes % |");
        let _ = writeln!(
            s,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for r in reps(m) {
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {:.3} | {:.0} | {:.2e} | {:.2e} | {} | {:.3e} | {:.2} | {} | {:.2} | {:.4} | {:.3} |",
                r["label"].as_str().unwrap_or(""),
                r["splats"],
                f(&r["percent"]),
                f(&r["fit_seconds"]),
                f(&r["file_bytes"]) / 1024.0,
                f(&r["rms_error_rel"]),
                f(&r["max_error_rel"]),
                r["uncovered_points"],
                f(&r["phi"]),
                f(&r["cpu_ms"]),
                r["gpu_ms"].as_f64().map_or("–".into(), |g| format!("{g:.2}")),
                f(&r["psnr"]),
                f(&r["ssim"]),
                100.0 * f(&r["hole_fraction"]),
            );
        }
        let _ = writeln!(s);
    }
    asplat_io::atomic::write_atomic(path, |w| std::io::Write::write_all(w, s.as_bytes()))?;
    Ok(())
}
