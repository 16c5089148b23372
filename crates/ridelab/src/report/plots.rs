//! Figures as SVG text, drawn with `plotters`' SVG backend.
//!
//! No font is read: the SVG backend writes `<text>` elements with `font-family:
//! sans-serif` and `text-anchor`, and the browser lays the text out. `plotters` only
//! *estimates* text extents (its built-in `naive` font metrics: its `ttf` and `ab_glyph`
//! features are off), so building and running need no font files and no fontconfig.
//!
//! Long traces are reduced to their per-pixel envelope ([`envelope`]): for each of a
//! panel's horizontal buckets the minimum and the maximum are kept, in time order, so a
//! chattering signal still shows its full band; zoomed panels show every sample.

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

pub use plotters::style::RGBColor;

/// The drawing area type of every figure.
type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// A plotters error (an SVG backend error is an `io::Error`).
fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow::anyhow!("plot: {e}")
}

/// Font family of every text.
pub const FONT: &str = "sans-serif";

/// The passive car.
pub const PASSIVE: RGBColor = RGBColor(120, 120, 120);
/// SMC with the paper's gain.
pub const SMC: RGBColor = RGBColor(214, 39, 40);
/// HOSMC with the paper's gains.
pub const HOSMC: RGBColor = RGBColor(31, 119, 180);
/// SMC with the tuned gain.
pub const SMC_TUNED: RGBColor = RGBColor(255, 127, 14);
/// HOSMC with the tuned gains.
pub const HOSMC_TUNED: RGBColor = RGBColor(44, 160, 44);
/// Road, reference lines.
pub const INK: RGBColor = RGBColor(30, 30, 30);
/// The disturbance.
pub const PURPLE: RGBColor = RGBColor(148, 103, 189);

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// Straight segments between points.
    Line,
    /// A zero-order hold: horizontal until the next point.
    Steps,
    /// Markers only (circle of this radius in px).
    Points(u32),
    /// Segments and markers.
    LinePoints(u32),
    /// A dashed line.
    Dashed,
}

/// A series of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text (`None`: not in the legend).
    pub label: Option<String>,
    /// Colour.
    pub color: RGBColor,
    /// Line width (px).
    pub width: u32,
    /// How it is drawn.
    pub style: Style,
    /// Points in data coordinates.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A line series.
    pub fn line(label: &str, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: (!label.is_empty()).then(|| label.to_string()),
            color,
            width: 2,
            style: Style::Line,
            points,
        }
    }

    /// The same with another style.
    pub fn styled(mut self, style: Style) -> Self {
        self.style = style;
        self
    }

    /// The same with another width.
    pub fn width(mut self, w: u32) -> Self {
        self.width = w;
        self
    }
}

/// One axis.
#[derive(Clone, Debug, Default)]
pub struct Axis {
    /// Description with unit, e.g. `t (s)`.
    pub desc: String,
    /// Fixed range (`None`: the data's, padded).
    pub range: Option<(f64, f64)>,
    /// Logarithmic.
    pub log: bool,
}

impl Axis {
    /// A linear axis fitted to the data.
    pub fn new(desc: &str) -> Self {
        Self {
            desc: desc.into(),
            ..Self::default()
        }
    }
    /// A fixed range.
    pub fn range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }
    /// A logarithmic axis.
    pub fn log(mut self) -> Self {
        self.log = true;
        self
    }
}

/// Where the legend goes.
pub use plotters::chart::SeriesLabelPosition as LegendAt;

/// One chart.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// The series, drawn in order (the last on top).
    pub series: Vec<Series>,
    /// Legend position (`None`: no legend).
    pub legend: Option<LegendAt>,
    /// Shade this x interval (e.g. the zoom window shown in the next panel).
    pub shade: Option<(f64, f64)>,
}

impl Panel {
    /// A panel with a legend in the upper right corner.
    pub fn new(title: &str, x: Axis, y: Axis, series: Vec<Series>) -> Self {
        Self {
            title: title.into(),
            x,
            y,
            series,
            legend: Some(LegendAt::UpperRight),
            shade: None,
        }
    }
    /// Move or remove the legend.
    pub fn legend(mut self, at: Option<LegendAt>) -> Self {
        self.legend = at;
        self
    }
    /// Shade an x interval.
    pub fn shade(mut self, lo: f64, hi: f64) -> Self {
        self.shade = Some((lo, hi));
        self
    }
}

