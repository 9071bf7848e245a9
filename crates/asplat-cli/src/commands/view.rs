//! `asplat view`: the interactive viewer ([`asplat_view`]) on a file.
use crate::input;
use anyhow::{bail, Context, Result};
use asplat_core::{fit_cloud, FitConfig};
use asplat_io::Loaded;
use asplat_render::UpAxis;
use std::path::PathBuf;
use std::sync::Arc;

/// Arguments of `asplat view`.
#[derive(clap::Args, Debug, Clone)]
pub struct ViewArgs {
    /// A splat file, point cloud or mesh (fitted with the defaults first),
    /// or `synth:NAME`; more can be dropped on the window.
    pub input: Option<String>,
    /// Up axis: x, y, z or -y.
    #[arg(long, default_value = "y", allow_hyphen_values = true)]
    pub up: String,
    /// Window width.
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Window height.
    #[arg(long, default_value_t = 800)]
    pub height: u32,
    /// Write a screenshot (PNG) as soon as the model is shown.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Quit after the --screenshot (for scripts and tests).
    #[arg(long, requires = "screenshot")]
    pub quit_after_screenshot: bool,
}

/// Loads a file for the viewer: splats as they are, clouds fitted.
fn load(
    spec: &str,
    progress: &dyn asplat_core::pipeline::Progress,
) -> Result<asplat_core::SplatSet> {
    match input::load(spec)?.loaded {
        Loaded::Splats(set) => Ok(set),
        Loaded::Points(cloud) => {
            eprintln!(
                "asplat view: fitting {} points with the default settings",
                cloud.len()
            );
            Ok(fit_cloud(&cloud, &FitConfig::default(), progress)
                .with_context(|| spec.to_string())?
                .splats)
        }
    }
}

/// Runs `asplat view`.
pub fn run(a: ViewArgs) -> Result<()> {
    let up =
        UpAxis::parse(&a.up).with_context(|| format!("--up {}: expected x, y, z or -y", a.up))?;
    if let Some(f) = &a.input {
        let p = std::path::Path::new(f);
        if !f.starts_with("synth:") && !p.is_file() {
            bail!("{f}: no such file");
        }
    }
    if let Some(s) = &a.screenshot {
        crate::report::check_writable(s)?;
    }
    let loader: asplat_view::Loader = Arc::new(|path, progress| {
        load(&path.to_string_lossy(), progress).map_err(|e| format!("{e:#}"))
    });
    asplat_view::run(
        asplat_view::ViewerOptions {
            file: a.input.map(PathBuf::from),
            up: Some(up),
            size: (a.width, a.height),
            screenshot: a.screenshot,
            quit_after_screenshot: a.quit_after_screenshot,
        },
        loader,
    )
    .map_err(|e| anyhow::anyhow!(e))
}
