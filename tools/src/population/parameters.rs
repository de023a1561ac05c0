//! The model's parameters by their FMU names, as fits.json and the presets list them.

use walker3d::variables::{by_name, Access, VARIABLES};
use walker3d::Params;

use crate::calibrate::FITTED;

/// The fit bounds of the fitted parameter `name`.
pub(super) fn bounds(name: &str) -> [f64; 2] {
    FITTED
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, b)| *b)
        .expect("a fitted parameter")
}

/// The field of the model parameter `name`.
pub(super) fn field(name: &str) -> fn(&mut Params) -> &mut f64 {
    match by_name(name).map(|v| &v.access) {
        Some(Access::Model(field)) => *field,
        _ => unreachable!("{name} is a model parameter of the variable table"),
    }
}

/// Every model parameter of `p` by FMU name, as a fit lists them.
pub fn parameters(p: &Params) -> Vec<(String, f64)> {
    VARIABLES
        .iter()
        .filter_map(|v| match v.access {
            Access::Model(f) => Some((v.name.to_owned(), *f(&mut p.clone()))),
            _ => None,
        })
        .collect()
}
