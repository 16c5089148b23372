//! The half car (pitch plane, docs/model.md §14) as a study: the plant of
//! [`ridelab_model::HalfCarPlant`] in the loop of any shape
//! ([`ridelab_sim::mimo::MimoSimulator`]), its controllers per axle or on the whole car,
//! and the §14 indicators.
//!
//! | piece | definition |
//! |---|---|
//! | inputs | front road `yf(t) = y0(t)`, rear road `yr(t) = y0(t − τ)`, `τ = (a + b)/V`, the disturbance `d(t)` on each axle |
//! | measured signals | the corners `[zbf, żbf, zf, żf, zbr, żbr, zr, żr]` (m, m/s), §9 per corner (draws: front's four, then rear's four, every sample) |
//! | `passive`, `skyhook`, `smc`, `hosmc` | the quarter-car law per axle on its corner, with the corner mass `ms·b/(a+b)` (front) or `ms·a/(a+b)` (rear) and that axle's `ks`, `bs` |
//! | `lqr` | `c = −K·x̂` with `K` the 2 × 8 discrete LQR gain of the nominal half car and `x̂` recovered from the corners |
//! | indicators | `rci = rms(z̈)`, `pitch_rci = rms(θ̈)`, comfort on `z̈`, per axle `rhi`, `cei`, `ci`, the largest travel, their pairs `sqrt((f² + r²)/2)`, `ψ1…ψ5` on `z`, `z̈` and both commands |

pub mod frequency;

use ridelab_control::mimo::{MultiController, PerCorner, StateFeedback, StateFeedbackLanes};
use ridelab_control::{AnyController, NominalModel};
use ridelab_design::{half_car_gain, HalfCarLqrWeights};
use ridelab_model::half_car::{FRONT, REAR};
use ridelab_model::{
    ActuatorModel, Delayed, Disturbance, HalfCar, HalfCarParams, HalfCarPlant, MimoOutputRow,
    Signal,
};
use ridelab_sim::comfort::{Comfort, ComfortAccumulator};
use ridelab_sim::indicators::deviation_lanes;
use ridelab_sim::mimo::{
    MimoConfig, MimoLaneRecorder, MimoLaneSample, MimoLayout, MimoSimulator, MimoTrace,
};
use ridelab_sim::{CommandPath, Diverged, LinearFilter, SimError};
use serde::Serialize;

use crate::scenario::controller::{KindVisitor, LawModel};
use crate::scenario::{ControllerKind, ControllerSpec, Kind};
use crate::table::{Column, Table};

/// The recorded output rows, in the order of [`HalfCarPlant::output_matrices`].
pub const OUTPUTS: [&str; 6] = [
    "z_ddot",
    "theta_ddot",
    "travel_front",
    "travel_rear",
    "tire_force_front",
    "tire_force_rear",
];

/// Everything a half-car run needs.
#[derive(Clone, Debug, PartialEq)]
pub struct HalfCarSetup {
    /// The plant.
    pub car: HalfCarParams,
    /// The vehicle the controllers believe in (docs/model.md §11).
    pub nominal: HalfCarParams,
    /// The actuator of each axle.
    pub actuator: ActuatorModel,
    /// Limits and delay of each axle's command.
    pub path: CommandPath,
    /// The quarter car's sensor settings, applied to each corner.
    pub sensors: ridelab_sim::Sensors<4>,
    /// The speed `V` (m/s): the rear road lags `τ = (a + b)/V`.
    pub speed: f64,
    /// The LQR's weight on `θ̈²` (cost·s⁴/rad²).
    pub q_pitch_acceleration: f64,
    /// Sample time `Ts` (s).
    pub sample_time: f64,
    /// Samples `n`.
    pub samples: usize,
}

/// The §14 indicators of one run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HalfCarIndicators {
    /// `rms(z̈)` (m/s²).
    pub rci: f64,
    /// `rms(θ̈)` (rad/s²).
    pub pitch_rci: f64,
    /// `sqrt((rhi_front² + rhi_rear²)/2)` (N).
    pub rhi: f64,
    /// `rms(ktf·(zf − yf))` (N).
    pub rhi_front: f64,
    /// `rms(ktr·(zr − yr))` (N).
    pub rhi_rear: f64,
    /// `sqrt((cei_front² + cei_rear²)/2)` (N).
    pub cei: f64,
    /// `rms(ūf)` (N).
    pub cei_front: f64,
    /// `rms(ūr)` (N).
    pub cei_rear: f64,
    /// `sqrt((ci_front² + ci_rear²)/2)` (N/s).
    pub ci: f64,
    /// `rms(u̇f)` (N/s).
    pub ci_front: f64,
    /// `rms(u̇r)` (N/s).
    pub ci_rear: f64,
    /// `Σ_k |z_k|` (m): the paper's ψ1 with `ys → z` and the zero reference.
    pub psi1: f64,
    /// `ci` (N/s).
    pub psi2: f64,
    /// Sign changes of `z̈` (–).
    pub psi3: u64,
    /// The mean of the axles' `mean(|ūi − mean(|ūi|)|)` (N).
    pub psi4: f64,
    /// `mean(|z̈ − mean(|z̈|)|)` (m/s²).
    pub psi5: f64,
    /// The larger of the two (m).
    pub max_suspension_travel: f64,
    /// `max |zbf − zf|` (m).
    pub max_suspension_travel_front: f64,
    /// `max |zbr − zr|` (m).
    pub max_suspension_travel_rear: f64,
    /// ISO 2631-1 `aw_rms` of `z̈` (m/s²).
    pub aw_rms: f64,
    /// Vibration dose value of `z̈` (m/s^1.75).
    pub vdv: f64,
    /// Maximum transient vibration value of `z̈` (m/s²).
    pub mtvv: f64,
    /// Crest factor of `a_w` (–).
    pub crest_factor: f64,
}

