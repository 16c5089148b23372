//! `ridelab simulate --plot`: the standard figures of one run, as SVG files drawn with
//! `plotters`' SVG backend (no font files: the SVG holds `<text>` elements in
//! `sans-serif`, laid out by the viewer).
//!
//! | file | content |
//! |---|---|
//! | `ys.svg` | body displacement `ys` and road height `y0` (m) |
//! | `ys_ddot.svg` | body acceleration `ÿs` (m/s²) |
//! | `suspension_travel.svg` | `ys − yus` (mm) |
//! | `tire_force.svg` | dynamic tire force `kt(yus − y0)` (N), with `±(ms + mus)·g`, the static load, dashed: beyond it the wheel would lift |
//! | `u.svg` | the command `ū` and the controller's output `u_cmd` (N), as steps (held on `[t_k, t_{k+1})`); the actuator force `f_act` too with a first-order actuator |
//! | `a_w.svg` | the ISO 2631-1 weighted acceleration `a_w` (m/s²) |
//! | `sigma.svg` | the sliding variable `σ` (m/s), for `smc` and `hosmc` |
//!
//! **Decimation.** A trace has up to 10⁷ samples and a figure about 800 pixel columns:
//! each series is reduced to its envelope per pixel column — the first, the smallest,
//! the largest and the last value of the samples in the column, in time order — so a
//! chattering signal keeps its full band and no sample's extreme is skipped. Held signals
//! are expanded to steps (two points per sample) before the reduction. A series with
//! fewer points than twice the columns is drawn point by point.
//!
//! **Legend.** The legend sits in the plot's upper right corner, in a band above every
//! curve and dashed line: the y range grows upwards by the legend's height
//! ([`legend_headroom`]), so no line runs under it.

use plotters::element::DashedPathElement;
use plotters::prelude::*;

use ridelab_study::scenario::{ActuatorKind, Scenario};
use ridelab_study::simulate::Run;

use crate::common::axis_tick;

/// Size of every figure (px).
pub const SIZE: (u32, u32) = (900, 380);
const FONT: &str = "sans-serif";
const BLUE: RGBColor = RGBColor(31, 119, 180);
const ORANGE: RGBColor = RGBColor(255, 127, 14);
const GREEN: RGBColor = RGBColor(44, 160, 44);
const GREY: RGBColor = RGBColor(130, 130, 130);

/// One series of a figure.
struct Series<'a> {
    label: &'a str,
    values: &'a [f64],
    color: RGBColor,
    /// Held on `[t_k, t_{k+1})`: drawn as steps.
    held: bool,
}

/// The envelope of `(t_k, y_k)` per pixel column over `[t0, t1]` (module docs): the
/// points to draw, in time order. Non-finite values are left out.
pub fn envelope(
    t: &[f64],
    y: &[f64],
    held: bool,
    t0: f64,
    t1: f64,
    columns: usize,
) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = Vec::with_capacity(if held { 2 * t.len() } else { t.len() });
    for k in 0..t.len().min(y.len()) {
        if !y[k].is_finite() {
            continue;
        }
        pts.push((t[k], y[k]));
        if held {
            let end = t.get(k + 1).copied().unwrap_or(t[k]);
            pts.push((end, y[k]));
        }
    }
    let columns = columns.max(1);
    if pts.len() <= 2 * columns || t1 <= t0 {
        return pts;
    }
    let col = |x: f64| (((x - t0) / (t1 - t0) * columns as f64) as usize).min(columns - 1);
    let mut out = Vec::with_capacity(4 * columns);
    let mut i = 0;
    while i < pts.len() {
        let c = col(pts[i].0);
        let mut j = i;
        let (mut lo, mut hi) = (i, i);
        while j < pts.len() && col(pts[j].0) == c {
            if pts[j].1 < pts[lo].1 {
                lo = j;
            }
            if pts[j].1 > pts[hi].1 {
                hi = j;
            }
            j += 1;
        }
        let mut keep = [i, lo, hi, j - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(pts[k]);
                last = k;
            }
        }
        i = j;
    }
    out
}

/// The range of the series (and `extra` values), padded by 5 % (a constant series gets
/// ±1 % of its value, or ±1).
fn y_range<'a>(series: impl Iterator<Item = &'a f64>, extra: &'a [f64]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in series.chain(extra).filter(|v| v.is_finite()) {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()) {
        let pad = if hi == 0.0 { 1.0 } else { 0.01 * hi.abs() };
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Height of the plot area (px): the figure less the caption, the margins and the x
/// labels (a lower bound: plotters' caption takes a little less).
const PLOT_HEIGHT: f64 = SIZE.1 as f64 - 2.0 * 12.0 - 42.0 - 30.0;

/// The legend's height (px) for `entries` rows (12 px text: 10 px of borders and
/// padding plus about 18 px a row).
fn legend_height(entries: usize) -> f64 {
    10.0 + 18.0 * entries as f64
}

