use std::path::Path;

use ridelab_control::Switching;
use ridelab_model::road::Bump;
use ridelab_model::{Disturbance, QuarterCarParams, Road};

use super::*;

fn parse(text: &str) -> Scenario {
    Scenario::parse(text, "s.toml", None).unwrap_or_else(|e| panic!("{text}: {e}"))
}

fn err(text: &str) -> String {
    Scenario::parse(text, "s.toml", None).unwrap_err().0
}

fn round_trip(s: &Scenario, dir: Option<&Path>) {
    let text = s.to_toml();
    let again =
        Scenario::parse(&text, "resolved.toml", dir).unwrap_or_else(|e| panic!("{e}\nin\n{text}"));
    assert_eq!(&again, s, "\n{text}");
    assert_eq!(again.to_toml(), text);
}

#[test]
fn empty_file_is_the_paper_scenario() {
    let s = parse("");
    assert_eq!(s.vehicle(), &QuarterCarParams::PAPER);
    assert_eq!(s.road(), &Road::Bump(Bump::paper()));
    assert_eq!(s.disturbance(), &Disturbance::paper());
    assert_eq!(s.controller(), &ControllerSpec::default());
    assert_eq!((s.duration(), s.sample_time()), (10.0, 1e-3));
    assert_eq!(s.tuning().disturbance_bound(), 1.0);
    assert_eq!(s.tuning().objectives(), PAPER_OBJECTIVES);
    assert_eq!(s.nominal_vehicle(), QuarterCarParams::PAPER);
    assert_eq!(s.actuator(), &ActuatorSpec::IDEAL);
    assert_eq!(s.sensors(), &SensorSpec::IDEAL);
    assert_eq!(s.uncertainty(), &UncertaintySpec::default());
    assert_eq!(s.frequency(), &FrequencySpec::default());
    assert_eq!(s, Scenario::paper());
}

#[test]
fn resolved_scenario_round_trips() {
    for text in [
        "",
        "[road]\nkind = \"sine\"\namplitude = 0.03\n[controller]\nkind = \"smc\"\nswitching = \"sat\"\n",
        "[road]\nkind = \"flat\"\n[disturbance]\nkind = \"none\"\n[controller]\nkind = \"passive\"\n",
        "[road]\nkind = \"step\"\nheight = -0.01\n[controller]\nkind = \"skyhook\"\nc_ground = 20\n",
        "[road]\nkind = \"iso8608\"\nclass = \"D\"\nseed = 9\n[controller]\nkind = \"lqr\"\nq_velocity = 1e-7\nr = 1e-30\n",
        concat!(
            "[controller]\nkind = \"smc\"\nswitching = \"sigmoid\"\nboundary_layer = 0.2\n",
            "[controller.nominal]\nsprung_mass = 2.2\ntire_damping = 0\n",
            "[actuator]\nkind = \"first_order\"\ntime_constant = 0.01\nforce_limit = 40\ndelay_samples = 1\n",
            "[sensors]\nnoise = [1e-4, 0, 1e-4, 0]\nquantization = [1e-5, 0, 1e-5, 0]\nvelocity = \"difference\"\nseed = 3\n",
            "[tuning]\npopulation = 40\nobjectives = [\"aw_rms\", \"rhi\", \"max_suspension_travel\"]\n",
            "[tuning.bounds]\nalpha = [2, 20]\nk = [0, 2]\n",
            "[tuning.constraints]\nmax_suspension_travel = 0.03\nrci = 1\n",
            "[uncertainty]\nsamples = 20\nseed = 5\n",
            "[uncertainty.vehicle]\nsuspension_stiffness = { normal = [900, 45] }\nsprung_mass = { uniform = [2.0, 3.2] }\n",
            "[uncertainty.actuator]\ntime_constant = { uniform = [0.005, 0.02] }\n",
            "[uncertainty.disturbance]\namplitude = { normal = [1, 0.1] }\n",
            "[frequency]\namplitude = 0.001\nmin = 1\nmax = 10\npoints = 5\nkeep_disturbance = true\n",
        ),
    ] {
        round_trip(&parse(text), None);
    }
}

#[test]
fn every_example_scenario_round_trips() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let s = Scenario::load(&p).unwrap();
            round_trip(&s, Some(&dir));
            n += 1;
        }
    }
    assert!(n >= 6, "{n} scenarios");
}

