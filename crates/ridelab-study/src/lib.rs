//! The studies of ridelab as a library: scenarios ([`scenario`]), one simulation
//! ([`simulate`]), tuning ([`tune`]), frequency responses ([`frequency`]), robustness
//! over drawn plants ([`robustness`]), the comparison of controllers ([`compare`]) and
//! the paper's study ([`reproduce`]) — functions of typed inputs that return typed
//! results.
//!
//! The library prints nothing, exits nothing and knows no terminal: long studies report
//! through a [`Progress`] observer (`&()` is the silent one), errors are values
//! ([`InputError`] for what the user gave, [`anyhow::Error`] chains for the rest). The
//! `ridelab` binary and the Python package are front doors over it; the reports' text and
//! figures are drawn by `ridelab-report` from these results.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod compare;
pub mod export;
pub mod format;
pub mod frequency;
pub mod half_car;
pub mod labels;
pub mod output;
pub mod plausibility;
pub mod progress;
pub mod reproduce;
pub mod robustness;
pub mod scenario;
pub mod simulate;
pub mod table;
#[cfg(test)]
mod test_support;
pub mod tune;
pub mod units;
pub mod warnings;
mod workers;

pub use progress::Progress;
pub use scenario::{InputError, Scenario};
