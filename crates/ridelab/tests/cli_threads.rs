//! `--threads`: at most the machine's cores and the work there is (each worker thread
//! holds a copy of the problem: `--threads 100000` once grew to 24 GB), 0 an error, and
//! the results the same for any value.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn ridelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn short_scenario(dir: &Path) -> String {
    let p = dir.join("short.toml");
    std::fs::write(
        &p,
        "[road]\nstart = 0.2\n[simulation]\nduration = 0.5\n[uncertainty]\nsamples = 6\n\
         [uncertainty.vehicle]\nsprung_mass = { uniform = [1.96, 2.94] }\n",
    )
    .unwrap();
    p.display().to_string()
}

fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The process's thread count, from /proc (Linux).
fn threads_of(pid: u32) -> Option<usize> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("Threads:"))
        .and_then(|n| n.trim().parse().ok())
}

#[test]
fn a_tuning_starts_no_more_threads_than_cores() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path());
    let out = d.path().join("o");
    // 64 candidates: four banks of 16 lanes, so up to four threads would have work
    let mut child = Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args([
            "tune",
            &s,
            "--controller",
            "smc",
            "--pop",
            "64",
            "--gen",
            "4",
            "--threads",
            "1000",
            "--quiet",
            "--stall-after",
            "2",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let stalled = lines.any(|l| l.unwrap().starts_with("stalled after generation"));
    let count = threads_of(child.id());
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(stalled, "the run stalled after generation 2");
    let Some(count) = count else {
        eprintln!("no /proc: thread count not checked");
        return;
    };
    // the main thread and cores − 1 workers, the checkpoint writer, the Ctrl-C handler
    assert!(
        count <= cores() + 2,
        "{count} threads with --threads 1000 on {} cores",
        cores()
    );
}

#[test]
fn any_thread_count_gives_the_same_files_and_zero_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path());
    let run = |cmd: &[&str], t: &str, name: &str| {
        let out = d.path().join(name);
        let mut a = cmd.to_vec();
        a.extend(["--threads", t, "--out", out.to_str().unwrap()]);
        let o = ridelab(&a);
        assert!(o.status.success(), "{a:?}: {}", stderr(&o));
        out
    };
    let tune = [
        "tune",
        &s,
        "--controller",
        "smc",
        "--pop",
        "20",
        "--gen",
        "3",
        "--quiet",
    ];
    let (a, b) = (run(&tune, "1", "t1"), run(&tune, "100000", "tmany"));
    for f in ["pareto.csv", "compromise.json"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    let robust = ["robustness", &s, "--controllers", "passive,smc", "--quiet"];
    let (a, b) = (run(&robust, "1", "r1"), run(&robust, "100000", "rmany"));
    assert_eq!(
        std::fs::read(a.join("samples.csv")).unwrap(),
        std::fs::read(b.join("samples.csv")).unwrap()
    );
    for cmd in [
        vec!["tune", &s, "--controller", "smc"],
        vec!["robustness", &s],
        vec!["frequency", &s],
        vec!["compare", &s],
        vec!["tune", "--problem", "zdt1"],
    ] {
        let out = d.path().join("zero");
        let mut a = cmd.clone();
        a.extend(["--threads", "0", "--out", out.to_str().unwrap()]);
        let o = ridelab(&a);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("--threads: expected at least 1 thread, found 0"),
            "{a:?}: {}",
            stderr(&o)
        );
    }
}
