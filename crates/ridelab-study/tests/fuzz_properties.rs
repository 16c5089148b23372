//! The fuzz targets' invariants (`fuzz/`, cargo-fuzz on nightly) as a property test on
//! the stable toolchain: structured scenario texts — tables and keys of the real key set
//! with values of random types (wrong types, NaN and ±inf, huge, tiny and negative
//! numbers, unknown keys and tables, broken TOML) — and random csv road files, each
//! checked by `invariants` (the module the fuzz targets include): reading never
//! panics, a refusal names the file, the resolved scenario reads back equal, an accepted
//! scenario simulates (shortened) without panicking and with finite computed indicators.
//!
//! Deterministic: a fixed number of cases from a fixed seed ([`config`]), so that CI runs
//! the same inputs every time; inputs that once broke an invariant are kept in
//! `regressions`.

mod invariants;

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use invariants::Outcome;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestRunner};

/// The cases of each property and the seed they are drawn from.
fn config() -> Config {
    Config {
        // 128 cases: about 8 s of the debug test build on two cores; the fuzz targets
        // (fuzz/README.md) are where millions of inputs run
        cases: 128,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x2614),
        // the inputs worth keeping are kept below, as code
        failure_persistence: None,
        ..Config::default()
    }
}

/// The shipped scenarios' folder (the csv road of `csv-road.toml` is read from it).
fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

// ---------------------------------------------------------------------------------------
// Scenario texts.

/// How a key's plausible values are drawn (a wild value of any type may replace it).
#[derive(Clone, Copy, Debug)]
enum V {
    /// A number in `[lo, hi]`, log-uniform (`lo` may be 0: then 0 sometimes).
    Num(f64, f64),
    /// A signed number of magnitude in `[lo, hi]`.
    Signed(f64, f64),
    /// An integer in `[lo, hi]`.
    Int(i64, i64),
    /// One of these names, as a TOML string.
    Names(&'static [&'static str]),
    /// One of these TOML values as written.
    Lit(&'static [&'static str]),
    /// `true` or `false`.
    Flag,
    /// An array of `n` numbers in `[0, hi]` (`n` random near 4 or the signals' count).
    Array(f64),
    /// `[lo, hi]` of numbers in `[0, top]`.
    Pair(f64),
    /// `{ uniform = [a, b] }` or `{ normal = [m, s] }` around `centre`.
    Dist(f64),
}

