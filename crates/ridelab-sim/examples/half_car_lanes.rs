//! State updates per second of the half car (docs/model.md §14) in the loop of any shape,
//! one thread, against the quarter car's tuning kernel — run with `--release`:
//!
//! `cargo run --release -p ridelab-sim --example half_car_lanes`
//!
//! A "state update" is one state component advanced one sample: a run of `n` samples of
//! a plant of `N` states is `N·n` of them (8 for the half car with ideal actuators, 4 for
//! the quarter car), so the figures compare work done on the plant, not samples. Every
//! case is 10 s at `Ts` = 1 ms (10 001 samples) with the super-twisting law per corner,
//! the median of 7 repetitions of at least 0.25 s of this thread's processor time each
//! (processor time, not wall time, so that other processes on a loaded machine do not
//! count).
//!
//! Cases: the scalar loop storing the trace (`MimoSimulator::run`); lanes of
//! `PerCorner<SuperTwistingLanes>` through their lane arrays (`run_lanes`) and packed
//! (`run_packed`), streaming to a recorder of the sums a tuning run needs (`Σy²` and
//! `max |y|` of every output row, `Σū²`, `Σu̇²` per command, `Σa_w²`, `Σa_w⁴`, `max |a_w|`
//! with the comfort filter) or to none; and the quarter car's tuning kernels, 16 lanes:
//! the fitness-only one (`Simulator::fitness_lanes`) and, for objectives that need the
//! comfort filter, the recording one with `IndicatorLanes` (`Simulator::run_lanes`).
#![allow(clippy::needless_range_loop)]

use std::time::Instant;

use ridelab_control::lanes::SuperTwistingLanes;
use ridelab_control::mimo::PerCorner;
use ridelab_control::{NominalModel, SuperTwisting};
use ridelab_model::road::Bump;
use ridelab_model::{ActuatorModel, Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::mimo::{MimoLaneRecorder, MimoLaneSample, MimoLayout, MimoSimulator};
use ridelab_sim::{
    CommandPath, FitnessBuffers, IndicatorLanes, LinearFilter, LoopConfig, Sensors, Simulator,
};

#[path = "../tests/common/half_car.rs"]
mod half_car;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// This thread's processor time (s): the first field of Linux's
/// `/proc/thread-self/schedstat` (ns on the processor), so that other processes on a
/// loaded machine do not count; the wall clock elsewhere.
fn cpu_seconds(wall: Instant) -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or_else(|| wall.elapsed().as_secs_f64(), |ns| ns * 1e-9)
}

/// Median over 7 repetitions of at least 0.25 s of processor time each (the time the
/// kernel accounts in whole scheduler ticks) of calls of `f`, in M state updates per
/// second of processor time.
fn measure(label: &str, updates_per_call: f64, mut f: impl FnMut() -> f64) -> f64 {
    let mut rates = vec![];
    let mut sink = 0.0;
    let wall = Instant::now();
    for _ in 0..7 {
        let t = cpu_seconds(wall);
        let mut calls = 0;
        while cpu_seconds(wall) - t < 0.25 {
            sink += f();
            calls += 1;
        }
        rates.push(updates_per_call * calls as f64 / (cpu_seconds(wall) - t) / 1e6);
    }
    let r = median(rates);
    println!("{label:<52} {r:>7.1} M state updates/s  (checksum {sink:.3e})");
    r
}

/// The running sums of a tuning run's indicators, per lane.
struct Sums<const L: usize> {
    rows: usize,
    /// The last run's sums, per lane (row sums, then commands, then comfort).
    last: Vec<[f64; L]>,
}

struct Run<const L: usize> {
    y2: Vec<[f64; L]>,
    ymax: Vec<[f64; L]>,
    u2: [[f64; L]; 2],
    udot2: [[f64; L]; 2],
    aw: [[f64; L]; 3],
}

impl<const N: usize, const L: usize> MimoLaneRecorder<N, 2, 8, L> for Sums<L> {
    type Run = Run<L>;
    fn start(&mut self, layout: &MimoLayout) -> Run<L> {
        self.rows = layout.outputs;
        Run {
            y2: vec![[0.0; L]; layout.outputs],
            ymax: vec![[0.0; L]; layout.outputs],
            u2: [[0.0; L]; 2],
            udot2: [[0.0; L]; 2],
            aw: [[0.0; L]; 3],
        }
    }
    #[inline(always)]
    fn record(&mut self, run: &mut Run<L>, s: &MimoLaneSample<'_, N, 2, 8, L>) {
        for ((y2, ymax), y) in run.y2.iter_mut().zip(&mut run.ymax).zip(s.y) {
            for l in 0..L {
                y2[l] += y[l] * y[l];
                let a = y[l].abs();
                ymax[l] = if a > ymax[l] { a } else { ymax[l] };
            }
        }
        for j in 0..2 {
            for l in 0..L {
                run.u2[j][l] += s.u[j][l] * s.u[j][l];
                run.udot2[j][l] += s.u_dot[j][l] * s.u_dot[j][l];
            }
        }
        if let Some(a) = s.a_w {
            for l in 0..L {
                let a2 = a[l] * a[l];
                run.aw[0][l] += a2;
                run.aw[1][l] += a2 * a2;
                let m = a[l].abs();
                run.aw[2][l] = if m > run.aw[2][l] { m } else { run.aw[2][l] };
            }
        }
    }
    fn finish(&mut self, run: Run<L>) {
        self.last = run.y2;
        self.last.extend(run.ymax);
        self.last.extend(run.u2);
        self.last.extend(run.udot2);
        self.last.extend(run.aw);
    }
}

