//! The progress bar a benchmark draws over its cases: on standard error, and only where a
//! person watches (standard error and output both terminals, `CI` unset), so that piped
//! output, logs and tests never see it and every result is the same with or without it.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// One bar over the `total` steps of a run; cleared when it is dropped, done or not. A step
/// is counted done when the next one starts (`at`), so a loop names each step once, at its top.
pub struct Progress {
    bar: ProgressBar,
    under_way: AtomicBool,
}

impl Progress {
    /// A bar over `total` steps, drawn only where a person watches.
    pub fn new(total: usize) -> Progress {
        let watched =
            std::io::stderr().is_terminal() && std::io::stdout().is_terminal() && std::env::var_os("CI").is_none();
        Progress::drawn(total, watched)
    }

    /// A bar over `total` steps, drawn to standard error when `shown`, else hidden.
    pub fn drawn(total: usize, shown: bool) -> Progress {
        let target = if shown { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
        let bar = ProgressBar::with_draw_target(Some(total as u64), target);
        // The template is fixed and valid; were it not, the default style is kept.
        if let Ok(style) = ProgressStyle::with_template("{bar:30} {pos}/{len} {elapsed} (eta {eta}) {msg}") {
            bar.set_style(style);
        }
        Progress { bar, under_way: AtomicBool::new(false) }
    }

    /// The next step starts, named (a method and a case): the one before it is done.
    pub fn at(&self, what: impl Into<String>) {
        // Named first, so that the count never shows beside the step before.
        self.bar.set_message(what.into());
        if self.under_way.swap(true, Ordering::Relaxed) {
            self.bar.inc(1);
        }
    }

    /// Steps done.
    pub fn done(&self) -> u64 {
        self.bar.position()
    }

    pub fn is_hidden(&self) -> bool {
        self.bar.is_hidden()
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::Progress;

    #[test]
    fn the_bar_is_hidden_unless_shown() {
        let bar = Progress::drawn(3, false);
        assert!(bar.is_hidden());
        bar.at("case 1");
        assert_eq!(bar.done(), 0, "the first case is under way");
        bar.at("case 2");
        assert_eq!(bar.done(), 1);
        // With CI set (as on CI) no bar is drawn, terminal or not.
        if std::env::var_os("CI").is_some() {
            assert!(Progress::new(3).is_hidden());
        }
    }
}
