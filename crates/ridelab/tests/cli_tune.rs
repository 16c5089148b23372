//! `ridelab tune` through the binary: files, determinism across thread counts,
//! resume-equals-uninterrupted, constraints, test problems and bad input.

use std::path::Path;
use std::process::{Command, Output};

fn ridelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A short version of the paper scenario so that debug-mode tests stay fast.
fn short_scenario(dir: &Path, extra: &str) -> String {
    let p = dir.join("short.toml");
    std::fs::write(
        &p,
        format!("[road]\nstart = 0.2\n[simulation]\nduration = 1.0\n{extra}"),
    )
    .unwrap();
    p.display().to_string()
}

fn tune(scenario: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "tune",
        scenario,
        "--out",
        out.to_str().unwrap(),
        "--pop",
        "12",
        "--gen",
        "6",
        "--seed",
        "7",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    ridelab(&args)
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn writes_pareto_compromise_history_and_checkpoint() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path(), "");
    let out = d.path().join("o");
    let o = tune(&s, &out, &["--controller", "hosmc"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    // what is tuned and what is fixed, then the gains that ran
    assert!(
        stdout.starts_with("tuning hosmc on ",)
            && stdout
                .contains("k1 in [0, 10] m^½/s^1.5, k2 in [0, 50] m/s³; fixed: alpha = 10 1/s"),
        "{stdout}"
    );
    assert!(
        stdout.contains("compromise: hosmc (alpha = 10 1/s, k1 = "),
        "{stdout}"
    );
    let csv = read(&out.join("pareto.csv"));
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "id,k1,k2,psi1,psi2,psi3,psi4,psi5,rci,rhi,cei,max_suspension_travel,\
         rms_suspension_travel,max_tire_force_ratio,max_abs_u,max_abs_ys_ddot,stable,compromise,knee",
        "ci, equal to the objective psi2, is not repeated"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(!rows.is_empty() && rows.len() <= 12);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0], i.to_string(), "id is the row number");
        let (k1, k2): (f64, f64) = (r[1].parse().unwrap(), r[2].parse().unwrap());
        assert!(
            (0.0..=10.0).contains(&k1) && (0.0..=50.0).contains(&k2),
            "within bounds"
        );
        assert!(r[5].parse::<u64>().is_ok(), "psi3 is an integer: {}", r[5]);
    }
    let c: serde_json::Value = serde_json::from_str(&read(&out.join("compromise.json"))).unwrap();
    assert_eq!(c["controller"], "hosmc");
    assert!(c["gains"]["k1"].is_f64() && c["gains"]["k2"].is_f64());
    assert!(c["indicators"]["psi3"].is_u64());
    assert!(c["stability"]["satisfied"].is_boolean());
    // the compromise and the knee are the members flagged in pareto.csv, by id
    let flagged = |col: usize| -> Vec<usize> {
        rows.iter()
            .filter(|r| r[col] == "true")
            .map(|r| r[0].parse().unwrap())
            .collect()
    };
    let index = c["index"].as_u64().unwrap() as usize;
    assert_eq!(flagged(17), vec![index]);
    assert_eq!(
        flagged(18),
        vec![c["knee_index"].as_u64().unwrap() as usize]
    );
    let k1 = c["gains"]["k1"].as_f64().unwrap();
    assert_eq!(rows[index][1].parse::<f64>().unwrap(), k1);
    // what produced it, its units, its warnings
    assert_eq!(c["ridelab_version"], env!("CARGO_PKG_VERSION"));
    assert!(c["scenario"]["fingerprint"]
        .as_str()
        .unwrap()
        .starts_with("sha256:"));
    assert_eq!(c["road"], "bump");
    assert_eq!(c["units"]["gains.k1"], "m^0.5/s^1.5");
    assert_eq!(c["units"]["indicators.rci"], "m/s^2");
    assert_eq!(c["units"]["objectives.psi1"], "m");
    assert!(c["warnings"].is_array());
    assert!(c["stability"]["k1_minus_2delta"].is_f64());
    let hist = read(&out.join("history.csv"));
    assert!(hist.starts_with("generation,evaluations,front_size,n_feasible,hypervolume,elapsed_s"));
    assert_eq!(hist.lines().count(), 1 + 6);
    assert!(out.join("checkpoint.json").exists());
    // compromise.toml is the scenario with the compromise's gains: simulate re-runs it to
    // compromise.json's indicators and gains, bit for bit
    let sim = d.path().join("sim");
    let o = ridelab(&[
        "simulate",
        out.join("compromise.toml").to_str().unwrap(),
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let i: serde_json::Value = serde_json::from_str(&read(&sim.join("indicators.json"))).unwrap();
    assert_eq!(i["gains"], c["gains"]);
    // (the comfort indicators, not computed in this tuning, are null there)
    let mine: Vec<_> = c["indicators"]
        .as_object()
        .unwrap()
        .iter()
        .filter(|(_, v)| !v.is_null())
        .collect();
    assert!(mine.len() >= 14, "{mine:?}");
    for (key, v) in mine {
        assert_eq!(v, &i[key], "{key}");
    }
}

#[test]
fn identical_results_for_one_and_two_threads() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path(), "");
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    assert!(tune(&s, &a, &["--controller", "hosmc", "--threads", "1"])
        .status
        .success());
    assert!(tune(&s, &b, &["--controller", "hosmc", "--threads", "2"])
        .status
        .success());
    assert_eq!(read(&a.join("pareto.csv")), read(&b.join("pareto.csv")));
    assert_eq!(
        read(&a.join("compromise.json")),
        read(&b.join("compromise.json"))
    );
}

