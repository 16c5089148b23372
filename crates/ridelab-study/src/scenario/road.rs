//! `[road]` (docs/model.md §2): the road, stored once as the model's [`Road`], plus the file a
//! `csv` road was read from; and the reader of those files.
//!
//! A csv road file (read with the `csv` crate): a header row `time_s,height_m`, then at
//! least two rows `t, y0` (s, m) with strictly increasing times. A UTF-8 byte-order mark
//! (Excel's "CSV UTF-8") is accepted, fields may be quoted, blank lines and spaces around
//! fields are ignored; an error names the file and the line. The road is linear between
//! knots and holds its first and last heights outside them.

use std::path::{Path, PathBuf};

use ridelab_model::road::{Bump, Iso8608, IsoSettings, Table};
use ridelab_model::{ModelError, Road};

/// Where a `csv` road came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CsvSource {
    /// `path` as written in the scenario.
    pub path: String,
    /// `path` resolved against the scenario's folder.
    pub resolved: PathBuf,
}

/// The validated `[road]`.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadSpec {
    road: Road,
    csv: Option<CsvSource>,
}

impl RoadSpec {
    /// The paper's bump (docs/model.md §2).
    pub fn paper() -> Self {
        Self::from(Road::Bump(Bump::paper()))
    }

    /// `kind = "bump"`: height (m), start (s, ≥ 0), length (s, > 0).
    pub fn bump(height: f64, start: f64, length: f64) -> Result<Self, ModelError> {
        Bump::new(height, start, length).map(|b| Self::from(Road::Bump(b)))
    }

    /// `kind = "sine"`: amplitude (m), frequency (Hz, ≥ 0).
    pub fn sine(amplitude: f64, frequency: f64) -> Result<Self, ModelError> {
        Road::sine(amplitude, frequency).map(Self::from)
    }

    /// `kind = "step"`: height (m), start (s, ≥ 0).
    pub fn step(height: f64, start: f64) -> Result<Self, ModelError> {
        Road::step(height, start).map(Self::from)
    }

    /// `kind = "iso8608"`.
    pub fn iso8608(settings: IsoSettings) -> Result<Self, ModelError> {
        Iso8608::new(settings).map(|r| Self::from(Road::Iso8608(r)))
    }

    /// `kind = "csv"`: read `path`, relative to `dir` (the scenario's folder) if given.
    /// The error is the message without the scenario's name.
    pub fn csv(path: &str, dir: Option<&Path>) -> Result<Self, CsvError> {
        let resolved = match dir {
            Some(d) => d.join(path),
            None => PathBuf::from(path),
        };
        let bytes = std::fs::read(&resolved).map_err(|e| CsvError::Read {
            file: resolved.clone(),
            why: e.to_string(),
        })?;
        let table = parse_csv(&bytes).map_err(|why| CsvError::Content {
            file: resolved.clone(),
            why,
        })?;
        Ok(Self {
            road: Road::Table(table),
            csv: Some(CsvSource {
                path: path.to_string(),
                resolved,
            }),
        })
    }

    /// `kind = "table"`: the knots `(t_j, y_j)` (s, m) given in the scenario, read as a
    /// `csv` road's rows are.
    pub fn table(times: Vec<f64>, heights: Vec<f64>) -> Result<Self, ModelError> {
        Table::new(times, heights).map(|t| Self::from(Road::Table(t)))
    }

    /// The road.
    pub fn road(&self) -> &Road {
        &self.road
    }

    /// The file of a `csv` road.
    pub fn csv_source(&self) -> Option<&CsvSource> {
        self.csv.as_ref()
    }

    /// The kind's name in files.
    pub fn kind(&self) -> &'static str {
        match self.road {
            Road::Flat => "flat",
            Road::Bump(_) => "bump",
            Road::Sine { .. } => "sine",
            Road::Step { .. } => "step",
            Road::Table(_) if self.csv.is_some() => "csv",
            Road::Table(_) => "table",
            Road::Iso8608(_) => "iso8608",
        }
    }
}

impl From<Road> for RoadSpec {
    /// A road given in code; a tabulated one has no file: it is a `table` road, whose
    /// knots the scenario's text holds ([`super::Scenario::to_toml`]).
    fn from(road: Road) -> Self {
        Self { road, csv: None }
    }
}

/// Which keys of `[road]` each kind takes (besides `kind`).
pub const KEY_OWNERS: &[(&str, &[&str])] = &[
    ("height", &["bump", "step"]),
    ("start", &["bump", "step"]),
    ("length", &["bump"]),
    ("amplitude", &["sine"]),
    ("frequency", &["sine"]),
    ("path", &["csv"]),
    ("time_s", &["table"]),
    ("height_m", &["table"]),
    ("class", &["iso8608"]),
    ("speed", &["iso8608"]),
    ("seed", &["iso8608"]),
    ("harmonics", &["iso8608"]),
    ("min_spatial_frequency", &["iso8608"]),
    ("max_spatial_frequency", &["iso8608"]),
];

