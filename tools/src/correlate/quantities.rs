//! The quantities that can be correlated, and where a fit of fits.json holds each.

/// Where a quantity is read in a fit of fits.json.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Source {
    /// `measured.<field>` (null where the trial does not know it).
    Measured(&'static str),
    /// `parameters`, the [name, value] of the FMU variable.
    Parameter(&'static str),
    /// `gait.<field>`: what the fitted model's periodic solve determines.
    Gait(&'static str),
}

/// A quantity that can be correlated.
#[derive(Clone, Copy, Debug)]
pub struct Quantity {
    /// Its name on the command line and in correlations.csv.
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    pub(super) source: Source,
}

const fn quantity(
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    source: Source,
) -> Quantity {
    Quantity {
        name,
        unit,
        description,
        source,
    }
}

/// Every quantity `--quantities` can name.
pub const QUANTITIES: [Quantity; 15] = [
    quantity(
        "speed",
        "m/s",
        "walking speed, measured (measured.speed)",
        Source::Measured("speed"),
    ),
    quantity(
        "step_frequency",
        "Hz",
        "step frequency, measured (measured.step_frequency)",
        Source::Measured("step_frequency"),
    ),
    quantity(
        "step_length",
        "m",
        "step length, measured speed / step frequency (measured.step_length)",
        Source::Measured("step_length"),
    ),
    quantity("k", "N/m", "leg stiffness, fitted", Source::Parameter("k")),
    quantity("zeta", "1", "damping ratio, fitted", Source::Parameter("zeta")),
    quantity(
        "alpha0",
        "rad",
        "impact angle, fitted",
        Source::Parameter("alpha0"),
    ),
    quantity(
        "lateral_offset",
        "m",
        "apex lateral offset l sin theta0 sin phi0 (gait.lateral_offset): stands in for theta0 and phi0",
        Source::Gait("lateral_offset"),
    ),
    quantity(
        "theta_dot0",
        "rad/s",
        "initial 2D angular velocity, from the periodic solve (gait.theta_dot0)",
        Source::Gait("theta_dot0"),
    ),
    quantity(
        "phi_dot0",
        "rad/s",
        "initial 3D angular velocity, from the periodic solve (gait.phi_dot0)",
        Source::Gait("phi_dot0"),
    ),
    quantity(
        "theta0",
        "rad",
        "2D angle at the solved apex (gait.theta0): not identifiable, only lateral_offset is",
        Source::Gait("theta0"),
    ),
    quantity(
        "phi0",
        "rad",
        "3D angle at the solved apex (gait.phi0): not identifiable, only lateral_offset is",
        Source::Gait("phi0"),
    ),
    quantity("l0", "m", "leg rest length, fitted", Source::Parameter("l0")),
    quantity("R", "m", "foot radius, fitted", Source::Parameter("R")),
    quantity(
        "mass",
        "kg",
        "body mass, measured (measured.mass)",
        Source::Measured("mass"),
    ),
    quantity(
        "model_speed",
        "m/s",
        "the fitted model's walking speed (gait.speed), against the measured speed",
        Source::Gait("speed"),
    ),
];

/// The paper's ten quantities, with the lateral offset for θ0 and φ0.
pub const DEFAULT_QUANTITIES: [&str; 9] = [
    "speed",
    "step_frequency",
    "step_length",
    "k",
    "zeta",
    "alpha0",
    "lateral_offset",
    "theta_dot0",
    "phi_dot0",
];

/// The paper's correlations (its Figure 12 and text), by our names; `None` where a
/// The quantity of a name.
pub fn quantity_named(name: &str) -> Result<Quantity, String> {
    QUANTITIES
        .iter()
        .find(|q| q.name == name)
        .copied()
        .ok_or_else(|| {
            let names: Vec<_> = QUANTITIES.iter().map(|q| q.name).collect();
            format!(
                "unknown quantity `{name}`: the quantities are {}",
                names.join(", ")
            )
        })
}
