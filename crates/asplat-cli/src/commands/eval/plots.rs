//! The report's charts (plotters, drawn into RGB buffers and written with
//! the project's PNG writer; text in egui's bundled Ubuntu font, so no
//! system fonts are needed).
use super::rows::{worst, Results};
use anyhow::{anyhow, Result};
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

const W: u32 = 820;
const H: u32 = 520;

fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // a bundled font cannot fail to parse; if it did, text is skipped
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("plot: {e:?}")
}

/// Draws captions (x, y, text) onto an RGB buffer of `size`.
pub fn caption(buf: &mut [u8], size: (u32, u32), labels: &[(usize, usize, String)]) -> Result<()> {
    fonts();
    let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    for (x, y, t) in labels {
        root.draw(&Text::new(
            t.clone(),
            (*x as i32 + 4, *y as i32 + 3),
            ("sans-serif", 15).into_font().color(&BLACK),
        ))
        .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

const DEGREE_COLORS: [RGBColor; 5] = [
    RGBColor(0, 0, 0),
    RGBColor(200, 60, 40),
    RGBColor(40, 110, 200),
    RGBColor(40, 160, 70),
    RGBColor(150, 70, 170),
];

/// One series: label, colour, points (x, y).
type Series = (String, RGBColor, Vec<(f64, f64)>);

fn chart(
    path: &Path,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    logx: bool,
    series: &[Series],
) -> Result<()> {
    fonts();
    let pts: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.2.iter().copied())
        .filter(|p| p.0.is_finite() && p.1.is_finite() && (!logx || p.0 > 0.0))
        .collect();
    if pts.is_empty() {
        return Ok(());
    }
    let (mut x0, mut x1, mut y0, mut y1) = pts.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), p| (a.min(p.0), b.max(p.0), c.min(p.1), d.max(p.1)),
    );
    if x1 <= x0 {
        x1 = x0 * 1.5 + 1.0;
    }
    if y1 <= y0 {
        y1 = y0 + 1.0;
    }
    let pad = 0.06 * (y1 - y0);
    y0 -= pad;
    y1 += pad;
    if logx {
        x0 /= 1.15;
        x1 *= 1.15;
    }
    let mut buf = vec![255u8; (3 * W * H) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (W, H)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut b = ChartBuilder::on(&root);
        b.caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60);
        let style = |c: &RGBColor| ShapeStyle::from(c).stroke_width(2);
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(xlabel)
                    .y_desc(ylabel)
                    .label_style(("sans-serif", 14))
                    .draw()
                    .map_err(err)?;
                for (label, color, p) in series {
                    let mut p = p.clone();
                    p.retain(|q| q.0.is_finite() && q.1.is_finite() && (!logx || q.0 > 0.0));
                    p.sort_by(|a, b| a.0.total_cmp(&b.0));
                    let c = *color;
                    chart
                        .draw_series(LineSeries::new(p.iter().copied(), style(&c)))
                        .map_err(err)?
                        .label(label.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], style(&c))
                        });
                    chart
                        .draw_series(p.iter().map(|&q| Circle::new(q, 3, c.filled())))
                        .map_err(err)?;
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 14))
                    .draw()
                    .map_err(err)?;
            }};
        }
        if logx {
            draw!(b
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(err)?);
        } else {
            draw!(b.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?);
        }
        root.present().map_err(err)?;
    }
    asplat_io::write_png(path, W, H, &buf)?;
    Ok(())
}

/// Writes every chart; returns their file names (in `dir`).
pub fn all(results: &Results, dir: &Path) -> Result<Vec<String>> {
    let mut files = Vec::new();
    for plot in [
        psnr_vs_splats,
        psnr_vs_bytes,
        ms_vs_splats,
        ms_vs_resolution,
        splats_vs_s,
    ] {
        files.extend(plot(results, dir)?);
    }
    Ok(files)
}

/// Quality against splat count, per degree, one plot per model.
fn psnr_vs_splats(results: &Results, dir: &Path) -> Result<Vec<String>> {
    let models = &results.models;
    let mut files = Vec::new();
    let names = ["", "linear", "quadric", "cubic", "quartic"];
    for m in models {
        let name = m.name.as_str();
        let series: Vec<Series> = (1..=4)
            .map(|d| {
                let p: Vec<(f64, f64)> = m
                    .representations
                    .iter()
                    .filter(|r| r.kind == "holefree" && r.degree == d)
                    .map(|r| (r.splats as f64, r.psnr))
                    .collect();
                (names[d].to_string(), DEGREE_COLORS[d], p)
            })
            .filter(|s| !s.2.is_empty())
            .collect();
        let file = format!("{name}_psnr_vs_splats.png");
        chart(
            &dir.join(&file),
            &format!("{name}: quality against splat count (hole-free, s = 0.25 … 2)"),
            "splats",
            "PSNR against the reference (dB)",
            true,
            &series,
        )?;
        files.push(file);
    }
    Ok(files)
}

