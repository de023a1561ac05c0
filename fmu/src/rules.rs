//! When each call is allowed: one declarative table per FMI version, a row per
//! function and the modes in which it may be called (as the Reference-FMUs keep
//! their state masks), to be read against the standards' state machines (FMI 2.0
//! §4.2.4, FMI 3.0 §4.2.2 for Co-Simulation without event mode). The wrappers in
//! [`crate::host`] check a call's row before its body runs; a call outside its modes
//! is an error with a message and changes nothing. The rules for setting a variable,
//! which depend on its causality, are [`SET_PARAMETER`] and [`SET_INPUT`].
//!
//! This FMU's modes: `Instantiated`, `Initialization`, `Stepping` (FMI 2.0's
//! stepComplete, FMI 3.0's Step Mode), `Terminated`, and `Failed` (the walk ended in a
//! step: FMI 2.0's stepFailed with fmi2Terminated, FMI 3.0 after terminateSimulation).
//! Reading values, the FMU state, reset and logging are allowed in every mode (a
//! read before initialization gives the start values, which no importer is harmed by).

use crate::instance::Mode;

/// A set of modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Modes(u8);

const fn bit(mode: Mode) -> u8 {
    1 << mode as u8
}

impl Modes {
    pub const fn contains(self, mode: Mode) -> bool {
        self.0 & bit(mode) != 0
    }
    const fn or(self, other: Modes) -> Modes {
        Modes(self.0 | other.0)
    }
}

pub const INSTANTIATED: Modes = Modes(bit(Mode::Instantiated));
pub const INITIALIZATION: Modes = Modes(bit(Mode::Initialization));
pub const STEPPING: Modes = Modes(bit(Mode::Stepping));
pub const TERMINATED: Modes = Modes(bit(Mode::Terminated));
pub const FAILED: Modes = Modes(bit(Mode::Failed));
pub const ANY: Modes = INSTANTIATED
    .or(INITIALIZATION)
    .or(STEPPING)
    .or(TERMINATED)
    .or(FAILED);
/// From instantiation until the first step (the values a parameter takes to the walk).
pub const BEFORE_STEPPING: Modes = INSTANTIATED.or(INITIALIZATION);

/// Setting a fixed parameter: before initialization ends (it is frozen after).
pub const SET_PARAMETER: Modes = BEFORE_STEPPING;
/// Setting an input: until the walk ends or the instance terminates.
pub const SET_INPUT: Modes = BEFORE_STEPPING.or(STEPPING);

/// The rule of a call on a type this FMU has no variable of, or of an interface it
/// does not support: allowed in every mode, where it answers with an error and a
/// message (FMI 3.0's Float32 … Binary and clock functions, Model Exchange, adjoints).
pub const fn other(call: &'static str) -> Rule {
    Rule { call, modes: ANY }
}

/// One C function's rule: its name and its modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rule {
    pub call: &'static str,
    pub modes: Modes,
}

