//! `frequency.svg`: the closed loop's gains from the road to the body acceleration, the
//! suspension travel and the tire force (docs/model.md §13), log–log, every controller of
//! a [`ridelab_study::frequency`] study overlaid; for the half car (§14) the heave and
//! pitch accelerations, and travel and tire force per axle (front solid, rear thin with
//! open markers).

use plotters::prelude::*;
use ridelab_study::frequency::Response;

/// `frequency.svg`: a log–log panel per quantity, every response overlaid.
pub fn figure(responses: &[Response]) -> anyhow::Result<String> {
    let half = responses.iter().any(|r| r.signal("z_ddot").is_some());
    let panels: &[Panel] = if half { &HALF_PANELS } else { &PANELS };
    let mut svg = String::new();
    {
        let height = 40 + 300 * panels.len() as u32;
        let root = SVGBackend::with_string(&mut svg, (960, height)).into_drawing_area();
        root.fill(&WHITE)?;
        // one legend above the panels, outside the data
        let (top, body) = root.split_vertically(40);
        let mut entries: Vec<(String, RGBAColor, bool)> = responses
            .iter()
            .enumerate()
            .map(|(i, r)| {
                (
                    r.spec.kind().name().to_string(),
                    Palette99::pick(i).to_rgba(),
                    false,
                )
            })
            .collect();
        if responses.iter().any(|r| r.exact.is_some()) {
            entries.push(("passive, exact |H(j2πf)|".into(), BLACK.to_rgba(), true));
        }
        let mut x = 70;
        for (label, color, dashed) in &entries {
            let y = 20;
            if *dashed {
                for k in 0..3 {
                    top.draw(&PathElement::new(
                        vec![(x + 9 * k, y), (x + 9 * k + 5, y)],
                        color.stroke_width(2),
                    ))?;
                }
            } else {
                top.draw(&PathElement::new(
                    vec![(x, y), (x + 24, y)],
                    color.stroke_width(2),
                ))?;
            }
            top.draw(&Text::new(
                label.clone(),
                (x + 30, y - 7),
                ("sans-serif", 14),
            ))?;
            x += 40 + 8 * label.chars().count() as i32;
        }
        let areas = body.split_evenly((panels.len(), 1));
        let (fmin, fmax) = responses
            .iter()
            .flat_map(|r| r.frequencies.iter().copied())
            .fold((f64::INFINITY, 0.0f64), |(a, b), f| (a.min(f), b.max(f)));
        for (area, (names, title)) in areas.iter().zip(panels) {
            let index =
                |r: &Response| -> Vec<usize> { names.iter().filter_map(|n| r.signal(n)).collect() };
            let values = responses
                .iter()
                .flat_map(|r| {
                    let sigs = index(r);
                    r.gains
                        .iter()
                        .flat_map(move |g| sigs.clone().into_iter().map(move |s| g[s]))
                })
                .filter(|v| *v > 0.0 && v.is_finite());
            let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
            let (lo, hi) = if lo < hi {
                (lo / 1.5, hi * 1.5)
            } else {
                (1e-3, 1.0)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(*title, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d((fmin..fmax).log_scale(), (lo..hi).log_scale())?;
            chart
                .configure_mesh()
                .light_line_style(TRANSPARENT)
                .x_desc("frequency (Hz)")
                .x_label_formatter(&|v| format!("{v}"))
                .y_label_formatter(&|v| crate::common::axis_tick(*v))
                .draw()?;
            for (i, r) in responses.iter().enumerate() {
                let color = Palette99::pick(i).to_rgba();
                for (n, sig) in index(r).into_iter().enumerate() {
                    // the first signal of a panel solid and filled, a second (the rear
                    // axle's) thin and open
                    let (width, filled) = if n == 0 { (2, true) } else { (1, false) };
                    let pts: Vec<(f64, f64)> = r
                        .frequencies
                        .iter()
                        .zip(&r.gains)
                        .map(|(f, g)| (*f, g[sig]))
                        .filter(|p| p.1 > 0.0)
                        .collect();
                    chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(width)))?;
                    let style = if filled {
                        color.filled()
                    } else {
                        color.stroke_width(1)
                    };
                    chart.draw_series(pts.iter().map(|p| Circle::new(*p, 3, style)))?;
                    if let Some(e) = &r.exact {
                        let ex: Vec<(f64, f64)> = r
                            .frequencies
                            .iter()
                            .zip(e)
                            .filter_map(|(f, v)| v[sig].map(|v| (*f, v)))
                            .collect();
                        chart.draw_series(DashedLineSeries::new(
                            ex,
                            6,
                            4,
                            BLACK.stroke_width(1),
                        ))?;
                    }
                }
            }
        }
        root.present()?;
    }
    Ok(svg)
}

/// A panel: the signals it overlays and its title.
type Panel = (&'static [&'static str], &'static str);

const PANELS: [Panel; 3] = [
    (&["ys_ddot"], "body acceleration |ÿs/y0| (1/s²)"),
    (
        &["suspension_travel"],
        "suspension travel |(ys − yus)/y0| (–)",
    ),
    (&["tire_force"], "tire force |kt(yus − y0)/y0| (N/m)"),
];

const HALF_PANELS: [Panel; 4] = [
    (&["z_ddot"], "heave acceleration |z̈/yf| (1/s²)"),
    (&["theta_ddot"], "pitch acceleration |θ̈/yf| (rad/(s²·m))"),
    (
        &["travel_front", "travel_rear"],
        "suspension travel |(zbi − zi)/yf| (–), front and rear (thin)",
    ),
    (
        &["tire_force_front", "tire_force_rear"],
        "tire force |kti(zi − yi)/yf| (N/m), front and rear (thin)",
    ),
];
