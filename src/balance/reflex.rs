//! The stance reflex a walker adds (docs/model.md §12): its reference, the periodic
//! gait's leg length rate against the time since touchdown, sampled from the gait by
//! the integrator's dense output; its law is `crate::mechanics::reflex`.

use nalgebra::Vector2;

use crate::mechanics::deck::Deck;
use crate::mechanics::dynamics::{legs, Constants, Leg, StateVec};
use crate::mechanics::gait::{GaitEvent, Phase};
use crate::mechanics::integrate::{advance, Core, Flow, Observer, Settings};
use crate::mechanics::orbit::{GaitError, Orbit};
use crate::mechanics::reflex::{ReflexSeries, StanceReference};

/// The reference of `orbit`'s stance: one half cycle from its apex holds the whole
/// stance of a leg (the landing leg from touchdown to the apex, the stance leg
/// from the mirrored apex to liftoff), sampled by the integrator's dense output.
pub fn reference(
    k: &Constants,
    orbit: &Orbit,
    push_enabled: bool,
    series: &ReflexSeries,
    settings: &Settings,
) -> Result<StanceReference, GaitError> {
    let hc = &orbit.half_cycle;
    let (period, touchdown, ds) = (hc.period, hc.touchdown, hc.double_support);
    let apex_age = period - touchdown;
    let bounds = [(0.0, ds), (ds, period), (period, period + ds)];
    // Each node's time in the half cycle and its leg: the left leg up to the apex
    // (σ = t − touchdown), the right leg after it (σ = t + apex_age).
    let mut wanted: Vec<(f64, usize, usize, Leg)> = Vec::new();
    for (p, &(a, b)) in bounds.iter().enumerate() {
        for (i, sigma) in StanceReference::nodes(a, b, series).enumerate() {
            let (t, leg) = if sigma <= apex_age {
                (touchdown + sigma, Leg::Left)
            } else {
                (sigma - apex_age, Leg::Right)
            };
            wanted.push((t, p, i, leg));
        }
    }
    wanted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut core = Core {
        t: 0.0,
        y: orbit.apex.state(Leg::Right, Vector2::zeros(), k.r_foot),
        phase: Phase::at_apex(Leg::Right, push_enabled),
        control: orbit.control,
        h: 1e-3,
        liftoff_loss: 0.0,
    };
    let mut sampler = Sampler {
        k,
        wanted: &wanted,
        next: 0,
        values: Vec::with_capacity(wanted.len()),
    };
    advance(&mut core, k, period, &Deck::STILL, settings, &mut sampler)?;
    let mut values: [Vec<f64>; 3] = std::array::from_fn(|_| vec![f64::NAN; series.points]);
    for (&(_, p, i, _), value) in wanted.iter().zip(&sampler.values) {
        values[p][i] = *value;
    }
    if values.iter().flatten().any(|v| v.is_nan()) {
        return Err(GaitError::Sequence(
            "the stance reference misses a sample of its leg in contact".into(),
        ));
    }
    Ok(StanceReference::from_samples(bounds, &values, series))
}

/// Takes the length rate of the leg each wanted instant is for.
struct Sampler<'a> {
    k: &'a Constants,
    wanted: &'a [(f64, usize, usize, Leg)],
    next: usize,
    values: Vec<f64>,
}

impl Observer for Sampler<'_> {
    fn event(&mut self, _core: &mut Core, event: GaitEvent) -> Flow {
        match event {
            GaitEvent::Fall(_) => Flow::Stop,
            _ => Flow::Continue,
        }
    }
    fn next_sample(&self) -> Option<f64> {
        self.wanted.get(self.next).map(|w| w.0)
    }
    fn sample(&mut self, t: f64, y: &StateVec, core: &Core) {
        let leg = self.wanted[self.next].3;
        self.next += 1;
        let legs = legs(self.k, t, y, &core.phase.support, &Deck::STILL);
        self.values
            .push(legs[leg.index()].map_or(f64::NAN, |s| s.length_rate));
    }
}
