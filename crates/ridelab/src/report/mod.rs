//! The report of `ridelab reproduce`: one document model rendered twice, as
//! `report.md` (figures as SVG files beside it) and as `report.html` (one
//! self-contained file, the same SVG inline).
//!
//! Every number in the text comes from the [`Study`]; the findings are worded from the
//! data (a comparison with the paper's claim says what the data shows, whichever way it
//! goes).

mod figures;
pub mod html;
pub mod plots;
mod text;

use std::path::Path;
use std::time::Instant;

use ridelab_sim::Indicators;

use crate::output;
use crate::reproduce::{sig, Study};

/// A figure: its file name, caption and SVG text.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File name beside `report.md`, e.g. `fig4-sprung-displacement.svg`.
    pub name: String,
    /// Caption (inline Markdown).
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

/// A table: header cells, whether each column is numeric (right-aligned), rows.
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// Header cells.
    pub head: Vec<String>,
    /// Right-align this column.
    pub numeric: Vec<bool>,
    /// Rows of cells (inline Markdown).
    pub rows: Vec<Vec<String>>,
}

impl Table {
    fn new(head: &[&str], numeric: &[bool]) -> Self {
        Self {
            head: head.iter().map(|s| s.to_string()).collect(),
            numeric: numeric.to_vec(),
            rows: Vec::new(),
        }
    }
    fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }
}

/// One block of the document.
#[derive(Clone, Debug)]
pub enum Block {
    /// A heading of level 1–3.
    Heading(u8, String),
    /// A paragraph (inline Markdown).
    Para(String),
    /// A bulleted list.
    List(Vec<String>),
    /// A table.
    Table(Table),
    /// The figure with this index in [`Report::figures`].
    Figure(usize),
    /// A code block.
    Code(String),
    /// A highlighted note.
    Note(String),
    /// The table of contents (the level-2 headings).
    Contents,
}

/// The rendered report.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// The blocks in order.
    pub blocks: Vec<Block>,
    /// The figures.
    pub figures: Vec<Figure>,
}

/// A heading's anchor, as GitHub makes them: lower case, punctuation dropped, spaces
/// to hyphens.
pub fn slug(s: &str) -> String {
    s.chars()
        .flat_map(char::to_lowercase)
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|")
}

impl Report {
    fn headings(&self) -> impl Iterator<Item = &String> {
        self.blocks.iter().filter_map(|b| match b {
            Block::Heading(2, t) => Some(t),
            _ => None,
        })
    }

