//! Output files: written atomically (a temporary file in the same folder, then a
//! rename), so an error never leaves a half-written file that looks complete.
//!
//! Numbers are written in shortest round-trip form (`ryu`): parsing them back gives the
//! same `f64` bit for bit. CSV files go through the `csv` crate's writer
//! ([`csv_writer`]); JSON documents are typed results (`#[derive(Serialize)]`, fields in
//! the order of the file's keys) built from the pieces here — [`Provenance`],
//! [`IndicatorValues`], [`StabilityDocument`] / [`StabilityCheck`], [`Entries`] for keys
//! known at run time — with their units from the one table, [`crate::units`]. A number
//! that is not finite is written `null`.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use ridelab_control::Stability;
use ridelab_model::CarSignal;
use ridelab_sim::{Indicators, Recorder, Sample, Trace};
use serde::{Serialize, Serializer};
use serde_json::Value;

use crate::scenario::{ControllerSpec, InputError, Scenario};

/// Create the output folder (and parents); an error names the folder.
pub fn prepare_dir(dir: &Path) -> Result<PathBuf, InputError> {
    std::fs::create_dir_all(dir).map_err(|e| {
        InputError(format!(
            "{}: cannot create the output folder: {e}",
            dir.display()
        ))
    })?;
    // Probe writability now, before any long computation.
    let probe = dir.join(format!(".ridelab-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| {
        InputError(format!(
            "{}: the output folder is not writable: {e}",
            dir.display()
        ))
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(dir.to_path_buf())
}

/// Write `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Write to `path` atomically through `fill`, which streams into a buffered temporary
/// file in the same folder; the rename happens only if everything was written
/// ([`ridelab_moga::checkpoint::write_atomic_with`], the one implementation).
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    ridelab_moga::checkpoint::write_atomic_with(path, fill)
        .with_context(|| format!("{}: cannot write", path.display()))
}

/// The text of a JSON document as the files hold it (`indicators.json`, …): pretty-printed,
/// with a final newline. One definition, so that Python's `Run.to_files` writes the
/// CLI's bytes.
pub fn json_document(doc: &impl Serialize) -> serde_json::Result<String> {
    Ok(serde_json::to_string_pretty(doc)? + "\n")
}

/// Shortest round-trip decimal form of `x` (`NaN`, `inf`, `-inf` for non-finite values).
pub fn num(x: f64) -> String {
    if x.is_finite() {
        let mut b = ryu::Buffer::new();
        b.format_finite(x).to_string()
    } else if x.is_nan() {
        "NaN".into()
    } else if x > 0.0 {
        "inf".into()
    } else {
        "-inf".into()
    }
}

/// The columns of `trace.csv`, with units, in order.
pub const TRACE_COLUMNS: &[(&str, &str)] = &[
    ("t", "s"),
    ("ys", "m"),
    ("ys_dot", "m/s"),
    ("yus", "m"),
    ("yus_dot", "m/s"),
    ("y0", "m"),
    ("u", "N"),
    ("d", "N"),
    ("ys_ddot", "m/s^2"),
    ("u_dot", "N/s"),
    ("suspension_travel", "m"),
    ("tire_deflection", "m"),
    ("tire_force", "N"),
    ("sigma", "m/s"),
    ("v", "m/s^2"),
    ("u_eq", "N"),
    ("u_sw", "N"),
    ("u_cmd", "N"),
    ("f_act", "N"),
    ("ys_meas", "m"),
    ("ys_dot_meas", "m/s"),
    ("yus_meas", "m"),
    ("yus_dot_meas", "m/s"),
    ("a_w", "m/s^2"),
];

/// The columns of `trace.csv` for `trace` ([`trace_columns_for`] its car's signals).
pub fn trace_columns(trace: &Trace) -> Vec<(String, &'static str)> {
    trace_columns_for(&trace.car_signals)
}

/// The columns of `trace.csv`, with units, in order: [`TRACE_COLUMNS`], and when a car's
/// sensors (`car_signals`) and an estimator fed the law (docs/model.md §16) the four
/// `*_meas` columns named `ys_hat, ys_dot_hat, yus_hat, yus_dot_hat` (the estimate of
/// `[ys − y0, ẏs, yus − y0, ẏus]`) followed by one `<signal>_meas` column per signal.
pub fn trace_columns_for(car_signals: &[CarSignal]) -> Vec<(String, &'static str)> {
    let estimated = !car_signals.is_empty();
    let mut columns: Vec<(String, &'static str)> = TRACE_COLUMNS
        .iter()
        .map(|&(name, unit)| match name.strip_suffix("_meas") {
            Some(state) if estimated => (format!("{state}_hat"), unit),
            _ => (name.to_string(), unit),
        })
        .collect();
    for s in car_signals {
        columns.push((format!("{}_meas", s.name()), ascii_unit(s.unit())));
    }
    columns
}

/// A signal's unit as the files write units (ASCII: `m/s^2` for `m/s²`).
fn ascii_unit(unit: &'static str) -> &'static str {
    match unit {
        "m/s²" => "m/s^2",
        other => other,
    }
}

/// The writer of every CSV file: `,` between fields, `\n` after each record, a field
/// quoted only when it must be ([`crate::table::Table::write_csv`] and `trace.csv`).
pub fn csv_writer<W: Write>(w: W) -> csv::Writer<W> {
    csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(w)
}

/// `trace.csv` written as the run goes (a [`Recorder`]): a header row
/// ([`trace_columns_for`]), then the rows of samples `k = 0, every, 2·every, …`
/// (`every ≥ 1`; decimation by keeping every `every`-th sample: each row is a sample as
/// it was, `u_dot` still the rate over one sample interval). The first write error is
/// kept, the later rows skipped, and [`TraceCsv::finish`] returns it.
pub struct TraceCsv<'w> {
    out: csv::Writer<&'w mut dyn Write>,
    tire_stiffness: f64,
    every: usize,
    signals: usize,
    buffer: ryu::Buffer,
    error: Option<std::io::Error>,
}

impl<'w> TraceCsv<'w> {
    /// A trace of a run whose car measures `car_signals` (none: the state's sensors),
    /// on a tire of `tire_stiffness` (N/m, for the dynamic tire force), into `w`; writes
    /// the header.
    pub fn new(
        w: &'w mut dyn Write,
        car_signals: &[CarSignal],
        tire_stiffness: f64,
        every: usize,
    ) -> std::io::Result<Self> {
        let mut out = csv_writer(w);
        out.write_record(trace_columns_for(car_signals).iter().map(|c| c.0.as_str()))?;
        Ok(Self {
            out,
            tire_stiffness,
            every: every.max(1),
            signals: car_signals.len(),
            buffer: ryu::Buffer::new(),
            error: None,
        })
    }

    fn row(&mut self, s: &Sample) -> std::io::Result<()> {
        let [ys, ys_dot, yus, yus_dot] = s.x;
        let row = [
            s.t,
            ys,
            ys_dot,
            yus,
            yus_dot,
            s.y0,
            s.u,
            s.d,
            s.ys_ddot,
            s.u_dot,
            ys - yus,
            yus - s.y0,
            self.tire_stiffness * (yus - s.y0),
            s.signals.sigma,
            s.signals.integral,
            s.signals.equivalent,
            s.signals.switching,
            s.u_cmd,
            s.f_act,
            s.meas[0],
            s.meas[1],
            s.meas[2],
            s.meas[3],
            s.a_w,
        ];
        for &v in row.iter().chain(&s.car_meas[..self.signals]) {
            field(&mut self.out, &mut self.buffer, v)?;
        }
        self.out.write_record(None::<&[u8]>)?;
        Ok(())
    }

    /// Flush the rows; the first error of any write.
    pub fn finish(mut self) -> std::io::Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.flush()
    }
}

/// One number of a csv row: its shortest round-trip form, `NaN`, `inf` or `-inf`.
fn field<W: Write>(out: &mut csv::Writer<W>, b: &mut ryu::Buffer, v: f64) -> csv::Result<()> {
    if v.is_finite() {
        out.write_field(b.format_finite(v))
    } else {
        out.write_field(num(v))
    }
}

/// A csv file of columns of numbers: a header of `names`, then row `k` of every column
/// (each as long as the first), written as `trace.csv` writes its numbers
/// ([`TraceCsv`]): the bytes `ridelab simulate` writes for the same columns.
pub fn write_columns_csv(
    w: &mut dyn Write,
    names: &[String],
    columns: &[&[f64]],
) -> std::io::Result<()> {
    let n = columns.first().map_or(0, |c| c.len());
    if let Some((name, c)) = names.iter().zip(columns).find(|(_, c)| c.len() != n) {
        return Err(std::io::Error::other(format!(
            "column {name} has {} values, the first column {n}",
            c.len()
        )));
    }
    let mut out = csv_writer(w);
    out.write_record(names)?;
    let mut b = ryu::Buffer::new();
    for k in 0..n {
        for c in columns {
            field(&mut out, &mut b, c[k])?;
        }
        out.write_record(None::<&[u8]>)?;
    }
    out.flush()
}

impl Recorder for TraceCsv<'_> {
    fn record(&mut self, s: &Sample) {
        if self.error.is_none() && s.k.is_multiple_of(self.every) {
            if let Err(e) = self.row(s) {
                self.error = Some(e);
            }
        }
    }
}

