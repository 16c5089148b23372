//! Output files: written atomically (a temporary file in the same folder, then a
//! rename), so an error never leaves a half-written file that looks complete.
//!
//! Numbers are written in shortest round-trip form (`ryu`): parsing them back gives the
//! same `f64` bit for bit.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use ridelab_control::Stability;
use ridelab_sim::{Indicators, Trace};
use serde_json::{json, Map, Value};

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

/// `trace.csv`: a header row, then one row per sample (see [`TRACE_COLUMNS`]), streamed
/// into `w`.
pub fn write_trace_csv(
    w: &mut dyn Write,
    trace: &Trace,
    tire_stiffness: f64,
) -> std::io::Result<()> {
    write_trace_csv_every(w, trace, tire_stiffness, 1)
}

/// [`write_trace_csv`] with the rows of samples `k = 0, every, 2·every, …` only
/// (`every ≥ 1`; decimation by keeping every `every`-th sample: each row is a sample
/// as it was, `u_dot` still the rate over one sample interval).
pub fn write_trace_csv_every(
    w: &mut dyn Write,
    trace: &Trace,
    tire_stiffness: f64,
    every: usize,
) -> std::io::Result<()> {
    let header: Vec<&str> = TRACE_COLUMNS.iter().map(|c| c.0).collect();
    writeln!(w, "{}", header.join(","))?;
    let mut b = ryu::Buffer::new();
    let mut line = String::with_capacity(400);
    for k in (0..trace.len()).step_by(every.max(1)) {
        let row = [
            trace.t[k],
            trace.ys[k],
            trace.ys_dot[k],
            trace.yus[k],
            trace.yus_dot[k],
            trace.y0[k],
            trace.u[k],
            trace.d[k],
            trace.ys_ddot[k],
            trace.u_dot[k],
            trace.ys[k] - trace.yus[k],
            trace.yus[k] - trace.y0[k],
            tire_stiffness * (trace.yus[k] - trace.y0[k]),
            trace.sigma[k],
            trace.integral[k],
            trace.u_equivalent[k],
            trace.u_switching[k],
            trace.u_cmd[k],
            trace.f_act[k],
            trace.ys_meas[k],
            trace.ys_dot_meas[k],
            trace.yus_meas[k],
            trace.yus_dot_meas[k],
            trace.a_w[k],
        ];
        line.clear();
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            if v.is_finite() {
                line.push_str(b.format_finite(*v));
            } else {
                line.push_str(&num(*v));
            }
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}

/// The indicators as a JSON object (docs/model.md §5 and §10 keys at the top level,
/// `psi3` an integer, an indicator that was not computed `null`).
pub fn indicators_json(i: &Indicators) -> Map<String, Value> {
    let mut m = Map::new();
    for (k, v) in i.named() {
        let v = if k == "psi3" {
            json!(i.psi3)
        } else {
            finite_or_null(v)
        };
        m.insert(k.to_string(), v);
    }
    m
}

/// Every ISO 2631-1 Annex C comfort reaction whose band contains `aw_rms` (m/s²).
pub fn comfort_reactions(aw_rms: f64) -> Value {
    json!(ridelab_model::iso2631::comfort_reactions(aw_rms).collect::<Vec<_>>())
}

/// The stability check as JSON with the margins as `margin_1`, `margin_2` (the form of
/// `reproduce`'s `results.json`; `indicators.json` and `compromise.json` name them:
/// [`stability_document`]).
pub fn stability_json(s: &Option<Stability>, disturbance_bound: f64) -> Value {
    match s {
        None => Value::Null,
        Some(s) => json!({
            "disturbance_bound": disturbance_bound,
            "delta": s.delta,
            "satisfied": s.satisfied,
            "margin_1": finite_or_null(s.margin_1),
            "margin_2": finite_or_null(s.margin_2),
        }),
    }
}

/// The stability check of `spec` as JSON, each margin named after what it is
/// (docs/model.md §4): `k_minus_delta` = `k − Δ` (SMC); `k1_minus_2delta` = `k1 − 2Δ`,
/// `k2_bound` = `k1·Δ²/(8(k1 − 2Δ))` (`null` while `k1 ≤ 2Δ`) and `k2_minus_k2_bound`
/// (super-twisting; `null` when not finite). `null` for kinds without conditions.
pub fn stability_document(
    spec: &ControllerSpec,
    s: &Option<Stability>,
    disturbance_bound: f64,
) -> Value {
    let Some(s) = s else { return Value::Null };
    let mut m = Map::new();
    m.insert("disturbance_bound".into(), json!(disturbance_bound));
    m.insert("delta".into(), json!(s.delta));
    m.insert("satisfied".into(), json!(s.satisfied));
    match *spec {
        ControllerSpec::SuperTwisting { k1, .. } => {
            m.insert("k1_minus_2delta".into(), finite_or_null(s.margin_1));
            let bound = if s.margin_1 > 0.0 {
                ridelab_control::stability::super_twisting_k2_bound(k1, s.delta)
            } else {
                f64::NAN
            };
            m.insert("k2_bound".into(), finite_or_null(bound));
            m.insert("k2_minus_k2_bound".into(), finite_or_null(s.margin_2));
        }
        _ => {
            m.insert("k_minus_delta".into(), finite_or_null(s.margin_1));
        }
    }
    Value::Object(m)
}

/// Units of the keys of [`stability_document`] for `spec` (`stability.KEY`).
pub fn stability_units(spec: &ControllerSpec) -> Vec<(String, String)> {
    let mut u = vec![
        ("stability.disturbance_bound", "N"),
        ("stability.delta", "m/s^2"),
        ("stability.satisfied", "-"),
    ];
    match spec {
        ControllerSpec::SuperTwisting { .. } => u.extend([
            // compared with 2Δ (m/s²) as the paper writes it: see docs/assumptions.md
            ("stability.k1_minus_2delta", "m^0.5/s^1.5"),
            ("stability.k2_bound", "m/s^3"),
            ("stability.k2_minus_k2_bound", "m/s^3"),
        ]),
        ControllerSpec::Smc { .. } => u.push(("stability.k_minus_delta", "m/s^2")),
        _ => return vec![],
    }
    u.into_iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// A unit as written in files: ASCII, `^` for powers (decimal exponents), `*` for
/// products, `-` for dimensionless numbers and counts (`m^½/s^1.5` → `m^0.5/s^1.5`,
/// `N·s/m` → `N*s/m`, `m/s²` → `m/s^2`).
pub fn file_unit(unit: &str) -> String {
    let mut s = String::with_capacity(unit.len() + 4);
    for c in unit.chars() {
        match c {
            '½' => s.push_str("0.5"),
            '²' => s.push_str("^2"),
            '³' => s.push_str("^3"),
            '·' => s.push('*'),
            '–' => s.push('-'),
            c => s.push(c),
        }
    }
    s
}

/// The units of the gains of `spec` (`gains.KEY`), as written in files.
pub fn gain_units(spec: &ControllerSpec) -> Vec<(String, String)> {
    spec.parameters()
        .into_iter()
        .map(|(k, _, u)| (format!("gains.{k}"), file_unit(u)))
        .collect()
}

/// The units of the indicators, `prefix` + key (e.g. `indicators.rci`).
pub fn indicator_units(prefix: &str) -> Vec<(String, String)> {
    INDICATOR_UNITS
        .iter()
        .map(|(k, u, _)| (format!("{prefix}{k}"), u.to_string()))
        .collect()
}

/// The units of `lqr_gain` (`K` of `c = −K·m`), element by element.
pub const LQR_GAIN_UNITS: [&str; 4] = ["N/m", "N*s/m", "N/m", "N*s/m"];

/// A `units` object: key (a dotted path for nested keys) → unit as written in files
/// ([`file_unit`]).
pub fn units_object(units: Vec<(String, String)>) -> Value {
    Value::Object(units.into_iter().map(|(k, u)| (k, json!(u))).collect())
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

/// What produced a document: `ridelab_version`, and `scenario` — the file (`path`, `null`
/// for the embedded paper scenario), the resolved scenario's `fingerprint`, the `inputs`
/// (every file read, with its SHA-256) — and the `road` kind.
pub fn provenance(scenario: &Scenario) -> anyhow::Result<Map<String, Value>> {
    let mut m = Map::new();
    m.insert("ridelab_version".into(), json!(env!("CARGO_PKG_VERSION")));
    let inputs: Vec<Value> = input_files(scenario)?
        .into_iter()
        .map(|(path, sha)| json!({ "path": path, "sha256": sha }))
        .collect();
    m.insert(
        "scenario".into(),
        json!({
            "path": scenario.source().map(|p| p.display().to_string()),
            "fingerprint": scenario_fingerprint(scenario),
            "inputs": inputs,
        }),
    );
    m.insert("road".into(), json!(scenario.road_spec().kind()));
    Ok(m)
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

/// Units of the indicator keys, for tables and docs.
pub const INDICATOR_UNITS: &[(&str, &str, &str)] = &[
    ("rci", "m/s^2", "ride comfort, rms(ys_ddot)"),
    ("rhi", "N", "road holding, rms(kt(yus - y0))"),
    ("cei", "N", "control effort, rms(u)"),
    ("ci", "N/s", "chattering, rms(u_dot)"),
    ("psi1", "m", "sum |x1r - ys|"),
    ("psi2", "N/s", "rms(u_dot)"),
    ("psi3", "-", "sign changes of ys_ddot"),
    ("psi4", "N", "mean |u - mean|u||"),
    ("psi5", "m/s^2", "mean |ys_ddot - mean|ys_ddot||"),
    ("max_suspension_travel", "m", "max |ys - yus|"),
    ("rms_suspension_travel", "m", "rms(ys - yus)"),
    (
        "max_tire_force_ratio",
        "-",
        "max |kt(yus - y0)| / static load",
    ),
    ("max_abs_u", "N", "max |u|"),
    ("max_abs_ys_ddot", "m/s^2", "max |ys_ddot|"),
    ("aw_rms", "m/s^2", "ISO 2631-1 Wk-weighted rms(a_w)"),
    (
        "vdv",
        "m/s^1.75",
        "vibration dose value (Ts sum a_w^4)^(1/4)",
    ),
    ("mtvv", "m/s^2", "max 1 s running rms of a_w"),
    ("crest_factor", "-", "max |a_w| / aw_rms"),
];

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
