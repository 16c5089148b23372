//! Figures as SVG text: `plotters` draws the frame of every chart (background, axes, grid
//! lines, tick marks and tick labels, on ticks chosen by [`ticks`]); this module writes
//! the rest itself — data, shaded bands, legends, titles, axis descriptions — with
//! sub-pixel coordinates (plotters' SVG backend rounds to whole pixels, which turns a
//! steep flank into a staircase).
//!
//! What every figure gets without asking:
//!
//! - **No skipped samples.** A line is reduced to the first, lowest, highest and last
//!   point of each pixel column ([`decimate::columns`]), which draws the same pixels as
//!   every sample; [`Style::Steps`] draws a held (zero-order-hold) signal as steps.
//! - **Legends outside the data**, in a band above the plot area (or one legend for the
//!   whole figure, [`Plot::shared_legend`]), their boxes sized by the text-width bound of
//!   [`crate::metrics`], so that no label overflows.
//! - **No hidden line.** A labelled line that lies under a later one over nearly all its
//!   length (at least 90 % of its pixel columns) is drawn dashed on top of it instead, and
//!   [`Rendered::notes`] says so, for the caption.
//! - **Visible bands.** A shaded band narrower than [`MIN_BAND_PX`] is widened to it
//!   around its centre (and a note says so).
//! - **Readable axes.** As many round ticks as the labels allow, every decade on a log
//!   axis ([`ticks`]); [`Scale::Auto`] turns an axis logarithmic when its positive values
//!   span more than [`AUTO_LOG_RATIO`] (a bar panel's more than [`BAR_LOG_RATIO`]: a
//!   bar below 1/20 of the tallest is a sliver); bar charts label each bar and its
//!   category.
//!
//! Every text is drawn as a `<text>` element in `sans-serif`; legend boxes carry
//! `class="legend-box"` inside a `<g class="legend">`, plot areas an invisible
//! `<rect class="plot-area">`, so that `scripts/check-report.sh` can check in a browser
//! that no text leaves its legend box or the figure, and that no legend covers data.

pub mod decimate;
mod scatter;
pub mod svg;
pub mod ticks;

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::prelude::*;

pub use scatter::{Cloud, Mark, ScatterMatrix};
use svg::{Anchor, Svg, LINE};
use ticks::Ticks;

use crate::metrics::text_width;

/// A plotting error (from the SVG backend).
#[derive(Debug, thiserror::Error)]
#[error("plot: {0}")]
pub struct PlotError(pub String);

fn err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError(e.to_string())
}

/// An RGB colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Color(pub u8, pub u8, pub u8);

impl Color {
    /// Text and reference lines.
    pub const INK: Color = Color(30, 30, 30);
    /// `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
    fn rgb(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// A band narrower than this (px) is widened to it.
pub const MIN_BAND_PX: f64 = 6.0;

/// [`Scale::Auto`] is logarithmic when the positive values' max/min exceeds this.
pub const AUTO_LOG_RATIO: f64 = 100.0;

/// The same for bars: a bar below 1/20 of the tallest is a sliver on a linear axis.
pub const BAR_LOG_RATIO: f64 = 20.0;

/// Font sizes (px): figure title, panel title, axis description, tick labels, legend.
const TITLE: f64 = 17.0;
const PANEL_TITLE: f64 = 14.0;
const DESC: f64 = 13.0;
const TICK: f64 = 12.0;
const LEGEND: f64 = 12.0;
/// plotters divides a font size by this when it writes the SVG.
const PLOTTERS_FONT: f64 = 1.24;
/// Tick length (px).
const TICK_LEN: i32 = 5;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// Straight segments between points.
    Line,
    /// A zero-order hold: each value held until the next point.
    Steps,
    /// A dashed line.
    Dashed,
    /// Markers only, circles of this radius (px).
    Points(f64),
    /// Segments and markers.
    LinePoints(f64),
}

/// A series of an xy panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text (`None`: not in the legend).
    pub label: Option<String>,
    /// Colour.
    pub color: Color,
    /// Line width (px).
    pub width: f64,
    /// How it is drawn.
    pub style: Style,
    /// Points in data coordinates (a line's sorted by `x`).
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A line series (`label` empty: not in the legend), 2 px wide.
    pub fn line(label: &str, color: Color, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: (!label.is_empty()).then(|| label.to_string()),
            color,
            width: 2.0,
            style: Style::Line,
            points,
        }
    }

    /// The same with another style.
    pub fn styled(mut self, style: Style) -> Self {
        self.style = style;
        self
    }

    /// The same with another width (px).
    pub fn width(mut self, w: f64) -> Self {
        self.width = w;
        self
    }
}

/// How an axis maps values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Logarithmic (non-positive values are not drawn).
    Log,
    /// Logarithmic when the values are positive and span more than [`AUTO_LOG_RATIO`].
    Auto,
}

/// One axis.
#[derive(Clone, Debug)]
pub struct Axis {
    /// Description with unit, e.g. `t (s)`.
    pub desc: String,
    /// Fixed range (`None`: the data's, padded by 4 %).
    pub range: Option<(f64, f64)>,
    /// Linear, log or automatic.
    pub scale: Scale,
}

