//! The report's figures, built from a [`Study`] (drawing in [`super::plots`]).

use super::plots::{self, Axis, BarGroup, LegendAt, Mark, Panel, Series, Style};
use super::text::{disturbance_text, road_text};
use super::{indicator, Figure};
use crate::reproduce::{
    controller_label, gains_text, normalise, sig, Case, SamplingRow, Study, PAPER_CI_REDUCTION,
    SAMPLE_TIMES,
};
use crate::scenario::{ControllerKind, ControllerSpec};
use crate::Scenario;
use ridelab_model::Road;

/// The 50 ms window where chattering shows (s).
const CHATTER: (f64, f64) = (3.0, 3.05);

/// What the figures share.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    study: &'a Study,
    s: &'a Scenario,
    chatter: (f64, f64),
    /// The response to the bump.
    bump: (f64, f64),
    /// The bump itself.
    road: (f64, f64),
    ts: f64,
    kt: f64,
}

/// Add a figure.
fn fig(out: &mut Vec<Figure>, name: &str, caption: String, svg: String) {
    out.push(Figure {
        name: name.into(),
        caption,
        svg,
    });
}

/// Every figure of the report, in the order they are drawn.
pub fn all(study: &Study) -> anyhow::Result<Vec<Figure>> {
    let s = &study.scenario;
    let bump = bump_window(s);
    let road = match s.road() {
        Road::Bump(b) => {
            let (_, start, length) = b.params();
            (
                (start - 0.05).max(0.0),
                (start + length + 0.05).min(s.duration()),
            )
        }
        _ => bump,
    };
    let c = Ctx {
        study,
        s,
        chatter: CHATTER,
        bump,
        road,
        ts: s.sample_time(),
        kt: s.vehicle().tire_stiffness,
    };
    let mut out = Vec::new();
    for part in [
        road_disturbance,
        time_responses,
        indicator_bars,
        sliding_variable,
        tuned_vs_paper,
        pareto_fronts,
        pareto_gains,
        convergence,
        sampling,
    ] {
        part(&c, &mut out)?;
    }
    Ok(out)
}

/// Fig. 3: the road and the disturbance.
fn road_disturbance(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, s, road, .. } = *c;
    let c = study.case("passive");
    let t = &c.run.trace.t;
    let y0: Vec<f64> = c.run.trace.y0.iter().map(|v| v * 1e3).collect();
    let road_full = Panel::new(
        "(a) road height y0",
        Axis::new("t (s)").range(0.0, s.duration()),
        Axis::new("y0 (mm)"),
        vec![Series::line(
            "",
            plots::INK,
            plots::envelope(t, &y0, 0.0, s.duration(), 700),
        )],
    )
    .shade(road.0, road.1)
    .legend(None);
    let road_zoom = Panel::new(
        "(a) the bump, every sample",
        Axis::new("t (s)").range(road.0, road.1),
        Axis::new("y0 (mm)"),
        vec![Series::line(
            "",
            plots::INK,
            plots::window(t, &y0, road.0, road.1),
        )],
    )
    .legend(None);
    let dist = Panel::new(
        "(b) disturbance force d added to ū",
        Axis::new("t (s)").range(0.0, s.duration()),
        Axis::new("d (N)"),
        vec![Series::line(
            "",
            plots::PURPLE,
            plots::envelope(t, &c.run.trace.d, 0.0, s.duration(), 700),
        )],
    )
    .legend(None);
    fig(
        out,
        "fig3-road-disturbance.svg",
        format!(
            "Fig. 3 remade — road input and disturbance: {} and `d(t) = {}` (docs/model.md §1–§2; the paper gives neither numerically).",
            road_text(s),
            disturbance_text(s)
        ),
        plots::row((1150, 360), None, &[(road_full, 38), (road_zoom, 24), (dist, 38)])?,
    );
    Ok(())
}

