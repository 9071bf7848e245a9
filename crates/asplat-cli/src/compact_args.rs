//! The compact file's options, shared by `fit` and `export`.
use asplat_io::compact::{Layout, Precision};

/// How a `.asz` output is written.
#[derive(clap::Args, Debug, Clone)]
pub struct CompactArgs {
    /// With a `.asz` output: the layout, 3 (entropy coded, the default) or
    /// 2 (fixed records, as earlier versions wrote).
    #[arg(long, value_parser = clap::value_parser!(u16).range(2..=3))]
    pub layout: Option<u16>,
    /// With a `.asz` output: layout 2 with its body through zstd (layout 3
    /// is entropy coded already).
    #[arg(long)]
    pub zstd: bool,
    /// Layout 3: the coefficient step in model units; each patch moves by
    /// at most (its coefficients' count) × half of it (default: 1/1024 of
    /// the median radius).
    #[arg(long)]
    pub tolerance: Option<f32>,
    /// Layout 3: the position grid's step over the median radius (the
    /// patch is refitted about the decoded origin, so this moves the disc,
    /// not the surface).
    #[arg(long, default_value_t = Precision::default().position)]
    pub grid: f32,
    /// Layout 3: octahedral bits per axis of the normal (the patch is
    /// refitted in the decoded frame).
    #[arg(long, default_value_t = Precision::default().normal_bits, value_parser = clap::value_parser!(u32).range(4..=16))]
    pub normal_bits: u32,
}

impl CompactArgs {
    /// The layout asked for.
    pub fn layout(&self) -> anyhow::Result<Layout> {
        if let Some(t) = self.tolerance {
            anyhow::ensure!(
                t.is_finite() && t > 0.0,
                "--tolerance {t}: not a positive number"
            );
        }
        anyhow::ensure!(
            self.grid.is_finite() && self.grid > 0.0,
            "--grid {}: not a positive number",
            self.grid
        );
        Ok(match (self.layout, self.zstd) {
            (Some(2), zstd) | (None, zstd @ true) => Layout::Fixed { zstd },
            (Some(_), true) => anyhow::bail!("--zstd is layout 2's (layout 3 is entropy coded)"),
            _ => Layout::Entropy(Precision {
                tolerance: self.tolerance,
                position: self.grid,
                normal_bits: self.normal_bits,
                ..Precision::default()
            }),
        })
    }
}
