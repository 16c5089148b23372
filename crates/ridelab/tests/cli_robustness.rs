//! `ridelab robustness` through the binary: replay of a written sample, zero spread,
//! thread independence, prefixes (shards), pairing on the same plants, bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

fn ridelab(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(args)
        .output()
        .expect("run ridelab")
}

fn ok(args: &[&str]) {
    let o = ridelab(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

const SCENARIO: &str = r#"
[simulation]
duration = 2.0

[uncertainty]
seed = 11

[uncertainty.vehicle]
sprung_mass = { uniform = [2.0, 3.0] }
suspension_stiffness = { normal = [900.0, 60.0] }
"#;

fn setup(d: &Path, text: &str) -> PathBuf {
    let p = d.join("u.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn table(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

#[test]
fn a_written_sample_replays_bit_for_bit_through_simulate() {
    let d = tempfile::tempdir().unwrap();
    let s = setup(d.path(), SCENARIO);
    let out = d.path().join("r");
    ok(&[
        "robustness",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--samples",
        "6",
        "--controllers",
        "hosmc,passive",
        "--write-scenario",
        "4",
        "--quiet",
    ]);
    // one file per controller, each replaying that controller's row (issue 26)
    assert!(!out.join("sample-4.toml").exists());
    let (h, rows) = table(&out.join("samples.csv"));
    for kind in ["hosmc", "passive"] {
        let sim = d.path().join(format!("s4-{kind}"));
        ok(&[
            "simulate",
            out.join(format!("sample-4-{kind}.toml")).to_str().unwrap(),
            "--out",
            sim.to_str().unwrap(),
        ]);
        let ind: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(sim.join("indicators.json")).unwrap())
                .unwrap();
        assert_eq!(ind["controller"], kind);
        let row = rows.iter().find(|r| r[0] == kind && r[1] == "4").unwrap();
        for name in [
            "rci", "rhi", "cei", "ci", "psi1", "psi3", "psi4", "aw_rms", "vdv", "mtvv",
        ] {
            let j = h.iter().position(|c| c == name).unwrap();
            let want = &ind[name];
            let got: f64 = row[j].parse().unwrap();
            assert_eq!(got, want.as_f64().unwrap(), "{kind} {name}");
        }
    }
}

#[test]
fn zero_spread_reproduces_the_nominal_run_in_every_sample() {
    let d = tempfile::tempdir().unwrap();
    let s = setup(
        d.path(),
        "[simulation]\nduration = 2.0\n[uncertainty.vehicle]\nsprung_mass = { normal = [2.45, 0.0] }\n",
    );
    let out = d.path().join("r");
    ok(&[
        "robustness",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--samples",
        "3",
        "--quiet",
    ]);
    let sim = d.path().join("nominal");
    ok(&[
        "simulate",
        s.to_str().unwrap(),
        "--out",
        sim.to_str().unwrap(),
    ]);
    let ind: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sim.join("indicators.json")).unwrap())
            .unwrap();
    let (h, rows) = table(&out.join("samples.csv"));
    assert_eq!(rows.len(), 3);
    let j = h.iter().position(|c| c == "rci").unwrap();
    for r in &rows {
        assert_eq!(r[2], "2.45");
        assert_eq!(r[j].parse::<f64>().unwrap(), ind["rci"].as_f64().unwrap());
    }
}

#[test]
fn files_do_not_depend_on_threads_and_shards_are_prefixes() {
    let d = tempfile::tempdir().unwrap();
    let s = setup(d.path(), SCENARIO);
    let run = |name: &str, t: &str, n: &str| {
        let out = d.path().join(name);
        ok(&[
            "robustness",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--samples",
            n,
            "--threads",
            t,
            "--controllers",
            "smc,skyhook",
            "--quiet",
        ]);
        out
    };
    let (a, b) = (run("t1", "1", "8"), run("t2", "2", "8"));
    for f in ["samples.csv", "summary.json", "robustness.svg"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    // the draws of sample i depend only on the seed and i: 4 samples are the first rows of 8
    let c = run("t3", "2", "4");
    let (_, full) = table(&a.join("samples.csv"));
    let (_, part) = table(&c.join("samples.csv"));
    assert_eq!(part[..], full[..8]);
}

#[test]
fn every_controller_runs_on_the_same_plants() {
    let d = tempfile::tempdir().unwrap();
    let s = setup(d.path(), SCENARIO);
    let out = d.path().join("r");
    ok(&[
        "robustness",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--samples",
        "12",
        "--controllers",
        "passive,hosmc",
        "--quiet",
    ]);
    let (h, rows) = table(&out.join("samples.csv"));
    assert_eq!(
        &h[..4],
        [
            "controller",
            "sample",
            "vehicle.sprung_mass",
            "vehicle.suspension_stiffness"
        ]
    );
    let mut distinct = std::collections::BTreeSet::new();
    for pair in rows.chunks(2) {
        assert_eq!(pair[0][1], pair[1][1]);
        // the same drawn plant for both controllers of a sample
        assert_eq!(pair[0][2..4], pair[1][2..4]);
        distinct.insert(pair[0][2].clone());
    }
    assert_eq!(distinct.len(), 12, "every sample is a different plant");
    // the summary's paired counts are those of the rows, sample by sample
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let j = h.iter().position(|c| c == "rci").unwrap();
    let better = rows
        .chunks(2)
        .filter(|p| p[0][j].parse::<f64>().unwrap() < p[1][j].parse::<f64>().unwrap())
        .count();
    // the drawn parameters as [uncertainty] spells them (issue 26: it was a Rust
    // debug string)
    assert_eq!(
        summary["parameters"][0]["distribution"],
        serde_json::json!({ "uniform": [2.0, 3.0] })
    );
    let pair = &summary["pairs"][0];
    assert_eq!(pair["a"], "passive");
    assert_eq!(
        pair["indicators"]["rci"]["a_better"].as_u64().unwrap() as usize,
        better
    );
}

#[test]
fn bad_input_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let s = setup(d.path(), SCENARIO);
    for (args, want) in [
        (vec!["--samples", "0"], "at least 1"),
        (vec!["--controllers", "lqr,foo"], "unknown controller"),
    ] {
        let mut a = vec![
            "robustness",
            s.to_str().unwrap(),
            "--out",
            d.path().to_str().unwrap(),
        ];
        a.extend(args);
        let o = ridelab(&a);
        assert_eq!(o.status.code(), Some(2), "{a:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(want));
    }
}

/// A study killed while it streams samples.csv leaves the atomic writer's hidden
/// temporary file; the next run into the folder removes it (the folder's lock says no
/// other run is writing there) and writes its files.
#[test]
fn a_killed_runs_temporary_file_is_removed_by_the_next_run() {
    let d = tempfile::tempdir().unwrap();
    let s = setup(d.path(), SCENARIO);
    let out = d.path().join("r");
    std::fs::create_dir_all(&out).unwrap();
    let stale = out.join(".ridelab-AbC123.tmp");
    std::fs::write(&stale, "controller,sample\nhosmc,0\n").unwrap();
    let keep = out.join(".ridelab-notes.txt");
    std::fs::write(&keep, "not ours to remove").unwrap();
    ok(&[
        "robustness",
        s.to_str().unwrap(),
        "--samples",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!stale.exists(), "the dead run's temporary file is removed");
    assert!(keep.exists(), "only the writer's temporaries");
    assert_eq!(table(&out.join("samples.csv")).1.len(), 3);
}
