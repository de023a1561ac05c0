//! The structure's motion under the walker, as seen by the physics: the deck's
//! height and velocity at the contact, held at constant velocity over a step.

use nalgebra::Vector3;

/// Deck motion over one integration interval, in the walker's frame: its height is
/// z(t) = z_ref + v_z (t − t_ref) and its velocity v is constant (a first-order
/// hold that keeps height and velocity consistent within the step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deck {
    pub z_ref: f64,
    pub t_ref: f64,
    pub velocity: Vector3<f64>,
}

impl Deck {
    /// A deck that does not move, at height 0.
    pub const STILL: Deck = Deck {
        z_ref: 0.0,
        t_ref: 0.0,
        velocity: Vector3::new(0.0, 0.0, 0.0),
    };

    pub fn height(&self, t: f64) -> f64 {
        self.z_ref + self.velocity.z * (t - self.t_ref)
    }
}

impl Default for Deck {
    fn default() -> Self {
        Self::STILL
    }
}
