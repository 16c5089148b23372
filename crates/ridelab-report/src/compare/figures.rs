//! The figures of `ridelab compare`, each caption composed from what it draws.

use crate::format::and_list;
use crate::plot::{
    self, Axis, Bar, Cloud, Mark, Panel, Plot, Rendered, ScatterMatrix, Series, Style,
};

use super::text::{objective_name, ROBUST_INDICATORS};
use crate::common::{case_color, controller_color, sig, Color, Figure};
use ridelab_study::compare::{Case, CaseRun, Study, Tuning};
use ridelab_study::scenario::ControllerKind;

/// Width of the figures (px).
const WIDE: u32 = 1150;

/// The colour of a case: its kind's, or its `[compare.cases]` case's.
pub fn color_of(study: &Study, c: &Case) -> Color {
    id_color(study, c.kind(), c.choice_id(), c.tuned)
}

/// The colour of the case `id` of kind `kind` (a tuned one lighter).
fn id_color(study: &Study, kind: ControllerKind, id: &str, tuned: bool) -> Color {
    match study
        .scenario
        .compare()
        .cases
        .iter()
        .position(|c| c.name == id)
    {
        Some(i) => case_color(i, tuned),
        None => controller_color(kind, tuned),
    }
}

/// The colour of a tuning's case.
fn tuning_color(study: &Study, t: &Tuning, tuned: bool) -> Color {
    id_color(study, t.kind, &t.case, tuned)
}

fn fig(out: &mut Vec<Figure>, name: &str, caption: String, r: Rendered) {
    out.push(Figure {
        name: name.into(),
        caption,
        svg: r.svg,
    });
}

/// `" " + notes` when there are notes.
fn with_notes(r: &Rendered) -> String {
    let n = r.notes_text();
    if n.is_empty() {
        n
    } else {
        format!(" {n}")
    }
}

/// Every figure of the report, in order.
pub fn all(study: &Study) -> anyhow::Result<Vec<Figure>> {
    let mut out = Vec::new();
    time_responses(study, &mut out)?;
    indicator_bars(study, &mut out)?;
    if study.fronts.is_some() {
        fronts(study, &mut out)?;
    }
    frequency(study, &mut out)?;
    if study.robust.is_some() {
        robustness(study, &mut out)?;
    }
    Ok(out)
}

/// One time-response panel: its title, its axis, whether the signal is a held command
/// (drawn as steps in the window), and its samples.
struct TimeSignal {
    title: &'static str,
    axis: &'static str,
    command: bool,
    values: Vec<f64>,
}

/// The sample times (s) and the time signals of a case.
type Timed<'a> = (&'a [f64], Vec<TimeSignal>);

/// The sample times and the time signals of a case: the quarter car's `ÿs`, travel, tire
/// force and command; the half car's heave and pitch accelerations and, front and
/// rear, its travels, tire forces and commands.
fn time_signals(c: &Case, kt: f64) -> Timed<'_> {
    let signal = |title, axis, command, values| TimeSignal {
        title,
        axis,
        command,
        values,
    };
    match &c.run {
        CaseRun::Quarter(r) => {
            let tr = &r.trace;
            let n = tr.len();
            (
                &tr.t,
                vec![
                    signal(
                        "sprung mass acceleration ÿs",
                        "ÿs (m/s²)",
                        false,
                        tr.ys_ddot.clone(),
                    ),
                    signal(
                        "suspension travel ys − yus",
                        "ys − yus (mm)",
                        false,
                        (0..n).map(|k| 1e3 * (tr.ys[k] - tr.yus[k])).collect(),
                    ),
                    signal(
                        "dynamic tire force kt·(yus − y0)",
                        "tire force (N)",
                        false,
                        (0..n).map(|k| kt * (tr.yus[k] - tr.y0[k])).collect(),
                    ),
                    signal("command ū", "ū (N)", true, tr.u.clone()),
                ],
            )
        }
        CaseRun::Half { run, .. } => {
            let tr = &run.trace;
            let mm = |v: &[f64]| v.iter().map(|x| 1e3 * x).collect();
            (
                &tr.t,
                vec![
                    signal("heave acceleration z̈", "z̈ (m/s²)", false, tr.y[0].clone()),
                    signal("pitch acceleration θ̈", "θ̈ (rad/s²)", false, tr.y[1].clone()),
                    signal(
                        "suspension travel, front",
                        "travel (mm)",
                        false,
                        mm(&tr.y[2]),
                    ),
                    signal(
                        "suspension travel, rear",
                        "travel (mm)",
                        false,
                        mm(&tr.y[3]),
                    ),
                    signal(
                        "dynamic tire force, front",
                        "tire force (N)",
                        false,
                        tr.y[4].clone(),
                    ),
                    signal(
                        "dynamic tire force, rear",
                        "tire force (N)",
                        false,
                        tr.y[5].clone(),
                    ),
                    signal("command ū, front", "ū (N)", true, tr.u[0].clone()),
                    signal("command ū, rear", "ū (N)", true, tr.u[1].clone()),
                ],
            )
        }
    }
}