#[test]
fn new_tables_are_typed() {
    let s = parse(concat!(
        "[controller.nominal]\nsprung_mass = 3\n",
        "[actuator]\nkind = \"first_order\"\nrate_limit = 1e4\n",
        "[sensors]\nnoise = [1e-4, 1e-3, 0, 0]\n",
        "[uncertainty.disturbance]\nfrequency = { uniform = [0.5, 2] }\n",
        "[uncertainty.vehicle]\ntire_stiffness = { normal = [2500, 100] }\nsprung_mass = { uniform = [2, 3] }\n",
    ));
    assert_eq!(s.nominal_vehicle().sprung_mass, 3.0);
    assert_eq!(s.nominal_vehicle().suspension_stiffness, 900.0);
    assert_eq!(s.nominal_model().sprung_mass, 3.0);
    assert_eq!(s.vehicle().sprung_mass, 2.45);
    assert_eq!(s.nominal_overrides(), [("sprung_mass", 3.0)]);
    assert_eq!(
        s.actuator(),
        &ActuatorSpec {
            kind: ActuatorKind::FirstOrder {
                time_constant: 0.005
            },
            force_limit: f64::INFINITY,
            rate_limit: 1e4,
            delay_samples: 0,
        }
    );
    assert_eq!(s.sensors().noise, [1e-4, 1e-3, 0.0, 0.0]);
    assert_eq!(s.sensors().seed, 1);
    // canonical order, not the file's
    let keys: Vec<String> = s
        .uncertainty()
        .parameters()
        .iter()
        .map(|(k, _)| k.name())
        .collect();
    assert_eq!(
        keys,
        [
            "vehicle.sprung_mass",
            "vehicle.tire_stiffness",
            "disturbance.frequency"
        ]
    );
    assert_eq!(
        s.uncertainty().parameters()[1].1,
        Distribution::Normal {
            mean: 2500.0,
            std: 100.0
        }
    );
    let s = parse("[controller]\nkind = \"skyhook\"\n");
    assert_eq!(
        s.controller(),
        &ControllerSpec::Skyhook(SkyhookSpec {
            c_sky: 60.0,
            c_ground: 0.0,
            replace_passive: false,
        })
    );
    let s = parse("[controller]\nkind = \"lqr\"\nq_tire = 1e5\n");
    assert_eq!(
        s.controller(),
        &ControllerSpec::Lqr(LqrSpec {
            q_acceleration: 1.0,
            q_travel: 1e4,
            q_tire: 1e5,
            q_velocity: 0.0,
            r: 1e-2
        })
    );
    s.build_controller(s.controller()).unwrap();
    assert!(s
        .lqr_gain(s.controller())
        .unwrap()
        .iter()
        .all(|k| k.is_finite()));
    assert!(s.lqr_gain(&ControllerSpec::Passive(PassiveSpec)).is_err());
}

#[test]
fn overrides_are_validated_like_the_file() {
    let s = Scenario::load_with(
        None,
        &[
            "controller.kind=smc".into(),
            "controller.k = 0.8".into(),
            "simulation.sample_time=2e-3".into(),
            "tuning.bounds.k=[0, 2]".into(),
        ],
    )
    .unwrap();
    assert_eq!(s.controller().kind(), ControllerKind::Smc);
    assert_eq!(
        s.controller(),
        &ControllerSpec::Smc(SmcSpec {
            alpha: 10.0,
            k: 0.8,
            switching: Switching::Sign,
            reference: ReferenceSpec::Zero,
        })
    );
    assert_eq!(s.sample_time(), 2e-3);
    assert_eq!(s.tuning().bound("k"), Some((0.0, 2.0)));
    let e = Scenario::load_with(None, &["controller.gain=1".into()])
        .unwrap_err()
        .0;
    assert!(
        e.contains("(with --set)") && e.contains("unknown key `gain`"),
        "{e}"
    );
    let e = Scenario::load_with(None, &["vehicle.sprung_mass=-1".into()])
        .unwrap_err()
        .0;
    assert!(
        e.contains("[vehicle] sprung_mass") && e.contains("> 0"),
        "{e}"
    );
    let e = Scenario::load_with(None, &["k=1".into()]).unwrap_err().0;
    assert!(e.contains("TABLE.KEY=VALUE"), "{e}");
    let e = Scenario::load_with(None, &["controller.k".into()])
        .unwrap_err()
        .0;
    assert!(e.contains("TABLE.KEY=VALUE"), "{e}");
    let e = Scenario::load_with(None, &["controller.k=1e400".into()])
        .unwrap_err()
        .0;
    assert!(
        e.contains("out of range") && !e.contains("found a string"),
        "{e}"
    );
    // a key of another kind through --set, like in a file
    let e = Scenario::load_with(None, &["controller.k=0.8".into()])
        .unwrap_err()
        .0;
    assert!(
        e.contains("[controller] k is a parameter of kind \"smc\", not of \"hosmc\""),
        "{e}"
    );
}

