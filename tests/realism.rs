//! The shape of the forces at the defaults and at 1.6 to 2.2 Hz (model.md, "Realism"),
//! and the measured windows the default walker lands in (docs/model.md §9 says where
//! it does not, and why).

use walker3d::metrics::{harmonic, GaitMetrics};
use walker3d::{csv, Outputs, Params, Walker};

/// Six seconds of a settled walk sampled at 1 kHz.
fn settled_walk(params: Params) -> Vec<Outputs> {
    let mut walker = Walker::new(params).unwrap();
    walker.advance(2.0, &Default::default()).unwrap();
    let mut rows = Vec::new();
    walker.run(6.0, 1e-3, &mut |o| rows.push(*o)).unwrap();
    rows
}

#[test]
fn forces_have_the_shape_of_walking_from_1_6_to_2_2_hz() {
    for f_step in [1.6, 1.8, 2.0, 2.2] {
        let params = Params {
            f_step,
            ..Params::default()
        };
        let rows = settled_walk(params);
        let series = csv::force_series(&rows);
        let m = GaitMetrics::compute(&series, params.weight()).unwrap();
        assert!(m.stances.len() >= 8, "{f_step} Hz: {} stances", m.stances.len());
        let sp = |name: &str, f: &dyn Fn(&walker3d::metrics::StanceMetrics) -> f64| { let s = m.spread(f); println!("MEAS {f_step} {name}: mean {:.5} min {:.5} max {:.5}", s.mean, s.min, s.max); };
        sp("p1", &|s| s.vertical_peaks.0); sp("p2", &|s| s.vertical_peaks.1); sp("valley", &|s| s.valley);
        sp("depth", &|s| s.vertical_peaks.0.min(s.vertical_peaks.1) - s.valley);
        sp("braking", &|s| s.braking); sp("propulsion", &|s| s.propulsion); sp("latpeak", &|s| s.lateral_peak); sp("latmean", &|s| s.lateral_mean.abs()); sp("dur", &|s| s.duration);
        println!("MEAS {f_step} nst {} ds {:.5} dlfv {:?} dlfl {:?} meanv-1 {:.3e} ferr {:.3e}", m.stances.len(), m.double_support_fraction, m.dlf_vertical, m.dlf_lateral, m.mean_vertical-1.0, m.step_frequency/f_step-1.0);
        for s in &m.stances {
            let (p1, p2) = s.vertical_peaks;
            assert!(
                s.valley < p1.min(p2) - 0.005,
                "{f_step} Hz: two vertical peaks {p1:.3}/{p2:.3} and a valley {:.3}",
                s.valley
            );
            assert!(
                s.braking < -0.1 && s.propulsion > 0.1,
                "{f_step} Hz: braking {:.3}, propulsion {:.3}",
                s.braking,
                s.propulsion
            );
            // Braking comes first, then propulsion.
            let f = &series.foot(s.stance.foot).force[s.stance.first..=s.stance.last];
            let argmin = (0..f.len()).min_by(|&a, &b| f[a][0].total_cmp(&f[b][0])).unwrap();
            let argmax = (0..f.len()).max_by(|&a, &b| f[a][0].total_cmp(&f[b][0])).unwrap();
            assert!(argmin < argmax, "{f_step} Hz: braking before propulsion");
            println!("MEAS {f_step} argmin {:.4} argmax {:.4} n {}", argmin as f64 / f.len() as f64, argmax as f64 / f.len() as f64, f.len());
        }
        assert!(
            m.lateral_alternates,
            "{f_step} Hz: the lateral force alternates sign from step to step"
        );
        // The lateral force's fundamental is at half the step frequency.
        let window = &rows[m.window.start..m.window.end];
        let lateral: Vec<f64> = window.iter().map(|o| o.grf_bw.y).collect();
        let cycles = m.window.gait_cycles() as f64;
        let (half, _) = harmonic(&lateral, cycles);
        for k in [2.0, 3.0, 4.0] {
            let (other, _) = harmonic(&lateral, k * cycles);
            println!("MEAS {f_step} lat harmonic {k}: ratio {:.4}", other / half);
            assert!(
                other < 0.5 * half,
                "{f_step} Hz: lateral harmonic {k}·f/2 {other:.4} vs f/2 {half:.4}"
            );
        }
        assert!(
            (m.mean_vertical - 1.0).abs() < 2e-3,
            "{f_step} Hz: mean vertical force {:.4} BW",
            m.mean_vertical
        );
        assert!((m.step_frequency / f_step - 1.0).abs() < 1e-3);
    }
}

#[test]
fn default_walker_lands_in_the_measured_windows_it_is_meant_to() {
    let params = Params::default();
    let m = GaitMetrics::compute(&csv::force_series(&settled_walk(params)), params.weight()).unwrap();
    println!("{m:#?}");
    assert!((-0.2..=-0.15).contains(&m.braking), "braking {:.3} BW", m.braking);
    assert!(
        (0.15..=0.25).contains(&m.propulsion),
        "propulsion {:.3} BW",
        m.propulsion
    );
    assert!(
        (0.17..=0.25).contains(&m.double_support_fraction),
        "double support {:.3}",
        m.double_support_fraction
    );
    assert!((0.7..=0.9).contains(&m.valley), "valley {:.3} BW", m.valley);
    assert!(
        (0.15..=0.4).contains(&m.dlf_vertical[0]),
        "vertical DLF at f {:.3}",
        m.dlf_vertical[0]
    );
    // The lateral force is below the measured 0.04-0.08 BW at these defaults (docs/model.md §10).
    assert!(
        (0.025..0.04).contains(&m.lateral_peak),
        "lateral peak {:.3} BW",
        m.lateral_peak
    );
}