impl HalfCarIndicators {
    /// The names of the indicators, in the order of the struct.
    pub const NAMES: [&'static str; 23] = [
        "rci",
        "pitch_rci",
        "rhi",
        "rhi_front",
        "rhi_rear",
        "cei",
        "cei_front",
        "cei_rear",
        "ci",
        "ci_front",
        "ci_rear",
        "psi1",
        "psi2",
        "psi3",
        "psi4",
        "psi5",
        "max_suspension_travel",
        "max_suspension_travel_front",
        "max_suspension_travel_rear",
        "aw_rms",
        "vdv",
        "mtvv",
        "crest_factor",
    ];

    /// The indicators as `(name, value)` in the order of the struct (`psi3` as a number).
    pub fn named(&self) -> Vec<(&'static str, f64)> {
        Self::NAMES
            .iter()
            .map(|n| (*n, self.get(n).expect("a name of NAMES")))
            .collect()
    }

    /// The indicator `name`, if it is one (`psi3` as a number).
    pub fn get(&self, name: &str) -> Option<f64> {
        Some(match name {
            "rci" => self.rci,
            "pitch_rci" => self.pitch_rci,
            "rhi" => self.rhi,
            "rhi_front" => self.rhi_front,
            "rhi_rear" => self.rhi_rear,
            "cei" => self.cei,
            "cei_front" => self.cei_front,
            "cei_rear" => self.cei_rear,
            "ci" => self.ci,
            "ci_front" => self.ci_front,
            "ci_rear" => self.ci_rear,
            "psi1" => self.psi1,
            "psi2" => self.psi2,
            "psi3" => self.psi3 as f64,
            "psi4" => self.psi4,
            "psi5" => self.psi5,
            "max_suspension_travel" => self.max_suspension_travel,
            "max_suspension_travel_front" => self.max_suspension_travel_front,
            "max_suspension_travel_rear" => self.max_suspension_travel_rear,
            "aw_rms" => self.aw_rms,
            "vdv" => self.vdv,
            "mtvv" => self.mtvv,
            "crest_factor" => self.crest_factor,
            _ => return None,
        })
    }

    /// The indicators from their values in the order of [`Self::NAMES`] (`psi3` as a
    /// number); `None` unless there are exactly as many.
    pub fn from_values(v: &[f64]) -> Option<Self> {
        let [rci, pitch_rci, rhi, rhi_front, rhi_rear, cei, cei_front, cei_rear, ci, ci_front, ci_rear, psi1, psi2, psi3, psi4, psi5, max_suspension_travel, max_suspension_travel_front, max_suspension_travel_rear, aw_rms, vdv, mtvv, crest_factor] =
            <[f64; 23]>::try_from(v).ok()?;
        Some(Self {
            rci,
            pitch_rci,
            rhi,
            rhi_front,
            rhi_rear,
            cei,
            cei_front,
            cei_rear,
            ci,
            ci_front,
            ci_rear,
            psi1,
            psi2,
            psi3: psi3 as u64,
            psi4,
            psi5,
            max_suspension_travel,
            max_suspension_travel_front,
            max_suspension_travel_rear,
            aw_rms,
            vdv,
            mtvv,
            crest_factor,
        })
    }

    /// The indicators as `indicators.json` writes them: name → value (`null` where not
    /// finite: the comfort ones when not computed), `psi3` an integer.
    pub fn to_json(&self) -> serde_json::Map<String, serde_json::Value> {
        match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(m)) => m,
            _ => serde_json::Map::new(),
        }
    }
}

/// One half-car run: its trace and indicators.
#[derive(Clone, Debug)]
pub struct HalfCarRun {
    /// Every sample.
    pub trace: MimoTrace,
    /// The indicators.
    pub indicators: HalfCarIndicators,
    /// The LQR gain `K` (rows front, rear), for an `lqr` controller.
    pub lqr_gain: Option<[[f64; 8]; 2]>,
}

