//! Scatter matrices: the pairwise projections of point sets in several dimensions (e.g.
//! Pareto fronts in their objectives).
//!
//! The lower triangle holds the scatter plots, the diagonal each dimension's name and the
//! range of each set in it, the upper triangle the legend. Cells of one column share
//! their x axis and cells of one row their y axis, with tick labels along the bottom row
//! and the left column; an axis is logarithmic where the dimension's values are positive
//! and span more than a decade.

use plotters::prelude::*;

use super::svg::{Anchor, Svg, LINE};
use super::{
    axis_ticks, draw_legend, err, fit, fit_range, frame, insert_overlay, legend_layout, Color,
    Drawn, Entry, Glyph, PlotError, Rendered,
};
use crate::format::short;

/// One set of points.
#[derive(Clone, Debug)]
pub struct Cloud {
    /// Legend text.
    pub label: String,
    /// Colour.
    pub color: Color,
    /// The points, one value per dimension each.
    pub points: Vec<Vec<f64>>,
}

/// A marked point, drawn on top of the clouds and named in the legend.
#[derive(Clone, Debug)]
pub struct Mark {
    /// Legend text.
    pub label: String,
    /// Colour.
    pub color: Color,
    /// The point, one value per dimension.
    pub point: Vec<f64>,
    /// A cross (`true`) or a ring (`false`).
    pub cross: bool,
}

/// A scatter matrix (module docs).
#[derive(Clone, Debug)]
pub struct ScatterMatrix {
    /// Width and height (px).
    pub size: u32,
    /// Title above.
    pub title: String,
    /// Dimension names with units.
    pub names: Vec<String>,
    /// The point sets, drawn in order.
    pub clouds: Vec<Cloud>,
    /// Marked points.
    pub marks: Vec<Mark>,
}

const TICK: f64 = 11.0;

impl ScatterMatrix {
    /// Draw it; `id` as for [`super::Plot::render`].
    pub fn render(&self, _id: &str) -> Result<Rendered, PlotError> {
        let n = self.names.len();
        let size = self.size;
        let s = f64::from(size);
        let mut buf = String::new();
        let mut over = Svg::default();
        {
            let root = SVGBackend::with_string(&mut buf, (size, size)).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            let tsize = fit(&self.title, 17.0, s - 16.0, false);
            over.text(
                s / 2.0,
                4.0 + 0.6 * LINE * tsize,
                &self.title,
                tsize,
                Anchor::Middle,
                Color::INK,
                false,
            );
            let top = 4.0 + LINE * tsize + 8.0;
            // margins for the tick labels of the left column and bottom row
            let (left, bottom, right) = (62.0, 26.0, 10.0);
            let cell = ((s - left - right).min(s - top - bottom) / n.max(1) as f64).floor();
            let gap = 8.0;
            let values = |d: usize| {
                self.clouds
                    .iter()
                    .flat_map(move |c| c.points.iter().map(move |p| p[d]))
                    .chain(self.marks.iter().map(move |m| m.point[d]))
            };
            let logs: Vec<bool> = (0..n)
                .map(|d| {
                    let lo = values(d)
                        .filter(|v| v.is_finite())
                        .fold(f64::INFINITY, f64::min);
                    let hi = values(d)
                        .filter(|v| v.is_finite())
                        .fold(f64::NEG_INFINITY, f64::max);
                    lo > 0.0 && hi / lo > 10.0
                })
                .collect();
            let ranges: Vec<(f64, f64)> = (0..n).map(|d| fit_range(values(d), logs[d])).collect();
            let inner = cell - gap;
            let xt: Vec<Drawn> = (0..n)
                .map(|d| Drawn {
                    range: ranges[d],
                    log: logs[d],
                    ticks: axis_ticks(ranges[d], logs[d], (0.0, inner), true, TICK),
                })
                .collect();
            let yt: Vec<Drawn> = (0..n)
                .map(|d| Drawn {
                    range: ranges[d],
                    log: logs[d],
                    ticks: axis_ticks(ranges[d], logs[d], (inner, 0.0), false, TICK),
                })
                .collect();
            let origin = |r: usize, c: usize| (left + c as f64 * cell, top + r as f64 * cell);
            for r in 0..n {
                for c in 0..n {
                    let (cx, cy) = origin(r, c);
                    if r == c {
                        self.diagonal(&mut over, (cx + gap / 2.0, cy + gap / 2.0, inner, inner), r);
                        continue;
                    }
                    if c > r {
                        continue;
                    }
                    // the cell's plot area is (cx + gap/2, cy + gap/2, inner, inner); the chart's
                    // area adds the label strips of the bottom row and the left column
                    let (la, ba) = (
                        if c == 0 { left - 2.0 } else { 0.0 },
                        if r == n - 1 { bottom } else { 0.0 },
                    );
                    let area = root.clone().shrink(
                        (
                            (cx + gap / 2.0 - la).round() as i32,
                            (cy + gap / 2.0).round() as i32,
                        ),
                        ((inner + la).round() as u32, (inner + ba).round() as u32),
                    );
                    let (mut xd, mut yd) = (xt[c].clone(), yt[r].clone());
                    if r != n - 1 {
                        xd.ticks.labels.iter_mut().for_each(String::clear);
                    }
                    if c != 0 {
                        yd.ticks.labels.iter_mut().for_each(String::clear);
                    }
                    let pr = frame(&area, (0, 0), (ba as u32, la as u32), &xd, &yd, TICK, true)?;
                    let (l, t, rr, b) = pr;
                    over.rect((l, t, rr - l, b - t), None, None, Some("plot-area"));
                    for cloud in &self.clouds {
                        let pts: Vec<(f64, f64)> = cloud
                            .points
                            .iter()
                            .filter(|p| ok(p[c], logs[c]) && ok(p[r], logs[r]))
                            .map(|p| (xd.map(p[c], (l, rr)), yd.map(p[r], (b, t))))
                            .collect();
                        over.dots(&pts, 2.2, cloud.color, 0.7);
                    }
                    for m in &self.marks {
                        if ok(m.point[c], logs[c]) && ok(m.point[r], logs[r]) {
                            let q = (xd.map(m.point[c], (l, rr)), yd.map(m.point[r], (b, t)));
                            if m.cross {
                                over.cross(q, 5.5, m.color, 2.5);
                            } else {
                                over.circle(q, 6.0, m.color, Some(2.5));
                            }
                        }
                    }
                }
            }
            // the legend in the upper triangle, right of the first diagonal cell
            let mut entries: Vec<Entry> = self
                .clouds
                .iter()
                .map(|c| Entry {
                    label: c.label.clone(),
                    color: c.color,
                    glyph: Glyph::Dot(3.5),
                })
                .collect();
            entries.extend(self.marks.iter().map(|m| Entry {
                label: m.label.clone(),
                color: m.color,
                glyph: if m.cross {
                    Glyph::Cross
                } else {
                    Glyph::Ring(5.5)
                },
            }));
            if !entries.is_empty() && n > 1 {
                let (x0, y0) = origin(0, 1);
                let avail = s - right - x0 - gap;
                let mut lay = legend_layout(&entries, avail);
                // one entry a row when that fits above the second row's diagonal cell
                let one_per_row = legend_layout(&entries[..1], avail);
                if one_per_row.height * entries.len() as f64 <= cell * (n as f64 - 1.0) - gap {
                    lay = stacked(&entries, avail);
                }
                draw_legend(&mut over, (x0 + gap / 2.0, y0 + gap / 2.0), &lay, &entries);
            }
            root.present().map_err(err)?;
        }
        Ok(Rendered {
            svg: insert_overlay(buf, &over.out),
            notes: Vec::new(),
        })
    }

