//! The body on its legs (docs/model.md §2–5, §7): the structure's motion under the
//! walker, the equations of motion with rolling feet and the leg's force law, the
//! gait's phases and events, their integration with event location, and the
//! periodic orbit of the apex-to-apex map.

pub mod angles;
pub mod deck;
pub mod dynamics;
pub mod gait;
pub mod integrate;
pub mod orbit;
pub mod reflex;
