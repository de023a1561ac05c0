//! The walker on a lively deck (docs/model.md §12): it keeps walking for 60 s and keeps
//! its pace, the mean step frequency over any 10 s after the first 5 s within 0.5 % of
//! f_step, on lateral deck motion up to 1.0 m/s² from 0.5 to 1.5 Hz and vertical up to
//! 2.5 m/s² from 1.5 to 3.5 Hz; beyond what it can walk on it stops and stands, its
//! weight on its feet, and the walk goes on (or ends, with `end_on_fall`).

use walker3d::balance::standing::StopReason;
use walker3d::{DeckInput, Params, Walker, WalkerError};

const DT: f64 = 1e-3;

/// Harmonic deck motion along `axis` (1 lateral, 2 vertical) of acceleration amplitude
/// `accel` at `hz`: displacement and velocity at t.
fn deck(axis: usize, accel: f64, hz: f64, t: f64) -> DeckInput {
    let omega = 2.0 * std::f64::consts::PI * hz;
    let amplitude = accel / (omega * omega);
    let mut d = DeckInput::default();
    d.displacement[axis] = amplitude * (omega * t).sin();
    d.velocity[axis] = amplitude * omega * (omega * t).cos();
    d
}

/// What a walk on the deck gave.
struct Walk {
    /// Touchdown instants of either foot.
    touchdowns: Vec<f64>,
    /// Whether and when it stopped, and why.
    stopped: Option<(f64, StopReason)>,
    /// Mean total vertical force over the last `tail` seconds, in body weights.
    tail_fz: f64,
    peak_fz: f64,
}

fn walk(
    params: Params,
    axis: usize,
    accel: f64,
    hz: f64,
    seconds: f64,
    tail: f64,
) -> Result<Walk, WalkerError> {
    let mut walker = Walker::new(params)?;
    let n = (seconds / DT).round() as usize;
    let (mut touchdowns, mut last) = (Vec::new(), [true, false]);
    let (mut tail_sum, mut tail_n, mut peak_fz) = (0.0, 0, 0.0f64);
    for i in 0..n {
        let t = i as f64 * DT;
        walker.step(DT, &deck(axis, accel, hz, t))?;
        let o = walker.outputs();
        let now = [o.left.contact, o.right.contact];
        if (now[0] && !last[0]) || (now[1] && !last[1]) {
            touchdowns.push(o.time);
        }
        last = now;
        peak_fz = peak_fz.max(o.grf_bw.z);
        if o.time > seconds - tail {
            tail_sum += o.grf_bw.z;
            tail_n += 1;
        }
    }
    Ok(Walk {
        touchdowns,
        stopped: walker.stopped().map(|s| (s.time, s.reason)),
        tail_fz: tail_sum / tail_n.max(1) as f64,
        peak_fz,
    })
}

/// The largest relative error of the mean step frequency over 10 s windows (starting
/// every second from 5 s) against f_step: touchdowns in the window less one, over the
/// time between the first and the last.
fn worst_pace_error(touchdowns: &[f64], f_step: f64, seconds: f64) -> f64 {
    let mut worst = 0.0f64;
    let mut t0 = 5.0;
    while t0 + 10.0 <= seconds + 1e-9 {
        let inside: Vec<f64> = touchdowns
            .iter()
            .copied()
            .filter(|&t| t >= t0 && t < t0 + 10.0)
            .collect();
        assert!(inside.len() > 10, "fewer than ten touchdowns from {t0} s");
        let rate = (inside.len() - 1) as f64 / (inside[inside.len() - 1] - inside[0]);
        worst = worst.max((rate / f_step - 1.0).abs());
        t0 += 1.0;
    }
    worst
}

fn keeps_walking_and_pace(params: Params, axis: usize, accel: f64, frequencies: &[f64]) -> f64 {
    let mut worst = 0.0f64;
    for &hz in frequencies {
        let w = walk(params, axis, accel, hz, 60.0, 1.0).unwrap();
        assert!(
            w.stopped.is_none(),
            "axis {axis}, {accel} m/s² at {hz} Hz: stopped at {:?}",
            w.stopped
        );
        let error = worst_pace_error(&w.touchdowns, params.f_step, 60.0);
        assert!(
            error < 0.005,
            "axis {axis}, {accel} m/s² at {hz} Hz: pace {:.2} % off",
            100.0 * error
        );
        worst = worst.max(error);
    }
    worst
}

fn grid(from: f64, to: f64, step: f64) -> Vec<f64> {
    let n = ((to - from) / step).round() as usize;
    (0..=n).map(|i| from + i as f64 * step).collect()
}

#[test]
fn walks_and_keeps_its_pace_on_lateral_sway_up_to_1_m_s2_from_half_a_hertz_to_one_and_a_half() {
    // Measured: worst 0.12 % (1.0 m/s²), 0.10 % (0.5 m/s²) over 0.5–1.5 Hz.
    for accel in [0.5, 1.0] {
        let worst = keeps_walking_and_pace(Params::default(), 1, accel, &grid(0.5, 1.5, 0.1));
        eprintln!("lateral {accel} m/s²: worst pace error {:.3} %", 100.0 * worst);
    }
}

#[test]
fn walks_and_keeps_its_pace_on_vertical_motion_up_to_2_5_m_s2_from_1_5_to_3_5_hz() {
    // Measured: worst 0.16 % (2.5 m/s²), 0.05 % (1.25 m/s²) over 1.5–3.5 Hz.
    for accel in [1.25, 2.5] {
        let worst = keeps_walking_and_pace(Params::default(), 2, accel, &grid(1.5, 3.5, 0.25));
        eprintln!("vertical {accel} m/s²: worst pace error {:.3} %", 100.0 * worst);
    }
}

#[test]
fn other_walkers_keep_their_pace_on_the_same_decks() {
    // A faster and a slower walker, and the paper's stiffer legs.
    for params in [
        Params {
            f_step: 2.0,
            k: 22_000.0,
            ..Params::default()
        },
        Params {
            f_step: 1.7,
            ..Params::default()
        },
    ] {
        keeps_walking_and_pace(params, 1, 1.0, &[0.5, 1.0, 1.5]);
        keeps_walking_and_pace(params, 2, 2.5, &[1.5, 2.5, 3.5]);
    }
}

#[test]
fn beyond_what_it_can_walk_on_it_stops_and_stands_with_its_weight_on_its_feet() {
    // 0.6 g vertically at 2.5 Hz: measured stop at 1.56 s (its CoM too low to walk on),
    // then a mean vertical force over the last 4 s (ten deck cycles) of 1.0000 BW (the
    // deck's motion averages out), peak 6.5 BW at the catch.
    let w = walk(Params::default(), 2, 6.0, 2.5, 20.0, 4.0).unwrap();
    let (t, reason) = w.stopped.expect("it stops");
    assert!(t < 10.0, "stopped at {t} s");
    assert_eq!(reason, StopReason::Stumbled);
    assert!(
        (w.tail_fz - 1.0).abs() < 0.01,
        "mean standing force {} BW",
        w.tail_fz
    );
    assert!(w.peak_fz < 10.0, "peak {} BW", w.peak_fz);
}

#[test]
fn with_end_on_fall_the_walk_ends_with_an_error_instead() {
    let params = Params {
        end_on_fall: true,
        ..Params::default()
    };
    match walk(params, 2, 6.0, 2.5, 20.0, 5.0) {
        Err(WalkerError::Walk(e)) => assert!(e.to_string().contains("stumbled"), "{e}"),
        Err(e) => panic!("another error: {e}"),
        Ok(w) => panic!("walked on: stopped {:?}", w.stopped),
    }
}
