//! What works on walks, the model's or measured: gait metrics, the load of single
//! footfalls, and CSV of a walk's outputs.

pub mod csv;
pub mod footfall;
pub mod metrics;
