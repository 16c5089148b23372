//! `frequency.svg`: the closed loop's gains from the road to the body acceleration, the
//! suspension travel and the tire force (docs/model.md §13), log–log, every controller of
//! a [`ridelab_study::frequency`] study overlaid.

use plotters::prelude::*;
use ridelab_study::frequency::Response;

/// `frequency.svg`: three log–log panels, every response overlaid.
pub fn figure(responses: &[Response]) -> anyhow::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 940)).into_drawing_area();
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
        let panels = body.split_evenly((3, 1));
        let (fmin, fmax) = responses
            .iter()
            .flat_map(|r| r.frequencies.iter().copied())
            .fold((f64::INFINITY, 0.0f64), |(a, b), f| (a.min(f), b.max(f)));
        for (area, (sig, title)) in panels.iter().zip(PANELS) {
            let values = responses
                .iter()
                .flat_map(|r| r.gains.iter().map(move |g| g[sig]))
                .filter(|v| *v > 0.0 && v.is_finite());
            let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
            let (lo, hi) = if lo < hi {
                (lo / 1.5, hi * 1.5)
            } else {
                (1e-3, 1.0)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(title, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d((fmin..fmax).log_scale(), (lo..hi).log_scale())?;
            chart
                .configure_mesh()
                .light_line_style(TRANSPARENT)
                .x_desc("frequency (Hz)")
                .x_label_formatter(&|v| format!("{v}"))
                .y_label_formatter(&|v| format!("{v:.1e}"))
                .draw()?;
            for (i, r) in responses.iter().enumerate() {
                let color = Palette99::pick(i).to_rgba();
                let pts: Vec<(f64, f64)> = r
                    .frequencies
                    .iter()
                    .zip(&r.gains)
                    .map(|(f, g)| (*f, g[sig]))
                    .filter(|p| p.1 > 0.0)
                    .collect();
                chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?;
                chart.draw_series(pts.iter().map(|p| Circle::new(*p, 3, color.filled())))?;
                if let Some(e) = &r.exact {
                    let ex: Vec<(f64, f64)> = r
                        .frequencies
                        .iter()
                        .zip(e)
                        .map(|(f, v)| (*f, v[sig]))
                        .collect();
                    chart.draw_series(DashedLineSeries::new(ex, 6, 4, BLACK.stroke_width(1)))?;
                }
            }
        }
        root.present()?;
    }
    Ok(svg)
}

const PANELS: [(usize, &str); 3] = [
    (1, "body acceleration |ÿs/y0| (1/s²)"),
    (2, "suspension travel |(ys − yus)/y0| (–)"),
    (3, "tire force |kt(yus − y0)/y0| (N/m)"),
];
