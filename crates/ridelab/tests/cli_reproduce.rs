//! `ridelab reproduce --quick` through the binary: the report's numbers are those that
//! `ridelab simulate` gives for the same gains, every figure is a well-formed SVG file
//! that report.md references and report.html inlines, and the results depend on the
//! seed only (not on the thread count).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use ridelab_report::common::{cell, INDICATOR_ROWS};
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

/// The figures the report must have.
const FIGURES: &[&str] = &[
    "fig3-road-disturbance.svg",
    "fig4-sprung-displacement.svg",
    "fig5-sprung-acceleration.svg",
    "fig6-suspension-travel.svg",
    "fig7-tire-force.svg",
    "fig8-control-force.svg",
    "fig9-indicators.svg",
    "sliding-variable.svg",
    "tuned-vs-paper.svg",
    "pareto-smc.svg",
    "pareto-hosmc.svg",
    "pareto-gains.svg",
    "convergence.svg",
    "sampling-ci.svg",
    "rig.svg",
];

/// `ridelab reproduce --quick --out OUT --threads T`, which must succeed.
fn reproduce_quick(out: &Path, threads: usize) -> Output {
    let t = threads.to_string();
    let o = ridelab(&[
        "reproduce",
        "--quick",
        "--out",
        out.to_str().unwrap(),
        "--threads",
        &t,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    o
}

struct Quick {
    _dir: tempfile::TempDir,
    out: PathBuf,
    stderr: String,
}

/// One `reproduce --quick` run shared by the tests of this file.
fn quick() -> &'static Quick {
    static RUN: OnceLock<Quick> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("report");
        let o = reproduce_quick(&out, 2);
        Quick {
            _dir: dir,
            out,
            stderr: stderr(&o),
        }
    })
}

/// A scenario file with the embedded defaults but for the controller and its gains.
fn scenario_with_gains(case: &Value) -> String {
    let kind = case["controller"].as_str().unwrap();
    let mut s = format!("[controller]\nkind = \"{kind}\"\n");
    for key in ["alpha", "k", "k1", "k2"] {
        if let Some(v) = case["gains"][key].as_f64() {
            s += &format!("{key} = {v:?}\n");
        }
    }
    s
}

