//! The figures of `ridelab reproduce`, built from a [`Study`] on the report builder's
//! plots. Every caption is composed from what the figure draws: a band is mentioned only
//! where one is shaded, a line that the plot layer found hidden under another (and drew
//! dashed on top) is named, a logarithmic axis is said to be one.

use crate::plot::{
    self, Axis, Bar, Cloud, Mark, Panel, Plot, Rendered, ScatterMatrix, Series, Style,
};
use ridelab_model::Road;

use super::text::{disturbance_text, road_text};
use crate::common::{controller_color, gain_unit, indicator, Color, Figure, INK, PURPLE};
use ridelab_study::reproduce::{
    controller_label, gains_text, normalise, sig, Case, SamplingRow, Study, PAPER_CI_REDUCTION,
    SAMPLE_TIMES,
};
use ridelab_study::scenario::{ControllerKind, ControllerSpec};
use ridelab_study::Scenario;

/// The 50 ms window where chattering shows (s).
const CHATTER: (f64, f64) = (3.0, 3.05);

/// Width of the report's figures (px).
const WIDE: u32 = 1150;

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

/// A figure from a rendered plot and its caption.
fn fig(out: &mut Vec<Figure>, name: &str, caption: String, r: Rendered) {
    out.push(Figure {
        name: name.into(),
        caption,
        svg: r.svg,
    });
}

/// The id of a figure's SVG elements (unique on the page).
fn id(name: &str) -> String {
    name.trim_end_matches(".svg").to_string()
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
        rig,
    ] {
        part(&c, &mut out)?;
    }
    Ok(out)
}

/// The colour of a case.
pub fn color_of(c: &Case) -> Color {
    controller_color(c.run.controller.kind(), c.id.ends_with("tuned"))
}

/// Fig. 3: the road and the disturbance.
fn road_disturbance(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, s, road, .. } = *c;
    let c = study.case("passive");
    let t = &c.run.trace.t;
    let y0: Vec<(f64, f64)> = t
        .iter()
        .zip(&c.run.trace.y0)
        .map(|(t, v)| (*t, v * 1e3))
        .collect();
    let banded = road != (0.0, s.duration());
    let mut road_full = Panel::xy(
        "(a) road height y0",
        Axis::new("t (s)").range(0.0, s.duration()),
        Axis::new("y0 (mm)"),
        vec![Series::line("", INK, y0.clone())],
    );
    if banded {
        road_full = road_full.band(road.0, road.1);
    }
    let road_zoom = Panel::xy(
        &format!("(b) the bump, {}–{} s", road.0, road.1),
        Axis::new("t (s)").range(road.0, road.1),
        Axis::new("y0 (mm)"),
        vec![Series::line("", INK, window(&y0, road))],
    );
    let d: Vec<(f64, f64)> = t
        .iter()
        .copied()
        .zip(c.run.trace.d.iter().copied())
        .collect();
    let dist = Panel::xy(
        "(c) disturbance force d added to ū",
        Axis::new("t (s)").range(0.0, s.duration()),
        Axis::new("d (N)"),
        vec![Series::line("", PURPLE, d)],
    );
    let r = Plot::row(
        (WIDE, 360),
        vec![(road_full, 38), (road_zoom, 24), (dist, 38)],
    )
    .render(&id("fig3"))?;
    let band = if banded {
        format!(
            " The shaded band in (a){} is the window of (b).",
            if r.widened() {
                " (widened to be visible)"
            } else {
                ""
            }
        )
    } else {
        String::new()
    };
    fig(
        out,
        "fig3-road-disturbance.svg",
        format!(
            "Fig. 3 remade — road input and disturbance: (a) the road, {}; (b) the bump enlarged; (c) `d(t) = {}` (docs/model.md §1–§2; the paper gives neither numerically).{band}",
            road_text(s),
            disturbance_text(s)
        ),
        r,
    );
    Ok(())
}

/// The samples of `p` with `x` in `w` (zoomed panels show every sample).
fn window(p: &[(f64, f64)], w: (f64, f64)) -> Vec<(f64, f64)> {
    p.iter()
        .copied()
        .filter(|(t, _)| *t >= w.0 - 1e-12 && *t <= w.1 + 1e-12)
        .collect()
}

/// A signal of a trace at sample `k`, in the unit shown.
type Signal<'a> = &'a dyn Fn(&ridelab_sim::Trace, usize) -> f64;

