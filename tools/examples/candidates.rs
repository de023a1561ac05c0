//! The cost of a fit's candidates: 300 seeded random parameter sets in the fit's
//! bounds (`calibrate::FITTED`) scored on one trial, one thread, timed by the thread's
//! CPU clock (robust to other load on the machine). Reports how many have a gait and
//! the CPU time per candidate with and without one. With `near`, the candidates are
//! instead within ±5 % of the bounds' widths of a three-axis optimum of 2014004_C4_02
//! (docs/validation.md), as a GA's are in its later generations.
//!
//!     cargo run --release -p walker3d_tools --example candidates [-- TRIAL [COUNT [near]]]

use std::time::Duration;

use walker3d::measured::fit::Target;
use walker3d::measured::schreiber::read_trial;
use walker3d::variables::{by_name, Access};
use walker3d::Params;
use walker3d_tools::calibrate::FITTED;
use walker3d_tools::options::DataOption;

#[path = "../../benches/cpu_time/clock.rs"]
mod clock;
use clock::thread_cpu_ns;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "2014004_C4_02".into());
    let count: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(300);
    let near = args.next().as_deref() == Some("near");
    let optimum = [18_300.0, 0.0, 0.34, 0.95, 0.3, 1.1];
    let target = Target::of_trial(&read_trial(&DataOption::default().schreiber()?, &name)?);
    // A small deterministic generator: the same candidates every run.
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut with, mut without) = (Vec::new(), Vec::new());
    let mut best = f64::INFINITY;
    for _ in 0..count {
        let mut p = Params::default();
        for (i, (n, [lo, hi])) in FITTED.into_iter().enumerate() {
            if let Some(Access::Model(field)) = by_name(n).map(|v| v.access) {
                *field(&mut p) = if near {
                    (optimum[i] + 0.1 * (hi - lo) * (uniform() - 0.5)).clamp(lo, hi)
                } else {
                    lo + (hi - lo) * uniform()
                };
            }
        }
        let start = thread_cpu_ns();
        let result = target.errors(&p);
        let spent = Duration::from_nanos(thread_cpu_ns() - start);
        match result {
            Ok(e) => {
                best = best.min(e.whole[2]);
                with.push(spent)
            }
            Err(_) => without.push(spent),
        }
    }
    let mean = |v: &[Duration]| v.iter().sum::<Duration>().as_secs_f64() * 1e3 / v.len().max(1) as f64;
    println!(
        "{name}: {} of {count} candidates walk ({:.2} ms CPU each), {} do not ({:.2} ms each); all: {:.2} ms; best vertical RMSE {best:.3} BW",
        with.len(),
        mean(&with),
        without.len(),
        mean(&without),
        (with.iter().sum::<Duration>() + without.iter().sum::<Duration>()).as_secs_f64() * 1e3 / count as f64
    );
    Ok(())
}