const CONTROLLERS: &[&str] = &["passive", "smc", "hosmc", "skyhook", "lqr"];
const SIGNALS: &[&str] = &[
    "[\"ys_ddot\", \"suspension_travel\"]",
    "[\"ys_ddot\"]",
    "[\"suspension_travel\"]",
    "[\"ys_dot\", \"yus_dot\"]",
    "[\"ys_ddot\", \"yus_ddot\", \"suspension_travel\"]",
    "[\"ys\", \"ys_dot\", \"yus\", \"yus_dot\"]",
    "[\"ys_ddot\", \"ys_ddot\"]",
    "[\"ys\"]",
    "[]",
];
/// `(table, key, values)`: every key of docs/model.md §7, a few unknown ones.
const KEYS: &[(&str, &str, V)] = &[
    (
        "vehicle",
        "model",
        V::Names(&["quarter_car", "half_car", "full_car"]),
    ),
    ("vehicle", "sprung_mass", V::Num(0.5, 2000.0)),
    ("vehicle", "unsprung_mass", V::Num(0.1, 100.0)),
    ("vehicle", "suspension_stiffness", V::Num(0.0, 1e5)),
    ("vehicle", "suspension_damping", V::Num(0.0, 5e3)),
    ("vehicle", "tire_stiffness", V::Num(100.0, 1e6)),
    ("vehicle", "tire_damping", V::Num(0.0, 100.0)),
    ("vehicle", "pitch_inertia", V::Num(10.0, 5000.0)),
    ("vehicle", "front_distance", V::Num(0.2, 3.0)),
    ("vehicle", "rear_distance", V::Num(0.2, 3.0)),
    ("vehicle", "front_suspension_stiffness", V::Num(1e3, 1e5)),
    ("vehicle", "rear_suspension_damping", V::Num(0.0, 5e3)),
    ("vehicle", "front_unsprung_mass", V::Num(5.0, 100.0)),
    ("vehicle", "rear_tire_stiffness", V::Num(1e4, 1e6)),
    ("vehicle", "wheelbase", V::Num(1.0, 3.0)),
    (
        "road",
        "kind",
        V::Names(&["flat", "bump", "sine", "step", "csv", "iso8608", "ramp"]),
    ),
    ("road", "height", V::Signed(1e-4, 0.2)),
    ("road", "start", V::Num(0.0, 3.0)),
    ("road", "length", V::Num(0.01, 2.0)),
    ("road", "amplitude", V::Signed(1e-4, 0.1)),
    ("road", "frequency", V::Num(0.0, 50.0)),
    (
        "road",
        "path",
        V::Names(&[
            "road-ramp.csv",
            "missing.csv",
            "",
            "sub/road.csv",
            "../road.csv",
        ]),
    ),
    ("road", "class", V::Names(&["A", "C", "H", "I", "c"])),
    ("road", "speed", V::Num(0.1, 50.0)),
    ("road", "seed", V::Int(-1, 1000)),
    ("road", "harmonics", V::Int(0, 3000)),
    ("road", "min_spatial_frequency", V::Num(0.001, 1.0)),
    ("road", "max_spatial_frequency", V::Num(0.1, 20.0)),
    ("road", "heigth", V::Num(0.01, 0.1)),
    ("disturbance", "kind", V::Names(&["sine", "none", "step"])),
    ("disturbance", "amplitude", V::Signed(0.01, 1e4)),
    ("disturbance", "frequency", V::Num(0.0, 100.0)),
    ("controller", "kind", V::Names(CONTROLLERS)),
    ("controller", "kind", V::Names(&["pid", "passive"])),
    ("controller", "alpha", V::Num(0.1, 100.0)),
    ("controller", "k", V::Num(0.0, 10.0)),
    (
        "controller",
        "switching",
        V::Names(&["sign", "sat", "sigmoid", "tanh"]),
    ),
    ("controller", "boundary_layer", V::Num(1e-4, 1.0)),
    (
        "controller",
        "reference",
        V::Names(&["zero", "skyhook", "groundhook"]),
    ),
    ("controller", "reference_damping_ratio", V::Num(0.01, 2.0)),
    ("controller", "k1", V::Num(0.0, 10.0)),
    ("controller", "k2", V::Num(0.0, 50.0)),
    ("controller", "anti_windup", V::Flag),
    ("controller", "c_sky", V::Num(0.0, 1e4)),
    ("controller", "c_ground", V::Num(0.0, 5e3)),
    ("controller", "replace_passive", V::Flag),
    ("controller", "q_acceleration", V::Num(0.0, 10.0)),
    ("controller", "q_travel", V::Num(0.0, 1e6)),
    ("controller", "q_tire", V::Num(0.0, 1e6)),
    ("controller", "q_velocity", V::Num(0.0, 1.0)),
    ("controller", "r", V::Num(1e-9, 1.0)),
    ("controller", "q_pitch_acceleration", V::Num(0.0, 10.0)),
    ("controller", "gain", V::Num(0.0, 1.0)),
    ("controller.nominal", "sprung_mass", V::Num(0.5, 2000.0)),
    (
        "controller.nominal",
        "suspension_stiffness",
        V::Num(0.0, 1e5),
    ),
    ("controller.nominal", "tire_damping", V::Num(0.0, 100.0)),
    ("controller.nominal", "pitch_inertia", V::Num(10.0, 5000.0)),
    (
        "actuator",
        "kind",
        V::Names(&["ideal", "first_order", "semi_active", "hydraulic"]),
    ),
    ("actuator", "time_constant", V::Num(1e-4, 0.5)),
    ("actuator", "damping_min", V::Num(0.0, 1e3)),
    ("actuator", "damping_max", V::Num(1.0, 5e3)),
    ("actuator", "force_limit", V::Num(1.0, 1e4)),
    ("actuator", "rate_limit", V::Num(1.0, 1e6)),
    ("actuator", "delay_samples", V::Int(0, 3000)),
    ("sensors", "signals", V::Lit(SIGNALS)),
    ("sensors", "noise", V::Array(0.01)),
    ("sensors", "quantization", V::Array(0.001)),
    (
        "sensors",
        "velocity",
        V::Names(&["measured", "difference", "estimated"]),
    ),
    ("sensors", "seed", V::Int(0, 1000)),
    (
        "estimator",
        "kind",
        V::Names(&["kalman", "none", "luenberger"]),
    ),
    ("estimator", "road_intensity", V::Num(1e-6, 1.0)),
    ("estimator", "noise", V::Array(0.1)),
    (
        "simulation",
        "duration",
        V::Lit(&["0.5", "1.0", "2", "3.0", "10.0", "0.001", "20.0"]),
    ),
    (
        "simulation",
        "sample_time",
        V::Lit(&["0.001", "0.002", "0.0005", "0.01", "0.005", "0.003", "1e-5"]),
    ),
    ("tuning", "population", V::Int(0, 200)),
    ("tuning", "generations", V::Int(0, 200)),
    ("tuning", "seed", V::Int(0, 100)),
    ("tuning", "stability_constraint", V::Flag),
    ("tuning", "disturbance_bound", V::Num(0.0, 10.0)),
    (
        "tuning",
        "algorithm",
        V::Names(&["nsga2", "nsga3", "gamultiobj", "spea2"]),
    ),
    (
        "tuning",
        "objectives",
        V::Lit(&[
            "\"paper\"",
            "\"comfort\"",
            "[\"aw_rms\", \"rhi\"]",
            "[\"rci\", \"rci\"]",
            "[]",
            "[\"pitch_rci\"]",
        ]),
    ),
    ("tuning.bounds", "alpha", V::Pair(50.0)),
    ("tuning.bounds", "c_sky", V::Pair(1e4)),
    ("tuning.bounds", "k9", V::Pair(1.0)),
    (
        "tuning.constraints",
        "max_suspension_travel",
        V::Num(0.001, 1.0),
    ),
    ("tuning.constraints", "pitch_rci", V::Num(0.001, 1.0)),
    ("uncertainty", "samples", V::Int(0, 100)),
    ("uncertainty", "seed", V::Int(0, 100)),
    ("uncertainty.vehicle", "sprung_mass", V::Dist(2.45)),
    ("uncertainty.vehicle", "front_distance", V::Dist(1.3)),
    ("uncertainty.actuator", "time_constant", V::Dist(0.01)),
    ("uncertainty.disturbance", "amplitude", V::Dist(1.0)),
    ("uncertainty.disturbance", "frequency", V::Dist(1.0)),
    ("frequency", "amplitude", V::Num(1e-4, 0.1)),
    ("frequency", "min", V::Num(0.01, 5.0)),
    ("frequency", "max", V::Num(1.0, 100.0)),
    ("frequency", "points", V::Int(0, 100)),
    ("frequency", "keep_disturbance", V::Flag),
    (
        "compare",
        "controllers",
        V::Lit(&["[\"passive\", \"lqr\"]", "[\"soft\"]", "[\"nope\"]", "[]"]),
    ),
    (
        "compare.cases.soft",
        "controller",
        V::Lit(&[
            "{ kind = \"skyhook\", c_sky = 3000.0, replace_passive = true }",
            "{ kind = \"lqr\", r = 1e-3 }",
            "{ kind = \"smc\", k1 = 2 }",
            "{ kind = \"passive\" }",
        ]),
    ),
    (
        "compare.cases.soft",
        "actuator",
        V::Lit(&[
            "{ kind = \"semi_active\", damping_min = 1.0, damping_max = 40.0 }",
            "{ kind = \"first_order\", time_constant = 0.01, delay_samples = 1 }",
            "{ kind = \"ideal\", force_limit = -1 }",
        ]),
    ),
    (
        "compare.cases.soft",
        "road",
        V::Lit(&["{ kind = \"flat\" }"]),
    ),
    (
        "compare.cases.Bad Name",
        "controller",
        V::Lit(&["{ kind = \"passive\" }"]),
    ),
    ("wheels", "count", V::Int(0, 8)),
];