/// `(t, f(trace, k))` of a case, scaled.
fn points(c: &Case, f: Signal, scale: f64) -> Vec<(f64, f64)> {
    (0..c.run.trace.len())
        .map(|k| (c.run.trace.t[k], scale * f(&c.run.trace, k)))
        .collect()
}

/// The right-hand panel of a time figure.
struct Zoom<'a> {
    /// Its time window (s).
    window: (f64, f64),
    title: String,
    /// Cases shown, in drawing order (the last on top).
    ids: &'a [&'a str],
    /// Factor on the left panel's values, and the axis description that goes with it.
    scale: f64,
    y_desc: &'a str,
    /// How the samples are drawn.
    style: Style,
    /// What the panel shows, for the caption.
    what: String,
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
    let (smc, hosmc) = (&study.smc.paper, &study.hosmc.paper);
    let paper_gains = format!(
        "Passive, SMC ({}) and HOSMC ({}): the paper's gains.",
        gains_text(smc),
        gains_text(hosmc)
    );
    let controlled = ["smc-paper", "hosmc-paper"];
    let all3 = ["passive", "smc-paper", "hosmc-paper"];
    let ms = s.vehicle().sprung_mass;
    let max_abs_ys = |id: &str| ridelab_sim::indicators::max_abs(&study.case(id).run.trace.ys);
    let (c0, c1) = chatter;
    let (b0, b1) = bump;
    let every = |w: (f64, f64)| format!("{}–{} s, every sample held until the next", w.0, w.1);
    let figs: [(&str, &str, &str, Signal, Zoom, String); 5] = [
        (
            "fig4-sprung-displacement.svg",
            "Fig. 4 — sprung mass displacement ys",
            "ys (mm)",
            &|tr, k| tr.ys[k] * 1e3,
            Zoom {
                window: (0.0, s.duration()),
                title: "SMC and HOSMC alone, in µm".into(),
                ids: &controlled,
                scale: 1e3,
                y_desc: "ys (µm)",
                style: Style::Line,
                what: "right: the controlled cars alone over the whole run, at a 1000 times finer scale".into(),
            },
            format!(
                "Fig. 4 remade — sprung mass (body) displacement `ys`. SMC holds the body within {} µm of the reference `x1r = 0` and HOSMC within {} µm, while the passive body swings by up to {} mm.",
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
            Zoom {
                window: chatter,
                title: format!("{c0}–{c1} s, every sample"),
                ids: &all3,
                scale: 1.0,
                y_desc: "ÿs (m/s²)",
                style: Style::Steps,
                what: format!("right: {}; each sample's `ÿs` is that of the command just applied, so SMC's switching shows as a square wave of ±`k` about its mean", every(chatter)),
            },
            "Fig. 5 remade — sprung mass acceleration `ÿs` (the ride-comfort signal; RCI is its RMS).".into(),
        ),
        (
            "fig6-suspension-travel.svg",
            "Fig. 6 — suspension travel ys − yus",
            "ys − yus (mm)",
            &|tr, k| (tr.ys[k] - tr.yus[k]) * 1e3,
            Zoom {
                window: bump,
                title: format!("the bump, {b0}–{b1} s"),
                ids: &all3,
                scale: 1.0,
                y_desc: "ys − yus (mm)",
                style: Style::Line,
                what: format!("right: {b0}–{b1} s around the bump"),
            },
            "Fig. 6 remade — suspension travel (rattle space used) `ys − yus`; with the body held still it is the wheel's motion.".into(),
        ),
        (
            "fig7-tire-force.svg",
            "Fig. 7 — dynamic tire force kt·(yus − y0)",
            "tire force (N)",
            &move |tr, k| kt * (tr.yus[k] - tr.y0[k]),
            Zoom {
                window: bump,
                title: format!("the bump, {b0}–{b1} s"),
                ids: &all3,
                scale: 1.0,
                y_desc: "tire force (N)",
                style: Style::Line,
                what: format!("right: {b0}–{b1} s around the bump"),
            },
            format!("Fig. 7 remade — dynamic tire force `kt·(yus − y0)` (road holding; RHI is its RMS); the tire deflection is this force divided by `kt = {kt} N/m`, the static load is `(ms + mus)·g = {} N`.", sig((s.vehicle().sprung_mass + s.vehicle().unsprung_mass) * 9.80665, 4)),
        ),
        (
            "fig8-control-force.svg",
            "Fig. 8 — control force ū",
            "ū (N)",
            &|tr, k| tr.u[k],
            Zoom {
                window: chatter,
                title: format!("{c0}–{c1} s, zero-order hold"),
                ids: &all3,
                scale: 1.0,
                y_desc: "ū (N)",
                style: Style::Steps,
                what: format!("right: {} as the actuator sees it: SMC's command jumps by up to `2·ms·k = {} N` from one sample to the next, HOSMC's moves smoothly", every(chatter), sig(2.0 * ms * gain(smc, "k"), 3)),
            },
            format!("Fig. 8 remade — the controller's command `ū` (without the disturbance), held for `Ts = {ts} s`."),
        ),
    ];
    for (name, title, y_desc, f, zoom, caption) in figs {
        let (r, banded) = time_figure(study, name, title, y_desc, f, &zoom)?;
        let band = match (banded, r.widened()) {
            (false, _) => "",
            (true, false) => " The shaded band on the left is the window on the right.",
            (true, true) => {
                " The shaded band on the left (widened to be visible) is the window on the right."
            }
        };
        let notes = r.notes_text();
        fig(
            out,
            name,
            format!(
                "{caption} Left: the whole run; {}.{band}{}{notes} {paper_gains}",
                zoom.what,
                if notes.is_empty() { "" } else { " " }
            ),
            r,
        );
    }
    Ok(())
}