/// An ordered object of keys known only at run time (gains, variables, statistics per
/// indicator): `(key, value)` serialised as a JSON object in this order.
#[derive(Clone, Debug, PartialEq)]
pub struct Entries<K, V>(pub Vec<(K, V)>);

impl<K, V> Default for Entries<K, V> {
    fn default() -> Self {
        Self(Vec::new())
    }
}

impl<K, V> FromIterator<(K, V)> for Entries<K, V> {
    fn from_iter<I: IntoIterator<Item = (K, V)>>(iter: I) -> Self {
        Self(iter.into_iter().collect())
    }
}

impl<K: AsRef<str>, V> Entries<K, V> {
    /// The value of `key`.
    pub fn get(&self, key: &str) -> Option<&V> {
        self.0
            .iter()
            .find(|(k, _)| k.as_ref() == key)
            .map(|(_, v)| v)
    }
}

impl<K: Serialize, V: Serialize> Serialize for Entries<K, V> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

/// A number of a document: a real (`null` when not finite) or a count.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Number {
    /// A real value.
    Real(#[serde(serialize_with = "finite_or_null")] f64),
    /// A count (`psi3`).
    Count(u64),
}

impl Number {
    /// As a real.
    pub fn value(&self) -> f64 {
        match *self {
            Self::Real(x) => x,
            Self::Count(n) => n as f64,
        }
    }
}

