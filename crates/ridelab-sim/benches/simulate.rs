//! One paper-scenario simulation per controller, in simulated steps per second.
//!
//! The paper scenario (docs/model.md §2): the default bump (2 cm, from 1 s, 0.25 s long), 10 s at
//! `Ts = 1 ms` (10 001 samples), the 1 N, 1 Hz disturbance, the paper's car. Controllers:
//! passive, SMC (`k = 0.55`, sign), super-twisting (`k1 = 1.43`, `k2 = 9.69`), all with
//! `α = 10`. Three variants:
//!
//! - `setup+trace+indicators`: `Simulator::new` (discretisation and the road/disturbance
//!   integration), the run recorded into a `Trace`, and `Indicators::from_trace`;
//! - `trace+indicators`: the same on a pre-built `Simulator`;
//! - `no-recorder`: a pre-built `Simulator` and the no-op recorder `()` (no indicators);
//! - `reused-trace+indicators` (diagnostic): like `trace+indicators`, but recording into
//!   one `Trace` kept across iterations (its columns keep their capacity), which shows
//!   the cost of allocating and page-faulting a fresh 1.1 MB trace per run;
//! - `streaming-indicators`: a pre-built `Simulator` and one `IndicatorRecorder` kept
//!   across runs (the indicators computed as the run goes, no trace): what tuning uses;
//! - `lanes4-streaming-indicators`: four copies of the controller in lockstep with
//!   `Simulator::run_lanes` (throughput counts the 4 × n steps);
//! - `soa8-bank` (smc, hosmc): eight controllers in a structure-of-arrays bank
//!   (`SmcLanes`, `SuperTwistingLanes`) recorded by `IndicatorLanes<8>` — the tuning
//!   recording path, vectorised (AVX-512 or AVX2 where the processor has them);
//! - `fitness16` (smc, hosmc): sixteen controllers in `Simulator::fitness_lanes`, the
//!   fitness-only loop a tuning run uses (ψ1–ψ5 only; throughput counts 16 × n steps).
//!
//! Throughput is reported per sample (`Throughput::Elements(n)`), i.e. simulated steps
//! per second. Run with `cargo bench -p ridelab-sim`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use ridelab_control::lanes::{SmcLanes, SuperTwistingLanes};
use ridelab_control::{AnyController, NominalModel, Passive, Smc, SuperTwisting, Switching};
use ridelab_model::road::Bump;
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::{
    FitnessBuffers, IndicatorLanes, IndicatorRecorder, Indicators, Simulator, Trace,
};

const TS: f64 = 1e-3;
const DURATION: f64 = 10.0;
const ALPHA: f64 = 10.0;