/// A time figure: the passive car, SMC and HOSMC with the paper's gains over the whole
/// run (left) and a zoom (right); one legend for both. Returns whether the left panel
/// shades the zoom's window.
fn time_figure(
    study: &Study,
    name: &str,
    title: &str,
    y_desc: &str,
    f: Signal,
    z: &Zoom,
) -> anyhow::Result<(Rendered, bool)> {
    let duration = study.scenario.duration();
    let full: Vec<Series> = ["passive", "smc-paper", "hosmc-paper"]
        .iter()
        .map(|id| {
            let c = study.case(id);
            Series::line(&c.label(), color_of(c), points(c, f, 1.0))
        })
        .collect();
    let part: Vec<Series> = z
        .ids
        .iter()
        .map(|id| {
            let c = study.case(id);
            let p = points(c, f, z.scale);
            let p = if z.window == (0.0, duration) {
                p
            } else {
                window(&p, z.window)
            };
            Series::line(&c.label(), color_of(c), p).styled(z.style)
        })
        .collect();
    let banded = z.window != (0.0, duration);
    let mut left = Panel::xy(
        title,
        Axis::new("t (s)").range(0.0, duration),
        Axis::new(y_desc),
        full,
    );
    if banded {
        left = left.band(z.window.0, z.window.1);
    }
    let right = Panel::xy(
        &z.title,
        Axis::new("t (s)").range(z.window.0, z.window.1),
        Axis::new(z.y_desc),
        part,
    );
    let r = Plot::row((WIDE, 420), vec![(left, 64), (right, 36)])
        .shared_legend()
        .render(&id(name))?;
    Ok((r, banded))
}

