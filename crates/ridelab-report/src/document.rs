//! A report as a list of blocks, rendered twice: as `report.md` (figures as SVG files
//! beside it) and as `report.html` (one self-contained file, the same SVG inline).
//!
//! The document holds text only as the caller wrote it: a sentence with a number is
//! built by the caller from its data (the writers never invent or round a number).

use crate::html;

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
    /// A table with these header cells; `numeric[j]` right-aligns column `j`.
    pub fn new(head: &[&str], numeric: &[bool]) -> Self {
        Self {
            head: head.iter().map(|s| s.to_string()).collect(),
            numeric: numeric.to_vec(),
            rows: Vec::new(),
        }
    }

    /// A table with owned header cells.
    pub fn with_head(head: Vec<String>, numeric: Vec<bool>) -> Self {
        Self {
            head,
            numeric,
            rows: Vec::new(),
        }
    }

    /// Append a row.
    pub fn row(&mut self, cells: Vec<String>) {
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
    /// The figure with this index in [`Document::figures`].
    Figure(usize),
    /// A code block.
    Code(String),
    /// A highlighted note.
    Note(String),
    /// The table of contents (the level-2 headings).
    Contents,
}

/// A report: blocks in order and the figures they show.
#[derive(Clone, Debug, Default)]
pub struct Document {
    /// The blocks in order.
    pub blocks: Vec<Block>,
    /// The figures, in the order they were added.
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

/// Alt text: the caption without Markdown emphasis and brackets.
fn alt(caption: &str) -> String {
    caption
        .chars()
        .filter(|c| !matches!(c, '*' | '`' | '[' | ']'))
        .collect()
}

impl Document {
    /// An empty document.
    pub fn new() -> Self {
        Self::default()
    }

    /// Append a block.
    pub fn push(&mut self, b: Block) {
        self.blocks.push(b);
    }

    /// Append a heading of `level` (1–3).
    pub fn heading(&mut self, level: u8, text: impl Into<String>) {
        self.blocks.push(Block::Heading(level, text.into()));
    }

    /// Append a paragraph.
    pub fn para(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Para(text.into()));
    }

    /// Append a bulleted list.
    pub fn list(&mut self, items: Vec<String>) {
        self.blocks.push(Block::List(items));
    }

    /// Append a table.
    pub fn table(&mut self, t: Table) {
        self.blocks.push(Block::Table(t));
    }

    /// Append a code block.
    pub fn code(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Code(text.into()));
    }

    /// Append a note.
    pub fn note(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Note(text.into()));
    }

    /// Append the table of contents.
    pub fn contents(&mut self) {
        self.blocks.push(Block::Contents);
    }

    /// Add a figure and show it here.
    pub fn figure(&mut self, f: Figure) {
        self.figures.push(f);
        self.blocks.push(Block::Figure(self.figures.len() - 1));
    }

    /// Add a figure without showing it yet (see [`Self::show`]).
    pub fn add_figure(&mut self, f: Figure) {
        self.figures.push(f);
    }

    /// Show the figure named `name` here.
    ///
    /// # Panics
    /// If no figure has that name (a programming error of the caller).
    pub fn show(&mut self, name: &str) {
        let i = self
            .figures
            .iter()
            .position(|f| f.name == name)
            .unwrap_or_else(|| panic!("no figure {name}"));
        self.blocks.push(Block::Figure(i));
    }

    /// The figure named `name`.
    pub fn figure_named(&self, name: &str) -> Option<&Figure> {
        self.figures.iter().find(|f| f.name == name)
    }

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
                    let row = |cells: &[String]| {
                        format!(
                            "| {} |\n",
                            cells
                                .iter()
                                .map(|c| md_cell(c))
                                .collect::<Vec<_>>()
                                .join(" | ")
                        )
                    };
                    s += &row(&t.head);
                    s += &format!(
                        "|{}|\n",
                        (0..t.head.len())
                            .map(|j| if t.numeric.get(j).copied().unwrap_or(false) {
                                "---:"
                            } else {
                                ":---"
                            })
                            .collect::<Vec<_>>()
                            .join("|")
                    );
                    for r in &t.rows {
                        s += &row(r);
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

    /// `report.html`: one self-contained page. A figure's element id is `figure-` and its
    /// file name without `.svg` (apart from the headings' ids).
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
                        "<figure id=\"figure-{}\">\n{}\n<figcaption>{}</figcaption>\n</figure>\n",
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

    /// The files of the report, to be written into one folder: every figure (its
    /// [`Figure::name`]), `report.md` and `report.html`, in that order (so that a reader
    /// of the folder never sees a report whose figures are missing). The caller writes
    /// them (atomically); this crate does no I/O.
    pub fn files(&self) -> Vec<(String, Vec<u8>)> {
        let mut out: Vec<(String, Vec<u8>)> = self
            .figures
            .iter()
            .map(|f| (f.name.clone(), f.svg.clone().into_bytes()))
            .collect();
        out.push(("report.md".into(), self.markdown().into_bytes()));
        out.push(("report.html".into(), self.html().into_bytes()));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs_like_github() {
        assert_eq!(slug("Table 1: gains"), "table-1-gains");
        assert_eq!(slug("Time responses (Figs. 3–8)"), "time-responses-figs-38");
    }

    #[test]
    fn markdown_and_html_show_the_same_blocks() {
        let mut t = Table::new(&["a", "b"], &[false, true]);
        t.row(vec!["x | y".into(), "1".into()]);
        let mut d = Document::new();
        d.heading(1, "T");
        d.contents();
        d.heading(2, "One two");
        d.para("**b**");
        d.table(t);
        d.figure(Figure {
            name: "f.svg".into(),
            caption: "cap *x*".into(),
            svg: "<svg xmlns=\"http://www.w3.org/2000/svg\"></svg>".into(),
        });
        let md = d.markdown();
        assert!(md.contains("1. [One two](#one-two)"), "{md}");
        assert!(md.contains("| x \\| y | 1 |"), "{md}");
        assert!(md.contains("|:---|---:|"), "{md}");
        assert!(md.contains("![cap x](f.svg)"), "{md}");
        let h = d.html();
        assert!(h.contains("<h2 id=\"one-two\">One two</h2>"));
        assert!(h.contains("<td class=\"num\">1</td>"));
        assert!(h.contains("<svg xmlns=\"http://www.w3.org/2000/svg\"></svg>"));
        assert!(h.contains("<figcaption>cap <em>x</em></figcaption>"));
        let names: Vec<String> = d.files().into_iter().map(|f| f.0).collect();
        assert_eq!(names, ["f.svg", "report.md", "report.html"]);
    }

    #[test]
    fn show_places_a_figure_added_earlier() {
        let mut d = Document::new();
        d.add_figure(Figure {
            name: "a.svg".into(),
            caption: "A".into(),
            svg: "<svg/>".into(),
        });
        d.para("before");
        d.show("a.svg");
        assert!(matches!(d.blocks[1], Block::Figure(0)));
        assert!(d.figure_named("a.svg").is_some());
    }
}