/// `x` if finite, else `None` (a `null` in JSON: not computed, or no number).
pub fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Serialise an `f64` as [`finite`] does: `null` unless finite.
pub fn finite_or_null<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    finite(*x).serialize(s)
}

/// The quarter car's indicators as `indicators.json` writes them: docs/model.md §5 and
/// §10 keys in the order of [`Indicators::NAMES`], `psi3` an integer, an indicator that
/// was not computed `null`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IndicatorValues(pub Indicators);

impl IndicatorValues {
    /// `(key, value)` in order (`psi3` a count).
    pub fn entries(&self) -> impl Iterator<Item = (&'static str, Number)> + '_ {
        self.0.named().into_iter().map(|(k, v)| {
            let v = match k {
                "psi3" => Number::Count(self.0.psi3),
                _ => Number::Real(v),
            };
            (k, v)
        })
    }
}

impl Serialize for IndicatorValues {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.entries())
    }
}

/// Every ISO 2631-1 Annex C comfort reaction whose band contains `aw_rms` (m/s²).
pub fn comfort_reaction_list(aw_rms: f64) -> Vec<&'static str> {
    ridelab_model::iso2631::comfort_reactions(aw_rms).collect()
}

/// The stability check with the margins as `margin_1`, `margin_2` (the form of
/// `reproduce`'s and `compare`'s `results.json`; `indicators.json` and
/// `compromise.json` name them: [`StabilityDocument`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StabilityCheck {
    /// The disturbance bound `D` (N).
    pub disturbance_bound: f64,
    /// `Δ = D/ms` (m/s²).
    pub delta: f64,
    /// Whether the conditions are met.
    pub satisfied: bool,
    /// The first margin (`None`: not finite).
    pub margin_1: Option<f64>,
    /// The second margin (`None`: not finite).
    pub margin_2: Option<f64>,
}

impl StabilityCheck {
    /// The check `s` under the disturbance bound `D` (N).
    pub fn of(s: &Stability, disturbance_bound: f64) -> Self {
        Self {
            disturbance_bound,
            delta: s.delta,
            satisfied: s.satisfied,
            margin_1: finite(s.margin_1),
            margin_2: finite(s.margin_2),
        }
    }
}

/// The stability check of a controller, each margin named after what it is
/// (docs/model.md §4); units: [`crate::units::Units::stability`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StabilityDocument {
    /// The disturbance bound `D` (N).
    pub disturbance_bound: f64,
    /// `Δ = D/ms` (m/s²).
    pub delta: f64,
    /// Whether the conditions are met.
    pub satisfied: bool,
    /// The margins of the controller's conditions.
    #[serde(flatten)]
    pub margins: Margins,
}

/// The margins of the stability conditions (docs/model.md §4); `None` where not finite.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Margins {
    /// Super-twisting: `k1 − 2Δ`, the bound `k1·Δ²/(8(k1 − 2Δ))` on `k2` (`None` while
    /// `k1 ≤ 2Δ`) and `k2` less that bound.
    SuperTwisting {
        /// `k1 − 2Δ`.
        k1_minus_2delta: Option<f64>,
        /// `k1·Δ²/(8(k1 − 2Δ))`.
        k2_bound: Option<f64>,
        /// `k2 − k2_bound`.
        k2_minus_k2_bound: Option<f64>,
    },
    /// SMC: `k − Δ`.
    Smc {
        /// `k − Δ`.
        k_minus_delta: Option<f64>,
    },
}

