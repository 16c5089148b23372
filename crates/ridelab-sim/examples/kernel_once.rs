//! One variant of `benches/simulate.rs`, run a fixed number of times and nothing else:
//! for paired comparisons of two builds (`farm-bench`, A B A B, whole processes) and for
//! instruction counts (`valgrind --tool=callgrind`, which runs the AVX2 paths), where
//! criterion's medians on a noisy shared machine spread by 2× between runs.
//!
//!     cargo run --release -p ridelab-sim --example kernel_once -- VARIANT CONTROLLER [REPS]
//!
//! VARIANT: `trace` (a fresh `Trace` and `Indicators::from_trace`), `streaming`
//! (`IndicatorRecorder`), `no-recorder`, `lanes4` (four controllers, four recorders),
//! `soa8` (an 8-lane bank recorded by `IndicatorLanes<8>`), `fitness16` (the fitness-only
//! loop, 16 lanes); CONTROLLER: `passive`, `smc`, `hosmc` (the banks: `smc`, `hosmc`).
//! The scenario and gains are the bench's (the paper scenario, `α = 10`, SMC `k = 0.55`
//! with the sign, super-twisting `k1 = 1.43`, `k2 = 9.69`). REPS defaults to 100. Prints
//! a checksum of the results, the same for builds that compute the same bits.
use std::hint::black_box;

use ridelab_control::lanes::{SmcLanes, SuperTwistingLanes};
use ridelab_control::{AnyController, NominalModel, Passive, Smc, SuperTwisting, Switching};
use ridelab_model::road::Bump;
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::{FitnessBuffers, IndicatorLanes, IndicatorRecorder, Indicators, Simulator};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: kernel_once VARIANT CONTROLLER [REPS] \
                 (VARIANT: trace, streaming, no-recorder, lanes4, soa8, fitness16; \
                 CONTROLLER: passive, smc, hosmc)";
    let (Some(variant), Some(name)) = (args.first(), args.get(1)) else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    let reps: usize = match args.get(2).map(|r| r.parse()) {
        None => 100,
        Some(Ok(r)) => r,
        Some(Err(_)) => {
            eprintln!("REPS must be a whole number, not {:?}", args[2]);
            std::process::exit(2);
        }
    };
    let m = NominalModel::PAPER;
    let smc = Smc::new(m, 10.0, 0.55, Switching::Sign).unwrap();
    let sta = SuperTwisting::new(m, 10.0, 1.43, 9.69).unwrap();
    let ctrl = match name.as_str() {
        "passive" => AnyController::Passive(Passive),
        "smc" => AnyController::Smc(smc),
        "hosmc" => AnyController::SuperTwisting(sta),
        other => {
            eprintln!("unknown controller {other:?}; {usage}");
            std::process::exit(2);
        }
    };
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let sim = Simulator::new(
        car,
        &Road::Bump(Bump::paper()),
        &Disturbance::paper(),
        1e-3,
        10.0,
    )
    .unwrap();
    let bank_only = |what: &str| {
        if name == "passive" {
            eprintln!("{what} runs a bank of smc or hosmc lanes, not passive");
            std::process::exit(2);
        }
    };
    let mut sum = 0.0;
    match variant.as_str() {
        "trace" => {
            for _ in 0..reps {
                let tr = black_box(&sim).trace(&mut { ctrl }).unwrap();
                sum += Indicators::from_trace(&tr, sim.car(), None).rci;
            }
        }
        "streaming" => {
            let mut rec = IndicatorRecorder::new(&car);
            for _ in 0..reps {
                black_box(&sim).run(&mut { ctrl }, &mut rec).unwrap();
                sum += rec.finish().rci;
            }
        }
        "no-recorder" => {
            for _ in 0..reps {
                let mut c = ctrl;
                black_box(&sim).run(&mut c, &mut ()).unwrap();
                black_box(c);
            }
        }
        "lanes4" => {
            let mut recs: [IndicatorRecorder; 4] =
                std::array::from_fn(|_| IndicatorRecorder::new(&car));
            for _ in 0..reps {
                let r = black_box(&sim).run_lanes(&mut [ctrl; 4], &mut recs);
                assert!(r.iter().all(|r| r.is_ok()));
                sum += recs[3].finish().rci;
            }
        }
        "soa8" => {
            bank_only("soa8");
            let mut rec = IndicatorLanes::<8>::new(&car);
            for _ in 0..reps {
                let r = if name == "smc" {
                    black_box(&sim).run_lanes(&mut SmcLanes::new(&[smc; 8]).unwrap(), &mut rec)
                } else {
                    black_box(&sim)
                        .run_lanes(&mut SuperTwistingLanes::new(&[sta; 8]).unwrap(), &mut rec)
                };
                assert!(r.iter().all(|r| r.is_ok()));
                sum += rec.lane(7).rci;
            }
        }
        "fitness16" => {
            bank_only("fitness16");
            let mut buffers = FitnessBuffers::<16>::default();
            let (smc16, sta16) = (
                SmcLanes::new(&[smc; 16]).unwrap(),
                SuperTwistingLanes::new(&[sta; 16]).unwrap(),
            );
            for _ in 0..reps {
                let f = if name == "smc" {
                    black_box(&sim).fitness_lanes(&smc16, &mut buffers)
                } else {
                    black_box(&sim).fitness_lanes(&sta16, &mut buffers)
                };
                let f = f.unwrap()[15].unwrap();
                sum += f.psi1 + f.psi2 + f.psi4 + f.psi5;
            }
        }
        other => {
            eprintln!("unknown variant {other:?}; {usage}");
            std::process::exit(2);
        }
    }
    println!("{variant} {name} x{reps}: checksum {sum:.17e}");
}
