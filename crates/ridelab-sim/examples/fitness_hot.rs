//! The fitness-only loop (`Simulator::fitness_lanes`) of the paper scenario on one core,
//! banks of 8 and 16 super-twisting lanes: the median of 9 × 100 runs, in lane-steps per
//! second; `DUR` (s) shortens the run. A profiling aid (`perf record` it):
//!
//!     cargo run --release -p ridelab-sim --example fitness_hot -- [8|16]
use ridelab_control::lanes::SuperTwistingLanes;
use ridelab_control::{NominalModel, SuperTwisting};
use ridelab_model::road::Bump;
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::{FitnessBuffers, Simulator};

fn rate<const L: usize>(sim: &Simulator, c: SuperTwisting) -> (f64, f64) {
    let bank = SuperTwistingLanes::<L>::new(&[c; L]).unwrap();
    let mut b = FitnessBuffers::default();
    let mut rates = vec![];
    let mut s = 0.0;
    for _ in 0..9 {
        let t = std::time::Instant::now();
        for _ in 0..100 {
            let f = sim.fitness_lanes(&bank, &mut b).unwrap()[0].unwrap();
            s = f.psi1 + f.psi4 + f.psi5;
        }
        rates.push(L as f64 * 100.0 * sim.samples() as f64 / t.elapsed().as_secs_f64() / 1e6);
    }
    rates.sort_by(f64::total_cmp);
    (rates[4], s)
}

fn main() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let sim = Simulator::new(
        car,
        &Road::Bump(Bump::paper()),
        &Disturbance::paper(),
        1e-3,
        std::env::var("DUR").map_or(10.0, |v| v.parse().unwrap()),
    )
    .unwrap();
    let c = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
    let which = std::env::args().nth(1).unwrap_or_default();
    for (l, (r, s)) in [
        (
            8,
            if which != "16" {
                rate::<8>(&sim, c)
            } else {
                (0.0, 0.0)
            },
        ),
        (
            16,
            if which != "8" {
                rate::<16>(&sim, c)
            } else {
                (0.0, 0.0)
            },
        ),
    ] {
        println!("{l} lanes: {r:.1} M lane-steps/s (check {s:.17e})");
    }
}
