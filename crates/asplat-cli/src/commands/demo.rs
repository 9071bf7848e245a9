//! `asplat demo`: the main job on built-in models, no input file needed.
use crate::commands::fit::{fit_and_measure, print_text, summary_json};
use crate::input;
use crate::progress::Bars;
use anyhow::Result;
use asplat_core::{FitConfig, Selection};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `asplat demo`.
#[derive(clap::Args, Debug)]
pub struct DemoArgs {
    /// Folder to write the splat files into (optional).
    #[arg(short, long)]
    pub out: Option<PathBuf>,
}

/// Runs the demo: a sphere like the paper's (3,200 points) and a blob with
/// detail at three scales, each fitted hole-free at s = 1 with degrees 1–3.
pub fn run(a: DemoArgs) -> Result<()> {
    if let Some(d) = &a.out {
        std::fs::create_dir_all(d)?;
    }
    for spec in ["synth:sphere:3200", "synth:blob:60000"] {
        let t = Instant::now();
        let (cloud, _, _) = input::load_cloud(spec)?;
        let read = t.elapsed().as_secs_f64();
        for degree in 1..=3 {
            let cfg = FitConfig {
                degree,
                selection: Selection::HoleFree { quality: 1.0 },
                ..FitConfig::default()
            };
            let t0 = Instant::now();
            let s = fit_and_measure(&cloud, &cfg, &Bars::new(cloud.len(), false), true)?;
            let mut write = 0.0;
            if let Some(d) = &a.out {
                let name = spec
                    .trim_start_matches("synth:")
                    .split(':')
                    .next()
                    .unwrap_or("model");
                let p = d.join(format!("{name}_d{degree}.ply"));
                let t = Instant::now();
                asplat_io::write_splats(&p, &s.out.splats)?;
                write = t.elapsed().as_secs_f64();
            }
            let total = t0.elapsed().as_secs_f64() + read;
            print_text(&summary_json(spec, &cloud, &cfg, &s, read, write, total, 0));
        }
    }
    Ok(())
}
