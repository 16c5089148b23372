//! The half car (docs/model.md §14) through the binary: `simulate` writes the §14
//! indicators and trace columns, `check` resolves the scenario and round-trips, bad
//! inputs are refused with the key named (exit status 2, nothing written), and `tune`,
//! `frequency`, `robustness` and `compare` run it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ridelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Run `simulate` on the half car of `scenarios/half-car.toml` with `set` overrides.
fn simulate(dir: &Path, set: &[&str]) -> Output {
    let file = scenarios().join("half-car.toml");
    let mut args = vec![
        "simulate",
        file.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ];
    for s in set {
        args.extend(["--set", s]);
    }
    ridelab(&args)
}

#[test]
fn simulate_writes_the_half_car_indicators_and_trace() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let o = simulate(&out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("indicators.json")).unwrap())
            .unwrap();
    assert_eq!(j["model"], "half_car");
    for key in [
        "rci",
        "pitch_rci",
        "aw_rms",
        "vdv",
        "mtvv",
        "crest_factor",
        "rhi_front",
        "rhi_rear",
        "cei_front",
        "cei_rear",
        "ci_front",
        "ci_rear",
        "max_suspension_travel_front",
        "max_suspension_travel_rear",
        "rhi",
        "cei",
        "ci",
        "max_suspension_travel",
        "psi1",
        "psi2",
        "psi4",
        "psi5",
    ] {
        assert!(
            j[key].as_f64().is_some_and(f64::is_finite),
            "{key}: {}",
            j[key]
        );
        assert!(j["units"][key].is_string(), "unit of {key}");
    }
    assert!(j["psi3"].is_u64());
    // the pairs of §14
    let pair = |f: f64, r: f64| ((f * f + r * r) / 2.0).sqrt();
    let v = |k: &str| j[k].as_f64().unwrap();
    assert!((v("rhi") - pair(v("rhi_front"), v("rhi_rear"))).abs() <= 1e-15 * v("rhi"));
    assert_eq!(v("psi2"), v("ci"));
    assert_eq!(
        v("max_suspension_travel"),
        v("max_suspension_travel_front").max(v("max_suspension_travel_rear"))
    );
    assert!((v("rear_delay") - 0.14).abs() < 1e-15);
    let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with(
            "t,z,z_dot,theta,theta_dot,zf,zf_dot,zr,zr_dot,y_front,y_rear,u_front,u_rear,d,\
             z_ddot,theta_ddot,travel_front,travel_rear,tire_force_front,tire_force_rear"
        ),
        "{header}"
    );
    assert!(header.ends_with(",a_w"), "{header}");
    assert_eq!(csv.lines().count(), 1 + 5001);
    // the rear wheel meets the bump 140 samples after the front one
    let col = |name: &str| header.split(',').position(|c| c == name).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let (yf, yr) = (col("y_front"), col("y_rear"));
    assert_eq!(rows[1100][yf], rows[1240][yr]);
    assert!(rows[1100][yf] > 0.0 && rows[1100][yr] == 0.0);
}

