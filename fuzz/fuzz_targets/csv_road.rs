//! Bytes of a csv road file → `ridelab_study::scenario::road::parse_csv` → (if accepted)
//! the paper scenario on that road, shortened (`short_scenario`), simulated: the
//! invariants of `crates/ridelab-study/tests/invariants` (no panic, no hang, an error that
//! names the line, accepted knots finite and increasing, finite computed indicators).
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use ridelab_study::Scenario;

#[path = "../../crates/ridelab-study/tests/invariants/mod.rs"]
mod invariants;

fuzz_target!(|data: &[u8]| {
    static BASE: OnceLock<Scenario> = OnceLock::new();
    let base = BASE.get_or_init(invariants::short_scenario);
    invariants::check_csv(data, base);
});
