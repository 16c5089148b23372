//! Checkpoints: the complete state of a run after a generation, serialisable with serde
//! and written atomically, so an interrupted run can resume and end bit-identical to the
//! uninterrupted one.
//!
//! A [`Checkpoint`] holds the configuration (algorithm, seed, hypervolume setting, the
//! problem's dimensions and bounds) and the state: generation and evaluation counts, the
//! population with its evaluations, ranks and crowding, the ChaCha8 generator's state
//! (key, stream and word position, written explicitly by this crate: [`crate::RngState`],
//! so that an upgrade of `rand_chacha` cannot change the layout), NSGA-III's normalisation
//! memory, the frozen hypervolume normalisation, the history and the elapsed time. Every
//! `f64` is stored bit-exactly (non-finite values as strings; see `exact.rs`).
//!
//! The layout has a version, [`FORMAT`], checked before anything else is read: a
//! checkpoint of another format is refused with [`MogaError::CheckpointFormat`] (formats
//! are not converted; a run from an older version is started again).
//!
//! | format | change |
//! |---|---|
//! | 1 | first layout; the generator in `rand_chacha` 0.3's serde layout (`seed` as 32 numbers) |
//! | 2 | the generator as `{algorithm, key (hex), stream, word_pos}`, independent of `rand_chacha` |
//!
//! [`Checkpoint::save`] writes JSON to a temporary file in the target's directory, flushes
//! it to disk and renames it over the target, so a reader sees the old or the new
//! checkpoint, never a torn one. [`CheckpointWriter`] is an [`Observer`] that does this
//! every `k` generations.

use crate::algorithm::{Algorithm, Individual};
use crate::executor::{Flow, Observer};
use crate::executor::{GenerationRecord, GenerationView, HvNormalization, HypervolumeSetting};
use crate::nsga3::HyperplaneNormalization;
use crate::problem::Problem;
use crate::rng::Rng;
use crate::MogaError;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Checkpoint format version written by this crate.
pub const FORMAT: u32 = 2;

/// Dimensions and bounds of the problem a checkpoint belongs to.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProblemSignature {
    /// Number of variables.
    pub n_var: usize,
    /// Number of objectives.
    pub n_obj: usize,
    /// Number of constraints.
    pub n_constr: usize,
    /// Bounds `[lower, upper]` per variable.
    #[serde(with = "bounds_serde")]
    pub bounds: Vec<(f64, f64)>,
}

impl PartialEq for ProblemSignature {
    fn eq(&self, o: &Self) -> bool {
        self.n_var == o.n_var
            && self.n_obj == o.n_obj
            && self.n_constr == o.n_constr
            && self.bounds.len() == o.bounds.len()
            && self
                .bounds
                .iter()
                .zip(&o.bounds)
                .all(|(a, b)| a.0.to_bits() == b.0.to_bits() && a.1.to_bits() == b.1.to_bits())
    }
}

impl ProblemSignature {
    /// The signature of `problem`.
    pub fn of(problem: &dyn Problem) -> Self {
        ProblemSignature {
            n_var: problem.n_var(),
            n_obj: problem.n_obj(),
            n_constr: problem.n_constr(),
            bounds: problem.bounds().to_vec(),
        }
    }
}

mod bounds_serde {
    use crate::exact::Exact;
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(v: &[(f64, f64)], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|&(a, b)| (Exact(a), Exact(b))))
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(f64, f64)>, D::Error> {
        Ok(Vec::<(Exact, Exact)>::deserialize(d)?
            .into_iter()
            .map(|(a, b)| (a.0, b.0))
            .collect())
    }
}

/// The complete state of a run after a generation (module docs). Read its fields freely;
/// change them only if you know the run can still continue.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Format version ([`FORMAT`]).
    pub format: u32,
    /// The algorithm configuration.
    pub algorithm: Algorithm,
    /// The seed the run started from.
    pub seed: u64,
    /// The per-generation hypervolume setting.
    pub hypervolume: HypervolumeSetting,
    /// The problem's dimensions and bounds.
    pub problem: ProblemSignature,
    /// Generations completed (1 = the initial population).
    pub generation: u64,
    /// Candidates evaluated so far.
    pub evaluations: u64,
    /// The population after the last survival.
    pub population: Vec<Individual>,
    /// The generator, positioned after the last draw.
    pub rng: Rng,
    /// NSGA-III's normalisation memory (`None` for NSGA-II).
    pub nsga3_normalization: Option<HyperplaneNormalization>,
    /// The frozen hypervolume normalisation, once set.
    pub hv_normalization: Option<HvNormalization>,
    /// One row per generation so far.
    pub history: Vec<GenerationRecord>,
    /// Wall time of the run so far, s.
    #[serde(with = "crate::exact::scalar")]
    pub elapsed_s: f64,
}