macro_rules! table {
    ($(#[$doc:meta])* $version:ident { $($call:ident: $modes:expr;)* }) => {
        $(#[$doc])*
        #[allow(non_upper_case_globals)]
        pub mod $version {
            use super::*;
            $(pub const $call: Rule = Rule { call: stringify!($call), modes: $modes };)*
            /// Every row, in the order above.
            pub const ALL: &[Rule] = &[$($call),*];
        }
    };
}

table! {
    /// FMI 2.0 Co-Simulation.
    fmi2 {
        fmi2SetDebugLogging: ANY;
        fmi2SetupExperiment: INSTANTIATED;
        fmi2EnterInitializationMode: INSTANTIATED;
        fmi2ExitInitializationMode: INITIALIZATION;
        fmi2Terminate: INITIALIZATION.or(STEPPING).or(FAILED);
        fmi2Reset: ANY;
        fmi2GetReal: ANY;
        fmi2GetInteger: ANY;
        fmi2GetBoolean: ANY;
        fmi2GetString: ANY;
        // Which variables may be set depends on their causality (SET_PARAMETER,
        // SET_INPUT); the call itself is allowed wherever one of them may be.
        fmi2SetReal: SET_INPUT;
        fmi2SetInteger: SET_INPUT;
        fmi2SetBoolean: SET_INPUT;
        fmi2SetString: SET_INPUT;
        fmi2GetFMUstate: ANY;
        fmi2SetFMUstate: ANY;
        fmi2FreeFMUstate: ANY;
        fmi2SerializedFMUstateSize: ANY;
        fmi2SerializeFMUstate: ANY;
        fmi2DeSerializeFMUstate: ANY;
        fmi2DoStep: STEPPING;
        fmi2GetStatus: ANY;
        fmi2GetRealStatus: ANY;
        fmi2GetIntegerStatus: ANY;
        fmi2GetBooleanStatus: ANY;
        fmi2GetStringStatus: ANY;
        // What this FMU does not support answers with an error in every mode.
        fmi2GetDirectionalDerivative: ANY;
        fmi2SetRealInputDerivatives: ANY;
        fmi2GetRealOutputDerivatives: ANY;
        fmi2CancelStep: ANY;
        fmi2EnterEventMode: ANY;
        fmi2NewDiscreteStates: ANY;
        fmi2EnterContinuousTimeMode: ANY;
        fmi2CompletedIntegratorStep: ANY;
        fmi2SetTime: ANY;
        fmi2SetContinuousStates: ANY;
        fmi2GetDerivatives: ANY;
        fmi2GetEventIndicators: ANY;
        fmi2GetContinuousStates: ANY;
        fmi2GetNominalsOfContinuousStates: ANY;
    }
}

table! {
    /// FMI 3.0 Co-Simulation without event mode.
    fmi3 {
        fmi3SetDebugLogging: ANY;
        fmi3EnterInitializationMode: INSTANTIATED;
        fmi3ExitInitializationMode: INITIALIZATION;
        fmi3Terminate: INITIALIZATION.or(STEPPING).or(FAILED);
        fmi3Reset: ANY;
        fmi3GetFloat64: ANY;
        fmi3GetInt64: ANY;
        fmi3GetBoolean: ANY;
        fmi3SetFloat64: SET_INPUT;
        fmi3SetInt64: SET_INPUT;
        fmi3SetBoolean: SET_INPUT;
        fmi3GetFMUState: ANY;
        fmi3SetFMUState: ANY;
        fmi3FreeFMUState: ANY;
        fmi3SerializedFMUStateSize: ANY;
        fmi3SerializeFMUState: ANY;
        fmi3DeserializeFMUState: ANY;
        fmi3GetNumberOfVariableDependencies: ANY;
        fmi3GetVariableDependencies: ANY;
        fmi3DoStep: STEPPING;
        fmi3GetOutputDerivatives: ANY;
        fmi3EnterStepMode: ANY;
        fmi3EnterEventMode: ANY;
        fmi3EnterConfigurationMode: ANY;
        fmi3ExitConfigurationMode: ANY;
        fmi3UpdateDiscreteStates: ANY;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MODES: [Mode; 5] = [
        Mode::Instantiated,
        Mode::Initialization,
        Mode::Stepping,
        Mode::Terminated,
        Mode::Failed,
    ];

    fn allowed(rule: Rule) -> Vec<Mode> {
        modes(rule.modes)
    }
    fn modes(set: Modes) -> Vec<Mode> {
        MODES.into_iter().filter(|m| set.contains(*m)).collect()
    }

    #[test]
    fn the_life_cycle_moves_one_mode_at_a_time() {
        use Mode::*;
        assert_eq!(allowed(fmi2::fmi2EnterInitializationMode), [Instantiated]);
        assert_eq!(allowed(fmi3::fmi3EnterInitializationMode), [Instantiated]);
        assert_eq!(allowed(fmi2::fmi2ExitInitializationMode), [Initialization]);
        assert_eq!(allowed(fmi2::fmi2DoStep), [Stepping]);
        assert_eq!(allowed(fmi3::fmi3DoStep), [Stepping]);
        assert_eq!(allowed(fmi2::fmi2Terminate), [Initialization, Stepping, Failed]);
        assert_eq!(modes(SET_PARAMETER), [Instantiated, Initialization]);
        assert_eq!(modes(SET_INPUT), [Instantiated, Initialization, Stepping]);
    }

    #[test]
    fn each_version_lists_each_function_once() {
        for table in [fmi2::ALL, fmi3::ALL] {
            for (i, a) in table.iter().enumerate() {
                assert!(table[i + 1..].iter().all(|b| b.call != a.call), "{}", a.call);
            }
        }
    }
}