/// A tick value that is zero but for rounding (below `1e-9` of the axis span) as 0.
fn snap(v: f64, span: f64) -> f64 {
    if v.abs() < 1e-9 * span {
        0.0
    } else {
        v
    }
}

/// A tick label on an axis of this span: powers of ten as `10ⁿ` on a log axis.
fn axis_tick(v: f64, span: f64, log: bool) -> String {
    if log && v > 0.0 {
        let e = v.log10();
        if (e - e.round()).abs() < 1e-9 {
            return power_of_ten(e.round() as i32);
        }
        return tick(v);
    }
    tick(snap(v, span))
}

/// `10ⁿ` with superscript digits.
pub fn power_of_ten(n: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if n < 0 {
        s.push('⁻');
    }
    for d in n.unsigned_abs().to_string().chars() {
        s.push(SUP[d.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// Tick label: a short decimal form.
pub fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.0e}");
        return s.replace("e-", "e\u{2212}");
    }
    let s = if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    };
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    s.replace('-', "\u{2212}")
}

/// The data range of `points` along one coordinate, padded by 5 % (multiplicatively on
/// a log axis); a degenerate range is widened.
fn fit(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (0.1, 10.0) } else { (-1.0, 1.0) };
    }
    if log {
        let (l, h) = (lo.log10(), hi.log10());
        let pad = ((h - l) * 0.05).max(0.05);
        (10f64.powf(l - pad), 10f64.powf(h + pad))
    } else {
        let span = hi - lo;
        let pad = if span > 0.0 {
            span * 0.05
        } else if lo != 0.0 {
            lo.abs() * 0.1
        } else {
            1.0
        };
        (lo - pad, hi + pad)
    }
}

/// The per-bucket envelope of `(x, y)` restricted to `x ∈ [x0, x1]`: with more than
/// `2·buckets` points, each of `buckets` equal x intervals keeps its minimum and maximum
/// in time order (plus the first and last point); otherwise every point is kept.
pub fn envelope(x: &[f64], y: &[f64], x0: f64, x1: f64, buckets: usize) -> Vec<(f64, f64)> {
    let idx: Vec<usize> = (0..x.len().min(y.len()))
        .filter(|&i| x[i] >= x0 && x[i] <= x1)
        .collect();
    if idx.len() <= 2 * buckets.max(1) {
        return idx.iter().map(|&i| (x[i], y[i])).collect();
    }
    let mut out = Vec::with_capacity(2 * buckets + 2);
    let width = (x1 - x0) / buckets as f64;
    let mut j = 0;
    out.push((x[idx[0]], y[idx[0]]));
    for b in 0..buckets {
        let end = if b + 1 == buckets {
            f64::INFINITY
        } else {
            x0 + (b + 1) as f64 * width
        };
        let (mut imin, mut imax) = (usize::MAX, usize::MAX);
        while j < idx.len() && x[idx[j]] < end {
            let i = idx[j];
            if imin == usize::MAX || y[i] < y[imin] {
                imin = i;
            }
            if imax == usize::MAX || y[i] > y[imax] {
                imax = i;
            }
            j += 1;
        }
        if imin == usize::MAX {
            continue;
        }
        let (a, b) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push((x[a], y[a]));
        if b != a {
            out.push((x[b], y[b]));
        }
    }
    let last = idx[idx.len() - 1];
    out.push((x[last], y[last]));
    out
}

/// Every sample of `x ∈ [x0, x1]` (for zoomed panels).
pub fn window(x: &[f64], y: &[f64], x0: f64, x1: f64) -> Vec<(f64, f64)> {
    x.iter()
        .zip(y)
        .filter(|(t, _)| **t >= x0 - 1e-12 && **t <= x1 + 1e-12)
        .map(|(t, v)| (*t, *v))
        .collect()
}

/// A zero-order hold drawn as a staircase.
fn staircase(p: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * p.len());
    for (i, &(x, y)) in p.iter().enumerate() {
        if i > 0 {
            out.push((x, p[i - 1].1));
        }
        out.push((x, y));
    }
    out
}

/// Fraction of the data's height added above it for a legend at the top.
const LEGEND_ROOM: f64 = 0.32;

