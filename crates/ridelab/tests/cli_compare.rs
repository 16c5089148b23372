//! `ridelab compare` through the binary with a small budget: every figure is a valid SVG
//! that report.md references and report.html inlines, the numbers of the report are
//! those `ridelab simulate` gives on the scenario files it wrote, and the page passes the
//! browser check of `scripts/check-report.sh` (when Chromium is present).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use ridelab_report::common::cell;
use serde_json::Value;

fn ridelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn read_json(p: &Path) -> Value {
    serde_json::from_str(&read(p)).unwrap()
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

/// The small budget: a 2 s run (the bump is at 1 s), 4 frequencies, population 8 × 2
/// generations, 3 plants.
const SMALL: &[&str] = &[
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
];

struct Run {
    _dir: tempfile::TempDir,
    out: PathBuf,
    stderr: String,
}

/// One `compare` run on the rig with uncertainty, shared by the tests of this file.
fn small() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("compare");
        let scenario = repo("scenarios/quanser-rig-uncertain.toml");
        let mut args = vec![
            "compare",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "2",
        ];
        args.extend_from_slice(SMALL);
        let o = ridelab(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        Run {
            _dir: dir,
            out,
            stderr: stderr(&o),
        }
    })
}

/// Split a Markdown table row on its unescaped `|`.
fn cells(row: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut chars = row.trim().trim_start_matches('|').chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                cur.push('|');
                chars.next();
            }
            '|' => out.push(std::mem::take(&mut cur).trim().to_string()),
            _ => cur.push(c),
        }
    }
    if !cur.trim().is_empty() {
        out.push(cur.trim().to_string());
    }
    out
}

