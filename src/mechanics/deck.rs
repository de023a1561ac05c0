//! The structure's motion under the walker: what a master gives (its displacement
//! and velocity at the walker, [`DeckInput`]) and what the physics sees over a step
//! (the deck's height and velocity, held at constant velocity, [`Deck`]).

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::params::{Declared, ParamError, Range};

/// Deck motion over one integration interval, in the walker's frame: its height is
/// z(t) = z_ref + v_z (t − t_ref), its horizontal displacement s(t) = s_ref + v_xy
/// (t − t_ref), and its velocity v is constant (a first-order hold that keeps
/// displacement and velocity consistent within the step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deck {
    pub z_ref: f64,
    /// Horizontal displacement at `t_ref`, m: the walker's walking line and start
    /// are on the deck's material, which has moved by this much.
    pub shift_ref: Vector2<f64>,
    pub t_ref: f64,
    pub velocity: Vector3<f64>,
    /// Vertical velocity of the frame in which the walker times its steps, m/s: the
    /// deck's, low-passed (`Walker`; docs/model.md §12). It is the deck's on a still
    /// deck and on one moving at constant velocity.
    pub frame_vz: f64,
}

impl Deck {
    /// A deck that does not move, at height 0.
    pub const STILL: Deck = Deck {
        z_ref: 0.0,
        shift_ref: Vector2::new(0.0, 0.0),
        t_ref: 0.0,
        velocity: Vector3::new(0.0, 0.0, 0.0),
        frame_vz: 0.0,
    };

    pub fn height(&self, t: f64) -> f64 {
        self.z_ref + self.velocity.z * (t - self.t_ref)
    }

    /// The horizontal displacement at `t`, m.
    pub fn shift(&self, t: f64) -> Vector2<f64> {
        self.shift_ref + Vector2::new(self.velocity.x, self.velocity.y) * (t - self.t_ref)
    }
}

impl Default for Deck {
    fn default() -> Self {
        Self::STILL
    }
}

/// The structure's motion at the walker's contact, in the structure's frame. Over a
/// step the deck moves on from `displacement` at `velocity`; a displacement that
/// differs from where that hold left the deck moves the loaded feet with it at once,
/// in all three axes (docs/model.md §9).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct DeckInput {
    /// Deck displacement, m.
    pub displacement: Vector3<f64>,
    /// Deck velocity, m/s.
    pub velocity: Vector3<f64>,
}

impl DeckInput {
    /// The displacement after `dt` of the hold.
    pub fn displacement_after(&self, dt: f64) -> Vector3<f64> {
        self.displacement + self.velocity * dt
    }

    /// Checks each component against the range of its input variable; the error
    /// names it (a deck that moves metres a step is no structure one walks on).
    #[inline]
    pub fn validate(&self) -> Result<(), ParamError> {
        // Every step checks its input: the common case without a walk through the
        // declarations, which name the bad input when there is one.
        let fine = self.displacement.iter().all(|x| DECK_DISPLACEMENT.contains(*x))
            && self.velocity.iter().all(|x| DECK_VELOCITY.contains(*x));
        if fine {
            Ok(())
        } else {
            let mut copy = *self;
            INPUTS.iter().try_for_each(|d| d.check(*(d.field)(&mut copy)))
        }
    }
}

/// Deck motion beyond this is no structure a pedestrian walks on (a footbridge
/// moves millimetres to centimetres, a long span a few metres).
pub const DECK_DISPLACEMENT: Range = Range::closed(-10.0, 10.0, "m");
pub const DECK_VELOCITY: Range = Range::closed(-10.0, 10.0, "m/s");

/// The deck's motion at the walker's contact as inputs, structure frame.
pub const INPUTS: [Declared<DeckInput>; 6] = [
    Declared {
        name: "deck_dx",
        range: DECK_DISPLACEMENT,
        description: "Deck displacement x at the walker",
        field: |d| &mut d.displacement.x,
    },
    Declared {
        name: "deck_dy",
        range: DECK_DISPLACEMENT,
        description: "Deck displacement y at the walker",
        field: |d| &mut d.displacement.y,
    },
    Declared {
        name: "deck_dz",
        range: DECK_DISPLACEMENT,
        description: "Deck displacement z at the walker",
        field: |d| &mut d.displacement.z,
    },
    Declared {
        name: "deck_vx",
        range: DECK_VELOCITY,
        description: "Deck velocity x at the walker",
        field: |d| &mut d.velocity.x,
    },
    Declared {
        name: "deck_vy",
        range: DECK_VELOCITY,
        description: "Deck velocity y at the walker",
        field: |d| &mut d.velocity.y,
    },
    Declared {
        name: "deck_vz",
        range: DECK_VELOCITY,
        description: "Deck velocity z at the walker",
        field: |d| &mut d.velocity.z,
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quick_check_of_an_input_agrees_with_the_declarations() {
        let values = [0.0, 9.99, -10.0, 10.0, 10.01, -1e300, f64::NAN, f64::INFINITY];
        for a in values {
            for (i, declared) in INPUTS.iter().enumerate() {
                let mut deck = DeckInput::default();
                *(declared.field)(&mut deck) = a;
                let slow = declared.check(a);
                assert_eq!(deck.validate().is_ok(), slow.is_ok(), "component {i} = {a}");
                assert_eq!(format!("{:?}", deck.validate()), format!("{slow:?}"));
            }
        }
    }
}