/// TOML text of `x` (`nan` and `inf` are TOML floats; Rust's `{:?}` gives a valid
/// float for the finite ones: `1.0`, `1e-7`, `2.5e300`).
fn float_text(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x:?}")
    }
}

/// A value of any type, mostly wrong for the key it lands on.
fn wild() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => prop::sample::select(vec![
            "nan", "+inf", "-inf", "-nan", "0", "0.0", "-0.0", "-1", "-1.0", "1e308",
            "-1e308", "5e-324", "1e-300", "1e300", "1.7976931348623157e308",
            "9223372036854775807", "-9223372036854775808", "\"nan\"", "\"inf\"", "\"NaN\"",
            "\"\"", "\"x\"", "\"1.0\"", "true", "false", "[]", "[1, 2]", "[1, 2, 3, 4]",
            "[\"a\"]", "[1, \"x\"]", "[nan, inf, 0, 0]", "{}", "{ uniform = [1, 2] }",
            "{ normal = [1, -1] }", "1979-05-27", "07:32:00", "[[1]]",
        ])
        .prop_map(str::to_string),
        2 => any::<f64>().prop_map(float_text),
        1 => any::<i64>().prop_map(|i| i.to_string()),
        1 => "[a-z_ .\"\\\\]{0,8}".prop_map(|s| format!("{s:?}")),
    ]
}