fn simulate(scenario: &Path, out: &Path) -> Value {
    let o = ridelab(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    read_json(&out.join("indicators.json"))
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

/// The first table after the heading line that starts with `heading`.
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

#[test]
fn quick_report_numbers_equal_those_of_simulate() {
    let q = quick();
    assert!(q.stderr.contains("reproduce: tuning SMC"), "{}", q.stderr);
    assert!(q.stderr.contains("reproduce: done in"), "{}", q.stderr);
    let results = read_json(&q.out.join("results.json"));
    let md = read(&q.out.join("report.md"));
    let work = q.out.parent().unwrap().join("simulate");
    let cases = results["cases"].as_array().unwrap();
    let ids: Vec<&str> = cases.iter().map(|c| c["id"].as_str().unwrap()).collect();
    assert_eq!(
        ids,
        [
            "passive",
            "smc-paper",
            "hosmc-paper",
            "smc-tuned",
            "hosmc-tuned"
        ]
    );
    let mut simulated = std::collections::HashMap::new();
    for case in cases {
        let id = case["id"].as_str().unwrap();
        // a scenario file written here from the gains in results.json …
        std::fs::create_dir_all(&work).unwrap();
        let file = work.join(format!("{id}.toml"));
        std::fs::write(&file, scenario_with_gains(case)).unwrap();
        let sim = simulate(&file, &work.join(id));
        // … and the one reproduce wrote give the same indicators as the report
        let own = simulate(
            &q.out.join(case["scenario_file"].as_str().unwrap()),
            &work.join(format!("{id}-own")),
        );
        let mine = case["indicators"].as_object().unwrap();
        assert!(mine.len() >= 14, "{mine:?}");
        for (key, v) in mine {
            for other in [&sim, &own] {
                let (a, b) = (v.as_f64().unwrap(), other[key].as_f64().unwrap());
                assert!(
                    a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs()),
                    "{id} {key}: reproduce {a} vs simulate {b}"
                );
            }
        }
        assert_eq!(case["gains"], sim["gains"], "{id}");
        // results.json keeps margin_1/margin_2; indicators.json names them
        let (mine, theirs) = (&case["stability"], &sim["stability"]);
        for key in ["disturbance_bound", "delta", "satisfied"] {
            assert_eq!(mine[key], theirs[key], "{id} {key}");
        }
        if !mine.is_null() {
            let first = ["k_minus_delta", "k1_minus_2delta"]
                .iter()
                .find_map(|k| theirs.get(*k))
                .unwrap();
            assert_eq!(&mine["margin_1"], first, "{id}");
        }
        simulated.insert(id.to_string(), sim);
    }
    // the paper's gains are Table 1's
    assert_eq!(cases[1]["gains"]["k"], 0.55);
    assert_eq!(cases[2]["gains"]["k1"], 1.43);
    assert_eq!(cases[2]["gains"]["k2"], 9.69);

    // the indicator tables of report.md show simulate's numbers
    for (heading, smc, hosmc) in [
        ("### With the paper's gains", "smc-paper", "hosmc-paper"),
        ("### With the tuned gains", "smc-tuned", "hosmc-tuned"),
    ] {
        let rows = table_after(&md, heading);
        assert_eq!(rows[0][..3], ["indicator", "unit", "passive"]);
        assert_eq!(rows.len(), INDICATOR_ROWS.len() + 1, "{heading}");
        for (row, (key, label, _unit, scale)) in rows[1..].iter().zip(INDICATOR_ROWS) {
            assert_eq!(row[0], *label);
            let shown = |id: &str| cell(simulated[id][key].as_f64().unwrap() * scale);
            assert_eq!(row[2], shown("passive"), "{heading} {key} passive");
            assert_eq!(row[3], shown(smc), "{heading} {key} {smc}");
            assert_eq!(row[5], shown(hosmc), "{heading} {key} {hosmc}");
        }
    }
    // Table 1 shows the tuned gains
    let t1 = table_after(&md, "## Table 1");
    let k = simulated["smc-tuned"]["gains"]["k"].as_f64().unwrap();
    assert_eq!(t1[1][3], ridelab_report::common::sig(k, 4));
    let k2 = simulated["hosmc-tuned"]["gains"]["k2"].as_f64().unwrap();
    assert_eq!(t1[3][3], ridelab_report::common::sig(k2, 4));
    // the sampling study at the scenario's own Ts = 1 ms is the same simulation
    let row = results["sampling_study"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["sample_time"] == 0.001)
        .unwrap();
    for (col, id) in [
        ("smc_paper", "smc-paper"),
        ("hosmc_paper", "hosmc-paper"),
        ("smc_tuned", "smc-tuned"),
        ("hosmc_tuned", "hosmc-tuned"),
    ] {
        assert_eq!(row[col]["ci"], simulated[id]["ci"], "{col}");
    }
    let sampling = table_after(&md, "## The sampling study");
    assert_eq!(sampling.len(), 9);
    let r1ms = sampling.iter().find(|r| r[0] == "0.001").unwrap();
    assert_eq!(
        r1ms[1],
        cell(simulated["smc-paper"]["ci"].as_f64().unwrap())
    );
    assert_eq!(
        r1ms[2],
        cell(simulated["hosmc-paper"]["ci"].as_f64().unwrap())
    );
}

#[test]
fn the_rig_section_shows_what_simulate_gives_on_the_rig_scenarios() {
    let q = quick();
    let results = read_json(&q.out.join("results.json"));
    let md = read(&q.out.join("report.md"));
    let rig = &results["rig"];
    assert_eq!(rig["scenario"], "scenarios/quanser-rig.toml");
    let table = table_after(&md, "## The real rig");
    assert_eq!(table[0][0], "case");
    let cases = rig["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 5);
    let work = q.out.parent().unwrap().join("simulate-rig");
    for (case, row) in cases.iter().zip(&table[1..]) {
        let id = case["id"].as_str().unwrap();
        let sim = simulate(
            &q.out.join(case["scenario_file"].as_str().unwrap()),
            &work.join(id),
        );
        for key in ["rci", "aw_rms", "ci", "max_abs_u"] {
            assert_eq!(case["indicators"][key], sim[key], "{id} {key}");
        }
        assert_eq!(case["warnings"], sim["warnings"], "{id}");
        // the table's cells: RCI, aw_rms, CI, max |ū|
        let v = |k: &str| cell(sim[k].as_f64().unwrap());
        assert_eq!(row[1], v("rci"), "{id}");
        assert_eq!(row[3], v("aw_rms"), "{id}");
        assert_eq!(row[5], v("ci"), "{id}");
        assert_eq!(row[7], v("max_abs_u"), "{id}");
        assert_eq!(
            row[4],
            sim["comfort_reactions"]
                .as_array()
                .unwrap()
                .iter()
                .map(|r| r.as_str().unwrap())
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    // the reduction the text quotes is the one of these numbers
    let ci = |id: &str| {
        cases.iter().find(|c| c["id"] == id).unwrap()["indicators"]["ci"]
            .as_f64()
            .unwrap()
    };
    let red = 1.0 - ci("hosmc-paper") / ci("smc-paper");
    assert_eq!(rig["ci_reduction_paper"].as_f64().unwrap(), red);
    assert!(md.contains(&format!(
        "is {} on the rig with the paper's gains",
        ridelab_report::common::pct(red, false)
    )));
}

#[test]
fn every_figure_is_valid_svg_referenced_and_inlined() {
    let q = quick();
    let md = read(&q.out.join("report.md"));
    let html = read(&q.out.join("report.html"));
    let mut on_disk: Vec<String> = std::fs::read_dir(&q.out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".svg"))
        .collect();
    on_disk.sort();
    let mut expected: Vec<String> = FIGURES.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(on_disk, expected);
    for name in FIGURES {
        let svg = read(&q.out.join(name));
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
        assert!(
            doc.descendants().filter(|n| n.has_tag_name("text")).count() >= 5,
            "{name} has axis labels and titles"
        );
        assert!(md.contains(&format!("]({name})")), "report.md shows {name}");
        assert!(html.contains(svg.trim_end()), "report.html inlines {name}");
    }
    // self-contained: no scripts, no external resources, no links out but to anchors
    assert!(!html.contains("<script"));
    assert!(!html.contains("src="));
    for (i, _) in html.match_indices("href=\"") {
        assert!(html[i + 6..].starts_with('#'), "{}", &html[i..i + 60]);
    }
    for (i, _) in html.match_indices("http") {
        assert!(
            html[i..].starts_with("http://www.w3.org/2000/svg"),
            "{}",
            &html[i..i + 60]
        );
    }
    // the quick budget says so
    assert!(md.contains("**not converged**"));
    assert!(md.contains("ridelab reproduce --out"));
}

#[test]
fn results_depend_on_the_seed_not_the_threads_and_match_tune() {
    let q = quick();
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("one-thread");
    reproduce_quick(&out, 1);
    let strip = |mut v: Value| {
        let o = v.as_object_mut().unwrap();
        o.remove("timings_s");
        o.remove("threads");
        o.remove("command");
        for t in ["smc", "hosmc"] {
            o["tuning"][t].as_object_mut().unwrap().remove("seconds");
        }
        v
    };
    let a = strip(read_json(&q.out.join("results.json")));
    let b = strip(read_json(&out.join("results.json")));
    assert_eq!(a, b);
    assert_eq!(
        read(&q.out.join("pareto-hosmc.csv")),
        read(&out.join("pareto-hosmc.csv"))
    );

    // `ridelab tune` with the same budget finds the same compromise
    let results = read_json(&q.out.join("results.json"));
    for (controller, id) in [("smc", "smc-tuned"), ("hosmc", "hosmc-tuned")] {
        let dir = d.path().join(format!("tune-{controller}"));
        let pop = results["population"].to_string();
        let gen = results["generations"].to_string();
        let o = ridelab(&[
            "tune",
            "--controller",
            controller,
            "--pop",
            &pop,
            "--gen",
            &gen,
            "--seed",
            "1",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let c = read_json(&dir.join("compromise.json"));
        let case = results["cases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == id)
            .unwrap();
        assert_eq!(c["gains"], case["gains"], "{controller}");
    }
}

#[test]
fn bad_arguments_are_input_errors() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("r");
    for (args, needle) in [
        (vec!["--threads", "0"], "--threads"),
        (vec!["--pop", "2"], "--pop"),
        (vec!["--gen", "0"], "--gen"),
    ] {
        let mut all = vec!["reproduce", "--quick", "--out", out.to_str().unwrap()];
        all.extend(args);
        let o = ridelab(&all);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{}", stderr(&o));
        assert!(!out.join("report.html").exists());
    }
    // an output path that is a file
    let file = d.path().join("file");
    std::fs::write(&file, "x").unwrap();
    let o = ridelab(&["reproduce", "--quick", "--out", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// `scripts/check-report.sh` in headless Chromium: no text leaves its figure or legend
/// box, no texts overlap, no legend covers data. Skipped (with a note) without Chromium.
#[test]
fn report_texts_fit_in_chromium() {
    let q = quick();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/check-report.sh");
    let o = Command::new("bash")
        .arg(&script)
        .arg("--no-install")
        .arg(&q.out)
        .output()
        .expect("bash runs");
    match o.status.code() {
        Some(77) => {
            eprintln!("note: no Chromium on PATH; the browser check of the report is skipped")
        }
        Some(0) => assert!(
            String::from_utf8_lossy(&o.stdout).contains("checked"),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        ),
        _ => panic!(
            "check-report failed:\n{}{}",
            String::from_utf8_lossy(&o.stdout),
            stderr(&o)
        ),
    }
}
