//! Prints the solved gait and its step-to-step multipliers at several step
//! frequencies, as a markdown table (docs/model.md): `cargo run --release --example gait_table`.

use walker3d::{Params, Walker};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("| f_step (Hz) | speed (m/s) | step length (m) | step width (m) | double support (s) | push-off rate (m/s) | step offset b (m) | Newton iterations | passive max abs(λ) | controlled max abs(λ) |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for f_step in [1.6, 1.7, 1.8, 1.9, 2.0, 2.1, 2.2, 2.4] {
        let walker = Walker::new(Params {
            f_step,
            ..Params::default()
        })?;
        let g = walker.gait();
        let fb = g.feedback.as_ref().expect("feedback is on by default");
        let radius = |v: &[nalgebra::Complex<f64>]| v.iter().map(|z| z.norm()).fold(0.0, f64::max);
        println!(
            "| {f_step} | {:.3} | {:.3} | {:.3} | {:.3} | {:.4} | {:.4} | {} | {:.3} | {:.3} |",
            g.speed,
            g.step_length,
            g.step_width,
            g.orbit.half_cycle.double_support,
            g.orbit.control.push_rate,
            g.orbit.control.step_offset,
            g.orbit.iterations,
            radius(&fb.open_loop),
            radius(&fb.closed_loop)
        );
    }
    let walker = Walker::new(Params::default())?;
    let fb = walker.gait().feedback.as_ref().expect("feedback is on");
    let show = |v: &[nalgebra::Complex<f64>]| {
        v.iter()
            .map(|z| {
                if z.im.abs() < 1e-12 {
                    format!("{:.3}", z.re)
                } else {
                    format!("{:.3}{:+.3}i", z.re, z.im)
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!("\ndefaults: passive multipliers {}", show(&fb.open_loop));
    println!("defaults: controlled multipliers {}", show(&fb.closed_loop));
    let passive = Walker::new(Params {
        zeta: 0.0,
        push_off: false,
        ..Params::default()
    })?;
    let fb = passive.gait().feedback.as_ref().expect("feedback is on");
    println!(
        "conservative (zeta 0, no push-off): passive {}",
        show(&fb.open_loop)
    );
    println!(
        "conservative (zeta 0, no push-off): controlled {}",
        show(&fb.closed_loop)
    );
    let planar = Walker::new(Params {
        phi0: 0.0,
        phi_dot0: 0.0,
        ..Params::default()
    })?;
    let fb = planar.gait().feedback.as_ref().expect("feedback is on");
    println!("planar (phi0 0): passive {}", show(&fb.open_loop));
    Ok(())
}
