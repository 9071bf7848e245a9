//! `asplat`: fit algebraic splats to point clouds, inspect and benchmark.
//!
//! A thin program over the library crates: parse the command line (clap),
//! validate it into the libraries' config structs, dispatch, and turn any
//! error into one line on stderr with a non-zero exit.
mod commands;
mod compact_args;
mod data;
mod experiment;
mod input;
mod progress;
mod report;

use clap::{Parser, Subcommand};

/// Algebraic splats: curved surface patches fitted to point clouds.
#[derive(Parser, Debug)]
#[command(name = "asplat", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Fit algebraic splats to a point cloud and write a splat file.
    Fit(commands::fit::FitArgs),
    /// Ray-trace splats (or draw a mesh / cloud) into a PNG.
    Render(commands::render::RenderArgs),
    /// Compare two images: PSNR, SSIM, hole fraction.
    Compare(commands::compare::CompareArgs),
    /// Export splats to other tools' files (3DGS PLY, compact .asz).
    Export(commands::export::ExportArgs),
    /// Describe a point cloud, mesh or splat file.
    Info(commands::info::InfoArgs),
    /// Fit built-in procedural models (no input file needed) and summarise.
    Demo(commands::demo::DemoArgs),
    /// Open the interactive viewer (GPU; lavapipe where there is none).
    View(commands::view::ViewArgs),
    /// Reproduce the paper's experiments on models: a report folder.
    Eval(commands::eval::EvalArgs),
    /// Run the benchmarks on the shared models and synthetic clouds.
    Bench(commands::bench::BenchArgs),
}

/// Without a session (no `XDG_RUNTIME_DIR`, no `WAYLAND_DISPLAY`: a
/// headless machine, CI), libwayland, which the Vulkan drivers load while
/// wgpu probes adapters, prints "XDG_RUNTIME_DIR is invalid" on stderr.
/// Pointing it at an empty private folder of our own keeps stderr to our
/// own one-line messages; there is no compositor to reach either way.
#[cfg(unix)]
fn quiet_headless_wayland() -> Option<std::path::PathBuf> {
    use std::os::unix::fs::DirBuilderExt;
    if std::env::var_os("XDG_RUNTIME_DIR").is_some()
        || std::env::var_os("WAYLAND_DISPLAY").is_some()
    {
        return None;
    }
    let dir = std::env::temp_dir().join(format!("asplat-runtime-{}", std::process::id()));
    std::fs::DirBuilder::new().mode(0o700).create(&dir).ok()?;
    // single-threaded here: nothing else reads the environment yet
    std::env::set_var("XDG_RUNTIME_DIR", &dir);
    Some(dir)
}

/// Output into a pipe that closed (`asplat info FILE | head -3`) ends the
/// process quietly, as it does `cat` or `grep`: Rust ignores SIGPIPE, so
/// every `println!` after the reader left panicked with "failed printing
/// to stdout", a backtrace on the terminal. Restoring the signal's default
/// action lets the kernel end the process on the first such write (exit
/// status 141 in a shell). Files are written through their own handles,
/// to a temporary name renamed into place, so none is left half-written.
#[cfg(unix)]
fn die_quietly_on_a_closed_pipe() {
    // SAFETY: sets this process's disposition of one signal at start-up,
    // before any thread is spawned; no handler runs Rust code.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// glibc's malloc raises its mmap threshold to the size of each large
/// buffer freed, after which buffers of that size come from the heap and
/// stay resident when freed: a fit's neighbour tables, made and dropped
/// stage by stage, then add up in the peak RSS. A fixed threshold (glibc's
/// initial 128 KiB) maps every large buffer and unmaps it when freed.
/// Measured peak RSS per input point: 302 → 245 B on 362 k points of
/// simulated scans, 377 → 318 B on autzen_trim.las, same speed.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn return_freed_memory() {
    // SAFETY: mallopt only sets an allocator parameter; it is called first
    // thing in main, before any other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 128 * 1024);
    }
}

/// What a reader freed, handed back to the system once it is done. glibc
/// gives each new thread a heap of its own (an arena) and keeps the pages
/// freed there mapped after the thread ends; the LAS/LAZ reader decodes on
/// its own thread, and the LAZ decompressor's buffers left 2.2 MB
/// resident through the whole fit of `autzen_trim.laz` (peak RSS per input
/// point 317 → 297 B, as the same points read from LAS).
pub fn trim_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free pages of glibc's heaps to the
    // system; no memory in use is touched.
    unsafe {
        libc::malloc_trim(0);
    }
}

fn main() {
    #[cfg(unix)]
    die_quietly_on_a_closed_pipe();
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    return_freed_memory();
    #[cfg(unix)]
    let runtime_dir = quiet_headless_wayland();
    let cli = Cli::parse();
    asplat_io::las::quiet_decoder_panics();
    let res = match cli.command {
        Command::Fit(a) => commands::fit::run(a),
        Command::Info(a) => commands::info::run(a),
        Command::Export(a) => commands::export::run(a),
        Command::Render(a) => commands::render::run(a),
        Command::Compare(a) => commands::compare::run(a),
        Command::Demo(a) => commands::demo::run(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::View(a) => commands::view::run(a),
        Command::Eval(a) => commands::eval::run(a),
    };
    #[cfg(unix)]
    if let Some(d) = runtime_dir {
        let _ = std::fs::remove_dir_all(d);
    }
    if let Err(e) = res {
        // one line: the context chain joined
        eprintln!("asplat: error: {e:#}");
        std::process::exit(1);
    }
}
