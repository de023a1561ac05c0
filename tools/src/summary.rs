//! The gait measures of a walk in words, as the walk commands print them.

use walker3d::analysis::csv::{column, force_series_of_rows, Row};
use walker3d::analysis::metrics::GaitMetrics;
use walker3d::variables;

/// The gait measures of rows sampled uniformly (the first second, where the walker
/// settles, left out), as the main commands print them.
pub fn summary(rows: &[Row], body_weight: f64) -> String {
    let time = column(&variables::TIME);
    let settled: Vec<Row> = rows.iter().filter(|r| r[time] >= 1.0).copied().collect();
    if settled.len() < 2 {
        return "  (no gait metrics: they leave out the first second, walk longer)".into();
    }
    let vx = column(&variables::COM_VX);
    let speed = settled.iter().map(|r| r[vx]).sum::<f64>() / settled.len().max(1) as f64;
    match GaitMetrics::compute(&force_series_of_rows(&settled), body_weight) {
        Ok(m) => format!(
            "  mean speed {speed:.3} m/s\n\
             \x20 per foot (BW): vertical peaks {:.3} / {:.3}, valley {:.3}, braking {:.3}, propulsion {:.3}, lateral peak {:.3}\n\
             \x20 stance {:.3} s, double support {:.1} % of the gait cycle, step frequency {:.4} Hz\n\
             \x20 dynamic load factors: vertical {:.3} / {:.3} / {:.3} (1-3 f), lateral {:.3} (f/2)",
            m.vertical_peaks.0,
            m.vertical_peaks.1,
            m.valley,
            m.braking,
            m.propulsion,
            m.lateral_peak,
            m.stance_time,
            100.0 * m.double_support_fraction,
            m.step_frequency,
            m.dlf_vertical[0],
            m.dlf_vertical[1],
            m.dlf_vertical[2],
            m.dlf_lateral[0]
        ),
        Err(e) => format!("  (no gait metrics: {e})"),
    }
}
