//! A robustness study's per-plant set-up on one core: the simulator of the Quanser rig's
//! realistic loop with the ISO 2631 comfort filter (`scenarios/quanser-rig-uncertain.toml`'s
//! loop) built for 200 plants of different sprung mass and stiffness, its excitation
//! generated afresh (`Simulator::build`) and summed from one shared plan
//! (`Simulator::with_plan`), in µs per plant (the median of 9 rounds). A profiling aid
//! too (`perf record` it; an argument `build` or `plan` runs only that one):
//!
//!     cargo run --release -p ridelab-sim --example plant_setup
#[path = "../tests/common/quanser_rig.rs"]
mod rig;
use rig::quanser_rig;

use ridelab_model::road::Bump;
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::Simulator;

const PLANTS: usize = 200;

fn car(i: usize) -> QuarterCar {
    let f = i as f64 / PLANTS as f64;
    let mut p = QuarterCarParams::PAPER;
    p.sprung_mass *= 0.8 + 0.4 * f;
    p.suspension_stiffness *= 1.1 - 0.2 * f;
    QuarterCar::new(p).unwrap()
}

/// The median over 9 rounds of `PLANTS` calls of `build`, in µs per plant.
fn median(mut build: impl FnMut(usize) -> Simulator) -> f64 {
    let mut times = vec![];
    for _ in 0..9 {
        let t = std::time::Instant::now();
        for i in 0..PLANTS {
            std::hint::black_box(build(i));
        }
        times.push(t.elapsed().as_secs_f64() / PLANTS as f64 * 1e6);
    }
    times.sort_by(f64::total_cmp);
    times[4]
}

fn main() {
    let road = Road::Bump(Bump::paper());
    let dist = Disturbance::paper();
    let (ts, duration) = (1e-3, 10.0);
    let config = quanser_rig(true);
    let n = ridelab_sim::sample_count(duration, ts).unwrap();
    let plan = Simulator::plan(&road, &dist, ts, n).expect("owned signals");
    let only = std::env::args().nth(1).unwrap_or_default();
    if only.is_empty() || only == "build" {
        let us = median(|i| Simulator::build(car(i), &road, &dist, ts, duration, &config).unwrap());
        println!("generated excitation: {us:8.1} µs per plant");
    }
    if only.is_empty() || only == "plan" {
        let us = median(|i| Simulator::with_plan(car(i), &plan, &config).unwrap());
        println!("planned excitation:   {us:8.1} µs per plant");
    }
}