/// Draw one panel on `area`.
pub fn draw_panel(area: &Area, p: &Panel) -> anyhow::Result<()> {
    let (x0, x1) = p.x.range.unwrap_or_else(|| {
        fit(
            p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0)),
            p.x.log,
        )
    });
    let (y0, y1) = p.y.range.unwrap_or_else(|| {
        let (lo, hi) = fit(
            p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1)),
            p.y.log,
        );
        // room for a legend at the top, above the data
        let top = matches!(
            p.legend,
            Some(LegendAt::UpperRight | LegendAt::UpperLeft | LegendAt::UpperMiddle)
        ) && p.series.iter().any(|s| s.label.is_some());
        match (top, p.y.log) {
            (false, _) => (lo, hi),
            (true, false) => (lo, hi + LEGEND_ROOM * (hi - lo)),
            (true, true) => (lo, hi * (hi / lo).powf(LEGEND_ROOM)),
        }
    });
    match (p.x.log, p.y.log) {
        (false, false) => draw_in(area, p, x0..x1, y0..y1),
        (true, false) => draw_in(area, p, (x0..x1).log_scale(), y0..y1),
        (false, true) => draw_in(area, p, x0..x1, (y0..y1).log_scale()),
        (true, true) => draw_in(area, p, (x0..x1).log_scale(), (y0..y1).log_scale()),
    }
}

fn draw_in<X, Y>(area: &Area, p: &Panel, x: X, y: Y) -> anyhow::Result<()>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FONT, 17))
        .margin(8)
        .margin_right(16)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    let xr = chart.x_range();
    let yr = chart.y_range();
    let xspan = (xr.end - xr.start).abs();
    let yspan = (yr.end - yr.start).abs();
    let (xlog, ylog) = (p.x.log, p.y.log);
    if let Some((a, b)) = p.shade {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a.max(xr.start), yr.start), (b.min(xr.end), yr.end)],
                RGBColor(255, 215, 0).mix(0.25).filled(),
            )))
            .map_err(err)?;
    }
    chart
        .configure_mesh()
        .x_desc(p.x.desc.as_str())
        .y_desc(p.y.desc.as_str())
        .x_labels(8)
        .y_labels(7)
        .x_label_formatter(&|v| axis_tick(*v, xspan, xlog))
        .y_label_formatter(&|v| axis_tick(*v, yspan, ylog))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(err)?;
    let inside = |q: &(f64, f64)| {
        q.0 >= xr.start.min(xr.end)
            && q.0 <= xr.end.max(xr.start)
            && q.1.is_finite()
            && (q.0.is_finite())
    };
    for s in &p.series {
        let color = s.color;
        let stroke = color.stroke_width(s.width);
        let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(inside).collect();
        let anno = match s.style {
            Style::Line => chart
                .draw_series(LineSeries::new(pts, stroke))
                .map_err(err)?,
            Style::Steps => chart
                .draw_series(LineSeries::new(staircase(&pts), stroke))
                .map_err(err)?,
            Style::Dashed => chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, stroke))
                .map_err(err)?,
            Style::Points(r) => chart
                .draw_series(pts.iter().map(|&q| Circle::new(q, r, color.filled())))
                .map_err(err)?,
            Style::LinePoints(r) => {
                chart
                    .draw_series(LineSeries::new(pts.clone(), stroke))
                    .map_err(err)?;
                chart
                    .draw_series(pts.iter().map(|&q| Circle::new(q, r, color.filled())))
                    .map_err(err)?
            }
        };
        if let Some(label) = &s.label {
            let style = s.style;
            anno.label(label.as_str()).legend(move |(x, y)| {
                let e: DynElement<'static, SVGBackend, (i32, i32)> = match style {
                    Style::Points(r) => {
                        Circle::new((x + 10, y), r.max(3), color.filled()).into_dyn()
                    }
                    Style::Dashed => {
                        DashedPathElement::new(vec![(x, y), (x + 22, y)], 6, 4, stroke).into_dyn()
                    }
                    _ => PathElement::new(vec![(x, y), (x + 22, y)], stroke).into_dyn(),
                };
                e
            });
        }
    }
    if let Some(at) = &p.legend {
        if p.series.iter().any(|s| s.label.is_some()) {
            chart
                .configure_series_labels()
                .position(at.clone())
                .margin(6)
                .legend_area_size(28)
                .background_style(WHITE.mix(0.88))
                .border_style(RGBColor(180, 180, 180))
                .label_font((FONT, 13))
                .draw()
                .map_err(err)?;
        }
    }
    Ok(())
}

/// An SVG document of `size` px on white, with an optional title above what `draw`
/// draws on the area below it.
fn svg_document(
    size: (u32, u32),
    title: Option<&str>,
    draw: impl FnOnce(Area) -> anyhow::Result<()>,
) -> anyhow::Result<String> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let area = match title {
            Some(t) => root.titled(t, (FONT, 19)).map_err(err)?,
            None => root.clone(),
        };
        draw(area)?;
        root.present().map_err(err)?;
    }
    Ok(buf)
}

