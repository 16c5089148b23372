//! The report of `ridelab compare` ([`ridelab_study::compare`]): the answer to "which
//! controller for this car, and how sure", as a [`Document`] with its figures.

mod figures;
mod text;

use std::time::Instant;

use ridelab_study::compare::Study;

pub use figures::{color_of, event_window};
pub use text::objective_name;

use crate::Document;

/// Build the figures (timed into `study.timings.figures`) and the document.
pub fn render(study: &mut Study) -> anyhow::Result<Document> {
    let t0 = Instant::now();
    let figures = figures::all(study)?;
    study.timings.figures = t0.elapsed().as_secs_f64();
    study.timings.total += study.timings.figures;
    let mut doc = Document::new();
    for f in figures {
        doc.add_figure(f);
    }
    text::document(study, &mut doc);
    Ok(doc)
}
