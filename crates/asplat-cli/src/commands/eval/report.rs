//! The Markdown report of `asplat eval`.
use super::rows::{worst, ModelResult, RepRow, Results};
use crate::experiment::paper_row;
use anyhow::Result;
use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;

/// The paper's row as (model, splats, %, quadric, cubic, linear fps).
fn paper(name: &str) -> Option<(&'static str, u32, f64, u32, u32, u32)> {
    paper_row(name).map(|p| (p.model, p.splats, p.percent, p.fps[0], p.fps[1], p.fps[2]))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn fps(r: Option<&RepRow>) -> String {
    r.map_or("–".into(), |r| format!("{:.0}", 1e3 / r.cpu_ms))
}

/// Splats a degree's hole-free curve needs to reach `psnr` (log-linear
/// interpolation between its measured settings), or None when out of range.
fn splats_for(m: &ModelResult, degree: usize, psnr: f64) -> Option<f64> {
    let mut p: Vec<(f64, f64)> = m
        .representations
        .iter()
        .filter(|r| r.kind == "holefree" && r.degree == degree)
        .map(|r| (r.splats as f64, r.psnr))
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
pub fn write(results: &Results, plots: &[String], grids: &[String], path: &Path) -> Result<()> {
    let mut s = String::new();
    intro(&mut s, results);
    table2(&mut s, &results.models);
    findings(&mut s, &results.models);
    per_byte(&mut s, &results.models);
    against_points(&mut s, &results.models);
    media(&mut s, plots, grids);
    every_number(&mut s, &results.models);
    asplat_io::atomic::write_atomic(path, |w| std::io::Write::write_all(w, s.as_bytes()))?;
    Ok(())
}

/// The title and what was done.
fn intro(s: &mut String, results: &Results) {
    let plan = &results.plan;
    let _ = writeln!(s, "# asplat evaluation report\n");
    let _ = writeln!(
        s,
        "Made by `asplat eval`. Each model is fitted hole-free at s ∈ {} for degrees {}, by LOP at {} % for degrees {} and as quartics by the error-bound selection at E ∈ {{{}}} %; \
         each representation is rendered on the CPU ({} threads) at {}² from {} views and compared with a reference picture \
         (the mesh where the model has faces, else one flat splat per input point, k = 16, radius h). \
         Errors are relative to the bounding-box diagonal. GPU: {}.\n",
        plan["qualities"], plan["degrees"], plan["lop_shares"].as_array().map_or(String::new(), |v| v.iter().map(|x| format!("{:.0}", f(x) * 100.0)).collect::<Vec<_>>().join(", ")),
        plan["lop_degrees"],
        plan["error_tolerances"].as_array().map_or(String::new(), |v| v.iter().map(|x| format!("{}", f(x) * 100.0)).collect::<Vec<_>>().join(", ")),
        results.threads, plan["size"], plan["views"].as_array().map_or(0, |v| v.len()),
        results.gpu_adapter.as_deref().unwrap_or("none used (no hardware adapter)"),
    );
}

/// Table 2 beside the paper's.
fn table2(s: &mut String, models: &[ModelResult]) {
    let _ = writeln!(s, "## Table 2: hole-free splats at s = 1 and frame rates\n");
    let _ = writeln!(
        s,
        "Ours: CPU, 512², median over the views. Paper: GTX 280, 512².\n"
    );
    let _ = writeln!(s, "| model | points | quadric splats (%) | paper splats (%) | quadric fps | cubic fps | linear s=0.25 fps | paper fps quadric / cubic / linear |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for m in models {
        let q = m.find("holefree", 2, 1.0);
        let p = paper(&m.name);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            m.name,
            m.points,
            q.map_or("–".into(), |r| format!("{} ({:.1})", r.splats, r.percent)),
            p.map_or("–".into(), |p| format!("{} ({:.1})", p.1, p.2)),
            fps(q),
            fps(m.find("holefree", 3, 1.0)),
            fps(m.find("holefree", 1, 0.25)),
            p.map_or("–".into(), |p| format!("{} / {} / {}", p.3, p.4, p.5)),
        );
    }
}

/// The paper's claims checked in words.
fn findings(s: &mut String, models: &[ModelResult]) {
    let _ = writeln!(s, "\n## Findings\n");
    for m in models {
        let mut lines = Vec::new();
        if let Some(q) = m.find("holefree", 2, 1.0) {
            let target = q.psnr;
            match splats_for(m, 1, target) {
                Some(n) => lines.push(format!(
                    "linear splats need about {:.0} splats to reach the quadrics' {:.1} dB at s = 1 ({} splats): {:.1}× as many",
                    n, target, q.splats, n / q.splats as f64
                )),
                None => lines.push(format!(
                    "linear splats do not reach the quadrics' {target:.1} dB (s = 1, {} splats) at any measured s",
                    q.splats
                )),
            }
            if let Some(l) = m.find("holefree", 1, 0.25) {
                let d = l.psnr - target;
                lines.push(format!(
                    "linear at s = 0.25 ({} splats) is {:.1} dB {} quadrics at s = 1 (the paper: about equal)",
                    l.splats,
                    d.abs(),
                    if d >= 0.0 { "above" } else { "below" }
                ));
            }
        }
        if let (Some(c), Some(q4)) = (m.find("holefree", 3, 1.0), m.find("holefree", 4, 1.0)) {
            lines.push(format!(
                "quartics at s = 1 differ from cubics by {:+.2} dB and take {:.1}× their frame time (the paper: alike, slower)",
                q4.psnr - c.psnr,
                q4.cpu_ms / c.cpu_ms
            ));
        }
        if !lines.is_empty() {
            let _ = writeln!(s, "- **{}**: {}.", m.name, lines.join("; "));
        }
    }
}

/// The scans' compact files against Draco's coding of their points.
fn against_points(s: &mut String, models: &[ModelResult]) {
    let scans: Vec<&ModelResult> = models
        .iter()
        .filter(|m| m.draco_points_bytes.is_some())
        .collect();
    if scans.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "\n## Scans: the compact file against the compressed points\n\n\
         Draco's coding of the input points (11-bit positions, colours where the scan has them), against each \
         representation's compact file (layout 3); ratio = points over compact.\n"
    );
    let _ = writeln!(
        s,
        "| model | Draco points B | representation | compact B | ratio | compact PSNR |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for m in scans {
        let d = m.draco_points_bytes.unwrap_or(0);
        for r in m.representations.iter().filter(|r| r.compact_bytes > 0) {
            let _ = writeln!(
                s,
                "| {} | {d} | {} | {} | {:.2}× | {:.2} |",
                m.name,
                r.label,
                r.compact_bytes,
                d as f64 / r.compact_bytes as f64,
                worst(&r.compact_psnr_views)
            );
        }
    }
}

