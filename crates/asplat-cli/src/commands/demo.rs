//! `asplat demo`: the main job on built-in models, no input file needed.
use crate::experiment::fitting::{fit_and_measure, print_text, summary_json};
use crate::input;
use crate::progress::Bars;
use anyhow::{Context, Result};
use asplat_core::{FitConfig, Selection};
use asplat_render::{Camera, Image, RenderConfig, SplatRenderer, View};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `asplat demo`.
#[derive(clap::Args, Debug)]
pub struct DemoArgs {
    /// Folder for the splat files and pictures (created if missing).
    #[arg(short, long, default_value = "asplat-demo")]
    pub out: PathBuf,
}

/// Runs the demo: a sphere like the paper's (3,200 points) and a blob with
/// detail at three scales, each fitted hole-free at s = 1 with degrees 1–3;
/// every representation is written as a splat file and rendered to a PNG
/// (512², CPU ray tracer) in the output folder.
pub fn run(a: DemoArgs) -> Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create the folder", a.out.display()))?;
    for spec in ["synth:sphere:3200", "synth:blob:60000"] {
        let t = Instant::now();
        let (cloud, _, _) = input::load_cloud(spec)?;
        let read = t.elapsed().as_secs_f64();
        let name = spec
            .trim_start_matches("synth:")
            .split(':')
            .next()
            .unwrap_or("model");
        for degree in 1..=3 {
            let cfg = FitConfig {
                degree,
                selection: Selection::HoleFree { quality: 1.0 },
                ..FitConfig::default()
            };
            let t0 = Instant::now();
            let s = fit_and_measure(&cloud, &cfg, &Bars::new(cloud.len(), false), true)?;
            let ply = a.out.join(format!("{name}_d{degree}.ply"));
            let t = Instant::now();
            asplat_io::write_splats(&ply, &s.out.splats)?;
            let write = t.elapsed().as_secs_f64();
            let total = t0.elapsed().as_secs_f64() + read;
            print_text(&summary_json(spec, &cloud, &cfg, &s, read, write, total, 0));
            // and its picture
            let (lo, hi) = cloud.bbox();
            let cam = Camera::framing(
                lo,
                hi,
                &View {
                    azimuth: 30.0,
                    ..View::default()
                },
                512,
                512,
            );
            let mut img = Image::default();
            let t = Instant::now();
            SplatRenderer::new(&s.out.splats).render(&cam, &RenderConfig::default(), &mut img);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let png = a.out.join(format!("{name}_d{degree}.png"));
            asplat_io::write_png(&png, img.width, img.height, &img.rgb)?;
            println!(
                "  wrote {} and {} (first frame {ms:.1} ms)",
                ply.display(),
                png.display()
            );
        }
    }
    Ok(())
}
