//! The report of `ridelab reproduce` ([`ridelab_study::reproduce`]): the paper's Table 1
//! and figures remade beside its claims, with the sampling, seed and rig studies, as a
//! [`Document`] with its figures.

mod figures;
mod text;

use std::time::Instant;

use ridelab_study::reproduce::Study;

pub use figures::{color_of, PSI_NAMES};
pub use text::{crossings, disturbance_text, log_slope, road_text};

use crate::Document;

/// Build the figures (timed into `study.timings.figures`) and the document.
pub fn render(study: &mut Study) -> anyhow::Result<Document> {
    let t0 = Instant::now();
    let figures = figures::all(study)?;
    let dt = t0.elapsed().as_secs_f64();
    study.timings.figures = dt;
    study.timings.total += dt;
    let mut doc = Document::new();
    for f in figures {
        doc.add_figure(f);
    }
    text::document(study, &mut doc);
    Ok(doc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ridelab_study::reproduce::{SampledRun, SamplingRow};

    #[test]
    fn slope_and_crossings() {
        let p: Vec<(f64, f64)> = [1e-3, 1e-2, 1e-1]
            .iter()
            .map(|&x: &f64| (x, 2.0 / x))
            .collect();
        assert!((log_slope(&p) + 1.0).abs() < 1e-12);
        let run = SampledRun {
            ci: 1.0,
            rci: 0.0,
            cei: 0.0,
        };
        let row = |ts: f64, ci_hosmc: f64| SamplingRow {
            sample_time: ts,
            smc_paper: run,
            hosmc_paper: SampledRun {
                ci: ci_hosmc,
                ..run
            },
            smc_tuned: run,
            hosmc_tuned: run,
        };
        // reduction 0.9 at 1 ms, 0.5 at 10 ms: 0.64 is crossed at 10^(−3 + 0.26/0.4)
        let rows = [row(1e-3, 0.1), row(1e-2, 0.5)];
        let c = crossings(&rows, |r| 1.0 - r.ratio_paper(), 0.64);
        assert_eq!(c.len(), 1);
        assert!((c[0].log10() - (-3.0 + 0.26 / 0.4)).abs() < 1e-12, "{c:?}");
        assert!(crossings(&rows, |r| 1.0 - r.ratio_paper(), 0.95).is_empty());
    }
}
