//! `ridelab simulate` and `ridelab check` through the binary: outputs, and every class
//! of bad input (message and exit status 2, nothing written).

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

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// `indicators.json` without the file it was read from and the files' hashes (the
/// resolved scenario's fingerprint stays).
fn without_origin(mut j: serde_json::Value) -> serde_json::Value {
    let s = j["scenario"].as_object_mut().expect("a scenario object");
    assert!(s.remove("path").is_some() && s.remove("inputs").is_some());
    j
}

#[test]
fn simulate_the_embedded_paper_scenario() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let o = ridelab(&["simulate", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("rci") && stdout.contains("psi3"),
        "{stdout}"
    );
    let j = read_json(&out.join("indicators.json"));
    for key in ["rci", "rhi", "cei", "ci", "psi1", "psi2", "psi4", "psi5"] {
        assert!(j[key].as_f64().unwrap().is_finite(), "{key}");
    }
    assert!(j["psi3"].is_u64(), "psi3 is an integer");
    assert_eq!(j["controller"], "hosmc");
    assert_eq!(j["stability"]["satisfied"], true);
    let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("t,ys,ys_dot,yus,yus_dot,y0,u,d,ys_ddot,u_dot"),
        "{header}"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 10_001);
    // t_k = k·Ts exactly, in shortest round-trip form
    assert!(rows[1].starts_with("0.001,"));
    assert!(rows[10_000].starts_with("10.0,"));
    // psi3 recomputed from the written ys_ddot column agrees with indicators.json
    let acc: Vec<f64> = rows
        .iter()
        .map(|r| r.split(',').nth(8).unwrap().parse().unwrap())
        .collect();
    let changes = acc.windows(2).filter(|w| w[0] * w[1] < 0.0).count() as u64;
    assert_eq!(j["psi3"].as_u64().unwrap(), changes);
}

