//! Progress bars on standard error for long runs, shown only when standard error is a
//! terminal and `--quiet` is not given. They are drawn by indicatif's own thread (a steady
//! tick), so the work being watched only bumps a position between its stages or chunks.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

/// The fewest caps whose construction shows progress.
pub(crate) const CAPS: usize = 100_000;
/// The fewest query points whose location shows progress.
pub(crate) const POINTS: usize = 1_000_000;

/// A progress bar, or nothing when it is not to be shown.
pub(crate) struct Progress(Option<ProgressBar>);

impl Progress {
    /// A bar of `len` steps counted in `unit`, labelled `what`, shown when `wanted`, standard
    /// error is a terminal and `--quiet` is not given.
    pub(crate) fn new(what: &str, len: u64, unit: &str, wanted: bool) -> Progress {
        if !wanted || super::quiet() || !std::io::stderr().is_terminal() {
            return Progress(None);
        }
        let template = format!(
            "{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit} {{msg}} ({{elapsed}}, eta {{eta}})"
        );
        let style = ProgressStyle::with_template(&template)
            .expect("bug: a valid progress template")
            .progress_chars("=> ");
        let bar = ProgressBar::new(len).with_style(style);
        bar.set_prefix(what.to_string());
        bar.enable_steady_tick(Duration::from_millis(200));
        Progress(Some(bar))
    }

    /// Say what is being done now.
    pub(crate) fn stage(&self, message: &str) {
        if let Some(bar) = &self.0 {
            bar.set_message(message.to_string());
        }
    }

    /// Advance by `n` steps.
    pub(crate) fn advance(&self, n: u64) {
        if let Some(bar) = &self.0 {
            bar.inc(n);
        }
    }

    /// Run `work` while a thread moves the bar to `counter`'s increase since the start
    /// (a counter the work bumps, such as the fit's steps).
    pub(crate) fn follow<T>(&self, counter: &'static AtomicU64, work: impl FnOnce() -> T) -> T {
        let Some(bar) = &self.0 else {
            return work();
        };
        let start = counter.load(Ordering::Relaxed);
        let done = std::sync::atomic::AtomicBool::new(false);
        std::thread::scope(|scope| {
            scope.spawn(|| {
                while !done.load(Ordering::Relaxed) {
                    bar.set_position(counter.load(Ordering::Relaxed) - start);
                    std::thread::sleep(Duration::from_millis(100));
                }
            });
            let result = work();
            done.store(true, Ordering::Relaxed);
            result
        })
    }
}

impl Drop for Progress {
    /// The bar disappears when the work ends (or fails), leaving standard error clean.
    fn drop(&mut self) {
        if let Some(bar) = &self.0 {
            bar.finish_and_clear();
        }
    }
}