fn controllers() -> [(&'static str, AnyController); 3] {
    let m = NominalModel::PAPER;
    [
        ("passive", AnyController::Passive(Passive)),
        (
            "smc",
            AnyController::Smc(Smc::new(m, ALPHA, 0.55, Switching::Sign).unwrap()),
        ),
        (
            "hosmc",
            AnyController::SuperTwisting(SuperTwisting::new(m, ALPHA, 1.43, 9.69).unwrap()),
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let road = Road::Bump(Bump::paper());
    let dist = Disturbance::paper();
    let sim = Simulator::new(car, &road, &dist, TS, DURATION).unwrap();
    let n = sim.samples() as u64;

    let mut g = c.benchmark_group("paper_scenario");
    g.throughput(Throughput::Elements(n));
    g.sample_size(20);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(2));

    for (name, ctrl) in controllers() {
        // The generic run is monomorphised per concrete controller type in real use;
        // `AnyController` dispatches by `match`, which is what the CLI and tuner run.
        g.bench_with_input(
            BenchmarkId::new("setup+trace+indicators", name),
            &ctrl,
            |b, ctrl| {
                b.iter(|| {
                    let sim = Simulator::new(car, black_box(&road), &dist, TS, DURATION).unwrap();
                    let mut c = *ctrl;
                    let tr = sim.trace(&mut c).unwrap();
                    black_box(Indicators::from_trace(&tr, sim.car(), None))
                })
            },
        );
        g.bench_with_input(
            BenchmarkId::new("trace+indicators", name),
            &ctrl,
            |b, ctrl| {
                b.iter(|| {
                    let mut c = *ctrl;
                    let tr: Trace = black_box(&sim).trace(&mut c).unwrap();
                    black_box(Indicators::from_trace(&tr, sim.car(), None))
                })
            },
        );
        let mut kept = Trace::default();
        g.bench_with_input(
            BenchmarkId::new("reused-trace+indicators", name),
            &ctrl,
            |b, ctrl| {
                b.iter(|| {
                    let mut c = *ctrl;
                    black_box(&sim).run(&mut c, &mut kept).unwrap();
                    black_box(Indicators::from_trace(&kept, sim.car(), None))
                })
            },
        );
        let mut rec = IndicatorRecorder::new(&car);
        g.bench_with_input(
            BenchmarkId::new("streaming-indicators", name),
            &ctrl,
            |b, ctrl| {
                b.iter(|| {
                    let mut c = *ctrl;
                    black_box(&sim).run(&mut c, &mut rec).unwrap();
                    black_box(rec.finish())
                })
            },
        );
        g.bench_with_input(BenchmarkId::new("no-recorder", name), &ctrl, |b, ctrl| {
            b.iter(|| {
                let mut c = *ctrl;
                black_box(&sim).run(&mut c, &mut ()).unwrap();
                black_box(c)
            })
        });
    }
    g.finish();

    const LANES: usize = 4;
    let mut g = c.benchmark_group("paper_scenario_lanes");
    g.throughput(Throughput::Elements(LANES as u64 * n));
    g.sample_size(20);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(2));
    for (name, ctrl) in controllers() {
        let mut recs: [IndicatorRecorder; LANES] =
            std::array::from_fn(|_| IndicatorRecorder::new(&car));
        g.bench_with_input(
            BenchmarkId::new("lanes4-streaming-indicators", name),
            &ctrl,
            |b, ctrl| {
                b.iter(|| {
                    let mut cs = [*ctrl; LANES];
                    let r = black_box(&sim).run_lanes(&mut cs, &mut recs);
                    assert!(r.iter().all(|r| r.is_ok()));
                    black_box(recs[LANES - 1].finish())
                })
            },
        );
    }
    g.finish();

    let mut g = c.benchmark_group("paper_scenario_soa");
    g.throughput(Throughput::Elements(8 * n));
    g.sample_size(20);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(2));
    let m = NominalModel::PAPER;
    let mut rec = IndicatorLanes::<8>::new(&car);
    let smc = SmcLanes::new(&[Smc::new(m, ALPHA, 0.55, Switching::Sign).unwrap(); 8]).unwrap();
    g.bench_function(BenchmarkId::new("soa8-bank", "smc"), |b| {
        b.iter(|| {
            let r = black_box(&sim).run_lanes(&mut { smc }, &mut rec);
            assert!(r.iter().all(|r| r.is_ok()));
            black_box(rec.lane(7))
        })
    });
    let sta =
        SuperTwistingLanes::new(&[SuperTwisting::new(m, ALPHA, 1.43, 9.69).unwrap(); 8]).unwrap();
    g.bench_function(BenchmarkId::new("soa8-bank", "hosmc"), |b| {
        b.iter(|| {
            let r = black_box(&sim).run_lanes(&mut { sta }, &mut rec);
            assert!(r.iter().all(|r| r.is_ok()));
            black_box(rec.lane(7))
        })
    });
    g.finish();

    let mut g = c.benchmark_group("paper_scenario_fitness");
    g.throughput(Throughput::Elements(16 * n));
    g.sample_size(20);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(2));
    let mut buffers = FitnessBuffers::<16>::default();
    let smc16 = SmcLanes::new(&[Smc::new(m, ALPHA, 0.55, Switching::Sign).unwrap(); 16]).unwrap();
    g.bench_function(BenchmarkId::new("fitness16", "smc"), |b| {
        b.iter(|| black_box(black_box(&sim).fitness_lanes(&smc16, &mut buffers)))
    });
    let sta16 =
        SuperTwistingLanes::new(&[SuperTwisting::new(m, ALPHA, 1.43, 9.69).unwrap(); 16]).unwrap();
    g.bench_function(BenchmarkId::new("fitness16", "hosmc"), |b| {
        b.iter(|| black_box(black_box(&sim).fitness_lanes(&sta16, &mut buffers)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