impl Axis {
    /// A linear axis fitted to the data.
    pub fn new(desc: &str) -> Self {
        Self {
            desc: desc.into(),
            range: None,
            scale: Scale::Linear,
        }
    }
    /// A fixed range.
    pub fn range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }
    /// A logarithmic axis.
    pub fn log(mut self) -> Self {
        self.scale = Scale::Log;
        self
    }
    /// Logarithmic if the data span decades ([`Scale::Auto`]).
    pub fn auto(mut self) -> Self {
        self.scale = Scale::Auto;
        self
    }
}

/// One bar of a bar panel.
#[derive(Clone, Debug)]
pub struct Bar {
    /// The category (shown under the bar).
    pub category: String,
    /// Colour.
    pub color: Color,
    /// Value.
    pub value: f64,
    /// The value as written above the bar.
    pub text: String,
    /// A range drawn as a whisker over the bar (e.g. the 5th–95th percentiles).
    pub whisker: Option<(f64, f64)>,
}

impl Bar {
    /// A bar of `value` labelled `text`.
    pub fn new(category: &str, color: Color, value: f64, text: String) -> Self {
        Self {
            category: category.into(),
            color,
            value,
            text,
            whisker: None,
        }
    }

    /// The same with a whisker over `[lo, hi]`.
    pub fn whisker(mut self, lo: f64, hi: f64) -> Self {
        self.whisker = Some((lo, hi));
        self
    }
}

#[derive(Clone, Debug)]
enum Body {
    Xy(Vec<Series>),
    Bars(Vec<Bar>),
}

/// One chart.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    x: Axis,
    y: Axis,
    body: Body,
    legend: bool,
    bands: Vec<(f64, f64)>,
}

impl Panel {
    /// An xy chart of `series`, drawn in order (the last on top), with a legend of the
    /// labelled ones above the plot area.
    pub fn xy(title: &str, x: Axis, y: Axis, series: Vec<Series>) -> Self {
        Self {
            title: title.into(),
            x,
            y,
            body: Body::Xy(series),
            legend: true,
            bands: Vec::new(),
        }
    }

    /// A bar chart: one bar per category, its value above it, its category below; `y`
    /// with [`Scale::Auto`] turns logarithmic when the values span decades (a zero value
    /// then shows as `0` without a bar).
    pub fn bars(title: &str, y: Axis, bars: Vec<Bar>) -> Self {
        Self {
            title: title.into(),
            x: Axis::new(""),
            y,
            body: Body::Bars(bars),
            legend: false,
            bands: Vec::new(),
        }
    }

    /// No legend in this panel.
    pub fn no_legend(mut self) -> Self {
        self.legend = false;
        self
    }

    /// Shade the x interval `[lo, hi]` (e.g. the window the next panel shows).
    pub fn band(mut self, lo: f64, hi: f64) -> Self {
        self.bands.push((lo, hi));
        self
    }

    /// The series of an xy panel.
    pub fn series(&self) -> &[Series] {
        match &self.body {
            Body::Xy(s) => s,
            Body::Bars(_) => &[],
        }
    }
}

/// How the panels of a figure are arranged.
#[derive(Clone, Debug)]
enum Layout {
    /// Side by side with relative widths.
    Row(Vec<u32>),
    /// A grid of this many columns, row-major.
    Grid(usize),
}

/// A figure: an optional title, an optional legend for all panels, and panels.
#[derive(Clone, Debug)]
pub struct Plot {
    size: (u32, u32),
    title: Option<String>,
    shared_legend: bool,
    layout: Layout,
    panels: Vec<Panel>,
}

/// Something the drawing did that a caption should say.
#[derive(Clone, Debug, PartialEq)]
pub enum Note {
    /// `series` lay under `under` over nearly all its length; it is drawn dashed on top.
    Hidden {
        /// The panel's title.
        panel: String,
        /// Where the panel is, e.g. `on the left` (empty in a one-panel figure).
        place: String,
        /// The hidden series' label.
        series: String,
        /// The label of the series that covered it.
        under: String,
    },
    /// A band `[lo, hi]` narrower than [`MIN_BAND_PX`] was widened to it.
    Widened {
        /// The panel's title.
        panel: String,
        /// Where the panel is, as for [`Note::Hidden`].
        place: String,
        /// The band.
        lo: f64,
        /// The band.
        hi: f64,
    },
}

/// A drawn figure and what its caption should say about the drawing.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// The SVG document.
    pub svg: String,
    /// Hidden lines redrawn, bands widened.
    pub notes: Vec<Note>,
}

impl Rendered {
    /// The hidden-line notes as one sentence (empty if none), e.g. "Drawn dashed on top,
    /// as another line covers them at this scale: SMC (paper) (under HOSMC (paper)) on the
    /// left."
    pub fn notes_text(&self) -> String {
        // (place, under) → hidden series, in the order found
        let mut groups: Vec<(String, String, Vec<String>)> = Vec::new();
        for n in &self.notes {
            if let Note::Hidden {
                place,
                series,
                under,
                ..
            } = n
            {
                match groups.iter_mut().find(|g| &g.0 == place && &g.1 == under) {
                    Some(g) => g.2.push(series.clone()),
                    None => groups.push((place.clone(), under.clone(), vec![series.clone()])),
                }
            }
        }
        if groups.is_empty() {
            return String::new();
        }
        let parts: Vec<String> = groups
            .iter()
            .map(|(place, under, hidden)| {
                let place = if place.is_empty() {
                    String::new()
                } else {
                    format!(" {place}")
                };
                format!("{} (under {under}){place}", crate::format::and_list(hidden))
            })
            .collect();
        format!(
            "Drawn dashed on top, as another line covers them at this scale: {}.",
            parts.join("; ")
        )
    }