/// Why a half-car run could not be set up or finished.
#[derive(Debug, thiserror::Error)]
pub enum HalfCarError {
    /// A parameter of the car, its nominal model or the speed.
    #[error("{0}")]
    Model(#[from] ridelab_model::ModelError),
    /// The loop's settings.
    #[error("{0}")]
    Sim(#[from] SimError),
    /// A controller's parameters.
    #[error("[controller]: {0}")]
    Controller(String),
    /// The LQR design.
    #[error("[controller] LQR design: {0}")]
    Lqr(#[from] ridelab_design::LqrError),
    /// The loop diverged.
    #[error("{0}")]
    Diverged(#[from] Diverged),
}

/// The laws of the half car's controllers, dispatched once per run. One value per run:
/// the corners' laws stay inline (stepped every sample), the feedback's matrices boxed.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
enum Law {
    Corners(PerCorner<AnyController, 2>),
    Feedback(Box<StateFeedback<8, 8, 2>>),
}

/// The half car's LQR gain `K`, rows front and rear.
pub type LqrGain = [[f64; 8]; 2];

impl MultiController<8, 2> for Law {
    #[inline]
    fn commands(&mut self, m: &[f64; 8], dt: f64) -> [f64; 2] {
        match self {
            Self::Corners(c) => c.commands(m, dt),
            Self::Feedback(f) => f.commands(m, dt),
        }
    }
    fn reset(&mut self) {
        match self {
            Self::Corners(c) => c.reset(),
            Self::Feedback(f) => f.reset(),
        }
    }
}

/// What the half car's controller of a `spec` is built from (docs/model.md §14): the
/// per-axle laws' nominal models (the corner's share of the body, that axle's `ks`, `bs`),
/// or the LQR's state recovery `T` (`x = T·m` from the corners) and gain `K`.
// built once per run or export: the feedback's size does not matter
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LawParts {
    /// One quarter-car law per axle, with these nominal models (front, rear).
    Corners([NominalModel; 2]),
    /// `c = −K·(T·m)`.
    Feedback {
        /// `T`, the state from the corners' measurements.
        recover: [[f64; 8]; 8],
        /// `K`, rows front and rear.
        gain: LqrGain,
    },
}

/// The [`LawParts`] of `spec` on the nominal half car of `setup` (the LQR designed at
/// `setup.sample_time`); `ridelab export` writes them, the loop runs them.
pub fn law_parts(setup: &HalfCarSetup, spec: &ControllerSpec) -> Result<LawParts, HalfCarError> {
    let nominal = HalfCar::new(setup.nominal)?;
    if let Some(base) = spec.whole_car_weights() {
        let weights = HalfCarLqrWeights {
            base,
            q_pitch_acceleration: setup.q_pitch_acceleration,
        };
        let design = half_car_gain(&setup.nominal, &weights, setup.sample_time)?;
        // T: the state from the corners (docs/model.md §14), column by column
        let recover: [[f64; 8]; 8] = {
            let mut t = [[0.0; 8]; 8];
            for j in 0..8 {
                let mut m = [0.0; 8];
                m[j] = 1.0;
                let front = [m[0], m[1], m[2], m[3]];
                let rear = [m[4], m[5], m[6], m[7]];
                let x = nominal.state_from_corners(&front, &rear);
                for i in 0..8 {
                    t[i][j] = x[i];
                }
            }
            t
        };
        return Ok(LawParts::Feedback {
            recover,
            gain: design.gain,
        });
    }
    let corner_masses = nominal.corner_masses();
    let p = &setup.nominal;
    Ok(LawParts::Corners([
        NominalModel {
            sprung_mass: corner_masses[FRONT],
            suspension_stiffness: p.front_suspension_stiffness,
            suspension_damping: p.front_suspension_damping,
        },
        NominalModel {
            sprung_mass: corner_masses[REAR],
            suspension_stiffness: p.rear_suspension_stiffness,
            suspension_damping: p.rear_suspension_damping,
        },
    ]))
}

/// The controller of `spec` on the half car (laws per corner with the corner's nominal
/// model, or the LQR on the whole car, [`law_parts`]) and, for the LQR, its gain.
fn law(
    setup: &HalfCarSetup,
    spec: &ControllerSpec,
) -> Result<(Law, Option<LqrGain>), HalfCarError> {
    let corner = |model: NominalModel| -> Result<AnyController, HalfCarError> {
        spec.law(&LawModel {
            model,
            quarter_car: None,
            force_limit: setup.path.force_limit,
        })
        .map_err(HalfCarError::Controller)
    };
    Ok(match law_parts(setup, spec)? {
        LawParts::Feedback { recover, gain } => (
            Law::Feedback(Box::new(StateFeedback { recover, gain })),
            Some(gain),
        ),
        LawParts::Corners(models) => (
            Law::Corners(PerCorner {
                corners: [corner(models[FRONT])?, corner(models[REAR])?],
            }),
            None,
        ),
    })
}

/// Whether `spec` builds on the half car of `setup` (its laws per axle with the corner
/// models, or the LQR design).
pub fn check_controller(setup: &HalfCarSetup, spec: &ControllerSpec) -> Result<(), HalfCarError> {
    law(setup, spec).map(|_| ())
}

/// `S`: the corners `[zbf, żbf, zf, żf, zbr, żbr, zr, żr]` from a state of `N` ≥ 8.
fn measure_map<const N: usize>(car: &HalfCar) -> [[f64; N]; 8] {
    let mut s = [[0.0; N]; 8];
    for j in 0..8 {
        let mut x = [0.0; 8];
        x[j] = 1.0;
        let [front, rear] = car.corners(&x);
        for i in 0..4 {
            s[i][j] = front[i];
            s[4 + i][j] = rear[i];
        }
    }
    s
}

/// The half car's loop for each state count (ideal or first-order actuators).
#[derive(Clone, Debug)]
enum Loop {
    /// Ideal actuators: 8 states.
    Ideal(Box<MimoSimulator<8, 2, 8>>),
    /// First-order actuators: 10 states.
    Lag(Box<MimoSimulator<10, 2, 8>>),
}

/// A half-car scenario ready to run: the plant discretised and the roads integrated once,
/// for any number of controllers (a tuning's candidates, a study's controllers).
#[derive(Clone, Debug)]
pub struct HalfCarSim {
    setup: HalfCarSetup,
    sim: Loop,
    comfort: bool,
}

impl HalfCarSim {
    /// The half car of `setup` on `road` with `disturbance`, with the ISO 2631-1 filter on
    /// `z̈` when `comfort`.
    pub fn new(
        setup: &HalfCarSetup,
        road: &dyn Signal,
        disturbance: &Disturbance,
        comfort: bool,
    ) -> Result<Self, HalfCarError> {
        let car = HalfCar::new(setup.car)?;
        // the nominal model is checked once here, not per controller
        HalfCar::new(setup.nominal)?;
        let plant = HalfCarPlant::new(car, setup.actuator)?;
        let rear = Delayed::new(road, car.rear_delay(setup.speed)?)?;
        let signals: [&dyn Signal; 3] = [road, &rear, disturbance];
        let config = MimoConfig {
            path: setup.path,
            sensors: ridelab_sim::Sensors::tiled(&setup.sensors),
            comfort: comfort.then(|| (LinearFilter::iso2631_wk(), 0)),
        };
        let sim = match plant.states() {
            8 => Loop::Ideal(Box::new(loop_of::<8>(&plant, &signals, &config, setup)?)),
            _ => Loop::Lag(Box::new(loop_of::<10>(&plant, &signals, &config, setup)?)),
        };
        Ok(Self {
            setup: setup.clone(),
            sim,
            comfort,
        })
    }

    /// The setup it was built from.
    pub fn setup(&self) -> &HalfCarSetup {
        &self.setup
    }

    /// Whether the comfort indicators are computed.
    pub fn computes_comfort(&self) -> bool {
        self.comfort
    }

    /// Run the loop under `spec`: its trace and indicators.
    pub fn run(&self, spec: &ControllerSpec) -> Result<HalfCarRun, HalfCarError> {
        let (mut law, lqr_gain) = law(&self.setup, spec)?;
        let trace = match &self.sim {
            Loop::Ideal(s) => s.run(&mut law)?,
            Loop::Lag(s) => s.run(&mut law)?,
        };
        let indicators = indicators(&trace, self.setup.sample_time, self.comfort);
        Ok(HalfCarRun {
            trace,
            indicators,
            lqr_gain,
        })
    }

    /// The indicators under each of `specs` (`None`: its parameters are invalid or its
    /// loop diverged), bit for bit those of [`Self::run`]: the candidates run in lockstep,
    /// eight at a time (the rest four, two, one at a time), keeping only the signals the
    /// indicators need.
    pub fn evaluate(&self, specs: &[ControllerSpec]) -> Vec<Option<HalfCarIndicators>> {
        let mut out = Vec::with_capacity(specs.len());
        let mut rest = specs;
        while !rest.is_empty() {
            let width = match rest.len() {
                8.. => 8,
                4.. => 4,
                2 | 3 => 2,
                _ => 1,
            };
            let (bank, tail) = rest.split_at(width);
            match width {
                8 => self.evaluate_lanes::<8>(bank, &mut out),
                4 => self.evaluate_lanes::<4>(bank, &mut out),
                2 => self.evaluate_lanes::<2>(bank, &mut out),
                _ => self.evaluate_lanes::<1>(bank, &mut out),
            }
            rest = tail;
        }
        out
    }

    /// [`Self::evaluate`] of `L` specs in one bank.
    fn evaluate_lanes<const L: usize>(
        &self,
        specs: &[ControllerSpec],
        out: &mut Vec<Option<HalfCarIndicators>>,
    ) {
        let laws: Vec<Option<Law>> = specs
            .iter()
            .map(|s| law(&self.setup, s).ok().map(|(law, _)| law))
            .collect();
        // invalid candidates' lanes run a copy of a valid one, and are dropped after
        let Some(fill) = laws.iter().flatten().next().cloned() else {
            out.extend(specs.iter().map(|_| None));
            return;
        };
        let lanes: [Law; L] =
            core::array::from_fn(|l| laws[l].clone().unwrap_or_else(|| fill.clone()));
        let mut rec = HalfCarSums::<L>::new(self.setup.sample_time, self.comfort);
        let results = match &self.sim {
            Loop::Ideal(s) => run_bank(s, lanes, &mut rec),
            Loop::Lag(s) => run_bank(s, lanes, &mut rec),
        };
        let indicators = rec.finish();
        out.extend(
            (0..specs.len())
                .map(|l| (laws[l].is_some() && results[l].is_ok()).then_some(indicators[l])),
        );
    }
}

/// Run the half car of `setup` on `road` with `disturbance` under `spec`, with the ISO
/// 2631-1 filter on `z̈` when `comfort` (one [`HalfCarSim`], one run).
pub fn run(
    setup: &HalfCarSetup,
    road: &dyn Signal,
    disturbance: &Disturbance,
    spec: &ControllerSpec,
    comfort: bool,
) -> Result<HalfCarRun, HalfCarError> {
    HalfCarSim::new(setup, road, disturbance, comfort)?.run(spec)
}

fn loop_of<const N: usize>(
    plant: &HalfCarPlant,
    signals: &[&dyn Signal],
    config: &MimoConfig<8>,
    setup: &HalfCarSetup,
) -> Result<MimoSimulator<N, 2, 8>, HalfCarError> {
    let lp = plant.linear::<N>().expect("N is the plant's state count");
    let outputs: Vec<MimoOutputRow<N, 2>> = plant
        .output_matrices::<N>()
        .expect("N is the plant's state count")
        .into();
    Ok(MimoSimulator::<N, 2, 8>::new(
        &lp,
        |w| plant.rest_state::<N>(w[0], w[1]),
        signals,
        outputs,
        measure_map::<N>(plant.car()),
        config,
        setup.sample_time,
        setup.samples,
    )?)
}

fn pair(front: f64, rear: f64) -> f64 {
    ((front * front + rear * rear) / 2.0).sqrt()
}

/// `sqrt(Σz²/n)`: `ridelab_sim::indicators::rms` of the `n` samples whose squares summed to `sum2`, in sample order.
fn rms_of(sum2: f64, n: usize) -> f64 {
    if n == 0 {
        0.0
    } else {
        (sum2 / n as f64).sqrt()
    }
}

/// The §14 indicators of `L` lockstep runs, accumulated one sample at a time — the one
/// implementation of their formulas, for a recorded trace (`L = 1`) and for a tuning's
/// lanes. Every sum is taken in sample order, as the slice functions of
/// `ridelab_sim::indicators` take theirs, so the bits are theirs:
///
/// ```text
/// rms(s) = sqrt(Σ_k s_k² / n)        for z̈, θ̈, the tire forces, the commands ū and
///                                     the rates u̇_k = (ū_k − ū_{k−1})·(1/Ts), u̇_0 = 0
/// max |travel|, ψ1 = Σ_k |z_k|, ψ3 = #{k ≥ 1 : z̈_{k−1}·z̈_k < 0}
/// ψ4 = (dev(ū_f) + dev(ū_r))/2, ψ5 = dev(z̈), dev(s) = mean |s_k − mean|s||  (eqs. 41–42)
/// ```
///
/// and the comfort indicators of `a_w` (`ComfortAccumulator`). The deviations need two
/// passes: `z̈` and both commands are kept, lane by lane; nothing else of the run is.
struct HalfCarSums<const L: usize> {
    inv_ts: f64,
    n: usize,
    /// `Σs²` of `z̈, θ̈`, tire force f/r, `ū` f/r, `u̇` f/r.
    sq: [[f64; L]; 8],
    /// `Σ|z|`.
    abs_z: [f64; L],
    /// `max |travel|`, front and rear.
    travel: [[f64; L]; 2],
    prev_acc: [f64; L],
    prev_u: [[f64; L]; 2],
    crossings: [u64; L],
    /// `z̈`, `ū` front, `ū` rear, sample by sample.
    rows: [Vec<[f64; L]>; 3],
    comfort: Option<Vec<ComfortAccumulator>>,
}

impl<const L: usize> HalfCarSums<L> {
    /// Empty sums of samples every `ts` (s), with the comfort indicators when `comfort`.
    fn new(ts: f64, comfort: bool) -> Self {
        Self {
            inv_ts: 1.0 / ts,
            n: 0,
            sq: [[0.0; L]; 8],
            abs_z: [0.0; L],
            travel: [[0.0; L]; 2],
            prev_acc: [0.0; L],
            prev_u: [[0.0; L]; 2],
            crossings: [0; L],
            rows: Default::default(),
            comfort: comfort.then(|| (0..L).map(|_| ComfortAccumulator::new(ts)).collect()),
        }
    }

    /// Forget every sample, keeping the buffers; room for `samples`.
    fn restart(&mut self, samples: usize) {
        self.n = 0;
        self.sq = [[0.0; L]; 8];
        self.abs_z = [0.0; L];
        self.travel = [[0.0; L]; 2];
        self.crossings = [0; L];
        for r in &mut self.rows {
            r.clear();
            r.reserve(samples);
        }
        for c in self.comfort.iter_mut().flatten() {
            c.reset();
        }
    }

    /// Add sample `k = self.n`: `z`, the output rows `y` (in [`OUTPUTS`] order), the held
    /// commands `u` and `a_w`, lane by lane.
    #[inline(always)]
    fn add(&mut self, z: &[f64; L], y: &[[f64; L]], u: &[[f64; L]; 2], a_w: Option<&[f64; L]>) {
        let first = self.n == 0;
        let (acc, pitch) = (&y[0], &y[1]);
        for l in 0..L {
            let rate = |j: usize| {
                if first {
                    0.0
                } else {
                    (u[j][l] - self.prev_u[j][l]) * self.inv_ts
                }
            };
            let (rate_f, rate_r) = (rate(FRONT), rate(REAR));
            let v = [
                acc[l], pitch[l], y[4][l], y[5][l], u[0][l], u[1][l], rate_f, rate_r,
            ];
            for (s, v) in self.sq.iter_mut().zip(v) {
                s[l] += v * v;
            }
            self.abs_z[l] += z[l].abs();
            self.travel[FRONT][l] = self.travel[FRONT][l].max(y[2][l].abs());
            self.travel[REAR][l] = self.travel[REAR][l].max(y[3][l].abs());
            if !first && self.prev_acc[l] * acc[l] < 0.0 {
                self.crossings[l] += 1;
            }
        }
        self.prev_acc = *acc;
        self.prev_u = *u;
        self.rows[0].push(*acc);
        self.rows[1].push(u[FRONT]);
        self.rows[2].push(u[REAR]);
        if let (Some(c), Some(a_w)) = (&mut self.comfort, a_w) {
            for (c, a) in c.iter_mut().zip(a_w) {
                c.push(*a);
            }
        }
        self.n += 1;
    }

    /// The indicators of every lane (comfort NaN when not computed).
    fn finish(&self) -> [HalfCarIndicators; L] {
        let n = self.n;
        let [dev_acc, dev_uf, dev_ur] = [0, 1, 2].map(|i| deviation_lanes(&self.rows[i]));
        core::array::from_fn(|l| {
            let [rci, pitch_rci, rhi_front, rhi_rear, cei_front, cei_rear, ci_front, ci_rear] =
                self.sq.map(|s| rms_of(s[l], n));
            let (mf, mr) = (self.travel[FRONT][l], self.travel[REAR][l]);
            let c = match &self.comfort {
                Some(c) => c[l].finish(),
                None => Comfort::NAN,
            };
            let ci = pair(ci_front, ci_rear);
            HalfCarIndicators {
                rci,
                pitch_rci,
                rhi: pair(rhi_front, rhi_rear),
                rhi_front,
                rhi_rear,
                cei: pair(cei_front, cei_rear),
                cei_front,
                cei_rear,
                ci,
                ci_front,
                ci_rear,
                psi1: self.abs_z[l],
                psi2: ci,
                psi3: self.crossings[l],
                psi4: (dev_uf[l] + dev_ur[l]) / 2.0,
                psi5: dev_acc[l],
                max_suspension_travel: mf.max(mr),
                max_suspension_travel_front: mf,
                max_suspension_travel_rear: mr,
                aw_rms: c.aw_rms,
                vdv: c.vdv,
                mtvv: c.mtvv,
                crest_factor: c.crest_factor,
            }
        })
    }
}

/// The §14 indicators of a trace sampled every `ts` (s); comfort NaN when not computed.
pub fn indicators(tr: &MimoTrace, ts: f64, comfort: bool) -> HalfCarIndicators {
    let mut sums = HalfCarSums::<1>::new(ts, comfort);
    let z = &tr.x[ridelab_model::half_car::Z];
    sums.restart(z.len());
    for (k, &zk) in z.iter().enumerate() {
        let y: [[f64; 1]; 6] = core::array::from_fn(|r| [tr.y[r][k]]);
        let u = [[tr.u[FRONT][k]], [tr.u[REAR][k]]];
        sums.add(&[zk], &y, &u, tr.a_w.get(k).map(core::array::from_ref));
    }
    let [i] = sums.finish();
    i
}

/// The lanes' [`HalfCarSums`] as a recorder of the loop.
impl<const N: usize, const L: usize> MimoLaneRecorder<N, 2, 8, L> for HalfCarSums<L> {
    type Run = ();

    fn start(&mut self, layout: &MimoLayout) {
        debug_assert_eq!(layout.outputs, OUTPUTS.len());
        self.restart(layout.samples);
    }

    #[inline(always)]
    fn record(&mut self, _: &mut (), s: &MimoLaneSample<'_, N, 2, 8, L>) {
        // a dead lane's values are meaningless but harmless: its result is dropped
        self.add(&s.x[ridelab_model::half_car::Z], s.y, s.u, s.a_w);
    }

    fn finish(&mut self, _: ()) {}
}

/// Lane `l`'s corner law of axle `k`, as picked by `pick` from every lane (`None`: some
/// lane is not a corner law of that kind).
fn corner_bank<C, const L: usize>(
    lanes: &[Law; L],
    pick: impl Fn(&AnyController) -> Option<C>,
) -> Option<[[C; L]; 2]> {
    let axle = |k: usize| -> Option<[C; L]> {
        let picked: Vec<C> = lanes
            .iter()
            .map(|law| match law {
                Law::Corners(pc) => pick(&pc.corners[k]),
                Law::Feedback(_) => None,
            })
            .collect::<Option<_>>()?;
        picked.try_into().ok()
    };
    Some([axle(FRONT)?, axle(REAR)?])
}

/// Run `lanes` in lockstep on `sim`, recording into `rec`: packed in SIMD vectors when
/// every lane has the same kind of law (the kind's bank, [`Kind::bank`], per axle, or
/// [`StateFeedbackLanes`]), else lane by lane. Either way
/// each lane gives the bits of its law run alone ([`MimoSimulator::run_lanes`]).
fn run_bank<const N: usize, const L: usize>(
    sim: &MimoSimulator<N, 2, 8>,
    mut lanes: [Law; L],
    rec: &mut HalfCarSums<L>,
) -> [Result<(), Diverged>; L] {
    // a bank of corner laws of one kind (a lane of another kind ends that kind's try at
    // once)
    struct Packed<'a, const N: usize, const L: usize> {
        sim: &'a MimoSimulator<N, 2, 8>,
        lanes: &'a [Law; L],
        rec: &'a mut HalfCarSums<L>,
    }
    impl<const N: usize, const L: usize> KindVisitor for Packed<'_, N, L> {
        type Out = Option<[Result<(), Diverged>; L]>;
        fn visit<K: Kind>(self) -> Self::Out {
            let [f, r] = corner_bank(self.lanes, K::of_any)?;
            let b = PerCorner {
                corners: [K::bank(&f).ok()?, K::bank(&r).ok()?],
            };
            Some(self.sim.run_packed(&b, self.rec))
        }
    }
    for kind in ControllerKind::ALL {
        let packed = Packed {
            sim,
            lanes: &lanes,
            rec: &mut *rec,
        };
        if let Some(out) = kind.visit(packed) {
            return out;
        }
    }
    let feedback: Option<Vec<StateFeedback<8, 8, 2>>> = lanes
        .iter()
        .map(|law| match law {
            Law::Feedback(f) => Some(**f),
            Law::Corners(_) => None,
        })
        .collect();
    if let Some(b) = feedback
        .and_then(|f| <[StateFeedback<8, 8, 2>; L]>::try_from(f).ok())
        .and_then(|f| StateFeedbackLanes::new(&f).ok())
    {
        return sim.run_packed(&b, rec);
    }
    sim.run_lanes(&mut lanes, rec)
}

/// `trace.csv` of a half-car run (docs/model.md §14): `t, z, z_dot, theta, theta_dot, zf,
/// zf_dot, zr, zr_dot, y_front, y_rear, u_front, u_rear, d, z_ddot, theta_ddot,
/// travel_front, travel_rear, tire_force_front, tire_force_rear`, then `u_cmd_front,
/// u_cmd_rear` (the controllers' outputs before the limits and delay), the actuator
/// forces `fa_front, fa_rear` with first-order actuators, the measurements
/// `zbf_meas, zbf_dot_meas, zf_meas, zf_dot_meas, zbr_meas, zbr_dot_meas, zr_meas,
/// zr_dot_meas`, and `a_w` when computed. SI units: m, m/s, rad, rad/s, N, m/s², rad/s².
pub fn trace_table(tr: &MimoTrace) -> Table {
    let mut t = Table::new();
    let real = |v: &Vec<f64>| Column::Real(v.clone());
    t.push("t", real(&tr.t));
    for (i, name) in [
        "z",
        "z_dot",
        "theta",
        "theta_dot",
        "zf",
        "zf_dot",
        "zr",
        "zr_dot",
    ]
    .iter()
    .enumerate()
    {
        t.push(*name, real(&tr.x[i]));
    }
    t.push("y_front", real(&tr.w[0]));
    t.push("y_rear", real(&tr.w[1]));
    t.push("u_front", real(&tr.u[FRONT]));
    t.push("u_rear", real(&tr.u[REAR]));
    t.push("d", real(&tr.w[2]));
    for (r, name) in OUTPUTS.iter().enumerate() {
        t.push(*name, real(&tr.y[r]));
    }
    t.push("u_cmd_front", real(&tr.u_cmd[FRONT]));
    t.push("u_cmd_rear", real(&tr.u_cmd[REAR]));
    if tr.x.len() == 10 {
        t.push("fa_front", real(&tr.x[8]));
        t.push("fa_rear", real(&tr.x[9]));
    }
    for (i, name) in [
        "zbf_meas",
        "zbf_dot_meas",
        "zf_meas",
        "zf_dot_meas",
        "zbr_meas",
        "zbr_dot_meas",
        "zr_meas",
        "zr_dot_meas",
    ]
    .iter()
    .enumerate()
    {
        t.push(*name, real(&tr.meas[i]));
    }
    if !tr.a_w.is_empty() {
        t.push("a_w", real(&tr.a_w));
    }
    t
}

/// The half car of `scenario` (`[vehicle] model = "half_car"`), its loop as the scenario
/// says: actuators, limits and delay per axle, sensors per corner, `Ts`, duration.
pub fn setup(scenario: &crate::Scenario) -> Result<HalfCarSetup, crate::InputError> {
    let h = scenario.half_car().ok_or_else(|| {
        crate::InputError(format!(
            "{}: not a half car ([vehicle] model = \"half_car\")",
            scenario.file_name()
        ))
    })?;
    let config = scenario.loop_config(false)?;
    let samples = ridelab_sim::sample_count(scenario.duration(), scenario.sample_time())
        .map_err(|e| crate::InputError(format!("{}: [simulation]: {e}", scenario.file_name())))?;
    Ok(HalfCarSetup {
        car: h.car,
        nominal: h.nominal,
        actuator: config.actuator,
        path: config.path,
        sensors: config.sensors,
        speed: h.speed,
        q_pitch_acceleration: h.q_pitch_acceleration,
        sample_time: scenario.sample_time(),
        samples,
    })
}

/// The half car of `scenario` ready to run any controller, with the ISO 2631-1 filter
/// when `comfort`.
pub fn prepare(scenario: &crate::Scenario, comfort: bool) -> Result<HalfCarSim, crate::InputError> {
    let setup = setup(scenario)?;
    HalfCarSim::new(
        &setup,
        scenario.road_spec().road(),
        scenario.disturbance(),
        comfort,
    )
    .map_err(|e| crate::InputError(format!("{}: {e}", scenario.file_name())))
}

/// Simulate the half car of `scenario` with its controller, `a_w` included.
pub fn simulate(scenario: &crate::Scenario) -> anyhow::Result<HalfCarRun> {
    let setup = setup(scenario)?;
    let run = run(
        &setup,
        scenario.road_spec().road(),
        scenario.disturbance(),
        scenario.controller(),
        true,
    )
    .map_err(|e| match e {
        HalfCarError::Diverged(d) => anyhow::Error::new(d).context(format!(
            "{}: the half car with {}",
            scenario.file_name(),
            scenario.controller().kind().name()
        )),
        other => crate::InputError(format!("{}: {other}", scenario.file_name())).into(),
    })?;
    Ok(run)
}

/// The units of the half car's LQR gain `K` (see [`crate::units::HALF_CAR_LQR_GAIN`]).
pub const LQR_GAIN_UNITS: &str = crate::units::HALF_CAR_LQR_GAIN;

/// `indicators.json` of a half-car run.
#[derive(Serialize)]
struct Document<'a> {
    #[serde(flatten)]
    provenance: crate::output::Provenance,
    model: &'static str,
    controller: &'static str,
    gains: crate::simulate::Gains,
    #[serde(skip_serializing_if = "Option::is_none")]
    lqr_gain: Option<[[f64; 8]; 2]>,
    samples: usize,
    sample_time: f64,
    duration: f64,
    speed: f64,
    rear_delay: f64,
    #[serde(flatten)]
    indicators: &'a HalfCarIndicators,
    warnings: Vec<crate::warnings::Warning>,
    units: std::collections::BTreeMap<&'static str, &'static str>,
}

/// `indicators.json` of `run` on `scenario`: where it came from, the controller and its
/// gains (the LQR's `K`, rows front and rear, for `c = −K·x`), the run's size, the speed
/// and the rear road's delay, every §14 indicator, the `warnings`
/// ([`crate::warnings::half_car_run`]) and the units.
pub fn document(
    scenario: &crate::Scenario,
    run: &HalfCarRun,
    warnings: &[crate::warnings::Warning],
) -> anyhow::Result<serde_json::Value> {
    let h = scenario
        .half_car()
        .ok_or_else(|| anyhow::anyhow!("not a half car"))?;
    let spec = scenario.controller();
    // the indicators' units from the one table, in the file's (alphabetical) order
    let mut units: std::collections::BTreeMap<&'static str, &'static str> =
        crate::units::indicators(&HalfCarIndicators::NAMES)
            .map(|i| (i.key, i.unit))
            .collect();
    units.extend([
        ("samples", "-"),
        ("sample_time", "s"),
        ("duration", "s"),
        ("speed", "m/s"),
        ("rear_delay", "s"),
    ]);
    if run.lqr_gain.is_some() {
        units.insert("lqr_gain", LQR_GAIN_UNITS);
    }
    let doc = Document {
        provenance: crate::output::Provenance::of(scenario)?,
        model: "half_car",
        controller: spec.kind().name(),
        gains: crate::simulate::gains(spec),
        lqr_gain: run.lqr_gain,
        samples: run.trace.t.len(),
        sample_time: scenario.sample_time(),
        duration: scenario.duration(),
        speed: h.speed,
        rear_delay: HalfCar::new(h.car)?.rear_delay(h.speed)?,
        indicators: &run.indicators,
        warnings: warnings.to_vec(),
        units,
    };
    Ok(serde_json::to_value(doc)?)
}
