//! The invariants of the scenario reader and the csv road reader, shared by the property
//! test (`tests/fuzz_properties.rs`, stable, inside `cargo test`) and the cargo-fuzz
//! targets (`fuzz/fuzz_targets/`, which include this file by path): one implementation
//! of what "no bug" means, whichever engine makes the inputs.
//!
//! For any text:
//! - reading never panics;
//! - a refusal is an [`ridelab_study::InputError`] whose message is not empty and starts
//!   with the scenario's name (`NAME: …`, or `NAME [compare.cases.CASE]: …` for a case's
//!   tables); a csv road whose *content* is wrong is named by
//!   the road file instead (`DIR/road.csv: line 3: … (road file named by [road] path in
//!   NAME)`), so that message starts with the road file and ends by naming the scenario;
//! - an accepted scenario is named `NAME` ([`Scenario::file_name`], for the messages of
//!   what it runs later), and its resolved TOML ([`Scenario::to_toml`]) reads back to an
//!   equal scenario;
//! - an accepted scenario, shortened if need be ([`MAX_SAMPLES`]), simulates without
//!   panicking: either an error (a loop that diverges is one) with a message, or a run
//!   whose every *computed* indicator is finite. The only indicators a run may leave
//!   uncomputed are the ISO 2631 comfort ones (`aw_rms`, `vdv`, `mtvv`, `crest_factor`,
//!   [`Indicators::needs_comfort`]) of a run without the `a_w` filter; those must then be
//!   NaN (the "not computed" mark), and every other one finite.
//!
//! What keeps each input short (the bounds of a fuzz input, not rules of the reader):
//! - at most [`MAX_SAMPLES`] samples are simulated: a longer scenario is read again with
//!   `--set simulation.duration=(MAX_SAMPLES − 1)·sample_time` (checked like any file,
//!   so that shortened scenario may itself be refused, e.g. by a delay now too long);
//! - an ISO 8608 road of more than [`MAX_HARMONICS`] harmonics is read but not simulated
//!   (the road's cost is samples × harmonics; the reader takes up to 100 000);
//! - a csv road's `path` must be a plain file name, resolved in the folder given: the
//!   fuzzer must not read `/dev/zero` or a FIFO (that input is skipped, not read).
//!
//! The `[compare]` cases are read (and checked) but not simulated; tuning, robustness and
//! frequency studies are not run.
#![allow(dead_code)] // each user takes what it needs

use std::path::Path;

use ridelab_model::Road;
use ridelab_sim::Indicators;
use ridelab_study::scenario::road::{parse_csv, RoadSpec};
use ridelab_study::{half_car, simulate, Scenario};

/// The most samples simulated for one input (2 s at the default `Ts` = 1 ms).
pub const MAX_SAMPLES: usize = 2001;

/// The most harmonics of an ISO 8608 road simulated for one input (the default is 200).
pub const MAX_HARMONICS: usize = 2000;

/// What became of one input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Outcome {
    /// The reader refused it (with a well-formed message).
    Rejected,
    /// Read (and round-tripped) but not simulated, for this reason.
    NotSimulated(&'static str),
    /// Simulated: the run was an error (the loop diverged, or could not be built).
    RunFailed,
    /// Simulated: every computed indicator finite.
    Simulated,
}

/// Check the invariants on scenario `text` named `file`, a csv road resolved in `dir`.
/// Panics (with the input) when one does not hold.
pub fn check_scenario(text: &str, file: &str, dir: &Path) -> Outcome {
    if !road_path_is_plain(text) {
        return Outcome::NotSimulated("a csv road path that is not a plain file name");
    }
    let s = match Scenario::parse(text, file, Some(dir)) {
        Ok(s) => s,
        Err(e) => {
            check_message(&e.0, file, file, dir, text);
            return Outcome::Rejected;
        }
    };
    assert_eq!(s.file_name(), file, "an accepted scenario's name\n{text}");
    let resolved = s.to_toml();
    match Scenario::parse(&resolved, file, Some(dir)) {
        Ok(again) => assert!(
            again == s,
            "the resolved scenario reads back to another scenario\n--- input\n{text}\n--- resolved\n{resolved}\n--- read back\n{}",
            again.to_toml()
        ),
        Err(e) => panic!(
            "the resolved scenario does not read back: {e}\n--- input\n{text}\n--- resolved\n{resolved}"
        ),
    }
    let s = match shortened(&s, text, file, dir) {
        Ok(s) => s,
        Err(o) => return o,
    };
    simulate_checked(&s, text)
}

