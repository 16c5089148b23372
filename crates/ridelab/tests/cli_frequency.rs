//! `ridelab frequency` through the binary: the files, their columns, the exact passive
//! columns, the thread independence, and bad input.

use std::path::Path;
use std::process::Command;

fn ridelab(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(args)
        .output()
        .expect("run ridelab")
}

fn rows(p: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn passive_response_files_and_exact_columns() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("f");
    let o = ridelab(&[
        "frequency",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "controller.kind=passive",
        "--set",
        "frequency.points=8",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = rows(&out.join("frequency.csv"));
    assert_eq!(
        r[0],
        [
            "frequency_hz",
            "ys",
            "ys_ddot",
            "suspension_travel",
            "tire_force",
            "u",
            "ys_exact",
            "ys_ddot_exact",
            "suspension_travel_exact",
            "tire_force_exact"
        ]
    );
    assert_eq!(r.len(), 9, "a header and one row per frequency");
    assert_eq!(r[1][0], "0.5");
    assert_eq!(r[8][0], "20.0", "the last frequency is max exactly");
    for row in &r[1..] {
        let v: Vec<f64> = row.iter().map(|x| x.parse().unwrap()).collect();
        assert_eq!(v[5], 0.0, "the passive command is 0");
        for i in 1..5 {
            // sampled against exact: within 1 % (leakage and the start-up transient left)
            assert!((v[i] / v[i + 5] - 1.0).abs() < 1e-2, "{row:?}");
        }
    }
    let svg = std::fs::read_to_string(out.join("frequency.svg")).unwrap();
    roxmltree::Document::parse(&svg).expect("valid SVG");
}

#[test]
fn several_controllers_and_thread_independence() {
    let d = tempfile::tempdir().unwrap();
    let run = |t: &str| {
        let out = d.path().join(format!("t{t}"));
        let o = ridelab(&[
            "frequency",
            "--out",
            out.to_str().unwrap(),
            "--controllers",
            "passive,skyhook,hosmc",
            "--set",
            "frequency.points=6",
            "--threads",
            t,
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let (a, b) = (run("1"), run("2"));
    for f in [
        "frequency.csv",
        "frequency-passive.csv",
        "frequency-skyhook.csv",
        "frequency-hosmc.csv",
    ] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    // frequency.csv is the first listed controller's; only the passive one has exact columns
    assert_eq!(
        std::fs::read(a.join("frequency.csv")).unwrap(),
        std::fs::read(a.join("frequency-passive.csv")).unwrap()
    );
    assert_eq!(rows(&a.join("frequency-skyhook.csv"))[0].len(), 6);
}

#[test]
fn bad_controller_list_is_an_input_error() {
    let d = tempfile::tempdir().unwrap();
    for (list, want) in [
        ("passive,foo", "unknown controller `foo`"),
        ("lqr,lqr", "listed twice"),
    ] {
        let o = ridelab(&[
            "frequency",
            "--out",
            d.path().to_str().unwrap(),
            "--controllers",
            list,
        ]);
        assert_eq!(o.status.code(), Some(2), "{list}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(want), "{err}");
    }
    let o = ridelab(&[
        "frequency",
        "--out",
        d.path().to_str().unwrap(),
        "--set",
        "frequency.points=1",
    ]);
    assert_eq!(o.status.code(), Some(2));
}