/// The tire stiffness of the quarter car's tire-force signal (unused for the half car,
/// whose tire forces are output rows).
fn tire_stiffness(study: &Study) -> f64 {
    study.scenario.vehicle().tire_stiffness
}

/// The window around the largest body acceleration (`|ÿs|`, or the half car's `|z̈|`) of
/// the first case (1 s, or the run).
pub fn event_window(study: &Study) -> (f64, f64) {
    let d = study.scenario.duration();
    let w = 1.0f64.min(d);
    let (t, signals) = time_signals(&study.cases[0], tire_stiffness(study));
    let acc = &signals[0].values;
    let k = (0..t.len())
        .max_by(|a, b| acc[*a].abs().total_cmp(&acc[*b].abs()))
        .unwrap_or(0);
    let lo = (t[k] - 0.25 * w).clamp(0.0, d - w);
    (lo, lo + w)
}

fn time_panels(study: &Study, window: Option<(f64, f64)>) -> Vec<Panel> {
    let kt = tire_stiffness(study);
    let (a, b) = window.unwrap_or((0.0, study.scenario.duration()));
    let cases: Vec<(&Case, Timed)> = study
        .cases
        .iter()
        .map(|c| (c, time_signals(c, kt)))
        .collect();
    let panels = cases.first().map_or(0, |(_, (_, s))| s.len());
    (0..panels)
        .map(|i| {
            let first = &cases[0].1 .1[i];
            let series = cases
                .iter()
                .map(|(c, (t, signals))| {
                    let sig = &signals[i];
                    let p: Vec<(f64, f64)> = (0..t.len())
                        .filter(|&k| t[k] >= a - 1e-12 && t[k] <= b + 1e-12)
                        .map(|k| (t[k], sig.values[k]))
                        .collect();
                    let s = Series::line(&c.label(), color_of(study, c), p)
                        .width(if window.is_some() { 1.5 } else { 1.0 });
                    if sig.command && window.is_some() {
                        s.styled(Style::Steps)
                    } else {
                        s
                    }
                })
                .collect();
            Panel::xy(
                first.title,
                Axis::new("t (s)").range(a, b),
                Axis::new(first.axis),
                series,
            )
        })
        .collect()
}

/// The time responses overlaid: the whole run, and a window around the largest body
/// acceleration.
fn time_responses(study: &Study, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let panels = time_panels(study, None);
    let height = 380 * panels.len().div_ceil(2) as u32;
    let r = Plot::grid((WIDE, height), 2, panels)
        .shared_legend()
        .render("time-responses")?;
    fig(
        out,
        "time-responses.svg",
        format!(
            "The time responses of every case over the whole run ({} s at `Ts = {} s`; each line reduced to the extremes of every pixel column, no sample skipped).{}",
            study.scenario.duration(),
            study.scenario.sample_time(),
            with_notes(&r)
        ),
        r,
    );
    let w = event_window(study);
    let r = Plot::grid((WIDE, height), 2, time_panels(study, Some(w)))
        .shared_legend()
        .render("time-window")?;
    fig(
        out,
        "time-window.svg",
        format!(
            "The same over {}–{} s, around the largest body acceleration of {} (every sample; the command, held for one sample time, as steps).{}",
            sig(w.0, 3),
            sig(w.1, 3),
            study.cases[0].label(),
            with_notes(&r)
        ),
        r,
    );
    Ok(())
}

