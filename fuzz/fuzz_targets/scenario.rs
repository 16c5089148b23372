//! Scenario text → [`Scenario::parse`] → `to_toml` read back → one short simulation, with
//! the invariants of `crates/ridelab-study/tests/invariants` (the property test's): no
//! panic, no hang, a refusal that names the file, a resolved scenario that reads back
//! equal, and finite computed indicators on an accepted scenario.
//!
//! [`Scenario::parse`]: ridelab_study::Scenario::parse
#![no_main]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

#[path = "../../crates/ridelab-study/tests/invariants/mod.rs"]
mod invariants;

/// The folder a csv road's `path` is read from: `road-ramp.csv`, as shipped.
fn road_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("ridelab-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        std::fs::write(
            dir.join("road-ramp.csv"),
            include_bytes!("../../scenarios/road-ramp.csv"),
        )
        .expect("the csv road fixture");
        dir
    })
}

fuzz_target!(|data: &[u8]| {
    // the reader takes text (a file that is not UTF-8 is refused before it)
    let text = String::from_utf8_lossy(data);
    invariants::check_scenario(&text, "fuzz.toml", road_dir());
});
