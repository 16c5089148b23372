//! The Quanser active-suspension rig's realistic loop (`scenarios/quanser-rig.toml`'s
//! actuator, command path and encoders), for the tests and examples of the fitness-only
//! loop: a first-order actuator of 5 ms with a 39 N limit and one sample of delay,
//! 0.94 mm encoders on `x1` and `x3` with differenced velocities.
#![allow(dead_code)]

use ridelab_model::ActuatorModel;
use ridelab_sim::{CommandPath, LinearFilter, LoopConfig, Sensors, Velocity};

/// The rig's loop, with the ISO 2631-1 `Wk` comfort filter when `comfort`.
pub fn quanser_rig(comfort: bool) -> LoopConfig {
    LoopConfig {
        actuator: ActuatorModel::FirstOrder {
            time_constant: 0.005,
        },
        path: CommandPath::new(39.0, f64::INFINITY, 1).unwrap(),
        sensors: Sensors::new(
            [0.0; 4],
            [0.00094, 0.0, 0.00094, 0.0],
            Velocity::Difference,
            1,
        )
        .unwrap(),
        comfort: comfort.then(LinearFilter::iso2631_wk),
        ..LoopConfig::default()
    }
}
