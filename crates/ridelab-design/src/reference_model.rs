//! The discrete sky-hook reference body (docs/model.md §17) for the runtime model
//! `ridelab_control::SkyhookReference`.
//!
//! The ideal body is the nominal sprung mass on the measured wheel with a sky-hook
//! damper, in the frame-free state `r = [ρ, ż]` (`ρ = z − yus` the reference travel in m,
//! `ż` the reference body's absolute velocity in m/s) driven by the wheel velocity
//! `w = ẏus` (m/s):
//!
//! ```text
//! ρ̇    = ż − w
//! ms·z̈ = −ks·ρ − bs(ż − w) − c_sky·ż
//!
//! Ar = [[0, 1], [−ks/ms, −(bs + c_sky)/ms]],   br = [−1, bs/ms]
//! Φr = e^{Ar·Ts},   Γr = ∫₀^Ts e^{Ar·s} ds·br                    (crate::zoh)
//! ```
//!
//! exact for the wheel velocity held over each sample. Its steady state under a constant
//! `w` (a wheel rising at a constant rate): with `ks > 0`, `ż → w` and `ρ → −c_sky·w/ks`
//! (the body rises with the wheel, the spring carrying the sky damper's force); with
//! `ks = 0` and `bs + c_sky > 0`, `ż → bs·w/(bs + c_sky)` and the travel drifts at
//! `ρ̇ → −c_sky·w/(bs + c_sky)`.
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `ms`, `ks`, `bs` | nominal sprung mass, spring, damper | kg, N/m, N·s/m |
//! | `c_sky` | the reference's sky-hook damping | N·s/m |
//! | `Ts` | sample period | s |
//! | `Φr` | discrete state matrix | rows `[–, s]`, `[1/s, –]` |
//! | `Γr` | discrete input vector | `[s, –]` |

use nalgebra::DMatrix;

use crate::LqrError;

/// Why a sky-hook reference design was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReferenceModelError {
    /// A parameter is NaN, infinite, or out of its range.
    #[error("sky-hook reference: `{name}` = {value} must be a finite number {requirement}")]
    InvalidParameter {
        /// The parameter's name (`sprung_mass`, `suspension_stiffness`,
        /// `suspension_damping`, `c_sky`).
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be: `"> 0"` or `">= 0"`.
        requirement: &'static str,
    },
    /// The discretisation was refused (an invalid sample time, or an overflow).
    #[error("sky-hook reference: {0}")]
    Discretisation(#[from] LqrError),
}

/// The discrete reference model: the arguments of `ridelab_control::SkyhookReference::new`,
/// which [`SkyhookReferenceDesign::model`] builds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyhookReferenceDesign {
    /// `Φr = e^{Ar·Ts}`, row-major (module docs).
    pub phi: [[f64; 2]; 2],
    /// `Γr = ∫₀^Ts e^{Ar·s} ds·br` (s, –).
    pub gamma: [f64; 2],
    /// `ms` (kg).
    pub sprung_mass: f64,
    /// `ks` (N/m).
    pub suspension_stiffness: f64,
    /// `bs` (N·s/m).
    pub suspension_damping: f64,
    /// `c_sky` (N·s/m).
    pub sky_damping: f64,
    /// `Ts` (s) of the discretisation.
    pub sample_time: f64,
}

impl SkyhookReferenceDesign {
    /// The runtime model of this design, starting at rest (`[ρ, ż] = [0, 0]`).
    pub fn model(&self) -> ridelab_control::SkyhookReference {
        ridelab_control::SkyhookReference::new(
            self.phi,
            self.gamma,
            self.sprung_mass,
            self.suspension_stiffness,
            self.suspension_damping,
            self.sky_damping,
        )
        .expect("skyhook_reference checks the parameters and Φr, Γr are finite")
    }
}

fn check(name: &'static str, value: f64, positive: bool) -> Result<(), ReferenceModelError> {
    let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
    if ok {
        Ok(())
    } else {
        Err(ReferenceModelError::InvalidParameter {
            name,
            value,
            requirement: if positive { "> 0" } else { ">= 0" },
        })
    }
}