/// Figs. 4–8: the time responses with the paper's gains.
fn time_responses(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx {
        study,
        s,
        chatter,
        bump,
        ts,
        kt,
        ..
    } = *c;
    let paper_gains = "Passive, SMC (k = 0.55) and HOSMC (k1 = 1.43, k2 = 9.69): the paper's gains; a shaded band on the left is the window on the right.";
    let controlled = ["smc-paper", "hosmc-paper"];
    let chatter_ids = ["smc-paper", "passive", "hosmc-paper"];
    let bump_ids = ["passive", "hosmc-paper", "smc-paper"];
    let ms = s.vehicle().sprung_mass;
    let max_abs_ys = |id: &str| ridelab_sim::indicators::max_abs(&study.case(id).run.trace.ys);
    let figs: [(&str, &str, &str, Signal, Zoom, String); 5] = [
        (
            "fig4-sprung-displacement.svg",
            "Fig. 4 — sprung mass displacement ys",
            "ys (mm)",
            &|tr, k| tr.ys[k] * 1e3,
            Zoom { window: (0.0, s.duration()), title: "SMC and HOSMC only, in µm", ids: &controlled, scale: 1e3, y_desc: "ys (µm)", style: Style::Line, smc_dashed: false },
            format!(
                "Fig. 4 remade — sprung mass (body) displacement `ys`. SMC holds the body within {} µm of the reference `x1r = 0` and HOSMC within {} µm, while the passive body swings by up to {} mm; right: the controlled cars alone, at a 1000 times finer scale.",
                sig(max_abs_ys("smc-paper") * 1e6, 3),
                sig(max_abs_ys("hosmc-paper") * 1e6, 3),
                sig(max_abs_ys("passive") * 1e3, 3)
            ),
        ),
        (
            "fig5-sprung-acceleration.svg",
            "Fig. 5 — sprung mass acceleration ÿs",
            "ÿs (m/s²)",
            &|tr, k| tr.ys_ddot[k],
            Zoom { window: chatter, title: "zoom: 50 ms, every sample", ids: &chatter_ids, scale: 1.0, y_desc: "ÿs (m/s²)", style: Style::LinePoints(2), smc_dashed: false },
            format!("Fig. 5 remade — sprung mass acceleration `ÿs` (the ride-comfort signal; RCI is its RMS); right: {}–{} s, every sample (dots), where SMC's switching shows as a ±`k` square wave.", chatter.0, chatter.1),
        ),
        (
            "fig6-suspension-travel.svg",
            "Fig. 6 — suspension travel ys − yus",
            "ys − yus (mm)",
            &|tr, k| (tr.ys[k] - tr.yus[k]) * 1e3,
            Zoom { window: bump, title: "zoom: the bump (SMC dashed)", ids: &bump_ids, scale: 1.0, y_desc: "ys − yus (mm)", style: Style::Line, smc_dashed: true },
            "Fig. 6 remade — suspension travel (rattle space used) `ys − yus`; with the body held still it is the wheel's motion, nearly the same for SMC and HOSMC (SMC dashed on the right).".to_string(),
        ),
        (
            "fig7-tire-force.svg",
            "Fig. 7 — dynamic tire force kt·(yus − y0)",
            "tire force (N)",
            &move |tr, k| kt * (tr.yus[k] - tr.y0[k]),
            Zoom { window: bump, title: "zoom: the bump (SMC dashed)", ids: &bump_ids, scale: 1.0, y_desc: "tire force (N)", style: Style::Line, smc_dashed: true },
            format!("Fig. 7 remade — dynamic tire force `kt·(yus − y0)` (road holding; RHI is its RMS); the tire deflection is this force divided by `kt = {kt} N/m`, the static load is `(ms + mus)·g = {} N`.", sig((s.vehicle().sprung_mass + s.vehicle().unsprung_mass) * 9.80665, 4)),
        ),
        (
            "fig8-control-force.svg",
            "Fig. 8 — control force ū",
            "ū (N)",
            &|tr, k| tr.u[k],
            Zoom { window: chatter, title: "zoom: 50 ms, zero-order hold", ids: &chatter_ids, scale: 1.0, y_desc: "ū (N)", style: Style::Steps, smc_dashed: false },
            format!("Fig. 8 remade — the controller's command `ū` (without the disturbance), held for `Ts = {ts} s`; right: {}–{} s as the actuator sees it: SMC's command jumps by `2·ms·k = {} N` from one sample to the next, HOSMC's moves smoothly.", chatter.0, chatter.1, sig(2.0 * ms * gain(&study.smc.paper, "k"), 3)),
        ),
    ];
    for (name, title, y_desc, f, zoom, caption) in figs {
        let svg = time_figure(study, title, y_desc, f, &zoom)?;
        fig(out, name, format!("{caption} {paper_gains}"), svg);
    }
    Ok(())
}