/// Fig. 9: the indicators as bars.
fn indicator_bars(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, .. } = *c;
    let ids = [
        "passive",
        "smc-paper",
        "hosmc-paper",
        "smc-tuned",
        "hosmc-tuned",
    ];
    let groups = [
        ("RCI — ride comfort, rms(ÿs)", "RCI (m/s²)", "rci"),
        ("RHI — road holding, rms(tire force)", "RHI (N)", "rhi"),
        ("CEI — control effort, rms(ū)", "CEI (N)", "cei"),
        ("CI — chattering, rms(u̇)", "CI (N/s)", "ci"),
    ];
    let mut logs = Vec::new();
    let panels: Vec<Panel> = groups
        .iter()
        .map(|(title, unit, key)| {
            let values: Vec<f64> = ids
                .iter()
                .map(|id| indicator(&study.case(id).run.indicators, key))
                .collect();
            if plot::bars_log(&values) {
                logs.push(key.to_ascii_uppercase());
            }
            Panel::bars(
                title,
                Axis::new(unit).auto(),
                ids.iter()
                    .zip(&values)
                    .map(|(id, v)| {
                        let c = study.case(id);
                        Bar::new(&c.label(), color_of(c), *v, sig(*v, 3))
                    })
                    .collect(),
            )
        })
        .collect();
    let r = Plot::grid((WIDE, 760), 2, panels)
        .title("Performance indicators")
        .render(&id("fig9"))?;
    let log_text = match logs.len() {
        0 => String::new(),
        _ => format!(
            " {} on a logarithmic axis (their values span more than a factor {}); a zero is written without a bar.",
            crate::format::and_list(&logs),
            plot::BAR_LOG_RATIO
        ),
    };
    fig(
        out,
        "fig9-indicators.svg",
        format!("Fig. 9 remade — the four performance indicators (eqs. 43–46) of the passive car and of SMC and HOSMC with the paper's and with the tuned gains; each bar is labelled with its value.{log_text}"),
        r,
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
        let sigma: Signal = &|tr, k| tr.sigma[k];
        let p = points(c, sigma, 1e3);
        lin.push(Series::line(&c.label(), color_of(c), p.clone()).width(1.0));
        let abs: Vec<(f64, f64)> = p
            .iter()
            .filter(|q| q.1 != 0.0)
            .map(|q| (q.0, q.1.abs()))
            .collect();
        log.push(Series::line(&c.label(), color_of(c), abs).width(1.0));
    }
    let a = Panel::xy(
        "sliding variable σ = α(x1r − ys) + (ẋ1r − ẏs)",
        Axis::new("t (s)").range(0.0, s.duration()),
        Axis::new("σ (mm/s)"),
        lin,
    );
    let b = Panel::xy(
        "|σ| on a logarithmic axis",
        Axis::new("t (s)").range(0.0, s.duration()),
        Axis::new("|σ| (mm/s)").log(),
        log,
    );
    let r = Plot::row((WIDE, 420), vec![(a, 50), (b, 50)])
        .shared_legend()
        .render(&id("sliding-variable"))?;
    let (rs, rh) = (
        sigma_rms(study.case("smc-paper"), 2.5),
        sigma_rms(study.case("hosmc-paper"), 2.5),
    );
    let notes = r.notes_text();
    fig(
        out,
        "sliding-variable.svg",
        format!(
            "The sliding variable σ (eq. 12) with the paper's gains, at `Ts = {ts} s`, in mm/s in both panels. After the bump (t ≥ 2.5 s) its RMS is {} mm/s for SMC and {} mm/s for HOSMC ({} times smaller): the discontinuous SMC can only keep σ within the band one sample's switching allows, the super-twisting HOSMC, whose command is continuous in σ, holds it closer.{}{notes}",
            sig(rs * 1e3, 3),
            sig(rh * 1e3, 3),
            sig(rs / rh, 2),
            if notes.is_empty() { "" } else { " " }
        ),
        r,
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
        for (what, desc, f, w) in [
            ("ÿs over the first 3 s", "ÿs (m/s²)", accel, (0.0, 3.0)),
            ("ū, 50 ms, zero-order hold", "ū (N)", command, chatter),
        ] {
            let zoomed = w == chatter;
            let series = ids
                .iter()
                .map(|id| {
                    let c = study.case(id);
                    let p = window(&points(c, f, 1.0), w);
                    Series::line(
                        &format!("{} — {}", c.label(), gains_text(&c.run.controller)),
                        color_of(c),
                        p,
                    )
                    .styled(if zoomed { Style::Steps } else { Style::Line })
                    .width(if zoomed { 2.0 } else { 1.0 })
                })
                .collect();
            panels.push(Panel::xy(
                &format!("{}: {what}", controller_label(kind)),
                Axis::new("t (s)").range(w.0, w.1),
                Axis::new(desc),
                series,
            ));
        }
    }
    let r = Plot::grid((WIDE, 800), 2, panels).render(&id("tuned-vs-paper"))?;
    let notes = r.notes_text();
    fig(
        out,
        "tuned-vs-paper.svg",
        format!("The tuned gains against the paper's: sprung acceleration over the first 3 s (bump at 1 s) and the command over {}–{} s (held values as steps), for SMC (top) and HOSMC (bottom). The band of SMC's acceleration is its switching, `±k`.{}{notes}", chatter.0, chatter.1, if notes.is_empty() { "" } else { " " }),
        r,
    );
    Ok(())
}

/// The names of ψ1…ψ5 with their definitions and units, as axis names.
pub const PSI_NAMES: [&str; 5] = [
    "ψ1 = Σₖ|x1r − ys,k| (m)",
    "ψ2 = rms(u̇) (N/s)",
    "ψ3 = sign changes of ÿs",
    "ψ4 = mean|ū − mean|ū|| (N)",
    "ψ5 = mean|ÿs − mean|ÿs|| (m/s²)",
];

