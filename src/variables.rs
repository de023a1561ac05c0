//! The one table of the walker's variables (fmu.md "Variables"): each variable's
//! name, value reference, unit, allowed range, description and how it is read and
//! written: a field of [`Params`], [`Placement`] or [`DeckInput`], or a reading of
//! [`Outputs`]. The FMUs' XML and get/set dispatch, the command line's `--set`
//! options, the CSV columns and `docs/variables.md` all come from it, so a variable
//! added here appears everywhere, and nothing matches names by string elsewhere.

use crate::mechanics::deck::{DeckInput, INPUTS};
use crate::params::{Declared, ParamError, Params, Placement, Range, MODEL, PLACEMENT};
use crate::walker::outputs::Outputs;

/// The FMI type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    /// Time (FMI 3.0 declares it; FMI 2.0 does not list it).
    Independent,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
}

/// A start value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i64),
    Boolean(bool),
}

/// How a variable is read and written: the field it is, or how it is read from the
/// outputs. Its kind, causality and start follow from it.
#[derive(Clone, Copy)]
pub enum Access {
    /// The simulation time.
    Time,
    /// A real parameter of the model.
    Model(fn(&mut Params) -> &mut f64),
    /// A real parameter of the walker's placement on the structure.
    Placement(fn(&mut Placement) -> &mut f64),
    /// A Boolean parameter of the model.
    Switch(fn(&mut Params) -> &mut bool),
    /// The structure's motion at the walker.
    Input(fn(&mut DeckInput) -> &mut f64),
    Real(fn(&Outputs) -> f64),
    Boolean(fn(&Outputs) -> bool),
    Integer(fn(&Outputs) -> i64),
}

/// One variable.
#[derive(Clone, Copy)]
pub struct Variable {
    pub name: &'static str,
    pub value_reference: u32,
    pub unit: Option<&'static str>,
    pub description: &'static str,
    /// The values a parameter or an input may take (checked when it is set).
    pub range: Option<Range>,
    pub access: Access,
}

impl std::fmt::Debug for Variable {
    /// What the variable declares (the accessor's address is no part of it).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Variable")
            .field("name", &self.name)
            .field("value_reference", &self.value_reference)
            .field("kind", &self.kind())
            .field("causality", &self.causality())
            .field("variability", &self.variability())
            .field("initial", &self.initial())
            .field("unit", &self.unit)
            .field("description", &self.description)
            .field("range", &self.range)
            .field("start", &self.start())
            .finish()
    }
}

impl Variable {
    pub const fn kind(&self) -> Kind {
        match self.access {
            Access::Switch(_) | Access::Boolean(_) => Kind::Boolean,
            Access::Integer(_) => Kind::Integer,
            _ => Kind::Real,
        }
    }

    pub const fn causality(&self) -> Causality {
        match self.access {
            Access::Time => Causality::Independent,
            Access::Model(_) | Access::Placement(_) | Access::Switch(_) => Causality::Parameter,
            Access::Input(_) => Causality::Input,
            Access::Real(_) | Access::Boolean(_) | Access::Integer(_) => Causality::Output,
        }
    }

    pub const fn variability(&self) -> Variability {
        match self.access {
            Access::Model(_) | Access::Placement(_) | Access::Switch(_) => Variability::Fixed,
            Access::Boolean(_) | Access::Integer(_) => Variability::Discrete,
            _ => Variability::Continuous,
        }
    }

    pub const fn initial(&self) -> Option<Initial> {
        match self.causality() {
            Causality::Parameter => Some(Initial::Exact),
            Causality::Output => Some(Initial::Calculated),
            _ => None,
        }
    }

    /// The start value: a parameter's default, an input's zero.
    pub fn start(&self) -> Option<Start> {
        match self.access {
            Access::Model(field) => Some(Start::Real(*field(&mut Params::default()))),
            Access::Placement(field) => Some(Start::Real(*field(&mut Placement::default()))),
            Access::Switch(field) => Some(Start::Boolean(*field(&mut Params::default()))),
            Access::Input(field) => Some(Start::Real(*field(&mut DeckInput::default()))),
            _ => None,
        }
    }

    pub fn min(&self) -> Option<f64> {
        self.range.map(|r| r.min)
    }
    pub fn max(&self) -> Option<f64> {
        self.range.map(|r| r.max)
    }

