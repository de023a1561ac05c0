//! Why a walker could not be built or advanced: one error for the walker's API and
//! the gait solve beneath it.

use crate::mechanics::integrate::IntegrationError;
use crate::params::ParamError;

/// Why a walker could not be built or advanced.
#[derive(Clone, Debug, PartialEq)]
pub enum WalkerError {
    Param(ParamError),
    /// No periodic gait exists for these parameters; the message says what to change.
    NoGait(String),
    /// The walk ended (a fall) or the integrator failed; the state is as before the call.
    Walk(IntegrationError),
    /// A bad argument to a call (a time step or deck input that is not finite).
    Input(String),
}

impl std::fmt::Display for WalkerError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WalkerError::Param(e) => write!(f, "{e}"),
            WalkerError::NoGait(s) | WalkerError::Input(s) => write!(f, "{s}"),
            WalkerError::Walk(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for WalkerError {}

impl From<ParamError> for WalkerError {
    fn from(e: ParamError) -> Self {
        WalkerError::Param(e)
    }
}