/// Quality per byte against the mesh decimated to the same bytes, one plot per meshed model.
fn psnr_vs_bytes(results: &Results, dir: &Path) -> Result<Vec<String>> {
    let models = &results.models;
    let mut files = Vec::new();
    let names = ["", "linear", "quadric", "cubic", "quartic"];
    for m in models.iter().filter(|m| m.faces > 0) {
        let name = m.name.as_str();
        let hole_free = |d: usize| {
            m.representations
                .iter()
                .filter(move |r| r.kind == "holefree" && r.degree == d)
        };
        let mut series: Vec<Series> = Vec::new();
        for d in 1..=4 {
            let full: Vec<(f64, f64)> = hole_free(d)
                .map(|r| (r.file_bytes as f64, worst(&r.psnr_views)))
                .collect();
            if full.is_empty() {
                continue;
            }
            let compact: Vec<(f64, f64)> = hole_free(d)
                .filter(|r| r.compact_bytes > 0)
                .map(|r| (r.compact_bytes as f64, worst(&r.compact_psnr_views)))
                .collect();
            let c = DEGREE_COLORS[d];
            series.push((format!("{} (full file)", names[d]), c, full));
            if !compact.is_empty() {
                let light = RGBColor(c.0 / 2 + 120, c.1 / 2 + 120, c.2 / 2 + 120);
                series.push((format!("{} (compact .asz)", names[d]), light, compact));
            }
        }
        let mesh: Vec<(f64, f64)> = m
            .representations
            .iter()
            .flat_map(|r| [&r.mesh_at_file, &r.mesh_at_compact])
            .flatten()
            .map(|x| (x.bytes as f64, worst(&x.psnr_views)))
            .collect();
        if mesh.is_empty() {
            continue;
        }
        series.push((
            "mesh decimated (meshoptimizer)".into(),
            DEGREE_COLORS[0],
            mesh,
        ));
        let draco: Vec<(f64, f64)> = m
            .representations
            .iter()
            .filter_map(|r| r.draco_at_compact.as_ref())
            .map(|x| (x.bytes as f64, worst(&x.psnr_views)))
            .collect();
        if !draco.is_empty() {
            series.push(("mesh through Draco".into(), RGBColor(200, 0, 160), draco));
        }
        let file = format!("{name}_psnr_vs_bytes.png");
        chart(
            &dir.join(&file),
            &format!("{name}: quality per byte, worst of three views"),
            "bytes",
            "worst-view PSNR against the mesh (dB)",
            true,
            &series,
        )?;
        files.push(file);
    }
    Ok(files)
}

/// Frame time against splat count, every representation of every model.
fn ms_vs_splats(results: &Results, dir: &Path) -> Result<Vec<String>> {
    let models = &results.models;
    let mut files = Vec::new();
    let names = ["", "linear", "quadric", "cubic", "quartic"];
    let series: Vec<Series> = (1..=4)
        .map(|d| {
            let p: Vec<(f64, f64)> = models
                .iter()
                .flat_map(|m| m.representations.iter())
                .filter(|r| r.degree == d)
                .map(|r| (r.splats as f64, r.cpu_ms))
                .collect();
            (names[d].to_string(), DEGREE_COLORS[d], p)
        })
        .filter(|s| !s.2.is_empty())
        .collect();
    let file = "ms_vs_splats.png".to_string();
    chart(
        &dir.join(&file),
        "CPU frame time against splat count (512 x 512, all models)",
        "splats",
        "ms per frame",
        true,
        &series,
    )?;
    files.push(file);
    Ok(files)
}

/// Frame time against resolution.
fn ms_vs_resolution(results: &Results, dir: &Path) -> Result<Vec<String>> {
    let models = &results.models;
    let mut files = Vec::new();
    let palette = |i: usize| Palette99::pick(i).to_rgba();
    let mut series: Vec<Series> = Vec::new();
    for (i, m) in models.iter().enumerate() {
        let name = m.name.as_str();
        let mut by_label: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for r in &m.resolution {
            let l = r.label.clone();
            let p = ((r.size as f64).powi(2) / 1e6, r.ms);
            match by_label.iter_mut().find(|(k, _)| *k == l) {
                Some((_, v)) => v.push(p),
                None => by_label.push((l, vec![p])),
            }
        }
        for (j, (l, p)) in by_label.into_iter().enumerate() {
            let c = palette(2 * i + j);
            series.push((format!("{name} {l}"), RGBColor(c.0, c.1, c.2), p));
        }
    }
    let file = "ms_vs_resolution.png".to_string();
    chart(
        &dir.join(&file),
        "CPU frame time against resolution (first view)",
        "megapixels",
        "ms per frame",
        false,
        &series,
    )?;
    files.push(file);
    Ok(files)
}

/// Splats against the quality factor s.
fn splats_vs_s(results: &Results, dir: &Path) -> Result<Vec<String>> {
    let models = &results.models;
    let mut files = Vec::new();
    let palette = |i: usize| Palette99::pick(i).to_rgba();
    let series: Vec<Series> = models
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let p: Vec<(f64, f64)> = m
                .representations
                .iter()
                .filter(|r| r.kind == "holefree" && r.degree == 2)
                .map(|r| (r.param, r.percent))
                .collect();
            let c = palette(i);
            (m.name.clone(), RGBColor(c.0, c.1, c.2), p)
        })
        .collect();
    let file = "splats_vs_s.png".to_string();
    chart(
        &dir.join(&file),
        "Hole-free quadric splats against the quality factor s",
        "s",
        "splats (% of points)",
        true,
        &series,
    )?;
    files.push(file);
    Ok(files)
}