#[test]
fn errors_name_file_table_key_and_expectation() {
    let e = err("[road]\nheigth = 0.1\n");
    assert!(
        e.contains("s.toml") && e.contains("[road]") && e.contains("`heigth`"),
        "{e}"
    );
    assert!(e.contains("height"), "{e}");
    let e = err("[vehicle]\nsprung_mass = 0\n");
    assert!(
        e.contains("[vehicle] sprung_mass") && e.contains("> 0"),
        "{e}"
    );
    let e = err("[vehicle]\nsprung_mass = \"heavy\"\n");
    assert!(e.contains("expected a number (kg), found a string"), "{e}");
    let e = err("[simulation]\nsample_time = nan\n");
    assert!(e.contains("sample_time") && e.contains("finite"), "{e}");
    let e = err("[simulation]\nduration = 1.0005\n");
    assert!(
        e.contains("[simulation] duration") && e.contains("multiple"),
        "{e}"
    );
    let e = err("[controller]\nkind = \"pid\"\n");
    assert!(e.contains("\"passive\" | \"smc\" | \"hosmc\""), "{e}");
    let e = err("[wheels]\n");
    assert!(e.contains("unknown top-level key `wheels`"), "{e}");
    let e = err("[controller]\nkind = \"smc\"\nboundary_layer = 0.1\n");
    assert!(e.contains("only applies"), "{e}");
    let e = err("[tuning.bounds]\nk = [5, 1]\n");
    assert!(e.contains("[tuning.bounds] k"), "{e}");
    let e = err("road = 3\n");
    assert!(e.contains("`road` must be a table"), "{e}");
    let e = err("[road\n");
    assert!(e.contains("invalid TOML"), "{e}");
}

#[test]
fn keys_of_another_kind_are_errors_naming_the_kind() {
    for (text, needle) in [
        (
            "[controller]\nkind = \"smc\"\nk1 = 1\n",
            "s.toml: [controller] k1 is a parameter of kind \"hosmc\", not of \"smc\"",
        ),
        (
            "[controller]\nswitching = \"sat\"\n",
            "[controller] switching is a parameter of kind \"smc\", not of \"hosmc\"",
        ),
        (
            "[controller]\nboundary_layer = 0.1\n",
            "[controller] boundary_layer is a parameter of kind \"smc\", not of \"hosmc\"",
        ),
        (
            "[controller]\nkind = \"passive\"\nk1 = 1\n",
            "[controller] k1 is a parameter of kind \"hosmc\", not of \"passive\"",
        ),
        (
            "[controller]\nkind = \"skyhook\"\nalpha = 5\n",
            "[controller] alpha is a parameter of kinds \"smc\" and \"hosmc\", not of \"skyhook\"",
        ),
        (
            "[controller]\nkind = \"smc\"\nr = 1\n",
            "[controller] r is a parameter of kind \"lqr\", not of \"smc\"",
        ),
        (
            "[controller]\nkind = \"skyhook\"\n[controller.nominal]\nsprung_mass = 2\n",
            "[controller.nominal]: the controller's model is read by kinds \"smc\", \"hosmc\" and \"lqr\", not by \"skyhook\"",
        ),
        (
            "[road]\nkind = \"sine\"\nheight = 0.1\n",
            "[road] height is a parameter of kinds \"bump\" and \"step\", not of \"sine\"",
        ),
        (
            "[road]\nkind = \"flat\"\nstart = 1\n",
            "[road] start is a parameter of kinds \"bump\" and \"step\", not of \"flat\"",
        ),
        (
            "[road]\nkind = \"step\"\nlength = 1\n",
            "[road] length is a parameter of kind \"bump\", not of \"step\"",
        ),
        (
            "[road]\npath = \"r.csv\"\n",
            "[road] path is a parameter of kind \"csv\", not of \"bump\"",
        ),
        (
            "[disturbance]\nkind = \"none\"\namplitude = 1\n",
            "[disturbance] amplitude is a parameter of kind \"sine\", not of \"none\"",
        ),
        (
            "[actuator]\ntime_constant = 0.01\n",
            "[actuator] time_constant is a parameter of kind \"first_order\", not of \"ideal\"",
        ),
        (
            "[uncertainty.actuator]\ntime_constant = { uniform = [0.01, 0.02] }\n",
            "[uncertainty.actuator] time_constant is a parameter of kind \"first_order\", not of \"ideal\"",
        ),
        (
            "[disturbance]\nkind = \"none\"\n[uncertainty.disturbance]\nfrequency = { uniform = [1, 2] }\n",
            "[uncertainty.disturbance] frequency is a parameter of kind \"sine\", not of \"none\"",
        ),
    ] {
        let e = err(text);
        assert!(e.contains(needle), "{text}:\n{e}\nlacks\n{needle}");
    }
}