/// Records nothing (what the loop costs alone).
struct Nothing;

impl<const N: usize, const L: usize> MimoLaneRecorder<N, 2, 8, L> for Nothing {
    type Run = ();
    fn start(&mut self, _: &MimoLayout) {}
    #[inline(always)]
    fn record(&mut self, _: &mut (), _: &MimoLaneSample<'_, N, 2, 8, L>) {}
    fn finish(&mut self, _: ()) {}
}

/// `L` super-twisting laws per corner, gains varied per lane.
fn bank<const L: usize>() -> PerCorner<SuperTwistingLanes<L>, 2> {
    let [mf, mr] = half_car::corner_models();
    let lanes = |m: NominalModel| {
        let c: [SuperTwisting; L] = core::array::from_fn(|l| {
            SuperTwisting::new(m, 10.0, 1.0 + 0.1 * l as f64, 5.0 + l as f64).unwrap()
        });
        SuperTwistingLanes::new(&c).unwrap()
    };
    PerCorner {
        corners: [lanes(mf), lanes(mr)],
    }
}

fn simulator(comfort: bool, n: usize) -> MimoSimulator<8, 2, 8> {
    half_car::simulator::<8>(
        ActuatorModel::Ideal,
        CommandPath::IDEAL,
        Sensors::IDEAL,
        comfort,
        1e-3,
        n,
    )
}

/// The lanes' cases for `L` lanes; the best figure of the sums recorder.
fn half_car_lanes<const L: usize>(comfort: bool, n: usize) -> f64 {
    let sim = simulator(comfort, n);
    let mut b = bank::<L>();
    let mut sums = Sums::<L> {
        rows: 0,
        last: vec![],
    };
    let updates = (8 * n * L) as f64;
    let mut best = measure(
        &format!("{L:>2} lanes, run_lanes, sums recorder"),
        updates,
        || {
            let r = sim.run_lanes(&mut b, &mut sums);
            assert!(r.iter().all(|r| r.is_ok()));
            sums.last[0][0] + sums.rows as f64
        },
    );
    if L.is_multiple_of(4) {
        best = best.max(measure(
            &format!("{L:>2} lanes, run_packed, sums recorder"),
            updates,
            || {
                let r = sim.run_packed(&b, &mut sums);
                assert!(r.iter().all(|r| r.is_ok()));
                sums.last[0][0] + sums.rows as f64
            },
        ));
        measure(
            &format!("{L:>2} lanes, run_packed, no recorder"),
            updates,
            || {
                let r = sim.run_packed(&b, &mut Nothing);
                r.iter().filter(|r| r.is_ok()).count() as f64
            },
        );
    }
    best
}

fn main() {
    let n = 10_001;
    let [q, q_comfort] = quarter(n);
    for comfort in [false, true] {
        println!(
            "half car, comfort filter {}:",
            if comfort { "on" } else { "off" }
        );
        let sim = simulator(comfort, n);
        let [mf, mr] = half_car::corner_models();
        let law = PerCorner {
            corners: [
                SuperTwisting::new(mf, 10.0, 1.43, 9.69).unwrap(),
                SuperTwisting::new(mr, 10.0, 1.43, 9.69).unwrap(),
            ],
        };
        measure(" 1 lane, run (the trace stored)", (8 * n) as f64, || {
            sim.run(&mut { law }).unwrap().y[0][n - 1]
        });
        half_car_lanes::<1>(comfort, n);
        half_car_lanes::<4>(comfort, n);
        let best = half_car_lanes::<8>(comfort, n).max(half_car_lanes::<16>(comfort, n));
        println!(
            "  the best with the sums recorder against the quarter car's tuning kernel{}: {:.2}",
            if comfort {
                " with the comfort filter"
            } else {
                ""
            },
            best / if comfort { q_comfort } else { q }
        );
    }
}

/// The quarter car's tuning kernels on 16 lanes: the fitness-only one (ψ1–ψ5, what its
/// tuning runs), and the recording one with its indicator recorder and the comfort
/// filter (what its tuning runs when an objective needs `a_w`).
fn quarter(n: usize) -> [f64; 2] {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let road = Road::Bump(Bump::paper());
    let d = Disturbance::paper();
    let quarter = Simulator::new(car, &road, &d, 1e-3, 10.0).unwrap();
    let c: [SuperTwisting; 16] = core::array::from_fn(|l| {
        SuperTwisting::new(
            NominalModel::PAPER,
            10.0,
            1.0 + 0.1 * l as f64,
            5.0 + l as f64,
        )
        .unwrap()
    });
    let b = SuperTwistingLanes::new(&c).unwrap();
    let mut buffers = FitnessBuffers::<16>::default();
    println!("quarter car:");
    let fitness = measure(
        "16 lanes, fitness-only kernel (tuning)",
        (4 * n * 16) as f64,
        || {
            let f = quarter.fitness_lanes(&b, &mut buffers).unwrap();
            f[0].unwrap().psi2
        },
    );
    let config = LoopConfig {
        comfort: Some(LinearFilter::iso2631_wk()),
        ..LoopConfig::default()
    };
    let with_filter = Simulator::build(car, &road, &d, 1e-3, 10.0, &config).unwrap();
    let mut rec = IndicatorLanes::<16>::new(&car).with_comfort(1e-3);
    let mut bank = b;
    let comfort = measure(
        "16 lanes, recording kernel, comfort filter (tuning)",
        (4 * n * 16) as f64,
        || {
            let r = with_filter.run_lanes(&mut bank, &mut rec);
            assert!(r.iter().all(|r| r.is_ok()));
            rec.lane(0).comfort.aw_rms
        },
    );
    [fitness, comfort]
}