    /// Whether a band had to be widened to [`MIN_BAND_PX`] to be visible.
    pub fn widened(&self) -> bool {
        self.notes.iter().any(|n| matches!(n, Note::Widened { .. }))
    }

    /// Whether the series labelled `series` was found hidden (and drawn dashed on top).
    pub fn series_hidden(&self, series: &str) -> bool {
        self.notes
            .iter()
            .any(|n| matches!(n, Note::Hidden { series: s, .. } if s == series))
    }
}

/// Where panel `i` of `n` side by side is, in words.
fn place_in_row(i: usize, n: usize) -> String {
    match (n, i) {
        (1, _) => String::new(),
        (_, 0) => "on the left".into(),
        (_, i) if i + 1 == n => "on the right".into(),
        (3, 1) => "in the middle".into(),
        (_, i) => format!("in panel {} from the left", i + 1),
    }
}

impl Plot {
    /// Panels side by side, `(panel, relative width)`.
    pub fn row(size: (u32, u32), panels: Vec<(Panel, u32)>) -> Self {
        let (panels, weights) = panels.into_iter().unzip();
        Self {
            size,
            title: None,
            shared_legend: false,
            layout: Layout::Row(weights),
            panels,
        }
    }

    /// Panels in a grid of `cols` columns, row-major.
    pub fn grid(size: (u32, u32), cols: usize, panels: Vec<Panel>) -> Self {
        Self {
            size,
            title: None,
            shared_legend: false,
            layout: Layout::Grid(cols.max(1)),
            panels,
        }
    }

    /// A title above everything.
    pub fn title(mut self, t: &str) -> Self {
        self.title = Some(t.into());
        self
    }

    /// One legend for the whole figure, under its title: every distinct label of the
    /// panels' series once (the panels get none).
    pub fn shared_legend(mut self) -> Self {
        self.shared_legend = true;
        self
    }

    /// Draw the figure; `id` must be unique among the figures of one page (it prefixes
    /// the SVG ids).
    pub fn render(&self, id: &str) -> Result<Rendered, PlotError> {
        let (w, h) = self.size;
        let mut buf = String::new();
        let mut over = Svg::default();
        let mut notes = Vec::new();
        {
            let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            let mut top = 4.0;
            if let Some(t) = &self.title {
                let size = fit(t, TITLE, f64::from(w) - 16.0, false);
                over.text(
                    f64::from(w) / 2.0,
                    top + 0.6 * LINE * size,
                    t,
                    size,
                    Anchor::Middle,
                    Color::INK,
                    false,
                );
                top += LINE * size + 6.0;
            }
            if self.shared_legend {
                let mut entries: Vec<Entry> = Vec::new();
                for p in &self.panels {
                    for e in entries_of(p.series()) {
                        if !entries.iter().any(|x| x.label == e.label) {
                            entries.push(e);
                        }
                    }
                }
                if !entries.is_empty() {
                    let lay = legend_layout(&entries, f64::from(w) - 24.0);
                    let x = (f64::from(w) - lay.width) / 2.0;
                    draw_legend(&mut over, (x, top), &lay, &entries);
                    top += lay.height + 8.0;
                }
            }
            let area = (0.0, top, f64::from(w), f64::from(h) - top);
            let rects = self.rects(area);
            for (i, (panel, rect)) in self.panels.iter().zip(rects).enumerate() {
                let ctx = PanelCtx {
                    root: &root,
                    id: format!("{id}-{i}"),
                    legend: panel.legend && !self.shared_legend,
                    place: self.place(i),
                };
                match &panel.body {
                    Body::Xy(series) => draw_xy(&ctx, rect, panel, series, &mut over, &mut notes)?,
                    Body::Bars(bars) => draw_bars(&ctx, rect, panel, bars, &mut over)?,
                }
            }
            root.present().map_err(err)?;
        }
        Ok(Rendered {
            svg: insert_overlay(buf, &over.out),
            notes,
        })
    }

    /// Where panel `i` is, in words (empty for a lone panel).
    fn place(&self, i: usize) -> String {
        match &self.layout {
            Layout::Row(w) => place_in_row(i, w.len()),
            Layout::Grid(cols) => {
                let rows = self.panels.len().div_ceil(*cols);
                match (rows, *cols) {
                    (1, n) => place_in_row(i, n),
                    (2, 2) => [
                        "in the top-left panel",
                        "in the top-right panel",
                        "in the bottom-left panel",
                        "in the bottom-right panel",
                    ][i]
                        .to_string(),
                    _ => format!("in row {}, column {}", i / cols + 1, i % cols + 1),
                }
            }
        }
    }

    /// The panels' rectangles `(x, y, w, h)` in `area`.
    fn rects(&self, (x, y, w, h): (f64, f64, f64, f64)) -> Vec<(f64, f64, f64, f64)> {
        match &self.layout {
            Layout::Row(weights) => {
                let total: u32 = weights.iter().sum::<u32>().max(1);
                let mut left = x;
                weights
                    .iter()
                    .map(|wt| {
                        let pw = (w * f64::from(*wt) / f64::from(total)).floor();
                        let r = (left, y, pw, h);
                        left += pw;
                        r
                    })
                    .collect()
            }
            Layout::Grid(cols) => {
                let rows = self.panels.len().div_ceil(*cols).max(1);
                let (cw, ch) = ((w / *cols as f64).floor(), (h / rows as f64).floor());
                (0..self.panels.len())
                    .map(|i| {
                        let (r, c) = (i / cols, i % cols);
                        (x + c as f64 * cw, y + r as f64 * ch, cw, ch)
                    })
                    .collect()
            }
        }
    }
}