#[test]
fn non_physical_values_in_the_new_tables() {
    for (text, needles) in [
        (
            "[actuator]\nforce_limit = 0\n",
            &["[actuator] force_limit", "> 0 (N; inf for no limit)"][..],
        ),
        (
            "[actuator]\nrate_limit = nan\n",
            &["[actuator] rate_limit", "> 0"],
        ),
        (
            "[actuator]\nkind = \"first_order\"\ntime_constant = -1\n",
            &["[actuator] time_constant", "> 0 (s)"],
        ),
        (
            "[actuator]\ndelay_samples = -1\n",
            &[
                "[actuator] delay_samples",
                "expected an integer >= 0, found -1",
            ],
        ),
        (
            "[actuator]\ndelay_samples = 1.5\n",
            &["[actuator] delay_samples", "found a float"],
        ),
        (
            "[sensors]\nnoise = [0, -1, 0, 0]\n",
            &["[sensors] noise", ">= 0"],
        ),
        (
            "[sensors]\nquantization = [0, 0, 0]\n",
            &["[sensors] quantization", "an array of 4 numbers"],
        ),
        (
            "[sensors]\nvelocity = \"difference\"\nnoise = [1e-4, 1e-3, 0, 0]\n",
            &["[sensors] noise", "difference", "must be 0"],
        ),
        (
            "[sensors]\nvelocity = \"difference\"\nquantization = [0, 0, 0, 1e-3]\n",
            &["[sensors] quantization", "must be 0"],
        ),
        (
            "[sensors]\nvelocity = \"estimated\"\n",
            &["[sensors] velocity", "\"measured\" | \"difference\""],
        ),
        ("[sensors]\nseed = -3\n", &["[sensors] seed", ">= 0"]),
        (
            "[controller.nominal]\nsprung_mass = 0\n",
            &["[controller.nominal] sprung_mass", "> 0 (kg)"],
        ),
        (
            "[controller.nominal]\nmass = 2\n",
            &["[controller.nominal]: unknown key `mass`", "sprung_mass"],
        ),
        (
            "[controller]\nkind = \"lqr\"\nr = 0\nq_acceleration = 0\n",
            &["[controller] r", "> 0", "when q_acceleration = 0"],
        ),
        (
            "[controller]\nkind = \"lqr\"\nr = -1\n",
            &["[controller] r", ">= 0"],
        ),
        (
            "[controller]\nkind = \"skyhook\"\nc_sky = -1\n",
            &["[controller] c_sky", ">= 0 (N·s/m)"],
        ),
        (
            "[uncertainty]\nsamples = 0\n",
            &["[uncertainty] samples", ">= 1"],
        ),
        (
            "[uncertainty.vehicle]\nsprung_mass = { uniform = [3, 2] }\n",
            &["[uncertainty.vehicle] sprung_mass", "low < high"],
        ),
        (
            "[uncertainty.vehicle]\nsprung_mass = { uniform = [0, 2] }\n",
            &["[uncertainty.vehicle] sprung_mass", "> 0"],
        ),
        (
            "[uncertainty.vehicle]\ntire_damping = { normal = [5, -1] }\n",
            &["[uncertainty.vehicle] tire_damping", "std >= 0"],
        ),
        (
            "[uncertainty.vehicle]\nsprung_mass = { normal = [-1, 1] }\n",
            &["[uncertainty.vehicle] sprung_mass", "mean must be > 0"],
        ),
        (
            "[uncertainty.vehicle]\nsprung_mass = {}\n",
            &["[uncertainty.vehicle] sprung_mass", "found an empty table"],
        ),
        (
            "[uncertainty.vehicle]\nsprung_mass = { uniform = [1, 2], normal = [1, 2] }\n",
            &["[uncertainty.vehicle] sprung_mass", "not both"],
        ),
        (
            "[uncertainty.vehicle]\nwheelbase = { uniform = [1, 2] }\n",
            &["[uncertainty.vehicle]: unknown key `wheelbase`"],
        ),
        (
            "[uncertainty.road]\n",
            &[
                "[uncertainty]: unknown key `road`",
                "vehicle, actuator, disturbance",
            ],
        ),
        (
            "[frequency]\nmin = 5\nmax = 2\n",
            &["[frequency] max", "> min"],
        ),
        ("[frequency]\npoints = 1\n", &["[frequency] points", ">= 2"]),
        (
            "[frequency]\namplitude = 0\n",
            &["[frequency] amplitude", "> 0 (m)"],
        ),
        (
            "[frequency]\nkeep_disturbance = 1\n",
            &["[frequency] keep_disturbance", "true or false"],
        ),
        (
            "[tuning]\nobjectives = [\"rci\", \"comfort\"]\n",
            &[
                "[tuning] objectives",
                "unknown indicator \"comfort\"",
                "rci, rhi, cei",
            ],
        ),
        (
            "[tuning]\nobjectives = [\"rci\", \"rci\"]\n",
            &["[tuning] objectives", "\"rci\" is listed twice"],
        ),
        (
            "[tuning]\nobjectives = []\n",
            &["[tuning] objectives", "at least one"],
        ),
        (
            "[tuning]\nobjectives = \"rci\"\n",
            &[
                "[tuning] objectives",
                "unknown preset \"rci\"",
                "an array of indicator names",
            ],
        ),
        (
            "[tuning.constraints]\ntravel = 0.03\n",
            &[
                "[tuning.constraints]: unknown key `travel`",
                "max_suspension_travel",
            ],
        ),
        (
            "[tuning.constraints]\nrci = inf\n",
            &["[tuning.constraints] rci", "finite"],
        ),
        (
            "[tuning.bounds]\nq_tire = [0, 1e6]\n",
            &["[tuning.bounds] q_tire", "> 0", "log10"],
        ),
        (
            "[tuning.bounds]\nc_sky = [-1, 10]\n",
            &["[tuning.bounds] c_sky", ">= 0"],
        ),
    ] {
        let e = err(text);
        for n in needles {
            assert!(e.contains(n), "{text}:\n{e}\nlacks `{n}`");
        }
    }
}

