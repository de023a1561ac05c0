//! The criterion `Measurement` of the benchmarks: CPU time of the benchmarking
//! thread (`CLOCK_THREAD_CPUTIME_ID`), the figure the targets are stated in and the
//! one that other processes on a shared machine disturb least. Shared by
//! benches/walk.rs and benches/fmi.rs (`mod cpu_time;`; a folder, so that cargo does
//! not take it for a benchmark of its own).

use criterion::measurement::{Measurement, ValueFormatter, WallTime};

#[path = "clock.rs"]
mod clock;
pub use clock::thread_cpu_ns;

/// Criterion measurement: CPU time of the benchmarking thread (criterion runs the
/// routine on the thread that calls it), in ns like `WallTime`.
pub struct CpuTime;

impl Measurement for CpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns() - start
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        // Nanoseconds, formatted as durations like the wall-clock measurement.
        let wall: &'static WallTime = &WallTime;
        wall.formatter()
    }
}

/// The two criterion groups each benchmark file ends with: `benches(c, "cpu")` in CPU
/// time and `benches(c, "wall")` in wall-clock time, 50 samples after `warm_up` s of
/// warm-up over `measure` s. Defines the functions `cpu_time` and `wall_time`.
macro_rules! cpu_and_wall_groups {
    ($benches:ident, warm_up: $warm_up:expr, measure: $measure:expr) => {
        fn cpu(c: &mut criterion::Criterion<cpu_time::CpuTime>) {
            $benches(c, "cpu");
        }

        fn wall(c: &mut criterion::Criterion) {
            $benches(c, "wall");
        }

        fn config<M: criterion::measurement::Measurement>(
            c: criterion::Criterion<M>,
        ) -> criterion::Criterion<M> {
            c.sample_size(50)
                .warm_up_time(std::time::Duration::from_secs($warm_up))
                .measurement_time(std::time::Duration::from_secs($measure))
        }

        criterion::criterion_group! {
            name = cpu_time;
            config = config(criterion::Criterion::default().with_measurement(cpu_time::CpuTime));
            targets = cpu
        }
        criterion::criterion_group! {
            name = wall_time;
            config = config(criterion::Criterion::default());
            targets = wall
        }
    };
}
pub(crate) use cpu_and_wall_groups;