/// Put `overlay` just before the closing `</svg>`.
fn insert_overlay(mut svg: String, overlay: &str) -> String {
    if let Some(end) = svg.rfind("</svg>") {
        svg.insert_str(end, overlay);
    }
    svg
}

/// The largest font size ≤ `size` (and ≥ 9) at which `text` fits in `width`.
pub fn fit(text: &str, size: f64, width: f64, bold: bool) -> f64 {
    let w = text_width(text, size, bold);
    if w <= width {
        size
    } else {
        (size * width / w).max(9.0)
    }
}

/// What a panel is drawn with.
struct PanelCtx<'a, 'b> {
    root: &'a DrawingArea<SVGBackend<'b>, Shift>,
    id: String,
    legend: bool,
    place: String,
}

// -- legends ------------------------------------------------------------------------

/// A legend's glyph.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Glyph {
    Line(f64),
    LineDot(f64, f64),
    Dashed(f64),
    Dot(f64),
    Ring(f64),
    Cross,
}

/// One legend entry.
#[derive(Clone, Debug)]
pub(crate) struct Entry {
    pub label: String,
    pub color: Color,
    pub glyph: Glyph,
}

fn glyph_of(s: &Series) -> Glyph {
    match s.style {
        Style::Line | Style::Steps => Glyph::Line(s.width.max(1.5)),
        Style::Dashed => Glyph::Dashed(s.width.max(1.5)),
        Style::Points(r) => Glyph::Dot(r.max(3.0)),
        Style::LinePoints(r) => Glyph::LineDot(s.width.max(1.5), r.max(3.0)),
    }
}

fn entries_of(series: &[Series]) -> Vec<Entry> {
    series
        .iter()
        .filter_map(|s| {
            s.label.as_ref().map(|l| Entry {
                label: l.clone(),
                color: s.color,
                glyph: glyph_of(s),
            })
        })
        .collect()
}

/// Where each entry goes in a legend box.
pub(crate) struct LegendLayout {
    /// `(entry, x offset, row)`.
    places: Vec<(usize, f64, usize)>,
    pub width: f64,
    pub height: f64,
    font: f64,
}

const GLYPH_W: f64 = 24.0;
const PAD: f64 = 7.0;
const ENTRY_GAP: f64 = 16.0;

/// Entries in rows filling at most `avail` px (the font shrinks if one entry alone is
/// wider).
pub(crate) fn legend_layout(entries: &[Entry], avail: f64) -> LegendLayout {
    let mut font = LEGEND;
    let widest = entries
        .iter()
        .map(|e| GLYPH_W + 6.0 + text_width(&e.label, font, false))
        .fold(0.0, f64::max);
    if widest + 2.0 * PAD > avail {
        font = (font * (avail - 2.0 * PAD - GLYPH_W - 6.0) / (widest - GLYPH_W - 6.0)).max(8.0);
    }
    let mut places = Vec::new();
    let (mut x, mut row, mut width) = (0.0, 0, 0.0f64);
    for (i, e) in entries.iter().enumerate() {
        let ew = GLYPH_W + 6.0 + text_width(&e.label, font, false);
        if x > 0.0 && x + ew + 2.0 * PAD > avail {
            row += 1;
            x = 0.0;
        }
        places.push((i, x, row));
        width = width.max(x + ew);
        x += ew + ENTRY_GAP;
    }
    let rows = if entries.is_empty() { 0 } else { row + 1 };
    LegendLayout {
        places,
        width: width + 2.0 * PAD,
        height: rows as f64 * LINE * font * 1.25 + 2.0 * PAD - 4.0,
        font,
    }
}

/// Draw a legend box with its top-left corner at `(x, y)`.
pub(crate) fn draw_legend(
    svg: &mut Svg,
    (x, y): (f64, f64),
    lay: &LegendLayout,
    entries: &[Entry],
) {
    svg.open_group("legend");
    svg.rect(
        (x, y, lay.width, lay.height),
        Some((Color(255, 255, 255), 0.92)),
        Some((Color(180, 180, 180), 1.0)),
        Some("legend-box"),
    );
    let row_h = LINE * lay.font * 1.25;
    for &(i, dx, row) in &lay.places {
        let e = &entries[i];
        let cy = y + PAD - 2.0 + (row as f64 + 0.5) * row_h;
        let gx = x + PAD + dx;
        match e.glyph {
            Glyph::Line(w) => svg.polyline(&[(gx, cy), (gx + GLYPH_W, cy)], e.color, w, None),
            Glyph::LineDot(w, r) => {
                svg.polyline(&[(gx, cy), (gx + GLYPH_W, cy)], e.color, w, None);
                svg.circle((gx + GLYPH_W / 2.0, cy), r, e.color, None);
            }
            Glyph::Dashed(w) => {
                svg.polyline(&[(gx, cy), (gx + GLYPH_W, cy)], e.color, w, Some("6 3"))
            }
            Glyph::Dot(r) => svg.circle((gx + GLYPH_W / 2.0, cy), r, e.color, None),
            Glyph::Ring(r) => svg.circle((gx + GLYPH_W / 2.0, cy), r, e.color, Some(2.5)),
            Glyph::Cross => svg.cross((gx + GLYPH_W / 2.0, cy), 5.0, e.color, 2.5),
        }
        svg.text(
            gx + GLYPH_W + 6.0,
            cy,
            &e.label,
            lay.font,
            Anchor::Start,
            Color::INK,
            false,
        );
    }
    svg.close();
}