#[test]
fn an_empty_file_equals_the_embedded_scenario_and_paper_toml() {
    let d = tempfile::tempdir().unwrap();
    let empty = d.path().join("empty.toml");
    std::fs::write(&empty, "").unwrap();
    let mut docs = vec![];
    for (name, scenario) in [
        ("a", None),
        ("b", Some(empty.clone())),
        ("c", Some(scenarios().join("paper.toml"))),
    ] {
        let out = d.path().join(name);
        let mut args = vec!["simulate".to_string()];
        if let Some(s) = scenario {
            args.push(s.display().to_string());
        }
        args.extend(["--out".into(), out.display().to_string()]);
        let o = ridelab(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(o.status.success(), "{}", stderr(&o));
        // where it was read from differs; the resolved scenario's fingerprint does not
        docs.push(without_origin(read_json(&out.join("indicators.json"))));
    }
    assert_eq!(docs[0], docs[1]);
    assert_eq!(docs[0], docs[2]);
}

#[test]
fn every_example_scenario_simulates() {
    for entry in std::fs::read_dir(scenarios()).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let d = tempfile::tempdir().unwrap();
            let o = ridelab(&[
                "simulate",
                p.to_str().unwrap(),
                "--out",
                d.path().to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{}: {}", p.display(), stderr(&o));
            assert!(d.path().join("indicators.json").exists());
        }
    }
}

#[test]
fn check_prints_the_resolved_scenario() {
    let o = ridelab(&["check", scenarios().join("smc.toml").to_str().unwrap()]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "[vehicle]",
        "sprung_mass = 2.45",
        "kind = \"smc\"",
        "k = 0.55",
        "sample_time = 0.001",
        "[tuning.bounds]",
    ] {
        assert!(s.contains(needle), "missing {needle} in\n{s}");
    }
}

#[test]
fn help_on_every_command() {
    for args in [
        &["--help"][..],
        &["simulate", "--help"],
        &["check", "--help"],
    ] {
        let o = ridelab(args);
        assert!(o.status.success());
        assert!(String::from_utf8_lossy(&o.stdout).contains("Usage"));
    }
}

/// Run `simulate` on a scenario with `text` (and optional extra files), expect exit 2,
/// a message containing every needle, and no output file.
fn rejects(text: &str, extra: &[(&str, &str)], needles: &[&str]) {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("bad.toml");
    std::fs::write(&f, text).unwrap();
    for (name, content) in extra {
        std::fs::write(d.path().join(name), content).unwrap();
    }
    let out = d.path().join("out");
    let o = ridelab(&[
        "simulate",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{text}: {e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(
        e.contains("bad.toml") || needles.iter().any(|n| n.ends_with(".csv")),
        "names the file: {e}"
    );
    for n in needles {
        assert!(e.contains(n), "{text}: `{n}` not in: {e}");
    }
    assert!(!out.join("indicators.json").exists(), "nothing written");
    assert!(!out.join("trace.csv").exists(), "nothing written");
}

#[test]
fn unknown_keys_name_the_key_and_the_table() {
    rejects(
        "[road]\nheigth = 0.03\n",
        &[],
        &["[road]", "unknown key `heigth`", "height"],
    );
    rejects(
        "[controller]\nkind = \"smc\"\ngain = 1\n",
        &[],
        &["[controller]", "`gain`"],
    );
    rejects("[simulaton]\n", &[], &["unknown top-level key `simulaton`"]);
}

#[test]
fn wrong_types() {
    rejects(
        "[vehicle]\nsprung_mass = \"2.45\"\n",
        &[],
        &[
            "[vehicle] sprung_mass",
            "expected a number (kg), found a string",
        ],
    );
    rejects(
        "[controller]\nkind = 3\n",
        &[],
        &["[controller] kind", "found an integer"],
    );
    rejects(
        "[tuning]\nstability_constraint = \"yes\"\n",
        &[],
        &["stability_constraint", "true or false"],
    );
}

#[test]
fn non_physical_values() {
    rejects(
        "[vehicle]\nsprung_mass = 0\n",
        &[],
        &["[vehicle] sprung_mass", "> 0"],
    );
    rejects(
        "[vehicle]\nunsprung_mass = -1.0\n",
        &[],
        &["unsprung_mass", "> 0"],
    );
    rejects(
        "[simulation]\nsample_time = 0\n",
        &[],
        &["[simulation] sample_time", "> 0"],
    );
    rejects("[simulation]\nsample_time = -1e-3\n", &[], &["sample_time"]);
    rejects(
        "[simulation]\nduration = 10.0005\n",
        &[],
        &["[simulation] duration", "multiple"],
    );
    rejects(
        "[controller]\nalpha = 0\n",
        &[],
        &["[controller] alpha", "> 0"],
    );
    rejects("[controller]\nk1 = -2\n", &[], &["[controller] k1", ">= 0"]);
}

#[test]
fn nan_and_infinity() {
    rejects(
        "[vehicle]\ntire_stiffness = nan\n",
        &[],
        &["[vehicle] tire_stiffness", "finite"],
    );
    rejects("[road]\nheight = inf\n", &[], &["[road] height", "finite"]);
    rejects(
        "[disturbance]\namplitude = -inf\n",
        &[],
        &["[disturbance] amplitude", "finite"],
    );
}

#[test]
fn missing_or_malformed_csv_road() {
    rejects(
        "[road]\nkind = \"csv\"\npath = \"nope.csv\"\n",
        &[],
        &["[road] path", "nope.csv"],
    );
    rejects("[road]\nkind = \"csv\"\n", &[], &["[road] path", "missing"]);
    rejects(
        "[road]\nkind = \"csv\"\npath = \"r.csv\"\n",
        &[("r.csv", "time_s,height_m\n0,0\n1,zero\n")],
        &["r.csv", "line 3", "height_m"],
    );
    rejects(
        "[road]\nkind = \"csv\"\npath = \"r.csv\"\n",
        &[("r.csv", "time_s,height_m\n0,0\n1,0.1\n0.5,0\n")],
        &["r.csv", "line 4", "not greater"],
    );
    rejects(
        "[road]\nkind = \"csv\"\npath = \"r.csv\"\n",
        &[("r.csv", "time,height\n0,0\n1,0.1\n")],
        &["r.csv", "line 1", "time_s,height_m"],
    );
}

#[test]
fn invalid_toml_syntax() {
    rejects("[road\nkind = \"bump\"\n", &[], &["invalid TOML"]);
}

#[test]
fn unwritable_output_folder() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let out = file.join("sub");
    let o = ridelab(&["simulate", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("cannot create the output folder") && e.contains("a-file"),
        "{e}"
    );
}

#[test]
fn missing_scenario_file() {
    let o = ridelab(&["check", "/nonexistent/s.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent/s.toml"));
}

#[test]
fn bad_arguments_exit_2() {
    let o = ridelab(&["simulate"]);
    assert_eq!(o.status.code(), Some(2), "--out is required");
    let o = ridelab(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn set_overrides_equal_the_same_keys_in_a_file() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("smc.toml");
    std::fs::write(
        &f,
        "[controller]\nkind = \"smc\"\nk = 0.8\n[simulation]\nsample_time = 0.002\n",
    )
    .unwrap();
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    let o = ridelab(&[
        "simulate",
        f.to_str().unwrap(),
        "--out",
        a.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = ridelab(&[
        "simulate",
        "--set",
        "controller.kind=smc",
        "--set",
        "controller.k=0.8",
        "--set",
        "simulation.sample_time=2e-3",
        "--out",
        b.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        without_origin(read_json(&a.join("indicators.json"))),
        without_origin(read_json(&b.join("indicators.json")))
    );
    // a typo in an override is an unknown key, like in a file
    let o = ridelab(&[
        "simulate",
        "--set",
        "controller.gian=1",
        "--out",
        b.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown key `gian`"), "{}", stderr(&o));
    let o = ridelab(&["check", f.to_str().unwrap(), "--set", "controller.k=1.5"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("k = 1.5"));
}

#[test]
fn keys_of_another_kind_are_errors() {
    rejects(
        "[controller]\nkind = \"smc\"\nk1 = 1.0\n",
        &[],
        &["[controller] k1 is a parameter of kind \"hosmc\", not of \"smc\""],
    );
    rejects(
        "[controller]\nkind = \"hosmc\"\nswitching = \"sat\"\n",
        &[],
        &["[controller] switching is a parameter of kind \"smc\""],
    );
    rejects(
        "[road]\nkind = \"sine\"\nheight = 0.01\n",
        &[],
        &["[road] height", "not of \"sine\""],
    );
    rejects(
        "[disturbance]\nkind = \"none\"\namplitude = 1.0\n",
        &[],
        &["[disturbance] amplitude", "not of \"none\""],
    );
    // the same rule for --set
    let d = tempfile::tempdir().unwrap();
    let o = ridelab(&[
        "simulate",
        "--set",
        "controller.k=0.8",
        "--out",
        d.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("[controller] k is a parameter of kind \"smc\", not of \"hosmc\""),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_out_of_range_override_says_so() {
    let d = tempfile::tempdir().unwrap();
    let o = ridelab(&[
        "simulate",
        "--set",
        "controller.kind=smc",
        "--set",
        "controller.k=1e400",
        "--out",
        d.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("out of range") && !e.contains("found a string"),
        "{e}"
    );
}

#[test]
fn new_tables_are_checked_and_printed() {
    rejects(
        "[actuator]\nforce_limit = -5\n",
        &[],
        &["[actuator] force_limit", "> 0"],
    );
    rejects(
        "[sensors]\nvelocity = \"difference\"\nnoise = [0, 1e-3, 0, 0]\n",
        &[],
        &["[sensors] noise", "must be 0"],
    );
    rejects(
        "[tuning]\nobjectives = [\"comfort\"]\n",
        &[],
        &[
            "[tuning] objectives",
            "unknown indicator \"comfort\"",
            "aw_rms",
        ],
    );
    rejects(
        "[uncertainty.vehicle]\nsprung_mass = { uniform = [3, 2] }\n",
        &[],
        &["[uncertainty.vehicle] sprung_mass", "low < high"],
    );
    rejects(
        "[frequency]\nmin = 30\n",
        &[],
        &["[frequency] max", "> min"],
    );
    let d = tempfile::tempdir().unwrap();
    // the real loop and the baselines run
    let mut docs = vec![];
    for (name, text) in [
        ("ideal", "[controller]\nkind = \"smc\"\n"),
        ("lag", "[controller]\nkind = \"smc\"\n[actuator]\nkind = \"first_order\"\nforce_limit = 20\ndelay_samples = 1\n[sensors]\nvelocity = \"difference\"\nquantization = [1e-5, 0, 1e-5, 0]\n"),
        ("skyhook", "[controller]\nkind = \"skyhook\"\n"),
        ("lqr", "[controller]\nkind = \"lqr\"\n"),
    ] {
        let f = d.path().join(format!("{name}.toml"));
        std::fs::write(&f, text).unwrap();
        let out = d.path().join(name);
        let o = ridelab(&["simulate", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        docs.push(read_json(&out.join("indicators.json")));
    }
    assert_ne!(
        docs[0]["rci"], docs[1]["rci"],
        "the actuator and sensors change the run"
    );
    assert!(docs[1]["max_abs_u"].as_f64().unwrap() <= 20.0);
    assert_eq!(docs[2]["controller"], "skyhook");
    assert_eq!(docs[2]["gains"]["c_sky"], 60.0);
    assert_eq!(docs[3]["controller"], "lqr");
    assert_eq!(docs[3]["lqr_gain"].as_array().unwrap().len(), 4);
    let f = d.path().join("s.toml");
    std::fs::write(
        &f,
        "[controller]\nkind = \"lqr\"\n[actuator]\nkind = \"first_order\"\ndelay_samples = 1\n[uncertainty.vehicle]\nsprung_mass = { uniform = [2.0, 3.2] }\n",
    )
    .unwrap();
    let o = ridelab(&["check", f.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "kind = \"lqr\"",
        "q_tire = 25000.0",
        "time_constant = 0.005",
        "delay_samples = 1",
        "[sensors]",
        "sprung_mass = { uniform = [2.0, 3.2] }",
        "[frequency]",
        "objectives = [\"psi1\", \"psi2\", \"psi3\", \"psi4\", \"psi5\"]",
    ] {
        assert!(s.contains(needle), "missing {needle} in\n{s}");
    }
}

#[test]
fn a_csv_road_saved_by_excel_with_a_byte_order_mark() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("r.csv"),
        b"\xEF\xBB\xBFtime_s,height_m\r\n0.5,0\r\n\"0.6\",0.03\r\n1.2,0.03\r\n1.3,0\r\n",
    )
    .unwrap();
    let f = d.path().join("s.toml");
    std::fs::write(
        &f,
        "[road]\nkind = \"csv\"\npath = \"r.csv\"\n[simulation]\nduration = 2.0\n",
    )
    .unwrap();
    let out = d.path().join("out");
    let o = ridelab(&[
        "simulate",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn unset_removes_a_key_so_that_set_can_change_the_kind() {
    let car = scenarios().join("car.toml");
    let car = car.to_str().unwrap();
    // the file's hosmc keys stand in the way of another kind, and the message says how
    let o = ridelab(&["check", car, "--set", "controller.kind=lqr"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("--unset controller.alpha"), "{e}");
    // removed first, then set: the kind changes, its own defaults fill in
    let keys: Vec<String> = ["alpha", "k1", "k2", "reference", "reference_damping_ratio"]
        .iter()
        .map(|k| format!("controller.{k}"))
        .collect();
    let mut args = vec!["check", car];
    for key in &keys {
        args.extend(["--unset", key.as_str()]);
    }
    args.extend(["--set", "controller.kind=lqr"]);
    let o = ridelab(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(text.contains("kind = \"lqr\""), "{text}");
    // a key that is not there is a typo, not a no-op
    let o = ridelab(&["check", car, "--unset", "controller.alfa"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("--unset controller.alfa") && e.contains("no key alfa"),
        "{e}"
    );
    let o = ridelab(&["check", car, "--unset", "controller"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("TABLE.KEY"), "{}", stderr(&o));
}