/// Render a figure: an optional title and panels side by side, with relative widths.
pub fn row(
    size: (u32, u32),
    title: Option<&str>,
    panels: &[(Panel, u32)],
) -> anyhow::Result<String> {
    svg_document(size, title, |area| {
        let total: u32 = panels.iter().map(|p| p.1).sum();
        let (w, _) = area.dim_in_pixel();
        let mut rest = area;
        for (i, (panel, weight)) in panels.iter().enumerate() {
            if i + 1 == panels.len() {
                draw_panel(&rest, panel)?;
            } else {
                let px = (w as u64 * *weight as u64 / total as u64) as i32;
                let (left, right) = rest.split_horizontally(px);
                draw_panel(&left, panel)?;
                rest = right;
            }
        }
        Ok(())
    })
}

/// Render a figure: an optional title and a `rows × cols` grid of panels (row-major).
pub fn grid(
    size: (u32, u32),
    title: Option<&str>,
    cols: usize,
    panels: &[Panel],
) -> anyhow::Result<String> {
    svg_document(size, title, |area| {
        let rows = panels.len().div_ceil(cols);
        for (cell, panel) in area.split_evenly((rows, cols)).iter().zip(panels) {
            draw_panel(cell, panel)?;
        }
        Ok(())
    })
}

/// One group of a bar chart: a title, a unit, and one value per category.
#[derive(Clone, Debug)]
pub struct BarGroup {
    /// Title (the indicator).
    pub title: String,
    /// Axis description with unit.
    pub unit: String,
    /// One value per category.
    pub values: Vec<f64>,
}

/// Bar charts, one panel per group, in a grid; categories share colours and a legend
/// row at the top.
pub fn bars(
    size: (u32, u32),
    title: &str,
    categories: &[(String, RGBColor)],
    groups: &[BarGroup],
    cols: usize,
    value_text: impl Fn(f64) -> String,
) -> anyhow::Result<String> {
    svg_document(size, Some(title), |area| {
        let (legend, body) = area.split_vertically(34);
        // legend row
        let (w, _) = legend.dim_in_pixel();
        let slot = w as i32 / categories.len().max(1) as i32;
        for (i, (name, color)) in categories.iter().enumerate() {
            let x = i as i32 * slot + 20;
            legend
                .draw(&Rectangle::new([(x, 8), (x + 18, 24)], color.filled()))
                .map_err(err)?;
            legend
                .draw(&Text::new(
                    name.clone(),
                    (x + 24, 10),
                    (FONT, 14).into_font().color(&INK),
                ))
                .map_err(err)?;
        }
        let rows = groups.len().div_ceil(cols);
        for (cell, g) in body.split_evenly((rows, cols)).iter().zip(groups) {
            let n = g.values.len();
            let top = g.values.iter().fold(0f64, |m, v| m.max(*v));
            let top = if top > 0.0 { top * 1.18 } else { 1.0 };
            let mut chart = ChartBuilder::on(cell)
                .caption(&g.title, (FONT, 16))
                .margin(10)
                .x_label_area_size(10)
                .y_label_area_size(64)
                .build_cartesian_2d(0f64..n as f64, 0f64..top)
                .map_err(err)?;
            chart
                .configure_mesh()
                .disable_x_mesh()
                .disable_x_axis()
                .y_desc(g.unit.as_str())
                .y_labels(6)
                .y_label_formatter(&|v| tick(*v))
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 14))
                .light_line_style(RGBColor(235, 235, 235))
                .bold_line_style(RGBColor(215, 215, 215))
                .draw()
                .map_err(err)?;
            chart
                .draw_series(g.values.iter().enumerate().map(|(i, &v)| {
                    Rectangle::new(
                        [(i as f64 + 0.15, 0.0), (i as f64 + 0.85, v.max(0.0))],
                        categories[i % categories.len()].1.filled(),
                    )
                }))
                .map_err(err)?;
            chart
                .draw_series(g.values.iter().enumerate().map(|(i, &v)| {
                    Text::new(
                        value_text(v),
                        (i as f64 + 0.5, v.max(0.0) + top * 0.02),
                        (FONT, 14).into_font().color(&INK).pos(
                            plotters::style::text_anchor::Pos::new(
                                plotters::style::text_anchor::HPos::Center,
                                plotters::style::text_anchor::VPos::Bottom,
                            ),
                        ),
                    )
                }))
                .map_err(err)?;
        }
        Ok(())
    })
}