/// A plausible value of `v`.
fn plausible(v: V) -> BoxedStrategy<String> {
    let log = |lo: f64, hi: f64| {
        (0.0f64..=1.0).prop_map(move |u| {
            if lo <= 0.0 {
                if u < 0.1 {
                    0.0
                } else {
                    hi * 10f64.powf(-4.0 * (1.0 - u))
                }
            } else {
                lo * (hi / lo).powf(u)
            }
        })
    };
    match v {
        V::Num(lo, hi) => log(lo, hi).prop_map(float_text).boxed(),
        V::Signed(lo, hi) => (log(lo, hi), any::<bool>())
            .prop_map(|(x, neg)| float_text(if neg { -x } else { x }))
            .boxed(),
        V::Int(lo, hi) => (lo..=hi).prop_map(|i| i.to_string()).boxed(),
        V::Names(names) => prop::sample::select(names)
            .prop_map(|n| format!("\"{n}\""))
            .boxed(),
        V::Lit(lits) => prop::sample::select(lits).prop_map(str::to_string).boxed(),
        V::Flag => any::<bool>().prop_map(|b| b.to_string()).boxed(),
        V::Array(hi) => (
            prop::sample::select(vec![1usize, 2, 2, 3, 4, 4, 5]),
            prop::collection::vec(log(0.0, hi), 5),
        )
            .prop_map(|(n, xs)| {
                let items: Vec<String> = xs[..n].iter().map(|x| float_text(*x)).collect();
                format!("[{}]", items.join(", "))
            })
            .boxed(),
        V::Pair(top) => (log(0.0, top), log(0.0, top))
            .prop_map(|(a, b)| format!("[{}, {}]", float_text(a), float_text(b)))
            .boxed(),
        V::Dist(c) => (any::<bool>(), 0.5f64..1.0, 0.0f64..0.5)
            .prop_map(move |(uniform, a, b)| {
                if uniform {
                    format!(
                        "{{ uniform = [{}, {}] }}",
                        float_text(c * a),
                        float_text(c * (1.0 + b))
                    )
                } else {
                    format!(
                        "{{ normal = [{}, {}] }}",
                        float_text(c),
                        float_text(c * b / 4.0)
                    )
                }
            })
            .boxed(),
    }
}

/// `(table, key, value as written)`.
type Entry = (&'static str, &'static str, String);

/// One `key = value` of one table: mostly a plausible value, sometimes a wild one.
fn entry() -> impl Strategy<Value = Entry> {
    prop::sample::select(KEYS).prop_flat_map(|(table, key, v)| {
        prop_oneof![7 => plausible(v), 1 => wild().boxed()]
            .prop_map(move |value| (table, key, value))
    })
}

/// A table with its `kind` (if it has one) and the keys that kind reads: the scenarios
/// built from these are mostly accepted, so that the simulation is reached.
struct Group {
    table: &'static str,
    /// Keys always written, as written (`kind = "smc"`).
    fixed: &'static [(&'static str, &'static str)],
    /// Keys written or not, each with its values.
    keys: &'static [(&'static str, V)],
}

const fn group(
    table: &'static str,
    fixed: &'static [(&'static str, &'static str)],
    keys: &'static [(&'static str, V)],
) -> Group {
    Group { table, fixed, keys }
}

const QUARTER: &[(&str, V)] = &[
    ("sprung_mass", V::Num(0.5, 2000.0)),
    ("unsprung_mass", V::Num(0.1, 100.0)),
    ("suspension_stiffness", V::Num(0.0, 1e5)),
    ("suspension_damping", V::Num(0.0, 5e3)),
    ("tire_stiffness", V::Num(100.0, 1e6)),
    ("tire_damping", V::Num(0.0, 100.0)),
];