// -- axes -------------------------------------------------------------------------------

/// An axis as drawn: its range, whether logarithmic, its ticks.
#[derive(Clone, Debug)]
pub(crate) struct Drawn {
    pub range: (f64, f64),
    pub log: bool,
    pub ticks: Ticks,
}

impl Drawn {
    /// `value → px` for the pixel range `px` (start maps to `px.0`).
    pub fn map(&self, v: f64, px: (f64, f64)) -> f64 {
        if self.log {
            ticks::map_log(v, self.range, px)
        } else {
            ticks::map_linear(v, self.range, px)
        }
    }
}

/// The range of `values` (finite; positive on a log axis), padded by 4 % (multiplicatively
/// on a log axis); a degenerate range is widened.
pub(crate) fn fit_range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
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
        let pad = ((h - l) * 0.04).max(0.04);
        (10f64.powf(l - pad), 10f64.powf(h + pad))
    } else {
        let span = hi - lo;
        let pad = if span > 0.0 {
            span * 0.04
        } else if lo != 0.0 {
            lo.abs() * 0.1
        } else {
            1.0
        };
        (lo - pad, hi + pad)
    }
}

/// Whether a bar panel with [`Scale::Auto`] draws `values` on a logarithmic axis: its
/// positive values span more than [`BAR_LOG_RATIO`].
pub fn bars_log(values: &[f64]) -> bool {
    let pos = || values.iter().copied().filter(|v| *v > 0.0);
    pos().next().is_some() && is_log_at(Scale::Auto, pos(), BAR_LOG_RATIO)
}

/// Whether an axis of `scale` over `values` is logarithmic.
pub(crate) fn is_log(scale: Scale, values: impl Iterator<Item = f64> + Clone) -> bool {
    is_log_at(scale, values, AUTO_LOG_RATIO)
}

fn is_log_at(scale: Scale, values: impl Iterator<Item = f64> + Clone, ratio: f64) -> bool {
    match scale {
        Scale::Linear => false,
        Scale::Log => true,
        Scale::Auto => {
            let finite = values.filter(|v| v.is_finite());
            let mut any_nonpositive = false;
            let (mut lo, mut hi) = (f64::INFINITY, 0f64);
            for v in finite {
                if v <= 0.0 {
                    any_nonpositive = true;
                } else {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
            !any_nonpositive && lo.is_finite() && hi / lo > ratio
        }
    }
}

/// Ticks of an axis over `range` drawn along `px`.
pub(crate) fn axis_ticks(
    range: (f64, f64),
    log: bool,
    px: (f64, f64),
    horizontal: bool,
    font: f64,
) -> Ticks {
    let layout = ticks::Layout {
        horizontal,
        font,
        map: if log {
            ticks::map_log
        } else {
            ticks::map_linear
        },
        range,
        px,
    };
    if log {
        ticks::log(&layout)
    } else {
        ticks::linear(&layout)
    }
}

/// The plot area of a chart built by plotters: `(left, top, right, bottom)` px, the
/// pixels its range ends map to.
pub(crate) fn plot_rect(r: (Range<i32>, Range<i32>)) -> (f64, f64, f64, f64) {
    (
        f64::from(r.0.start),
        f64::from(r.1.start),
        f64::from(r.0.end - 1),
        f64::from(r.1.end - 1),
    )
}

/// An axis as plotters sees it: our mapping and our ticks.
struct Coord<'a>(&'a Drawn);

impl Ranged for Coord<'_> {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        self.0
            .map(*v, (f64::from(limit.0), f64::from(limit.1)))
            .round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.0.ticks.minor.clone()
        } else {
            self.0.ticks.major.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.0.range.0..self.0.range.1
    }
}

/// Build a chart on `area` with plotters and draw its frame (grid, axes, tick labels);
/// returns the plot rectangle (see [`plot_rect`]).
pub(crate) fn frame(
    area: &DrawingArea<SVGBackend, Shift>,
    (top, right): (u32, u32),
    (xla, yla): (u32, u32),
    x: &Drawn,
    y: &Drawn,
    font: f64,
    x_grid: bool,
) -> Result<(f64, f64, f64, f64), PlotError> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(top)
        .margin_right(right)
        .x_label_area_size(xla)
        .y_label_area_size(yla)
        .build_cartesian_2d(Coord(x), Coord(y))
        .map_err(err)?;
    let xl = |v: &f64| x.ticks.label_of(*v);
    let yl = |v: &f64| y.ticks.label_of(*v);
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&xl)
        .y_label_formatter(&yl)
        .label_style(
            ("sans-serif", font * PLOTTERS_FONT)
                .into_font()
                .color(&Color::INK.rgb()),
        )
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(212, 212, 212))
        .axis_style(RGBColor(90, 90, 90))
        .set_all_tick_mark_size(TICK_LEN);
    if !x_grid {
        mesh.disable_x_mesh();
    }
    mesh.draw().map_err(err)?;
    Ok(plot_rect(chart.plotting_area().get_pixel_range()))
}

