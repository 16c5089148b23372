//! What several tests share.

use ridelab_sim::Indicators;

/// A passenger car's quarter (400 kg sprung, 40 kg unsprung, ks 20 kN/m, bs 1500 N·s/m,
/// kt 180 kN/m, no tire damping) on an ISO 8608 class C road at 20 m/s, without the
/// paper's disturbance force, as `--set` overrides of the paper scenario.
#[allow(dead_code)] // not every test crate that shares this module uses it
pub const PASSENGER_CAR: [&str; 9] = [
    "vehicle.sprung_mass=400",
    "vehicle.unsprung_mass=40",
    "vehicle.suspension_stiffness=20000",
    "vehicle.suspension_damping=1500",
    "vehicle.tire_stiffness=180000",
    "vehicle.tire_damping=0",
    "road.kind=\"iso8608\"",
    "road.speed=20",
    "disturbance.kind=\"none\"",
];

/// `a` is no worse than `passive` on `rci`, `aw_rms`, `vdv` and `max_suspension_travel`,
/// with `rhi` within 10 % (issue 27's bar for a law that tracks a reference body).
#[allow(dead_code)] // not every test crate that shares this module uses it
pub fn assert_no_worse_than_passive(what: &str, a: &Indicators, passive: &Indicators) {
    for (name, x, y) in [
        ("rci", a.rci, passive.rci),
        ("aw_rms", a.comfort.aw_rms, passive.comfort.aw_rms),
        ("vdv", a.comfort.vdv, passive.comfort.vdv),
        (
            "max_suspension_travel",
            a.max_suspension_travel,
            passive.max_suspension_travel,
        ),
    ] {
        assert!(x <= y, "{what} {name}: {x} vs passive {y}");
    }
    assert!(
        a.rhi <= 1.1 * passive.rhi,
        "{what} rhi: {} vs passive {}",
        a.rhi,
        passive.rhi
    );
}