/// The tables of a coherent scenario, each a choice of groups (`None`: left out).
const GROUPS: &[&[&[Group]]] = &[
    &[
        &[],
        &[],
        &[group("vehicle", &[], QUARTER)],
        &[group(
            "vehicle",
            &[("model", "\"half_car\"")],
            &[
                ("sprung_mass", V::Num(100.0, 2000.0)),
                ("pitch_inertia", V::Num(100.0, 5000.0)),
                ("front_distance", V::Num(0.5, 2.0)),
                ("rear_distance", V::Num(0.5, 2.0)),
                ("front_suspension_stiffness", V::Num(1e3, 1e5)),
                ("rear_suspension_damping", V::Num(0.0, 5e3)),
                ("front_unsprung_mass", V::Num(5.0, 100.0)),
                ("rear_tire_stiffness", V::Num(1e4, 1e6)),
                ("front_tire_damping", V::Num(0.0, 100.0)),
            ],
        )],
    ],
    &[
        &[],
        &[group("road", &[("kind", "\"flat\"")], &[])],
        &[group(
            "road",
            &[("kind", "\"bump\"")],
            &[
                ("height", V::Signed(1e-4, 0.2)),
                ("start", V::Num(0.0, 3.0)),
                ("length", V::Num(0.01, 2.0)),
            ],
        )],
        &[group(
            "road",
            &[("kind", "\"sine\"")],
            &[
                ("amplitude", V::Signed(1e-4, 0.1)),
                ("frequency", V::Num(0.0, 50.0)),
            ],
        )],
        &[group(
            "road",
            &[("kind", "\"step\"")],
            &[
                ("height", V::Signed(1e-4, 0.2)),
                ("start", V::Num(0.0, 3.0)),
            ],
        )],
        &[group(
            "road",
            &[("kind", "\"csv\""), ("path", "\"road-ramp.csv\"")],
            &[],
        )],
        &[group(
            "road",
            &[("kind", "\"iso8608\"")],
            &[
                ("class", V::Names(&["A", "B", "C", "D", "H"])),
                ("speed", V::Num(1.0, 40.0)),
                ("seed", V::Int(0, 1000)),
                ("harmonics", V::Int(1, 400)),
                ("min_spatial_frequency", V::Num(0.005, 0.05)),
                ("max_spatial_frequency", V::Num(0.5, 10.0)),
            ],
        )],
    ],
    &[
        &[],
        &[group("disturbance", &[("kind", "\"none\"")], &[])],
        &[group(
            "disturbance",
            &[("kind", "\"sine\"")],
            &[
                ("amplitude", V::Signed(0.01, 1e3)),
                ("frequency", V::Num(0.0, 20.0)),
            ],
        )],
    ],
    &[
        &[],
        &[group("controller", &[("kind", "\"passive\"")], &[])],
        &[group(
            "controller",
            &[("kind", "\"smc\"")],
            &[
                ("alpha", V::Num(0.1, 100.0)),
                ("k", V::Num(0.0, 10.0)),
                ("switching", V::Names(&["sat", "sigmoid"])),
                ("boundary_layer", V::Num(1e-4, 1.0)),
            ],
        )],
        &[group(
            "controller",
            &[("kind", "\"hosmc\"")],
            &[
                ("alpha", V::Num(0.1, 100.0)),
                ("k1", V::Num(0.0, 10.0)),
                ("k2", V::Num(0.0, 50.0)),
            ],
        )],
        &[group(
            "controller",
            &[("kind", "\"skyhook\"")],
            &[
                ("c_sky", V::Num(0.0, 1e4)),
                ("c_ground", V::Num(0.0, 5e3)),
                ("replace_passive", V::Flag),
            ],
        )],
        &[group(
            "controller",
            &[("kind", "\"lqr\"")],
            &[
                ("q_acceleration", V::Num(0.0, 10.0)),
                ("q_travel", V::Num(0.0, 1e6)),
                ("q_tire", V::Num(0.0, 1e6)),
                ("q_velocity", V::Num(0.0, 1.0)),
                ("r", V::Num(1e-9, 1.0)),
            ],
        )],
        // a model-based law on a model of the quarter car other than the plant
        &[
            group(
                "controller",
                &[("kind", "\"smc\"")],
                &[("k", V::Num(0.0, 10.0))],
            ),
            group("controller.nominal", &[], QUARTER),
        ],
        &[
            group(
                "controller",
                &[("kind", "\"lqr\"")],
                &[("r", V::Num(1e-9, 1.0))],
            ),
            group("controller.nominal", &[], QUARTER),
        ],
    ],
    &[
        &[],
        &[group(
            "actuator",
            &[("kind", "\"ideal\"")],
            &[
                ("force_limit", V::Num(1.0, 1e4)),
                ("rate_limit", V::Num(1.0, 1e6)),
                ("delay_samples", V::Int(0, 5)),
            ],
        )],
        &[group(
            "actuator",
            &[("kind", "\"first_order\"")],
            &[
                ("time_constant", V::Num(1e-4, 0.5)),
                ("force_limit", V::Num(1.0, 1e4)),
                ("delay_samples", V::Int(0, 5)),
            ],
        )],
        &[group(
            "actuator",
            &[
                ("kind", "\"semi_active\""),
                ("damping_min", "1.0"),
                ("damping_max", "5000.0"),
            ],
            &[("delay_samples", V::Int(0, 2))],
        )],
    ],
    &[
        &[],
        &[group(
            "sensors",
            &[],
            &[
                (
                    "noise",
                    V::Lit(&["[1e-4, 0, 1e-4, 0]", "[0.001, 0.001, 0.001, 0.001]"]),
                ),
                (
                    "quantization",
                    V::Lit(&["[1e-5, 0, 1e-5, 0]", "[0.00094, 0.0, 0.00094, 0.0]"]),
                ),
                ("seed", V::Int(0, 1000)),
            ],
        )],
        &[group(
            "sensors",
            &[("velocity", "\"difference\"")],
            &[("quantization", V::Lit(&["[0.00094, 0.0, 0.00094, 0.0]"]))],
        )],
        // a car's signals and the Kalman filter on them
        &[
            group(
                "sensors",
                &[
                    ("signals", "[\"ys_ddot\", \"suspension_travel\"]"),
                    ("noise", "[0.05, 0.0005]"),
                ],
                &[("quantization", V::Lit(&["[0.0, 0.0001]", "[0.0, 0.0]"]))],
            ),
            group(
                "estimator",
                &[("kind", "\"kalman\""), ("road_intensity", "1e-3")],
                &[("noise", V::Lit(&["[0.05, 0.0005]", "[0.1, 0.01]"]))],
            ),
        ],
    ],
    &[
        &[],
        &[group(
            "simulation",
            &[],
            &[
                ("duration", V::Lit(&["0.5", "1.0", "2", "3.0", "10.0"])),
                (
                    "sample_time",
                    V::Lit(&["0.001", "0.002", "0.0005", "0.005"]),
                ),
            ],
        )],
    ],
    &[
        &[],
        &[group(
            "tuning",
            &[],
            &[
                ("population", V::Int(4, 200)),
                (
                    "objectives",
                    V::Lit(&["\"paper\"", "\"comfort\"", "[\"aw_rms\", \"rhi\"]"]),
                ),
                ("disturbance_bound", V::Num(0.0, 10.0)),
            ],
        )],
        &[group(
            "uncertainty.vehicle",
            &[],
            &[
                ("sprung_mass", V::Dist(2.45)),
                ("tire_stiffness", V::Dist(2500.0)),
            ],
        )],
        &[group(
            "frequency",
            &[],
            &[
                ("amplitude", V::Num(1e-4, 0.1)),
                ("min", V::Num(0.01, 0.5)),
                ("max", V::Num(1.0, 100.0)),
                ("points", V::Int(2, 100)),
            ],
        )],
    ],
];

