//! `ridelab export` (docs/model.md §15) against truth: the exported C example, built by the
//! exported Makefile with the system `cc` against the exported static library and fed the
//! measurement columns of a ridelab trace, prints the trace's `u_cmd` bit for bit, for
//! every controller kind, with sensor noise and quantisation, on the quarter car and on
//! the half car; the shared library gives the same; the FMU's library loads with no
//! dependency beyond the C runtime; bad input is refused with nothing written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ridelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn ok(o: Output, what: &str) -> Output {
    assert!(
        o.status.success(),
        "{what}: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The columns of a CSV file (numbers) by name.
fn columns(text: &str) -> Vec<(String, Vec<f64>)> {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols: Vec<Vec<f64>> = vec![vec![]; header.len()];
    for line in lines {
        for (c, cell) in cols.iter_mut().zip(line.split(',')) {
            c.push(
                cell.parse()
                    .unwrap_or_else(|_| panic!("{cell:?} is no number")),
            );
        }
    }
    header.into_iter().zip(cols).collect()
}

fn column<'a>(cols: &'a [(String, Vec<f64>)], name: &str) -> &'a [f64] {
    &cols
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .1
}

const SENSORS: &str = "[sensors]\nnoise = [1e-4, 2e-3, 1e-4, 2e-3]\nquantization = [1e-5, 1e-4, 1e-5, 1e-4]\nseed = 3\n";

/// `(file name, scenario text)` of every kind on the quarter car and the half car, with
/// noise and quantisation (and the SMC's three switching functions).
fn cases() -> Vec<(String, String)> {
    let kinds = [
        ("passive", "kind = \"passive\"\n"),
        ("smc", "kind = \"smc\"\nk = 0.7\n"),
        (
            "smc-sat",
            "kind = \"smc\"\nswitching = \"sat\"\nboundary_layer = 0.05\n",
        ),
        ("smc-sigmoid", "kind = \"smc\"\nswitching = \"sigmoid\"\n"),
        ("hosmc", "kind = \"hosmc\"\nk1 = 1.7\n"),
        ("skyhook", "kind = \"skyhook\"\nc_ground = 8.0\n"),
        ("lqr", "kind = \"lqr\"\nq_velocity = 10.0\n"),
    ];
    let mut out = vec![];
    for (name, controller) in kinds {
        out.push((
            name.to_string(),
            format!("[simulation]\nduration = 0.5\n{SENSORS}[controller]\n{controller}[controller.nominal]\nsprung_mass = 2.5\n")
                .replace("kind = \"passive\"\n[controller.nominal]\nsprung_mass = 2.5\n", "kind = \"passive\"\n")
                .replace("kind = \"skyhook\"\nc_ground = 8.0\n[controller.nominal]\nsprung_mass = 2.5\n", "kind = \"skyhook\"\nc_ground = 8.0\n"),
        ));
        if !name.starts_with("smc-") {
            out.push((
                format!("half-{name}"),
                format!("[vehicle]\nmodel = \"half_car\"\n[road]\nspeed = 12.0\nstart = 0.1\n[simulation]\nduration = 0.5\n{SENSORS}[controller]\n{controller}"),
            ));
        }
    }
    out
}

/// The trace's u_cmd columns against the example's output, bit for bit.
fn assert_same_commands(case: &str, trace: &str, printed: &str) {
    let t = columns(trace);
    let p = columns(printed);
    let pairs: &[(&str, &str)] = if case.starts_with("half-") {
        &[("u_cmd_front", "u_front"), ("u_cmd_rear", "u_rear")]
    } else {
        &[("u_cmd", "u")]
    };
    assert_eq!(
        p.len(),
        pairs.len(),
        "{case}: the example prints one column per command"
    );
    for (tc, pc) in pairs {
        let (want, got) = (column(&t, tc), column(&p, pc));
        assert_eq!(want.len(), got.len(), "{case}: one row per sample");
        for (k, (w, g)) in want.iter().zip(got).enumerate() {
            assert_eq!(
                w.to_bits(),
                g.to_bits(),
                "{case}: {pc} at sample {k}: {w} vs {g}"
            );
        }
        if !case.ends_with("passive") {
            assert!(
                want.iter().any(|w| *w != 0.0),
                "{case}: the commands are not all zero"
            );
        }
    }
}