#[test]
fn with_constructors_check_what_they_change() {
    let s = Scenario::paper();
    let smc = s
        .with_controller(ControllerSpec::default_for(ControllerKind::Smc))
        .unwrap();
    assert_eq!(smc.controller().kind(), ControllerKind::Smc);
    let e = s
        .with_controller(ControllerSpec::Smc(SmcSpec {
            alpha: -1.0,
            k: 1.0,
            switching: Switching::Sign,
            reference: ReferenceSpec::Zero,
        }))
        .unwrap_err()
        .0;
    assert!(e.contains("[controller] alpha") && e.contains("> 0"), "{e}");
    assert_eq!(s.with_sample_time(2e-3).unwrap().sample_time(), 2e-3);
    let e = s.with_sample_time(3e-3).unwrap_err().0;
    assert!(
        e.contains("[simulation] duration") && e.contains("multiple"),
        "{e}"
    );
    assert!(s.with_sample_time(0.0).is_err());
    assert!(s
        .with_stability_constraint(true)
        .tuning()
        .stability_constraint());
    // a drawn plant keeps the controller's model, and replays through its TOML
    let d = s.with_parameter(ParamKey::SprungMass, 3.0).unwrap();
    assert_eq!(d.vehicle().sprung_mass, 3.0);
    assert_eq!(d.nominal_vehicle().sprung_mass, 2.45);
    round_trip(&d, None);
    let d = s
        .with_parameter(ParamKey::DisturbanceAmplitude, 2.0)
        .unwrap();
    assert_eq!(d.disturbance().bound(), 2.0);
    assert!(s.with_parameter(ParamKey::UnsprungMass, 0.0).is_err());
    assert!(s
        .with_parameter(ParamKey::ActuatorTimeConstant, 0.01)
        .is_err());
    // a kind without a model drops [controller.nominal] with the old controller, and
    // the result is a valid scenario again (no nominal table for a passive car)
    let nominal = parse("[controller.nominal]\nsprung_mass = 2\n");
    let passive = nominal
        .with_controller(ControllerSpec::Passive(PassiveSpec))
        .unwrap();
    assert!(passive.nominal_overrides().is_empty());
    round_trip(&passive, None);
    let back = passive
        .with_controller(ControllerSpec::default_for(ControllerKind::Hosmc))
        .unwrap();
    assert_eq!(back.nominal_vehicle().sprung_mass, 2.45);
}

#[test]
fn the_nominal_model_feeds_the_controller() {
    let s = parse("[controller.nominal]\nsprung_mass = 3\nsuspension_damping = 9\n");
    let m = s.nominal_model();
    assert_eq!(
        (m.sprung_mass, m.suspension_stiffness, m.suspension_damping),
        (3.0, 900.0, 9.0)
    );
    let plain = Scenario::paper();
    let a = plain.build_controller(plain.controller()).unwrap();
    let b = s.build_controller(s.controller()).unwrap();
    assert_ne!(a, b);
}

