//! The half car's response to sine roads (docs/model.md §13 on the pitch-plane car, §14).
//!
//! The front wheel meets `yf = a·sin(2πf t)` and the rear wheel the same road a wheelbase
//! later, `yr = a·sin(2πf (t − τ))`, `τ = (a_cg + b_cg)/V` (its formula at negative times
//! too, §14); the counts `N_s`, `N_m`, `M` and the first-harmonic amplitude `A(z)` are
//! §13's, and every gain is `A(z)/a` for the recorded signals of [`SIGNALS`].
//!
//! For the passive car (disturbance off) [`passive_response`] gives the exact magnitudes of
//! the continuous transfer functions from the front road to the same signals, the rear
//! road entering with its delay:
//!
//! ```text
//! X(jω) = (jωI − A)⁻¹·[(e_f + jω·r_f) + (e_r + jω·r_r)·e^{−jωτ}]
//! H(jω) = c·X(jω) + f_f + f_r·e^{−jωτ}                      (per output row c, f)
//! ```
//!
//! so the wheelbase filter shows: at `f = V/(a_cg + b_cg)·(k + ½)` the two axles are excited
//! in opposition (pitch), at `f = k·V/(a_cg + b_cg)` in phase (heave).

use nalgebra::{Complex, DMatrix, DVector};
use ridelab_model::half_car::{FRONT, REAR, ROAD_FRONT, ROAD_REAR, Z};
use ridelab_model::{Disturbance, HalfCar, HalfCarPlant, Road};
use ridelab_sim::frequency::{first_harmonic, Counts};

use super::{HalfCarError, HalfCarSetup, HalfCarSim};
use crate::scenario::ControllerSpec;

/// The signals whose gains are measured, as named in `frequency.csv`, with their units
/// per metre of road: `z` (–), `z_ddot` (1/s²), `travel_front` (–), `tire_force_front`
/// (N/m), `u_front` (N/m), `theta_ddot` (rad/(s²·m)), `travel_rear` (–),
/// `tire_force_rear` (N/m), `u_rear` (N/m).
pub const SIGNALS: [&str; 9] = [
    "z",
    "z_ddot",
    "travel_front",
    "tire_force_front",
    "u_front",
    "theta_ddot",
    "travel_rear",
    "tire_force_rear",
    "u_rear",
];

/// Whether signal `i` of [`SIGNALS`] has an exact passive magnitude (all but the commands).
pub fn has_exact(i: usize) -> bool {
    !SIGNALS[i].starts_with("u_")
}

/// The gains `A(z)/a` of [`SIGNALS`] at `f` (Hz) for the road amplitude `a` (m): one run
/// of `setup`'s loop (its `samples` replaced by §13's counts) under `spec`.
pub fn measure(
    setup: &HalfCarSetup,
    disturbance: &Disturbance,
    spec: &ControllerSpec,
    (a, f): (f64, f64),
) -> Result<Vec<f64>, HalfCarError> {
    let road = Road::sine(a, f)?;
    let ts = setup.sample_time;
    let counts = Counts::new(f, ts);
    let setup = HalfCarSetup {
        samples: counts.samples(),
        ..setup.clone()
    };
    let run = HalfCarSim::new(&setup, &road, disturbance, false)?.run(spec)?;
    let tr = &run.trace;
    let signals: [&[f64]; 9] = [
        &tr.x[Z],
        &tr.y[0],
        &tr.y[2],
        &tr.y[4],
        &tr.u[FRONT],
        &tr.y[1],
        &tr.y[3],
        &tr.y[5],
        &tr.u[REAR],
    ];
    Ok(signals
        .iter()
        .map(|z| first_harmonic(z, f, ts, counts.measure) / a)
        .collect())
}

/// The exact magnitudes `|H(j2πf)|` of [`SIGNALS`] for the passive half car at speed
/// `speed` (m/s) (see the module docs); `None` for the commands (0 for the passive car,
/// no transfer function to compare with).
pub fn passive_response(
    plant: &HalfCarPlant,
    speed: f64,
    f: f64,
) -> Result<Vec<Option<f64>>, HalfCarError> {
    let tau = plant.car().rear_delay(speed)?;
    Ok(match plant.states() {
        8 => response_n::<8>(plant, tau, f),
        _ => response_n::<10>(plant, tau, f),
    })
}

fn response_n<const N: usize>(plant: &HalfCarPlant, tau: f64, f: f64) -> Vec<Option<f64>> {
    let lp = plant.linear::<N>().expect("N is the plant's state count");
    let rows = plant
        .output_matrices::<N>()
        .expect("N is the plant's state count");
    let w = 2.0 * std::f64::consts::PI * f;
    let j = Complex::new(0.0, 1.0);
    let delay = Complex::from_polar(1.0, -w * tau);
    let m = DMatrix::from_fn(N, N, |r, c| {
        let diagonal = if r == c {
            j * w
        } else {
            Complex::new(0.0, 0.0)
        };
        diagonal - lp.a[r][c]
    });
    let (front, rear) = (&lp.inputs[ROAD_FRONT], &lp.inputs[ROAD_REAR]);
    let rhs = DVector::from_fn(N, |r, _| {
        (front.value[r] + j * w * front.rate[r]) + (rear.value[r] + j * w * rear.rate[r]) * delay
    });
    // the plant's A is Hurwitz (damped), so jωI − A is invertible for every real ω
    let x = m.lu().solve(&rhs).unwrap_or_else(|| DVector::zeros(N));
    let output =
        |state: &[f64; N], feed: Complex<f64>| (0..N).fold(feed, |s, i| s + x[i] * state[i]).norm();
    let row = |r: usize| {
        let o = &rows[r];
        output(&o.state, o.inputs[ROAD_FRONT] + o.inputs[ROAD_REAR] * delay)
    };
    let mut z = [0.0; N];
    z[Z] = 1.0;
    vec![
        Some(output(&z, Complex::new(0.0, 0.0))),
        Some(row(0)),
        Some(row(2)),
        Some(row(4)),
        None,
        Some(row(1)),
        Some(row(3)),
        Some(row(5)),
        None,
    ]
}

/// The plant of `setup` (for [`passive_response`]).
pub fn plant(setup: &HalfCarSetup) -> Result<HalfCarPlant, HalfCarError> {
    Ok(HalfCarPlant::new(HalfCar::new(setup.car)?, setup.actuator)?)
}