#[test]
fn the_c_example_returns_the_traces_commands_bit_for_bit_for_every_kind() {
    let d = tempfile::tempdir().unwrap();
    let mut built: Option<PathBuf> = None;
    let mut built_half: Option<PathBuf> = None;
    for (name, text) in cases() {
        let scenario = d.path().join(format!("{name}.toml"));
        std::fs::write(&scenario, text).unwrap();
        let run = d.path().join(format!("{name}-run"));
        let dir = d.path().join(format!("{name}-export"));
        ok(
            ridelab(&["simulate", s(&scenario), "--out", s(&run)]),
            "simulate",
        );
        ok(
            ridelab(&["export", s(&scenario), "--out", s(&dir)]),
            "export",
        );
        // the library is the same in every export: one build of the example per car
        // (it reads the parameter file given), each by the export's own Makefile
        let half = name.starts_with("half-");
        let slot = if half { &mut built_half } else { &mut built };
        if slot.is_none() {
            ok(
                Command::new("make")
                    .arg("-s")
                    .arg("-C")
                    .arg(&dir)
                    .output()
                    .unwrap(),
                "make",
            );
            *slot = Some(dir.join("example"));
        }
        let example = slot.as_ref().unwrap();
        let params = dir.join(format!("{name}.params"));
        let o = ok(
            Command::new(example)
                .arg(run.join("trace.csv"))
                .arg(&params)
                .output()
                .unwrap(),
            "example",
        );
        let trace = std::fs::read_to_string(run.join("trace.csv")).unwrap();
        assert_same_commands(&name, &trace, &String::from_utf8(o.stdout).unwrap());
    }
}

#[test]
fn the_quanser_rig_exports_a_header_libraries_an_example_and_an_fmu() {
    let d = tempfile::tempdir().unwrap();
    let rig = repo().join("scenarios/quanser-rig.toml");
    let (run, dir) = (d.path().join("run"), d.path().join("export"));
    ok(
        ridelab(&["simulate", s(&rig), "--out", s(&run)]),
        "simulate",
    );
    let o = ok(ridelab(&["export", s(&rig), "--out", s(&dir)]), "export");
    assert!(String::from_utf8_lossy(&o.stdout).contains("hosmc controller of"));
    for f in [
        "ridelab_controller.h",
        "libridelab_controller.a",
        "libridelab_controller.so",
        "quanser-rig.params",
        "example.c",
        "Makefile",
        "quanser-rig.fmu",
    ] {
        assert!(dir.join(f).metadata().unwrap().len() > 0, "{f}");
    }
    // `make -C DIR` and `DIR/example TRACE.csv` as the docs say, and the shared library
    ok(
        Command::new("make")
            .args(["-s", "-C", s(&dir), "example", "example-shared"])
            .output()
            .unwrap(),
        "make",
    );
    let trace = std::fs::read_to_string(run.join("trace.csv")).unwrap();
    for exe in ["example", "example-shared"] {
        let o = ok(
            Command::new(dir.join(exe))
                .arg(run.join("trace.csv"))
                .output()
                .unwrap(),
            exe,
        );
        assert_same_commands("quanser-rig", &trace, &String::from_utf8(o.stdout).unwrap());
    }
    // the FMU: a ZIP whose entries are the description, the library and the parameters
    let fmu = std::fs::read(dir.join("quanser-rig.fmu")).unwrap();
    for entry in [
        "modelDescription.xml",
        "binaries/linux64/ridelab_fmu.so",
        "resources/controller.params",
    ] {
        assert!(
            fmu.windows(entry.len()).any(|w| w == entry.as_bytes()),
            "{entry}"
        );
    }
    let params = std::fs::read(dir.join("quanser-rig.params")).unwrap();
    assert!(
        fmu.windows(params.len()).any(|w| w == params.as_slice()),
        "resources/ holds the parameter file"
    );
    // the header is the crate's (checked against cbindgen in ridelab-ffi)
    assert_eq!(
        std::fs::read_to_string(dir.join("ridelab_controller.h")).unwrap(),
        std::fs::read_to_string(repo().join("crates/ridelab-ffi/include/ridelab_controller.h"))
            .unwrap()
    );
}

