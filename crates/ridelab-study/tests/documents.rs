//! The JSON documents as typed results: every key of a `units` object names a number of
//! its document and every number has a unit (the one table, `ridelab_study::units`); the
//! indicators are written as the docs say (`psi3` an integer, a value not computed
//! `null`); the stability check names its margins after the controller's conditions.

use std::path::Path;

use ridelab_study::output::{IndicatorValues, StabilityDocument};
use ridelab_study::scenario::{ControllerKind, ControllerSpec, Scenario};
use ridelab_study::tune::{self, Target};
use ridelab_study::{simulate, units};
use serde_json::Value;

fn half_car() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/half-car.toml");
    Scenario::load(&path).expect("the shipped half-car scenario")
}

/// The value at the dotted path `key` of `doc` (`indicators.rci` → doc.indicators.rci).
fn at<'a>(doc: &'a Value, key: &str) -> Option<&'a Value> {
    key.split('.').try_fold(doc, |v, part| v.get(part))
}

/// A number, a flag, `null` (a number not computed), or an array of them.
fn numeric(v: &Value) -> bool {
    match v {
        Value::Number(_) | Value::Bool(_) | Value::Null => true,
        Value::Array(a) => a.iter().all(numeric),
        _ => false,
    }
}

/// Every unit names a number (or an array of numbers, or a flag) of `doc`, and every
/// number of `doc` outside `skip` has a unit, its own or its array's.
fn check_units(doc: &Value, skip: &[&str]) {
    let units = doc["units"].as_object().expect("a units object");
    for (key, unit) in units {
        let v = at(doc, key).unwrap_or_else(|| panic!("unit of a missing key {key}"));
        assert!(numeric(v), "{key} ({unit}) is not a number: {v}");
        if let (Some(a), Some(u)) = (v.as_array(), unit.as_array()) {
            assert_eq!(a.len(), u.len(), "{key}: one unit per element");
        }
    }
    fn walk(path: &str, v: &Value, units: &serde_json::Map<String, Value>, skip: &[&str]) {
        if skip
            .iter()
            .any(|s| path == *s || path.starts_with(&format!("{s}.")))
        {
            return;
        }
        match v {
            Value::Object(m) => {
                for (k, x) in m {
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    walk(&p, x, units, skip);
                }
            }
            Value::Number(_) => assert!(units.contains_key(path), "{path} has no unit"),
            Value::Array(a) if a.iter().any(|x| x.is_number() || x.is_array()) => {
                assert!(units.contains_key(path), "{path} has no unit")
            }
            _ => {}
        }
    }
    walk("", doc, units, skip);
}

#[test]
fn indicators_json_gives_every_number_a_unit_of_the_table() {
    let paper = Scenario::paper();
    for &kind in ControllerKind::ALL {
        let spec = ControllerSpec::default_for(kind);
        let s = paper.with_controller(spec).unwrap();
        let run = simulate::run(&s, &spec).unwrap();
        let doc = serde_json::to_value(
            simulate::indicators_document(
                &s,
                &run.controller,
                &run.indicators,
                run.trace.len(),
                &[],
            )
            .unwrap(),
        )
        .unwrap();
        check_units(&doc, &["units", "scenario"]);
        for name in ridelab_sim::Indicators::NAMES {
            assert_eq!(
                doc["units"][name].as_str(),
                units::indicator_unit(name),
                "{name}"
            );
        }
        assert_eq!(doc["controller"], kind.name());
        assert_eq!(doc.get("lqr_gain").is_some(), kind == ControllerKind::Lqr);
    }
}

#[test]
fn compromise_json_gives_every_number_a_unit_of_the_table() {
    for (s, kind) in [
        (Scenario::paper(), ControllerKind::Hosmc),
        (Scenario::paper(), ControllerKind::Lqr),
        (half_car(), ControllerKind::Lqr),
        (half_car(), ControllerKind::Skyhook),
    ] {
        let (problem, result) = tune::tune_in_memory(&s, kind, "nsga2", Some(8), 2, 1, 1).unwrap();
        let target = Target::Controller(Box::new(problem));
        let r = tune::results(&target, "nsga2", 1, &result).unwrap();
        let doc = serde_json::to_value(&r.compromise).unwrap();
        // `seed` and the indices are counts without a unit of their own
        check_units(&doc, &["units", "scenario", "seed", "index", "knee_index"]);
        let names: &[&str] = match s.half_car() {
            Some(_) => &ridelab_study::half_car::HalfCarIndicators::NAMES,
            None => &ridelab_sim::Indicators::NAMES,
        };
        for name in names {
            let key = format!("indicators.{name}");
            assert_eq!(
                doc["units"][&key].as_str(),
                units::indicator_unit(name),
                "{key}"
            );
        }
        let gain = &doc["lqr_gain"];
        match (kind, s.half_car()) {
            (ControllerKind::Lqr, None) => assert_eq!(gain.as_array().map(Vec::len), Some(4)),
            (ControllerKind::Lqr, Some(_)) => {
                assert_eq!(gain.as_array().map(Vec::len), Some(2));
                assert_eq!(doc["units"]["lqr_gain"], units::HALF_CAR_LQR_GAIN);
            }
            _ => assert!(gain.is_null()),
        }
    }
}

#[test]
fn indicators_are_written_as_documented() {
    let s = Scenario::paper();
    let spec = *s.controller();
    // without the comfort filter the ISO 2631 indicators are not computed
    let sim = s.simulator_with(false).unwrap();
    let i = simulate::indicators_with(&s, &sim, &spec).unwrap();
    let v = serde_json::to_value(IndicatorValues(i)).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(keys, ridelab_sim::Indicators::NAMES);
    assert_eq!(v["psi3"].as_u64(), Some(i.psi3));
    assert_eq!(v["rci"].as_f64(), Some(i.rci));
    for name in ["aw_rms", "vdv", "mtvv", "crest_factor"] {
        assert!(v[name].is_null(), "{name}: {}", v[name]);
    }
}

#[test]
fn stability_margins_are_named_after_the_conditions() {
    let s = Scenario::paper();
    let d = s.tuning().disturbance_bound();
    let keys = |kind| {
        let spec = ControllerSpec::default_for(kind);
        let doc: Option<StabilityDocument> =
            ridelab_study::output::stability_document(&spec, &s.stability(&spec), d);
        let v = serde_json::to_value(doc).unwrap();
        v.as_object()
            .map(|m| m.keys().cloned().collect::<Vec<_>>())
            .unwrap_or_default()
    };
    assert_eq!(
        keys(ControllerKind::Hosmc),
        [
            "disturbance_bound",
            "delta",
            "satisfied",
            "k1_minus_2delta",
            "k2_bound",
            "k2_minus_k2_bound"
        ]
    );
    assert_eq!(
        keys(ControllerKind::Smc),
        ["disturbance_bound", "delta", "satisfied", "k_minus_delta"]
    );
    assert!(keys(ControllerKind::Passive).is_empty());
}