/// Axis descriptions: `x` centred under the tick labels, `y` reading upwards at the left.
fn descriptions(
    over: &mut Svg,
    (x0, _y0, w, h): (f64, f64, f64, f64),
    (l, t, r, b): (f64, f64, f64, f64),
    x: &str,
    y: &str,
) {
    if !x.is_empty() {
        let size = fit(x, DESC, r - l, false);
        let _ = (w, h);
        over.text(
            (l + r) / 2.0,
            b + f64::from(2 * TICK_LEN) + LINE * TICK + 0.6 * LINE * size + 2.0,
            x,
            size,
            Anchor::Middle,
            Color::INK,
            false,
        );
    }
    if !y.is_empty() {
        let size = fit(y, DESC, b - t, false);
        over.text_up(
            x0 + 4.0 + 0.6 * LINE * size,
            (t + b) / 2.0,
            y,
            size,
            Color::INK,
        );
    }
}

/// Height of the x label area: ticks, tick labels, description.
fn x_label_area(desc: bool) -> f64 {
    f64::from(2 * TICK_LEN) + LINE * TICK + if desc { LINE * DESC + 8.0 } else { 4.0 }
}

/// Panel title and legend band; returns the y where the chart starts.
fn head(
    over: &mut Svg,
    (x, y, w, _h): (f64, f64, f64, f64),
    title: &str,
    legend: Option<&[Entry]>,
) -> f64 {
    let mut cursor = y + 4.0;
    if !title.is_empty() {
        let size = fit(title, PANEL_TITLE, w - 12.0, false);
        over.text(
            x + w / 2.0,
            cursor + 0.5 * LINE * size,
            title,
            size,
            Anchor::Middle,
            Color::INK,
            false,
        );
        cursor += LINE * size + 4.0;
    }
    if let Some(entries) = legend.filter(|e| !e.is_empty()) {
        let lay = legend_layout(entries, w - 24.0);
        let lx = (x + w - 12.0 - lay.width).max(x + 12.0);
        draw_legend(over, (lx, cursor), &lay, entries);
        cursor += lay.height + 4.0;
    }
    cursor
}

// -- xy panels --------------------------------------------------------------------------

fn draw_xy(
    ctx: &PanelCtx,
    rect: (f64, f64, f64, f64),
    panel: &Panel,
    series: &[Series],
    over: &mut Svg,
    notes: &mut Vec<Note>,
) -> Result<(), PlotError> {
    let (x, y, w, h) = rect;
    let entries = entries_of(series);
    // hidden series are found after drawing; their legend glyph is dashed, so the legend
    // is drawn from the final styles: keep its place now, fill it in later
    let mut head_svg = Svg::default();
    let legend_entries = ctx.legend.then_some(entries.as_slice());
    let chart_top = head(&mut head_svg, rect, &panel.title, legend_entries);
    let xs = || series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let ys = || series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let xlog = is_log(panel.x.scale, xs());
    let ylog = is_log(panel.y.scale, ys());
    let xr = panel.x.range.unwrap_or_else(|| fit_range(xs(), xlog));
    let yr = panel.y.range.unwrap_or_else(|| fit_range(ys(), ylog));
    let top_margin = (0.6 * LINE * TICK).ceil();
    let xla = x_label_area(!panel.x.desc.is_empty()).ceil();
    let plot_h = (y + h - chart_top) - top_margin - xla;
    let yt = axis_ticks(yr, ylog, (plot_h, 0.0), false, TICK);
    let yla = (f64::from(2 * TICK_LEN) + yt.widest(TICK) + 4.0 + LINE * DESC + 6.0).ceil();
    let mut right = 14.0;
    let mut xt = axis_ticks(xr, xlog, (0.0, w - yla - right), true, TICK);
    for _ in 0..2 {
        let need = (0.5 * xt.widest(TICK) + 4.0).ceil().max(14.0);
        if need > right {
            right = need;
            xt = axis_ticks(xr, xlog, (0.0, w - yla - right), true, TICK);
        }
    }
    let xd = Drawn {
        range: xr,
        log: xlog,
        ticks: xt,
    };
    let yd = Drawn {
        range: yr,
        log: ylog,
        ticks: yt,
    };
    let area = ctx.root.clone().shrink(
        (x.round() as i32, chart_top.round() as i32),
        (
            w.round() as u32,
            (y + h - chart_top).round().max(1.0) as u32,
        ),
    );
    let pr = frame(
        &area,
        (top_margin as u32, right as u32),
        (xla as u32, yla as u32),
        &xd,
        &yd,
        TICK,
        true,
    )?;
    let (l, t, r, b) = pr;
    over.rect((l, t, r - l, b - t), None, None, Some("plot-area"));
    descriptions(over, (x, chart_top, w, h), pr, &panel.x.desc, &panel.y.desc);

    // the data, clipped to the plot area
    let to_px = |p: &(f64, f64)| -> Option<(f64, f64)> {
        let ok = p.0.is_finite() && p.1.is_finite() && (!xlog || p.0 > 0.0) && (!ylog || p.1 > 0.0);
        ok.then(|| (xd.map(p.0, (l, r)), yd.map(p.1, (b, t))))
    };
    let mut drawn: Vec<(Series, Vec<(f64, f64)>)> = series
        .iter()
        .map(|s| {
            let data = match s.style {
                Style::Steps => decimate::staircase(&s.points),
                _ => s.points.clone(),
            };
            let px: Vec<(f64, f64)> = data.iter().filter_map(to_px).collect();
            let px = match s.style {
                Style::Points(_) => px,
                _ => decimate::columns(&px),
            };
            (s.clone(), px)
        })
        .collect();
    let hidden = hidden_series(&drawn, l, r);
    let mut order: Vec<usize> = (0..drawn.len())
        .filter(|i| !hidden.iter().any(|h| h.0 == *i))
        .collect();
    for &(i, under) in &hidden {
        order.push(i);
        let s = &mut drawn[i].0;
        if s.style != Style::Dashed {
            s.style = Style::Dashed;
        }
        notes.push(Note::Hidden {
            panel: panel.title.clone(),
            place: ctx.place.clone(),
            series: s.label.clone().unwrap_or_default(),
            under: drawn[under].0.label.clone().unwrap_or_default(),
        });
    }
    over.open_clip(&format!("{}-clip", ctx.id), (l, t, r - l, b - t));
    for &(lo, hi) in &panel.bands {
        let (mut a, mut c) = (xd.map(lo, (l, r)), xd.map(hi, (l, r)));
        if c - a < MIN_BAND_PX {
            let m = 0.5 * (a + c);
            a = m - MIN_BAND_PX / 2.0;
            c = m + MIN_BAND_PX / 2.0;
            notes.push(Note::Widened {
                panel: panel.title.clone(),
                place: ctx.place.clone(),
                lo,
                hi,
            });
        }
        over.rect(
            (a, t, c - a, b - t),
            Some((Color(255, 200, 0), 0.28)),
            Some((Color(214, 160, 0), 1.0)),
            None,
        );
    }
    for i in order {
        let (s, px) = &drawn[i];
        match s.style {
            Style::Line | Style::Steps => over.polyline(px, s.color, s.width, None),
            Style::Dashed => over.polyline(px, s.color, s.width, Some("7 4")),
            Style::Points(rad) => over.dots(px, rad, s.color, 1.0),
            Style::LinePoints(rad) => {
                over.polyline(px, s.color, s.width, None);
                over.dots(px, rad, s.color, 1.0);
            }
        }
    }
    over.close();
    // the legend, with the final styles
    if ctx.legend {
        let finals: Vec<Series> = drawn.into_iter().map(|d| d.0).collect();
        let mut hs = Svg::default();
        head(&mut hs, rect, &panel.title, Some(&entries_of(&finals)));
        over.out.push_str(&hs.out);
    } else {
        over.out.push_str(&head_svg.out);
    }
    Ok(())
}

