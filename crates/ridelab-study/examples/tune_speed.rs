//! Wall time of the paper's tuning budget (hosmc, NSGA-II, pop 100 × 100 generations) on
//! the embedded paper scenario, median of 5 runs, for 1 and 2 threads, and the share of
//! the time spent outside the simulations (the engine, its per-generation hypervolume).
//!
//! `cargo run --release -p ridelab-study --example tune_speed`
use ridelab_study::scenario::ControllerKind;
use ridelab_study::{tune, Scenario};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> anyhow::Result<()> {
    let scenario = Scenario::paper();
    for kind in [ControllerKind::Hosmc, ControllerKind::Smc] {
        for threads in [1, 2] {
            let (mut wall, mut outside) = (vec![], vec![]);
            let mut front = 0;
            for _ in 0..5 {
                let (_, r) = tune::tune_in_memory(&scenario, kind, "nsga2", None, 100, 1, threads)?;
                let (t, e) = (r.elapsed.as_secs_f64(), r.evaluation_time.as_secs_f64());
                wall.push(t);
                outside.push(t - e);
                front = r.pareto.len();
            }
            let (w, o) = (median(wall), median(outside));
            println!(
                "{:<5} threads {threads}: median {:.3} s, outside the simulations {:.3} s ({:.0} %), \
                 {:.0} M simulated steps/s, front {front}",
                kind.name(),
                w,
                o,
                100.0 * o / w,
                1e4 * 10_001.0 / (w - o) / 1e6
            );
        }
    }
    Ok(())
}