#[test]
fn the_fmus_library_needs_only_the_c_runtime() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path().join("export");
    ok(ridelab(&["export", "--out", s(&dir)]), "export");
    let fmu = std::fs::read(dir.join("paper.fmu")).unwrap();
    // the same scenario gives the same FMU, byte for byte
    let again = d.path().join("again");
    ok(ridelab(&["export", "--out", s(&again)]), "export");
    assert!(std::fs::read(again.join("paper.fmu")).unwrap() == fmu);
    // the FMU's library is stored uncompressed: find it by its ELF magic after its name
    let name = b"binaries/linux64/ridelab_fmu.so";
    let at = fmu.windows(name.len()).position(|w| w == name).unwrap() + name.len();
    assert_eq!(&fmu[at..at + 4], b"\x7fELF");
    let so = d.path().join("ridelab_fmu.so");
    // the stored size is in the local header, 30 bytes before the name ends with it
    let start = at - name.len() - 30;
    let size = u32::from_le_bytes(fmu[start + 18..start + 22].try_into().unwrap()) as usize;
    std::fs::write(&so, &fmu[at..at + size]).unwrap();
    for lib in [so, dir.join("libridelab_controller.so")] {
        let o = ok(
            Command::new("readelf")
                .arg("-d")
                .arg(&lib)
                .output()
                .unwrap(),
            "readelf",
        );
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        let needed: Vec<&str> = text
            .lines()
            .filter(|l| l.contains("(NEEDED)"))
            .filter_map(|l| l.split('[').nth(1)?.split(']').next())
            .collect();
        for n in &needed {
            assert!(
                [
                    "libc.so.6",
                    "libgcc_s.so.1",
                    "libm.so.6",
                    "ld-linux-x86-64.so.2"
                ]
                .contains(n),
                "{}: depends on {n} ({needed:?})",
                lib.display()
            );
        }
        assert!(needed.contains(&"libc.so.6"), "{needed:?}");
        // every FMI 2.0 co-simulation function is exported by the FMU's library
        if lib.ends_with("ridelab_fmu.so") {
            let o = ok(
                Command::new("nm")
                    .args(["-D", "--defined-only"])
                    .arg(&lib)
                    .output()
                    .unwrap(),
                "nm",
            );
            let symbols = String::from_utf8_lossy(&o.stdout).into_owned();
            for f in ridelab_fmu_functions() {
                assert!(
                    symbols.lines().any(|l| l.ends_with(&format!(" {f}"))),
                    "{f} is not exported"
                );
            }
        }
    }
}

/// The FMI 2.0 functions of co-simulation (fmi2Functions.h).
fn ridelab_fmu_functions() -> Vec<&'static str> {
    let src = include_str!("../../ridelab-fmu/src/lib.rs");
    let list = src.split("pub const FUNCTIONS").nth(1).unwrap();
    let list = &list[..list.find("];").unwrap()];
    let names: Vec<&str> = list.split('"').skip(1).step_by(2).collect();
    assert_eq!(names.len(), 34);
    names
}

#[test]
fn bad_input_is_refused_with_nothing_written() {
    let d = tempfile::tempdir().unwrap();
    let scenario = d.path().join("bad.toml");
    std::fs::write(&scenario, "[controller]\nkind = \"smc\"\nk = -1.0\n").unwrap();
    let dir = d.path().join("out");
    let o = ridelab(&["export", s(&scenario), "--out", s(&dir)]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(err.contains("bad.toml") && err.contains("k"), "{err}");
    assert!(!dir.exists() || std::fs::read_dir(&dir).unwrap().next().is_none());
    let o = ridelab(&[
        "export",
        s(&d.path().join("missing.toml")),
        "--out",
        s(&dir),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.exists() || std::fs::read_dir(&dir).unwrap().next().is_none());
}
