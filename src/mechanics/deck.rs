//! The structure's motion under the walker: what a master gives (its displacement
//! and velocity at the walker, [`DeckInput`]) and what the physics sees over a step
//! (the deck's height and velocity, held at constant velocity, [`Deck`]).

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::params::ParamError;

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
        use crate::variables::{check_deck, DECK_DISPLACEMENT, DECK_VELOCITY};
        // Every step checks its input: the common case without a walk through the
        // table, which names the bad input when there is one.
        let fine = self.displacement.iter().all(|x| DECK_DISPLACEMENT.contains(*x))
            && self.velocity.iter().all(|x| DECK_VELOCITY.contains(*x));
        if fine {
            Ok(())
        } else {
            check_deck(self)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quick_check_of_an_input_agrees_with_the_table_s() {
        let values = [0.0, 9.99, -10.0, 10.0, 10.01, -1e300, f64::NAN, f64::INFINITY];
        for a in values {
            for (i, axis) in (0..6).map(|i| (i, i % 3)) {
                let mut deck = DeckInput::default();
                if i < 3 {
                    deck.displacement[axis] = a;
                } else {
                    deck.velocity[axis] = a;
                }
                let table = crate::variables::check_deck(&deck);
                assert_eq!(deck.validate().is_ok(), table.is_ok(), "component {i} = {a}");
                assert_eq!(format!("{:?}", deck.validate()), format!("{table:?}"));
            }
        }
    }
}