    /// `report.md`.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        for b in &self.blocks {
            match b {
                Block::Heading(level, t) => {
                    s += &format!("{} {t}\n\n", "#".repeat(*level as usize));
                }
                Block::Para(t) => s += &format!("{t}\n\n"),
                Block::List(items) => {
                    for i in items {
                        s += &format!("- {i}\n");
                    }
                    s.push('\n');
                }
                Block::Table(t) => {
                    s += &format!(
                        "| {} |\n",
                        t.head
                            .iter()
                            .map(|c| md_cell(c))
                            .collect::<Vec<_>>()
                            .join(" | ")
                    );
                    s += &format!(
                        "|{}|\n",
                        t.numeric
                            .iter()
                            .map(|n| if *n { "---:" } else { ":---" })
                            .collect::<Vec<_>>()
                            .join("|")
                    );
                    for r in &t.rows {
                        s += &format!(
                            "| {} |\n",
                            r.iter().map(|c| md_cell(c)).collect::<Vec<_>>().join(" | ")
                        );
                    }
                    s.push('\n');
                }
                Block::Figure(i) => {
                    let f = &self.figures[*i];
                    s += &format!("![{}]({})\n\n*{}*\n\n", alt(&f.caption), f.name, f.caption);
                }
                Block::Code(c) => s += &format!("```\n{c}\n```\n\n"),
                Block::Note(t) => s += &format!("> **Note.** {t}\n\n"),
                Block::Contents => {
                    for (i, h) in self.headings().enumerate() {
                        s += &format!("{}. [{h}](#{})\n", i + 1, slug(h));
                    }
                    s.push('\n');
                }
            }
        }
        s
    }

    /// `report.html`.
    pub fn html(&self) -> String {
        let mut s = String::new();
        let mut title = String::from("ridelab report");
        for b in &self.blocks {
            match b {
                Block::Heading(level, t) => {
                    if *level == 1 {
                        title = t.clone();
                    }
                    s += &format!(
                        "<h{level} id=\"{}\">{}</h{level}>\n",
                        slug(t),
                        html::inline(t)
                    );
                }
                Block::Para(t) => s += &format!("<p>{}</p>\n", html::inline(t)),
                Block::List(items) => {
                    s += "<ul>\n";
                    for i in items {
                        s += &format!("<li>{}</li>\n", html::inline(i));
                    }
                    s += "</ul>\n";
                }
                Block::Table(t) => {
                    s += "<table>\n<thead><tr>";
                    for h in &t.head {
                        s += &format!("<th>{}</th>", html::inline(h));
                    }
                    s += "</tr></thead>\n<tbody>\n";
                    for r in &t.rows {
                        s += "<tr>";
                        for (j, c) in r.iter().enumerate() {
                            let class = if t.numeric.get(j).copied().unwrap_or(false) {
                                " class=\"num\""
                            } else {
                                ""
                            };
                            s += &format!("<td{class}>{}</td>", html::inline(c));
                        }
                        s += "</tr>\n";
                    }
                    s += "</tbody>\n</table>\n";
                }
                Block::Figure(i) => {
                    let f = &self.figures[*i];
                    s += &format!(
                        "<figure id=\"{}\">\n{}\n<figcaption>{}</figcaption>\n</figure>\n",
                        f.name.trim_end_matches(".svg"),
                        f.svg.trim_end(),
                        html::inline(&f.caption)
                    );
                }
                Block::Code(c) => {
                    s += &format!("<pre><code>{}</code></pre>\n", html::escape(c));
                }
                Block::Note(t) => {
                    s += &format!(
                        "<div class=\"note\"><strong>Note.</strong> {}</div>\n",
                        html::inline(t)
                    );
                }
                Block::Contents => {
                    s += "<nav class=\"toc\"><ol>\n";
                    for h in self.headings() {
                        s += &format!(
                            "<li><a href=\"#{}\">{}</a></li>\n",
                            slug(h),
                            html::inline(h)
                        );
                    }
                    s += "</ol></nav>\n";
                }
            }
        }
        html::page(&title, &s)
    }

    /// Write `report.md`, `report.html` and the figures into `dir`.
    pub fn write(&self, dir: &Path) -> anyhow::Result<()> {
        for f in &self.figures {
            output::write_atomic(&dir.join(&f.name), f.svg.as_bytes())?;
        }
        output::write_atomic(&dir.join("report.md"), self.markdown().as_bytes())?;
        output::write_atomic(&dir.join("report.html"), self.html().as_bytes())?;
        Ok(())
    }
}

/// Alt text: the caption without Markdown emphasis and brackets.
fn alt(caption: &str) -> String {
    caption
        .chars()
        .filter(|c| !matches!(c, '*' | '`' | '[' | ']'))
        .collect()
}

/// A relative change `new/old − 1` as `+12.3 %` (`—` when `old` is 0).
pub fn change(new: f64, old: f64) -> String {
    if old == 0.0 || !old.is_finite() || !new.is_finite() {
        return "—".into();
    }
    pct(new / old - 1.0, true)
}

/// A fraction as a percentage with 3 significant digits (at least one decimal); `+`
/// shown only when `signed`, a true minus sign always.
pub fn pct(x: f64, signed: bool) -> String {
    let p = 100.0 * x;
    let a = p.abs();
    let decimals = if a >= 10.0 || a == 0.0 {
        1
    } else if a >= 1.0 {
        2
    } else {
        3
    };
    let s = format!("{:.*}", decimals, a);
    let zero = s.chars().all(|c| c == '0' || c == '.');
    let sign = match (zero, p < 0.0, signed) {
        (true, _, _) => "",
        (false, true, _) => "−",
        (false, false, true) => "+",
        (false, false, false) => "",
    };
    format!("{sign}{s} %")
}

/// The rows of the indicator tables: key, label, unit, scale from SI to the unit shown.
pub const INDICATOR_ROWS: &[(&str, &str, &str, f64)] = &[
    ("rci", "RCI = rms(ÿs)", "m/s²", 1.0),
    ("rhi", "RHI = rms(kt·(yus − y0))", "N", 1.0),
    ("cei", "CEI = rms(ū)", "N", 1.0),
    ("ci", "CI = rms(u̇)", "N/s", 1.0),
    ("max_suspension_travel", "max |ys − yus|", "mm", 1e3),
    (
        "max_tire_force_ratio",
        "max |kt·(yus − y0)| / ((ms + mus)·g)",
        "–",
        1.0,
    ),
    ("max_abs_u", "max |ū|", "N", 1.0),
    ("max_abs_ys_ddot", "max |ÿs|", "m/s²", 1.0),
];

/// Significant digits of the report's tables.
pub const DIGITS: usize = 4;