/// Fig. 9: the indicators as grouped bars.
fn indicator_bars(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, .. } = *c;
    let ids = [
        "passive",
        "smc-paper",
        "hosmc-paper",
        "smc-tuned",
        "hosmc-tuned",
    ];
    let cats: Vec<(String, plots::RGBColor)> = ids
        .iter()
        .map(|id| {
            let c = study.case(id);
            (c.label(), color_of(c))
        })
        .collect();
    let groups: Vec<BarGroup> = [
        ("RCI — ride comfort, rms(ÿs)", "m/s²", "rci"),
        ("RHI — road holding, rms(tire force)", "N", "rhi"),
        ("CEI — control effort, rms(ū)", "N", "cei"),
        ("CI — chattering, rms(u̇)", "N/s", "ci"),
    ]
    .iter()
    .map(|(title, unit, key)| BarGroup {
        title: title.to_string(),
        unit: unit.to_string(),
        values: ids
            .iter()
            .map(|id| indicator(&study.case(id).run.indicators, key))
            .collect(),
    })
    .collect();
    fig(
        out,
        "fig9-indicators.svg",
        "Fig. 9 remade — the four performance indicators (eqs. 43–46) of the passive car and of SMC and HOSMC with the paper's and with the tuned gains; each bar is labelled with its value.".into(),
        plots::bars((1150, 720), "Performance indicators", &cats, &groups, 2, |v| sig(v, 3))?,
    );
    Ok(())
}

/// The sliding variable σ of SMC and HOSMC.
fn sliding_variable(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, s, ts, .. } = *c;
    let ids = ["smc-paper", "hosmc-paper"];
    let mut lin = Vec::new();
    let mut log = Vec::new();
    for id in ids {
        let c = study.case(id);
        let t = &c.run.trace.t;
        let sigma: Vec<f64> = c.run.trace.sigma.iter().map(|v| v * 1e3).collect();
        lin.push(
            Series::line(
                &c.label(),
                color_of(c),
                plots::envelope(t, &sigma, 0.0, s.duration(), 700),
            )
            .width(1),
        );
        let abs: Vec<(f64, f64)> = t
            .iter()
            .zip(&c.run.trace.sigma)
            .filter(|(_, v)| **v != 0.0)
            .map(|(t, v)| (*t, v.abs()))
            .collect();
        let (tx, ay): (Vec<f64>, Vec<f64>) = abs.into_iter().unzip();
        log.push(
            Series::line(
                &c.label(),
                color_of(c),
                plots::envelope(&tx, &ay, 0.0, s.duration(), 700),
            )
            .width(1),
        );
    }
    let a = Panel::new(
        "sliding variable σ = α(x1r − ys) + (ẋ1r − ẏs)",
        Axis::new("t (s)").range(0.0, s.duration()),
        Axis::new("σ (mm/s)"),
        lin,
    );
    let b = Panel::new(
        "|σ| on a log scale",
        Axis::new("t (s)").range(0.0, s.duration()),
        Axis::new("|σ| (m/s)").log(),
        log,
    )
    .legend(Some(LegendAt::LowerRight));
    fig(
        out,
        "sliding-variable.svg",
        {
            let (rs, rh) = (
                sigma_rms(study.case("smc-paper"), 2.5),
                sigma_rms(study.case("hosmc-paper"), 2.5),
            );
            format!(
                "The sliding variable σ (eq. 12) with the paper's gains, at `Ts = {ts} s`. After the bump (t ≥ 2.5 s) its RMS is {} mm/s for SMC and {} mm/s for HOSMC ({} times smaller): the discontinuous SMC can only keep σ within the band one sample's switching allows, the super-twisting HOSMC, whose command is continuous in σ, holds it closer.",
                sig(rs * 1e3, 3),
                sig(rh * 1e3, 3),
                sig(rs / rh, 2)
            )
        },
        plots::row((1150, 400), None, &[(a, 50), (b, 50)])?,
    );
    Ok(())
}

