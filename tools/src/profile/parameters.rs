//! The fitted parameters by their FMU names: their bounds, and a parameter set's value
//! of one, or the set with one changed.

use walker3d::variables::{by_name, Access};
use walker3d::Params;

use crate::calibrate::FITTED;

/// The bounds of the fitted parameter `name`.
pub fn bounds(name: &str) -> Option<[f64; 2]> {
    FITTED.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}

/// The `&'static` name in [`FITTED`] equal to `name`.
pub(super) fn fitted_name(name: &str) -> Option<&'static str> {
    FITTED.iter().find(|(n, _)| *n == name).map(|(n, _)| *n)
}

pub(super) fn field(name: &str) -> fn(&mut Params) -> &mut f64 {
    match by_name(name).map(|v| v.access) {
        Some(Access::Model(field)) => field,
        _ => unreachable!("{name} is a model parameter of the variable table"),
    }
}

pub(super) fn value_of(params: &Params, name: &str) -> f64 {
    let mut p = *params;
    *field(name)(&mut p)
}

pub(super) fn with(params: &Params, name: &str, value: f64) -> Params {
    let mut p = *params;
    *field(name)(&mut p) = value;
    p
}