    /// Checks a value for this variable against its range; the error names it.
    pub fn check(&self, value: f64) -> Result<(), ParamError> {
        match self.range {
            Some(range) if !range.contains(value) => Err(ParamError {
                name: self.name,
                value,
                range,
            }),
            _ => Ok(()),
        }
    }

    /// The value of an output (or the time) in `outputs`, as a CSV column holds it
    /// (a Boolean as 0 or 1); `None` for parameters and inputs.
    pub fn output_value(&self, outputs: &Outputs) -> Option<f64> {
        Some(match self.access {
            Access::Time => outputs.time,
            Access::Real(read) => read(outputs),
            Access::Boolean(read) => f64::from(u8::from(read(outputs))),
            Access::Integer(read) => read(outputs) as f64,
            _ => return None,
        })
    }
}

/// The units the table uses, as FMI base units: (name, kg, m, s).
pub const UNITS: &[(&str, [i32; 3])] = &[
    ("kg", [1, 0, 0]),
    ("m", [0, 1, 0]),
    ("s", [0, 0, 1]),
    ("m/s", [0, 1, -1]),
    ("m/s2", [0, 1, -2]),
    ("N", [1, 1, -2]),
    ("N/m", [1, 0, -2]),
    ("J", [1, 2, -2]),
    ("Hz", [0, 0, -1]),
    ("rad", [0, 0, 0]),
    ("rad/s", [0, 0, -1]),
    ("1", [0, 0, 0]),
];

/// The type definitions the XML declares for real variables, by unit: (unit, type
/// name, quantity as in the Modelica SI library). Dimensionless variables have none.
pub const QUANTITIES: &[(&str, &str, &str)] = &[
    ("kg", "Mass", "Mass"),
    ("m", "Length", "Length"),
    ("s", "Time", "Time"),
    ("m/s", "Velocity", "Velocity"),
    ("m/s2", "Acceleration", "Acceleration"),
    ("N", "Force", "Force"),
    ("N/m", "Stiffness", "TranslationalSpringConstant"),
    ("J", "Energy", "Energy"),
    ("Hz", "Frequency", "Frequency"),
    ("rad", "Angle", "Angle"),
    ("rad/s", "AngularVelocity", "AngularVelocity"),
];

/// The declared type of a real variable with this unit, if there is one.
pub fn declared_type(unit: Option<&str>) -> Option<&'static str> {
    QUANTITIES
        .iter()
        .find(|(u, _, _)| Some(*u) == unit)
        .map(|(_, t, _)| *t)
}

const fn var(
    name: &'static str,
    value_reference: u32,
    unit: &'static str,
    range: Option<Range>,
    access: Access,
    description: &'static str,
) -> Variable {
    Variable {
        name,
        value_reference,
        unit: if unit.is_empty() { None } else { Some(unit) },
        description,
        range,
        access,
    }
}

const fn model(vr: u32, d: Declared<Params>) -> Variable {
    var(
        d.name,
        vr,
        d.range.unit,
        Some(d.range),
        Access::Model(d.field),
        d.description,
    )
}

const fn placement(vr: u32, d: Declared<Placement>) -> Variable {
    var(
        d.name,
        vr,
        d.range.unit,
        Some(d.range),
        Access::Placement(d.field),
        d.description,
    )
}

const fn switch(
    name: &'static str,
    vr: u32,
    field: fn(&mut Params) -> &mut bool,
    description: &'static str,
) -> Variable {
    var(name, vr, "", None, Access::Switch(field), description)
}

const fn input(vr: u32, d: Declared<DeckInput>) -> Variable {
    var(
        d.name,
        vr,
        d.range.unit,
        Some(d.range),
        Access::Input(d.field),
        d.description,
    )
}

const fn output(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    read: fn(&Outputs) -> f64,
    description: &'static str,
) -> Variable {
    var(name, vr, unit, None, Access::Real(read), description)
}

