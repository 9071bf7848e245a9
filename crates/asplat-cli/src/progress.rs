//! Progress bars on stderr (indicatif) for the long stages of big inputs.
use asplat_core::pipeline::Progress;
use indicatif::{ProgressBar, ProgressStyle};
use std::sync::Mutex;

/// Shows a bar per stage when the input is large enough for stages to take
/// more than about a second; silent otherwise (and when stderr is no
/// terminal, which indicatif detects).
pub struct Bars {
    enabled: bool,
    bar: Mutex<Option<ProgressBar>>,
}

impl Bars {
    /// Bars for an input of `points` points.
    pub fn new(points: usize, quiet: bool) -> Self {
        Self {
            enabled: !quiet && points >= 400_000,
            bar: Mutex::new(None),
        }
    }

    /// Finishes the current bar.
    pub fn finish(&self) {
        if let Some(b) = self.bar.lock().unwrap().take() {
            b.finish_and_clear();
        }
    }
}

impl Progress for Bars {
    fn start(&self, stage: &str, total: u64) {
        if !self.enabled {
            return;
        }
        let mut g = self.bar.lock().unwrap();
        if let Some(b) = g.take() {
            b.finish_and_clear();
        }
        let b = if total > 0 {
            ProgressBar::new(total).with_style(
                ProgressStyle::with_template("{msg:>10} [{bar:40}] {pos}/{len} ({eta})")
                    .unwrap()
                    .progress_chars("=> "),
            )
        } else {
            let b = ProgressBar::new_spinner();
            b.enable_steady_tick(std::time::Duration::from_millis(120));
            b
        };
        b.set_message(stage.to_string());
        *g = Some(b);
    }

    fn inc(&self, n: u64) {
        if !self.enabled {
            return;
        }
        if let Some(b) = self.bar.lock().unwrap().as_ref() {
            b.inc(n);
        }
    }
}