/// `(lo, hi)` with `hi` raised so that the band of the legend of `entries` rows (and
/// 6 px) at the top of the plot is above `hi` as given: the data end at
/// `1 − (legend + 6)/PLOT_HEIGHT` of the axis.
fn legend_headroom((lo, hi): (f64, f64), entries: usize) -> (f64, f64) {
    if entries == 0 {
        return (lo, hi);
    }
    let free = 1.0 - (legend_height(entries) + 6.0) / PLOT_HEIGHT;
    (lo, lo + (hi - lo) / free)
}

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow::anyhow!("plot: {e}")
}

/// One figure: `series` against `t`, with dashed horizontal lines at `levels`.
fn figure(
    title: &str,
    y_label: &str,
    t: &[f64],
    series: &[Series<'_>],
    levels: &[(f64, &str)],
) -> anyhow::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let t0 = t.first().copied().unwrap_or(0.0);
        let t1 = t.last().copied().unwrap_or(1.0).max(t0 + f64::MIN_POSITIVE);
        let level_values: Vec<f64> = levels.iter().map(|l| l.0).collect();
        // one legend row per series and per distinct level label
        let rows = series.len()
            + (0..levels.len())
                .filter(|&i| !levels[..i].iter().any(|l| l.1 == levels[i].1))
                .count();
        let (lo, hi) = legend_headroom(
            y_range(series.iter().flat_map(|s| s.values.iter()), &level_values),
            rows,
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FONT, 17))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(78)
            .build_cartesian_2d(t0..t1, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(y_label)
            .x_labels(10)
            .y_labels(8)
            .y_label_formatter(&|v| axis_tick(*v))
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 13))
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .map_err(err)?;
        let (columns, _) = chart.plotting_area().dim_in_pixel();
        for (i, (value, label)) in levels.iter().enumerate() {
            let style = GREY.stroke_width(1);
            let drawn = chart
                .draw_series(std::iter::once(DashedPathElement::new(
                    vec![(t0, *value), (t1, *value)],
                    6,
                    4,
                    style,
                )))
                .map_err(err)?;
            // one legend entry for lines that share a label
            if !levels[..i].iter().any(|l| l.1 == *label) {
                drawn.label(*label).legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 20, y)], 6, 4, style)
                });
            }
        }
        for s in series {
            let pts = envelope(t, s.values, s.held, t0, t1, columns as usize);
            let color = s.color;
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(1)))
                .map_err(err)?
                .label(s.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, 12))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(190, 190, 190))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The figures of `run` as `(file name, SVG text)`, in the order of the module table.
