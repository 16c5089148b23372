//! Threads kept for a whole run that share rounds of independent jobs with the calling
//! thread.
//!
//! A [`Round`] is a list of jobs, each run exactly once on some thread's own context `P`
//! (for tuning: a copy of the problem). The calling thread posts it to every worker of a
//! [`Pool`] and takes jobs itself; every thread claims the next unclaimed job from one
//! atomic counter, so a thread that starts late or finishes early takes more of them —
//! the split follows the threads' actual speed, not a fixed share. Jobs must give the
//! same result on any thread (they keep their results themselves, by job index), so a
//! round's outcome does not depend on the thread count or on scheduling.
//!
//! Why workers are kept: starting a thread costs 50–120 µs on the project's machines,
//! and a processor left idle during the genetic algorithm's serial part takes as long
//! again to wake up, against generations of a few milliseconds. A worker therefore polls
//! for the next round for up to [`Pool::SPIN`] after each one (with the processor's
//! spin-wait hint) before it parks.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The independent jobs of a [`Round`], run on a context `P`.
pub(crate) trait Jobs<P>: Send + Sync {
    /// How many jobs there are.
    fn count(&self) -> usize;
    /// Run job `job` (`< count`) on `context`; called exactly once per job per round.
    fn run(&self, job: usize, context: &P);
}

/// One round of [`Jobs`] shared by the threads that work on it.
pub(crate) struct Round<P> {
    jobs: Arc<dyn Jobs<P>>,
    count: usize,
    next: AtomicUsize,
    finished: AtomicUsize,
}

impl<P> Round<P> {
    pub(crate) fn new(jobs: Arc<dyn Jobs<P>>) -> Arc<Self> {
        Arc::new(Round {
            count: jobs.count(),
            jobs,
            next: AtomicUsize::new(0),
            finished: AtomicUsize::new(0),
        })
    }

    /// Claim and run jobs on `context` until none is left unclaimed.
    pub(crate) fn work(&self, context: &P) {
        loop {
            let job = self.next.fetch_add(1, Ordering::Relaxed);
            if job >= self.count {
                return;
            }
            self.jobs.run(job, context);
            self.finished.fetch_add(1, Ordering::Release);
        }
    }

    /// Whether every job has run (their results are then visible to the caller).
    fn is_finished(&self) -> bool {
        self.finished.load(Ordering::Acquire) == self.count
    }
}

/// Worker threads, each with its own context `P`, kept until the pool is dropped.
pub(crate) struct Pool<P> {
    workers: Vec<Worker<P>>,
}

struct Worker<P> {
    slot: Arc<Slot<P>>,
    thread: Option<JoinHandle<()>>,
}

/// What the caller and one worker exchange: the rounds posted so far, the latest one,
/// and a stop flag.
struct Slot<P> {
    posted: AtomicU64,
    stop: AtomicBool,
    round: Mutex<Option<Arc<Round<P>>>>,
}

/// The stack of every thread that runs simulations (the pool's workers and the scoped
/// threads of a batch): 64 MiB of address space, touched only as deep as it is used.
/// The default 2 MiB is enough today in every build (an unoptimised lane kernel's
/// largest frame is ≈ 0.25 MB since its passes are functions of their own there, see
/// ridelab-sim's build.rs; it was 2.2 MB before); the margin is for what a debug build
/// of a larger controller or plant may need, at the price of address space only.
const STACK: usize = 64 << 20;

/// A builder for a thread that runs simulations: one with a [`STACK`]-byte stack.
pub(crate) fn simulation_thread() -> std::thread::Builder {
    std::thread::Builder::new().stack_size(STACK)
}