/// The tuned gains against the paper's.
fn tuned_vs_paper(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, chatter, .. } = *c;
    let mut panels = Vec::new();
    for (kind, ids) in [
        (ControllerKind::Smc, ["smc-paper", "smc-tuned"]),
        (ControllerKind::Hosmc, ["hosmc-paper", "hosmc-tuned"]),
    ] {
        let accel: Signal = &|tr, k| tr.ys_ddot[k];
        let command: Signal = &|tr, k| tr.u[k];
        for (what, desc, f, window) in [
            ("ÿs over the first 3 s", "ÿs (m/s²)", accel, (0.0, 3.0)),
            ("ū, 50 ms, zero-order hold", "ū (N)", command, chatter),
        ] {
            let series = ids
                .iter()
                .map(|id| {
                    let c = study.case(id);
                    let y = signal(c, f);
                    let (pts, style) = if window == chatter {
                        (
                            plots::window(&c.run.trace.t, &y, window.0, window.1),
                            Style::Steps,
                        )
                    } else {
                        (
                            plots::envelope(&c.run.trace.t, &y, window.0, window.1, 500),
                            Style::Line,
                        )
                    };
                    Series::line(
                        &format!("{} — {}", c.label(), gains_text(&c.run.controller)),
                        color_of(c),
                        pts,
                    )
                    .styled(style)
                    .width(if window == chatter { 2 } else { 1 })
                })
                .collect();
            panels.push(Panel::new(
                &format!("{}: {what}", controller_label(kind)),
                Axis::new("t (s)").range(window.0, window.1),
                Axis::new(desc),
                series,
            ));
        }
    }
    fig(
        out,
        "tuned-vs-paper.svg",
        format!("The tuned gains against the paper's: sprung acceleration over the first 3 s (bump at 1 s) and the command over {}–{} s, for SMC (top) and HOSMC (bottom). The band of SMC's acceleration is its switching, `±k`.", chatter.0, chatter.1),
        plots::grid((1150, 760), None, 2, &panels)?,
    );
    Ok(())
}

/// The two fronts as scatter matrices of ψ1…ψ5.
fn pareto_fronts(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, .. } = *c;
    for t in [&study.smc, &study.hosmc] {
        let names: Vec<String> = [
            "ψ1 = Σ|x1r − ys| (m)",
            "ψ2 = rms(u̇) (N/s)",
            "ψ3 = sign changes of ÿs",
            "ψ4 (N)",
            "ψ5 (m/s²)",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let pts: Vec<Vec<f64>> = t
            .result
            .pareto
            .iter()
            .map(|m| m.objectives.clone())
            .collect();
        let (color, mark) = match t.kind {
            ControllerKind::Smc => (plots::SMC_TUNED, plots::SMC),
            ControllerKind::Hosmc => (plots::HOSMC_TUNED, plots::HOSMC),
            ControllerKind::Passive | ControllerKind::Skyhook | ControllerKind::Lqr => {
                (plots::INK, plots::INK)
            }
        };
        let marks = vec![
            Mark {
                label: format!("compromise: {}", gains_text(&t.tuned)),
                color: plots::INK,
                point: t.result.pareto[t.compromise].objectives.clone(),
                cross: false,
            },
            Mark {
                label: format!("paper: {}", gains_text(&t.paper)),
                color: mark,
                point: t.paper_objectives.clone(),
                cross: true,
            },
        ];
        let label = controller_label(t.kind);
        fig(
        out,
            &format!("pareto-{}.svg", t.kind.name()),
            format!(
                "The final non-dominated set of the {label} tuning ({} members) in the five objectives (eqs. 38–42), pairwise (an axis is logarithmic where its values span more than a decade); the circle is the compromise (docs/model.md §6), the cross the paper's gains evaluated on the same scenario{}.",
                t.result.pareto.len(),
                if t.paper_dominated_by > 0 {
                    format!(" (dominated by {} of the members)", t.paper_dominated_by)
                } else {
                    " (not dominated by any member)".into()
                }
            ),
            plots::scatter_matrix(1000, &format!("{label}: Pareto front of ψ1…ψ5"), &names, &pts, color, &marks)?,
        );
    }
    Ok(())
}

