//! Progress on stderr for work that can take more than a second, shown only when stderr is
//! a terminal (scripts and pipes see nothing).

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

/// A spinner or bar on stderr, cleared when dropped; inert when stderr is not a terminal
/// or the work is small.
#[derive(Debug)]
pub struct Progress(Option<ProgressBar>);

impl Progress {
    /// Nothing shown.
    pub fn none() -> Self {
        Self(None)
    }

    /// A spinner with elapsed time and `message`, if `show` and stderr is a terminal.
    pub fn spinner(show: bool, message: &str) -> Self {
        if !(show && std::io::stderr().is_terminal()) {
            return Self::none();
        }
        let pb = ProgressBar::new_spinner();
        pb.set_style(
            ProgressStyle::with_template("{spinner} [{elapsed_precise}] {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        pb.set_message(message.to_string());
        pb.enable_steady_tick(Duration::from_millis(120));
        Self(Some(pb))
    }

    /// A bar over `total` units named `unit`, if `show` and stderr is a terminal.
    pub fn bar(show: bool, total: u64, unit: &str) -> Self {
        Self::with_template(
            show,
            Some(total),
            &format!(
                "{{spinner}} [{{elapsed_precise}}] {{bar:40}} {{pos}}/{{len}} {unit} ({{per_sec}}, eta {{eta}}) {{msg}}"
            ),
        )
    }

    /// A bar over `total` units (a counting spinner when `None`) drawn by the indicatif
    /// `template`, if `show` and stderr is a terminal.
    pub fn with_template(show: bool, total: Option<u64>, template: &str) -> Self {
        if !(show && std::io::stderr().is_terminal()) {
            return Self::none();
        }
        let (pb, fallback) = match total {
            Some(n) => (ProgressBar::new(n), ProgressStyle::default_bar()),
            None => (ProgressBar::new_spinner(), ProgressStyle::default_spinner()),
        };
        pb.set_style(ProgressStyle::with_template(template).unwrap_or(fallback));
        pb.enable_steady_tick(Duration::from_millis(250));
        Self(Some(pb))
    }

    /// Replaces the message.
    pub fn message(&self, message: &str) {
        if let Some(pb) = &self.0 {
            pb.set_message(message.to_string());
        }
    }

    /// Sets the bar's position to `n` units done.
    pub fn set_position(&self, n: u64) {
        if let Some(pb) = &self.0 {
            pb.set_position(n);
        }
    }

    /// Advances the bar by `n`.
    pub fn inc(&self, n: u64) {
        if let Some(pb) = &self.0 {
            pb.inc(n);
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(pb) = self.0.take() {
            pb.finish_and_clear();
        }
    }
}
