//! Walks one pedestrian and writes its forces: `target/walk/forces.csv` (time and
//! every output) and `target/walk/forces.png` (the GRF in body weights).

use std::time::Instant;

use clap::Parser;
use walker3d::{report, DeckInput, Outputs, Params, Walker};

/// Walk the 3D spring-damper pedestrian model on a still deck and report its forces.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    #[command(flatten)]
    run: report::RunOptions,
    /// Body mass m, kg.
    #[arg(long, default_value_t = Params::default().m)]
    m: f64,
    /// Leg stiffness k, N/m.
    #[arg(long, default_value_t = Params::default().k)]
    k: f64,
    /// Leg damping ratio ζ (c = 2 ζ sqrt(k m)), 1.
    #[arg(long, default_value_t = Params::default().zeta)]
    zeta: f64,
    /// Leg rest length l0, m.
    #[arg(long, default_value_t = Params::default().l0)]
    l0: f64,
    /// Foot radius R, m.
    #[arg(long = "R", default_value_t = Params::default().r_foot)]
    r_foot: f64,
    /// Impact angle α0 from the vertical, rad.
    #[arg(long, default_value_t = Params::default().alpha0)]
    alpha0: f64,
    /// Step frequency, Hz.
    #[arg(long, default_value_t = Params::default().f_step)]
    f_step: f64,
    /// 2D leg angle at the start apex θ0, rad (with φ0 sets the lateral offset l sin θ0 sin φ0).
    #[arg(long, default_value_t = Params::default().theta0)]
    theta0: f64,
    /// 3D leg angle at the start apex φ0, rad.
    #[arg(long, default_value_t = Params::default().phi0, allow_hyphen_values = true)]
    phi0: f64,
    /// 2D angular velocity at the start apex θ̇0 (start of the periodic solve), rad/s.
    #[arg(long, default_value_t = Params::default().theta_dot0, allow_hyphen_values = true)]
    theta_dot0: f64,
    /// 3D angular velocity at the start apex φ̇0 (start of the periodic solve), rad/s.
    #[arg(long, default_value_t = Params::default().phi_dot0, allow_hyphen_values = true)]
    phi_dot0: f64,
    /// Gravitational acceleration g, m/s².
    #[arg(long, default_value_t = Params::default().g)]
    g: f64,
    /// Switch the push-off off (with --zeta 0: the passive conservative walker).
    #[arg(long)]
    no_push_off: bool,
    /// Switch the step-to-step balance feedback off (the walker then falls in time).
    #[arg(long)]
    no_feedback: bool,
}

impl Args {
    fn params(&self) -> Params {
        Params {
            m: self.m,
            k: self.k,
            zeta: self.zeta,
            l0: self.l0,
            r_foot: self.r_foot,
            alpha0: self.alpha0,
            f_step: self.f_step,
            theta0: self.theta0,
            phi0: self.phi0,
            theta_dot0: self.theta_dot0,
            phi_dot0: self.phi_dot0,
            g: self.g,
            push_off: !self.no_push_off,
            feedback: !self.no_feedback,
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let params = args.params();
    let clock = Instant::now();
    let mut walker = Walker::new(params)?;
    let solve_time = clock.elapsed();
    let gait = walker.gait().clone();
    let mut rows: Vec<Outputs> = vec![walker.outputs()];
    let (steps, csv, png) = args.run.plan();
    let clock = Instant::now();
    for _ in 0..steps {
        rows.push(walker.advance(args.run.dt, &DeckInput::default())?);
    }
    let walk_time = clock.elapsed();
    report::write_csv(&csv, &rows)?;
    let title = format!(
        "Ground reaction forces: m {} kg, k {} N/m, zeta {}, f_step {} Hz",
        params.m, params.k, params.zeta, params.f_step
    );
    report::plot_forces(&png, &rows, &title)?;

    let hc = &gait.orbit.half_cycle;
    println!(
        "walker3d: {} s walked in {} steps of {} s",
        args.run.duration, steps, args.run.dt
    );
    println!(
        "  periodic gait solved in {:.1} ms (residual {:.1e}, {} Newton iterations)",
        solve_time.as_secs_f64() * 1e3,
        gait.orbit.residual,
        gait.orbit.iterations
    );
    println!(
        "  speed {:.3} m/s, step length {:.3} m, step width {:.3} m, double support {:.3} s per step",
        gait.speed, gait.step_length, gait.step_width, hc.double_support
    );
    println!(
        "  apex: l {:.4} m, theta0 {:.4} rad, phi0 {:.4} rad, theta_dot0 {:.4} rad/s, phi_dot0 {:.3} rad/s",
        gait.apex_length, gait.theta0, gait.phi0, gait.theta_dot0, gait.phi_dot0
    );
    println!(
        "  push-off rate {:.4} m/s, lateral step offset {:.4} m",
        gait.orbit.control.push_rate, gait.orbit.control.step_offset
    );
    if let Some(fb) = &gait.feedback {
        let radius = |v: &[nalgebra::Complex<f64>]| v.iter().map(|z| z.norm()).fold(0.0, f64::max);
        println!(
            "  step-to-step multipliers: passive max |λ| {:.3}, controlled max |λ| {:.3}",
            radius(&fb.open_loop),
            radius(&fb.closed_loop)
        );
    }
    let table: Vec<report::Row> = rows.iter().map(report::row).collect();
    println!("{}", report::summary(&table, params.weight()));
    println!(
        "  walking took {:.2} ms of CPU for {} s simulated",
        walk_time.as_secs_f64() * 1e3,
        args.run.duration
    );
    println!("  wrote {} and {}", csv.display(), png.display());
    Ok(())
}