/// Every variable. The parameters' and inputs' names, ranges and descriptions are
/// declared beside their types (`crate::params::MODEL`, `PLACEMENT`,
/// `crate::mechanics::deck::INPUTS`); this table gives each its value reference.
pub const VARIABLES: &[Variable] = &[
    var("time", 0, "s", None, Access::Time, "Simulation time"),
    // The walker's parameters (docs/model.md).
    model(1, MODEL[0]),
    model(2, MODEL[1]),
    model(3, MODEL[2]),
    model(4, MODEL[3]),
    model(5, MODEL[4]),
    model(6, MODEL[5]),
    model(7, MODEL[6]),
    model(8, MODEL[7]),
    model(9, MODEL[8]),
    model(10, MODEL[9]),
    model(11, MODEL[10]),
    model(12, MODEL[11]),
    placement(13, PLACEMENT[0]),
    placement(14, PLACEMENT[1]),
    placement(15, PLACEMENT[2]),
    placement(16, PLACEMENT[3]),
    switch(
        "push_off",
        17,
        |p| &mut p.push_off,
        "Trailing-leg push-off restores what the dampers take",
    ),
    switch(
        "feedback",
        18,
        |p| &mut p.feedback,
        "Step-to-step balance feedback, a kept pace and the stance reflex",
    ),
    model(19, MODEL[12]),
    switch(
        "end_on_fall",
        26,
        |p| &mut p.end_on_fall,
        "A walker that cannot walk on ends the simulation (true) or stops and stands (false)",
    ),
    // The structure's motion at the walker's contact, structure frame.
    input(20, INPUTS[0]),
    input(21, INPUTS[1]),
    input(22, INPUTS[2]),
    input(23, INPUTS[3]),
    input(24, INPUTS[4]),
    input(25, INPUTS[5]),
    // Outputs, structure frame; the load on the structure is minus the GRF.
    output(
        "Fx",
        30,
        "N",
        |o| o.grf.x,
        "Total ground reaction force on the walker, x",
    ),
    output(
        "Fy",
        31,
        "N",
        |o| o.grf.y,
        "Total ground reaction force on the walker, y",
    ),
    output(
        "Fz",
        32,
        "N",
        |o| o.grf.z,
        "Total ground reaction force on the walker, z",
    ),
    output("Fx_bw", 33, "1", |o| o.grf_bw.x, "Total GRF x in body weights"),
    output("Fy_bw", 34, "1", |o| o.grf_bw.y, "Total GRF y in body weights"),
    output("Fz_bw", 35, "1", |o| o.grf_bw.z, "Total GRF z in body weights"),
    output("Fx_left", 36, "N", |o| o.left.grf.x, "Left foot GRF x"),
    output("Fy_left", 37, "N", |o| o.left.grf.y, "Left foot GRF y"),
    output("Fz_left", 38, "N", |o| o.left.grf.z, "Left foot GRF z"),
    output("Fx_right", 39, "N", |o| o.right.grf.x, "Right foot GRF x"),
    output("Fy_right", 40, "N", |o| o.right.grf.y, "Right foot GRF y"),
    output("Fz_right", 41, "N", |o| o.right.grf.z, "Right foot GRF z"),
    output(
        "px_left",
        42,
        "m",
        |o| o.left.contact_point.x,
        "Left contact point x (structure's material frame)",
    ),
    output(
        "py_left",
        43,
        "m",
        |o| o.left.contact_point.y,
        "Left contact point y (structure's material frame)",
    ),
    output(
        "px_right",
        44,
        "m",
        |o| o.right.contact_point.x,
        "Right contact point x (structure's material frame)",
    ),
    output(
        "py_right",
        45,
        "m",
        |o| o.right.contact_point.y,
        "Right contact point y (structure's material frame)",
    ),
    var(
        "contact_left",
        46,
        "",
        None,
        Access::Boolean(|o| o.left.contact),
        "Left foot on the deck",
    ),
    var(
        "contact_right",
        47,
        "",
        None,
        Access::Boolean(|o| o.right.contact),
        "Right foot on the deck",
    ),
    output("com_x", 48, "m", |o| o.com.x, "Centre of mass x"),
    output("com_y", 49, "m", |o| o.com.y, "Centre of mass y"),
    output("com_z", 50, "m", |o| o.com.z, "Centre of mass z"),
    output(
        "com_vx",
        51,
        "m/s",
        |o| o.com_velocity.x,
        "Centre of mass velocity x",
    ),
    output(
        "com_vy",
        52,
        "m/s",
        |o| o.com_velocity.y,
        "Centre of mass velocity y",
    ),
    output(
        "com_vz",
        53,
        "m/s",
        |o| o.com_velocity.z,
        "Centre of mass velocity z",
    ),
    output(
        "theta_left",
        54,
        "rad",
        |o| o.left.theta(),
        "Left leg 2D angle (paper's leg coordinates, walker heading frame)",
    ),
    output("phi_left", 55, "rad", |o| o.left.phi(), "Left leg 3D angle"),
    output("l_left", 56, "m", |o| o.left.length, "Left leg length"),
    output(
        "theta_right",
        57,
        "rad",
        |o| o.right.theta(),
        "Right leg 2D angle",
    ),
    output("phi_right", 58, "rad", |o| o.right.phi(), "Right leg 3D angle"),
    output("l_right", 59, "m", |o| o.right.length, "Right leg length"),
    var(
        "step_count",
        60,
        "",
        None,
        Access::Integer(|o| o.step_count as i64),
        "Half cycles (apexes) completed",
    ),
    output(
        "energy",
        61,
        "J",
        |o| o.energy,
        "Mechanical energy (kinetic, potential, springs)",
    ),
    // The energy balance: energy + damper_loss + liftoff_loss - push_work - deck_work
    // - reflex_work stays at its start value.
    output(
        "damper_loss",
        62,
        "J",
        |o| o.balance.damper_loss,
        "Energy dissipated by the leg dampers since the start",
    ),
    output(
        "push_work",
        63,
        "J",
        |o| o.balance.push_work,
        "Work done by the push-off (rest-length growth) since the start",
    ),
    output(
        "deck_work",
        64,
        "J",
        |o| o.balance.deck_work,
        "Work done by the moving deck on the walker since the start",
    ),
    output(
        "liftoff_loss",
        65,
        "J",
        |o| o.balance.liftoff_loss,
        "Spring energy a leg still held when it lifted off, summed since the start",
    ),
    output(
        "reflex_work",
        66,
        "J",
        |o| o.balance.reflex_work,
        "Work done by the stance reflex on the walker since the start",
    ),
    var(
        "standing",
        67,
        "",
        None,
        Access::Boolean(|o| o.standing),
        "The walker could not walk on: it stopped and stands",
    ),
    var(
        "stop_reason",
        68,
        "",
        None,
        Access::Integer(|o| o.stop_reason),
        "Why it stopped: 0 walking, 1 CoM too low to walk on, 2 a leg collapsed, 3 CoM down to the feet, 4 lost footing, 5 integration failed",
    ),
];