/// The fronts in gain space.
fn pareto_gains(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, .. } = *c;
    let smc = &study.smc;
    let front = smc.result.pareto_objectives();
    let norm: Vec<Vec<f64>> = front.iter().map(|f| normalise(&front, f)).collect();
    let obj_colors = [
        plots::SMC,
        plots::HOSMC,
        plots::HOSMC_TUNED,
        plots::SMC_TUNED,
        plots::PURPLE,
    ];
    let mut series: Vec<Series> = (0..5)
        .map(|j| {
            let mut p: Vec<(f64, f64)> = smc
                .result
                .pareto
                .iter()
                .zip(&norm)
                .map(|(m, f)| (m.x[0], f[j]))
                .collect();
            p.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series::line(&format!("ψ{}", j + 1), obj_colors[j], p).styled(Style::LinePoints(2))
        })
        .collect();
    let ck = gain(&smc.tuned, "k");
    series.push(
        Series::line(
            &format!("compromise k = {}", sig(ck, 3)),
            plots::INK,
            vec![(ck, -0.05), (ck, 1.05)],
        )
        .styled(Style::Dashed),
    );
    let left = Panel::new(
        "SMC: objectives along the front, normalised to [0, 1]",
        Axis::new("k (m/s²)"),
        Axis::new("normalised ψ").range(-0.08, 1.75),
        series,
    )
    .legend(Some(LegendAt::UpperRight));
    let h = &study.hosmc;
    let cloud: Vec<(f64, f64)> = h.result.pareto.iter().map(|m| (m.x[0], m.x[1])).collect();
    let c = &h.result.pareto[h.compromise].x;
    let right = Panel::new(
        "HOSMC: the front's gains (k1, k2)",
        Axis::new("k1 (m^½/s^1.5)"),
        Axis::new("k2 (m/s³)"),
        vec![
            Series::line("front member", plots::HOSMC_TUNED, cloud).styled(Style::Points(3)),
            Series::line(
                &format!("compromise {}", gains_text(&h.tuned)),
                plots::INK,
                vec![(c[0], c[1])],
            )
            .styled(Style::Points(7)),
            Series::line(
                "paper k1 = 1.43, k2 = 9.69",
                plots::HOSMC,
                vec![(gain(&h.paper, "k1"), gain(&h.paper, "k2"))],
            )
            .styled(Style::Points(7)),
        ],
    );
    fig(
        out,
        "pareto-gains.svg",
        "Where the fronts lie in gain space. Left: SMC's one gain `k` against each objective, normalised by the front's own range (the compromise minimises the distance to the all-zero point). Right: the HOSMC front's `(k1, k2)` with the compromise and the paper's gains.".into(),
        plots::row((1150, 430), None, &[(left, 50), (right, 50)])?,
    );
    Ok(())
}