/// `(hidden series, the series covering it)`: labelled lines whose stroke lies inside a
/// later-drawn line's stroke in at least 90 % of their pixel columns.
fn hidden_series(drawn: &[(Series, Vec<(f64, f64)>)], l: f64, r: f64) -> Vec<(usize, usize)> {
    let n = (r - l).ceil().max(1.0) as usize + 1;
    let is_line = |s: &Series| {
        matches!(
            s.style,
            Style::Line | Style::Steps | Style::Dashed | Style::LinePoints(_)
        )
    };
    let spans: Vec<Vec<Option<(f64, f64)>>> = drawn
        .iter()
        .map(|(s, px)| {
            if is_line(s) {
                decimate::spans(px, l, n)
            } else {
                vec![None; n]
            }
        })
        .collect();
    let mut out = Vec::new();
    for i in 0..drawn.len() {
        let (si, _) = &drawn[i];
        if si.label.is_none() || !is_line(si) {
            continue;
        }
        let cols: Vec<usize> = (0..n).filter(|&c| spans[i][c].is_some()).collect();
        if cols.len() < 20 {
            continue;
        }
        for j in i + 1..drawn.len() {
            let sj = &drawn[j].0;
            if !is_line(sj) {
                continue;
            }
            let covered = cols
                .iter()
                .filter(|&&c| {
                    let (a, b) = spans[i][c].expect("column of i");
                    match spans[j][c] {
                        Some((p, q)) => {
                            let slack = 0.5 * (sj.width - si.width) + 0.5;
                            a >= p - slack && b <= q + slack
                        }
                        None => false,
                    }
                })
                .count();
            if covered as f64 >= 0.9 * cols.len() as f64 {
                out.push((i, j));
                break;
            }
        }
    }
    out
}

// -- bar panels -------------------------------------------------------------------------

/// Wrap `text` into at most two lines of at most `width` px at `size` px.
fn wrap2(text: &str, width: f64, size: f64) -> Vec<String> {
    if text_width(text, size, false) <= width {
        return vec![text.to_string()];
    }
    let words: Vec<&str> = text.split(' ').collect();
    let mut best: Option<(f64, Vec<String>)> = None;
    for k in 1..words.len() {
        let (a, b) = (words[..k].join(" "), words[k..].join(" "));
        let wmax = text_width(&a, size, false).max(text_width(&b, size, false));
        if best.as_ref().is_none_or(|(w, _)| wmax < *w) {
            best = Some((wmax, vec![a, b]));
        }
    }
    best.map(|b| b.1).unwrap_or_else(|| vec![text.to_string()])
}

