//! A one-line progress counter on standard error for batches of independent runs
//! (`frequency`, `robustness`), drawn only on a terminal and ended on drop.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Counts finished items of `total` and redraws `label [####....] done/total  t s`.
pub struct Counter {
    label: String,
    total: usize,
    done: AtomicUsize,
    start: Instant,
    draw: bool,
    line: Mutex<()>,
}

impl Counter {
    /// A counter for `total` items; silent when `quiet` or standard error is not a terminal.
    pub fn new(label: &str, total: usize, quiet: bool) -> Self {
        Self {
            label: label.to_string(),
            total,
            done: AtomicUsize::new(0),
            start: Instant::now(),
            draw: !quiet && std::io::stderr().is_terminal(),
            line: Mutex::new(()),
        }
    }

    /// One more item finished (callable from any thread).
    pub fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        if !self.draw {
            return;
        }
        if let Ok(_g) = self.line.lock() {
            let width = 30;
            let bar = (done * width) / self.total.max(1);
            eprint!(
                "\r  {} [{}{}] {done}/{}  {:.1} s ",
                self.label,
                "#".repeat(bar.min(width)),
                ".".repeat(width - bar.min(width)),
                self.total,
                self.start.elapsed().as_secs_f64()
            );
        }
    }
}

impl Drop for Counter {
    fn drop(&mut self) {
        if self.draw && self.done.load(Ordering::SeqCst) > 0 {
            eprintln!();
        }
    }
}

/// Run `f(i)` for `i in 0..n` on `threads` scoped threads, each taking the next index
/// from a shared counter, and return the results in index order (so the output does not
/// depend on the thread count). `counter` ticks once per item.
pub fn parallel_map<T: Send>(
    n: usize,
    threads: usize,
    counter: &Counter,
    f: impl Fn(usize) -> T + Sync,
) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let threads = threads.clamp(1, n.max(1));
    let mut parts: Vec<Vec<(usize, T)>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                crate::workers::simulation_thread()
                    .spawn_scoped(s, || {
                        let mut out = Vec::new();
                        loop {
                            let i = next.fetch_add(1, Ordering::SeqCst);
                            if i >= n {
                                break;
                            }
                            out.push((i, f(i)));
                            counter.tick();
                        }
                        out
                    })
                    .expect("cannot start a worker thread")
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a worker thread panicked"))
            .collect()
    });
    let mut all: Vec<(usize, T)> = parts.drain(..).flatten().collect();
    all.sort_by_key(|p| p.0);
    all.into_iter().map(|p| p.1).collect()
}

/// The number of threads to use: `requested`, else every core.
pub fn threads(requested: Option<usize>) -> usize {
    requested
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1)
}
