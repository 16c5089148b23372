//! The half car's candidates run in lockstep lanes (`HalfCarSim::evaluate`, what a
//! tuning and Python's `evaluate` run) against the loop run one controller at a time
//! (`HalfCarSim::run`, its trace, then the §14 indicators): every indicator bit for bit,
//! for every controller kind, in banks of 8, 4, 2 and 1 lanes, on the ideal loop and on
//! the realistic one (first-order actuators, force limit, delay, noisy quantised
//! differenced sensors, the ISO 2631-1 filter). The lane kernels perform the scalar
//! loop's IEEE operations in the same order, and the lanes' indicators are computed by
//! the same function from the same samples, so there is no tolerance: any difference is
//! a defect.
//!
//! The indicators, accumulated one sample at a time, are also checked against their
//! definitions (docs/model.md §14) evaluated by `ridelab_sim`'s slice functions on the
//! recorded trace (`rms`, `max_abs`, `deviation_from_mean_magnitude`,
//! `Comfort::from_samples`): the same sums in the same order, so the same bits.

use ridelab_control::Switching;
use ridelab_study::half_car::{self, HalfCarIndicators};
use ridelab_study::scenario::{
    ControllerSpec, HosmcSpec, LqrSpec, PassiveSpec, ReferenceSpec, SkyhookSpec, SmcSpec,
};
use ridelab_study::Scenario;

const CAR: &str = include_str!("../../../scenarios/half-car.toml");

const REALISTIC: &str = r#"
[actuator]
kind = "first_order"
time_constant = 0.01
force_limit = 1500.0
delay_samples = 2

[sensors]
noise = [0.0005, 0.0, 0.0005, 0.0]
quantization = [0.0001, 0.0, 0.0001, 0.0]
velocity = "difference"
seed = 11
"#;

fn scenario(realistic: bool) -> Scenario {
    let text = if realistic {
        format!("{CAR}\n{REALISTIC}")
    } else {
        CAR.to_string()
    };
    Scenario::parse(&text, "half-car.toml", None).unwrap()
}

/// `count` candidates of one kind, their gains spread over a decade, with an invalid one
/// (a negative gain) at `invalid`.
fn candidates(kind: &str, count: usize, invalid: usize) -> Vec<ControllerSpec> {
    (0..count)
        .map(|i| {
            let f =
                10f64.powf(i as f64 / count as f64 - 0.5) * if i == invalid { -1.0 } else { 1.0 };
            match kind {
                "passive" => ControllerSpec::Passive(PassiveSpec),
                "skyhook" => ControllerSpec::Skyhook(SkyhookSpec {
                    c_sky: 1500.0 * f,
                    c_ground: 100.0 * f.abs(),
                    replace_passive: false,
                }),
                "smc" => ControllerSpec::Smc(SmcSpec {
                    alpha: 5.0 * f,
                    k: 0.5,
                    switching: if i % 2 == 0 {
                        Switching::Sign
                    } else {
                        Switching::Saturation {
                            boundary_layer: 0.05,
                        }
                    },
                    reference: ReferenceSpec::Zero,
                }),
                "hosmc" => ControllerSpec::Hosmc(HosmcSpec {
                    alpha: 5.0,
                    k1: 2.0 * f,
                    k2: 1.0,
                    anti_windup: false,
                    reference: ReferenceSpec::Zero,
                }),
                _ => ControllerSpec::Lqr(LqrSpec {
                    q_acceleration: 1.0,
                    q_travel: 1e4 * f.abs(),
                    q_tire: 1.0,
                    q_velocity: 1.0,
                    r: 1e-6 * f,
                }),
            }
        })
        .collect()
}

fn bits(i: &HalfCarIndicators) -> Vec<u64> {
    i.named().iter().map(|(_, v)| v.to_bits()).collect()
}