/// The two fronts as scatter matrices of ψ1…ψ5.
fn pareto_fronts(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, s, .. } = *c;
    let n = s.duration() / s.sample_time() + 1.0;
    for t in [&study.smc, &study.hosmc] {
        let pts: Vec<Vec<f64>> = t
            .result
            .pareto
            .iter()
            .map(|m| m.objectives.clone())
            .collect();
        let label = controller_label(t.kind);
        let marks = vec![
            Mark {
                label: format!("compromise: {}", gains_text(&t.tuned)),
                color: INK,
                point: t.result.pareto[t.compromise].objectives.clone(),
                cross: false,
            },
            Mark {
                label: format!("paper: {}", gains_text(&t.paper)),
                color: controller_color(t.kind, false),
                point: t.paper_objectives.clone(),
                cross: true,
            },
        ];
        let m = ScatterMatrix {
            size: 1000,
            title: format!("{label}: Pareto front of ψ1…ψ5"),
            names: PSI_NAMES.iter().map(|s| s.to_string()).collect(),
            clouds: vec![Cloud {
                label: "front member".into(),
                color: controller_color(t.kind, true),
                points: pts,
            }],
            marks,
        };
        let name = format!("pareto-{}.svg", t.kind.name());
        fig(
            out,
            &name,
            format!(
                "The final non-dominated set of the {label} tuning ({} members) in the five objectives (eqs. 38–42), pairwise (an axis is logarithmic where its values span more than a decade); the ring is the compromise (docs/model.md §6), the cross the paper's gains evaluated on the same scenario{}. ψ1 is a sum over the n = {} samples, not a distance: ψ1/n is the mean deviation of the body from the reference.",
                t.result.pareto.len(),
                if t.paper_dominated_by > 0 {
                    format!(" (dominated by {} of the members)", t.paper_dominated_by)
                } else {
                    " (not dominated by any member)".into()
                },
                n as u64
            ),
            m.render(&id(&name))?,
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
        Color(214, 39, 40),
        Color(31, 119, 180),
        Color(44, 160, 44),
        Color(255, 127, 14),
        Color(148, 103, 189),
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
            Series::line(&format!("ψ{}", j + 1), obj_colors[j], p).styled(Style::LinePoints(2.5))
        })
        .collect();
    let ck = gain(&smc.tuned, "k");
    series.push(
        Series::line(
            &format!("compromise k = {}", sig(ck, 3)),
            INK,
            vec![(ck, -0.05), (ck, 1.05)],
        )
        .styled(Style::Dashed),
    );
    let left = Panel::xy(
        "SMC: objectives along the front, normalised to [0, 1]",
        Axis::new(&format!("k ({})", gain_unit("k"))),
        Axis::new("normalised ψ").range(-0.05, 1.05),
        series,
    );
    let h = &study.hosmc;
    let cloud: Vec<(f64, f64)> = h.result.pareto.iter().map(|m| (m.x[0], m.x[1])).collect();
    let cx = &h.result.pareto[h.compromise].x;
    let right = Panel::xy(
        "HOSMC: the front's gains (k1, k2)",
        Axis::new(&format!("k1 ({})", gain_unit("k1"))),
        Axis::new(&format!("k2 ({})", gain_unit("k2"))),
        vec![
            Series::line(
                "front member",
                controller_color(ControllerKind::Hosmc, true),
                cloud,
            )
            .styled(Style::Points(3.0)),
            Series::line(
                &format!("compromise {}", gains_text(&h.tuned)),
                INK,
                vec![(cx[0], cx[1])],
            )
            .styled(Style::Points(7.0)),
            Series::line(
                &format!("paper {}", gains_text(&h.paper)),
                controller_color(ControllerKind::Hosmc, false),
                vec![(gain(&h.paper, "k1"), gain(&h.paper, "k2"))],
            )
            .styled(Style::Points(7.0)),
        ],
    );
    let r = Plot::row((WIDE, 460), vec![(left, 50), (right, 50)]).render(&id("pareto-gains"))?;
    fig(
        out,
        "pareto-gains.svg",
        "Where the fronts lie in gain space. Left: SMC's one gain `k` against each objective, normalised by the front's own range (the compromise minimises the distance to the all-zero point). Right: the HOSMC front's `(k1, k2)` with the compromise and the paper's gains.".into(),
        r,
    );
    Ok(())
}