/// The first table after the line that starts with `heading`.
fn table_after(md: &str, heading: &str) -> Vec<Vec<String>> {
    let start = md
        .find(heading)
        .unwrap_or_else(|| panic!("no heading {heading}"));
    md[start..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .filter(|l| !l.starts_with("|:") && !l.starts_with("|-"))
        .map(cells)
        .collect()
}

/// Every case of `results` (the `compare` output in `out`), re-run by `ridelab simulate`
/// on its written scenario, gives its indicators, gains and warnings bit for bit, and the
/// indicator table's `rows` show them.
fn resimulated_bit_for_bit(out_dir: &Path, results: &Value, rows: &[Vec<String>]) {
    let cases = results["cases"].as_array().unwrap();
    assert_eq!(rows.len(), cases.len());
    let work = out_dir.parent().unwrap().join("simulate");
    for (case, row) in cases.iter().zip(rows) {
        let id = case["id"].as_str().unwrap();
        let sim = {
            let out = work.join(id);
            let o = ridelab(&[
                "simulate",
                out_dir
                    .join(case["scenario_file"].as_str().unwrap())
                    .to_str()
                    .unwrap(),
                "--out",
                out.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{id}: {}", stderr(&o));
            read_json(&out.join("indicators.json"))
        };
        // every indicator of results.json, bit for bit
        let mine = case["indicators"].as_object().unwrap();
        assert!(mine.len() >= 18, "{mine:?}");
        for (key, v) in mine {
            assert_eq!(v, &sim[key], "{id} {key}");
        }
        assert_eq!(case["gains"], sim["gains"], "{id}");
        assert_eq!(case["warnings"], sim["warnings"], "{id}");
        assert_eq!(row[0], case["label"].as_str().unwrap());
        // and the table shows them
        let v = |k: &str, scale: f64| cell(sim[k].as_f64().unwrap() * scale);
        assert_eq!(row[1], v("rci", 1.0), "{id} rci");
        assert_eq!(row[2], v("aw_rms", 1.0), "{id} aw_rms");
        let bands: Vec<&str> = sim["comfort_reactions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b.as_str().unwrap())
            .collect();
        assert_eq!(row[3], bands.join(" / "), "{id} comfort");
        assert_eq!(row[5], v("rhi", 1.0), "{id} rhi");
        assert_eq!(row[7], v("ci", 1.0), "{id} ci");
        assert_eq!(row[8], v("max_suspension_travel", 1e3), "{id} travel");
        assert_eq!(row[10], v("max_abs_u", 1.0), "{id} max |u|");
    }
}

#[test]
fn the_report_shows_what_simulate_gives_on_the_written_scenarios() {
    let r = small();
    assert!(r.stderr.contains("compare: tuning hosmc"), "{}", r.stderr);
    assert!(r.stderr.contains("compare: done in"), "{}", r.stderr);
    let results = read_json(&r.out.join("results.json"));
    let md = read(&r.out.join("report.md"));
    let cases = results["cases"].as_array().unwrap();
    let ids: Vec<&str> = cases.iter().map(|c| c["id"].as_str().unwrap()).collect();
    assert_eq!(
        ids,
        [
            "passive",
            "skyhook",
            "lqr",
            "smc",
            "hosmc",
            "skyhook-tuned",
            "lqr-tuned",
            "smc-tuned",
            "hosmc-tuned"
        ]
    );
    let table = table_after(&md, "## Indicators");
    assert_eq!(table[0][0], "case");
    assert_eq!(table.len(), cases.len() + 1);
    resimulated_bit_for_bit(&r.out, &results, &table[1..]);
    // on the paper's objectives the report says which tuned cases ride worse than their
    // scenario gains, and only those
    let aw = |id: &str| {
        cases.iter().find(|c| c["id"] == id).unwrap()["indicators"]["aw_rms"]
            .as_f64()
            .unwrap()
    };
    let worse: Vec<&str> = ids
        .iter()
        .filter_map(|id| id.strip_suffix("-tuned"))
        .filter(|base| aw(&format!("{base}-tuned")) > aw(base))
        .collect();
    let finding = md
        .lines()
        .find(|l| l.contains("**Tuning cost comfort.**"))
        .unwrap_or("");
    assert_eq!(finding.is_empty(), worse.is_empty(), "{worse:?}: {finding}");
    for base in &worse {
        let label = cases
            .iter()
            .find(|c| c["id"] == format!("{base}-tuned"))
            .unwrap()["label"]
            .as_str()
            .unwrap();
        assert!(finding.contains(label), "{label}: {finding}");
    }
    if !worse.is_empty() {
        assert!(
            finding.contains("--set tuning.objectives=comfort"),
            "{finding}"
        );
    }
    // the tuned cases run the compromise of their fronts
    for t in results["tunings"].as_array().unwrap() {
        let kind = t["controller"].as_str().unwrap();
        let front = read(&r.out.join(t["front_file"].as_str().unwrap()));
        let flagged: Vec<&str> = front.lines().filter(|l| l.ends_with(",true")).collect();
        assert_eq!(flagged.len(), 1, "{kind}: {front}");
        let h = t["hypervolume_common"].as_f64().unwrap();
        assert!(h.is_finite() && h >= 0.0, "{kind}: {h}");
    }
    // coverage is a matrix of fractions over the tuned kinds
    let cov = &results["fronts"]["coverage"]["matrix"];
    assert_eq!(cov.as_array().unwrap().len(), 4);
    for row in cov.as_array().unwrap() {
        for v in row.as_array().unwrap() {
            let v = v.as_f64().unwrap();
            assert!((0.0..=1.0).contains(&v));
        }
    }
    // the robustness summary: the same plants for every case
    let rob = &results["robustness"];
    assert_eq!(rob["samples"], 3);
    assert_eq!(rob["cases"].as_array().unwrap().len(), cases.len());
    assert!(md.contains("## Robustness"));
    // a frequency file per case
    for case in cases {
        let f = read(&r.out.join(case["frequency_file"].as_str().unwrap()));
        assert!(f.starts_with("frequency_hz,"), "{}", &f[..40]);
        assert_eq!(f.lines().count(), 5);
    }
}

#[test]
fn every_figure_is_valid_svg_referenced_and_inlined() {
    let r = small();
    let md = read(&r.out.join("report.md"));
    let html = read(&r.out.join("report.html"));
    let mut figures: Vec<String> = std::fs::read_dir(&r.out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".svg"))
        .collect();
    figures.sort();
    assert_eq!(
        figures,
        [
            "frequency.svg",
            "fronts.svg",
            "hypervolume.svg",
            "indicators.svg",
            "robustness.svg",
            "time-responses.svg",
            "time-window.svg"
        ]
    );
    for name in &figures {
        let svg = read(&r.out.join(name));
        let doc = roxmltree::Document::parse(&svg)
            .unwrap_or_else(|e| panic!("{name} is not well-formed XML: {e}"));
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg", "{name}");
        assert_eq!(
            root.tag_name().namespace(),
            Some("http://www.w3.org/2000/svg"),
            "{name}"
        );
        assert!(root.attribute("viewBox").is_some(), "{name}");
        assert!(md.contains(&format!("]({name})")), "report.md shows {name}");
        assert!(html.contains(svg.trim_end()), "report.html inlines {name}");
    }
    // ids are unique on the page (clip paths of different figures must not collide)
    let ids: Vec<&str> = html
        .match_indices(" id=\"")
        .map(|(i, _)| {
            let rest = &html[i + 5..];
            &rest[..rest.find('"').unwrap()]
        })
        .collect();
    let mut sorted = ids.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), ids.len(), "duplicate ids in report.html");
    // self-contained
    assert!(!html.contains("<script"));
    assert!(!html.contains("src="));
    for (i, _) in html.match_indices("href=\"") {
        assert!(html[i + 6..].starts_with('#'), "{}", &html[i..i + 60]);
    }
}

/// `scripts/check-report.sh` in headless Chromium: no text leaves its figure or legend
/// box, no texts overlap, no legend covers data. Skipped (with a note) without Chromium.
#[test]
fn report_texts_fit_in_chromium() {
    texts_fit_in_chromium(&small().out);
}

/// `scripts/check-report.sh` passes on the report in `out` (skipped without Chromium).
fn texts_fit_in_chromium(out: &Path) {
    let o = Command::new("bash")
        .arg(repo("scripts/check-report.sh"))
        .arg("--no-install")
        .arg(out)
        .output()
        .expect("bash runs");
    match o.status.code() {
        Some(77) => {
            eprintln!("note: no Chromium on PATH; the browser check of the report is skipped")
        }
        Some(0) => assert!(String::from_utf8_lossy(&o.stdout).contains("checked")),
        _ => panic!(
            "check-report failed:\n{}{}",
            String::from_utf8_lossy(&o.stdout),
            stderr(&o)
        ),
    }
}

#[test]
fn bad_arguments_are_input_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let out = out.to_str().unwrap();
    for (args, what) in [
        (vec!["compare", "--out", out, "--pop", "8"], "--tune"),
        (
            vec!["compare", "--out", out, "--controllers", "lqr,foo"],
            "unknown controller",
        ),
        (
            vec!["compare", "--out", out, "--samples", "3"],
            "[uncertainty]",
        ),
        (
            vec![
                "compare",
                "--out",
                out,
                "--controllers",
                "passive",
                "--tune",
            ],
            "--tune",
        ),
    ] {
        let o = ridelab(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(what), "{args:?}: {}", stderr(&o));
    }
}