#[test]
fn a_csv_road_with_a_byte_order_mark() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("r.csv"),
        b"\xEF\xBB\xBFtime_s,height_m\r\n0,0\r\n\"1\",0.01\r\n",
    )
    .unwrap();
    let f = d.path().join("s.toml");
    std::fs::write(&f, "[road]\nkind = \"csv\"\npath = \"r.csv\"\n").unwrap();
    let s = Scenario::load(&f).unwrap();
    assert_eq!(s.road_spec().kind(), "csv");
    assert_eq!(s.road_spec().csv_source().unwrap().path, "r.csv");
    round_trip(&s, Some(d.path()));
    std::fs::write(d.path().join("r.csv"), "time_s,height_m\n0,0\n1,zero\n").unwrap();
    let e = Scenario::load(&f).unwrap_err().0;
    assert!(
        e.contains("r.csv: line 3: height_m `zero`") && e.contains("s.toml"),
        "{e}"
    );
}

/// A `table` road is the `csv` road of the same knots: the same model road, so the
/// same run bit for bit (the road file's reader and the arrays meet in one `Table`); it
/// round-trips, and a road built in code is written as one.
#[test]
fn a_table_road_is_the_csv_road_of_its_knots() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("r.csv"),
        "time_s,height_m\n0.5,0\n0.6,0.03\n1.2,0.03\n1.3,0\n",
    )
    .unwrap();
    let csv = Scenario::parse(
        "[road]\nkind = \"csv\"\npath = \"r.csv\"\n[simulation]\nduration = 2.0\n",
        "c.toml",
        Some(d.path()),
    )
    .unwrap();
    let table = parse(
        "[road]\nkind = \"table\"\ntime_s = [0.5, 0.6, 1.2, 1.3]\nheight_m = [0, 0.03, 0.03, 0]\n[simulation]\nduration = 2.0\n",
    );
    assert_eq!(table.road_spec().kind(), "table");
    assert_eq!(table.road(), csv.road());
    let a = crate::simulate::run(&csv, csv.controller()).unwrap();
    let b = crate::simulate::run(&table, table.controller()).unwrap();
    assert_eq!(a.trace, b.trace);
    assert_eq!(a.indicators, b.indicators);
    round_trip(&table, None);
    // a tabulated road given in code has no file: its knots are written
    let mut coded = Scenario::paper();
    coded.road = RoadSpec::from(csv.road().clone());
    let text = coded.to_toml();
    assert!(text.contains("kind = \"table\""), "{text}");
    round_trip(&coded, None);
}

#[test]
fn a_table_road_names_what_is_wrong_with_its_knots() {
    for (text, expected) in [
        (
            "[road]\nkind = \"table\"\nheight_m = [0, 1]\n",
            "[road] time_s: missing; expected an array",
        ),
        (
            "[road]\nkind = \"table\"\ntime_s = [0, 1]\n",
            "[road] height_m: missing",
        ),
        (
            "[road]\nkind = \"table\"\ntime_s = [0, 1, 2]\nheight_m = [0, 1]\n",
            "[road] height_m: has 2 heights for the 3 times of time_s",
        ),
        (
            "[road]\nkind = \"table\"\ntime_s = [0, 2, 1]\nheight_m = [0, 1, 0]\n",
            "[road] time_s: row 3: time 1 is not greater than the previous time 2",
        ),
        (
            "[road]\nkind = \"table\"\ntime_s = [0]\nheight_m = [0]\n",
            "at least two rows",
        ),
        (
            "[road]\nkind = \"table\"\ntime_s = [0, \"1\"]\nheight_m = [0, 0]\n",
            "time_s",
        ),
        (
            "[road]\ntime_s = [0, 1]\nheight_m = [0, 0]\n",
            "time_s is a parameter of kind \"table\", not of \"bump\"",
        ),
    ] {
        let e = err(text);
        assert!(
            e.contains(expected) && e.starts_with("s.toml"),
            "{text}: {e}"
        );
    }
}

#[test]
fn per_kind_bounds_are_read_by_their_kind_only_and_round_trip() {
    let s = parse(
        "[tuning.bounds]\nk = [0.0, 2.0]\nalpha = [1.0, 20.0]\n\n[tuning.bounds.hosmc]\nalpha = [2.0, 30.0]\n\n[tuning.bounds.lqr]\nq_velocity = [0.1, 10.0]\n",
    );
    let t = s.tuning();
    assert_eq!(
        t.bounds_for(ControllerKind::Smc),
        [("k", (0.0, 2.0)), ("alpha", (1.0, 20.0))]
    );
    // the kind's own table overrides [tuning.bounds] for that kind
    assert_eq!(
        t.bounds_for(ControllerKind::Hosmc),
        [("k", (0.0, 2.0)), ("alpha", (2.0, 30.0))]
    );
    assert_eq!(
        t.bounds_for(ControllerKind::Lqr),
        [
            ("k", (0.0, 2.0)),
            ("alpha", (1.0, 20.0)),
            ("q_velocity", (0.1, 10.0))
        ]
    );
    assert!(t.bounds_for(ControllerKind::Skyhook).len() == 2);
    // the resolved scenario writes the tables and reads back to the same bounds
    let again = parse(&s.to_toml());
    for kind in [
        ControllerKind::Smc,
        ControllerKind::Hosmc,
        ControllerKind::Lqr,
    ] {
        assert_eq!(
            again.tuning().bounds_for(kind),
            t.bounds_for(kind),
            "{kind:?}"
        );
    }
}

