//! `[compare]` (docs/model.md §18): the cases of `ridelab compare` that are more than a
//! controller kind on the scenario's loop.
//!
//! ```toml
//! [compare]
//! controllers = ["passive", "semi-active", "lqr", "hosmc"]   # compare's default list
//!
//! [compare.cases.semi-active]        # a case: the scenario with these tables replaced
//! controller = { kind = "skyhook", c_sky = 3000.0, replace_passive = true }
//! actuator = { kind = "semi_active", damping_min = 300.0, damping_max = 4000.0 }
//! ```
//!
//! A case gives one or more of the controller's own tables — `controller`, `actuator`,
//! `sensors`, `estimator` — and each replaces the scenario's table of that name whole; the
//! car, the road, the disturbance, the sampling, `[tuning]`, `[uncertainty]` and
//! `[frequency]` stay the scenario's, so every case runs on the same car and road and is
//! tuned on the same problem. One exception keeps the cases honest about model mismatch:
//! a case's `controller` without a `nominal` sub-table inherits the scenario's
//! `[controller.nominal]` when its kind reads a model (smc, hosmc, lqr). The case is then
//! validated as a whole scenario, so every rule of the other tables holds for it and a
//! message names the case's table and key.

use std::path::Path;

use toml::Value;

use super::raw::{self, RawCompare};
use super::{ControllerKind, InputError, Scenario};

/// The tables a case may replace.
pub const CASE_TABLES: [&str; 4] = ["controller", "actuator", "sensors", "estimator"];

/// The validated `[compare]` table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CompareSpec {
    /// `controllers`: compare's default list of kinds and case names (`None`: the five
    /// kinds, then the cases).
    pub controllers: Option<Vec<String>>,
    /// The cases, in the order of their names.
    pub cases: Vec<NamedCase>,
}

impl CompareSpec {
    /// The case called `name`.
    pub fn case(&self, name: &str) -> Option<&NamedCase> {
        self.cases.iter().find(|c| c.name == name)
    }
}

/// One `[compare.cases.NAME]`.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedCase {
    /// Its name: the case's id in the report and its files' names.
    pub name: String,
    /// The tables it replaces, in [`CASE_TABLES`] order.
    pub tables: Vec<&'static str>,
    /// The scenario with them replaced (no `[compare]` of its own).
    pub scenario: Box<Scenario>,
}

/// Whether `name` can name a case: lowercase letters, digits, `-` and `_`, starting with a
/// letter or a digit; not a controller kind and not ending in `-tuned` (the ids of
/// compare's other cases), so that it is also a file name.
fn check_name(name: &str) -> Result<(), String> {
    let ok_chars = name
        .chars()
        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_');
    if name.is_empty() || !ok_chars || name.starts_with(['-', '_']) {
        return Err(
            "a case's name is lowercase letters, digits, '-' and '_', starting with a letter or a digit (it names the case's files)"
                .into(),
        );
    }
    if ControllerKind::parse(name).is_some() {
        return Err(format!(
            "is a controller kind; a case's name must differ from {}",
            ControllerKind::names().join(", ")
        ));
    }
    if name.ends_with("-tuned") {
        return Err(
            "ends in -tuned, which compare gives the tuned cases; choose another name".into(),
        );
    }
    Ok(())
}

/// Read `[compare]` of the tree `root` (already checked against [`RawCompare`], and
/// whose other tables make the scenario `file`): every case validated as a scenario.
pub(super) fn read(
    root: &toml::Table,
    raw: RawCompare,
    file: &str,
    dir: Option<&Path>,
) -> Result<CompareSpec, InputError> {
    let mut base = root.clone();
    base.remove("compare");
    let mut cases = Vec::new();
    let table_of = |v: &Value| v.as_table().cloned().unwrap_or_default();
    let given: Vec<(String, toml::Table)> = match root.get("compare").and_then(|c| c.get("cases")) {
        Some(Value::Table(t)) => t.iter().map(|(k, v)| (k.clone(), table_of(v))).collect(),
        _ => Vec::new(),
    };
    for (name, tables) in given {
        let at = format!("[compare.cases.{name}]");
        check_name(&name).map_err(|why| InputError(format!("{file}: {at}: `{name}` {why}")))?;
        if tables.is_empty() {
            return Err(InputError(format!(
                "{file}: {at}: a case replaces at least one of the tables {}",
                CASE_TABLES.map(|t| format!("[{t}]")).join(", ")
            )));
        }
        let mut merged = base.clone();
        let mut replaced = Vec::new();
        for t in CASE_TABLES {
            let Some(v) = tables.get(t) else { continue };
            let mut v = v.clone();
            if t == "controller" {
                inherit_nominal(&mut v, base.get("controller"));
            }
            merged.insert(t.to_string(), v);
            replaced.push(t);
        }
        let name_in_messages = format!("{file} {at}");
        let scenario = super::validate::scenario(
            raw::read(merged, &name_in_messages)?,
            &name_in_messages,
            dir,
        )?;
        cases.push(NamedCase {
            name,
            tables: replaced,
            scenario: Box::new(scenario),
        });
    }
    let controllers = raw.controllers.map(|l| l.0);
    if let Some(list) = &controllers {
        if list.is_empty() {
            return Err(InputError(format!(
                "{file}: [compare] controllers: expected at least one controller or case"
            )));
        }
        for (i, item) in list.iter().enumerate() {
            if ControllerKind::parse(item).is_none() && !cases.iter().any(|c| c.name == *item) {
                return Err(InputError(format!(
                    "{file}: [compare] controllers[{i}]: `{item}` is neither a controller kind ({}) nor a case of [compare.cases]{}",
                    ControllerKind::names().join(", "),
                    case_list(&cases)
                )));
            }
            if list[..i].contains(item) {
                return Err(InputError(format!(
                    "{file}: [compare] controllers[{i}]: `{item}` is listed twice"
                )));
            }
        }
    }
    Ok(CompareSpec { controllers, cases })
}

/// ` (the cases: a, b)`, or ` (it has none)`.
pub fn case_list(cases: &[NamedCase]) -> String {
    if cases.is_empty() {
        " (it has none)".into()
    } else {
        format!(
            " (the cases: {})",
            cases
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
    }
}

/// Give the case's `controller` table the scenario's `nominal` sub-table, when it has
/// none of its own and its kind reads a model.
fn inherit_nominal(case: &mut Value, base: Option<&Value>) {
    let Some(nominal) = base.and_then(|b| b.get("nominal")) else {
        return;
    };
    let Value::Table(t) = case else { return };
    if t.contains_key("nominal") {
        return;
    }
    // a kind left out is the default's, which reads a model; a wrong name is refused by
    // the case's validation either way
    let uses_model = t
        .get("kind")
        .and_then(Value::as_str)
        .and_then(ControllerKind::parse)
        .is_none_or(ControllerKind::uses_model);
    if uses_model {
        t.insert("nominal".into(), nominal.clone());
    }
}
