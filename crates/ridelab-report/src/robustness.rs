//! `robustness.svg`: the distribution of the headline indicators per controller over the
//! plants of a [`ridelab_study::robustness::Study`] (box: p5–p95, line: p50, whiskers:
//! min–max).

use plotters::prelude::*;
use ridelab_stats::Summary;
use ridelab_study::robustness::{Columns, Study, HEADLINE};

/// `robustness.svg`: box plots of [`HEADLINE`] per controller.
pub fn figure(study: &Study, results: &Columns) -> anyhow::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1080, 750)).into_drawing_area();
        root.fill(&WHITE)?;
        let (top, body) = root.split_vertically(30);
        top.draw(&Text::new(
            format!(
                "{} plants: box p5–p95, black line the median (p50), whiskers min–max",
                results.len()
            ),
            (70, 8),
            ("sans-serif", 15),
        ))?;
        let panels = body.split_evenly((2, 3));
        let n = study.specs().len();
        for (area, name) in panels.iter().zip(HEADLINE) {
            let sums = (0..n)
                .map(|c| results.column(c, name).map(|col| Summary::of(&col)))
                .collect::<std::io::Result<Vec<Summary>>>()?;
            let (lo, hi) = sums
                .iter()
                .filter(|s| s.count > 0)
                .fold((f64::INFINITY, 0.0f64), |(a, b), s| {
                    (a.min(s.min), b.max(s.max))
                });
            if !(lo.is_finite() && hi > 0.0) {
                continue;
            }
            let unit = ridelab_study::units::indicator_unit(name).unwrap_or("");
            let names: Vec<&str> = study.specs().iter().map(|s| s.kind().name()).collect();
            let log = lo > 0.0 && hi / lo > 30.0;
            let caption = format!("{name} ({unit}){}", if log { ", log axis" } else { "" });
            let mut b = ChartBuilder::on(area);
            b.caption(caption, ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(28)
                .y_label_area_size(64);
            let xr = -0.5f64..(n as f64 - 0.5);
            let fmt_x = |v: &f64| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < names.len() {
                    names[i as usize].to_string()
                } else {
                    String::new()
                }
            };
            macro_rules! boxes {
                ($chart:expr) => {{
                    let mut chart = $chart;
                    chart
                        .configure_mesh()
                        .light_line_style(TRANSPARENT)
                        .x_labels(n)
                        .x_label_formatter(&fmt_x)
                        .y_label_formatter(&|v| crate::common::axis_tick(*v))
                        .disable_x_mesh()
                        .draw()?;
                    for (c, s) in sums.iter().enumerate() {
                        if s.count == 0 {
                            continue;
                        }
                        let x = c as f64;
                        let color = Palette99::pick(c).to_rgba();
                        chart.draw_series(std::iter::once(Rectangle::new(
                            [(x - 0.3, s.p5), (x + 0.3, s.p95)],
                            color.mix(0.35).filled(),
                        )))?;
                        chart.draw_series(std::iter::once(PathElement::new(
                            vec![(x - 0.3, s.p50), (x + 0.3, s.p50)],
                            BLACK.stroke_width(2),
                        )))?;
                        chart.draw_series(std::iter::once(PathElement::new(
                            vec![(x, s.min), (x, s.max)],
                            color.stroke_width(1),
                        )))?;
                    }
                }};
            }
            if log {
                boxes!(b.build_cartesian_2d(xr, (lo / 1.2..hi * 1.2).log_scale())?);
            } else {
                let pad = 0.05 * (hi - lo).max(hi.abs() * 1e-3);
                boxes!(b.build_cartesian_2d(xr, (lo - pad)..(hi + pad))?);
            }
        }
        root.present()?;
    }
    Ok(svg)
}
