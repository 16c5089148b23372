//! Warnings through the binary: every class of `ridelab_study::warnings` fires on an input that
//! provokes it (on standard error, in `indicators.json` / `compromise.json`, exit status
//! 0), and none fires on the paper scenario with any controller.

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

fn codes(doc: &serde_json::Value) -> Vec<String> {
    doc["warnings"]
        .as_array()
        .expect("a warnings list")
        .iter()
        .map(|w| {
            assert!(w["message"].is_string() && w["check"].is_string(), "{w}");
            w["code"].as_str().unwrap().to_string()
        })
        .collect()
}

/// `simulate` with `args` (a scenario file and `--set`s), no trace: the warnings' codes
/// of indicators.json and standard error.
fn simulate(args: &[&str]) -> (Vec<String>, String) {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let mut all = vec!["simulate", "--no-trace", "--out", out.to_str().unwrap()];
    all.extend(args);
    let o = ridelab(&all);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("indicators.json")).unwrap())
            .unwrap();
    let err = stderr(&o);
    let codes = codes(&doc);
    // one `warning:` line and one `check:` line on stderr per warning in the file
    assert_eq!(err.matches("warning: ").count(), codes.len(), "{err}");
    assert_eq!(err.matches("\n  check: ").count(), codes.len(), "{err}");
    (codes, err)
}

fn fires(args: &[&str], code: &str, needle: &str) {
    let (codes, err) = simulate(args);
    assert!(
        codes.iter().any(|c| c == code),
        "{args:?}: {codes:?}\n{err}"
    );
    assert!(err.contains(needle), "{args:?}: {err}");
}

#[test]
fn the_paper_scenario_gives_no_warning_with_any_controller() {
    for kind in ["passive", "smc", "hosmc", "skyhook", "lqr"] {
        let set = format!("controller.kind={kind}");
        let (codes, err) = simulate(&["--set", &set]);
        assert!(codes.is_empty(), "{kind}: {err}");
    }
    for switching in ["sat", "sigmoid"] {
        let set = format!("controller.switching={switching}");
        let (codes, err) = simulate(&["--set", "controller.kind=smc", "--set", &set]);
        assert!(codes.is_empty(), "{switching}: {err}");
    }
}

#[test]
fn the_shipped_iso8608_scenario_lifts_the_wheel() {
    let s = scenarios().join("iso8608-class-c.toml");
    fires(
        &[s.to_str().unwrap()],
        "wheel_leaves_road",
        "the dynamic tire force reaches 2.662 times the static load",
    );
}

#[test]
fn travel_of_metres_and_a_road_of_metres() {
    fires(
        &[
            "--set",
            "controller.kind=passive",
            "--set",
            "road.kind=step",
            "--set",
            "road.height=0.9",
            "--set",
            "simulation.duration=3",
        ],
        "travel_of_metres",
        "the suspension travels up to 0.9",
    );
    fires(
        &["--set", "road.height=20", "--set", "simulation.duration=2"],
        "road_of_metres",
        "[road] height of the bump is 20 m",
    );
}