/// The hypervolume history of both tunings, one panel each (each is normalised by its
/// own first generation, so the two do not compare).
fn convergence(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, .. } = *c;
    let b = study.settings.budget;
    let mut panels = Vec::new();
    let mut drops = Vec::new();
    for t in [&study.smc, &study.hosmc] {
        let label = controller_label(t.kind);
        let hv: Vec<(f64, f64, usize)> = t
            .result
            .history
            .iter()
            .filter_map(|r| {
                r.hypervolume
                    .map(|h| (r.generation as f64, h, r.front_size))
            })
            .collect();
        if let Some(d) = largest_drop(&hv, b.population) {
            drops.push((label, d));
        }
        panels.push((
            Panel::xy(
                &format!("{label} (normalised by its first generation)"),
                Axis::new("generation").range(0.0, b.generations as f64),
                Axis::new("hypervolume"),
                vec![Series::line(
                    label,
                    controller_color(t.kind, true),
                    hv.iter().map(|q| (q.0, q.1)).collect(),
                )],
            )
            .no_legend(),
            1,
        ));
    }
    let drop_text: Vec<String> = drops
        .iter()
        .map(|(label, d)| {
            let why = if d.full {
                format!(
                    "by then the non-dominated set fills the population ({} members), and NSGA-II keeps its members by crowding distance, which can drop members that held hypervolume (crowding truncation)",
                    b.population
                )
            } else {
                "NSGA-II keeps a population, not an archive of every non-dominated point found".into()
            };
            format!(
                "{label}'s hypervolume falls by {} from its peak at generation {} (to generation {}): {why}.",
                crate::format::pct(d.fraction, false),
                d.peak as u64,
                d.at as u64
            )
        })
        .collect();
    let r = Plot::row((WIDE, 380), panels).render(&id("convergence"))?;
    fig(
        out,
        "convergence.svg",
        format!(
            "Convergence of the two tunings (NSGA-II, population {} × {} generations): the hypervolume of each generation's non-dominated set in objectives normalised by that tuning's first front (reference point 1.1 in each), so each panel compares with itself only — the two tunings' values do not compare. A flat tail means more generations would not move the front.{}{}",
            b.population,
            b.generations,
            if drop_text.is_empty() { "" } else { " " },
            drop_text.join(" ")
        ),
        r,
    );
    Ok(())
}

/// A fall of the hypervolume below an earlier peak.
struct Drop {
    peak: f64,
    at: f64,
    fraction: f64,
    /// The non-dominated set filled the population between the peak and the fall.
    full: bool,
}

/// The largest fall (more than 0.1 %) below the running peak of `(generation,
/// hypervolume, front size)`.
fn largest_drop(hv: &[(f64, f64, usize)], population: usize) -> Option<Drop> {
    let mut peak = (0.0, f64::NEG_INFINITY);
    let mut best: Option<Drop> = None;
    for &(g, h, _) in hv {
        if h > peak.1 {
            peak = (g, h);
        }
        let f = 1.0 - h / peak.1;
        if f > 1e-3 && best.as_ref().is_none_or(|d| f > d.fraction) {
            best = Some(Drop {
                peak: peak.0,
                at: g,
                fraction: f,
                full: false,
            });
        }
    }
    best.map(|mut d| {
        d.full = hv
            .iter()
            .any(|q| q.0 >= d.peak && q.0 <= d.at && q.2 >= population);
        d
    })
}