/// The fixed keys of `g` and some of its other keys, each value mostly plausible.
fn group_entries(g: &'static Group) -> BoxedStrategy<Vec<Entry>> {
    let table = g.table;
    prop::sample::subsequence(g.keys.to_vec(), 0..=g.keys.len())
        .prop_flat_map(|keys| {
            keys.into_iter()
                .map(|(key, v)| {
                    prop_oneof![24 => plausible(v), 1 => wild().boxed()]
                        .prop_map(move |value| (key, value))
                })
                .collect::<Vec<_>>()
        })
        .prop_map(move |kv| {
            g.fixed
                .iter()
                .map(|(k, v)| (*k, v.to_string()))
                .chain(kv)
                .map(|(k, v)| (table, k, v))
                .collect()
        })
        .boxed()
}

/// The entries of a coherent scenario: a group of each table, some of its keys, each
/// value mostly plausible.
fn coherent_entries() -> impl Strategy<Value = Vec<Entry>> {
    let tables: Vec<BoxedStrategy<Vec<Entry>>> = GROUPS
        .iter()
        .map(|choices| {
            (0..choices.len())
                .prop_flat_map(move |i| {
                    choices[i]
                        .iter()
                        .map(group_entries)
                        .collect::<Vec<_>>()
                        .prop_map(|e| e.into_iter().flatten().collect::<Vec<_>>())
                })
                .boxed()
        })
        .collect();
    tables.prop_map(|t| t.into_iter().flatten().collect())
}

/// Lines that break the TOML or its structure.
const JUNK: &[&str] = &[
    "road = 3",
    "[[road]]",
    "[vehicle",
    "x =",
    "[vehicle]\n[vehicle]",
    "simulation.duration = 1.0",
    "controller = { kind = \"passive\" }",
    "\u{feff}",
    "[controller]\nnominal = 2",
    "\'\'\'",
];

