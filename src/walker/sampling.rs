//! What receives the state at fixed times from the integrator's dense output while a
//! walker runs free on a still deck ([`crate::Walker::run`]).

use crate::mechanics::dynamics::StateVec;
use crate::mechanics::gait::{Control, Phase};

/// Receives the state at sample times during a run.
pub(crate) trait SampleSink {
    fn next_time(&self) -> Option<f64>;
    fn take(&mut self, t: f64, y: &StateVec, phase: &Phase, control: &Control, steps: u64, liftoff_loss: f64);
    /// Samples before the walker steps on (nothing integrates then).
    fn idle_until(&mut self, t: f64);
}

pub(crate) struct NoSamples;
impl SampleSink for NoSamples {
    fn next_time(&self) -> Option<f64> {
        None
    }
    fn take(&mut self, _: f64, _: &StateVec, _: &Phase, _: &Control, _: u64, _: f64) {}
    fn idle_until(&mut self, _: f64) {}
}