#[test]
fn a_bound_in_the_wrong_kinds_table_is_refused_by_name() {
    let e = err("[tuning.bounds.skyhook]\nq_velocity = [0.1, 10.0]\n");
    assert!(
        e.contains("[tuning.bounds.skyhook] q_velocity")
            && e.contains("not a parameter that skyhook tunes")
            && e.contains("c_sky, c_ground"),
        "{e}"
    );
    let e = err("[tuning.bounds.lqr]\nq_velocity = [10.0, 0.1]\n");
    assert!(e.contains("[tuning.bounds.lqr] q_velocity"), "{e}");
    let e = err("[tuning.bounds.lqr]\nqq = [0.1, 10.0]\n");
    assert!(e.contains("[tuning.bounds.lqr]: unknown key `qq`"), "{e}");
    // `[tuning.bounds]` lists every tuned parameter and the kinds' tables
    let e = err("[tuning.bounds]\nkk = [0, 1]\n");
    assert!(
        e.contains(
            "[tuning.bounds]: unknown key `kk`; expected one of: k, alpha, k1, k2, c_sky, \
             c_ground, q_acceleration, q_travel, q_tire, q_velocity, r, smc, hosmc, skyhook, lqr"
        ),
        "{e}"
    );
    let e = err("[tuning.bounds]\npassive = { k = [0, 1] }\n");
    assert!(e.contains("[tuning.bounds]: unknown key `passive`"), "{e}");
}

/// Scenario text that is not a file (Python's `Scenario.from_dict`) runs: it is named in
/// messages but no file of that name is read or hashed (issue 25: `simulate` failed with
/// "<dict>: cannot read").
#[test]
fn text_scenarios_run_and_read_no_file_of_their_name() {
    let s = Scenario::parse_with("[simulation]\nduration = 1.5\n", "<dict>", None, &[]).unwrap();
    assert_eq!(s.source(), None);
    assert_eq!(s.file_name(), "<dict>");
    let run = crate::simulate::run(&s, s.controller()).unwrap();
    assert_eq!(run.trace.len(), 1501);
    assert!(crate::output::input_files(&s).unwrap().is_empty());
    let e = Scenario::parse_with("[simulation]\nduration = -1\n", "<dict>", None, &[])
        .unwrap_err()
        .0;
    assert!(e.starts_with("<dict>: [simulation] duration"), "{e}");
}

#[test]
fn sensor_arrays_have_one_entry_per_signal() {
    let err = |text: &str| Scenario::parse(text, "f.toml", None).unwrap_err().0;
    assert_eq!(
        err("[sensors]\nnoise = [1, 2]\n"),
        "f.toml: [sensors] noise: expected an array of 4 numbers (m, m/s, m, m/s), found an array of 2"
    );
    assert_eq!(
        err("[sensors]\nsignals = [\"ys_ddot\", \"suspension_travel\"]\nquantization = [0]\n[estimator]\nkind = \"kalman\"\n"),
        "f.toml: [sensors] quantization: expected an array of 2 numbers, one per signal (m/s², m), found an array of 1"
    );
}

