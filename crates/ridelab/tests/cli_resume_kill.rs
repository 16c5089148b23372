//! A tuning killed with SIGKILL at any moment — after 10 %, 50 % or 90 % of its
//! generations, with a checkpoint at every generation or before its first one — ends
//! with `--resume` in the files of the uninterrupted run (`pareto.csv`,
//! `compromise.json`, byte for byte); a new run into a folder that holds an interrupted
//! one is refused unless `--resume` or `--force` says what to do with it.
//!
//! The kill point is deterministic: the hidden `--stall-after N` makes the binary say
//! "stalled after generation N" on standard error and wait; the test then kills it
//! (`Child::kill`, SIGKILL on Unix: no handler, no checkpoint written on the way out).

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Output, Stdio};

const GENERATIONS: u64 = 20;

fn args<'a>(scenario: &'a str, out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "tune",
        scenario,
        "--controller",
        "hosmc",
        "--out",
        out.to_str().unwrap(),
        "--pop",
        "12",
        "--gen",
        "20",
        "--seed",
        "7",
        "--quiet",
    ];
    a.extend_from_slice(extra);
    a
}

fn ridelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Run until the binary stalls after generation `n`, then SIGKILL it.
fn kill_after(scenario: &str, out: &Path, n: u64, checkpoint_interval: &str) {
    let n = n.to_string();
    let extra = [
        "--stall-after",
        n.as_str(),
        "--checkpoint-interval",
        checkpoint_interval,
    ];
    let mut child = Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(args(scenario, out, &extra))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let mut seen = Vec::new();
    for line in BufReader::new(child.stderr.take().unwrap()).lines() {
        let line = line.unwrap();
        if line.starts_with("stalled after generation") {
            if checkpoint_interval == "0" {
                // the writer thread has this generation's state: let a checkpoint reach
                // the disk, so that the kill lands in a run that has one
                let cp = out.join("checkpoint.json");
                let t0 = std::time::Instant::now();
                while !cp.exists() && t0.elapsed().as_secs() < 60 {
                    std::thread::sleep(std::time::Duration::from_millis(5));
                }
            }
            child.kill().unwrap();
            let status = child.wait().unwrap();
            assert_eq!(status.code(), None, "killed by a signal");
            return;
        }
        seen.push(line);
    }
    let status = child.wait().unwrap();
    panic!("ended ({status}) without stalling:\n{}", seen.join("\n"));
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn short_scenario(dir: &Path) -> String {
    let p = dir.join("short.toml");
    std::fs::write(&p, "[road]\nstart = 0.2\n[simulation]\nduration = 0.6\n").unwrap();
    p.display().to_string()
}

#[test]
fn a_kill_at_any_moment_resumes_to_the_uninterrupted_files() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path());
    let whole = d.path().join("whole");
    let o = ridelab(&args(&s, &whole, &[]));
    assert!(o.status.success(), "{}", stderr(&o));
    // (kill after generation, checkpoint interval in s): a checkpoint at every generation
    // at 10, 50 and 90 % of the run; none yet (the first due after 1000 s) at 50 %
    for (n, interval) in [
        (GENERATIONS / 10, "0"),
        (GENERATIONS / 2, "0"),
        (GENERATIONS * 9 / 10, "0"),
        (GENERATIONS / 2, "1000"),
    ] {
        let cut = d.path().join(format!("cut-{n}-{interval}"));
        kill_after(&s, &cut, n, interval);
        assert!(cut.join("run.json").exists());
        assert_eq!(
            cut.join("checkpoint.json").exists(),
            interval == "0",
            "after generation {n}, checkpoint interval {interval} s"
        );
        assert!(!cut.join("compromise.json").exists());
        let o = ridelab(&args(&s, &cut, &["--resume"]));
        assert!(o.status.success(), "kill after {n}: {}", stderr(&o));
        let said = String::from_utf8_lossy(&o.stdout);
        if interval == "0" {
            assert!(said.contains("resumed at generation "), "{said}");
        } else {
            assert!(
                said.contains("resumed a run stopped before its first checkpoint"),
                "{said}"
            );
        }
        for f in ["pareto.csv", "compromise.json"] {
            assert_eq!(
                read(&whole.join(f)),
                read(&cut.join(f)),
                "{f} after a kill after generation {n} (checkpoint interval {interval} s)"
            );
        }
    }
}

#[test]
fn a_new_run_over_an_interrupted_one_needs_resume_or_force() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path());
    let out = d.path().join("o");
    kill_after(&s, &out, 3, "0");
    let before = read(&out.join("checkpoint.json"));
    let o = ridelab(&args(&s, &out, &[]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains(&format!(
            "{}: holds an interrupted tuning (checkpoint.json at generation ",
            out.display()
        )) && e.contains("--resume")
            && e.contains("--force"),
        "{e}"
    );
    assert_eq!(read(&out.join("checkpoint.json")), before, "kept as it was");
    // also before the first checkpoint (only run.json)
    let early = d.path().join("early");
    kill_after(&s, &early, 3, "1000");
    let o = ridelab(&args(&s, &early, &[]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("stopped before its first checkpoint"));
    // --force starts again: the uninterrupted run's files; --force with --resume is refused
    let o = ridelab(&args(&s, &out, &["--force", "--resume"]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = ridelab(&args(&s, &out, &["--force"]));
    assert!(o.status.success(), "{}", stderr(&o));
    let whole = d.path().join("whole");
    assert!(ridelab(&args(&s, &whole, &[])).status.success());
    assert_eq!(
        read(&whole.join("pareto.csv")),
        read(&out.join("pareto.csv"))
    );
    // a finished run is no interrupted one: running again overwrites it
    let o = ridelab(&args(&s, &whole, &[]));
    assert!(o.status.success(), "{}", stderr(&o));
}
