//! The SVG elements the plot layer writes itself (data, bands, legends, titles), with
//! sub-pixel coordinates, appended after what `plotters` drew (axes, grid, tick labels).

use std::fmt::Write;

use super::Color;

/// Text alignment along `x`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    /// `x` is the start.
    Start,
    /// `x` is the middle.
    Middle,
    /// `x` is the end.
    End,
}

impl Anchor {
    fn name(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

/// Height of a line of text, in font sizes.
pub const LINE: f64 = 1.2;

/// Escape text for XML.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// A coordinate with two decimals at most.
pub fn n(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// Elements written in order.
#[derive(Default)]
pub struct Svg {
    /// The markup.
    pub out: String,
}

impl Svg {
    /// Text vertically centred on `y`.
    #[allow(clippy::too_many_arguments)]
    pub fn text(
        &mut self,
        x: f64,
        y: f64,
        s: &str,
        size: f64,
        anchor: Anchor,
        color: Color,
        bold: bool,
    ) {
        let _ = writeln!(
            self.out,
            r#"<text x="{}" y="{}" dy="0.35em" text-anchor="{}" font-family="sans-serif" font-size="{}" fill="{}"{}>{}</text>"#,
            n(x),
            n(y),
            anchor.name(),
            n(size),
            color.hex(),
            if bold { r#" font-weight="bold""# } else { "" },
            escape(s)
        );
    }

    /// Text rotated by −90° (reading upwards), centred on `(x, y)`.
    pub fn text_up(&mut self, x: f64, y: f64, s: &str, size: f64, color: Color) {
        let _ = writeln!(
            self.out,
            r#"<text x="{0}" y="{1}" dy="0.35em" text-anchor="middle" font-family="sans-serif" font-size="{2}" fill="{3}" transform="rotate(-90, {0}, {1})">{4}</text>"#,
            n(x),
            n(y),
            n(size),
            color.hex(),
            escape(s)
        );
    }

    /// A rectangle; `fill` `None` for none; `class` for the checker.
    #[allow(clippy::too_many_arguments)]
    pub fn rect(
        &mut self,
        (x, y, w, h): (f64, f64, f64, f64),
        fill: Option<(Color, f64)>,
        stroke: Option<(Color, f64)>,
        class: Option<&str>,
    ) {
        let fill = match fill {
            Some((c, o)) if o < 1.0 => format!(r#"fill="{}" fill-opacity="{}""#, c.hex(), n(o)),
            Some((c, _)) => format!(r#"fill="{}""#, c.hex()),
            None => r#"fill="none""#.into(),
        };
        let stroke = match stroke {
            Some((c, w)) => format!(r#" stroke="{}" stroke-width="{}""#, c.hex(), n(w)),
            None => String::new(),
        };
        let class = class
            .map(|c| format!(r#" class="{c}""#))
            .unwrap_or_default();
        let _ = writeln!(
            self.out,
            r#"<rect x="{}" y="{}" width="{}" height="{}" {fill}{stroke}{class}/>"#,
            n(x),
            n(y),
            n(w.max(0.0)),
            n(h.max(0.0))
        );
    }

    /// A polyline.
    pub fn polyline(&mut self, p: &[(f64, f64)], color: Color, width: f64, dash: Option<&str>) {
        if p.len() < 2 {
            return;
        }
        let mut pts = String::with_capacity(p.len() * 14);
        for (i, (x, y)) in p.iter().enumerate() {
            if i > 0 {
                pts.push(' ');
            }
            pts.push_str(&n(*x));
            pts.push(',');
            pts.push_str(&n(*y));
        }
        let dash = dash
            .map(|d| format!(r#" stroke-dasharray="{d}""#))
            .unwrap_or_default();
        let _ = writeln!(
            self.out,
            r#"<polyline points="{pts}" fill="none" stroke="{}" stroke-width="{}" stroke-linejoin="round"{dash}/>"#,
            color.hex(),
            n(width)
        );
    }

    /// A filled circle (`stroke`: an outline of that width instead).
    pub fn circle(&mut self, (x, y): (f64, f64), r: f64, color: Color, stroke: Option<f64>) {
        let paint = match stroke {
            Some(w) => format!(
                r#"fill="none" stroke="{}" stroke-width="{}""#,
                color.hex(),
                n(w)
            ),
            None => format!(r#"fill="{}""#, color.hex()),
        };
        let _ = writeln!(
            self.out,
            r#"<circle cx="{}" cy="{}" r="{}" {paint}/>"#,
            n(x),
            n(y),
            n(r)
        );
    }

    /// Many filled circles of one colour and opacity, as one group.
    pub fn dots(&mut self, p: &[(f64, f64)], r: f64, color: Color, opacity: f64) {
        let _ = writeln!(
            self.out,
            r#"<g fill="{}" fill-opacity="{}">"#,
            color.hex(),
            n(opacity)
        );
        for q in p {
            let _ = writeln!(
                self.out,
                r#"<circle cx="{}" cy="{}" r="{}"/>"#,
                n(q.0),
                n(q.1),
                n(r)
            );
        }
        self.out.push_str("</g>\n");
    }

    /// A cross (×) of half-size `r`.
    pub fn cross(&mut self, (x, y): (f64, f64), r: f64, color: Color, width: f64) {
        let _ = writeln!(
            self.out,
            r#"<path d="M{} {}L{} {}M{} {}L{} {}" stroke="{}" stroke-width="{}" fill="none"/>"#,
            n(x - r),
            n(y - r),
            n(x + r),
            n(y + r),
            n(x - r),
            n(y + r),
            n(x + r),
            n(y - r),
            color.hex(),
            n(width)
        );
    }

    /// Open a group clipped to a rectangle with id `id` (defined here).
    pub fn open_clip(&mut self, id: &str, (x, y, w, h): (f64, f64, f64, f64)) {
        let _ = writeln!(
            self.out,
            r#"<clipPath id="{id}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath>"#,
            n(x),
            n(y),
            n(w),
            n(h)
        );
        let _ = writeln!(self.out, r#"<g clip-path="url(#{id})">"#);
    }

    /// Open a group with a class.
    pub fn open_group(&mut self, class: &str) {
        let _ = writeln!(self.out, r#"<g class="{class}">"#);
    }

    /// Close a group.
    pub fn close(&mut self) {
        self.out.push_str("</g>\n");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(n(1.0), "1");
        assert_eq!(n(1.256), "1.26");
        assert_eq!(n(-0.001), "0");
        assert_eq!(n(12.5), "12.5");
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
