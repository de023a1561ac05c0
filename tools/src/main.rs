//! `walker3d`: the pedestrian model's command line. `walker3d walk` walks one
//! pedestrian on a still deck and writes its forces: `target/walk/forces.csv` (time
//! and every output, named as the FMU's variables) and `target/walk/forces.png`.

use std::time::Instant;

use clap::{Parser, Subcommand};
use walker3d::{csv, Outputs, Tolerances, Walker};
use walker3d_tools::options::{variables_help, RunOptions};
use walker3d_tools::{plot, summary};

/// The 3D spring-damper pedestrian model: walks, and the studies built on it.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Walk one pedestrian and write its forces (CSV and PNG) and a summary.
    #[command(after_long_help = variables_help())]
    Walk(RunOptions),
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    match Cli::parse().command {
        Command::Walk(run) => walk(&run),
    }
}

fn walk(run: &RunOptions) -> Result<(), Box<dyn std::error::Error>> {
    let model = run.model()?;
    let params = model.params;
    let clock = Instant::now();
    let mut walker = Walker::with(params, model.placement, Tolerances::default())?;
    let solve_time = clock.elapsed();
    let gait = walker.gait().clone();
    let mut rows: Vec<Outputs> = vec![walker.outputs()];
    let (steps, csv_path, png) = run.plan();
    let clock = Instant::now();
    for _ in 0..steps {
        rows.push(walker.advance(run.dt, &model.deck)?);
    }
    let walk_time = clock.elapsed();
    csv::write_csv(&csv_path, &rows)?;
    let title = format!(
        "Ground reaction forces: m {} kg, k {} N/m, zeta {}, f_step {} Hz",
        params.m, params.k, params.zeta, params.f_step
    );
    plot::plot_forces(&png, &rows, &title)?;

    let hc = &gait.orbit.half_cycle;
    println!(
        "walker3d: {} s walked in {} steps of {} s",
        run.duration, steps, run.dt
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
    let table: Vec<csv::Row> = rows.iter().map(csv::row).collect();
    println!("{}", summary::summary(&table, params.weight()));
    println!(
        "  walking took {:.2} ms of CPU for {} s simulated",
        walk_time.as_secs_f64() * 1e3,
        run.duration
    );
    println!("  wrote {} and {}", csv_path.display(), png.display());
    Ok(())
}
