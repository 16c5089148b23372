//! The fitness-only loop on one core, a bank of 16 super-twisting lanes, in lane-steps
//! per second (the median of 9 × 20 runs of 10 s at 1 ms): the paper's ideal loop
//! (`fitness_lanes`), then the Quanser rig's realistic loop (a 5 ms actuator lag with a
//! 39 N limit and one sample of delay, 0.94 mm encoders with differenced velocities:
//! `scenarios/quanser-rig-uncertain.toml`'s loop) for every indicator
//! (`indicator_lanes`) without and with the ISO 2631 comfort filter. The ratios of the
//! last two to the first are what real-loop tuning costs against the paper's. A
//! profiling aid (`perf record` it; an argument `ideal`, `real` or `comfort` runs only
//! that one):
//!
//!     cargo run --release -p ridelab-sim --example real_hot
#[path = "../tests/common/quanser_rig.rs"]
mod rig;
use rig::quanser_rig;

use ridelab_control::lanes::SuperTwistingLanes;
use ridelab_control::{NominalModel, SuperTwisting};
use ridelab_model::road::Bump;
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::{FitnessBuffers, LoopConfig, Simulator};

const L: usize = 16;

/// The median over 9 rounds of 20 calls of `run` (each returning the lane-steps it
/// did), in M lane-steps/s.
fn median(mut run: impl FnMut() -> f64) -> f64 {
    let mut rates = vec![];
    for _ in 0..9 {
        let t = std::time::Instant::now();
        let steps: f64 = (0..20).map(|_| run()).sum();
        rates.push(steps / t.elapsed().as_secs_f64() / 1e6);
    }
    rates.sort_by(f64::total_cmp);
    rates[4]
}

fn main() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let road = Road::Bump(Bump::paper());
    let build = |config: &LoopConfig| {
        Simulator::build(car, &road, &Disturbance::paper(), 1e-3, 10.0, config).unwrap()
    };
    let c = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
    let bank = SuperTwistingLanes::<L>::new(&[c; L]).unwrap();
    let mut buffers = FitnessBuffers::default();
    let only = std::env::args().nth(1).unwrap_or_default();
    let mut ideal_rate = None;
    for (name, config) in [
        ("ideal", LoopConfig::default()),
        ("real", quanser_rig(false)),
        ("comfort", quanser_rig(true)),
    ] {
        if !only.is_empty() && only != name {
            continue;
        }
        let sim = build(&config);
        let steps = (L * sim.samples()) as f64;
        let rate = median(|| {
            let ok = if name == "ideal" {
                sim.fitness_lanes(&bank, &mut buffers).unwrap()[0].is_some()
            } else {
                let i = sim.indicator_lanes(&bank, &mut buffers).unwrap()[0];
                i.is_some_and(|i| i.rhi.is_finite())
            };
            assert!(ok, "{name}: a stable lane");
            steps
        });
        let ratio = ideal_rate.map_or(String::new(), |r: f64| {
            format!(" ({:.3} of the ideal loop's)", rate / r)
        });
        ideal_rate = ideal_rate.or((name == "ideal").then_some(rate));
        println!("{name:>8}: {rate:.1} M lane-steps/s{ratio}");
    }
}