impl Checkpoint {
    /// Serialise to JSON.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string(self)
    }

    /// Parse from JSON. A checkpoint of another [`FORMAT`] is an error that says so (the
    /// rest of it is not read).
    pub fn from_json(s: &str) -> Result<Self, serde_json::Error> {
        match format_of(s)? {
            FORMAT => serde_json::from_str(s),
            found => Err(serde::de::Error::custom(format_message(found))),
        }
    }

    /// Write atomically to `path`: a temporary file in the same directory, `fsync`, then
    /// `rename` over `path`.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), MogaError> {
        let path = path.as_ref();
        let json = self.to_json().map_err(|e| MogaError::Format {
            path: path.to_path_buf(),
            source: e,
        })?;
        write_atomic(path, json.as_bytes())
    }

    /// Read a checkpoint written by [`Self::save`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self, MogaError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| MogaError::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        let format_error = |e| MogaError::Format {
            path: path.to_path_buf(),
            source: e,
        };
        match format_of(&text).map_err(format_error)? {
            FORMAT => serde_json::from_str(&text).map_err(format_error),
            found => Err(MogaError::CheckpointFormat {
                path: path.to_path_buf(),
                found,
                message: format_message(found),
            }),
        }
    }
}

/// The `format` field of a checkpoint's JSON, read before (and without) the rest.
fn format_of(s: &str) -> Result<u32, serde_json::Error> {
    #[derive(Deserialize)]
    struct Header {
        format: u32,
    }
    serde_json::from_str::<Header>(s).map(|h| h.format)
}

fn format_message(found: u32) -> String {
    if found < FORMAT {
        format!(
            "checkpoint format {found} was written by an older version; this version reads \
             format {FORMAT} only (the generator's state is now stored explicitly), so the \
             run cannot be continued: start it again"
        )
    } else {
        format!(
            "checkpoint format {found} was written by a newer version; this version reads \
             format {FORMAT} only: continue the run with the version that wrote it"
        )
    }
}

/// Write `bytes` to `path` atomically: see [`write_atomic_with`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), MogaError> {
    write_atomic_with(path, |w| w.write_all(bytes)).map_err(|e| MogaError::Io {
        path: path.to_path_buf(),
        source: e,
    })
}

/// Write `path` atomically through `fill`, which streams into a buffered temporary file
/// of `tempfile` in the same directory: flushed to disk, then renamed over `path` (only
/// if everything was written), then a best-effort sync of the directory. A failure, an
/// unwinding panic or an early return removes the temporary file. The one atomic write
/// of ridelab (checkpoints here, every output file of the command line).
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let tmp = tempfile::Builder::new()
        .prefix(".ridelab-")
        .suffix(".tmp")
        .tempfile_in(&dir)?;
    let mut w = std::io::BufWriter::with_capacity(1 << 20, tmp);
    fill(&mut w)?;
    let tmp = w.into_inner().map_err(|e| e.into_error())?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    if let Ok(d) = std::fs::File::open(&dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// An [`Observer`] that saves a checkpoint to `path` every `every` generations
/// (`every = 1`: after each). The first error stops the run and is kept in
/// [`Self::error`].
#[derive(Debug)]
pub struct CheckpointWriter {
    /// Where to write.
    pub path: PathBuf,
    /// Save when `generation % every == 0` (values below 1 mean 1).
    pub every: u64,
    /// The first error met, if any.
    pub error: Option<MogaError>,
}

impl CheckpointWriter {
    /// Save to `path` after every generation.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        CheckpointWriter {
            path: path.into(),
            every: 1,
            error: None,
        }
    }
}

impl Observer for CheckpointWriter {
    fn on_generation(&mut self, view: &GenerationView<'_>) -> Flow {
        if view.generation().is_multiple_of(self.every.max(1)) {
            if let Err(e) = view.state().save(&self.path) {
                self.error = Some(e);
                return Flow::Stop;
            }
        }
        Flow::Continue
    }
}