/// The variable table (a function, for the call sites that read better so).
pub fn table() -> &'static [Variable] {
    VARIABLES
}

/// The variable called `name`.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.name == name)
}

/// The value reference of the variable called `name`.
pub fn value_reference(name: &str) -> Option<u32> {
    by_name(name).map(|v| v.value_reference)
}

const LARGEST_REFERENCE: usize = {
    let mut largest = 0;
    let mut i = 0;
    while i < VARIABLES.len() {
        if VARIABLES[i].value_reference as usize > largest {
            largest = VARIABLES[i].value_reference as usize;
        }
        i += 1;
    }
    largest
};

/// The position in [`VARIABLES`] of each value reference (`u8::MAX`: none), built at
/// compile time: a get or set of every output at each step must cost next to nothing.
const BY_REFERENCE: [u8; LARGEST_REFERENCE + 1] = {
    let mut index = [u8::MAX; LARGEST_REFERENCE + 1];
    let mut i = 0;
    while i < VARIABLES.len() {
        let vr = VARIABLES[i].value_reference as usize;
        assert!(index[vr] == u8::MAX, "two variables share a value reference");
        index[vr] = i as u8;
        i += 1;
    }
    index
};

/// The variable with value reference `vr`.
#[inline]
pub fn by_reference(vr: u32) -> Option<&'static Variable> {
    match BY_REFERENCE.get(vr as usize) {
        Some(&i) if i != u8::MAX => Some(&VARIABLES[i as usize]),
        _ => None,
    }
}

/// The number of output columns: time and every output.
pub const COLUMNS: usize = {
    let mut n = 0;
    let mut i = 0;
    while i < VARIABLES.len() {
        if matches!(
            VARIABLES[i].access,
            Access::Time | Access::Real(_) | Access::Boolean(_) | Access::Integer(_)
        ) {
            n += 1;
        }
        i += 1;
    }
    n
};

/// The output columns (time first, then every output in the table's order): what a
/// CSV of a walk holds and how each column is read.
pub fn columns() -> impl Iterator<Item = &'static Variable> {
    VARIABLES
        .iter()
        .filter(|v| matches!(v.causality(), Causality::Independent | Causality::Output))
}

