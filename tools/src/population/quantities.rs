//! The quantities of a fitted trial that the population reports: their spread over a
//! set of trials, and the regressions of one on another.

use serde::Serialize;

use super::fits::FittedTrial;
use super::statistics::{regress, spread, within_subject, Line, Spread, Within};

/// A quantity of a fitted trial.
#[derive(Clone, Copy)]
pub struct Quantity {
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    pub of: fn(&FittedTrial) -> Option<f64>,
}

/// The quantities whose spread is reported: the identified parameters, then what the
/// trials measure.
pub const QUANTITIES: [Quantity; 9] = [
    Quantity {
        name: "k",
        unit: "N/m",
        description: "leg stiffness, fitted",
        of: |t| Some(t.params.k),
    },
    Quantity {
        name: "k/m",
        unit: "N/m/kg",
        description: "leg stiffness per kg of body mass",
        of: |t| Some(t.params.k / t.mass),
    },
    Quantity {
        name: "zeta",
        unit: "1",
        description: "damping ratio, fitted (at its bound 0 in most fits)",
        of: |t| Some(t.params.zeta),
    },
    Quantity {
        name: "lateral_offset",
        unit: "m",
        description: "apex lateral offset l sin theta0 sin phi0 of the fitted gait",
        of: |t| t.lateral_offset,
    },
    Quantity {
        name: "phi0",
        unit: "rad",
        description: "3D apex angle, fitted (weakly identified: through the lateral offset)",
        of: |t| Some(t.params.phi0),
    },
    Quantity {
        name: "step_frequency",
        unit: "Hz",
        description: "step frequency, measured",
        of: |t| Some(t.step_frequency),
    },
    Quantity {
        name: "speed",
        unit: "m/s",
        description: "walking speed, measured",
        of: |t| t.speed,
    },
    Quantity {
        name: "step_length",
        unit: "m",
        description: "step length, measured (speed / step frequency)",
        of: |t| t.step_length,
    },
    Quantity {
        name: "mass",
        unit: "kg",
        description: "body mass, measured",
        of: |t| Some(t.mass),
    },
];

pub(super) fn quantity(name: &str) -> Quantity {
    *QUANTITIES
        .iter()
        .find(|q| q.name == name)
        .expect("a quantity of QUANTITIES")
}

/// A quantity's spread as the report lists it: its name, its unit and the spread (none
/// where no trial has it).
pub(super) type SpreadRow = (&'static str, &'static str, Option<Spread>);

/// The spread of every quantity over `trials`.
pub(super) fn spreads(trials: &[&FittedTrial]) -> Vec<SpreadRow> {
    QUANTITIES
        .iter()
        .map(|q| {
            let v: Vec<f64> = trials.iter().filter_map(|t| (q.of)(t)).collect();
            (q.name, q.unit, spread(&v))
        })
        .collect()
}

/// The median of the quantity `name` among spread rows (none where no trial has it).
pub(super) fn median_of(rows: &[SpreadRow], name: &str) -> Option<f64> {
    rows.iter()
        .find(|(n, _, _)| *n == name)
        .and_then(|(_, _, s)| s.map(|s| s.median))
}

/// A regression of the report: its variables' names and units, the pooled line and
/// the within-subject slope.
#[derive(Clone, Debug, Serialize)]
pub struct Regression {
    pub y: &'static str,
    pub x: &'static str,
    pub y_unit: &'static str,
    pub x_unit: &'static str,
    pub line: Line,
    pub within: Option<Within>,
}

/// The regressions reported: (y, x).
pub const REGRESSIONS: [(&str, &str); 5] = [
    ("k", "step_frequency"),
    ("k/m", "step_frequency"),
    ("k", "mass"),
    ("k/m", "mass"),
    ("lateral_offset", "step_frequency"),
];

/// The regression of quantity `y` on `x` over the trials that have both.
pub fn regression(trials: &[FittedTrial], y: &str, x: &str) -> Result<Regression, String> {
    let (qy, qx) = (quantity(y), quantity(x));
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let mut subjects = Vec::new();
    for t in trials {
        if let (Some(a), Some(b)) = ((qx.of)(t), (qy.of)(t)) {
            xs.push(a);
            ys.push(b);
            subjects.push(t.subject.as_str());
        }
    }
    let line = regress(&xs, &ys).map_err(|e| format!("{y} on {x}: {e}"))?;
    Ok(Regression {
        y: qy.name,
        x: qx.name,
        y_unit: qy.unit,
        x_unit: qx.unit,
        line,
        within: within_subject(&xs, &ys, &subjects).ok(),
    })
}