impl StabilityDocument {
    /// The check `s` of `spec` under the disturbance bound `D` (N).
    pub fn of(spec: &ControllerSpec, s: &Stability, disturbance_bound: f64) -> Self {
        let margins = spec.margins(s).unwrap_or(Margins::Smc {
            k_minus_delta: finite(s.margin_1),
        });
        Self {
            disturbance_bound,
            delta: s.delta,
            satisfied: s.satisfied,
            margins,
        }
    }
}

/// The stability check of `spec` ([`StabilityDocument`]; `None` for kinds without
/// conditions).
pub fn stability_document(
    spec: &ControllerSpec,
    s: &Option<Stability>,
    disturbance_bound: f64,
) -> Option<StabilityDocument> {
    s.as_ref()
        .map(|s| StabilityDocument::of(spec, s, disturbance_bound))
}

/// SHA-256 of `bytes`, in lowercase hexadecimal (what `sha256sum` prints).
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The files a scenario was read from — the scenario file and a csv road's file — each
/// with the SHA-256 of its content now, in that order.
pub fn input_files(scenario: &Scenario) -> anyhow::Result<Vec<(String, String)>> {
    let mut files = Vec::new();
    if let Some(p) = scenario.source() {
        let bytes = std::fs::read(p).with_context(|| format!("{}: cannot read", p.display()))?;
        files.push((p.display().to_string(), sha256_hex(&bytes)));
    }
    if let Some(c) = scenario.road_spec().csv_source() {
        let bytes = std::fs::read(&c.resolved)
            .with_context(|| format!("{}: cannot read", c.resolved.display()))?;
        files.push((c.resolved.display().to_string(), sha256_hex(&bytes)));
    }
    Ok(files)
}

/// The fingerprint of the resolved scenario: `sha256:` and the SHA-256 of
/// [`Scenario::to_toml`] (what `ridelab check` prints), so two runs with equal
/// fingerprints ran the same scenario, however it was written (defaults, `--set`).
pub fn scenario_fingerprint(scenario: &Scenario) -> String {
    format!("sha256:{}", sha256_hex(scenario.to_toml().as_bytes()))
}

/// What produced a document: `ridelab_version`, the `scenario` and the `road` kind.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Provenance {
    /// The version of ridelab.
    pub ridelab_version: &'static str,
    /// The scenario.
    pub scenario: ScenarioOrigin,
    /// The road's kind (`flat`, `bump`, …).
    pub road: &'static str,
}

/// A scenario as a document records it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScenarioOrigin {
    /// The file (`None` for the embedded paper scenario).
    pub path: Option<String>,
    /// [`scenario_fingerprint`].
    pub fingerprint: String,
    /// Every file read ([`input_files`]).
    pub inputs: Vec<InputFile>,
}

/// A file read, with the SHA-256 of its content.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InputFile {
    /// The path as given.
    pub path: String,
    /// [`sha256_hex`] of its content.
    pub sha256: String,
}

impl Provenance {
    /// The provenance of a document about `scenario` (reads its files for their
    /// SHA-256).
    pub fn of(scenario: &Scenario) -> anyhow::Result<Self> {
        Ok(Self {
            ridelab_version: env!("CARGO_PKG_VERSION"),
            scenario: ScenarioOrigin {
                path: scenario.source().map(|p| p.display().to_string()),
                fingerprint: scenario_fingerprint(scenario),
                inputs: input_files(scenario)?
                    .into_iter()
                    .map(|(path, sha256)| InputFile { path, sha256 })
                    .collect(),
            },
            road: scenario.road_spec().kind(),
        })
    }
}

/// `v` as a JSON value (a value that serialises to JSON; a non-finite float is `null`).
pub(crate) fn value(v: &impl Serialize) -> Value {
    serde_json::to_value(v).expect("a document serialises to JSON")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for x in [0.1, 1.0 / 3.0, 1e-300, -2.5e17, 0.0, 1e-7, 123456.789] {
            assert_eq!(num(x).parse::<f64>().unwrap(), x);
        }
        assert_eq!(num(0.1), "0.1");
        assert_eq!(num(f64::NAN), "NaN");
    }

    #[test]
    fn atomic_write_replaces_whole_file() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.json");
        write_atomic(&p, b"first").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"second");
        let leftovers: Vec<_> = std::fs::read_dir(d.path()).unwrap().collect();
        assert_eq!(leftovers.len(), 1);
    }
}