/// A scenario text: half of them coherent (a kind's own keys), half 0 to 9 entries of
/// any table and key; grouped into their tables (a key given once, unless the text keeps
/// duplicates), sometimes with a junk line.
fn scenario_text() -> impl Strategy<Value = String> {
    (
        prop_oneof![
            coherent_entries().boxed(),
            prop::collection::vec(entry(), 0..10).boxed(),
        ],
        any::<bool>(),
        prop::option::weighted(0.05, prop::sample::select(JUNK)),
        prop::bool::weighted(0.03),
    )
        .prop_map(|(entries, top_first, junk, duplicates)| {
            let mut tables: Vec<(&str, Vec<(&str, String)>)> = Vec::new();
            for (table, key, value) in entries {
                let i = match tables.iter().position(|(t, _)| *t == table) {
                    Some(i) => i,
                    None => {
                        tables.push((table, Vec::new()));
                        tables.len() - 1
                    }
                };
                let keys = &mut tables[i].1;
                if duplicates || !keys.iter().any(|(k, _)| *k == key) {
                    keys.push((key, value));
                }
            }
            let mut text = String::new();
            if let (Some(j), true) = (junk, top_first) {
                text.push_str(j);
                text.push('\n');
            }
            for (table, keys) in &tables {
                let name = table.replace("Bad Name", "\"Bad Name\"");
                text.push_str(&format!("[{name}]\n"));
                for (k, v) in keys {
                    text.push_str(&format!("{k} = {v}\n"));
                }
            }
            if let (Some(j), false) = (junk, top_first) {
                text.push_str(j);
                text.push('\n');
            }
            text
        })
}

// ---------------------------------------------------------------------------------------
// Csv road files.

/// One row of a csv road: a time step (s) and a height (m), or a broken row.
fn row() -> impl Strategy<Value = Result<(f64, f64), &'static str>> {
    prop_oneof![
        60 => (1e-4f64..0.5, -0.1f64..0.1).prop_map(Ok),
        1 => (prop::sample::select(vec![0.0, -0.1, 1e-300, 1e300]), -0.1f64..0.1).prop_map(Ok),
        1 => (1e-4f64..0.5, prop::sample::select(vec![1e300, -1e300, 1e150, 1e5, 5e-324])).prop_map(Ok),
        1 => prop::sample::select(vec![
            "1,2,3", "x,1", ",", "1,", "NaN,0", "1,inf", "\"1\n\",0", "\"unclosed,0",
            "1;0", "0x10,0", "1e999,0", "\u{0}", "1 0",
        ])
        .prop_map(Err),
    ]
}

/// A csv road file: a header (mostly the right one), then rows written in any of the
/// accepted styles, sometimes with blank lines, CRLF, a byte-order mark or junk.
fn csv_text() -> impl Strategy<Value = Vec<u8>> {
    (
        prop::sample::select(vec![
            "time_s,height_m",
            "time_s,height_m",
            "time_s,height_m",
            "time_s, height_m",
            "\"time_s\",\"height_m\"",
            "\u{feff}time_s,height_m",
            "t,y",
            "",
            "time_s",
            "height_m,time_s",
        ]),
        prop::sample::select(vec![0.0, 0.5, -1.0, 1e6]),
        prop::collection::vec((row(), 0u8..6), 0..40),
        any::<bool>(),
    )
        .prop_map(|(header, t0, rows, crlf)| {
            let eol = if crlf { "\r\n" } else { "\n" };
            let mut text = format!("{header}{eol}");
            let mut t = t0;
            for (r, style) in rows {
                let line = match r {
                    Err(junk) => junk.to_string(),
                    Ok((dt, y)) => {
                        let (ts, ys) = (format!("{t:?}"), format!("{y:?}"));
                        t += dt;
                        match style {
                            0 => format!("\"{ts}\",\"{ys}\""),
                            1 => format!("  {ts} ,\t{ys} "),
                            2 => format!("{ts},{ys}{eol}"),
                            _ => format!("{ts},{ys}"),
                        }
                    }
                };
                text.push_str(&line);
                text.push_str(eol);
            }
            text.into_bytes()
        })
}

// ---------------------------------------------------------------------------------------
// The properties.