/// A token that changes whenever the table does (FNV-1a of what each variable
/// declares), in the GUID form both FMI versions accept: a binary built from another
/// table refuses to instantiate.
pub fn token(table: &[Variable]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |bytes: &[u8]| {
        for b in bytes {
            hash ^= u64::from(*b);
            hash = hash.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for v in table {
        feed(format!("{v:?}").as_bytes());
    }
    let (a, b) = (hash, hash.rotate_left(29) ^ 0x9e37_79b9_7f4a_7c15);
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_value_references_are_unique() {
        for (i, a) in VARIABLES.iter().enumerate() {
            for b in &VARIABLES[i + 1..] {
                assert_ne!(a.name, b.name);
                assert_ne!(a.value_reference, b.value_reference, "{} and {}", a.name, b.name);
            }
        }
    }

    #[test]
    fn every_lookup_by_reference_finds_its_variable_and_no_other() {
        for v in VARIABLES {
            assert_eq!(by_reference(v.value_reference).unwrap().name, v.name);
        }
        let known = VARIABLES.len();
        let found = (0..200).filter_map(by_reference).count();
        assert_eq!(found, known);
    }

    #[test]
    fn every_parameter_and_input_has_a_range_containing_its_start() {
        for v in VARIABLES.iter().filter(|v| {
            v.kind() == Kind::Real && matches!(v.causality(), Causality::Parameter | Causality::Input)
        }) {
            let range = v.range.unwrap_or_else(|| panic!("{} has no range", v.name));
            let Some(Start::Real(start)) = v.start() else {
                panic!("{} has a real start", v.name)
            };
            assert!(range.contains(start), "{}: {start} outside {range}", v.name);
            assert_eq!(
                Some(range.unit),
                v.unit,
                "{}: the range's unit is the variable's",
                v.name
            );
        }
    }

    #[test]
    fn every_unit_is_declared() {
        for v in VARIABLES {
            if let Some(unit) = v.unit {
                assert!(UNITS.iter().any(|(u, _)| *u == unit), "{}: unit {unit}", v.name);
            }
        }
    }

    #[test]
    fn the_token_follows_the_table_and_not_the_accessors_addresses() {
        let t = VARIABLES.to_vec();
        let mut changed = t.clone();
        changed[3].range = Some(Range::closed(0.0, 0.51, "1"));
        assert_eq!(token(&t), token(VARIABLES));
        assert_ne!(token(&t), token(&changed));
        let mut moved = t.clone();
        moved[2].access = Access::Model(|p| &mut p.k);
        assert_eq!(
            token(&t),
            token(&moved),
            "the same declaration with another accessor"
        );
        assert_eq!(token(&t).len(), 38);
    }

    #[test]
    fn the_table_covers_the_fmu_contract() {
        // fmu.md's names: parameters, inputs and outputs.
        let contract = "m k zeta l0 R alpha0 f_step theta0 phi0 theta_dot0 phi_dot0 g x0 y0 heading t_start \
             deck_dx deck_dy deck_dz deck_vx deck_vy deck_vz Fx Fy Fz Fx_left Fy_left Fz_left Fx_right Fy_right \
             Fz_right px_left py_left px_right py_right contact_left contact_right com_x com_y com_z com_vx com_vy \
             com_vz theta_left phi_left l_left theta_right phi_right l_right step_count energy Fx_bw Fy_bw Fz_bw";
        for name in contract.split_whitespace() {
            assert!(by_name(name).is_some(), "{name} is missing");
        }
    }

    #[test]
    fn each_accessor_reaches_its_own_field() {
        // Writing a distinct value through every parameter accessor and reading all back
        // finds each value once: no two variables share a field, none is missed.
        let (mut params, mut placement) = (Params::default(), Placement::default());
        let mut deck = DeckInput::default();
        let mut written = Vec::new();
        for (i, v) in VARIABLES.iter().enumerate() {
            let value = 1000.0 + i as f64;
            match v.access {
                Access::Model(f) => *f(&mut params) = value,
                Access::Placement(f) => *f(&mut placement) = value,
                Access::Input(f) => *f(&mut deck) = value,
                _ => continue,
            }
            written.push((v, value));
        }
        for (v, value) in written {
            let read = match v.access {
                Access::Model(f) => *f(&mut params),
                Access::Placement(f) => *f(&mut placement),
                Access::Input(f) => *f(&mut deck),
                _ => unreachable!(),
            };
            assert_eq!(read, value, "{}", v.name);
        }
    }
}