#[test]
fn a_csv_road_in_millimetres_shorter_than_the_run_or_after_it() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("mm.csv"),
        "time_s,height_m\n0,0\n0.5,20\n1,0\n2,0\n",
    )
    .unwrap();
    std::fs::write(d.path().join("late.csv"), "time_s,height_m\n3,0\n4,0.01\n").unwrap();
    let scenario = |name: &str, csv: &str| {
        let p = d.path().join(name);
        std::fs::write(
            &p,
            format!("[road]\nkind = \"csv\"\npath = \"{csv}\"\n[simulation]\nduration = 2\n"),
        )
        .unwrap();
        p.display().to_string()
    };
    let mm = scenario("mm.toml", "mm.csv");
    fires(&[&mm], "road_of_metres", "they look like millimetres");
    let late = scenario("late.toml", "late.csv");
    fires(
        &[&late],
        "csv_road_starts_late",
        "the road's first knot is at 3 s",
    );
    // the shipped csv road holds its last height from 1.3 s to the end of the 4 s run
    let shipped = scenarios().join("csv-road.toml");
    fires(
        &[shipped.to_str().unwrap()],
        "csv_road_ends_early",
        "road-ramp.csv: the road ends at 1.3 s, before the end of the run (4 s): from then on y0 holds the last height",
    );
    // check: the scenario-only warnings, on stderr, exit 0
    let o = ridelab(&["check", shipped.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("warning: ") && stderr(&o).contains("the road ends at 1.3 s"));
    assert!(String::from_utf8_lossy(&o.stdout).contains("(fingerprint sha256:"));
    let o = ridelab(&["check", &mm]);
    assert!(
        stderr(&o).contains("they look like millimetres"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn inputs_after_the_end_of_the_run() {
    fires(
        &["--set", "simulation.duration=1"],
        "input_after_run",
        "the bump starts at 1 s, at or after the end of the run (1 s)",
    );
    fires(
        &[
            "--set",
            "road.kind=step",
            "--set",
            "road.start=5",
            "--set",
            "simulation.duration=2",
        ],
        "input_after_run",
        "the step starts at 5 s",
    );
}

#[test]
fn sample_times_coarser_than_the_car_or_the_inputs() {
    fires(
        &[
            "--set",
            "controller.kind=passive",
            "--set",
            "simulation.sample_time=0.02",
        ],
        "sample_time_vs_car",
        "Ts = 0.02 s is coarser than a tenth of the period of the car's fastest mode (9.411 Hz",
    );
    fires(
        &[
            "--set",
            "road.length=0.005",
            "--set",
            "simulation.duration=2",
        ],
        "sample_time_vs_input",
        "the bump lasts 0.005 s, fewer than 10 samples",
    );
    fires(
        &[
            "--set",
            "disturbance.frequency=200",
            "--set",
            "simulation.duration=2",
        ],
        "sample_time_vs_input",
        "the disturbance has a period of 0.005 s",
    );
    fires(
        &[
            "--set",
            "road.kind=sine",
            "--set",
            "road.frequency=150",
            "--set",
            "road.amplitude=0.0001",
            "--set",
            "simulation.duration=1",
        ],
        "sample_time_vs_input",
        "the sine road has a period of",
    );
    let iso = scenarios().join("iso8608-class-c.toml");
    fires(
        &[
            iso.to_str().unwrap(),
            "--set",
            "road.speed=200",
            "--set",
            "simulation.duration=0.5",
        ],
        "sample_time_vs_input",
        "above the Nyquist frequency",
    );
}

#[test]
fn a_disturbance_bound_below_the_amplitude() {
    fires(
        &[
            "--set",
            "tuning.disturbance_bound=0.5",
            "--set",
            "simulation.duration=2",
        ],
        "disturbance_bound_below_amplitude",
        "disturbance_bound = 0.5 N is below the disturbance's amplitude 1 N",
    );
}

#[test]
fn stability_conditions_met_but_the_sampled_loop_does_not_slide() {
    // a three-sample delay: the paper's conditions hold, the sliding mode does not
    fires(
        &["--set", "actuator.delay_samples=3", "--set", "simulation.duration=3"],
        "sliding_not_kept",
        "the stability conditions (docs/model.md §4) are met, but the sampled loop does not keep the sliding mode",
    );
    // a k2 below the disturbance's rate (2π·1 Hz·Δ = 2.56 m/s³) meets the paper's condition
    fires(
        &[
            "--set",
            "controller.k2=0.1",
            "--set",
            "simulation.duration=3",
        ],
        "sliding_not_kept",
        "|σ| never stays within 10 times the band",
    );
    // SMC with a nominal mass the plant does not have
    fires(
        &[
            "--set",
            "controller.kind=smc",
            "--set",
            "controller.nominal.sprung_mass=1.5",
            "--set",
            "simulation.duration=3",
        ],
        "sliding_not_kept",
        "|σ| leaves it on",
    );
    // not met: nothing is promised, nothing is warned
    let (codes, _) = simulate(&[
        "--set",
        "controller.kind=smc",
        "--set",
        "controller.k=0.3",
        "--set",
        "actuator.delay_samples=3",
        "--set",
        "simulation.duration=3",
    ]);
    assert!(!codes.iter().any(|c| c == "sliding_not_kept"), "{codes:?}");
}

#[test]
fn a_diverged_loop_whose_conditions_were_met_says_so() {
    let d = tempfile::tempdir().unwrap();
    let o = ridelab(&[
        "simulate",
        "--set",
        "controller.alpha=300",
        "--set",
        "simulation.sample_time=0.01",
        "--out",
        d.path().join("o").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("are met, yet the sampled loop diverged")
            && e.contains("α·Ts (= 3.000)")
            && e.contains("the simulation diverged at sample"),
        "{e}"
    );
}

#[test]
fn limits_that_act_all_the_time() {
    fires(
        &[
            "--set",
            "controller.kind=lqr",
            "--set",
            "actuator.force_limit=1",
            "--set",
            "simulation.duration=2",
        ],
        "force_saturated",
        "the controller's output exceeds [actuator] force_limit = 1 N on",
    );
    fires(
        &[
            "--set",
            "controller.kind=smc",
            "--set",
            "actuator.rate_limit=10",
            "--set",
            "simulation.duration=2",
        ],
        "rate_limited",
        "the command moves at [actuator] rate_limit = 10 N/s on",
    );
}

#[test]
fn sensors_that_see_nothing_of_the_car() {
    fires(
        &[
            "--set",
            "controller.kind=smc",
            "--set",
            "sensors.quantization=[0.1, 0, 0, 0]",
            "--set",
            "simulation.duration=2",
        ],
        "sensor_blind",
        "[sensors] quantization of ys (0.1) is coarser than twice its largest magnitude",
    );
    fires(
        &[
            "--set",
            "controller.kind=skyhook",
            "--set",
            "sensors.noise=[0, 1.0, 0, 0]",
            "--set",
            "simulation.duration=2",
        ],
        "sensor_blind",
        "[sensors] noise of ys_dot (standard deviation 1) exceeds its largest magnitude",
    );
}

#[test]
fn tune_warns_about_its_compromise() {
    let d = tempfile::tempdir().unwrap();
    let s = d.path().join("s.toml");
    // both objectives grow with k: the compromise sits on the lower bound
    std::fs::write(
        &s,
        "[simulation]\nduration = 2\n[tuning]\nobjectives = [\"max_abs_u\", \"cei\"]\n\
         [tuning.bounds]\nk = [1.0, 5.0]\n",
    )
    .unwrap();
    let out = d.path().join("o");
    let o = ridelab(&[
        "tune",
        s.to_str().unwrap(),
        "--controller",
        "smc",
        "--pop",
        "12",
        "--gen",
        "8",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("lies on a bound of its search interval [1, 5]"),
        "{}",
        stderr(&o)
    );
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compromise.json")).unwrap())
            .unwrap();
    assert_eq!(codes(&c), vec!["gain_on_bound"]);

    // the scenario's warnings are printed before the run, the compromise's after it, and
    // compromise.json has both
    let iso = scenarios().join("iso8608-class-c.toml");
    let o = ridelab(&[
        "tune",
        iso.to_str().unwrap(),
        "--set",
        "simulation.duration=3",
        "--set",
        "tuning.disturbance_bound=0.5",
        "--controller",
        "smc",
        "--pop",
        "8",
        "--gen",
        "2",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compromise.json")).unwrap())
            .unwrap();
    let codes = codes(&c);
    assert!(
        codes.contains(&"disturbance_bound_below_amplitude".to_string())
            && codes.contains(&"wheel_leaves_road".to_string()),
        "{codes:?}"
    );
    assert_eq!(
        stderr(&o).matches("warning: ").count(),
        codes.len(),
        "{}",
        stderr(&o)
    );
}