/// A marked point of a scatter matrix (drawn on top of the cloud, in the legend).
#[derive(Clone, Debug)]
pub struct Mark {
    /// Legend text.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// The point, one value per dimension.
    pub point: Vec<f64>,
    /// Marker: `true` a cross, `false` a large circle.
    pub cross: bool,
}

/// A scatter matrix of `points` (one vector per member) over the named dimensions: the
/// lower triangle holds the pairwise scatter plots, the diagonal the dimension's name
/// and range, the upper triangle the legend.
pub fn scatter_matrix(
    size: u32,
    title: &str,
    names: &[String],
    points: &[Vec<f64>],
    color: RGBColor,
    marks: &[Mark],
) -> anyhow::Result<String> {
    let n = names.len();
    svg_document((size, size), Some(title), |area| {
        let values = |d: usize| {
            points
                .iter()
                .map(move |p| p[d])
                .chain(marks.iter().map(move |m| m.point[d]))
        };
        // a log axis for a dimension that is positive and spans more than a decade
        let logs: Vec<bool> = (0..n)
            .map(|d| {
                let lo = values(d).fold(f64::INFINITY, f64::min);
                let hi = values(d).fold(f64::NEG_INFINITY, f64::max);
                lo > 0.0 && hi / lo > 10.0
            })
            .collect();
        let ranges: Vec<(f64, f64)> = (0..n).map(|d| fit(values(d), logs[d])).collect();
        let cells = area.split_evenly((n, n));
        for r in 0..n {
            for c in 0..n {
                let cell = &cells[r * n + c];
                if r == c {
                    let (w, h) = cell.dim_in_pixel();
                    cell.draw(&Rectangle::new(
                        [(4, 4), (w as i32 - 4, h as i32 - 4)],
                        RGBColor(245, 245, 245).filled(),
                    ))
                    .map_err(err)?;
                    let lo = points.iter().map(|p| p[r]).fold(f64::INFINITY, f64::min);
                    let hi = points
                        .iter()
                        .map(|p| p[r])
                        .fold(f64::NEG_INFINITY, f64::max);
                    let center = plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Center,
                        plotters::style::text_anchor::VPos::Center,
                    );
                    cell.draw(&Text::new(
                        names[r].clone(),
                        (w as i32 / 2, h as i32 / 2 - 12),
                        (FONT, 17).into_font().color(&INK).pos(center),
                    ))
                    .map_err(err)?;
                    cell.draw(&Text::new(
                        format!("front: {} … {}", tick(lo), tick(hi)),
                        (w as i32 / 2, h as i32 / 2 + 14),
                        (FONT, 12).into_font().color(&INK).pos(center),
                    ))
                    .map_err(err)?;
                    continue;
                }
                if c > r {
                    if r == 0 && c == 2.min(n - 1) {
                        // legend across the free top row, from the third cell on
                        let mut y = 14;
                        let entries = std::iter::once(("front member".to_string(), color, None))
                            .chain(
                                marks
                                    .iter()
                                    .map(|m| (m.label.clone(), m.color, Some(m.cross))),
                            );
                        for (label, col, cross) in entries {
                            match cross {
                                None => cell
                                    .draw(&Circle::new((14, y), 3, col.filled()))
                                    .map_err(err)?,
                                Some(true) => cell
                                    .draw(&Cross::new((14, y), 6, col.stroke_width(3)))
                                    .map_err(err)?,
                                Some(false) => cell
                                    .draw(&Circle::new((14, y), 6, col.stroke_width(3)))
                                    .map_err(err)?,
                            }
                            cell.draw(&Text::new(
                                label,
                                (28, y - 8),
                                (FONT, 15).into_font().color(&INK),
                            ))
                            .map_err(err)?;
                            y += 26;
                        }
                    }
                    continue;
                }
                let (xr, yr) = (ranges[c], ranges[r]);
                let cloud: Vec<(f64, f64)> = points.iter().map(|p| (p[c], p[r])).collect();
                let cell_marks: Vec<((f64, f64), &Mark)> = marks
                    .iter()
                    .map(|m| ((m.point[c], m.point[r]), m))
                    .collect();
                let axes = CellAxes {
                    bottom: r == n - 1,
                    left: c == 0,
                    xlog: logs[c],
                    ylog: logs[r],
                };
                let (x, y) = ((xr.0..xr.1), (yr.0..yr.1));
                match (logs[c], logs[r]) {
                    (false, false) => scatter_cell(cell, x, y, axes, &cloud, color, &cell_marks),
                    (true, false) => {
                        scatter_cell(cell, x.log_scale(), y, axes, &cloud, color, &cell_marks)
                    }
                    (false, true) => {
                        scatter_cell(cell, x, y.log_scale(), axes, &cloud, color, &cell_marks)
                    }
                    (true, true) => scatter_cell(
                        cell,
                        x.log_scale(),
                        y.log_scale(),
                        axes,
                        &cloud,
                        color,
                        &cell_marks,
                    ),
                }?;
            }
        }
        Ok(())
    })
}