fn draw_bars(
    ctx: &PanelCtx,
    rect: (f64, f64, f64, f64),
    panel: &Panel,
    bars: &[Bar],
    over: &mut Svg,
) -> Result<(), PlotError> {
    let (x, y, w, h) = rect;
    let chart_top = head(over, rect, &panel.title, None);
    let n = bars.len().max(1);
    let values = || {
        bars.iter().flat_map(|b| {
            std::iter::once(b.value).chain(b.whisker.into_iter().flat_map(|w| [w.0, w.1]))
        })
    };
    let log = match panel.y.scale {
        Scale::Auto => bars_log(&values().collect::<Vec<_>>()),
        Scale::Log => true,
        Scale::Linear => false,
    };
    // category labels: at most two lines each, fitted to the slot
    let slot_guess = (w - 80.0) / n as f64;
    let mut cat_font = TICK;
    let mut lines: Vec<Vec<String>> = bars
        .iter()
        .map(|b| wrap2(&b.category, slot_guess - 6.0, cat_font))
        .collect();
    let widest = lines
        .iter()
        .flatten()
        .map(|l| text_width(l, cat_font, false))
        .fold(0.0, f64::max);
    if widest > slot_guess - 6.0 {
        cat_font = (cat_font * (slot_guess - 6.0) / widest).max(8.0);
        lines = bars
            .iter()
            .map(|b| wrap2(&b.category, slot_guess - 6.0, cat_font))
            .collect();
    }
    let nlines = lines.iter().map(Vec::len).max().unwrap_or(1) as f64;
    let xla = (8.0 + nlines * LINE * cat_font + 4.0).ceil();
    let top_margin = (0.6 * LINE * TICK).ceil();
    let plot_h = (y + h - chart_top) - top_margin - xla;
    let room = (LINE * TICK + 6.0) / plot_h.max(1.0);
    let max = values().fold(0f64, f64::max);
    let yr = match panel.y.range {
        Some(r) => r,
        None if log => {
            let lo_v = values().filter(|v| *v > 0.0).fold(f64::INFINITY, f64::min);
            let lo = 10f64.powf(lo_v.log10().floor());
            let span = (max.log10() - lo.log10()).max(1.0);
            (lo, 10f64.powf(max.log10() + span * room / (1.0 - room)))
        }
        None => (0.0, if max > 0.0 { max / (1.0 - room) } else { 1.0 }),
    };
    let yt = axis_ticks(yr, log, (plot_h, 0.0), false, TICK);
    let yla = (f64::from(2 * TICK_LEN) + yt.widest(TICK) + 4.0 + LINE * DESC + 6.0).ceil();
    let xd = Drawn {
        range: (0.0, n as f64),
        log: false,
        ticks: Ticks::default(),
    };
    let yd = Drawn {
        range: yr,
        log,
        ticks: yt,
    };
    let area = ctx.root.clone().shrink(
        (x.round() as i32, chart_top.round() as i32),
        (
            w.round() as u32,
            (y + h - chart_top).round().max(1.0) as u32,
        ),
    );
    let pr = frame(
        &area,
        (top_margin as u32, 12),
        (xla as u32, yla as u32),
        &xd,
        &yd,
        TICK,
        false,
    )?;
    let (l, t, r, b) = pr;
    over.rect((l, t, r - l, b - t), None, None, Some("plot-area"));
    descriptions(over, (x, chart_top, w, h), pr, "", &panel.y.desc);
    let slot = (r - l) / n as f64;
    for (i, bar) in bars.iter().enumerate() {
        let cx = l + (i as f64 + 0.5) * slot;
        let (x0, x1) = (cx - 0.35 * slot, cx + 0.35 * slot);
        let drawable = bar.value.is_finite()
            && (if log {
                bar.value > 0.0
            } else {
                bar.value != 0.0
            });
        let mut top = if drawable {
            let v = yd.map(bar.value, (b, t));
            let base = if log { b } else { yd.map(0.0, (b, t)) };
            over.rect(
                (x0, v.min(base), x1 - x0, (base - v).abs()),
                Some((bar.color, 1.0)),
                None,
                None,
            );
            v.min(base)
        } else {
            b
        };
        if let Some((lo, hi)) = bar.whisker {
            let ok = |v: f64| v.is_finite() && (!log || v > 0.0);
            if ok(lo) && ok(hi) {
                let (ya, yb) = (yd.map(lo, (b, t)), yd.map(hi, (b, t)));
                let cap = 0.12 * slot;
                over.polyline(&[(cx, ya), (cx, yb)], Color::INK, 1.5, None);
                over.polyline(&[(cx - cap, ya), (cx + cap, ya)], Color::INK, 1.5, None);
                over.polyline(&[(cx - cap, yb), (cx + cap, yb)], Color::INK, 1.5, None);
                top = top.min(ya.min(yb));
            }
        }
        over.text(
            cx,
            top - 0.6 * LINE * TICK - 2.0,
            &bar.text,
            TICK,
            Anchor::Middle,
            Color::INK,
            false,
        );
        for (k, line) in lines[i].iter().enumerate() {
            over.text(
                cx,
                b + 8.0 + (k as f64 + 0.5) * LINE * cat_font,
                line,
                cat_font,
                Anchor::Middle,
                Color::INK,
                false,
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
