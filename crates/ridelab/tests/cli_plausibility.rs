//! The newcomer's unit slips of issue 26 through the binary: warned about (exit 0) or
//! refused (exit 2), never silently run.

use std::path::Path;
use std::process::{Command, Output};

fn check(dir: &Path, toml: &str) -> Output {
    let p = dir.join("s.toml");
    std::fs::write(&p, toml).unwrap();
    Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(["check", p.to_str().unwrap()])
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn unit_slips_warn_and_impossible_cars_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let car = "[vehicle]\nsprung_mass = 350.0\nunsprung_mass = 40.0\nsuspension_stiffness = 20000.0\n\
               suspension_damping = 1500.0\ntire_stiffness = 200000.0\n[simulation]\nsample_time = 0.0005\n";
    let o = check(d.path(), car);
    assert!(
        o.status.success() && !stderr(&o).contains("warning"),
        "{}",
        stderr(&o)
    );
    for (slip, code) in [
        (car.replace("200000.0", "180.0"), "tire_softer_than_spring"),
        (
            car.replace("= 350.0", "= 350000.0")
                .replace("= 40.0", "= 40000.0"),
            "body_mode_out_of_range",
        ),
        (car.replace("= 40.0", "= 400.0"), "wheel_heavier_than_body"),
    ] {
        let o = check(d.path(), &slip);
        assert!(o.status.success(), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("warning: ") && e.contains("  check: "),
            "{code}: {e}"
        );
        let message = match code {
            "tire_softer_than_spring" => "tire_stiffness = 180 N/m is below suspension_stiffness",
            "body_mode_out_of_range" => "the body mode is at 0.0363 Hz",
            _ => "unsprung_mass = 400 kg is at least the body mass it carries",
        };
        assert!(e.contains(message), "{code}: {e}");
    }
    for (bad, needle) in [
        (
            car.replace("200000.0", "0.0"),
            "[vehicle] tire_stiffness: expected a number > 0 (N/m), found 0",
        ),
        (
            format!("{car}[actuator]\ndelay_samples = 30000\n"),
            "[actuator] delay_samples: expected fewer samples than the run has (20001",
        ),
    ] {
        let o = check(d.path(), &bad);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{}", stderr(&o));
    }
}