#[test]
fn resume_after_an_interruption_ends_with_the_uninterrupted_front() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path(), "");
    let (whole, cut) = (d.path().join("whole"), d.path().join("cut"));
    assert!(tune(&s, &whole, &["--controller", "smc"]).status.success());
    let o = tune(&s, &cut, &["--controller", "smc", "--halt-after", "3"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("--resume"));
    assert!(
        !cut.join("pareto.csv").exists(),
        "no final files from an interrupted run"
    );
    let o = tune(
        &s,
        &cut,
        &["--controller", "smc", "--resume", "--threads", "1"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        read(&whole.join("pareto.csv")),
        read(&cut.join("pareto.csv"))
    );
    assert_eq!(
        read(&whole.join("compromise.json")),
        read(&cut.join("compromise.json"))
    );
}

#[test]
fn resume_with_other_arguments_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path(), "");
    let out = d.path().join("o");
    assert_eq!(
        tune(&s, &out, &["--controller", "smc", "--halt-after", "2"])
            .status
            .code(),
        Some(3)
    );
    let o = tune(
        &s,
        &out,
        &[
            "--controller",
            "smc",
            "--resume",
            "--algorithm",
            "gamultiobj",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("arguments differ"), "{}", stderr(&o));
    let empty = d.path().join("empty");
    let o = tune(&s, &empty, &["--controller", "smc", "--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no interrupted run"), "{}", stderr(&o));
}

