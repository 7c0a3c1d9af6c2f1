//! Progress: a bar with the count and the time left on a terminal (indicatif); where stderr is
//! not a terminal (a log, a CI job), one line per step with the count and the time left.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Instant;

/// `--quiet` on any subcommand: no progress anywhere in the process.
static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Silences every progress report of the process (`--quiet`).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, std::sync::atomic::Ordering::Relaxed);
}

/// Reports `done` of `total` steps under `name`.
pub struct Progress {
    name: &'static str,
    bar: Option<ProgressBar>,
    started: Instant,
    quiet: bool,
    /// No lines where there is no terminal (the caller prints its own line per step).
    bar_only: bool,
    last: Option<usize>,
}

impl Progress {
    /// A progress report for `name`; `quiet`: nothing at all.
    pub fn new(name: &'static str, quiet: bool) -> Progress {
        let quiet = quiet || QUIET.load(std::sync::atomic::Ordering::Relaxed);
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
            let style = ProgressStyle::with_template(
                "{prefix} [{bar:30}] {pos}/{len} {msg} (elapsed {elapsed}, eta {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("#>-");
            bar.set_style(style);
            bar.set_prefix(name);
            bar
        });
        Progress { name, bar, started: Instant::now(), quiet, bar_only: false, last: None }
    }

    /// A bar on a terminal and nothing elsewhere: for a caller that prints a line per step.
    pub fn bar_only(name: &'static str, quiet: bool) -> Progress {
        let mut progress = Progress::new(name, quiet);
        progress.bar_only = true;
        progress
    }

    /// `done` of `total` steps, the next being `what`.
    pub fn step(&mut self, done: usize, total: usize, what: &str) {
        if self.quiet || self.last == Some(done) {
            return;
        }
        self.last = Some(done);
        match &self.bar {
            Some(bar) => {
                bar.set_length(total as u64);
                bar.set_position(done as u64);
                bar.set_message(what.to_string());
                if done >= total {
                    bar.finish_and_clear();
                }
            }
            None if self.bar_only => {}
            None => eprintln!("{}: {done}/{total} {what}{}", self.name, self.eta(done, total)),
        }
    }

    /// A line that stays above the bar (or just a line).
    pub fn println(&self, line: &str) {
        match &self.bar {
            Some(bar) if !bar.is_finished() => bar.println(line),
            _ => eprintln!("{line}"),
        }
    }

    /// ` (eta 12 s)` where there is no bar to show it (a log, a CI job), else nothing: for a
    /// caller's own line per step.
    pub fn eta_without_bar(&self, done: usize, total: usize) -> String {
        match &self.bar {
            Some(_) => String::new(),
            None => self.eta(done, total),
        }
    }

    fn eta(&self, done: usize, total: usize) -> String {
        if done == 0 || done >= total {
            return String::new();
        }
        let elapsed = self.started.elapsed().as_secs_f64();
        let left = elapsed / done as f64 * (total - done) as f64;
        format!(" (eta {left:.0} s)")
    }

    /// The callback the library's tools take.
    pub fn callback(&mut self) -> impl FnMut(usize, usize, &str) + '_ {
        move |done, total, what| self.step(done, total, what)
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
