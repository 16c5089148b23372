//! The files a user loads, through the binary: what produced them, their units, the gains
//! in the output header, `trace.csv`'s decimation and `--no-trace`, `simulate --plot`,
//! `pareto.csv`'s columns, `--resume` against edited input files, the tuning summary.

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

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn sha256sum(p: &Path) -> Option<String> {
    let o = Command::new("sha256sum").arg(p).output().ok()?;
    o.status
        .success()
        .then(|| stdout(&o).split_whitespace().next().unwrap().to_string())
}

#[test]
fn indicators_json_says_what_produced_it_with_units_and_named_margins() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let s = scenarios().join("csv-road.toml");
    let o = ridelab(&[
        "simulate",
        s.to_str().unwrap(),
        "--set",
        "controller.kind=hosmc",
        "--no-trace",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j = read_json(&out.join("indicators.json"));
    assert_eq!(j["ridelab_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(j["road"], "csv");
    assert_eq!(j["scenario"]["path"], s.display().to_string());
    let fp = j["scenario"]["fingerprint"].as_str().unwrap();
    assert!(fp.starts_with("sha256:") && fp.len() == 7 + 64, "{fp}");
    // check prints the same fingerprint
    let c = ridelab(&[
        "check",
        s.to_str().unwrap(),
        "--set",
        "controller.kind=hosmc",
    ]);
    assert!(stdout(&c).contains(fp), "{}", stdout(&c));
    // both input files with the SHA-256 sha256sum gives
    let inputs = j["scenario"]["inputs"].as_array().unwrap();
    assert_eq!(inputs.len(), 2);
    assert!(inputs[1]["path"]
        .as_str()
        .unwrap()
        .ends_with("road-ramp.csv"));
    if let Some(sum) = sha256sum(Path::new(inputs[1]["path"].as_str().unwrap())) {
        assert_eq!(inputs[1]["sha256"], sum);
    }
    // every numeric key has a unit
    let units = j["units"].as_object().unwrap();
    for (k, v) in j.as_object().unwrap() {
        if v.is_number() {
            assert!(units.contains_key(k), "no unit for {k}");
        }
    }
    for (k, v) in j["gains"].as_object().unwrap() {
        assert!(
            v.is_number() && units.contains_key(&format!("gains.{k}")),
            "{k}"
        );
    }
    assert_eq!(units["rci"], "m/s^2");
    assert_eq!(units["gains.k1"], "m^0.5/s^1.5");
    assert_eq!(units["gains.k2"], "m/s^3");
    assert_eq!(units["vdv"], "m/s^1.75");
    // the super-twisting margins, named
    let st = &j["stability"];
    let delta = st["delta"].as_f64().unwrap();
    assert_eq!(st["k1_minus_2delta"].as_f64().unwrap(), 1.43 - 2.0 * delta);
    let bound = st["k2_bound"].as_f64().unwrap();
    assert!((bound - 0.048_526).abs() < 1e-6, "{bound}");
    assert_eq!(st["k2_minus_k2_bound"].as_f64().unwrap(), 9.69 - bound);
    assert!(st.get("margin_1").is_none());
    assert_eq!(units["stability.k2_bound"], "m/s^3");
    // SMC's one margin
    let o = ridelab(&[
        "simulate",
        "--set",
        "controller.kind=smc",
        "--set",
        "simulation.duration=1",
        "--no-trace",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j = read_json(&out.join("indicators.json"));
    assert_eq!(
        j["stability"]["k_minus_delta"].as_f64().unwrap(),
        0.55 - j["stability"]["delta"].as_f64().unwrap()
    );
    assert!(j["scenario"]["path"].is_null() && j["scenario"]["inputs"] == serde_json::json!([]));
}

#[test]
fn the_output_header_shows_the_gains_that_ran() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let run = |set: &[&str]| {
        let mut a = vec!["simulate", "--no-trace", "--out", out.to_str().unwrap()];
        for s in set {
            a.extend(["--set", s]);
        }
        a.extend(["--set", "simulation.duration=1"]);
        let o = ridelab(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        stdout(&o).lines().next().unwrap().to_string()
    };
    let h = run(&[]);
    assert!(
        h.starts_with("hosmc (alpha = 10 1/s, k1 = 1.43 m^½/s^1.5, k2 = 9.69 m/s³) on the embedded paper scenario"),
        "{h}"
    );
    let h = run(&["controller.kind=smc", "controller.switching=sat"]);
    assert!(
        h.contains("k = 0.55 m/s², switching = sat, boundary_layer = 0.01 m/s"),
        "{h}"
    );
    let h = run(&["controller.kind=lqr"]);
    assert!(
        h.contains("r = 0.01 1/N²") && h.contains(" for c = −K·m"),
        "{h}"
    );
    let j = read_json(&out.join("indicators.json"));
    let k = j["lqr_gain"].as_array().unwrap();
    assert!(h.contains(&format!("K = [{} N/m, ", k[0])), "{h}");
    assert_eq!(j["units"]["lqr_gain"][1], "N*s/m");
    let h = run(&["controller.kind=passive"]);
    assert!(h.starts_with("passive on "), "{h}");
}

#[test]
fn trace_every_n_no_trace_and_the_indicators_from_every_sample() {
    let d = tempfile::tempdir().unwrap();
    let full = d.path().join("full");
    let every = d.path().join("every");
    let base = ["--set", "simulation.duration=2"];
    let o = ridelab(&[&["simulate", "--out", full.to_str().unwrap()], &base[..]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = ridelab(
        &[
            &[
                "simulate",
                "--trace-every",
                "7",
                "--out",
                every.to_str().unwrap(),
            ],
            &base[..],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let a = std::fs::read_to_string(full.join("trace.csv")).unwrap();
    let b = std::fs::read_to_string(every.join("trace.csv")).unwrap();
    let (a, b): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    assert_eq!(a[0], b[0], "the same header");
    // rows k = 0, 7, 14, …: the samples as they were
    let kept: Vec<&str> = a[1..].iter().step_by(7).copied().collect();
    assert_eq!(&b[1..], &kept[..]);
    assert_eq!(b.len() - 1, 2001_usize.div_ceil(7));
    // the indicators do not depend on the decimation
    let (ja, jb) = (
        read_json(&full.join("indicators.json")),
        read_json(&every.join("indicators.json")),
    );
    for key in ["rci", "ci", "psi1", "psi3", "max_abs_u", "aw_rms"] {
        assert_eq!(ja[key], jb[key], "{key}");
    }
    // --no-trace: no trace.csv, and a stale one is removed
    let o = ridelab(
        &[
            &["simulate", "--no-trace", "--out", every.to_str().unwrap()],
            &base[..],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!every.join("trace.csv").exists());
    assert!(!stdout(&o).contains("trace.csv"), "{}", stdout(&o));
    assert_eq!(read_json(&every.join("indicators.json"))["rci"], ja["rci"]);
    // bad values
    for bad in [
        &["--trace-every", "0"][..],
        &["--trace-every", "2", "--no-trace"][..],
    ] {
        let o = ridelab(&[&["simulate", "--out", every.to_str().unwrap()], bad].concat());
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
    }
}

#[test]
fn simulate_plot_writes_the_standard_figures() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let o = ridelab(&[
        "simulate",
        "--plot",
        "--set",
        "controller.kind=smc",
        "--set",
        "actuator.force_limit=10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "ys",
        "ys_ddot",
        "suspension_travel",
        "tire_force",
        "u",
        "a_w",
        "sigma",
    ] {
        let p = out.join("plots").join(format!("{f}.svg"));
        let svg = std::fs::read_to_string(&p).unwrap_or_else(|_| panic!("{}", p.display()));
        let doc = roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{f}: {e}"));
        let text: String = doc
            .descendants()
            .filter(|n| n.is_text())
            .map(|n| n.text().unwrap())
            .collect();
        assert!(text.contains("t (s)"), "{f}: {text}");
        // 10 001 samples on about 800 pixel columns: the curves are envelopes, at most
        // four points a column (a held signal's steps included)
        for n in doc.descendants().filter(|n| n.has_tag_name("polyline")) {
            let points = n.attribute("points").unwrap().split_whitespace().count();
            assert!(points <= 4 * 900, "{f}: {points} points");
        }
    }
    // the command with and without the force limit: two curves in the legend
    let u = std::fs::read_to_string(out.join("plots/u.svg")).unwrap();
    assert!(
        u.contains("u_cmd (controller output, held)") && u.contains("u (command applied, held)")
    );
    assert!(stdout(&o).contains("plots/ (ys.svg, "), "{}", stdout(&o));
    // the passive car has no sliding variable
    let o = ridelab(&[
        "simulate",
        "--plot",
        "--no-trace",
        "--set",
        "controller.kind=passive",
        "--set",
        "simulation.duration=1",
        "--out",
        d.path().join("p").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!d.path().join("p/plots/sigma.svg").exists());
    let u = std::fs::read_to_string(d.path().join("p/plots/u.svg")).unwrap();
    assert!(u.contains("u = u_cmd (command, held; no limits or delay)"));
}

fn tune(scenario: &Path, out: &Path, extra: &[&str]) -> Output {
    let gen = if extra.contains(&"--gen") {
        vec![]
    } else {
        vec!["--gen", "3"]
    };
    let mut a = vec![
        "tune",
        scenario.to_str().unwrap(),
        "--pop",
        "8",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    a.extend(gen);
    a.extend(extra);
    ridelab(&a)
}

#[test]
fn pareto_csv_columns_follow_the_objectives() {
    let d = tempfile::tempdir().unwrap();
    let s = d.path().join("s.toml");
    let out = d.path().join("o");
    let header = |objectives: &str| {
        std::fs::write(
            &s,
            format!("[simulation]\nduration = 1\n[tuning]\nobjectives = {objectives}\n"),
        )
        .unwrap();
        let o = tune(&s, &out, &["--controller", "smc"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let csv = std::fs::read_to_string(out.join("pareto.csv")).unwrap();
        let h = csv.lines().next().unwrap().to_string();
        for row in csv.lines().skip(1) {
            assert_eq!(row.split(',').count(), h.split(',').count(), "{row}");
        }
        h
    };
    // both chosen: both kept, as objectives
    assert_eq!(
        header("[\"psi2\", \"ci\"]"),
        "id,k,psi2,ci,rci,rhi,cei,max_suspension_travel,rms_suspension_travel,\
         max_tire_force_ratio,max_abs_u,max_abs_ys_ddot,stable,compromise,knee"
    );
    // a comfort objective: the comfort indicators are computed, so written
    assert_eq!(
        header("[\"aw_rms\", \"rhi\"]"),
        "id,k,aw_rms,rhi,rci,cei,ci,max_suspension_travel,rms_suspension_travel,\
         max_tire_force_ratio,max_abs_u,max_abs_ys_ddot,vdv,mtvv,crest_factor,stable,compromise,knee"
    );
}

#[test]
fn resume_fingerprints_the_csv_road_and_names_the_file() {
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("road.csv");
    std::fs::write(&csv, "time_s,height_m\n0,0\n0.5,0.01\n1,0\n").unwrap();
    let s = d.path().join("s.toml");
    std::fs::write(
        &s,
        "[road]\nkind = \"csv\"\npath = \"road.csv\"\n[simulation]\nduration = 1\n",
    )
    .unwrap();
    let out = d.path().join("o");
    let o = tune(&s, &out, &["--controller", "smc", "--halt-after", "1"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    // the same content (rewritten): resumes
    std::fs::write(&csv, "time_s,height_m\n0,0\n0.5,0.01\n1,0\n").unwrap();
    let o = tune(
        &s,
        &out,
        &["--controller", "smc", "--halt-after", "2", "--resume"],
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    // edited: an error naming the file, nothing run
    std::fs::write(&csv, "time_s,height_m\n0,0\n0.5,0.02\n1,0\n").unwrap();
    let o = tune(&s, &out, &["--controller", "smc", "--resume"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains(&format!(
            "{}: the file's content changed since the run started (recorded sha256:",
            csv.display()
        )),
        "{e}"
    );
    assert!(!out.join("pareto.csv").exists());
    // the scenario file: what it resolves to counts, not its bytes — a comment and a
    // value written differently resume, a changed value is an error naming the key
    std::fs::write(&csv, "time_s,height_m\n0,0\n0.5,0.01\n1,0\n").unwrap();
    std::fs::write(
        &s,
        "# a comment\n[road]\nkind = \"csv\"\npath = \"road.csv\"\n[simulation]\nduration = 1.0 # edited\n",
    )
    .unwrap();
    let o = tune(&s, &out, &["--controller", "smc", "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("resumed at generation 2"),
        "{}",
        stdout(&o)
    );
    std::fs::write(
        &s,
        "[road]\nkind = \"csv\"\npath = \"road.csv\"\n[simulation]\nduration = 0.8\n",
    )
    .unwrap();
    let o = tune(&s, &out, &["--controller", "smc", "--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("target.scenario.resolved.simulation.duration: recorded 1.0, now 0.8"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_summary_says_what_each_number_is() {
    let d = tempfile::tempdir().unwrap();
    let s = d.path().join("s.toml");
    std::fs::write(&s, "[simulation]\nduration = 1\n").unwrap();
    let out = d.path().join("o");
    let o = tune(&s, &out, &["--controller", "smc"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(!text.contains("outside the evaluations"), "{text}");
    assert!(
        text.contains("s of wall time over the whole run, of which "),
        "{text}"
    );
    assert!(text.contains("times generation 1's"), "{text}");
    assert!(text.contains("not comparable between runs"), "{text}");
    assert!(text.starts_with("tuning smc on "), "{text}");
    // a finished run resumed: says none were run, times from the whole run's history
    let o = tune(&s, &out, &["--controller", "smc", "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let again = stdout(&o);
    assert!(
        again
            .contains("resumed a finished run: it already had 3 generations, so none were run now"),
        "{again}"
    );
    let time = |t: &str| {
        t.lines()
            .find(|l| l.starts_with("time: "))
            .unwrap()
            .to_string()
    };
    assert_eq!(time(&text), time(&again));
    // extended: the generations run now
    let o = tune(&s, &out, &["--controller", "smc", "--resume", "--gen", "5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("resumed at generation 3: ran generations 4 to 5"));
}