/// An [`Observer`] that saves checkpoints on a background thread, so the run does not
/// wait for the disk (serialising, `fsync`, rename: about a millisecond each). It writes
/// at most once per `interval` (default [`Self::DEFAULT_INTERVAL`]) the state of the
/// first generation to end after a write falls due, and at the end the run's final
/// state ([`Observer::on_finish`]): a run of millisecond generations is not slowed down
/// by a disk write — nor by a copy of its state — per generation, and an interruption
/// loses at most `interval` of work (plus a generation). The file always holds a
/// complete checkpoint of some generation, and after [`Self::finish`] the run's final
/// one. The first error stops the run at the next generation and is returned by
/// [`Self::finish`].
pub struct BackgroundCheckpointWriter {
    latest: std::sync::Arc<(std::sync::Mutex<Pending>, std::sync::Condvar)>,
    thread: Option<std::thread::JoinHandle<()>>,
    interval: std::time::Duration,
    /// When the next generation's state is to be handed over.
    due: std::time::Instant,
}

#[derive(Default)]
struct Pending {
    next: Option<Checkpoint>,
    done: bool,
    error: Option<MogaError>,
}

impl BackgroundCheckpointWriter {
    /// The least time between two checkpoint writes: 1 s.
    pub const DEFAULT_INTERVAL: std::time::Duration = std::time::Duration::from_secs(1);

    /// Start the writer thread for `path`, writing at most once per
    /// [`Self::DEFAULT_INTERVAL`].
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self::with_interval(path, Self::DEFAULT_INTERVAL)
    }

    /// Start the writer thread for `path`, writing at most once per `interval` (the
    /// first time `interval` after the start; zero: whenever a generation ends).
    pub fn with_interval(path: impl Into<PathBuf>, interval: std::time::Duration) -> Self {
        let path = path.into();
        let latest = std::sync::Arc::new((
            std::sync::Mutex::new(Pending::default()),
            std::sync::Condvar::new(),
        ));
        let shared = latest.clone();
        // the observer hands a state over only when a write is due (and the final one):
        // the thread writes each as it comes, the newest if several wait
        let thread = std::thread::spawn(move || {
            let (lock, ready) = &*shared;
            loop {
                let job = {
                    let mut p = lock.lock().unwrap_or_else(|e| e.into_inner());
                    while p.next.is_none() && !p.done {
                        p = ready.wait(p).unwrap_or_else(|e| e.into_inner());
                    }
                    match p.next.take() {
                        Some(cp) => cp,
                        None => return, // done and nothing left
                    }
                };
                if let Err(e) = job.save(&path) {
                    let mut p = lock.lock().unwrap_or_else(|e| e.into_inner());
                    p.error.get_or_insert(e);
                }
            }
        });
        Self {
            latest,
            thread: Some(thread),
            interval,
            due: std::time::Instant::now() + interval,
        }
    }

    fn hand_over(&self, state: Checkpoint) {
        let (lock, ready) = &*self.latest;
        lock.lock().unwrap_or_else(|e| e.into_inner()).next = Some(state);
        ready.notify_one();
    }

    /// Wait until the last checkpoint handed over is on disk; the first error, if any.
    pub fn finish(mut self) -> Result<(), MogaError> {
        self.stop()
    }

    fn stop(&mut self) -> Result<(), MogaError> {
        {
            let (lock, ready) = &*self.latest;
            lock.lock().unwrap_or_else(|e| e.into_inner()).done = true;
            ready.notify_all();
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        let (lock, _) = &*self.latest;
        match lock.lock().unwrap_or_else(|e| e.into_inner()).error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

impl Drop for BackgroundCheckpointWriter {
    fn drop(&mut self) {
        let _ = self.stop();
    }
}

impl Observer for BackgroundCheckpointWriter {
    fn on_generation(&mut self, view: &GenerationView<'_>) -> Flow {
        let (lock, _) = &*self.latest;
        if lock
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .error
            .is_some()
        {
            return Flow::Stop;
        }
        let now = std::time::Instant::now();
        if now >= self.due {
            self.hand_over(view.checkpoint());
            self.due = now + self.interval;
        }
        Flow::Continue
    }
    fn on_finish(&mut self, state: &Checkpoint) {
        self.hand_over(state.clone());
    }
}