/// Everything but the timings and the thread count, recursively.
fn without_timings(v: &Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(
            m.iter()
                .filter(|(k, _)| {
                    !matches!(
                        k.as_str(),
                        "timings_s" | "threads" | "seconds" | "evaluation_seconds"
                    )
                })
                .map(|(k, v)| (k.clone(), without_timings(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.iter().map(without_timings).collect()),
        other => other.clone(),
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let r = small();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("one-thread");
    let scenario = repo("scenarios/quanser-rig-uncertain.toml");
    let mut args = vec![
        "compare",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--threads",
        "1",
    ];
    args.extend_from_slice(SMALL);
    let o = ridelab(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let (a, b) = (
        read_json(&r.out.join("results.json")),
        read_json(&out.join("results.json")),
    );
    let (mut a, mut b) = (without_timings(&a), without_timings(&b));
    // the command line names the output folder
    a["command"] = Value::Null;
    b["command"] = Value::Null;
    assert_eq!(a, b);
    for name in [
        "front-lqr.csv",
        "frequency-hosmc-tuned.csv",
        "scenarios/smc-tuned.toml",
    ] {
        assert_eq!(read(&r.out.join(name)), read(&out.join(name)), "{name}");
    }
}

#[test]
fn a_csv_road_travels_with_the_scenario_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("csv");
    let scenario = repo("scenarios/csv-road.toml");
    let o = ridelab(&[
        "compare",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--controllers",
        "passive",
        "--set",
        "simulation.duration=1",
        "--set",
        "frequency.points=2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("scenarios/road-ramp.csv").is_file());
    // without --tune the report points at --tune, not at fronts it does not have
    let md = read(&out.join("report.md"));
    assert!(!md.contains("the tuned fronts show"), "{md}");
    assert!(
        md.contains("`--tune` adds each controller's tuned front"),
        "{md}"
    );
    // simulate from elsewhere: the scenario names the copy beside it
    let sim = dir.path().join("sim");
    let o = Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .current_dir(dir.path())
        .args([
            "simulate",
            out.join("scenarios/passive.toml").to_str().unwrap(),
            "--out",
            sim.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let results = read_json(&out.join("results.json"));
    let simulated = read_json(&sim.join("indicators.json"));
    assert_eq!(results["cases"][0]["indicators"]["rci"], simulated["rci"]);
}

/// A tuning that finds no feasible gains does not sink the comparison (issue 26): the
/// report is written (exit 0), names the controller and its least-violating candidate,
/// `results.json` lists it under `failed_tunings`, and no tuned case is made of it. The
/// candidate's broken constraint is what `simulate` gives for its gains: `g` is its
/// `max_suspension_travel` minus the bound, bit for bit.
#[test]
fn a_tuning_without_feasible_gains_is_reported_not_fatal() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("compare");
    let scenario = repo("scenarios/quanser-rig.toml");
    let common = [
        "--set",
        "simulation.duration=2",
        "--set",
        "tuning.constraints.max_suspension_travel=0.001",
    ];
    let mut args = vec![
        "compare",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--controllers",
        "passive,skyhook",
        "--tune",
        "--pop",
        "8",
        "--gen",
        "2",
        "--set",
        "frequency.points=4",
    ];
    args.extend(common);
    let o = ridelab(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("no feasible gains"), "{}", stderr(&o));
    let results = read_json(&out.join("results.json"));
    let ids: Vec<&str> = results["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["passive", "skyhook"]);
    let failed = results["failed_tunings"].as_array().unwrap();
    assert_eq!(failed.len(), 1);
    assert_eq!(failed[0]["controller"], "skyhook");
    let least = &failed[0]["least_violating"];
    let broken = least["broken"].as_array().unwrap();
    assert_eq!(broken.len(), 1, "{least}");
    assert_eq!(broken[0]["constraint"], "max_suspension_travel");
    let g = broken[0]["g"].as_f64().unwrap();
    assert!(g > 0.0);
    let md = read(&out.join("report.md"));
    assert!(md.contains("**No feasible gains for sky-hook.**"), "{md}");
    // the candidate replays
    let gains = &least["gains"];
    let sim_out = dir.path().join("sim");
    let c_sky = format!("controller.c_sky={}", gains["c_sky"]);
    let c_ground = format!("controller.c_ground={}", gains["c_ground"]);
    let mut args = vec![
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        sim_out.to_str().unwrap(),
        "--no-trace",
        "--set",
        "controller.kind=skyhook",
        "--set",
        &c_sky,
        "--set",
        &c_ground,
    ];
    args.extend(common);
    let o = ridelab(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let sim = read_json(&sim_out.join("indicators.json"));
    let travel = sim["max_suspension_travel"].as_f64().unwrap();
    assert_eq!(
        (travel - 0.001).to_bits(),
        g.to_bits(),
        "{travel} − 0.001 against {g}"
    );
}

/// Bounds per kind (issue 26): a `[tuning.bounds]` key that one of the compared kinds
/// does not tune is refused before anything runs (exit 2, no output folder), naming the
/// per-kind table; in `[tuning.bounds.lqr]` it is the LQR tuning's bound and no other's.
#[test]
fn tuning_bounds_per_kind_are_checked_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = repo("scenarios/quanser-rig.toml");
    let run = |out: &Path, bound: &str| {
        ridelab(&[
            "compare",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--controllers",
            "skyhook,lqr",
            "--tune",
            "--pop",
            "8",
            "--gen",
            "2",
            "--set",
            "simulation.duration=2",
            "--set",
            "frequency.points=4",
            "--set",
            bound,
        ])
    };
    let flat = dir.path().join("flat");
    let o = run(&flat, "tuning.bounds.q_velocity=[0.1, 10]");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("q_velocity is a parameter of kind \"lqr\", not of \"skyhook\"")
            && stderr(&o).contains("[tuning.bounds.KIND]"),
        "{}",
        stderr(&o)
    );
    assert!(!flat.exists(), "nothing runs, nothing is written");
    let own = dir.path().join("own");
    let o = run(&own, "tuning.bounds.lqr.q_velocity=[0.1, 10]");
    assert!(o.status.success(), "{}", stderr(&o));
    let results = read_json(&own.join("results.json"));
    let tunings = results["tunings"].as_array().unwrap();
    let lqr = tunings.iter().find(|t| t["controller"] == "lqr").unwrap();
    let i = lqr["variables"]
        .as_array()
        .unwrap()
        .iter()
        .position(|v| v == "log10_q_velocity")
        .unwrap();
    assert_eq!(lqr["bounds"][i], serde_json::json!([-1.0, 1.0]));
    // the case file carries the table, so simulate reads the same scenario
    let case = read(&own.join("scenarios/lqr-tuned.toml"));
    assert!(case.contains("[tuning.bounds.lqr]"), "{case}");
}

#[test]
fn one_report_compares_the_car_on_an_actuator_and_on_a_semi_active_damper() {
    // scenarios/car.toml's [compare]: passive, the case `semi-active` (its own controller
    // and actuator, docs/model.md §18), LQR on the estimate and the reference-model HOSMC
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("car");
    let car = repo("scenarios/car.toml");
    let budget = [
        "--tune",
        "--pop",
        "8",
        "--gen",
        "2",
        "--set",
        "simulation.duration=2",
        "--set",
        "frequency.points=4",
    ];
    let mut args = vec![
        "compare",
        car.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(&budget);
    let o = ridelab(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let results = read_json(&out.join("results.json"));
    let cases = results["cases"].as_array().unwrap();
    let ids: Vec<&str> = cases.iter().map(|c| c["id"].as_str().unwrap()).collect();
    assert_eq!(
        ids,
        [
            "passive",
            "semi-active",
            "lqr",
            "hosmc",
            "semi-active-tuned",
            "lqr-tuned",
            "hosmc-tuned"
        ]
    );
    assert_eq!(cases[1]["controller"], "skyhook");
    assert_eq!(cases[1]["label"], "sky-hook [semi-active]");
    // the default list is the scenario's, so the command line does not name it
    assert!(
        !results["command"]
            .as_str()
            .unwrap()
            .contains("--controllers"),
        "{}",
        results["command"]
    );
    let md = read(&out.join("report.md"));
    resimulated_bit_for_bit(&out, &results, &table_after(&md, "## Indicators")[1..]);
    // two objectives: the fronts' scatter matrix has a name and three ranges per axis
    texts_fit_in_chromium(&out);
    // the case is the shipped semi-active car: its run is that file's, bit for bit
    let alone = dir.path().join("alone");
    let o = ridelab(&[
        "simulate",
        repo("scenarios/car-semi-active.toml").to_str().unwrap(),
        "--out",
        alone.to_str().unwrap(),
        "--set",
        "simulation.duration=2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sim = read_json(&alone.join("indicators.json"));
    for (key, v) in cases[1]["indicators"].as_object().unwrap() {
        assert_eq!(v, &sim[key], "semi-active {key}");
    }
    // its tuning is the case's: its own front file, its row of the coverage matrix
    let tunings = results["tunings"].as_array().unwrap();
    assert_eq!(tunings[0]["case"], "semi-active");
    assert_eq!(tunings[0]["controller"], "skyhook");
    assert_eq!(tunings[0]["front_file"], "front-semi-active.csv");
    assert!(out.join("front-semi-active.csv").is_file());
    assert_eq!(
        results["fronts"]["coverage"]["order"],
        serde_json::json!(["semi-active", "lqr", "hosmc"])
    );
    // the tuned semi-active case kept its damper: it never pushes
    let tuned = read(&out.join("scenarios/semi-active-tuned.toml"));
    assert!(tuned.contains("kind = \"semi_active\""), "{tuned}");
    assert!(!tuned.contains("[compare"), "{tuned}");
    assert!(
        md.contains(
            "The case `semi-active` is this scenario with its own `[controller]` and `[actuator]`"
        ),
        "{md}"
    );
    // a list may name the case; a name that is neither a kind nor a case says which are
    let o = ridelab(&[
        "compare",
        car.to_str().unwrap(),
        "--out",
        dir.path().join("bad").to_str().unwrap(),
        "--controllers",
        "passive,semiactive",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("`semiactive`") && e.contains("(the cases: semi-active)"),
        "{e}"
    );
    assert!(!dir.path().join("bad").exists());
}