/// The headline indicators as bars.
fn indicator_bars(study: &Study, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let half = study.scenario.half_car().is_some();
    let (body, effort) = if half {
        (
            ("ride comfort: RCI = rms(z̈)", "RCI (m/s²)", "rci", 1.0),
            ("pitch: rms(θ̈)", "pitch_rci (rad/s²)", "pitch_rci", 1.0),
        )
    } else {
        (
            ("ride comfort: RCI = rms(ÿs)", "RCI (m/s²)", "rci", 1.0),
            ("effort: max |ū|", "max |ū| (N)", "max_abs_u", 1.0),
        )
    };
    let travel = if half {
        "rattle space: max |zbi − zi|"
    } else {
        "rattle space: max |ys − yus|"
    };
    let groups = [
        body,
        (
            "ISO 2631-1: aw = rms(Wk ÿs)",
            "aw_rms (m/s²)",
            "aw_rms",
            1.0,
        ),
        ("road holding: RHI = rms(tire force)", "RHI (N)", "rhi", 1.0),
        ("chattering: CI = rms(u̇)", "CI (N/s)", "ci", 1.0),
        (travel, "travel (mm)", "max_suspension_travel", 1e3),
        effort,
    ];
    let mut logs = Vec::new();
    let panels: Vec<Panel> = groups
        .iter()
        .map(|(title, unit, key, scale)| {
            let values: Vec<f64> = study
                .cases
                .iter()
                .map(|c| scale * c.run.get(key).unwrap_or(f64::NAN))
                .collect();
            if plot::bars_log(&values) {
                logs.push(unit.split(' ').next().unwrap_or(unit).to_string());
            }
            Panel::bars(
                title,
                Axis::new(unit).auto(),
                study
                    .cases
                    .iter()
                    .zip(&values)
                    .map(|(c, v)| Bar::new(&c.label(), color_of(study, c), *v, sig(*v, 3)))
                    .collect(),
            )
        })
        .collect();
    let rows = 3;
    let r = Plot::grid((WIDE, 330 * rows), 2, panels).render("indicators")?;
    let log_text = if logs.is_empty() {
        String::new()
    } else {
        format!(
            " {} on a logarithmic axis (values spanning more than a factor {}); a zero is written without a bar.",
            and_list(&logs),
            plot::BAR_LOG_RATIO
        )
    };
    fig(
        out,
        "indicators.svg",
        format!(
            "The headline indicators of every case (docs/model.md {}), each bar labelled with its value.{log_text}",
            if half { "§10, §14" } else { "§5, §10" }
        ),
        r,
    );
    Ok(())
}

/// The tuned fronts in one objective space, and their hypervolumes.
fn fronts(study: &Study, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let f = study.fronts.as_ref().expect("fronts");
    let m = f.objectives.len();
    if m >= 2 {
        let clouds: Vec<Cloud> = study
            .tunings
            .iter()
            .map(|t| Cloud {
                label: format!("{} front", t.label()),
                color: tuning_color(study, t, true),
                points: t.result.pareto_objectives(),
            })
            .collect();
        let mut marks: Vec<Mark> = Vec::new();
        for t in &study.tunings {
            let untuned = study.case(&t.case);
            if let Some(c) = untuned {
                marks.push(Mark {
                    label: format!("{}, scenario gains", c.label()),
                    color: tuning_color(study, t, false),
                    point: t.problem.objectives_of(&c.run.indicators()),
                    cross: true,
                });
            }
        }
        let sm = ScatterMatrix {
            size: if m > 3 { 1100 } else { 800 },
            title: "The tuned fronts in one objective space".into(),
            names: f
                .objectives
                .iter()
                .map(|o| objective_name(study.scenario.half_car().is_some(), o))
                .collect(),
            clouds,
            marks,
        };
        fig(
            out,
            "fronts.svg",
            format!(
                "The final non-dominated sets of the {} tunings in their {m} common objectives ({}), pairwise (an axis is logarithmic where its values span more than a decade); a cross is the controller with its scenario gains, evaluated on the same objectives. Who dominates whom is in the coverage table.",
                study.tunings.len(),
                and_list(&f.objectives)
            ),
            sm.render("fronts")?,
        );
    }
    let bars: Vec<Bar> = study
        .tunings
        .iter()
        .map(|t| {
            Bar::new(
                &format!("{} (tuned)", t.label()),
                tuning_color(study, t, true),
                t.hypervolume,
                sig(t.hypervolume, 4),
            )
        })
        .collect();
    let r = Plot::row(
        (WIDE, 380),
        vec![(
            Panel::bars(
                "hypervolume of each final front, one normalisation for all",
                Axis::new("hypervolume"),
                bars,
            ),
            1,
        )],
    )
    .render("hypervolume")?;
    fig(
        out,
        "hypervolume.svg",
        format!(
            "The hypervolume of each tuned front with the objectives of all fronts normalised alike (by the ideal and nadir of their union; reference point {} in each of the {m} objectives; the largest possible value is {}): larger is better, and the values compare across controllers.",
            ridelab_moga::HvNormalization::REFERENCE,
            sig(ridelab_moga::HvNormalization::REFERENCE.powi(m as i32), 4)
        ),
        r,
    );
    Ok(())
}