/// A csv road that could not be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CsvError {
    /// The file could not be read.
    Read {
        /// The file.
        file: PathBuf,
        /// Why.
        why: String,
    },
    /// The file's content is not a road.
    Content {
        /// The file.
        file: PathBuf,
        /// What is wrong, with the line.
        why: String,
    },
}

/// Parse the bytes of a csv road file; errors name the line (1-based).
pub fn parse_csv(bytes: &[u8]) -> Result<Table, String> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(bytes);
    let mut records = reader.records();
    // a record's position is where the reader began scanning, before the blank lines it
    // skipped: count the lines up to the record's first byte instead
    let line_of = |r: &csv::StringRecord| {
        let from = r
            .position()
            .map_or(0, |p| p.byte() as usize)
            .min(bytes.len());
        let start = from
            + bytes[from..]
                .iter()
                .take_while(|b| matches!(b, b'\r' | b'\n'))
                .count();
        1 + bytes[..start].iter().filter(|b| **b == b'\n').count() as u64
    };
    let header = loop {
        match records.next() {
            None => return Err("the file is empty; expected the header `time_s,height_m`".into()),
            Some(Err(e)) => return Err(csv_error(&e)),
            Some(Ok(r)) if r.iter().all(str::is_empty) => continue,
            Some(Ok(r)) => break r,
        }
    };
    if header.iter().collect::<Vec<_>>() != ["time_s", "height_m"] {
        return Err(format!(
            "line {}: expected the header `time_s,height_m`, found `{}`",
            line_of(&header),
            record_text(&header)
        ));
    }
    let (mut times, mut heights) = (Vec::new(), Vec::new());
    for r in records {
        let r = r.map_err(|e| csv_error(&e))?;
        if r.iter().all(str::is_empty) {
            continue;
        }
        let line = line_of(&r);
        if r.len() != 2 {
            return Err(format!(
                "line {line}: expected 2 comma-separated numbers, found {} fields in `{}`",
                r.len(),
                record_text(&r)
            ));
        }
        let num = |s: &str, what: &str| -> Result<f64, String> {
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(format!("line {line}: {what} `{s}` is not a finite number")),
            }
        };
        let t = num(&r[0], "time_s")?;
        let y = num(&r[1], "height_m")?;
        if let Some(&prev) = times.last() {
            if t <= prev {
                return Err(format!(
                    "line {line}: time {t} is not greater than the previous time {prev}"
                ));
            }
        }
        times.push(t);
        heights.push(y);
    }
    Table::new(times, heights).map_err(|e| e.to_string())
}

/// A record as a line of the file would hold it (written by the csv crate's writer:
/// fields quoted where they must be), for messages.
fn record_text(r: &csv::StringRecord) -> String {
    let mut w = crate::output::csv_writer(Vec::new());
    let bytes = w
        .write_record(r)
        .ok()
        .and_then(|()| w.into_inner().ok())
        .unwrap_or_default();
    let text = String::from_utf8_lossy(&bytes);
    text.strip_suffix('\n').unwrap_or(&text).to_string()
}

fn csv_error(e: &csv::Error) -> String {
    match e.position() {
        Some(p) => format!("line {}: {e}", p.line()),
        None => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(s: &str) -> String {
        parse_csv(s.as_bytes()).unwrap_err()
    }

    #[test]
    fn parses_quotes_blank_lines_spaces_and_a_byte_order_mark() {
        let ok = parse_csv(b"time_s,height_m\n0,0\n1, 0.01\n\n\"2\",\"0\"\n").unwrap();
        let m = e("time_s,height_m\n0,0\n\n\n\"1\n\",0\n2,x\n");
        assert!(m.starts_with("line 7:"), "{m}");
        assert_eq!(ok.times(), &[0.0, 1.0, 2.0]);
        assert_eq!(ok.heights(), &[0.0, 0.01, 0.0]);
        let bom = parse_csv(b"\xEF\xBB\xBFtime_s,height_m\r\n0,0\r\n1,0.02\r\n").unwrap();
        assert_eq!(bom.heights(), &[0.0, 0.02]);
    }

    #[test]
    fn errors_name_the_line() {
        assert!(e("t,y\n0,0\n1,1\n").contains("line 1"));
        let m = e("\ntime,height\n0,0\n1,1\n");
        assert!(m.contains("line 2"), "{m}");
        let m = e("time_s,height_m\n0,0\n1,x\n");
        assert!(m.contains("line 3") && m.contains("height_m"), "{m}");
        assert!(e("time_s,height_m\n0,0\n0,1\n").contains("line 3"));
        assert!(e("time_s,height_m\n0,0\n").contains("at least two"));
        assert!(e("time_s,height_m\n0,0,1\n").contains("line 2"));
        assert!(e("").contains("empty"));
        assert!(e("time_s,height_m\n0,0\n1,NaN\n").contains("line 3"));
        assert!(e("time_s,height_m\n0,0\n\"1,0\n").contains("line 3"));
    }
}
