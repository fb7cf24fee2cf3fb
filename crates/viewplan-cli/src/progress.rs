//! Progress bars on a terminal (indicatif), nothing when stdout is piped.

use std::io::IsTerminal;
use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressStyle};
use viewplan::pipeline::Progress;

/// One bar per stage, drawn only on a terminal.
pub struct Bars {
    enabled: bool,
    bar: Mutex<Option<ProgressBar>>,
}

impl Bars {
    /// Bars when stdout is a terminal, silence when it is piped.
    pub fn on_terminal() -> Self {
        Bars {
            enabled: std::io::stdout().is_terminal(),
            bar: Mutex::new(None),
        }
    }
}

impl Progress for Bars {
    fn start(&self, stage: &str, total: u64) {
        if !self.enabled {
            return;
        }
        let pb = ProgressBar::new(total);
        pb.set_style(
            ProgressStyle::with_template("{prefix:>28} [{bar:30}] {pos}/{len} {elapsed}")
                .expect("template")
                .progress_chars("=> "),
        );
        pb.set_prefix(stage.to_string());
        *self.bar.lock().expect("progress lock") = Some(pb);
    }
    fn step(&self) {
        if let Some(pb) = self.bar.lock().expect("progress lock").as_ref() {
            pb.inc(1);
        }
    }
    fn finish(&self) {
        if let Some(pb) = self.bar.lock().expect("progress lock").take() {
            pb.set_position(pb.length().unwrap_or(0));
            pb.finish();
        }
    }
}