impl<P: Send + 'static> Pool<P> {
    /// How long a worker polls for the next round before it parks.
    pub(crate) const SPIN: Duration = Duration::from_millis(5);

    /// One worker per context.
    pub(crate) fn start(contexts: Vec<P>) -> Self {
        let workers = contexts
            .into_iter()
            .map(|context| {
                let slot = Arc::new(Slot {
                    posted: AtomicU64::new(0),
                    stop: AtomicBool::new(false),
                    round: Mutex::new(None),
                });
                let shared = slot.clone();
                let thread = simulation_thread()
                    .spawn(move || worker_loop(&shared, &context))
                    .expect("cannot start a simulation thread");
                Worker {
                    slot,
                    thread: Some(thread),
                }
            })
            .collect();
        Pool { workers }
    }

    /// Run every job of `round`, on the workers and on this thread with `local`, this
    /// thread first running `first` (work of its own, not one of the round's jobs) while
    /// the workers start on the round; returns what `first` gave, once every job has
    /// finished. Panics if a worker thread has died (a job panicked).
    pub(crate) fn run<R>(&self, round: &Arc<Round<P>>, local: &P, first: impl FnOnce() -> R) -> R {
        for w in &self.workers {
            *w.slot.round.lock().unwrap_or_else(|e| e.into_inner()) = Some(round.clone());
            w.slot.posted.fetch_add(1, Ordering::Release);
            if let Some(t) = &w.thread {
                t.thread().unpark();
            }
        }
        let value = first();
        round.work(local);
        let mut polls = 0u32;
        while !round.is_finished() {
            polls = polls.wrapping_add(1);
            if polls.is_multiple_of(4096)
                && self
                    .workers
                    .iter()
                    .any(|w| w.thread.as_ref().is_none_or(|t| t.is_finished()))
            {
                panic!("a simulation thread panicked");
            }
            std::hint::spin_loop();
        }
        value
    }
}

fn worker_loop<P>(slot: &Slot<P>, context: &P) {
    let mut seen = 0;
    loop {
        let since = Instant::now();
        let mut polls = 0u32;
        seen = loop {
            if slot.stop.load(Ordering::Acquire) {
                return;
            }
            let posted = slot.posted.load(Ordering::Acquire);
            if posted > seen {
                break posted;
            }
            polls = polls.wrapping_add(1);
            if polls.is_multiple_of(256) && since.elapsed() > Pool::<()>::SPIN {
                std::thread::park_timeout(Duration::from_millis(10));
            } else {
                std::hint::spin_loop();
            }
        };
        let round = slot.round.lock().unwrap_or_else(|e| e.into_inner()).take();
        if let Some(round) = round {
            round.work(context);
        }
    }
}

impl<P> Drop for Pool<P> {
    fn drop(&mut self) {
        for w in &mut self.workers {
            w.slot.stop.store(true, Ordering::Release);
            if let Some(t) = w.thread.take() {
                t.thread().unpark();
                let _ = t.join();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Squares of the job indices, each written once by whichever thread ran it.
    struct Squares {
        out: Vec<Mutex<Option<(usize, u64)>>>,
    }

    impl Jobs<u64> for Squares {
        fn count(&self) -> usize {
            self.out.len()
        }
        fn run(&self, job: usize, context: &u64) {
            let mut slot = self.out[job].lock().unwrap();
            assert!(slot.is_none(), "job {job} ran twice");
            *slot = Some((job * job, *context));
        }
    }

    #[test]
    fn every_job_runs_once_round_after_round() {
        let pool = Pool::start(vec![1u64, 2, 3]);
        for n in [0, 1, 5, 64, 1000] {
            let squares = Arc::new(Squares {
                out: (0..n).map(|_| Mutex::new(None)).collect(),
            });
            let round = Round::new(squares.clone() as Arc<dyn Jobs<u64>>);
            pool.run(&round, &0, || ());
            for (i, s) in squares.out.iter().enumerate() {
                let (v, context) = s.lock().unwrap().expect("every job ran");
                assert_eq!(v, i * i);
                assert!(context <= 3, "run on one of the pool's contexts");
            }
        }
    }

    #[test]
    #[should_panic(expected = "a simulation thread panicked")]
    fn a_job_that_panics_on_a_worker_is_reported() {
        struct Boom;
        impl Jobs<bool> for Boom {
            fn count(&self) -> usize {
                64
            }
            fn run(&self, _: usize, on_worker: &bool) {
                if *on_worker {
                    panic!("boom");
                }
                std::thread::sleep(Duration::from_millis(2));
            }
        }
        let pool = Pool::start(vec![true]);
        pool.run(&Round::new(Arc::new(Boom)), &false, || ());
    }
}
