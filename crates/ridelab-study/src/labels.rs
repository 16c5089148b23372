//! The names a study gives its controllers and gains in messages and reports.

use crate::format::short;
use crate::scenario::{ControllerKind, ControllerSpec};

/// `passive`, `SMC`, `HOSMC`, `sky-hook` or `LQR`: [`ControllerKind::label`].
pub fn controller_label(kind: ControllerKind) -> &'static str {
    kind.label()
}

/// `k = 0.55` or `k1 = 1.43, k2 = 9.69` (at most 4 significant digits; `α` left out, it
/// is fixed), `none` for the passive car.
pub fn gains_text(spec: &ControllerSpec) -> String {
    let gains: Vec<String> = spec
        .parameters()
        .iter()
        .filter(|(k, _, _)| *k != "alpha")
        .map(|(k, v, _)| format!("{k} = {}", short(*v, 4)))
        .collect();
    if gains.is_empty() {
        "none".into()
    } else {
        gains.join(", ")
    }
}
