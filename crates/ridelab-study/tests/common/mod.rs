//! What several tests share.

/// A passenger car's quarter (400 kg sprung, 40 kg unsprung, ks 20 kN/m, bs 1500 N·s/m,
/// kt 180 kN/m, no tire damping) on an ISO 8608 class C road at 20 m/s, without the
/// paper's disturbance force, as `--set` overrides of the paper scenario.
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
