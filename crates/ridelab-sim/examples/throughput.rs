//! Throughput of the paper scenario in simulated steps per second (run with --release).
//!
//! `cargo run --release -p ridelab-sim --example throughput`
use ridelab_control::lanes::SuperTwistingLanes;
use ridelab_control::{NominalModel, SuperTwisting};
use ridelab_model::road::Bump;
use ridelab_model::{ActuatorModel, Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::{
    CommandPath, FitnessBuffers, IndicatorLanes, IndicatorRecorder, Indicators, LinearFilter,
    LoopConfig, Sensors, Simulator, Trace, Velocity,
};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median over 7 repetitions of `reps` runs of `f`, in M steps/s.
fn measure(label: &str, steps_per_call: f64, reps: usize, mut f: impl FnMut() -> f64) {
    let mut rates = vec![];
    let mut sink = 0.0;
    for _ in 0..7 {
        let t = Instant::now();
        for _ in 0..reps {
            sink += f();
        }
        rates.push(steps_per_call * reps as f64 / t.elapsed().as_secs_f64() / 1e6);
    }
    println!(
        "{label:<46} {:>7.1} M steps/s   (checksum {sink:.3e})",
        median(rates)
    );
}

fn main() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let road = Road::Bump(Bump::paper());
    let dist = Disturbance::paper();
    let sim = Simulator::new(car, &road, &dist, 1e-3, 10.0).unwrap();
    let n = sim.samples() as f64;
    let c = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
    measure("scenario setup alone (Simulator::new)", n, 40, || {
        Simulator::new(car, &road, &dist, 1e-3, 10.0)
            .unwrap()
            .samples() as f64
    });
    measure("hosmc: setup + trace + indicators", n, 40, || {
        let s = Simulator::new(car, &road, &dist, 1e-3, 10.0).unwrap();
        Indicators::from_trace(&s.trace(&mut { c }).unwrap(), &car, None).rci
    });
    let mut tr = Trace::default();
    measure("hosmc: trace + indicators", n, 40, || {
        sim.run(&mut { c }, &mut tr).unwrap();
        Indicators::from_trace(&tr, &car, None).rci
    });
    let mut rec = IndicatorRecorder::new(&car);
    measure("hosmc: indicator recorder", n, 40, || {
        sim.run(&mut { c }, &mut rec).unwrap();
        rec.finish().rci
    });
    measure("hosmc: no recorder", n, 40, || {
        sim.run(&mut { c }, &mut ()).unwrap();
        0.0
    });
    fn lanes<const L: usize>(sim: &Simulator, c: SuperTwisting, car: &QuarterCar, tag: &str) {
        let n = sim.samples() as f64 * L as f64;
        let mut recs: [IndicatorRecorder; L] = std::array::from_fn(|_| IndicatorRecorder::new(car));
        measure(
            &format!("hosmc{tag}: {L} lanes of controllers + recorders"),
            n,
            10,
            || {
                sim.run_lanes(&mut [c; L], &mut recs);
                recs[0].finish().rci
            },
        );
        let mut soa = IndicatorLanes::<L>::new(car);
        let bank = SuperTwistingLanes::new(&[c; L]).unwrap();
        measure(
            &format!("hosmc{tag}: {L}-lane SoA bank + SoA indicators"),
            n,
            10,
            || {
                sim.run_lanes(&mut { bank }, &mut soa);
                soa.lane(0).rci
            },
        );
        let mut buffers = FitnessBuffers::<L>::default();
        measure(
            &format!("hosmc{tag}: {L}-lane SoA bank, fitness only"),
            n,
            10,
            || {
                let f = sim.fitness_lanes(&bank, &mut buffers).unwrap();
                f[0].map_or(f64::NAN, |f| f.psi1)
            },
        );
    }
    lanes::<4>(&sim, c, &car, "");
    lanes::<8>(&sim, c, &car, "");
    lanes::<16>(&sim, c, &car, "");
    lanes::<32>(&sim, c, &car, "");

    // The real loop (docs/model.md §8–§9): a first-order actuator (5 states), a 39 N force
    // limit, a one-sample delay, encoders quantised to 1/1024 m with differenced
    // velocities and 0.1 mm position noise.
    let real = LoopConfig {
        actuator: ActuatorModel::FirstOrder {
            time_constant: 0.005,
        },
        path: CommandPath::new(39.0, f64::INFINITY, 1).unwrap(),
        damper: None,
        sensing: None,
        sensors: Sensors::new(
            [1e-4, 0.0, 1e-4, 0.0],
            [1.0 / 1024.0, 0.0, 1.0 / 1024.0, 0.0],
            Velocity::Difference,
            1,
        )
        .unwrap(),
        comfort: None,
    };
    let rsim = Simulator::build(car, &road, &dist, 1e-3, 10.0, &real).unwrap();
    measure("real loop: setup alone", n, 40, || {
        Simulator::build(car, &road, &dist, 1e-3, 10.0, &real)
            .unwrap()
            .samples() as f64
    });
    let mut rrec = IndicatorRecorder::new(&car);
    measure("real loop hosmc: indicator recorder", n, 40, || {
        rsim.run(&mut { c }, &mut rrec).unwrap();
        rrec.finish().rci
    });
    lanes::<8>(&rsim, c, &car, " real loop");

    // The ISO 2631-1 filter (8 more states integrated exactly) on the ideal loop.
    let wk = LoopConfig {
        comfort: Some(LinearFilter::iso2631_wk()),
        ..Default::default()
    };
    let wsim = Simulator::build(car, &road, &dist, 1e-3, 10.0, &wk).unwrap();
    let mut wrec = IndicatorRecorder::new(&car).with_comfort(1e-3);
    measure("Wk filter hosmc: indicator recorder", n, 40, || {
        wsim.run(&mut { c }, &mut wrec).unwrap();
        wrec.finish().comfort.aw_rms
    });
}
