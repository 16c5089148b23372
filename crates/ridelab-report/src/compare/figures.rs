//! The figures of `ridelab compare`, each caption composed from what it draws.

use crate::format::and_list;
use crate::plot::{
    self, Axis, Bar, Cloud, Mark, Panel, Plot, Rendered, ScatterMatrix, Series, Style,
};

use super::text::{objective_name, ROBUST_INDICATORS};
use crate::common::{controller_color, indicator, sig, Color, Figure};
use ridelab_study::compare::{Case, Study};

/// Width of the figures (px).
const WIDE: u32 = 1150;

/// The colour of a case.
pub fn color_of(c: &Case) -> Color {
    controller_color(c.kind(), c.tuned)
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

/// A signal of a trace at sample `k`, in the unit shown.
type Signal = fn(&ridelab_sim::Trace, usize, f64) -> f64;

/// The four time signals: title, axis, value (the last argument is `kt`).
const SIGNALS: [(&str, &str, Signal); 4] = [
    ("sprung mass acceleration ÿs", "ÿs (m/s²)", |tr, k, _| {
        tr.ys_ddot[k]
    }),
    (
        "suspension travel ys − yus",
        "ys − yus (mm)",
        |tr, k, _| 1e3 * (tr.ys[k] - tr.yus[k]),
    ),
    (
        "dynamic tire force kt·(yus − y0)",
        "tire force (N)",
        |tr, k, kt| kt * (tr.yus[k] - tr.y0[k]),
    ),
    ("command ū", "ū (N)", |tr, k, _| tr.u[k]),
];

/// The window around the largest `|ÿs|` of the first case (1 s, or the run).
pub fn event_window(study: &Study) -> (f64, f64) {
    let d = study.scenario.duration();
    let w = 1.0f64.min(d);
    let c = &study.cases[0];
    let tr = &c.run.trace;
    let k = (0..tr.len())
        .max_by(|a, b| tr.ys_ddot[*a].abs().total_cmp(&tr.ys_ddot[*b].abs()))
        .unwrap_or(0);
    let lo = (tr.t[k] - 0.25 * w).clamp(0.0, d - w);
    (lo, lo + w)
}

fn time_panels(study: &Study, window: Option<(f64, f64)>) -> Vec<Panel> {
    let kt = study.scenario.vehicle().tire_stiffness;
    let (a, b) = window.unwrap_or((0.0, study.scenario.duration()));
    SIGNALS
        .iter()
        .map(|(title, desc, f)| {
            let series =
                study
                    .cases
                    .iter()
                    .map(|c| {
                        let tr = &c.run.trace;
                        let p: Vec<(f64, f64)> = (0..tr.len())
                            .filter(|&k| tr.t[k] >= a - 1e-12 && tr.t[k] <= b + 1e-12)
                            .map(|k| (tr.t[k], f(tr, k, kt)))
                            .collect();
                        let s = Series::line(&c.label(), color_of(c), p)
                            .width(if window.is_some() { 1.5 } else { 1.0 });
                        if *desc == "ū (N)" && window.is_some() {
                            s.styled(Style::Steps)
                        } else {
                            s
                        }
                    })
                    .collect();
            Panel::xy(
                title,
                Axis::new("t (s)").range(a, b),
                Axis::new(desc),
                series,
            )
        })
        .collect()
}

/// The time responses overlaid: the whole run, and a window around the largest body
/// acceleration.
fn time_responses(study: &Study, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let r = Plot::grid((WIDE, 760), 2, time_panels(study, None))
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
    let r = Plot::grid((WIDE, 760), 2, time_panels(study, Some(w)))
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
    let groups = [
        ("ride comfort: RCI = rms(ÿs)", "RCI (m/s²)", "rci", 1.0),
        (
            "ISO 2631-1: aw = rms(Wk ÿs)",
            "aw_rms (m/s²)",
            "aw_rms",
            1.0,
        ),
        ("road holding: RHI = rms(tire force)", "RHI (N)", "rhi", 1.0),
        ("chattering: CI = rms(u̇)", "CI (N/s)", "ci", 1.0),
        (
            "rattle space: max |ys − yus|",
            "travel (mm)",
            "max_suspension_travel",
            1e3,
        ),
        ("effort: max |ū|", "max |ū| (N)", "max_abs_u", 1.0),
    ];
    let mut logs = Vec::new();
    let panels: Vec<Panel> = groups
        .iter()
        .map(|(title, unit, key, scale)| {
            let values: Vec<f64> = study
                .cases
                .iter()
                .map(|c| scale * indicator(&c.run.indicators, key))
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
                    .map(|(c, v)| Bar::new(&c.label(), color_of(c), *v, sig(*v, 3)))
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
        format!("The headline indicators of every case (docs/model.md §5, §10), each bar labelled with its value.{log_text}"),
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
                label: format!("{} front", ridelab_study::labels::controller_label(t.kind)),
                color: controller_color(t.kind, true),
                points: t.result.pareto_objectives(),
            })
            .collect();
        let mut marks: Vec<Mark> = Vec::new();
        for t in &study.tunings {
            let untuned = study.case(t.kind.name());
            if let Some(c) = untuned {
                marks.push(Mark {
                    label: format!("{}, scenario gains", c.label()),
                    color: controller_color(t.kind, false),
                    point: t.problem.objectives_of(&c.run.indicators),
                    cross: true,
                });
            }
        }
        let sm = ScatterMatrix {
            size: if m > 3 { 1100 } else { 800 },
            title: "The tuned fronts in one objective space".into(),
            names: f.objectives.iter().map(|o| objective_name(o)).collect(),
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
                &format!(
                    "{} (tuned)",
                    ridelab_study::labels::controller_label(t.kind)
                ),
                controller_color(t.kind, true),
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
    let panels: Vec<Panel> = [
        ("body transmissibility |ys/y0|", "|ys/y0| (–)", 0),
        ("body acceleration |ÿs/y0|", "|ÿs/y0| (1/s²)", 1),
        (
            "suspension travel |(ys − yus)/y0|",
            "|(ys − yus)/y0| (–)",
            2,
        ),
        (
            "dynamic tire force |kt(yus − y0)/y0|",
            "tire force/y0 (N/m)",
            3,
        ),
    ]
    .iter()
    .map(|(title, desc, j)| {
        let series = study
            .cases
            .iter()
            .map(|c| {
                let p = c
                    .response
                    .frequencies
                    .iter()
                    .zip(&c.response.gains)
                    .map(|(f, g)| (*f, g[*j]))
                    .collect();
                Series::line(&c.label(), color_of(c), p)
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
    let r = Plot::grid((WIDE, 800), 2, panels)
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
                        color_of(case),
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