/// Where a cell of a scatter matrix is, and its kind of axes.
#[derive(Clone, Copy)]
struct CellAxes {
    /// In the bottom row (x tick labels).
    bottom: bool,
    /// In the left column (y tick labels).
    left: bool,
    xlog: bool,
    ylog: bool,
}

/// One scatter plot of a scatter matrix.
fn scatter_cell<X, Y>(
    cell: &Area,
    x: X,
    y: Y,
    axes: CellAxes,
    cloud: &[(f64, f64)],
    color: RGBColor,
    marks: &[((f64, f64), &Mark)],
) -> anyhow::Result<()>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(cell)
        .margin(4)
        .x_label_area_size(if axes.bottom { 26 } else { 0 })
        .y_label_area_size(if axes.left { 52 } else { 0 })
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let (xspan, yspan) = ((xr.end - xr.start).abs(), (yr.end - yr.start).abs());
    chart
        .configure_mesh()
        .x_labels(4)
        .y_labels(4)
        .x_label_formatter(&|v| axis_tick(*v, xspan, axes.xlog))
        .y_label_formatter(&|v| axis_tick(*v, yspan, axes.ylog))
        .label_style((FONT, 11))
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(
            cloud
                .iter()
                .map(|&q| Circle::new(q, 2, color.mix(0.7).filled())),
        )
        .map_err(err)?;
    for (q, m) in marks {
        if m.cross {
            chart
                .draw_series(std::iter::once(Cross::new(*q, 6, m.color.stroke_width(3))))
                .map_err(err)?;
        } else {
            chart
                .draw_series(std::iter::once(Circle::new(*q, 6, m.color.stroke_width(3))))
                .map_err(err)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_keeps_extremes_in_order() {
        let x: Vec<f64> = (0..1000).map(|k| k as f64 * 0.01).collect();
        let y: Vec<f64> = (0..1000)
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 } * (1.0 + k as f64 * 1e-3))
            .collect();
        let e = envelope(&x, &y, 0.0, 10.0, 50);
        assert!(e.len() <= 2 * 50 + 2, "{}", e.len());
        assert!(e.windows(2).all(|w| w[0].0 <= w[1].0));
        let max = e.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let min = e.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert_eq!(max, *y.iter().max_by(|a, b| a.total_cmp(b)).unwrap());
        assert_eq!(min, *y.iter().min_by(|a, b| a.total_cmp(b)).unwrap());
        // short windows keep every sample
        assert_eq!(envelope(&x, &y, 1.0, 1.5, 50).len(), 51);
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.5), "0.5");
        assert_eq!(tick(-2.0), "\u{2212}2");
        assert_eq!(tick(1500.0), "1500");
        assert_eq!(tick(0.0125), "0.0125");
        assert_eq!(tick(1e-4), "1e\u{2212}4");
        assert_eq!(tick(12.5), "12.5");
        assert_eq!(axis_tick(1e-4, 1.0, true), "10⁻⁴");
        assert_eq!(axis_tick(1000.0, 1.0, true), "10³");
        assert_eq!(axis_tick(-1e-17, 0.2, false), "0");
    }

    #[test]
    fn a_figure_is_one_svg_element() {
        let p = Panel::new(
            "sine & <cosine>",
            Axis::new("t (s)"),
            Axis::new("y (m)"),
            vec![Series::line(
                "sin",
                SMC,
                (0..100)
                    .map(|k| (k as f64, (k as f64 * 0.1).sin()))
                    .collect(),
            )],
        );
        let svg = row((600, 300), Some("title"), &[(p.clone(), 2), (p, 1)]).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..60]);
        assert!(svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("sine &amp; &lt;cosine&gt;"));
    }
}
