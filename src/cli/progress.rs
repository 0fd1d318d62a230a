//! Progress of the experiments on the terminal: a bar with done/total and an ETA when standard
//! error is a terminal, otherwise plain lines (`basin: 12/900 runs, 3 s, ETA 4 min`) at the
//! first finished point and then at most every few seconds, for logs and batch systems.

use crate::work::Progress;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How often a progress line is printed when standard error is not a terminal.
const LINE_INTERVAL: Duration = Duration::from_secs(5);

/// Progress shown to the user.
pub struct Reporter {
    bar: Option<ProgressBar>,
    label: Mutex<String>,
    planned: AtomicU64,
    done: AtomicU64,
    started: Instant,
    last_line: Mutex<Option<Instant>>,
}

impl Reporter {
    /// A reporter labelled `label` (the command, or the preset running).
    pub fn new(label: &str) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(0);
            bar.set_style(
                ProgressStyle::with_template(
                    "{msg:>12} [{elapsed_precise}] {wide_bar} {pos}/{len} runs, ETA {eta}",
                )
                .expect("the progress template is valid"),
            );
            bar.set_message(label.to_owned());
            bar
        });
        Self {
            bar,
            label: Mutex::new(label.to_owned()),
            planned: AtomicU64::new(0),
            done: AtomicU64::new(0),
            started: Instant::now(),
            last_line: Mutex::new(None),
        }
    }

    /// Changes the label (the preset now running).
    pub fn set_label(&self, label: &str) {
        if let Some(bar) = &self.bar {
            bar.set_message(label.to_owned());
        }
        *self.label.lock().unwrap_or_else(|p| p.into_inner()) = label.to_owned();
    }

    /// Prints a line above the bar (or on its own).
    pub fn println(&self, line: &str) {
        match &self.bar {
            Some(bar) => bar.println(line),
            None => eprintln!("{line}"),
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }

    fn print_line(&self, done: u64) {
        let now = Instant::now();
        let mut last = self.last_line.lock().unwrap_or_else(|p| p.into_inner());
        if last.is_some_and(|t| now - t < LINE_INTERVAL) {
            return;
        }
        *last = Some(now);
        let planned = self.planned.load(Ordering::Relaxed);
        let elapsed = self.started.elapsed().as_secs_f64();
        let eta = if done > 0 && planned > done {
            format!(
                ", ETA {:.0} s",
                elapsed / done as f64 * (planned - done) as f64
            )
        } else {
            String::new()
        };
        let label = self.label.lock().unwrap_or_else(|p| p.into_inner()).clone();
        eprintln!("{label}: {done}/{planned} runs, {elapsed:.0} s{eta}");
    }
}

impl Progress for Reporter {
    fn add_planned(&self, n: u64) {
        self.planned.fetch_add(n, Ordering::Relaxed);
        if let Some(bar) = &self.bar {
            bar.inc_length(n);
        }
    }

    fn point_done(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &self.bar {
            Some(bar) => bar.inc(1),
            None => self.print_line(done),
        }
    }
}
