//! ridelab: design and tune active suspension controllers.
//!
//! The glue between the crates: scenario files ([`scenario`]), output files
//! ([`output`]) and the commands of the `ridelab` binary ([`simulate`]).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod compare;
pub mod frequency;
pub mod output;
pub mod plot;
pub mod progress;
pub mod report;
pub mod reproduce;
pub mod robustness;
pub mod scenario;
pub mod simulate;
pub mod tune;
pub mod warnings;
mod workers;

pub use scenario::{InputError, Scenario};
