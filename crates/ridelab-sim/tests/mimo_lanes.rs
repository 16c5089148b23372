//! The lane banks of the loop of any shape give, lane by lane, bit for bit what the
//! scalar loop gives (`MimoSimulator::run_lanes` against `MimoSimulator::run`), on the
//! half car (docs/model.md §14): every controller kind per corner and the state feedback,
//! ideal and noisy, quantised and differenced sensors, ideal and first-order actuators,
//! limits and delay, the comfort filter, lanes with different gains, diverging lanes.
//! Traces are compared through `to_bits` (a `−0` against a `+0` would fail).

use ridelab_control::lanes::{SkyhookLanes, SmcLanes, SuperTwistingLanes};
use ridelab_control::mimo::{
    MultiController, MultiLanes, PackedMultiLanes, PerCorner, StateFeedback, StateFeedbackLanes,
};
use ridelab_control::{Passive, Skyhook, Smc, SuperTwisting, Switching};
use ridelab_design::{half_car_gain, HalfCarLqrWeights};
use ridelab_model::{ActuatorModel, HalfCarParams};
use ridelab_sim::mimo::{MimoSimulator, MimoTrace};
use ridelab_sim::{CommandPath, Sensors, Velocity};

#[path = "common/half_car.rs"]
mod half_car;
use half_car::{corner_models, recovery};

/// The half car's simulator for the tests' `Ts` and samples.
fn simulator<const N: usize>(
    actuator: ActuatorModel,
    path: CommandPath,
    sensors: Sensors<8>,
    comfort: bool,
) -> MimoSimulator<N, 2, 8> {
    half_car::simulator::<N>(actuator, path, sensors, comfort, TS, SAMPLES)
}

const TS: f64 = 1e-3;
const SAMPLES: usize = 801;

/// The loops the tests run: (actuator, path, sensors, comfort).
fn loops() -> Vec<(ActuatorModel, CommandPath, Sensors<8>, bool)> {
    let noisy = Sensors {
        noise: [1e-4, 2e-3, 1e-4, 5e-3, 2e-4, 1e-3, 0.0, 4e-3],
        quantization: [1e-4, 0.0, 5e-5, 1e-3, 0.0, 2e-3, 1e-4, 0.0],
        velocity: Velocity::Measured,
        seed: 7,
    };
    let encoders = Sensors {
        noise: [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 2e-5, 0.0],
        quantization: [1.0 / 4096.0, 0.0, 1e-5, 0.0, 1.0 / 4096.0, 0.0, 0.0, 0.0],
        velocity: Velocity::Difference,
        seed: 3,
    };
    let lag = ActuatorModel::FirstOrder {
        time_constant: 0.01,
    };
    let limits = CommandPath::new(600.0, 3e4, 2).unwrap();
    vec![
        (
            ActuatorModel::Ideal,
            CommandPath::IDEAL,
            Sensors::IDEAL,
            false,
        ),
        (ActuatorModel::Ideal, CommandPath::IDEAL, noisy, true),
        (lag, limits, encoders, true),
        (lag, CommandPath::IDEAL, Sensors::IDEAL, false),
        (ActuatorModel::Ideal, limits, noisy, false),
    ]
}

/// Bit for bit equality of two traces, column by column.
fn assert_same(a: &MimoTrace, b: &MimoTrace, what: &str) {
    let bits = |v: &Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let cols = |t: &MimoTrace| {
        let mut c: Vec<Vec<u64>> = vec![bits(&t.t), bits(&t.a_w)];
        for group in [&t.x, &t.w, &t.u, &t.u_cmd, &t.y, &t.meas] {
            c.push(vec![group.len() as u64]);
            c.extend(group.iter().map(bits));
        }
        c
    };
    let (ca, cb) = (cols(a), cols(b));
    assert_eq!(ca.len(), cb.len(), "{what}");
    for (i, (x, y)) in ca.iter().zip(&cb).enumerate() {
        assert!(x == y, "{what}: column {i} differs");
    }
}