#[test]
fn stability_constraint_keeps_only_stable_members() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path(), "");
    let out = d.path().join("o");
    let o = tune(
        &s,
        &out,
        &["--controller", "hosmc", "--stability-constraint"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = read(&out.join("pareto.csv"));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let stable = header.iter().position(|h| *h == "stable").unwrap();
    for row in csv.lines().skip(1) {
        let r: Vec<&str> = row.split(',').collect();
        assert_eq!(r[stable], "true", "{row}");
        let k1: f64 = r[1].parse().unwrap();
        assert!(k1 > 2.0 / 2.45, "k1 > 2Δ");
    }
}

#[test]
fn alpha_as_a_variable_is_named_in_the_header() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(
        d.path(),
        "[tuning.bounds]\nalpha = [2.0, 20.0]\nk = [0.0, 2.0]\n",
    );
    let out = d.path().join("o");
    let o = tune(&s, &out, &["--controller", "smc"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = read(&out.join("pareto.csv"));
    assert!(
        csv.starts_with("id,k,alpha,psi1,"),
        "{}",
        csv.lines().next().unwrap()
    );
    for row in csv.lines().skip(1) {
        let v: Vec<f64> = row
            .split(',')
            .skip(1)
            .take(2)
            .map(|x| x.parse().unwrap())
            .collect();
        assert!(
            (0.0..=2.0).contains(&v[0]) && (2.0..=20.0).contains(&v[1]),
            "{row}"
        );
    }
}

#[test]
fn a_test_problem_from_the_cli() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("zdt");
    let o = ridelab(&[
        "tune",
        "--problem",
        "zdt1",
        "--out",
        out.to_str().unwrap(),
        "--pop",
        "40",
        "--gen",
        "40",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = read(&out.join("pareto.csv"));
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("id,x1,x2,") && header.ends_with("x30,f1,f2,compromise,knee"),
        "{header}"
    );
    let text = read(&out.join("compromise.json"));
    let c: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(c["problem"], "zdt1");
    // the variables in numeric order, x1, x2, …, x30 (not x1, x10, x11, …)
    let at = |k: &str| text.find(&format!("\"{k}\":")).unwrap();
    assert!(at("x1") < at("x2") && at("x9") < at("x10") && at("x29") < at("x30"));
    assert_eq!(c["units"]["variables.x1"], "-");
    // 40 × 40 is a small budget: the front is approaching but not on g = 1
    let igd = c["igd"].as_f64().unwrap();
    assert!(igd.is_finite() && igd > 0.0 && igd < 1.0, "{igd}");
}

#[test]
fn nsga3_population_too_small_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let o = ridelab(&[
        "tune",
        "--problem",
        "dtlz2",
        "--objectives",
        "5",
        "--algorithm",
        "nsga3",
        "--pop",
        "100",
        "--gen",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("210") && e.contains("reference directions"),
        "{e}"
    );
}

#[test]
fn bad_tune_arguments() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let o = ridelab(&[
        "tune",
        "--controller",
        "passive",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = ridelab(&["tune", "--out", out.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "--controller or --problem is required"
    );
    let o = ridelab(&["tune", "--problem", "zdt9", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("zdt9"));
    let o = ridelab(&[
        "tune",
        "--controller",
        "smc",
        "--gen",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = ridelab(&["tune", "--help"]);
    assert!(o.status.success());
}

#[test]
fn termination_criteria_from_the_cli() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path(), "");
    let out = d.path().join("o");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "tune",
            &s,
            "--controller",
            "smc",
            "--out",
            out.to_str().unwrap(),
            "--pop",
            "12",
            "--quiet",
        ];
        args.extend_from_slice(extra);
        ridelab(&args)
    };
    let o = run(&["--gen", "50", "--max-evals", "36"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c: serde_json::Value = serde_json::from_str(&read(&out.join("compromise.json"))).unwrap();
    assert_eq!(c["termination"], "maximum evaluations reached");
    assert_eq!(c["evaluations"], 36);
    let o = run(&["--gen", "400", "--hv-stall", "5,0.5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c: serde_json::Value = serde_json::from_str(&read(&out.join("compromise.json"))).unwrap();
    assert_eq!(c["termination"], "hypervolume stalled");
    assert!(c["generations"].as_u64().unwrap() < 400);
    for bad in [
        &["--hv-stall", "0,1"][..],
        &["--hv-stall", "5"],
        &["--max-time", "-1"],
    ] {
        assert_eq!(run(bad).status.code(), Some(2), "{bad:?}");
    }
}

#[test]
fn bounds_of_another_kind_and_the_baselines() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path(), "[tuning.bounds]\nk1 = [0.0, 2.0]\n");
    let out = d.path().join("o");
    let o = tune(&s, &out, &["--controller", "smc"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("[tuning.bounds] k1 is a parameter of kind \"hosmc\", not of \"smc\""),
        "{}",
        stderr(&o)
    );
    let s = short_scenario(d.path(), "");
    for (kind, header) in [
        ("skyhook", "id,c_sky,c_ground,psi1,"),
        (
            "lqr",
            "id,log10_q_acceleration,log10_q_travel,log10_q_tire,log10_q_velocity,log10_r,psi1,",
        ),
    ] {
        let o = tune(&s, &out, &["--controller", kind]);
        assert!(o.status.success(), "{kind}: {}", stderr(&o));
        let csv = read(&out.join("pareto.csv"));
        assert!(csv.starts_with(header), "{}", csv.lines().next().unwrap());
        // no stability conditions, so no `stable` column
        assert!(csv
            .lines()
            .next()
            .unwrap()
            .ends_with(",max_abs_ys_ddot,compromise,knee"));
        let o = tune(&s, &out, &["--controller", kind, "--stability-constraint"]);
        assert_eq!(o.status.code(), Some(2), "{kind}");
        assert!(stderr(&o).contains("has none"), "{}", stderr(&o));
    }
}

#[test]
fn objectives_and_constraints_from_the_scenario() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(
        d.path(),
        "[tuning]\nobjectives = [\"rci\", \"psi3\"]\n[tuning.constraints]\nmax_suspension_travel = 0.05\n",
    );
    let out = d.path().join("o");
    let o = tune(&s, &out, &["--controller", "hosmc"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = read(&out.join("pareto.csv"));
    assert!(
        csv.starts_with("id,k1,k2,rci,psi3,rhi,"),
        "{}",
        csv.lines().next().unwrap()
    );
    for row in csv.lines().skip(1) {
        let r: Vec<&str> = row.split(',').collect();
        assert!(r[4].parse::<u64>().is_ok(), "psi3 is an integer: {row}");
    }
    let c: serde_json::Value = serde_json::from_str(&read(&out.join("compromise.json"))).unwrap();
    assert!(c["objectives"]["rci"].is_f64() && c["objectives"]["psi3"].is_u64());
    assert!(c["indicators"]["max_suspension_travel"].as_f64().unwrap() <= 0.05);
    let s = short_scenario(d.path(), "[tuning]\nobjectives = [\"aw_rms\", \"rhi\"]\n");
    let o = tune(&s, &out, &["--controller", "smc"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c: serde_json::Value = serde_json::from_str(&read(&out.join("compromise.json"))).unwrap();
    let aw = c["objectives"]["aw_rms"].as_f64().unwrap();
    assert!(aw.is_finite() && aw > 0.0, "{aw}");
}

#[test]
fn a_constraint_no_candidate_meets_ends_with_a_clear_report() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(
        d.path(),
        "[tuning]\nobjectives = [\"rci\", \"ci\"]\n[tuning.constraints]\nmax_suspension_travel = 0.0001\n",
    );
    let out = d.path().join("t");
    let o = tune(&s, &out, &["--controller", "skyhook"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("no candidate met the constraints"), "{text}");
    assert!(text.contains("max_suspension_travel = "), "{text}");
    assert!(
        text.contains("against the bound 1e-4 (exceeded by"),
        "{text}"
    );
    // the files are written, with an empty front
    let pareto = read(&out.join("pareto.csv"));
    assert_eq!(pareto.lines().count(), 1, "only the header: {pareto}");
    // an unknown objective name is refused before anything runs
    let bad = short_scenario(d.path(), "[tuning]\nobjectives = [\"comfort\"]\n");
    let o = tune(&bad, &d.path().join("b"), &["--controller", "skyhook"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unknown indicator \"comfort\""),
        "{}",
        stderr(&o)
    );
}

#[test]
fn tuning_the_real_loop_with_sensor_noise_does_not_depend_on_threads() {
    // every candidate sees the same noise sequence (it depends on the sample only), so the
    // front is the same for any thread count; and the noise does reach the controller
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(
        d.path(),
        "[actuator]\nkind = \"first_order\"\ntime_constant = 0.005\nforce_limit = 39.0\ndelay_samples = 1\n\
         [sensors]\nnoise = [1e-4, 1e-3, 1e-4, 1e-3]\nseed = 3\n",
    );
    let run = |name: &str, t: &str| {
        let out = d.path().join(name);
        let o = tune(&s, &out, &["--controller", "hosmc", "--threads", t]);
        assert!(o.status.success(), "{}", stderr(&o));
        read(&out.join("pareto.csv"))
    };
    let (a, b) = (run("t1", "1"), run("t2", "2"));
    assert_eq!(a, b);
    let quiet = short_scenario(
        d.path(),
        "[actuator]\nkind = \"first_order\"\ntime_constant = 0.005\nforce_limit = 39.0\ndelay_samples = 1\n",
    );
    let out = d.path().join("q");
    let o = tune(&quiet, &out, &["--controller", "hosmc", "--threads", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(
        read(&out.join("pareto.csv")),
        a,
        "the noise must change the results"
    );
}

/// The header names the default population of the algorithm that runs (issue 26: it
/// said NSGA-III's "from the reference directions" for NSGA-II).
#[test]
fn the_header_gives_nsga2s_default_population() {
    let d = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args([
            "tune",
            "--controller",
            "smc",
            "--gen",
            "1",
            "--set",
            "simulation.duration=1.5",
            "--out",
        ])
        .arg(d.path().join("t"))
        .output()
        .unwrap();
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{err}");
    assert!(out.contains("nsga2, population 100 (the default)"), "{out}");
    assert!(!out.contains("reference directions"), "{out}");
}
