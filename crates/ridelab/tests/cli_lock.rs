//! One run per output folder (`DIR/.ridelab.lock`): while a run writes into a folder,
//! every other command that would write there is refused with the folder and the
//! holder's process id; the lock goes with its process, however it ends.
//!
//! A tuning stalled by the hidden `--stall-after N` holds a folder for as long as the
//! test needs.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};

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
        "[road]\nstart = 0.2\n[simulation]\nduration = 0.5\n[uncertainty]\nsamples = 2\n",
    )
    .unwrap();
    p.display().to_string()
}

/// A tuning into `out` that holds it: returned once it has stalled after generation 1.
fn holder(scenario: &str, out: &Path) -> Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args([
            "tune",
            scenario,
            "--controller",
            "smc",
            "--pop",
            "8",
            "--gen",
            "5",
            "--quiet",
            "--stall-after",
            "1",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let lines = BufReader::new(child.stderr.take().unwrap()).lines();
    for line in lines {
        if line.unwrap().starts_with("stalled after generation") {
            return child;
        }
    }
    panic!("the holder ended without stalling: {:?}", child.wait());
}

#[test]
fn a_second_run_into_a_held_folder_is_refused_by_every_command() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path());
    let out = d.path().join("o");
    let mut first = holder(&s, &out);
    let o = out.to_str().unwrap();
    let pid = first.id().to_string();
    let commands: Vec<Vec<&str>> = vec![
        vec![
            "tune",
            &s,
            "--controller",
            "smc",
            "--pop",
            "8",
            "--gen",
            "2",
            "--seed",
            "2",
        ],
        vec!["tune", "--problem", "zdt1", "--pop", "8", "--gen", "2"],
        vec!["simulate", &s],
        vec!["robustness", &s],
        vec!["frequency", &s],
        vec!["compare", &s, "--controllers", "passive"],
        vec!["reproduce", "--quick"],
    ];
    for mut c in commands {
        c.extend(["--out", o]);
        let r = ridelab(&c);
        let e = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{c:?}: {e}");
        assert!(
            e.contains(&format!(
                "{o}: another ridelab run is writing into this folder (process {pid}: "
            )),
            "{c:?}: {e}"
        );
    }
    // the holder's files are its own: the refused runs wrote nothing
    assert!(!out.join("indicators.json").exists());
    assert!(!out.join("samples.csv").exists());
    // killed (SIGKILL: no clean-up), its lock file stays behind, naming a process that is
    // gone; the next run takes it over, and a run that ends removes it
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(out.join(".ridelab.lock").exists());
    let r = ridelab(&["simulate", &s, "--no-trace", "--out", o]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(!out.join(".ridelab.lock").exists());
}

#[test]
fn runs_into_different_folders_do_not_block_each_other() {
    let d = tempfile::tempdir().unwrap();
    let s = short_scenario(d.path());
    let mut first = holder(&s, &d.path().join("a"));
    let r = ridelab(&[
        "simulate",
        &s,
        "--no-trace",
        "--out",
        d.path().join("b").to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    first.kill().unwrap();
    first.wait().unwrap();
}