/// The sampling study.
fn sampling(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, .. } = *c;
    let rows = &study.sampling;
    let mk = |label: &str, color, f: &dyn Fn(&SamplingRow) -> f64| {
        Series::line(
            label,
            color,
            rows.iter().map(|r| (r.sample_time, f(r))).collect(),
        )
        .styled(Style::LinePoints(4.0))
    };
    let smc = |t| controller_color(ControllerKind::Smc, t);
    let hosmc = |t| controller_color(ControllerKind::Hosmc, t);
    let ci = Panel::xy(
        "CI = rms(u̇) against the sample time",
        Axis::new("Ts (s)").log(),
        Axis::new("CI (N/s)").log(),
        vec![
            mk("SMC (paper)", smc(false), &|r| r.smc_paper.ci),
            mk("HOSMC (paper)", hosmc(false), &|r| r.hosmc_paper.ci),
            mk("SMC (tuned)", smc(true), &|r| r.smc_tuned.ci),
            mk("HOSMC (tuned)", hosmc(true), &|r| r.hosmc_tuned.ci),
        ],
    );
    let lo = SAMPLE_TIMES[0] * 0.8;
    let hi = SAMPLE_TIMES[SAMPLE_TIMES.len() - 1] * 1.25;
    let red = Panel::xy(
        "HOSMC's chattering reduction vs SMC, 1 − CI_HOSMC / CI_SMC",
        Axis::new("Ts (s)").log().range(lo, hi),
        Axis::new("reduction (%)"),
        vec![
            Series::line(
                &format!("paper's claim ≈ {} %", 100.0 * PAPER_CI_REDUCTION),
                INK,
                vec![
                    (lo, 100.0 * PAPER_CI_REDUCTION),
                    (hi, 100.0 * PAPER_CI_REDUCTION),
                ],
            )
            .styled(Style::Dashed),
            mk("paper gains", hosmc(false), &|r| {
                100.0 * (1.0 - r.ratio_paper())
            }),
            mk("tuned gains", hosmc(true), &|r| {
                100.0 * (1.0 - r.ratio_tuned())
            }),
        ],
    );
    let r = Plot::row((WIDE, 460), vec![(ci, 50), (red, 50)]).render(&id("sampling-ci"))?;
    let notes = r.notes_text();
    fig(
        out,
        "sampling-ci.svg",
        format!("The sampling study: CI of SMC and HOSMC for each sample time (log–log, every decade marked, left) and the reduction of CI by HOSMC relative to SMC (right), beside the paper's ≈ {} %.{}{notes}", 100.0 * PAPER_CI_REDUCTION, if notes.is_empty() { "" } else { " " }),
        r,
    );
    Ok(())
}

/// The command on the rig: the whole run and 50 ms, SMC and HOSMC with the paper's
/// gains.
fn rig(c: &Ctx, out: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ctx { study, chatter, .. } = *c;
    let r = &study.rig;
    let duration = r.scenario.duration();
    let u: Signal = &|tr, k| tr.u[k];
    let ids = ["smc-paper", "hosmc-paper"];
    let series = |w: Option<(f64, f64)>| -> Vec<Series> {
        ids.iter()
            .map(|id| {
                let rc = r.case(id);
                let p: Vec<(f64, f64)> = (0..rc.run.trace.len())
                    .map(|k| (rc.run.trace.t[k], u(&rc.run.trace, k)))
                    .collect();
                let case = study.case(id);
                match w {
                    None => Series::line(&case.label(), color_of(case), p).width(1.0),
                    Some(w) => Series::line(&case.label(), color_of(case), window(&p, w))
                        .styled(Style::Steps),
                }
            })
            .collect()
    };
    let left = Panel::xy(
        "ū on the rig, the whole run",
        Axis::new("t (s)").range(0.0, duration),
        Axis::new("ū (N)"),
        series(None),
    )
    .band(chatter.0, chatter.1);
    let right = Panel::xy(
        &format!("{}–{} s, zero-order hold", chatter.0, chatter.1),
        Axis::new("t (s)").range(chatter.0, chatter.1),
        Axis::new("ū (N)"),
        series(Some(chatter)),
    );
    let rendered = Plot::row((WIDE, 420), vec![(left, 64), (right, 36)])
        .shared_legend()
        .render(&id("rig"))?;
    let notes = rendered.notes_text();
    let max = |id: &str| r.indicators(id).max_abs_u;
    fig(
        out,
        "rig.svg",
        format!(
            "The command `ū` of SMC and HOSMC (the paper's gains) on the rig ({}): the whole run (left) and {}–{} s, each sample held until the next (right). The shaded band on the left{} is the window on the right. `max |ū|`: SMC {} N, HOSMC {} N.{}{notes}",
            ridelab_study::reproduce::rig::RIG_FILE,
            chatter.0,
            chatter.1,
            if rendered.widened() { " (widened to be visible)" } else { "" },
            sig(max("smc-paper"), 3),
            sig(max("hosmc-paper"), 3),
            if notes.is_empty() { "" } else { " " }
        ),
        rendered,
    );
    Ok(())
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
fn bump_window(s: &ridelab_study::Scenario) -> (f64, f64) {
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
