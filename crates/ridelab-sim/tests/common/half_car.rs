//! The half car (docs/model.md §14) in the loop of any shape, for the tests and examples
//! of the lanes: its simulator on a bump with a disturbance, the corner laws' nominal
//! models and the state recovery `T` of the state feedback.
#![allow(dead_code)]

use ridelab_control::NominalModel;
use ridelab_model::road::Bump;
use ridelab_model::{
    ActuatorModel, Delayed, Disturbance, HalfCar, HalfCarParams, HalfCarPlant, MimoOutputRow, Road,
    Signal,
};
use ridelab_sim::mimo::{MimoConfig, MimoSimulator};
use ridelab_sim::{CommandPath, LinearFilter, Sensors};

/// The half car's loop with `N` states (8 ideal, 10 with first-order actuators).
pub fn simulator<const N: usize>(
    actuator: ActuatorModel,
    path: CommandPath,
    sensors: Sensors<8>,
    comfort: bool,
    ts: f64,
    samples: usize,
) -> MimoSimulator<N, 2, 8> {
    let car = HalfCar::new(HalfCarParams::DEFAULT).unwrap();
    let plant = HalfCarPlant::new(car, actuator).unwrap();
    assert_eq!(plant.states(), N);
    // a bump that excites heave and pitch, and a disturbance force
    let road = Road::Bump(Bump::new(0.03, 0.1, 0.3).unwrap());
    let rear = Delayed::new(&road, car.rear_delay(10.0).unwrap()).unwrap();
    let d = Disturbance::paper();
    let signals: [&dyn Signal; 3] = [&road, &rear, &d];
    // S: the corners [zbf, żbf, zf, żf, zbr, żbr, zr, żr] from the state
    let mut measure = [[0.0; N]; 8];
    for j in 0..8 {
        let mut x = [0.0; 8];
        x[j] = 1.0;
        let [front, rear] = car.corners(&x);
        for i in 0..4 {
            measure[i][j] = front[i];
            measure[4 + i][j] = rear[i];
        }
    }
    let outputs: Vec<MimoOutputRow<N, 2>> = plant.output_matrices::<N>().unwrap().into();
    let config = MimoConfig {
        path,
        sensors,
        comfort: comfort.then(|| (LinearFilter::iso2631_wk(), 0)),
    };
    MimoSimulator::new(
        &plant.linear::<N>().unwrap(),
        |w| plant.rest_state::<N>(w[0], w[1]),
        &signals,
        outputs,
        measure,
        &config,
        ts,
        samples,
    )
    .unwrap()
}

/// The corner laws' nominal models (front, rear): corner masses `ms·b/(a+b)`, `ms·a/(a+b)`.
pub fn corner_models() -> [NominalModel; 2] {
    let car = HalfCar::new(HalfCarParams::DEFAULT).unwrap();
    let p = HalfCarParams::DEFAULT;
    let [mf, mr] = car.corner_masses();
    [
        NominalModel {
            sprung_mass: mf,
            suspension_stiffness: p.front_suspension_stiffness,
            suspension_damping: p.front_suspension_damping,
        },
        NominalModel {
            sprung_mass: mr,
            suspension_stiffness: p.rear_suspension_stiffness,
            suspension_damping: p.rear_suspension_damping,
        },
    ]
}

/// The half car's state recovery `T` (docs/model.md §14), column by column.
pub fn recovery() -> [[f64; 8]; 8] {
    let car = HalfCar::new(HalfCarParams::DEFAULT).unwrap();
    let mut t = [[0.0; 8]; 8];
    for j in 0..8 {
        let mut m = [0.0; 8];
        m[j] = 1.0;
        let x = car.state_from_corners(&[m[0], m[1], m[2], m[3]], &[m[4], m[5], m[6], m[7]]);
        for i in 0..8 {
            t[i][j] = x[i];
        }
    }
    t
}
