//! State updates per second of one closed-loop run, single-threaded, median of 21 runs:
//! the half car in the loop of any shape (`ridelab_sim::mimo`, scalar: 8 states, 2
//! commands, 8 measured signals, every sample recorded) and the quarter car's own
//! one-lane kernel (4 states, the trace recorded), both on the paper's bump for 10 s at
//! `Ts` = 1 ms with the super-twisting law, without and with the ISO 2631 filter.
//!
//! `cargo run --release -p ridelab-study --example half_car_speed`
use std::time::Instant;

use ridelab_model::road::Bump;
use ridelab_model::{ActuatorModel, Disturbance, HalfCarParams, Road};
use ridelab_sim::{CommandPath, Sensors};
use ridelab_study::half_car::{self, HalfCarSetup};
use ridelab_study::scenario::{ControllerSpec, HosmcSpec};
use ridelab_study::Scenario;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> anyhow::Result<()> {
    let n = 10_001;
    let spec = ControllerSpec::Hosmc(HosmcSpec {
        alpha: 10.0,
        k1: 1.43,
        k2: 9.69,
        ..HosmcSpec::default()
    });
    let road = Road::Bump(Bump::paper());
    let d = Disturbance::paper();
    let setup = HalfCarSetup {
        car: HalfCarParams::DEFAULT,
        nominal: HalfCarParams::DEFAULT,
        actuator: ActuatorModel::Ideal,
        path: CommandPath::IDEAL,
        sensors: Sensors::default(),
        speed: 20.0,
        q_pitch_acceleration: 1.0,
        sample_time: 1e-3,
        samples: n,
    };
    let paper = Scenario::paper();
    for comfort in [false, true] {
        let mut half = Vec::new();
        let mut quarter = Vec::new();
        let sim = paper.simulator_with(comfort)?;
        for _ in 0..21 {
            let t = Instant::now();
            let run = half_car::run(&setup, &road, &d, &spec, comfort)?;
            half.push(t.elapsed().as_secs_f64());
            assert_eq!(run.trace.t.len(), n);
            let t = Instant::now();
            let mut c = paper.build_controller(&spec)?;
            let tr = sim.trace(&mut c)?;
            quarter.push(t.elapsed().as_secs_f64());
            assert_eq!(tr.t.len(), n);
        }
        let (h, q) = (median(half), median(quarter));
        println!(
            "comfort filter {}: half car {:.3} ms a run ({:.1} M state updates/s, set-up included), quarter car {:.3} ms ({:.1} M/s, set-up excluded); ratio of time per state update (8 against 4 states) {:.2}",
            if comfort { "on " } else { "off" },
            h * 1e3,
            8.0 * n as f64 / h / 1e6,
            q * 1e3,
            4.0 * n as f64 / q / 1e6,
            (h / 8.0) / (q / 4.0)
        );
    }
    Ok(())
}
