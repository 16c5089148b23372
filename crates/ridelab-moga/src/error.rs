//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong when configuring or running an optimisation.
///
/// A candidate whose evaluation yields a non-finite value is **not** an error: it is
/// infeasible (see [`crate::problem`]). Errors are reserved for configurations that cannot
/// run and for I/O of checkpoints.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MogaError {
    /// The problem's description is unusable (no variables, no objectives, bad bounds, …).
    #[error("invalid problem: {0}")]
    InvalidProblem(String),
    /// An algorithm or run option is out of range.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// NSGA-III needs at least one member per reference direction.
    #[error(
        "population size {pop_size} is smaller than the number of reference directions \
         ({n_ref_dirs}); use a population of at least {n_ref_dirs} \
         (Deb & Jain 2014 use the smallest multiple of 4 at or above it)"
    )]
    PopulationTooSmall {
        /// The requested population size.
        pop_size: usize,
        /// The number of reference directions.
        n_ref_dirs: usize,
    },
    /// The problem wrote a batch of the wrong shape.
    #[error(
        "evaluation of candidate {index} returned {got_obj} objectives and {got_constr} \
         constraints; the problem declares {n_obj} and {n_constr}"
    )]
    EvaluationShape {
        /// Index of the candidate in the batch.
        index: usize,
        /// Objectives returned.
        got_obj: usize,
        /// Constraints returned.
        got_constr: usize,
        /// Objectives declared by [`crate::Problem::n_obj`].
        n_obj: usize,
        /// Constraints declared by [`crate::Problem::n_constr`].
        n_constr: usize,
    },
    /// A checkpoint does not belong to this problem or algorithm.
    #[error("checkpoint does not match this run: {0}")]
    CheckpointMismatch(String),
    /// A checkpoint file of another layout version than [`crate::checkpoint::FORMAT`].
    #[error("{path}: {message}")]
    CheckpointFormat {
        /// The file concerned.
        path: PathBuf,
        /// The format it declares.
        found: u32,
        /// What that means (older or newer) and what to do.
        message: String,
    },
    /// A test problem name that [`crate::problems::by_name`] does not know.
    #[error("unknown test problem {0:?} (known: zdt1, zdt2, zdt3, zdt4, zdt6, dtlz1, dtlz2, dtlz3, dtlz4)")]
    UnknownProblem(String),
    /// Reading or writing a checkpoint failed.
    #[error("checkpoint I/O on {path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A checkpoint file could not be parsed or produced.
    #[error("checkpoint format in {path}: {source}")]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: serde_json::Error,
    },
}