/// Run `check` on `cases` inputs of `strategy`; returns how many ended how.
fn run<S: Strategy>(strategy: S, check: impl Fn(&S::Value) -> Outcome) -> BTreeMap<Outcome, usize>
where
    S::Value: std::fmt::Debug,
{
    let counts = RefCell::new(BTreeMap::new());
    let mut runner = TestRunner::new(config());
    let result = runner.run(&strategy, |input| {
        let outcome = check(&input);
        *counts.borrow_mut().entry(outcome).or_insert(0) += 1;
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    counts.into_inner()
}

#[test]
fn random_scenarios_hold_the_invariants() {
    let dir = scenarios_dir();
    let counts = run(scenario_text(), |text| {
        invariants::check_scenario(text, "fuzz.toml", &dir)
    });
    eprintln!("scenario outcomes: {counts:?}");
    let n = |o: Outcome| counts.get(&o).copied().unwrap_or(0);
    // the texts are worth their time only if they reach every outcome that matters
    assert!(n(Outcome::Rejected) >= 20, "{counts:?}");
    assert!(n(Outcome::Simulated) >= 20, "{counts:?}");
}

#[test]
fn random_csv_roads_hold_the_invariants() {
    let base = invariants::short_scenario();
    let dir = tempfile::tempdir().unwrap();
    let scenario =
        "[road]\nkind = \"csv\"\npath = \"fuzz-road.csv\"\n[simulation]\nduration = 0.2\n";
    let counts = run(csv_text(), |bytes| {
        let outcome = invariants::check_csv(bytes, &base);
        // the same file read through a scenario: its message, round trip and run
        std::fs::write(dir.path().join("fuzz-road.csv"), bytes).unwrap();
        let through = invariants::check_scenario(scenario, "csv-road.toml", dir.path());
        assert_eq!(
            through == Outcome::Rejected,
            outcome == Outcome::Rejected,
            "the reader and the scenario disagree on\n{}",
            String::from_utf8_lossy(bytes)
        );
        outcome
    });
    eprintln!("csv road outcomes: {counts:?}");
    let n = |o: Outcome| counts.get(&o).copied().unwrap_or(0);
    assert!(n(Outcome::Rejected) >= 20, "{counts:?}");
    assert!(n(Outcome::Simulated) >= 20, "{counts:?}");
}

/// The fuzzer's seed corpus: every shipped scenario holds the invariants (shortened).
#[test]
fn shipped_scenarios_hold_the_invariants() {
    let dir = scenarios_dir();
    let mut names: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 10, "{names:?}");
    for p in names {
        let text = std::fs::read_to_string(&p).unwrap();
        let outcome = invariants::check_scenario(&text, "shipped.toml", &dir);
        assert_eq!(outcome, Outcome::Simulated, "{}", p.display());
    }
    let ramp = std::fs::read(dir.join("road-ramp.csv")).unwrap();
    let outcome = invariants::check_csv(&ramp, &invariants::short_scenario());
    assert_eq!(outcome, Outcome::Simulated);
}

/// Inputs that once broke an invariant (found by this test's generators while it was
/// written), with the fix of each.
#[test]
fn regressions() {
    let dir = scenarios_dir();
    let scenarios: &[(&str, Outcome)] = &[
        // a hang: A of ~1e311 is infinite, and the matrix exponential's scaling by 2^s
        // with s = log2(∞) squared it u32::MAX times (ridelab-sim's and nalgebra's);
        // now the car's equations are checked when read, and neither exponential takes
        // a non-finite or overflowing matrix
        (
            "[vehicle]\nmodel = \"half_car\"\npitch_inertia = 1.778067750812765e-308\n[controller]\nkind = \"lqr\"\n",
            Outcome::Rejected,
        ),
        ("[vehicle]\nsprung_mass = 1e-308\n", Outcome::Rejected),
        ("[controller.nominal]\nunsprung_mass = 5e-324\n", Outcome::Rejected),
        // finite equations whose A·Ts overflows: an error of the design or of the loop
        (
            "[vehicle]\ntire_stiffness = 1e306\n[controller]\nkind = \"lqr\"\n[simulation]\nduration = 20.0\nsample_time = 10.0\n",
            Outcome::RunFailed,
        ),
        (
            "[vehicle]\ntire_stiffness = 1e306\n[controller]\nkind = \"passive\"\n[simulation]\nduration = 20.0\nsample_time = 10.0\n",
            Outcome::RunFailed,
        ),
        // ‖A·Ts‖₁ finite but above f64::MAX/4: norm/0.25 overflowed, and ridelab-sim's
        // exponential squared u32::MAX times (a hang); now s = log2(norm) + 2 there
        (
            "[vehicle]\ntire_stiffness = 1e308\n[controller]\nkind = \"passive\"\n[simulation]\nduration = 2.0\nsample_time = 1.0\n",
            Outcome::RunFailed,
        ),
    ];
    for (text, expected) in scenarios {
        assert_eq!(
            invariants::check_scenario(text, "fuzz.toml", &dir),
            *expected,
            "{text}"
        );
    }
    let base = invariants::short_scenario();
    let roads: &[(&[u8], Outcome)] = &[];
    for (bytes, expected) in roads {
        assert_eq!(invariants::check_csv(bytes, &base), *expected, "{bytes:?}");
    }
}
