//! `ridelab tune`: arguments that cannot be meant are errors (exit status 2) that name the
//! option, never a panic (issue 13, item 7; issue 12).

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

fn tune_problem(out: &std::path::Path, extra: &[&str]) -> Output {
    let mut args = vec!["tune", "--out", out.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(extra);
    ridelab(&args)
}

#[test]
fn out_of_range_arguments_are_input_errors() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    for (args, says) in [
        // was exit 101: "cannot convert float seconds to Duration"
        (
            &["--problem", "zdt1", "--max-time", "1e20"][..],
            "--max-time",
        ),
        (&["--problem", "zdt1", "--max-time", "inf"], "--max-time"),
        (&["--problem", "zdt1", "--max-time", "0"], "--max-time"),
        // was silently ignored
        (
            &["--problem", "zdt1", "--objectives", "3"],
            "zdt1 has 2 objectives",
        ),
        (
            &["--controller", "smc", "--objectives", "3"],
            "--objectives",
        ),
        (&["--problem", "dtlz2", "--objectives", "16"], "2 to 15"),
        (&["--problem", "dtlz2", "--objectives", "1"], "2 to 15"),
        (&["--problem", "zdt1", "--pop", "100001"], "at most 100000"),
    ] {
        let o = tune_problem(&out, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn limits_that_are_accepted() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    // the longest --max-time, and --objectives 2 for ZDT (what it has)
    let o = tune_problem(
        &out,
        &[
            "--problem",
            "zdt1",
            "--objectives",
            "2",
            "--max-time",
            "1e15",
            "--pop",
            "8",
            "--gen",
            "2",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // 15 objectives: the per-generation hypervolume is an estimate, so this is quick
    let t = std::time::Instant::now();
    let o = tune_problem(
        &out,
        &[
            "--problem",
            "dtlz2",
            "--objectives",
            "15",
            "--pop",
            "40",
            "--gen",
            "3",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(t.elapsed().as_secs() < 30, "{:?}", t.elapsed());
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let last = history.lines().last().unwrap();
    let hv: f64 = last.split(',').nth(4).unwrap().parse().unwrap();
    assert!(hv > 0.0, "{last}");
}
