//! `asplat bench`: placeholder replaced below.
use anyhow::Result;

/// Arguments of `asplat bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {}

/// Runs the benchmarks.
pub fn run(_a: BenchArgs) -> Result<()> {
    Ok(())
}