#[test]
fn compare_cases_replace_whole_tables_and_keep_the_controllers_model() {
    let base = "[controller]\nkind = \"lqr\"\nr = 1e-3\n[controller.nominal]\nsprung_mass = 2.5\n\
                [actuator]\nkind = \"first_order\"\ntime_constant = 0.005\nforce_limit = 40.0\n";
    let s = parse(&format!(
        "{base}[compare]\ncontrollers = [\"sky\", \"lqr\", \"ideal-smc\"]\n\
         [compare.cases.sky]\ncontroller = {{ kind = \"skyhook\", c_sky = 80.0 }}\n\
         [compare.cases.ideal-smc.controller]\nkind = \"smc\"\n\
         [compare.cases.ideal-smc.actuator]\nkind = \"ideal\"\n"
    ));
    let alone = parse(base);
    let c = s.compare();
    assert_eq!(
        c.controllers.as_deref(),
        Some(&["sky".to_string(), "lqr".into(), "ideal-smc".into()][..])
    );
    let names: Vec<&str> = c.cases.iter().map(|x| x.name.as_str()).collect();
    assert_eq!(names, ["ideal-smc", "sky"]);
    // the scenario itself is the file without [compare]
    assert_eq!(s.without_compare(), alone);
    // a controller without a model drops the scenario's; the actuator stays
    let sky = c.case("sky").unwrap();
    assert_eq!(sky.tables, ["controller"]);
    assert_eq!(sky.scenario.controller().parameter("c_sky"), Some(80.0));
    assert_eq!(sky.scenario.actuator(), alone.actuator());
    assert_eq!(sky.scenario.nominal_vehicle(), *alone.vehicle());
    assert_eq!(
        *sky.scenario,
        alone.with_controller(*sky.scenario.controller()).unwrap()
    );
    // one with a model inherits the scenario's [controller.nominal]
    let smc = c.case("ideal-smc").unwrap();
    assert_eq!(smc.tables, ["controller", "actuator"]);
    assert_eq!(smc.scenario.nominal_vehicle().sprung_mass, 2.5);
    assert_eq!(smc.scenario.actuator(), &ActuatorSpec::IDEAL);
    assert_eq!(smc.scenario.vehicle(), alone.vehicle());
    assert_eq!(smc.scenario.compare(), &CompareSpec::default());
    round_trip(&s, None);
}

#[test]
fn compare_cases_are_checked_as_scenarios_and_named_like_files() {
    let case = |name: &str, body: &str| err(&format!("[compare.cases.{name}]\n{body}"));
    let e = case("smc", "actuator = { kind = \"ideal\" }\n");
    assert!(
        e.contains("[compare.cases.smc]") && e.contains("controller kind"),
        "{e}"
    );
    let e = case("Fast", "actuator = { kind = \"ideal\" }\n");
    assert!(e.contains("lowercase"), "{e}");
    let e = case("x-tuned", "actuator = { kind = \"ideal\" }\n");
    assert!(e.contains("-tuned"), "{e}");
    let e = case("x", "");
    assert!(e.contains("at least one of the tables"), "{e}");
    let e = case("x", "vehicle = { sprung_mass = 3.0 }\n");
    assert!(
        e.contains("[compare.cases.x]") && e.contains("`vehicle`"),
        "{e}"
    );
    let e = case(
        "x",
        "actuator = { kind = \"ideal\", time_constant = 0.1 }\n",
    );
    assert!(
        e.starts_with("s.toml [compare.cases.x]: [actuator] time_constant"),
        "{e}"
    );
    let e = err("[compare]\ncontrollers = [\"lqr\", \"y\"]\n");
    assert!(
        e.contains("controllers[1]") && e.contains("`y`") && e.contains("(it has none)"),
        "{e}"
    );
    let e = err("[compare]\ncontrollers = [\"lqr\", \"lqr\"]\n");
    assert!(e.contains("twice"), "{e}");
    let e = err("[compare]\ncontrollers = []\n");
    assert!(e.contains("at least one"), "{e}");
    let e = err("[compare]\ncases = 3\n");
    assert_eq!(
        e,
        "s.toml: `compare.cases` must be a table, found an integer"
    );
}

#[test]
fn objective_presets_name_the_paper_and_the_comfort_sets() {
    let s = parse("[tuning]\nobjectives = \"comfort\"\n");
    assert_eq!(
        s.tuning().objectives(),
        ["aw_rms", "rhi", "max_suspension_travel"]
    );
    round_trip(&s, None);
    let p = parse("[tuning]\nobjectives = \"paper\"\n");
    assert_eq!(p.tuning().objectives(), PAPER_OBJECTIVES);
    assert_eq!(p, Scenario::paper());
    // the half car has the same three indicators
    let h = parse("[vehicle]\nmodel = \"half_car\"\n[tuning]\nobjectives = \"comfort\"\n");
    assert_eq!(h.tuning().objectives(), COMFORT_OBJECTIVES);
    let e = err("[tuning]\nobjectives = \"comfy\"\n");
    assert!(
        e.starts_with("s.toml: [tuning] objectives: unknown preset \"comfy\"")
            && e.contains("\"comfort\" (aw_rms, rhi, max_suspension_travel)"),
        "{e}"
    );
    let e = err("[tuning]\nobjectives = 3\n");
    assert!(
        e.contains("\"paper\", \"comfort\" or an array of indicator names"),
        "{e}"
    );
    let e = err("[tuning]\nobjectives = [\"aw_rms\", 3]\n");
    assert!(e.contains("objectives[1]"), "{e}");
}
