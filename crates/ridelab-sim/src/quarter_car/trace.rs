//! The recorded signals of a run, one entry per sample `t_k = k·Ts`.

use ridelab_model::CarSignal;

use crate::{Recorder, Sample, MAX_SIGNALS};

/// Columns of a recorded run (SI units; see each field).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Time `t_k = k·Ts` (s).
    pub t: Vec<f64>,
    /// Sprung displacement `ys` (m).
    pub ys: Vec<f64>,
    /// Sprung velocity `ẏs` (m/s).
    pub ys_dot: Vec<f64>,
    /// Unsprung displacement `yus` (m).
    pub yus: Vec<f64>,
    /// Unsprung velocity `ẏus` (m/s).
    pub yus_dot: Vec<f64>,
    /// Road height `y0` (m).
    pub y0: Vec<f64>,
    /// Command `ū` (N), after the limits and the delay.
    pub u: Vec<f64>,
    /// The controller's output `c` (N), before the limits and the delay.
    pub u_cmd: Vec<f64>,
    /// Actuator force `f_a` (N).
    pub f_act: Vec<f64>,
    /// Disturbance force `d` (N).
    pub d: Vec<f64>,
    /// Sprung acceleration `ÿs` (m/s²).
    pub ys_ddot: Vec<f64>,
    /// Control rate `u̇` (N/s).
    pub u_dot: Vec<f64>,
    /// What the law read as `ys` (m): the measured `ys`, or with a car's sensors the
    /// estimate of `ys − y0` (docs/model.md §16); likewise the next three.
    pub ys_meas: Vec<f64>,
    /// Measured `ẏs` (m/s).
    pub ys_dot_meas: Vec<f64>,
    /// Measured `yus` (m).
    pub yus_meas: Vec<f64>,
    /// Measured `ẏus` (m/s).
    pub yus_dot_meas: Vec<f64>,
    /// ISO 2631-1 weighted sprung acceleration `a_w` (m/s²).
    pub a_w: Vec<f64>,
    /// Sliding variable `σ` (m/s).
    pub sigma: Vec<f64>,
    /// Super-twisting integral state `v` (m/s²).
    pub integral: Vec<f64>,
    /// Equivalent control `ms·φ` (N).
    pub u_equivalent: Vec<f64>,
    /// Switching part of the command (N).
    pub u_switching: Vec<f64>,
    /// The signals a car's sensors read (§16), in order; empty when the controller reads
    /// the state. Set before the run: a sample's [`Sample::car_meas`] is recorded only
    /// then.
    pub car_signals: Vec<CarSignal>,
    /// Their measured values per sample, the first `car_signals.len()` entries.
    pub car_meas: Vec<[f64; MAX_SIGNALS]>,
}

impl Trace {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Suspension travel `ys − yus` (m).
    pub fn suspension_travel(&self) -> Vec<f64> {
        self.ys.iter().zip(&self.yus).map(|(a, b)| a - b).collect()
    }

    /// Tire deflection `yus − y0` (m).
    pub fn tire_deflection(&self) -> Vec<f64> {
        self.yus.iter().zip(&self.y0).map(|(a, b)| a - b).collect()
    }

    fn columns_mut(&mut self) -> [&mut Vec<f64>; 21] {
        [
            &mut self.u_cmd,
            &mut self.f_act,
            &mut self.ys_meas,
            &mut self.ys_dot_meas,
            &mut self.yus_meas,
            &mut self.yus_dot_meas,
            &mut self.a_w,
            &mut self.t,
            &mut self.ys,
            &mut self.ys_dot,
            &mut self.yus,
            &mut self.yus_dot,
            &mut self.y0,
            &mut self.u,
            &mut self.d,
            &mut self.ys_ddot,
            &mut self.u_dot,
            &mut self.sigma,
            &mut self.integral,
            &mut self.u_equivalent,
            &mut self.u_switching,
        ]
    }
}

impl Recorder for Trace {
    fn start(&mut self, n: usize) {
        for c in self.columns_mut() {
            c.clear();
            c.reserve(n);
        }
        self.car_meas.clear();
        if !self.car_signals.is_empty() {
            self.car_meas.reserve(n);
        }
    }

    #[inline]
    fn record(&mut self, s: &Sample) {
        self.t.push(s.t);
        self.ys.push(s.x[0]);
        self.ys_dot.push(s.x[1]);
        self.yus.push(s.x[2]);
        self.yus_dot.push(s.x[3]);
        self.y0.push(s.y0);
        self.u.push(s.u);
        self.u_cmd.push(s.u_cmd);
        self.f_act.push(s.f_act);
        self.ys_meas.push(s.meas[0]);
        self.ys_dot_meas.push(s.meas[1]);
        self.yus_meas.push(s.meas[2]);
        self.yus_dot_meas.push(s.meas[3]);
        self.a_w.push(s.a_w);
        self.d.push(s.d);
        self.ys_ddot.push(s.ys_ddot);
        self.u_dot.push(s.u_dot);
        self.sigma.push(s.signals.sigma);
        self.integral.push(s.signals.integral);
        self.u_equivalent.push(s.signals.equivalent);
        self.u_switching.push(s.signals.switching);
        if !self.car_signals.is_empty() {
            self.car_meas.push(s.car_meas);
        }
    }
}