pub fn run_figures(scenario: &Scenario, run: &Run) -> anyhow::Result<Vec<(&'static str, String)>> {
    let tr = &run.trace;
    let kt = scenario.vehicle().tire_stiffness;
    let travel_mm: Vec<f64> = tr.suspension_travel().iter().map(|x| x * 1e3).collect();
    let tire: Vec<f64> = tr
        .yus
        .iter()
        .zip(&tr.y0)
        .map(|(w, r)| kt * (w - r))
        .collect();
    let load = scenario.car().static_tire_load();
    let name = run.controller.kind().name();
    let title = |what: &str| format!("{what} — {name}, Ts = {} s", scenario.sample_time());
    let line = |label, values, color| Series {
        label,
        values,
        color,
        held: false,
    };
    let mut figures: Vec<(&'static str, String)> = vec![
        (
            "ys.svg",
            figure(
                &title("body displacement and road"),
                "ys, y0 (m)",
                &tr.t,
                &[
                    line("y0 (road)", &tr.y0, GREY),
                    line("ys (body)", &tr.ys, BLUE),
                ],
                &[],
            )?,
        ),
        (
            "ys_ddot.svg",
            figure(
                &title("body acceleration"),
                "ys_ddot (m/s^2)",
                &tr.t,
                &[line("ys_ddot", &tr.ys_ddot, BLUE)],
                &[],
            )?,
        ),
        (
            "suspension_travel.svg",
            figure(
                &title("suspension travel"),
                "ys - yus (mm)",
                &tr.t,
                &[line("ys - yus", &travel_mm, BLUE)],
                &[],
            )?,
        ),
        (
            "tire_force.svg",
            figure(
                &title("dynamic tire force"),
                "kt (yus - y0) (N)",
                &tr.t,
                &[line("kt (yus - y0)", &tire, BLUE)],
                &[
                    (load, "± static load (beyond: the wheel lifts)"),
                    (-load, "± static load (beyond: the wheel lifts)"),
                ],
            )?,
        ),
    ];
    // without limits and delay u_cmd is u: one curve, said so in the legend
    let same = tr.u == tr.u_cmd;
    let mut u = vec![];
    if !same {
        u.push(Series {
            label: "u_cmd (controller output, held)",
            values: &tr.u_cmd,
            color: ORANGE,
            held: true,
        });
    }
    u.push(Series {
        label: if same {
            "u = u_cmd (command, held; no limits or delay)"
        } else {
            "u (command applied, held)"
        },
        values: &tr.u,
        color: BLUE,
        held: true,
    });
    if matches!(scenario.actuator().kind, ActuatorKind::FirstOrder { .. }) {
        u.push(line("f_act (actuator force)", &tr.f_act, GREEN));
    }
    figures.push((
        "u.svg",
        figure(&title("command"), "u, u_cmd (N)", &tr.t, &u, &[])?,
    ));
    if tr.a_w.iter().any(|v| v.is_finite()) {
        figures.push((
            "a_w.svg",
            figure(
                &title("ISO 2631-1 Wk-weighted body acceleration"),
                "a_w (m/s^2)",
                &tr.t,
                &[line("a_w", &tr.a_w, BLUE)],
                &[],
            )?,
        ));
    }
    if run.controller.kind().sliding() {
        figures.push((
            "sigma.svg",
            figure(
                &title("sliding variable"),
                "sigma (m/s)",
                &tr.t,
                &[line("sigma", &tr.sigma, BLUE)],
                &[],
            )?,
        ));
    }
    Ok(figures)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_keeps_every_extreme_in_time_order() {
        let t: Vec<f64> = (0..10_000).map(|k| k as f64 * 1e-3).collect();
        // a chattering signal with one spike
        let mut y: Vec<f64> = (0..10_000)
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        y[4321] = 7.0;
        let e = envelope(&t, &y, false, 0.0, t[9999], 100);
        assert!(e.len() <= 400);
        assert!(e.iter().any(|p| p.1 == 7.0));
        assert!(e.windows(2).all(|w| w[0].0 <= w[1].0));
        // every column keeps both ends of the band
        assert!(e.iter().filter(|p| p.1 == -1.0).count() >= 100);
        assert!(e.iter().filter(|p| p.1 == 1.0).count() >= 99);
    }

    /// The `(x, y)` points of every `<polyline>` of `svg` drawn in `stroke`, one list per
    /// polyline.
    fn polylines(svg: &str, stroke: &str) -> Vec<Vec<(f64, f64)>> {
        svg.lines()
            .filter(|l| l.starts_with("<polyline") && l.contains(&format!("stroke=\"{stroke}\"")))
            .map(|l| {
                let pts = l
                    .split("points=\"")
                    .nth(1)
                    .unwrap()
                    .split('"')
                    .next()
                    .unwrap();
                pts.split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn the_legend_sits_above_every_curve_and_dashed_line() {
        // a series that reaches the top of its range and dashed levels beyond it, as the
        // tire force and its static load
        let t: Vec<f64> = (0..2000).map(|k| k as f64 * 1e-3).collect();
        let y: Vec<f64> = t.iter().map(|x| 2000.0 * (40.0 * x).sin()).collect();
        let series = [Series {
            label: "kt (yus - y0)",
            values: &y,
            color: BLUE,
            held: false,
        }];
        let label = "± static load (beyond: the wheel lifts)";
        let svg = figure("f", "N", &t, &series, &[(4300.0, label), (-4300.0, label)]).unwrap();
        let rect = svg
            .lines()
            .find(|l| l.starts_with("<rect") && l.contains("opacity=\"0.85\""))
            .expect("the legend's box");
        let attr = |name: &str| -> f64 {
            rect.split(&format!(" {name}=\""))
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap()
                .parse()
                .unwrap()
        };
        let (left, bottom) = (attr("x"), attr("y") + attr("height"));
        // the data curve (the one long polyline) and the dashed levels' dashes left of the
        // legend (its own sample dash is inside it)
        let curve: Vec<(f64, f64)> = polylines(&svg, "#1F77B4")
            .into_iter()
            .filter(|p| p.len() > 2)
            .flatten()
            .collect();
        assert!(curve.len() > 100);
        let dashes: Vec<(f64, f64)> = polylines(&svg, "#828282")
            .into_iter()
            .flatten()
            .filter(|p| p.0 < left)
            .collect();
        assert!(!dashes.is_empty());
        for (x, y) in curve.iter().chain(&dashes) {
            assert!(
                *y > bottom,
                "({x}, {y}) is under the legend (bottom {bottom})"
            );
        }
    }

    #[test]
    fn held_signals_become_steps_and_short_series_stay_whole() {
        let t = [0.0, 1.0, 2.0];
        let e = envelope(&t, &[1.0, 2.0, 3.0], true, 0.0, 2.0, 100);
        assert_eq!(
            e,
            vec![
                (0.0, 1.0),
                (1.0, 1.0),
                (1.0, 2.0),
                (2.0, 2.0),
                (2.0, 3.0),
                (2.0, 3.0)
            ]
        );
        assert_eq!(
            envelope(&t, &[1.0, f64::NAN, 3.0], false, 0.0, 2.0, 100).len(),
            2
        );
    }
}
