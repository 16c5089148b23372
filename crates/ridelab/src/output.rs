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

use crate::scenario::InputError;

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
/// file in the same folder; the rename happens only if everything was written.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(&tmp)?);
        fill(&mut f)?;
        let f = f.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("{}: cannot write", path.display()))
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
    let header: Vec<&str> = TRACE_COLUMNS.iter().map(|c| c.0).collect();
    writeln!(w, "{}", header.join(","))?;
    let mut b = ryu::Buffer::new();
    let mut line = String::with_capacity(400);
    for k in 0..trace.len() {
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

/// The stability check as JSON.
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
