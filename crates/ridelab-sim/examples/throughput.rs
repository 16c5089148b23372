//! Quick throughput figures of the paper scenario (run with --release).
use ridelab_control::{NominalModel, SuperTwisting};
use ridelab_model::road::Bump;
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::{IndicatorRecorder, Indicators, Simulator, Trace};
use std::time::Instant;

fn main() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let t = Instant::now();
    let sim = Simulator::new(
        car,
        &Road::Bump(Bump::paper()),
        &Disturbance::paper(),
        1e-3,
        10.0,
    )
    .unwrap();
    println!("setup: {:?}", t.elapsed());
    let c = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
    let reps = 2000;
    let steps = reps as f64 * 10001.0;
    let mut tr = Trace::default();
    let t = Instant::now();
    let mut acc = 0.0;
    for _ in 0..reps {
        sim.run(&mut { c }, &mut tr).unwrap();
        acc += Indicators::from_trace(&tr, &car).rci;
    }
    println!(
        "trace+from_trace: {:.1} M steps/s ({acc})",
        steps / t.elapsed().as_secs_f64() / 1e6
    );
    let mut rec = IndicatorRecorder::new(&car);
    let t = Instant::now();
    for _ in 0..reps {
        sim.run(&mut { c }, &mut rec).unwrap();
        acc += rec.finish().rci;
    }
    println!(
        "indicator recorder: {:.1} M steps/s ({acc})",
        steps / t.elapsed().as_secs_f64() / 1e6
    );
    let t = Instant::now();
    for _ in 0..reps {
        sim.run(&mut { c }, &mut ()).unwrap();
    }
    println!(
        "no recorder: {:.1} M steps/s",
        steps / t.elapsed().as_secs_f64() / 1e6
    );
    fn lanes<const L: usize>(sim: &Simulator, c: SuperTwisting, car: &QuarterCar, reps: usize) {
        let mut recs: [IndicatorRecorder; L] = std::array::from_fn(|_| IndicatorRecorder::new(car));
        let t = Instant::now();
        let mut acc = 0.0;
        for _ in 0..reps / L {
            let mut cs = [c; L];
            let r = sim.run_lanes(&mut cs, &mut recs);
            assert!(r.iter().all(|r| r.is_ok()));
            acc += recs[0].finish().rci;
        }
        let steps = (reps / L * L) as f64 * 10001.0;
        println!(
            "{L} lanes + indicator recorder: {:.1} M steps/s ({acc})",
            steps / t.elapsed().as_secs_f64() / 1e6
        );
    }
    lanes::<2>(&sim, c, &car, reps);
    lanes::<4>(&sim, c, &car, reps);
    lanes::<8>(&sim, c, &car, reps);
}