fn agree(realistic: bool, comfort: bool) {
    let s = scenario(realistic);
    let sim = half_car::prepare(&s, comfort).unwrap();
    // 15 = a bank of 8, one of 4, one of 2, one of 1
    for kind in ["passive", "skyhook", "smc", "hosmc", "lqr"] {
        let specs = candidates(kind, 15, 9);
        let lanes = sim.evaluate(&specs);
        assert_eq!(lanes.len(), specs.len());
        let mut valid = 0;
        for (i, (spec, lane)) in specs.iter().zip(&lanes).enumerate() {
            let alone = sim.run(spec).ok().map(|r| r.indicators);
            match (&alone, lane) {
                (Some(a), Some(b)) => {
                    valid += 1;
                    assert_eq!(
                        bits(a),
                        bits(b),
                        "{kind} candidate {i} (realistic {realistic}, comfort {comfort})"
                    );
                    assert_eq!(a.aw_rms.is_nan(), !comfort);
                }
                (None, None) => {}
                _ => panic!("{kind} candidate {i}: alone {alone:?}, in lanes {lane:?}"),
            }
        }
        // the negative gain is refused (passive has none), the others run
        let expected = if kind == "passive" { 15 } else { 14 };
        assert_eq!(valid, expected, "{kind}");
    }
}

#[test]
fn lanes_equal_single_runs_on_the_ideal_loop() {
    agree(false, false);
}

#[test]
fn lanes_equal_single_runs_on_the_realistic_loop_with_comfort() {
    agree(true, true);
}

#[test]
fn a_bank_of_only_invalid_candidates_gives_none_for_each() {
    let sim = half_car::prepare(&scenario(false), false).unwrap();
    let specs: Vec<_> = (0..5)
        .map(|i| {
            ControllerSpec::Skyhook(SkyhookSpec {
                c_sky: -1.0 - i as f64,
                c_ground: 0.0,
                replace_passive: false,
            })
        })
        .collect();
    assert_eq!(sim.evaluate(&specs), vec![None; 5]);
    assert!(sim.evaluate(&[]).is_empty());
}

#[test]
fn indicators_are_their_definitions_on_the_trace() {
    use ridelab_sim::comfort::Comfort;
    use ridelab_sim::indicators::{deviation_from_mean_magnitude as dev, max_abs, rms};
    let sim = half_car::prepare(&scenario(true), true).unwrap();
    let spec = &candidates("hosmc", 3, 99)[1];
    let run = sim.run(spec).unwrap();
    let tr = &run.trace;
    let ts = 1e-3;
    let rate = |u: &[f64]| -> Vec<f64> {
        (0..u.len())
            .map(|k| {
                if k == 0 {
                    0.0
                } else {
                    (u[k] - u[k - 1]) * (1.0 / ts)
                }
            })
            .collect()
    };
    let pair = |f: f64, r: f64| ((f * f + r * r) / 2.0).sqrt();
    let (acc, pitch) = (&tr.y[0], &tr.y[1]);
    let (uf, ur) = (&tr.u[0], &tr.u[1]);
    let c = Comfort::from_samples(&tr.a_w, ts);
    let (cif, cir) = (rms(&rate(uf)), rms(&rate(ur)));
    let expected = [
        ("rci", rms(acc)),
        ("pitch_rci", rms(pitch)),
        ("rhi", pair(rms(&tr.y[4]), rms(&tr.y[5]))),
        ("rhi_front", rms(&tr.y[4])),
        ("rhi_rear", rms(&tr.y[5])),
        ("cei", pair(rms(uf), rms(ur))),
        ("cei_front", rms(uf)),
        ("cei_rear", rms(ur)),
        ("ci", pair(cif, cir)),
        ("ci_front", cif),
        ("ci_rear", cir),
        ("psi1", tr.x[0].iter().map(|v| v.abs()).sum::<f64>()),
        ("psi2", pair(cif, cir)),
        (
            "psi3",
            acc.windows(2).filter(|w| w[0] * w[1] < 0.0).count() as f64,
        ),
        ("psi4", (dev(uf) + dev(ur)) / 2.0),
        ("psi5", dev(acc)),
        (
            "max_suspension_travel",
            max_abs(&tr.y[2]).max(max_abs(&tr.y[3])),
        ),
        ("max_suspension_travel_front", max_abs(&tr.y[2])),
        ("max_suspension_travel_rear", max_abs(&tr.y[3])),
        ("aw_rms", c.aw_rms),
        ("vdv", c.vdv),
        ("mtvv", c.mtvv),
        ("crest_factor", c.crest_factor),
    ];
    assert!(run.indicators.aw_rms > 0.0 && run.indicators.psi3 > 0);
    for (name, v) in expected {
        assert_eq!(
            run.indicators.get(name).map(f64::to_bits),
            Some(v.to_bits()),
            "{name}"
        );
    }
}