/// Every lane of `bank` against `run` of its scalar `laws`, on every loop of [`loops`].
fn check<B, C, const L: usize>(bank: impl Fn() -> B, laws: [C; L], what: &str)
where
    B: MultiLanes<8, 2, L>,
    C: MultiController<8, 2> + Clone,
{
    let mut finished = 0;
    for (actuator, path, sensors, comfort) in loops() {
        let what = format!("{what} ({actuator:?}, {path:?}, {sensors:?}, comfort {comfort})");
        finished += match actuator {
            ActuatorModel::Ideal => compare(
                &simulator::<8>(actuator, path, sensors, comfort),
                &bank,
                &laws,
                &what,
            ),
            _ => compare(
                &simulator::<10>(actuator, path, sensors, comfort),
                &bank,
                &laws,
                &what,
            ),
        };
    }
    // runs finish (one per loop at least): the comparison is of whole traces
    assert!(
        finished >= loops().len(),
        "{what}: {finished} runs finished"
    );
}

/// [`check`] for a packed bank: `run_packed` as well as `run_lanes`.
fn check_packed<B, C, const L: usize>(bank: impl Fn() -> B, laws: [C; L], what: &str)
where
    B: PackedMultiLanes<8, 2, L>,
    C: MultiController<8, 2> + Clone,
{
    check(&bank, laws.clone(), what);
    for (actuator, path, sensors, comfort) in loops() {
        let what =
            format!("{what} packed ({actuator:?}, {path:?}, {sensors:?}, comfort {comfort})");
        match actuator {
            ActuatorModel::Ideal => packed(
                &simulator::<8>(actuator, path, sensors, comfort),
                &bank(),
                &laws,
                &what,
            ),
            _ => packed(
                &simulator::<10>(actuator, path, sensors, comfort),
                &bank(),
                &laws,
                &what,
            ),
        }
    }
}

fn packed<B, C, const N: usize, const L: usize>(
    sim: &MimoSimulator<N, 2, 8>,
    bank: &B,
    laws: &[C; L],
    what: &str,
) where
    B: PackedMultiLanes<8, 2, L>,
    C: MultiController<8, 2> + Clone,
{
    let mut traces: [MimoTrace; L] = core::array::from_fn(|_| MimoTrace::default());
    let results = sim.run_packed(bank, &mut traces);
    for l in 0..L {
        match (sim.run(&mut laws[l].clone()), &results[l]) {
            (Ok(a), Ok(())) => assert_same(&a, &traces[l], &format!("{what}, lane {l}")),
            (Err(a), Err(b)) => assert_eq!(&a, b, "{what}, lane {l}"),
            (a, b) => panic!("{what}, lane {l}: {a:?} against {b:?}"),
        }
    }
}

fn compare<B, C, const N: usize, const L: usize>(
    sim: &MimoSimulator<N, 2, 8>,
    bank: &impl Fn() -> B,
    laws: &[C; L],
    what: &str,
) -> usize
where
    B: MultiLanes<8, 2, L>,
    C: MultiController<8, 2> + Clone,
{
    let lanes = sim.traces(&mut bank());
    let arrays = sim.traces(&mut laws.clone());
    let mut finished = 0;
    for l in 0..L {
        let alone = sim.run(&mut laws[l].clone());
        match (&alone, &lanes[l], &arrays[l]) {
            (Ok(a), Ok(b), Ok(c)) => {
                assert_eq!(a.t.len(), SAMPLES, "{what}");
                assert_same(a, b, &format!("{what}, bank lane {l}"));
                assert_same(a, c, &format!("{what}, array lane {l}"));
                finished += 1;
            }
            (Err(a), Err(b), Err(c)) => {
                assert_eq!(a, b, "{what}, lane {l}");
                assert_eq!(a, c, "{what}, lane {l}");
            }
            _ => panic!(
                "{what}, lane {l}: {alone:?} against {:?}",
                lanes[l].as_ref().err()
            ),
        }
    }
    finished
}