#[test]
fn every_controller_runs_and_lqr_reports_its_gain() {
    let d = tempfile::tempdir().unwrap();
    // the default half car (every key of §14 at its default) over the paper's bump
    let file = d.path().join("car.toml");
    std::fs::write(
        &file,
        "[vehicle]\nmodel = \"half_car\"\n[simulation]\nduration = 3.0\n",
    )
    .unwrap();
    for (kind, extra) in [
        ("passive", vec![]),
        ("skyhook", vec!["controller.c_sky=1500"]),
        ("smc", vec!["controller.k=2.0"]),
        ("hosmc", vec![]),
        (
            "lqr",
            vec!["controller.q_pitch_acceleration=2.0", "controller.r=1e-6"],
        ),
    ] {
        let out = d.path().join(kind);
        let kind_set = format!("controller.kind={kind}");
        let mut a = vec![
            "simulate",
            file.to_str().unwrap(),
            "--no-trace",
            "--out",
            out.to_str().unwrap(),
            "--set",
            &kind_set,
        ];
        for s in &extra {
            a.extend(["--set", s]);
        }
        let o = ridelab(&a);
        assert!(o.status.success(), "{kind}: {}", stderr(&o));
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("indicators.json")).unwrap())
                .unwrap();
        assert_eq!(j["controller"], kind);
        assert!(!out.join("trace.csv").exists());
        if kind == "lqr" {
            let k = j["lqr_gain"].as_array().expect("the 2 × 8 gain");
            assert_eq!(k.len(), 2);
            assert!(k.iter().all(|r| r.as_array().unwrap().len() == 8));
        } else {
            assert!(j.get("lqr_gain").is_none());
        }
    }
    // q_pitch_acceleration is the half car's LQR's
    let o = ridelab(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        d.path().join("x").to_str().unwrap(),
        "--set",
        "controller.q_pitch_acceleration=2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("q_pitch_acceleration"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn check_resolves_and_round_trips_the_half_car() {
    let file = scenarios().join("half-car.toml");
    let o = ridelab(&["check", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("model = \"half_car\"") && text.contains("speed = 20.0"));
    let d = tempfile::tempdir().unwrap();
    let again = d.path().join("resolved.toml");
    std::fs::write(&again, text.as_bytes()).unwrap();
    let o2 = ridelab(&["check", again.to_str().unwrap()]);
    assert!(o2.status.success(), "{}", stderr(&o2));
    // the same resolved scenario: the same fingerprint
    let fp = |s: &str| {
        s.lines()
            .next()
            .unwrap()
            .split("fingerprint ")
            .nth(1)
            .unwrap()
            .to_string()
    };
    assert_eq!(fp(&text), fp(&String::from_utf8_lossy(&o2.stdout)));
}

#[test]
fn bad_half_car_inputs_name_the_key() {
    let d = tempfile::tempdir().unwrap();
    for (set, wants) in [
        (
            "vehicle.tire_stiffness=1e5",
            "[vehicle] tire_stiffness: is a key of the quarter car",
        ),
        ("vehicle.front_distance=0", "[vehicle] front_distance"),
        ("vehicle.pitch_inertia=-1", "[vehicle] pitch_inertia"),
        ("road.speed=0", "[road] speed"),
        ("vehicle.model=\"tricycle\"", "[vehicle] model"),
        (
            "controller.nominal.sprung_mass=700",
            "[controller.nominal]: the controller's model is read by kinds \"smc\", \"hosmc\" and \"lqr\"",
        ),
    ] {
        let out = d.path().join("never");
        let o = simulate(&out, &[set]);
        assert_eq!(o.status.code(), Some(2), "{set}: {}", stderr(&o));
        assert!(stderr(&o).contains(wants), "{set}: {}", stderr(&o));
        assert!(!out.join("indicators.json").exists());
    }
    // a half-car key on the quarter car
    let out = d.path().join("q");
    let o = ridelab(&[
        "simulate",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "vehicle.pitch_inertia=10",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("[vehicle] pitch_inertia: is a key of the half car"),
        "{}",
        stderr(&o)
    );
}

/// `compare` on the half car, tuned and on drawn plants, with a small budget: every
/// case's indicators in `results.json` are those `simulate` gives on the scenario file
/// the report wrote for it, bit for bit; each tuned case runs its front's compromise
/// (the gains in `results.json` are the compromise's decision variables); the report
/// tables show the half car's own indicators.
#[test]
fn compare_on_the_half_car_replays_through_simulate() {
    let d = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(scenarios().join("half-car.toml")).unwrap();
    let file = d.path().join("half-car-uncertain.toml");
    std::fs::write(
        &file,
        format!(
            "{base}\n[uncertainty]\nseed = 4\n\n[uncertainty.vehicle]\nsprung_mass = {{ uniform = [600.0, 780.0] }}\nrear_suspension_stiffness = {{ uniform = [20000.0, 24000.0] }}\n"
        ),
    )
    .unwrap();
    let out = d.path().join("o");
    let r = ridelab(&[
        "compare",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--controllers",
        "passive,skyhook,lqr,hosmc",
        "--tune",
        "--pop",
        "8",
        "--gen",
        "2",
        "--samples",
        "3",
        "--set",
        "simulation.duration=2",
        "--set",
        "frequency.points=4",
        "--set",
        "tuning.objectives=[\"aw_rms\", \"pitch_rci\", \"max_suspension_travel\"]",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let cases = results["cases"].as_array().unwrap();
    let ids: Vec<&str> = cases.iter().map(|c| c["id"].as_str().unwrap()).collect();
    assert_eq!(
        ids,
        [
            "passive",
            "skyhook",
            "lqr",
            "hosmc",
            "skyhook-tuned",
            "lqr-tuned",
            "hosmc-tuned"
        ]
    );
    for case in cases {
        let id = case["id"].as_str().unwrap();
        let sim_out = d.path().join("sim").join(id);
        let o = ridelab(&[
            "simulate",
            out.join(case["scenario_file"].as_str().unwrap())
                .to_str()
                .unwrap(),
            "--out",
            sim_out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{id}: {}", stderr(&o));
        let sim: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(sim_out.join("indicators.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(sim["model"], "half_car", "{id}");
        let mine = case["indicators"].as_object().unwrap();
        // the 23 indicators of §14 and the comfort reactions
        assert_eq!(mine.len(), 24, "{id}: {mine:?}");
        for (key, v) in mine {
            if key != "comfort_reactions" {
                assert_eq!(v, &sim[key], "{id} {key}");
            }
        }
        assert!(mine.contains_key("pitch_rci"), "{id}");
        assert_eq!(case["gains"], sim["gains"], "{id}");
        assert_eq!(case["warnings"], sim["warnings"], "{id}");
        if id.starts_with("lqr") {
            assert_eq!(case["lqr_gain"], sim["lqr_gain"], "{id}");
            assert_eq!(case["lqr_gain"].as_array().unwrap().len(), 2, "{id}");
        }
    }
    // each tuned case runs its tuning's compromise
    for t in results["tunings"].as_array().unwrap() {
        let kind = t["controller"].as_str().unwrap();
        assert_eq!(
            t["objectives"],
            serde_json::json!(["aw_rms", "pitch_rci", "max_suspension_travel"])
        );
        let case = cases
            .iter()
            .find(|c| c["id"] == format!("{kind}-tuned"))
            .unwrap();
        let x = t["compromise_x"].as_array().unwrap();
        let names = t["variables"].as_array().unwrap();
        for (name, v) in names.iter().zip(x) {
            let name = name.as_str().unwrap();
            // lqr's variables are log10 of its weights
            let (key, value) = match name.strip_prefix("log10_") {
                Some(k) => (k, 10f64.powf(v.as_f64().unwrap())),
                None => (name, v.as_f64().unwrap()),
            };
            let g = case["gains"][key].as_f64().unwrap();
            assert_eq!(g.to_bits(), value.to_bits(), "{kind} {key}");
        }
    }
    // the same three plants for every case
    assert_eq!(results["robustness"]["samples"], 3);
    assert_eq!(
        results["robustness"]["cases"].as_array().unwrap().len(),
        cases.len()
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for s in [
        "pitch RCI (rad/s²)",
        "max travel, front (mm)",
        "## Robustness",
    ] {
        assert!(md.contains(s), "report.md lacks {s}");
    }
    assert!(
        !md.contains("ys − yus"),
        "the quarter car's symbols in the half car's report"
    );
    for f in [
        "time-responses.svg",
        "frequency.svg",
        "indicators.svg",
        "report.html",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

#[test]
fn the_sampling_warning_uses_the_half_cars_own_modes() {
    // the half car's wheel hop: about sqrt((ktf + ksf)/mf)/2π = 11.75 Hz front (the
    // rear's is 11.18 Hz), not the paper rig's 9.4 Hz
    let file = scenarios().join("half-car.toml");
    let o = ridelab(&[
        "check",
        file.to_str().unwrap(),
        "--set",
        "simulation.sample_time=0.02",
        "--set",
        "simulation.duration=4",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    let at = e.find("fastest mode (").expect("the sampling warning") + "fastest mode (".len();
    let f: f64 = e[at..].split(' ').next().unwrap().parse().unwrap();
    assert!((11.0..12.0).contains(&f), "{f} Hz: {e}");
}

/// `tune` on the half car with `threads`, objectives of §14 only; the folder.
fn tune_half_car(dir: &Path, threads: &str) -> PathBuf {
    let file = scenarios().join("half-car.toml");
    let out = dir.join(format!("tune-{threads}"));
    let o = ridelab(&[
        "tune",
        file.to_str().unwrap(),
        "--controller",
        "hosmc",
        "--pop",
        "8",
        "--gen",
        "3",
        "--threads",
        threads,
        "--quiet",
        "--set",
        r#"tuning.objectives=["aw_rms", "pitch_rci", "max_suspension_travel"]"#,
        "--set",
        "simulation.duration=2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    out
}

#[test]
fn tuning_the_half_car_is_deterministic_and_its_compromise_replays_in_simulate() {
    let d = tempfile::tempdir().unwrap();
    let one = tune_half_car(d.path(), "1");
    let two = tune_half_car(d.path(), "2");
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    // the same front for any thread count
    assert_eq!(read(&one.join("pareto.csv")), read(&two.join("pareto.csv")));
    let pareto = read(&one.join("pareto.csv"));
    let header: Vec<&str> = pareto.lines().next().unwrap().split(',').collect();
    for col in [
        "k1",
        "k2",
        "aw_rms",
        "pitch_rci",
        "max_suspension_travel",
        "rhi_front",
        "ci_rear",
    ] {
        assert!(header.contains(&col), "pareto.csv has {col}: {header:?}");
    }
    let c: serde_json::Value = serde_json::from_str(&read(&one.join("compromise.json"))).unwrap();
    assert_eq!(c["controller"], "hosmc");
    assert_eq!(c["units"]["indicators.pitch_rci"], "rad/s^2");
    // the compromise's gains through `simulate` give its indicators to the last bit: the
    // scenario with its [controller] table replaced by them
    let gain = |k: &str| c["gains"][k].to_string();
    let text = read(&scenarios().join("half-car.toml"));
    let (head, tail) = text.split_once("[controller]").unwrap();
    let rest = &tail[tail.find("\n[").unwrap()..];
    let file = d.path().join("compromise.toml");
    std::fs::write(
        &file,
        format!(
            "{head}[controller]\nkind = \"hosmc\"\nalpha = {}\nk1 = {}\nk2 = {}\n{rest}",
            gain("alpha"),
            gain("k1"),
            gain("k2")
        ),
    )
    .unwrap();
    let sim = d.path().join("sim");
    let o = ridelab(&[
        "simulate",
        file.to_str().unwrap(),
        "--set",
        "simulation.duration=2",
        "--no-trace",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&read(&sim.join("indicators.json"))).unwrap();
    let indicators = c["indicators"].as_object().unwrap();
    assert_eq!(indicators.len(), 23);
    for (k, v) in indicators {
        assert_eq!(&j[k], v, "{k}");
    }
    // the objectives are those indicators
    for k in ["aw_rms", "pitch_rci", "max_suspension_travel"] {
        assert_eq!(c["objectives"][k], j[k], "{k}");
    }
}

#[test]
fn tuning_objectives_are_the_cars_own_indicators() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    // a quarter-car indicator on the half car, and the reverse
    for (file, name) in [
        ("half-car.toml", "rms_suspension_travel"),
        ("paper.toml", "pitch_rci"),
    ] {
        let f = scenarios().join(file);
        let o = ridelab(&[
            "tune",
            f.to_str().unwrap(),
            "--controller",
            "smc",
            "--set",
            &format!("tuning.objectives=[\"{name}\"]"),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("[tuning] objectives") && e.contains(name), "{e}");
        assert!(!out.join("pareto.csv").exists());
    }
}

#[test]
fn frequency_on_the_half_car_writes_both_axles_and_the_exact_passive_response() {
    let d = tempfile::tempdir().unwrap();
    let file = scenarios().join("half-car.toml");
    let out = d.path().join("f");
    let o = ridelab(&[
        "frequency",
        file.to_str().unwrap(),
        "--controllers",
        "passive,skyhook",
        "--set",
        "frequency.points=4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("frequency-passive.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(
        header,
        "frequency_hz,z,z_ddot,travel_front,tire_force_front,u_front,theta_ddot,travel_rear,\
         tire_force_rear,u_rear,z_exact,z_ddot_exact,travel_front_exact,tire_force_front_exact,\
         theta_ddot_exact,travel_rear_exact,tire_force_rear_exact"
    );
    assert_eq!(csv.lines().count(), 5);
    let sky = std::fs::read_to_string(out.join("frequency-skyhook.csv")).unwrap();
    assert!(!sky.lines().next().unwrap().contains("_exact"));
    let svg = std::fs::read_to_string(out.join("frequency.svg")).unwrap();
    assert!(svg.contains("pitch acceleration"), "the half car's panels");
    assert!(String::from_utf8_lossy(&o.stdout).contains("|z̈/yf|"));
}

/// `scenarios/half-car.toml` (2 s) with `[uncertainty]` drawing half-car keys.
fn uncertain_half_car(dir: &Path, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(scenarios().join("half-car.toml")).unwrap();
    let file = dir.join("uncertain.toml");
    std::fs::write(
        &file,
        format!(
            "{text}\n[uncertainty.vehicle]\nsprung_mass = {{ uniform = [600.0, 800.0] }}\n\
             pitch_inertia = {{ normal = [1222.0, 100.0] }}\n\
             rear_suspension_damping = {{ uniform = [800.0, 1500.0] }}\n{extra}"
        )
        .replace("duration = 5.0", "duration = 2.0"),
    )
    .unwrap();
    file
}

#[test]
fn robustness_on_the_half_car_draws_its_keys_and_each_sample_replays_in_simulate() {
    let d = tempfile::tempdir().unwrap();
    let file = uncertain_half_car(d.path(), "");
    let f = file.to_str().unwrap();
    let run = |threads: &str, out: &Path, more: &[&str]| {
        let mut args = vec![
            "robustness",
            f,
            "--samples",
            "5",
            "--controllers",
            "skyhook,passive",
            "--threads",
            threads,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(more);
        let o = ridelab(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    let (one, two) = (d.path().join("one"), d.path().join("two"));
    run("1", &one, &["--write-scenario", "3"]);
    run("2", &two, &[]);
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    assert_eq!(
        read(&one.join("samples.csv")),
        read(&two.join("samples.csv"))
    );
    let csv = read(&one.join("samples.csv"));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for col in [
        "vehicle.sprung_mass",
        "vehicle.pitch_inertia",
        "vehicle.rear_suspension_damping",
        "pitch_rci",
        "rhi_rear",
        "aw_rms",
    ] {
        assert!(header.contains(&col), "{col}: {header:?}");
    }
    assert_eq!(csv.lines().count(), 1 + 2 * 5);
    let summary: serde_json::Value =
        serde_json::from_str(&read(&one.join("summary.json"))).unwrap();
    assert_eq!(summary["units"]["indicators.pitch_rci"], "rad/s^2");
    // sample 3's skyhook row replays through simulate bit for bit
    let row: Vec<&str> = csv
        .lines()
        .find(|l| l.starts_with("skyhook,3,"))
        .unwrap()
        .split(',')
        .collect();
    let sim = d.path().join("sim");
    let o = ridelab(&[
        "simulate",
        one.join("sample-3-skyhook.toml").to_str().unwrap(),
        "--no-trace",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&read(&sim.join("indicators.json"))).unwrap();
    for (name, cell) in header.iter().zip(&row) {
        if let Some(v) = j.get(*name).and_then(|v| v.as_f64()) {
            assert_eq!(cell.parse::<f64>().unwrap(), v, "{name}");
        }
    }
    assert_eq!(j["model"], "half_car");
}

#[test]
fn robustness_refuses_the_quarter_cars_keys_on_a_half_car() {
    let d = tempfile::tempdir().unwrap();
    let file = uncertain_half_car(d.path(), "tire_stiffness = { uniform = [1.0e5, 2.0e5] }\n");
    let out = d.path().join("o");
    let o = ridelab(&[
        "robustness",
        file.to_str().unwrap(),
        "--samples",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("[uncertainty.vehicle]") && e.contains("tire_stiffness"),
        "{e}"
    );
    assert!(!out.join("samples.csv").exists());
}