/// The frequency responses (docs/model.md §13).
fn frequency(study: &Study, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    const QUARTER: [(&str, &str, &str); 4] = [
        ("body transmissibility |ys/y0|", "|ys/y0| (–)", "ys"),
        ("body acceleration |ÿs/y0|", "|ÿs/y0| (1/s²)", "ys_ddot"),
        (
            "suspension travel |(ys − yus)/y0|",
            "|(ys − yus)/y0| (–)",
            "suspension_travel",
        ),
        (
            "dynamic tire force |kt(yus − y0)/y0|",
            "tire force/y0 (N/m)",
            "tire_force",
        ),
    ];
    const HALF: [(&str, &str, &str); 6] = [
        ("heave acceleration |z̈/yf|", "|z̈/yf| (1/s²)", "z_ddot"),
        (
            "pitch acceleration |θ̈/yf|",
            "|θ̈/yf| (rad/(s²·m))",
            "theta_ddot",
        ),
        (
            "suspension travel, front |(zbf − zf)/yf|",
            "(–)",
            "travel_front",
        ),
        (
            "suspension travel, rear |(zbr − zr)/yf|",
            "(–)",
            "travel_rear",
        ),
        (
            "tire force, front |ktf(zf − yf)/yf|",
            "(N/m)",
            "tire_force_front",
        ),
        (
            "tire force, rear |ktr(zr − yr)/yf|",
            "(N/m)",
            "tire_force_rear",
        ),
    ];
    let half = study.scenario.half_car().is_some();
    let chosen: &[(&str, &str, &str)] = if half { &HALF } else { &QUARTER };
    let panels: Vec<Panel> = chosen
        .iter()
        .map(|(title, desc, name)| {
            let series = study
                .cases
                .iter()
                .map(|c| {
                    let j = c.response.signal(name);
                    let p = c
                        .response
                        .frequencies
                        .iter()
                        .zip(&c.response.gains)
                        .map(|(f, g)| (*f, j.map_or(f64::NAN, |j| g[j])))
                        .collect();
                    Series::line(&c.label(), color_of(study, c), p)
                        .styled(Style::LinePoints(2.5))
                        .width(1.5)
                })
                .collect();
            Panel::xy(
                title,
                Axis::new("f (Hz)").log(),
                Axis::new(desc).log(),
                series,
            )
        })
        .collect();
    let height = 400 * panels.len().div_ceil(2) as u32;
    let r = Plot::grid((WIDE, height), 2, panels)
        .shared_legend()
        .render("frequency")?;
    let fs = study.scenario.frequency();
    fig(
        out,
        "frequency.svg",
        format!(
            "Frequency responses (docs/model.md §13): the first-harmonic gain from a sine road of amplitude {} mm to each signal, at {} frequencies from {} to {} Hz, log–log; the disturbance {}.{}",
            fs.amplitude() * 1e3,
            fs.frequencies().len(),
            fs.frequencies()[0],
            fs.frequencies()[fs.frequencies().len() - 1],
            if fs.keep_disturbance() { "kept" } else { "off" },
            with_notes(&r)
        ),
        r,
    );
    Ok(())
}

/// The robustness study: median and 5th–95th percentiles of each case.
fn robustness(study: &Study, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let r = study.robust.as_ref().expect("robust");
    let panels: Vec<Panel> = ROBUST_INDICATORS
        .iter()
        .map(|name| {
            let (title, unit, scale) = match *name {
                "rci" => ("RCI", "RCI (m/s²)", 1.0),
                "aw_rms" => ("aw_rms", "aw_rms (m/s²)", 1.0),
                "rhi" => ("RHI", "RHI (N)", 1.0),
                "ci" => ("CI", "CI (N/s)", 1.0),
                "max_suspension_travel" => ("max |ys − yus|", "travel (mm)", 1e3),
                other => (other, other, 1.0),
            };
            let bars = study
                .cases
                .iter()
                .enumerate()
                .map(|(c, case)| {
                    let s = ridelab_stats::Summary::of(&r.column(c, name));
                    Bar::new(
                        &case.label(),
                        color_of(study, case),
                        scale * s.p50,
                        sig(scale * s.p50, 3),
                    )
                    .whisker(scale * s.p5, scale * s.p95)
                })
                .collect();
            Panel::bars(title, Axis::new(unit).auto(), bars)
        })
        .collect();
    let rows = ROBUST_INDICATORS.len().div_ceil(2) as u32;
    let rendered = Plot::grid((WIDE, 330 * rows), 2, panels).render("robustness")?;
    fig(
        out,
        "robustness.svg",
        format!(
            "Every case on the same {} plants drawn from `[uncertainty]` ({}): the bar is the median, the whisker the 5th to 95th percentile (type 7), over the runs that did not diverge.",
            r.values.len(),
            and_list(&r.parameters.iter().map(|p| format!("`{}`", p.0)).collect::<Vec<_>>())
        ),
        rendered,
    );
    Ok(())
}