    /// A diagonal cell: the dimension's name and each set's range.
    fn diagonal(&self, over: &mut Svg, (x, y, w, h): (f64, f64, f64, f64), d: usize) {
        over.rect((x, y, w, h), Some((Color(245, 245, 245), 1.0)), None, None);
        let name = super::wrap2(&self.names[d], w - 10.0, 14.0);
        // centre to centre: a name line to the next 14·LINE, the name to the first range
        // (14 px over 11 px text, whose boxes reach 1.16× their size) 13.5·LINE, a range
        // to the next 12·LINE; the block centred in the cell
        let (name_step, first_step, range_step) = (LINE * 14.0, LINE * 13.5, LINE * 12.0);
        let height = (name.len() as f64 - 1.0) * name_step
            + if self.clouds.is_empty() {
                0.0
            } else {
                first_step + (self.clouds.len() as f64 - 1.0) * range_step
            };
        let mut cy = y + h / 2.0 - height / 2.0;
        for (k, part) in name.iter().enumerate() {
            if k > 0 {
                cy += name_step;
            }
            let nsize = fit(part, 14.0, w - 10.0, false);
            over.text(
                x + w / 2.0,
                cy,
                part,
                nsize,
                Anchor::Middle,
                Color::INK,
                false,
            );
        }
        for (i, c) in self.clouds.iter().enumerate() {
            let lo = c.points.iter().map(|p| p[d]).fold(f64::INFINITY, f64::min);
            let hi = c
                .points
                .iter()
                .map(|p| p[d])
                .fold(f64::NEG_INFINITY, f64::max);
            cy += if i == 0 { first_step } else { range_step };
            let text = if self.clouds.len() == 1 {
                format!("{}: {} … {}", c.label, short(lo, 4), short(hi, 4))
            } else {
                format!("{} … {}", short(lo, 4), short(hi, 4))
            };
            let size = fit(&text, 11.0, w - 10.0, false);
            over.text(x + w / 2.0, cy, &text, size, Anchor::Middle, c.color, false);
        }
    }
}

fn ok(v: f64, log: bool) -> bool {
    v.is_finite() && (!log || v > 0.0)
}

/// Entries one per row.
fn stacked(entries: &[Entry], avail: f64) -> super::LegendLayout {
    // a width of one entry forces a row per entry
    let widest = entries
        .iter()
        .map(|e| legend_layout(std::slice::from_ref(e), avail).width)
        .fold(0.0, f64::max);
    legend_layout(entries, widest.min(avail))
}