/// The hypervolume history of both tunings.
fn convergence(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, .. } = *c;
    let series: Vec<Series> = [
        (&study.smc, plots::SMC_TUNED),
        (&study.hosmc, plots::HOSMC_TUNED),
    ]
    .iter()
    .map(|(t, color)| {
        Series::line(
            controller_label(t.kind),
            *color,
            t.result
                .history
                .iter()
                .filter_map(|r| r.hypervolume.map(|h| (r.generation as f64, h)))
                .collect(),
        )
    })
    .collect();
    let b = study.settings.budget;
    fig(
        out,
        "convergence.svg",
        format!("Convergence of the two tunings (NSGA-II, population {} × {} generations): the hypervolume of each generation's non-dominated set, in objectives normalised by the first generation's front (reference point 1.1 in each). A flat tail means more generations would not move the front.", b.population, b.generations),
        plots::row(
            (1150, 380),
            None,
            &[(
                Panel::new(
                    "hypervolume of the non-dominated set per generation",
                    Axis::new("generation").range(0.0, b.generations as f64),
                    Axis::new("hypervolume (normalised)"),
                    series,
                )
                .legend(Some(LegendAt::LowerRight)),
                1,
            )],
        )?,
    );
    Ok(())
}

/// The sampling study.
fn sampling(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, .. } = *c;
    {
        let rows = &study.sampling;
        let mk = |label: &str, color, f: &dyn Fn(&SamplingRow) -> f64| {
            Series::line(
                label,
                color,
                rows.iter().map(|r| (r.sample_time, f(r))).collect(),
            )
            .styled(Style::LinePoints(4))
        };
        let ci = Panel::new(
            "CI = rms(u̇) against the sample time",
            Axis::new("Ts (s)").log(),
            Axis::new("CI (N/s)").log(),
            vec![
                mk("SMC (paper)", plots::SMC, &|r| r.smc_paper.ci),
                mk("HOSMC (paper)", plots::HOSMC, &|r| r.hosmc_paper.ci),
                mk("SMC (tuned)", plots::SMC_TUNED, &|r| r.smc_tuned.ci),
                mk("HOSMC (tuned)", plots::HOSMC_TUNED, &|r| r.hosmc_tuned.ci),
            ],
        )
        .legend(Some(LegendAt::UpperRight));
        let lo = SAMPLE_TIMES[0] * 0.8;
        let hi = SAMPLE_TIMES[SAMPLE_TIMES.len() - 1] * 1.25;
        let red = Panel::new(
            "HOSMC's chattering reduction vs SMC, 1 − CI_HOSMC / CI_SMC",
            Axis::new("Ts (s)").log().range(lo, hi),
            Axis::new("reduction (%)"),
            vec![
                Series::line(
                    "paper's claim ≈ 64 %",
                    plots::INK,
                    vec![
                        (lo, 100.0 * PAPER_CI_REDUCTION),
                        (hi, 100.0 * PAPER_CI_REDUCTION),
                    ],
                )
                .styled(Style::Dashed),
                mk("paper gains", plots::HOSMC, &|r| {
                    100.0 * (1.0 - r.ratio_paper())
                }),
                mk("tuned gains", plots::HOSMC_TUNED, &|r| {
                    100.0 * (1.0 - r.ratio_tuned())
                }),
            ],
        )
        .legend(Some(LegendAt::LowerLeft));
        fig(
        out,
            "sampling-ci.svg",
            "The sampling study: CI of SMC and HOSMC for each sample time (log–log, left) and the reduction of CI by HOSMC relative to SMC (right), beside the paper's ≈ 64 %.".into(),
            plots::row((1150, 440), None, &[(ci, 50), (red, 50)])?,
        );
    }
    Ok(())
}

fn color_of(c: &Case) -> plots::RGBColor {
    match (c.run.controller.kind(), c.id.ends_with("tuned")) {
        (ControllerKind::Passive, _) => plots::PASSIVE,
        (ControllerKind::Smc, false) => plots::SMC,
        (ControllerKind::Hosmc, false) => plots::HOSMC,
        (ControllerKind::Smc, true) => plots::SMC_TUNED,
        (ControllerKind::Hosmc, true) => plots::HOSMC_TUNED,
        (ControllerKind::Skyhook | ControllerKind::Lqr, _) => plots::INK,
    }
}

/// A time signal of a case: `f(trace, k)` at every sample.
fn signal(c: &Case, f: impl Fn(&ridelab_sim::Trace, usize) -> f64) -> Vec<f64> {
    (0..c.run.trace.len()).map(|k| f(&c.run.trace, k)).collect()
}

