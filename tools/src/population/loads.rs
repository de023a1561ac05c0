//! The loads compared: the measured group's spread beside each typical pedestrian's
//! and the paper's default walker's.

use serde::Serialize;
use walker3d::analysis::footfall::Load;
use walker3d::measured::fit::model_footfall;
use walker3d::walker::gait_solve::Effort;
use walker3d::Params;

use super::preset::Preset;
use super::statistics::{spread, Spread};

/// The load quantities compared, with their units and values for `l`: those of
/// `report::QUANTITIES`, with the load factors of every harmonic.
pub fn load_values(l: &Load) -> Vec<(String, &'static str, f64)> {
    let mut q: Vec<(String, &'static str, f64)> = crate::report::QUANTITIES
        .iter()
        .filter(|q| !q.name.starts_with("DLF"))
        .map(|q| (q.name.to_string(), q.unit, (q.of)(l)))
        .collect();
    for (axis, harmonics, factors) in [
        ("vertical", ["f", "2f", "3f"], l.dlf_vertical),
        ("fore-aft", ["f", "2f", "3f"], l.dlf_longitudinal),
        ("lateral", ["f/2", "3f/2", "5f/2"], l.dlf_lateral),
    ] {
        for (h, v) in harmonics.iter().zip(factors) {
            q.push((format!("DLF {axis} {h}"), "", v));
        }
    }
    q
}

/// A load quantity: the measured group's spread, the preset's and the paper's default
/// walker's values.
#[derive(Clone, Debug, Serialize)]
pub struct LoadRow {
    pub quantity: String,
    pub unit: &'static str,
    pub measured: Option<Spread>,
    /// Each preset's value, in the order of --f-step.
    pub presets: Vec<f64>,
    pub paper_default: Option<f64>,
}

/// Every load quantity: its spread over `measured`, each preset's value and the paper's
/// default walker's (none where it does not walk).
pub(super) fn rows(measured: &[Load], presets: &[Preset]) -> Vec<LoadRow> {
    let paper = Params::default();
    let paper_load = model_footfall(&paper, 1e-3, &Effort::default())
        .ok()
        .map(|(s, _)| s.load(paper.f_step, paper.weight()));
    let value = |l: &Load, i: usize| load_values(l)[i].2;
    load_values(&presets[0].load)
        .into_iter()
        .enumerate()
        .map(|(i, (quantity, unit, _))| LoadRow {
            measured: spread(&measured.iter().map(|l| value(l, i)).collect::<Vec<_>>()),
            presets: presets.iter().map(|p| value(&p.load, i)).collect(),
            paper_default: paper_load.as_ref().map(|l| value(l, i)),
            quantity,
            unit,
        })
        .collect()
}
