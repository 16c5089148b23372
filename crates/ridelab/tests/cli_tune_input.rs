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

fn zdt1(out: &std::path::Path, gen: u64, extra: &[&str]) -> Output {
    let g = gen.to_string();
    let mut args = vec![
        "--problem",
        "zdt1",
        "--pop",
        "12",
        "--seed",
        "5",
        "--gen",
        &g,
    ];
    args.extend_from_slice(extra);
    tune_problem(out, &args)
}

fn read(p: &std::path::Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `history.csv` without its two wall-time columns.
fn history_without_times(dir: &std::path::Path) -> Vec<String> {
    read(&dir.join("history.csv"))
        .lines()
        .map(|l| l.split(',').take(5).collect::<Vec<_>>().join(","))
        .collect()
}

#[test]
fn a_finished_run_can_be_extended_with_more_generations() {
    let d = tempfile::tempdir().unwrap();
    let (whole, ext) = (d.path().join("whole"), d.path().join("ext"));
    assert!(zdt1(&whole, 9, &[]).status.success());
    assert!(zdt1(&ext, 5, &[]).status.success());
    let o = zdt1(&ext, 9, &["--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        read(&whole.join("pareto.csv")),
        read(&ext.join("pareto.csv"))
    );
    assert_eq!(history_without_times(&whole), history_without_times(&ext));
    // the manifest records the new budget
    assert!(read(&ext.join("run.json")).contains("\"generations\": 9"));
}

#[test]
fn resume_with_other_arguments_names_each_field_and_both_values() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    assert!(zdt1(&out, 3, &[]).status.success());
    let o = tune_problem(
        &out,
        &[
            "--problem",
            "zdt1",
            "--pop",
            "16",
            "--seed",
            "5",
            "--gen",
            "3",
            "--resume",
            "--algorithm",
            "gamultiobj",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("algorithm: recorded \"nsga2\", now \"gamultiobj\""),
        "{e}"
    );
    assert!(e.contains("population: recorded 12, now 16"), "{e}");
    assert!(!e.contains("seed"), "{e}");
}

/// Ctrl-C: the run stops after the current generation with its checkpoint, says how to
/// continue and exits 130; `--resume` then ends with the uninterrupted run's front.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_with_a_checkpoint_and_exit_130() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let child = Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(["tune", "--problem", "zdt1", "--pop", "12", "--seed", "5"])
        .args(["--gen", "100000000", "--quiet", "--out"])
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !out.join("checkpoint.json").exists() {
        assert!(t0.elapsed().as_secs() < 60, "no checkpoint written");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{e}");
    assert!(!out.join("pareto.csv").exists());
    let g: u64 = e
        .strip_prefix("interrupted at generation ")
        .and_then(|r| r.split(';').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{e}"));
    assert!(e.contains("; rerun with --resume"), "{e}");
    // continue a little past the interruption and compare with an uninterrupted run
    let until = g + 3;
    let r = zdt1(&out, until, &["--resume"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let whole = d.path().join("whole");
    assert!(zdt1(&whole, until, &[]).status.success());
    assert_eq!(
        read(&whole.join("pareto.csv")),
        read(&out.join("pareto.csv"))
    );
}
