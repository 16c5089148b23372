//! The one progress display of the command line: a line on standard error, redrawn in
//! place while a batch or a tuning runs (only on a terminal, unless `--quiet`), and the
//! studies' notes as lines of their own.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::Instant;

use ridelab_study::progress::GenerationStatus;
use ridelab_study::warnings::Warning;
use ridelab_study::Progress;

/// Width of the bar in characters.
const WIDTH: usize = 30;

/// Draws a study's [`Progress`] on standard error.
pub struct Terminal {
    /// Notes are printed as `{prefix}: {note}`; `None`: notes are not shown.
    prefix: Option<&'static str>,
    /// Whether bars are drawn (standard error is a terminal and not `--quiet`).
    draw: bool,
    /// The start of the line being drawn, if one is open.
    line: Mutex<Option<Instant>>,
}

impl Terminal {
    /// A display whose notes carry `prefix`; bars only on a terminal and unless `quiet`.
    pub fn new(prefix: Option<&'static str>, quiet: bool) -> Self {
        Self {
            prefix,
            draw: !quiet && std::io::stderr().is_terminal(),
            line: Mutex::new(None),
        }
    }

    /// Redraw the open line (opening it if needed) with `text(seconds since it opened)`.
    fn redraw(&self, text: impl FnOnce(f64) -> String) {
        if !self.draw {
            return;
        }
        if let Ok(mut line) = self.line.lock() {
            let start = *line.get_or_insert_with(Instant::now);
            eprint!("\r{}", text(start.elapsed().as_secs_f64()));
        }
    }
}

fn bar(done: f64, total: f64) -> String {
    let filled = ((done / total.max(1.0)) * WIDTH as f64).round() as usize;
    let filled = filled.min(WIDTH);
    format!("[{}{}]", "#".repeat(filled), ".".repeat(WIDTH - filled))
}

impl Progress for Terminal {
    fn note(&self, message: &str) {
        self.end();
        if let Some(p) = self.prefix {
            eprintln!("{p}: {message}");
        }
    }

    fn items(&self, label: &str, done: usize, total: usize) {
        self.redraw(|t| {
            format!(
                "  {label} {} {done}/{total}  {t:.1} s ",
                bar(done as f64, total as f64)
            )
        });
    }

    fn generation(&self, s: &GenerationStatus) {
        let hv = s
            .hypervolume
            .map(|h| format!("{h:.4}"))
            .unwrap_or_else(|| "-".into());
        self.redraw(|t| {
            format!(
                "  gen {:>4}/{} {} evals {:>7}  front {:>4}  hv {hv}  {t:.1} s ",
                s.generation,
                s.total,
                bar(s.generation as f64, s.total as f64),
                s.evaluations,
                s.front,
            )
        });
    }

    fn end(&self) {
        if let Ok(mut line) = self.line.lock() {
            if line.take().is_some() {
                eprintln!();
            }
        }
    }
}

/// Print warnings on standard error, `warning: …` and `  check: …`.
pub fn print_warnings(warnings: &[Warning]) {
    for w in warnings {
        eprintln!("warning: {}\n  check: {}", w.message, w.check);
    }
}

/// A [`Progress`] that after generation `N` (the hidden `tune --stall-after N`) says so on
/// standard error and then waits forever, so that a test can kill the process at a known
/// point of the run; otherwise the display it wraps.
pub struct StallAfter<P>(pub P, pub Option<u64>);

impl<P: Progress> Progress for StallAfter<P> {
    fn note(&self, message: &str) {
        self.0.note(message);
    }

    fn items(&self, label: &str, done: usize, total: usize) {
        self.0.items(label, done, total);
    }

    fn generation(&self, status: &GenerationStatus) {
        self.0.generation(status);
        if self.1.is_some_and(|n| status.generation >= n) {
            eprintln!(
                "stalled after generation {} (--stall-after)",
                status.generation
            );
            loop {
                std::thread::park();
            }
        }
    }

    fn end(&self) {
        self.0.end();
    }
}
