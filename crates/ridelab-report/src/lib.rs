//! Reports of ridelab: one builder for every command that writes one (`reproduce`,
//! `compare`, …).
//!
//! - [`document`]: a report as blocks — headings, paragraphs, lists, tables, figures,
//!   notes — written as `report.md` (figures as SVG files beside it) and as a
//!   self-contained `report.html` (the same SVG inline, no scripts, no network). The
//!   caller builds every sentence with a number from its data; the writers add none.
//! - [`plot`]: SVG figures on `plotters` — xy panels, bar panels, scatter matrices —
//!   with min/max-per-pixel-column decimation, steps for held signals, legends outside
//!   the data, hidden lines dashed and reported, and ticks at every decade of a log axis.
//! - [`format`](mod@format): numbers as the text writes them (significant digits,
//!   percentages; `ridelab_study::format`, re-exported).
//! - [`metrics`]: text widths without a font file, for boxes that hold their text.
//!
//! The reports of the studies, from their typed results (`ridelab_study`):
//! [`mod@compare`] and [`mod@reproduce`] (documents with figures), [`mod@frequency`]
//! (`frequency.svg`), [`mod@robustness`] (`robustness.svg`), [`run_figures`] (the figures
//! of one run, `simulate --plot`); [`common`] holds what they share.
//!
//! The crate does no I/O: [`Document::files`] gives the files to write, the figures are
//! returned as SVG text.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod common;
pub mod compare;
pub mod document;
pub mod frequency;
pub mod html;
pub mod metrics;
pub mod plot;
pub mod reproduce;
pub mod robustness;
pub mod run_figures;

pub use ridelab_study::format;

pub use document::{slug, Block, Document, Figure, Table};
pub use plot::{
    Axis, Bar, Cloud, Color, Mark, Note, Panel, Plot, PlotError, Rendered, Scale, ScatterMatrix,
    Series, Style,
};