/// Quality per byte: each representation, full and compact, beside the
/// input mesh decimated to the same bytes (meshed models only).
fn per_byte(s: &mut String, models: &[ModelResult]) {
    let meshed: Vec<&ModelResult> = models
        .iter()
        .filter(|m| m.representations.iter().any(|r| r.mesh_at_file.is_some()))
        .collect();
    if meshed.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "\n## Quality per byte: splats against the mesh at equal bytes\n\n\
         Worst of the three views' PSNR (dB). \"mesh\": the input mesh decimated with meshoptimizer to the same bytes \
         (12 B a vertex + 13 B a triangle), drawn by the reference renderer; \"Draco\": decimated and coded by Google's \
         Draco (11-bit positions) within the compact file's bytes, \"–\" where Draco is not installed. **Bold**: the \
         splats win; the last column names the winner at the compact file's bytes.\n"
    );
    for m in meshed {
        let _ = writeln!(s, "### {}\n", m.name);
        let _ = writeln!(s, "| representation | file KiB | PSNR | mesh PSNR | compact KiB | compact PSNR | mesh PSNR | Draco PSNR (triangles) | best at compact bytes |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
        let cell = |ours: f64, mesh: Option<f64>| match mesh {
            Some(x) if ours > x => format!("**{ours:.2}** | {x:.2}"),
            Some(x) => format!("{ours:.2} | {x:.2}"),
            None => format!("{ours:.2} | –"),
        };
        for r in &m.representations {
            let mesh =
                |row: &Option<super::rows::MeshRow>| row.as_ref().map(|x| worst(&x.psnr_views));
            let ours = worst(&r.compact_psnr_views);
            let draco = r.draco_at_compact.as_ref();
            let dcell = match draco {
                Some(d) => format!("{:.2} ({})", worst(&d.psnr_views), d.triangles),
                None => "–".into(),
            };
            let best = [
                ("splats", Some(ours)),
                ("mesh", mesh(&r.mesh_at_compact)),
                ("Draco", draco.map(|d| worst(&d.psnr_views))),
            ]
            .into_iter()
            .filter_map(|(n, x)| x.map(|x| (n, x)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map_or("–", |b| b.0);
            let _ = writeln!(
                s,
                "| {} | {:.0} | {} | {:.0} | {} | {} | {} |",
                r.label,
                r.file_bytes as f64 / 1024.0,
                cell(worst(&r.psnr_views), mesh(&r.mesh_at_file)),
                r.compact_bytes as f64 / 1024.0,
                cell(ours, mesh(&r.mesh_at_compact)),
                dcell,
                best,
            );
        }
        let _ = writeln!(s);
    }
}

/// The plots and picture grids.
fn media(s: &mut String, plots: &[String], grids: &[String]) {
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
}

/// Every representation's figures.
fn every_number(s: &mut String, models: &[ModelResult]) {
    let _ = writeln!(s, "## All representations\n");
    for m in models {
        let _ = writeln!(
            s,
            "### {} ({} points, {} faces, reference: {})\n",
            m.name, m.points, m.faces, m.reference
        );
        let _ = writeln!(s, "| representation | splats | % | fit s | file KiB | RMS | max | patches 99 % | per area | patches max | uncovered | Φ | CPU ms | GPU ms | PSNR | SSIM | holes % |");
        let _ = writeln!(
            s,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for r in &m.representations {
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {:.3} | {:.0} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {} | {:.3e} | {:.2} | {} | {:.2} | {:.4} | {:.3} |",
                r.label,
                r.splats,
                r.percent,
                r.fit_seconds,
                r.file_bytes as f64 / 1024.0,
                r.rms_error_rel,
                r.max_error_rel,
                r.surface_p99_error_rel,
                r.surface_p99_area_rel,
                r.surface_max_error_rel,
                r.uncovered_points,
                r.phi,
                r.cpu_ms,
                r.gpu_ms.map_or("–".into(), |g| format!("{g:.2}")),
                r.psnr,
                r.ssim,
                100.0 * r.hole_fraction,
            );
        }
        let _ = writeln!(s);
    }
}