/// A signal of a trace at sample `k`, in the unit shown.
type Signal<'a> = &'a dyn Fn(&ridelab_sim::Trace, usize) -> f64;

/// The right-hand panel of a time figure.
struct Zoom<'a> {
    /// Its time window (s).
    window: (f64, f64),
    title: &'a str,
    /// Cases shown, in drawing order (the last on top).
    ids: &'a [&'a str],
    /// Factor on the left panel's values, and the axis description that goes with it.
    scale: f64,
    y_desc: &'a str,
    /// How the samples are drawn.
    style: Style,
    /// Draw SMC dashed (where it lies on top of HOSMC).
    smc_dashed: bool,
}

/// A time figure: the passive car, SMC and HOSMC with the paper's gains over the whole
/// run (left) and a zoom (right).
fn time_figure(
    study: &Study,
    title: &str,
    y_desc: &str,
    f: Signal,
    z: &Zoom,
) -> anyhow::Result<String> {
    let duration = study.scenario.duration();
    let mut full = Vec::new();
    for id in ["smc-paper", "passive", "hosmc-paper"] {
        let c = study.case(id);
        let y = signal(c, f);
        let width = if c.run.controller.kind() == ControllerKind::Smc {
            1
        } else {
            2
        };
        full.push(
            Series::line(
                &c.label(),
                color_of(c),
                plots::envelope(&c.run.trace.t, &y, 0.0, duration, 700),
            )
            .width(width),
        );
    }
    let mut part = Vec::new();
    for id in z.ids {
        let c = study.case(id);
        let y: Vec<f64> = signal(c, f).iter().map(|v| v * z.scale).collect();
        let t = &c.run.trace.t;
        let samples = t
            .iter()
            .filter(|x| **x >= z.window.0 && **x <= z.window.1)
            .count();
        let points = if samples > 1500 {
            plots::envelope(t, &y, z.window.0, z.window.1, 450)
        } else {
            plots::window(t, &y, z.window.0, z.window.1)
        };
        let smc = c.run.controller.kind() == ControllerKind::Smc;
        let style = if smc && z.smc_dashed {
            Style::Dashed
        } else {
            z.style
        };
        part.push(Series::line(&c.label(), color_of(c), points).styled(style));
    }
    let mut left = Panel::new(
        title,
        Axis::new("t (s)").range(0.0, duration),
        Axis::new(y_desc),
        full,
    );
    if z.window != (0.0, duration) {
        left = left.shade(z.window.0, z.window.1);
    }
    let legend = if z.scale != 1.0 {
        Some(LegendAt::UpperRight)
    } else {
        None
    };
    let right = Panel::new(
        z.title,
        Axis::new("t (s)").range(z.window.0, z.window.1),
        Axis::new(z.y_desc),
        part,
    )
    .legend(legend);
    plots::row((1150, 400), None, &[(left, 64), (right, 36)])
}

/// RMS of `σ` over `t ≥ from` (m/s).
fn sigma_rms(c: &Case, from: f64) -> f64 {
    let v: Vec<f64> = c
        .run
        .trace
        .t
        .iter()
        .zip(&c.run.trace.sigma)
        .filter(|(t, _)| **t >= from)
        .map(|(_, s)| *s)
        .collect();
    ridelab_sim::indicators::rms(&v)
}

/// The zoom window around the road's event (the bump of the paper scenario).
fn bump_window(s: &crate::Scenario) -> (f64, f64) {
    match s.road() {
        Road::Bump(b) => {
            let (_, start, length) = b.params();
            (
                (start - 0.1).max(0.0),
                (start + length + 1.25).min(s.duration()),
            )
        }
        _ => (0.0, s.duration().min(2.0)),
    }
}

/// Parameter `name` of `spec` (a gain the study's controllers have; NaN otherwise).
fn gain(spec: &ControllerSpec, name: &str) -> f64 {
    spec.parameter(name).unwrap_or(f64::NAN)
}
