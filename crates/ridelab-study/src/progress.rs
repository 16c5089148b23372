//! How a long study tells what it is doing: the [`Progress`] observer, and the batch
//! runner [`parallel_map`] that ticks it.
//!
//! A study calls the observer from its own threads; the observer draws (the binary's
//! terminal bar), logs, or does nothing (`()`). Nothing a study computes depends on it.

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::scenario::InputError;

/// What a tuning reports after each generation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GenerationStatus {
    /// The generation just finished (the initial population is generation 1).
    pub generation: u64,
    /// The generations the run is set to (its other criteria may stop it earlier).
    pub total: u64,
    /// Evaluations so far.
    pub evaluations: u64,
    /// Members of the current non-dominated front.
    pub front: usize,
    /// The front's hypervolume, when known at this point.
    pub hypervolume: Option<f64>,
}

/// The observer of a study's progress. Every method has a no-op default, and `()` is the
/// observer that shows nothing. Methods may be called from any thread.
pub trait Progress: Sync {
    /// A step of the study begins or ends: one line of news (e.g. "tuning smc …").
    fn note(&self, _message: &str) {}
    /// `done` of the `total` items of the batch `label` are finished.
    fn items(&self, _label: &str, _done: usize, _total: usize) {}
    /// A tuning finished a generation.
    fn generation(&self, _status: &GenerationStatus) {}
    /// The current batch or tuning ended (finished or stopped early).
    fn end(&self) {}
}

impl Progress for () {}

/// Counts the finished items of one batch and hands the count to a [`Progress`]; the
/// batch ends when the counter is dropped.
pub struct Counter<'a> {
    progress: &'a dyn Progress,
    label: String,
    total: usize,
    done: AtomicUsize,
}

impl<'a> Counter<'a> {
    /// A counter of `total` items named `label`.
    pub fn new(progress: &'a dyn Progress, label: &str, total: usize) -> Self {
        Self {
            progress,
            label: label.to_string(),
            total,
            done: AtomicUsize::new(0),
        }
    }

    /// One more item finished (callable from any thread).
    pub fn tick(&self) {
        self.tick_by(1);
    }

    /// `k` more items finished (callable from any thread).
    pub fn tick_by(&self, k: usize) {
        let done = self.done.fetch_add(k, Ordering::SeqCst) + k;
        self.progress.items(&self.label, done, self.total);
    }
}

impl Drop for Counter<'_> {
    fn drop(&mut self) {
        if self.done.load(Ordering::SeqCst) > 0 {
            self.progress.end();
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
    parallel_map_weighted(n, threads, (counter, |_| 1), f)
}

/// [`parallel_map`] whose item `i` counts as `weight(i)` of the counter's items (a
/// batch of several samples).
pub fn parallel_map_weighted<T: Send>(
    n: usize,
    threads: usize,
    (counter, weight): (&Counter, impl Fn(usize) -> usize + Sync),
    f: impl Fn(usize) -> T + Sync,
) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let threads = at_most_cores(threads).min(n.max(1));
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
                            counter.tick_by(weight(i));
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

/// The number of threads to use for `--threads`: see [`thread_count`].
pub fn threads(requested: Option<usize>) -> Result<usize, InputError> {
    thread_count(requested, "--threads")
}

/// The number of threads to use: `requested`, else every core, and never more than the
/// machine's cores ([`std::thread::available_parallelism`]) — a thread beyond them only
/// adds its own copy of the problem (memory) and switching, never a different result (the
/// results do not depend on the thread count). `Some(0)` is an error naming `what` (the
/// argument: `--threads`, `threads`).
pub fn thread_count(requested: Option<usize>, what: &str) -> Result<usize, InputError> {
    match requested {
        Some(0) => Err(InputError(format!(
            "{what}: expected at least 1 thread, found 0"
        ))),
        Some(n) => Ok(at_most_cores(n)),
        None => Ok(cores()),
    }
}

/// The machine's cores ([`std::thread::available_parallelism`], 1 if unknown).
fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `threads` within `1 ..= cores`: what every pool of simulation threads starts at most.
pub fn at_most_cores(threads: usize) -> usize {
    threads.clamp(1, cores())
}

/// A [`ridelab_moga::Observer`] that reports each generation to a [`Progress`].
pub struct GenerationObserver<'a> {
    progress: &'a dyn Progress,
    total: u64,
    open: bool,
}

impl<'a> GenerationObserver<'a> {
    /// Reports to `progress`, for a run set to `total` generations.
    pub fn new(progress: &'a dyn Progress, total: u64) -> Self {
        Self {
            progress,
            total,
            open: false,
        }
    }

    /// End the report if the run stopped before its last generation.
    pub fn close(&mut self) {
        if self.open {
            self.progress.end();
            self.open = false;
        }
    }
}

impl ridelab_moga::Observer for GenerationObserver<'_> {
    fn on_generation(&mut self, v: &ridelab_moga::GenerationView<'_>) -> ridelab_moga::Flow {
        let generation = v.generation();
        self.progress.generation(&GenerationStatus {
            generation,
            total: self.total,
            evaluations: v.evaluations(),
            front: v.front_indices().len(),
            hypervolume: v.hypervolume(),
        });
        self.open = true;
        if generation >= self.total {
            self.close();
        }
        ridelab_moga::Flow::Continue
    }
}

impl Drop for GenerationObserver<'_> {
    fn drop(&mut self) {
        self.close();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thread_counts_are_at_most_the_cores_and_zero_is_refused() {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        assert_eq!(thread_count(None, "--threads").unwrap(), cores);
        assert_eq!(thread_count(Some(1), "--threads").unwrap(), 1);
        assert_eq!(thread_count(Some(100_000), "--threads").unwrap(), cores);
        assert_eq!(
            thread_count(Some(0), "threads").unwrap_err().0,
            "threads: expected at least 1 thread, found 0"
        );
        assert_eq!(at_most_cores(0), 1);
        assert_eq!(at_most_cores(usize::MAX), cores);
    }
}