/// Check the invariants on the bytes of a csv road file; an accepted road is simulated
/// on `base` (a short scenario, see [`short_scenario`]).
pub fn check_csv(bytes: &[u8], base: &Scenario) -> Outcome {
    let table = match parse_csv(bytes) {
        Ok(t) => t,
        Err(why) => {
            let input = String::from_utf8_lossy(bytes);
            assert!(
                why.starts_with("line ")
                    || why.starts_with("the file is empty")
                    || why.starts_with("a table road needs at least two rows"),
                "a csv road's error names the line (or says the file is empty or too short): {why:?}\n--- input\n{input}"
            );
            assert!(why.len() > "line 1: ".len(), "an empty reason: {why:?}");
            return Outcome::Rejected;
        }
    };
    let (t, y) = (table.times(), table.heights());
    assert!(t.len() >= 2 && t.len() == y.len(), "{} knots", t.len());
    assert!(
        t.iter().chain(y).all(|v| v.is_finite()) && t.windows(2).all(|w| w[0] < w[1]),
        "accepted knots that are not finite or not increasing: {t:?} {y:?}"
    );
    let s = base.with_road(RoadSpec::from(Road::Table(table)));
    simulate_checked(&s, &String::from_utf8_lossy(bytes))
}

/// The scenario csv roads are simulated on: the paper's, 2 s long (2001 samples).
pub fn short_scenario() -> Scenario {
    Scenario::parse("[simulation]\nduration = 2.0\n", "csv-road-base.toml", None)
        .expect("the short paper scenario is valid")
}

/// `msg` of a refused scenario: not empty, starts with the scenario's `name` — or, for
/// a csv road's content, with the road file (in `dir`) and names the scenario `file`.
fn check_message(msg: &str, name: &str, file: &str, dir: &Path, text: &str) {
    // `NAME: …`, or `NAME [compare.cases.CASE]: …` for a case's tables
    let rest = msg.strip_prefix(name).and_then(|r| {
        r.strip_prefix(": ")
            .or_else(|| r.strip_prefix(" [compare.cases."))
    });
    let csv_content = msg.starts_with(&dir.display().to_string())
        && msg.ends_with(&format!("(road file named by [road] path in {name})"));
    assert!(
        rest.is_some_and(|r| !r.trim().is_empty()) || csv_content,
        "the message does not start with the scenario's name `{name}` (file {file}): {msg:?}\n--- input\n{text}"
    );
}

/// Whether every `[road] path` of `text` is a plain file name (or there is none, or the
/// text is not TOML, which the reader refuses before reading any road).
fn road_path_is_plain(text: &str) -> bool {
    let Ok(root) = text.parse::<toml::Table>() else {
        return true;
    };
    match root
        .get("road")
        .and_then(|r| r.as_table())
        .and_then(|r| r.get("path"))
    {
        Some(toml::Value::String(p)) => {
            !p.contains(['/', '\\', '\0']) && p != "." && p != ".." && !p.starts_with('~')
        }
        _ => true,
    }
}

/// `s` cut to [`MAX_SAMPLES`] samples (read again with a shorter duration), or why it
/// is not simulated.
fn shortened(s: &Scenario, text: &str, file: &str, dir: &Path) -> Result<Scenario, Outcome> {
    if let Road::Iso8608(r) = s.road() {
        if r.settings().harmonics > MAX_HARMONICS {
            return Err(Outcome::NotSimulated("an ISO 8608 road of many harmonics"));
        }
    }
    let n = ridelab_sim::sample_count(s.duration(), s.sample_time())
        .unwrap_or_else(|e| panic!("an accepted scenario has no sample count: {e}\n{text}"));
    if n <= MAX_SAMPLES {
        return Ok(s.clone());
    }
    let duration = (MAX_SAMPLES - 1) as f64 * s.sample_time();
    let set = [format!("simulation.duration={duration:?}")];
    Scenario::parse_with(text, file, Some(dir), &set).map_err(|e| {
        let name = format!("{file} (with --set)");
        check_message(&e.0, &name, file, dir, text);
        Outcome::NotSimulated("the shortened scenario is refused")
    })
}

/// Simulate `s` (quarter or half car); `input` is quoted when an invariant fails.
fn simulate_checked(s: &Scenario, input: &str) -> Outcome {
    if s.half_car().is_some() {
        return match half_car::simulate(s) {
            Err(e) => run_error(&e, input),
            Ok(run) => {
                let comfort = !run.trace.a_w.is_empty();
                check_indicators(run.indicators.named(), comfort, input);
                Outcome::Simulated
            }
        };
    }
    match simulate::run(s, s.controller()) {
        Err(e) => run_error(&e, input),
        Ok(run) => {
            let comfort = !run.trace.is_empty() && run.trace.a_w.len() == run.trace.len();
            check_indicators(run.indicators.named(), comfort, input);
            Outcome::Simulated
        }
    }
}

fn run_error(e: &impl std::fmt::Display, input: &str) -> Outcome {
    let msg = format!("{e:#}");
    assert!(
        !msg.trim().is_empty(),
        "a run failed without a message\n{input}"
    );
    Outcome::RunFailed
}

/// Every computed indicator finite; the comfort ones NaN when not computed.
fn check_indicators(
    named: impl IntoIterator<Item = (&'static str, f64)>,
    comfort: bool,
    input: &str,
) {
    for (name, v) in named {
        if Indicators::needs_comfort(name) && !comfort {
            assert!(
                v.is_nan(),
                "{name} = {v} without the comfort filter\n{input}"
            );
        } else {
            assert!(
                v.is_finite(),
                "indicator {name} = {v} on an accepted scenario\n--- input\n{input}"
            );
        }
    }
}