/// An indicator by key.
pub fn indicator(i: &Indicators, key: &str) -> f64 {
    match key {
        "rci" => i.rci,
        "rhi" => i.rhi,
        "cei" => i.cei,
        "ci" => i.ci,
        "psi1" => i.psi1,
        "psi2" => i.psi2,
        "psi3" => i.psi3 as f64,
        "psi4" => i.psi4,
        "psi5" => i.psi5,
        "max_suspension_travel" => i.max_suspension_travel,
        "rms_suspension_travel" => i.rms_suspension_travel,
        "max_tire_force_ratio" => i.max_tire_force_ratio,
        "max_abs_u" => i.max_abs_u,
        "max_abs_ys_ddot" => i.max_abs_ys_ddot,
        other => panic!("no indicator {other}"),
    }
}

/// A value as the report's tables show it.
pub fn cell(x: f64) -> String {
    sig(x, DIGITS)
}

/// Build the figures (timed into `study.timings.figures`) and the document.
pub fn render(study: &mut Study) -> anyhow::Result<Report> {
    let t0 = Instant::now();
    let figures = figures::all(study)?;
    let dt = t0.elapsed().as_secs_f64();
    study.timings.figures = dt;
    study.timings.total += dt;
    let mut r = Report {
        blocks: Vec::new(),
        figures,
    };
    r.blocks = text::document(study, &r.figures);
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::text::{crossings, log_slope};
    use super::*;
    use crate::reproduce::SamplingRow;

    #[test]
    fn percentages_and_changes() {
        assert_eq!(change(0.5, 1.0), "−50.0 %");
        assert_eq!(change(1.5, 1.0), "+50.0 %");
        assert_eq!(change(1.0, 0.0), "—");
        assert_eq!(pct(0.977, false), "97.7 %");
        assert_eq!(pct(0.0123, true), "+1.23 %");
        assert_eq!(pct(0.0, true), "0.0 %");
        assert_eq!(pct(-0.0557, false), "−5.57 %");
    }

    #[test]
    fn slugs_like_github() {
        assert_eq!(slug("Table 1: gains"), "table-1-gains");
        assert_eq!(slug("Time responses (Figs. 3–8)"), "time-responses-figs-38");
    }

    #[test]
    fn slope_and_crossings() {
        let p: Vec<(f64, f64)> = [1e-3, 1e-2, 1e-1]
            .iter()
            .map(|&x: &f64| (x, 2.0 / x))
            .collect();
        assert!((log_slope(&p) + 1.0).abs() < 1e-12);
        let run = crate::reproduce::SampledRun {
            ci: 1.0,
            rci: 0.0,
            cei: 0.0,
        };
        let row = |ts: f64, ci_hosmc: f64| SamplingRow {
            sample_time: ts,
            smc_paper: run,
            hosmc_paper: crate::reproduce::SampledRun {
                ci: ci_hosmc,
                ..run
            },
            smc_tuned: run,
            hosmc_tuned: run,
        };
        // reduction 0.9 at 1 ms, 0.5 at 10 ms: 0.64 is crossed at 10^(−3 + 0.26/0.4)
        let rows = [row(1e-3, 0.1), row(1e-2, 0.5)];
        let c = crossings(&rows, |r| 1.0 - r.ratio_paper(), 0.64);
        assert_eq!(c.len(), 1);
        assert!((c[0].log10() - (-3.0 + 0.26 / 0.4)).abs() < 1e-12, "{c:?}");
        assert!(crossings(&rows, |r| 1.0 - r.ratio_paper(), 0.95).is_empty());
    }

    #[test]
    fn markdown_and_html_show_the_same_blocks() {
        let mut t = Table::new(&["a", "b"], &[false, true]);
        t.row(vec!["x | y".into(), "1".into()]);
        let r = Report {
            blocks: vec![
                Block::Heading(1, "T".into()),
                Block::Contents,
                Block::Heading(2, "One two".into()),
                Block::Para("**b**".into()),
                Block::Table(t),
                Block::Figure(0),
            ],
            figures: vec![Figure {
                name: "f.svg".into(),
                caption: "cap *x*".into(),
                svg: "<svg xmlns=\"http://www.w3.org/2000/svg\"></svg>".into(),
            }],
        };
        let md = r.markdown();
        assert!(md.contains("1. [One two](#one-two)"), "{md}");
        assert!(md.contains("| x \\| y | 1 |"), "{md}");
        assert!(md.contains("![cap x](f.svg)"), "{md}");
        let h = r.html();
        assert!(h.contains("<h2 id=\"one-two\">One two</h2>"));
        assert!(h.contains("<td class=\"num\">1</td>"));
        assert!(h.contains("<svg xmlns=\"http://www.w3.org/2000/svg\"></svg>"));
        assert!(h.contains("<figcaption>cap <em>x</em></figcaption>"));
    }
}