/// The sky-hook reference body of the nominal sprung mass `ms` (kg, > 0), spring `ks`
/// (N/m, ≥ 0), damper `bs` (N·s/m, ≥ 0) with the sky damping `c_sky` (N·s/m, ≥ 0),
/// discretised exactly for the wheel velocity held over the sample period `ts` (s, > 0)
/// by [`crate::zoh()`] (module docs).
pub fn skyhook_reference(
    ms: f64,
    ks: f64,
    bs: f64,
    c_sky: f64,
    ts: f64,
) -> Result<SkyhookReferenceDesign, ReferenceModelError> {
    check("sprung_mass", ms, true)?;
    check("suspension_stiffness", ks, false)?;
    check("suspension_damping", bs, false)?;
    check("c_sky", c_sky, false)?;
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -ks / ms, -(bs + c_sky) / ms]);
    let b = DMatrix::from_row_slice(2, 1, &[-1.0, bs / ms]);
    let (phi, gamma) = crate::zoh(&a, &b, ts)?;
    Ok(SkyhookReferenceDesign {
        phi: [[phi[(0, 0)], phi[(0, 1)]], [phi[(1, 0)], phi[(1, 1)]]],
        gamma: [gamma[(0, 0)], gamma[(1, 0)]],
        sprung_mass: ms,
        suspension_stiffness: ks,
        suspension_damping: bs,
        sky_damping: c_sky,
        sample_time: ts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ridelab_control::SkyhookReference;

    #[derive(Clone, Copy, Debug)]
    struct Body {
        ms: f64,
        ks: f64,
        bs: f64,
        c: f64,
    }

    const PAPER: Body = Body {
        ms: 2.45,
        ks: 900.0,
        bs: 7.5,
        c: 60.0,
    };

    fn runtime(p: Body, ts: f64) -> SkyhookReference {
        skyhook_reference(p.ms, p.ks, p.bs, p.c, ts)
            .unwrap()
            .model()
    }

    /// The closed-form response `(ρ(t), ż(t))` from rest to the wheel velocity `w`
    /// constant from `t = 0`. With `w` constant, `ρ̈ = z̈`, so
    /// `ms·ρ̈ + (bs + c)·ρ̇ + ks·ρ = −c·w`, `ρ(0) = 0`, `ρ̇(0) = ż(0) − w = −w`, and
    /// `ż = ρ̇ + w`. With `a = (bs + c)/(2ms)` and `ω0² = ks/ms` the eigenvalues of
    /// `[[0, 1], [−ks/ms, −(bs + c)/ms]]` are `−a ± √(a² − ω0²)`.
    ///
    /// - `ks > 0`: `ρ = ρp + e`, `ρp = −c·w/ks`, `e` the free response of
    ///   `ë + 2a·ė + ω0²·e = 0` from `e0 = c·w/ks`, `ė0 = −w`: underdamped (`a < ω0`,
    ///   `ωd = √(ω0² − a²)`) `e = e^{−at}(e0·cos ωd·t + (ė0 + a·e0)/ωd·sin ωd·t)`;
    ///   critical (`a = ω0`) `e = (e0 + (ė0 + a·e0)·t)·e^{−at}`; overdamped
    ///   `e = C1·e^{λ1·t} + C2·e^{λ2·t}`, `λ1 = −(a + s)`, `λ2 = −ω0²/(a + s)` (the same
    ///   as `−a + s` without cancellation), `s = √(a² − ω0²)`,
    ///   `C1 = (λ2·e0 − ė0)/(2s)`, `C2 = (ė0 − λ1·e0)/(2s)`.
    /// - `ks = 0`, `β = 2a > 0`: `ż = ż∞·(1 − e^{−βt})`, `ż∞ = bs·w/(bs + c)`,
    ///   `ρ = (ż∞ − w)·t − ż∞·(1 − e^{−βt})/β`.
    /// - `ks = 0`, `β = 0`: `ż = 0`, `ρ = −w·t`.
    fn step_response(p: Body, w: f64, t: f64) -> (f64, f64) {
        let a = (p.bs + p.c) / (2.0 * p.ms);
        if p.ks > 0.0 {
            let w0sq = p.ks / p.ms;
            let (e0, v0) = (p.c * w / p.ks, -w);
            let disc = a * a - w0sq;
            let (e, edot) = if disc.abs() <= 1e-12 * w0sq {
                let b = v0 + a * e0;
                let x = (-a * t).exp();
                ((e0 + b * t) * x, (v0 - a * b * t) * x)
            } else if disc < 0.0 {
                let wd = (-disc).sqrt();
                let (sn, cs) = (wd * t).sin_cos();
                let x = (-a * t).exp();
                (
                    x * (e0 * cs + (v0 + a * e0) / wd * sn),
                    x * (v0 * cs - (a * v0 + w0sq * e0) / wd * sn),
                )
            } else {
                let s = disc.sqrt();
                let (l1, l2) = (-(a + s), -w0sq / (a + s));
                let (c1, c2) = ((l2 * e0 - v0) / (2.0 * s), (v0 - l1 * e0) / (2.0 * s));
                let (x1, x2) = ((l1 * t).exp(), (l2 * t).exp());
                (c1 * x1 + c2 * x2, l1 * c1 * x1 + l2 * c2 * x2)
            };
            (-p.c * w / p.ks + e, edot + w)
        } else if a > 0.0 {
            let beta = 2.0 * a;
            let zinf = p.bs * w / (p.bs + p.c);
            let rise = -(-beta * t).exp_m1();
            ((zinf - w) * t - zinf * rise / beta, zinf * rise)
        } else {
            (-w * t, 0.0)
        }
    }

    /// `max_k |got − exact|` over `max_k |exact|`, for each state component.
    fn relative_errors(got: &[[f64; 2]], exact: &[[f64; 2]]) -> [f64; 2] {
        core::array::from_fn(|i| {
            let scale = exact.iter().map(|x| x[i].abs()).fold(0.0, f64::max);
            let err = got
                .iter()
                .zip(exact)
                .map(|(g, e)| (g[i] - e[i]).abs())
                .fold(0.0, f64::max);
            err / scale
        })
    }

    /// The discrete model driven by a constant wheel velocity from rest against the
    /// closed form of [`step_response`] at every sample, in every regime of the
    /// eigenvalues. The ZOH is exact for a constant input, so the only error is rounding:
    /// that of `Φr`, `Γr` (a few ulps, Padé) propagated over 5000 steps, and of the
    /// closed form. Tolerance 1e-10 relative to the largest exact value (docs/model.md §3
    /// asks for 1e-8 against closed forms; measured errors are printed, about 1e-13).
    #[test]
    fn constant_wheel_velocity_matches_the_closed_form() {
        let (ms, ks, bs): (f64, f64, f64) = (2.45, 900.0, 7.5);
        let critical = 2.0 * (ks * ms).sqrt() - bs;
        let cases = [
            (
                "passive body, c_sky = 0 (underdamped, ζ = 0.08)",
                Body { c: 0.0, ..PAPER },
            ),
            ("sky-hook 60 N·s/m (underdamped, ζ = 0.72)", PAPER),
            (
                "critically damped",
                Body {
                    c: critical,
                    ..PAPER
                },
            ),
            ("overdamped, c_sky = 400 N·s/m", Body { c: 400.0, ..PAPER }),
            (
                "undamped, bs = c_sky = 0",
                Body {
                    bs: 0.0,
                    c: 0.0,
                    ..PAPER
                },
            ),
            ("no spring, ks = 0", Body { ks: 0.0, ..PAPER }),
            (
                "no spring, no sky damping",
                Body {
                    ks: 0.0,
                    c: 0.0,
                    ..PAPER
                },
            ),
            (
                "free body, ks = bs = c_sky = 0",
                Body {
                    ks: 0.0,
                    bs: 0.0,
                    c: 0.0,
                    ..PAPER
                },
            ),
        ];
        let (ts, n, w) = (1e-3, 5000, 0.3);
        for (name, p) in cases {
            let mut r = runtime(p, ts);
            let mut got = Vec::with_capacity(n + 1);
            let mut exact = Vec::with_capacity(n + 1);
            for k in 0..=n {
                got.push(r.state());
                let (rho, zdot) = step_response(p, w, k as f64 * ts);
                exact.push([rho, zdot]);
                r.advance(w);
            }
            let e = relative_errors(&got, &exact);
            println!("{name}: relative error ρ {:.1e}, ż {:.1e}", e[0], e[1]);
            // the free body's ż is 0, so its relative error is 0/0: absolute, to the
            // rounding of Γr's second entry (0 to a few ulps of its first, −Ts)
            let e_zdot = if p.ks + p.bs + p.c == 0.0 {
                let worst = got.iter().map(|x| x[1].abs()).fold(0.0, f64::max);
                println!("{name}: max |ż| {worst:.1e} m/s");
                assert!(worst <= 1e-15 * w, "{name}: |ż| = {worst:e}");
                0.0
            } else {
                e[1]
            };
            assert!(e[0] <= 1e-10 && e_zdot <= 1e-10, "{name}: {e:?}");
        }
    }

    /// A sampled sine wheel velocity `w_k = W·sin(2π·f·t_k)`, held: the model against the
    /// exact response of the held input, computed independently by superposition of the
    /// closed-form unit step responses `S` of the held pieces,
    /// `r_N = Σ_{j<N} (w_j − w_{j−1})·S(t_N − t_j)` (`w_{−1} = 0`). Tolerance 1e-10
    /// relative to the largest exact value: rounding only (both are exact for the held
    /// input), the sum's accumulating over 1500 terms about 1e-14.
    #[test]
    fn held_sine_wheel_velocity_matches_superposed_step_responses() {
        let (ts, n, amp, f) = (2e-3, 1500, 0.2, 3.0);
        for p in [PAPER, Body { c: 0.0, ..PAPER }, Body { ks: 0.0, ..PAPER }] {
            let wk = |k: usize| amp * (2.0 * core::f64::consts::PI * f * k as f64 * ts).sin();
            let mut r = runtime(p, ts);
            let (mut got, mut exact) = (Vec::new(), Vec::new());
            for k in 0..=n {
                got.push(r.state());
                let mut sum = [0.0, 0.0];
                for j in 0..k {
                    let dw = wk(j) - if j == 0 { 0.0 } else { wk(j - 1) };
                    let (rho, zdot) = step_response(p, 1.0, (k - j) as f64 * ts);
                    sum[0] += dw * rho;
                    sum[1] += dw * zdot;
                }
                exact.push(sum);
                r.advance(wk(k));
            }
            let e = relative_errors(&got, &exact);
            println!("sine, {p:?}: relative error ρ {:.1e}, ż {:.1e}", e[0], e[1]);
            assert!(e[0] <= 1e-10 && e[1] <= 1e-10, "{p:?}: {e:?}");
        }
    }

    /// The true steady state under a constant wheel velocity `w` (module docs): with a
    /// spring, `ż → w` and `ρ → −c_sky·w/ks` (the discrete model's fixed point is the
    /// continuous one: the ZOH keeps the DC gain); without, `ż → bs·w/(bs + c_sky)` and
    /// `ρ` drifts at `−c_sky·w/(bs + c_sky)`. After 10 s the transient has decayed
    /// (`e^{−a·t}` with `a = (bs + c_sky)/(2ms) = 13.8 1/s` with the spring, `e^{−β·t}`
    /// with `β = 27.6 1/s` without: below `e^{−138}`), so the state is the steady one to
    /// rounding: tolerance 1e-12 relative.
    #[test]
    fn steady_state_under_a_constant_wheel_velocity() {
        let (ts, n, w) = (1e-3, 10_000, 0.25);
        let mut r = runtime(PAPER, ts);
        for _ in 0..n {
            r.advance(w);
        }
        let [rho, zdot] = r.state();
        let rho_inf = -PAPER.c * w / PAPER.ks;
        assert!((zdot - w).abs() <= 1e-12 * w, "ż = {zdot}");
        assert!((rho - rho_inf).abs() <= 1e-12 * rho_inf.abs(), "ρ = {rho}");
        // without a spring: ż∞ = bs·w/(bs + c), ρ_{k+1} − ρ_k = (ż∞ − w)·Ts
        let p = Body { ks: 0.0, ..PAPER };
        let mut r = runtime(p, ts);
        for _ in 0..n {
            r.advance(w);
        }
        let [rho0, zdot] = r.state();
        r.advance(w);
        let drift = (r.state()[0] - rho0) / ts;
        let zinf = p.bs * w / (p.bs + p.c);
        assert!((zdot - zinf).abs() <= 1e-12 * zinf, "ż = {zdot} vs {zinf}");
        // the drift is a difference of two numbers of size ~2 m: rounding 2e-16·2/Ts
        let expect = -p.c * w / (p.bs + p.c);
        assert!(
            (drift - expect).abs() <= 1e-9 * expect.abs(),
            "ρ̇ = {drift} vs {expect}"
        );
    }

    /// The matrices the ridelab-control tests use as constants (`PHI`, `GAMMA` in
    /// `ridelab_control::reference_model`): the paper's model, `c_sky = 60`, `Ts = 1 ms`.
    #[test]
    fn matrices_quoted_by_the_control_tests() {
        let d = skyhook_reference(2.45, 900.0, 7.5, 60.0, 1e-3).unwrap();
        println!("phi = {:?}\ngamma = {:?}", d.phi, d.gamma);
        let phi = [
            [0.999_818_007_334_310_3, 0.000_986_289_746_083_992],
            [-0.362_310_518_969_629_6, 0.972_644_718_411_588_1],
        ];
        let gamma = [-0.000_998_422_590_463_314_6, 0.003_201_246_990_436_756_5];
        // the printed digits round-trip, so the match is to the last bit but for
        // platform differences in the exponential (1e-15 relative: a few ulps)
        let got = d.phi.iter().flatten().chain(&d.gamma);
        for (g, q) in got.zip(phi.iter().flatten().chain(&gamma)) {
            assert!((g - q).abs() <= 1e-15 * q.abs(), "{g} vs {q}");
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        let bad = |name, value, requirement| {
            Err(ReferenceModelError::InvalidParameter {
                name,
                value,
                requirement,
            })
        };
        assert_eq!(
            skyhook_reference(0.0, 900.0, 7.5, 60.0, 1e-3),
            bad("sprung_mass", 0.0, "> 0")
        );
        assert_eq!(
            skyhook_reference(2.45, -1.0, 7.5, 60.0, 1e-3),
            bad("suspension_stiffness", -1.0, ">= 0")
        );
        assert_eq!(
            skyhook_reference(2.45, 900.0, f64::INFINITY, 60.0, 1e-3),
            bad("suspension_damping", f64::INFINITY, ">= 0")
        );
        assert_eq!(
            skyhook_reference(2.45, 900.0, 7.5, -60.0, 1e-3),
            bad("c_sky", -60.0, ">= 0")
        );
        assert!(matches!(
            skyhook_reference(2.45, 900.0, 7.5, f64::NAN, 1e-3),
            Err(ReferenceModelError::InvalidParameter { name: "c_sky", .. })
        ));
        assert_eq!(
            skyhook_reference(2.45, 900.0, 7.5, 60.0, 0.0),
            Err(ReferenceModelError::Discretisation(
                LqrError::InvalidSampleTime(0.0)
            ))
        );
        let e = skyhook_reference(2.45, 900.0, 7.5, -60.0, 1e-3).unwrap_err();
        assert_eq!(
            e.to_string(),
            "sky-hook reference: `c_sky` = -60 must be a finite number >= 0"
        );
    }
}
