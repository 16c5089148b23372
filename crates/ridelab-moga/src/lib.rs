//! # ridelab-moga
//!
//! A problem-agnostic multi-objective genetic algorithm engine: NSGA-II and NSGA-III with
//! pymoo's operators and defaults, exact hypervolume, IGD/IGD+, decision making and the
//! ZDT/DTLZ benchmarks. It knows nothing about cars.
//!
//! Vocabulary (as pymoo): a [`Problem`] evaluates a **batch** of candidates to objectives
//! (minimised) and constraints (`g ≤ 0` feasible); an [`Algorithm`] ([`Nsga2`], [`Nsga3`])
//! is plain configuration; the [`Executor`] owns the loop, stops on a [`Termination`],
//! reports to an [`Observer`] and returns a [`RunResult`].
//!
//! Guarantees:
//! * **determinism** — one ChaCha8 generator ([`Rng`]) seeded from a `u64`, drawn only on
//!   the calling thread; results are bit-identical for any number of evaluation threads
//!   ([`Parallel`]) and independent of timing (except a `max_time` termination); and the
//!   same on every platform: the transcendental functions of the operators and benchmarks
//!   (`pow`, `exp`, `sin`, `cos`) come from `libm` (pure Rust), not from the platform's C
//!   library; `sqrt`, which IEEE 754 requires to be correctly rounded, is `f64::sqrt`; no
//!   `powi` (its rounding is unspecified) and no fused multiply-add;
//! * **resumption** — a [`Checkpoint`] after any generation (atomic [`Checkpoint::save`]);
//!   [`Executor::resume`] continues and ends bit-identical to the uninterrupted run;
//! * **robustness** — a candidate with any non-finite objective or constraint is infeasible
//!   (violation `+∞`), never an error.
//!
//! ## Example
//!
//! ```
//! use ridelab_moga::{problems::{Zdt, ZdtKind}, Algorithm, Executor, Parallel, Termination};
//!
//! // ZDT1 (30 variables, 2 objectives), evaluated on 2 threads.
//! let problem = Parallel::new(Zdt::new(ZdtKind::Zdt1), 2);
//! let result = Executor::new(&problem, Algorithm::nsga2()) // pop 100, SBX 15/0.9, PM 20
//!     .seed(1)
//!     .termination(Termination::generations(50))
//!     .run()
//!     .unwrap();
//!
//! assert_eq!(result.generations, 50);
//! assert_eq!(result.evaluations, 50 * 100);
//! // the feasible non-dominated set: decision variables, objectives, constraints
//! for member in &result.pareto {
//!     assert_eq!((member.x.len(), member.objectives.len()), (30, 2));
//! }
//! println!("stopped: {}", result.termination);
//! // one history row per generation, with the (normalised) hypervolume
//! let last = result.history.last().unwrap();
//! assert!(last.hypervolume.unwrap() > result.history[0].hypervolume.unwrap());
//! // the compromise member (docs/model.md §6)
//! let best = result.compromise().unwrap();
//! assert!(best.objectives[0] >= 0.0);
//!
//! // Continue the same run to 60 generations from its final state (or from a checkpoint
//! // file saved by `CheckpointWriter` / `Checkpoint::save` and read by `Checkpoint::load`).
//! let more = Executor::resume(&problem, result.checkpoint.clone()).unwrap()
//!     .termination(Termination::generations(60))
//!     .run()
//!     .unwrap();
//! assert_eq!(more.history.len(), 60);
//! ```
//!
//! ## Map
//!
//! | module | contents |
//! |---|---|
//! | [`problem`] | [`Problem`], [`ElementwiseProblem`], [`Parallel`], [`Evaluation`], violation |
//! | [`dominance`] | dominance, Deb's constraint-domination, fast non-dominated sort |
//! | [`operators`] | SBX crossover, polynomial mutation |
//! | [`nsga2`], [`nsga3`], [`refdirs`] | survival, crowding, tournaments, normalisation, niching, Das–Dennis |
//! | [`algorithm`] | [`Algorithm`], [`Nsga2`], [`Nsga3`], [`Individual`], mating |
//! | [`executor`] | [`Executor`], [`Termination`], [`Observer`], [`RunResult`], history |
//! | [`checkpoint`] | [`Checkpoint`], atomic writes, [`CheckpointWriter`] |
//! | [`hypervolume`](mod@hypervolume), [`indicators`] | exact hypervolume (WFG), IGD, IGD+ |
//! | [`decision`] | compromise, knee, pseudo-weights |
//! | [`problems`] | ZDT1–4, ZDT6, DTLZ1–4 with their Pareto fronts, lookup by name |

#![forbid(unsafe_code)]
#![warn(missing_docs)]
// Index loops over small matrices read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod algorithm;
pub mod checkpoint;
pub mod decision;
pub mod dominance;
mod error;
mod exact;
pub mod executor;
pub mod hypervolume;
pub mod indicators;
pub mod nsga2;
pub mod nsga3;
pub mod operators;
pub mod problem;
pub mod problems;
pub mod refdirs;
mod rng;

pub use algorithm::{Algorithm, Individual, Nsga2, Nsga3, RefDirs};
pub use checkpoint::{BackgroundCheckpointWriter, Checkpoint, CheckpointWriter};
pub use error::MogaError;
pub use executor::{
    Executor, Flow, GenerationRecord, GenerationView, HvNormalization, HvStall, HypervolumeSetting,
    Observer, RunResult, Termination, TerminationReason,
};
pub use hypervolume::{hypervolume, hypervolume_estimate, HypervolumeTerms};
pub use indicators::{igd, igd_plus};
pub use nsga2::{Nsga2Survival, Tournament};
pub use operators::{Pm, Sbx};
pub use problem::{BesideJob, ElementwiseProblem, Evaluation, Parallel, Problem};
pub use rng::{Rng, RngState};