#[test]
fn smc_banks_equal_scalar_runs_for_every_switching_function() {
    let [mf, mr] = corner_models();
    for sw in [
        Switching::Sign,
        Switching::Saturation {
            boundary_layer: 0.02,
        },
        Switching::Sigmoid {
            boundary_layer: 0.05,
        },
    ] {
        // eight lanes (AVX-512 takes them together), gains varied per lane
        let f: [Smc; 8] =
            core::array::from_fn(|l| Smc::new(mf, 4.0 + l as f64, 0.1 * l as f64, sw).unwrap());
        let r: [Smc; 8] = core::array::from_fn(|l| Smc::new(mr, 9.0 - l as f64, 0.3, sw).unwrap());
        check_packed(
            || PerCorner {
                corners: [SmcLanes::new(&f).unwrap(), SmcLanes::new(&r).unwrap()],
            },
            core::array::from_fn(|l| PerCorner {
                corners: [f[l], r[l]],
            }),
            &format!("smc {sw:?}"),
        );
    }
}

#[test]
fn super_twisting_and_skyhook_banks_equal_scalar_runs() {
    let [mf, mr] = corner_models();
    let f: [SuperTwisting; 5] = core::array::from_fn(|l| {
        SuperTwisting::new(mf, 10.0, 1.43 + l as f64, 9.69 * (1 + l) as f64).unwrap()
    });
    let r: [SuperTwisting; 5] =
        core::array::from_fn(|l| SuperTwisting::new(mr, 5.0 + l as f64, 3.0, 20.0).unwrap());
    check_packed(
        || PerCorner {
            corners: [
                SuperTwistingLanes::new(&f).unwrap(),
                SuperTwistingLanes::new(&r).unwrap(),
            ],
        },
        core::array::from_fn(|l| PerCorner {
            corners: [f[l], r[l]],
        }),
        "hosmc",
    );
    // sixteen lanes: four AVX2 vectors, two AVX-512 ones
    let f: [Skyhook; 16] = core::array::from_fn(|l| Skyhook::new(500.0 * l as f64, 100.0).unwrap());
    let r: [Skyhook; 16] = core::array::from_fn(|l| Skyhook::new(800.0, 50.0 * l as f64).unwrap());
    check_packed(
        || PerCorner {
            corners: [SkyhookLanes::new(&f), SkyhookLanes::new(&r)],
        },
        core::array::from_fn(|l| PerCorner {
            corners: [f[l], r[l]],
        }),
        "skyhook",
    );
    check(
        || PerCorner {
            corners: [[Passive; 3], [Passive; 3]],
        },
        [PerCorner {
            corners: [Passive; 2],
        }; 3],
        "passive",
    );
}

#[test]
fn state_feedback_lanes_equal_scalar_runs_one_lane_diverging() {
    let recover = recovery();
    // LQR gains for three weightings, and a gain that pushes the heave away (diverges)
    let mut laws: Vec<StateFeedback<8, 8, 2>> = [1.0, 100.0, 1e4]
        .iter()
        .map(|&q| {
            let mut w = HalfCarLqrWeights::default();
            w.base.q_travel = q;
            StateFeedback {
                recover,
                gain: half_car_gain(&HalfCarParams::DEFAULT, &w, TS).unwrap().gain,
            }
        })
        .collect();
    let mut unstable = laws[0];
    unstable.gain[0][0] = -4e5;
    unstable.gain[1][0] = -4e5;
    laws.insert(1, unstable);
    let laws: [StateFeedback<8, 8, 2>; 4] = laws.try_into().unwrap();
    let sim = simulator::<8>(
        ActuatorModel::Ideal,
        CommandPath::IDEAL,
        Sensors::IDEAL,
        true,
    );
    let d = sim.run(&mut { laws[1] }).unwrap_err();
    assert!(d.sample > 1 && d.sample < SAMPLES, "{d:?}");
    check_packed(|| StateFeedbackLanes::new(&laws).unwrap(), laws, "lqr");
}

