//! A three-dimensional bipedal walking model with spring-damper legs and rolling
//! hemispherical feet, giving three-axis ground reaction forces per foot, for
//! pedestrian loading of structures (docs/model.md).

pub mod angles;
pub mod control;
pub mod deck;
pub mod dynamics;
pub mod fmi;
pub mod gait;
pub mod integrate;
pub mod measured;
pub mod metrics;
pub mod orbit;
pub mod params;
pub mod report;
pub mod state_bytes;
pub mod walker;

pub use deck::Deck;
pub use dynamics::Leg;
pub use params::{ParamError, Params, Placement, Tolerances};
pub use walker::{DeckInput, Gait, Outputs, Walker, WalkerError, WalkerState};