/// A law that gives up (a NaN command) from sample `at` on, in its second command.
#[derive(Clone)]
struct GivesUp {
    law: PerCorner<Skyhook, 2>,
    k: usize,
    at: usize,
}

impl MultiController<8, 2> for GivesUp {
    fn commands(&mut self, m: &[f64; 8], dt: f64) -> [f64; 2] {
        let mut c = self.law.commands(m, dt);
        if self.k >= self.at {
            c[1] = f64::NAN;
        }
        self.k += 1;
        c
    }
    fn reset(&mut self) {
        self.k = 0;
        self.law.reset();
    }
}

#[test]
fn a_lane_whose_command_is_not_finite_diverges_at_that_sample() {
    let sky = Skyhook::new(900.0, 0.0).unwrap();
    let laws: [GivesUp; 3] = core::array::from_fn(|l| GivesUp {
        law: PerCorner {
            corners: [sky, sky],
        },
        k: 0,
        at: [SAMPLES, 700, 0][l],
    });
    let sim = simulator::<8>(
        ActuatorModel::Ideal,
        CommandPath::IDEAL,
        Sensors::IDEAL,
        false,
    );
    let lanes = sim.traces(&mut laws.clone());
    assert!(lanes[0].is_ok());
    assert_eq!(lanes[1].as_ref().unwrap_err().sample, 700);
    assert_eq!(lanes[2].as_ref().unwrap_err().sample, 0);
    check(|| laws.clone(), laws.clone(), "gives up");
}

#[test]
fn run_with_streams_what_run_stores() {
    use ridelab_sim::mimo::{MimoLayout, MimoRecorder, MimoSample};
    /// Sums of squares of the outputs and commands, and the rates against the commands.
    #[derive(Default)]
    struct Sums {
        layout: Option<MimoLayout>,
        y2: Vec<f64>,
        u_prev: [f64; 2],
        rates_ok: bool,
        samples: usize,
    }
    impl MimoRecorder<10, 2, 8> for Sums {
        fn start(&mut self, layout: &MimoLayout) {
            self.layout = Some(*layout);
            self.y2 = vec![0.0; layout.outputs];
            self.rates_ok = true;
        }
        fn record(&mut self, s: &MimoSample<'_, 10, 2, 8>) {
            for (a, y) in self.y2.iter_mut().zip(s.y) {
                *a += y * y;
            }
            for j in 0..2 {
                let want = if s.k == 0 {
                    0.0
                } else {
                    (s.u[j] - self.u_prev[j]) * (1.0 / TS)
                };
                self.rates_ok &= s.u_dot[j].to_bits() == want.to_bits();
            }
            self.u_prev = *s.u;
            self.samples += 1;
        }
    }
    let (actuator, path, sensors, comfort) = loops()[2];
    let sim = simulator::<10>(actuator, path, sensors, comfort);
    let [mf, mr] = corner_models();
    let law = PerCorner {
        corners: [
            SuperTwisting::new(mf, 10.0, 2.0, 10.0).unwrap(),
            SuperTwisting::new(mr, 10.0, 2.0, 10.0).unwrap(),
        ],
    };
    let mut sums = Sums::default();
    sim.run_with(&mut { law }, &mut sums).unwrap();
    let tr = sim.run(&mut { law }).unwrap();
    assert_eq!(
        sums.layout,
        Some(MimoLayout {
            samples: SAMPLES,
            inputs: 3,
            outputs: 6,
            comfort: true
        })
    );
    assert_eq!(sums.samples, SAMPLES);
    assert!(sums.rates_ok);
    for (r, y) in tr.y.iter().enumerate() {
        let want: f64 = y.iter().fold(0.0, |a, v| a + v * v);
        assert_eq!(sums.y2[r].to_bits(), want.to_bits(), "row {r}");
    }
    assert_eq!(tr.a_w.len(), SAMPLES);
}
