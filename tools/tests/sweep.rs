//! The parametric studies (`walker3d sweep`): the source paper's qualitative findings
//! where this model agrees, what the model does where it does not (docs/sweeps.md
//! says why), and the grid's bookkeeping.

use walker3d::Params;
use walker3d_tools::sweep::{csv, evaluate, parse_axis, sweep, table, Grid, Outcome, Point};

fn one_d(axis: &str, base: Params) -> Vec<Point> {
    let grid = Grid::new(parse_axis(axis).unwrap(), None, base).unwrap();
    sweep(&grid, 1e-3)
}

fn walked(points: &[Point]) -> Vec<(f64, &Outcome)> {
    points
        .iter()
        .map(|p| {
            let o = p
                .result
                .as_ref()
                .unwrap_or_else(|e| panic!("no gait at {}: {e}", p.x));
            (p.x, o)
        })
        .collect()
}

fn strictly_falling(values: &[f64]) -> bool {
    values.windows(2).all(|w| w[1] < w[0])
}

fn strictly_rising(values: &[f64]) -> bool {
    values.windows(2).all(|w| w[1] > w[0])
}

/// Whether the vertical force has two humps: a valley clearly below both peaks (a
/// single hump's valley is its lower peak, `walker3d::analysis::metrics`). Measured: one hump
/// gives a difference of 0 exactly, the shallowest two humps here 0.013 BW.
fn two_humps(o: &Outcome) -> bool {
    let f = &o.load.left;
    f.valley < f.vertical_peaks.0.min(f.vertical_peaks.1) - 5e-3
}

#[test]
fn stiffer_legs_shorten_the_stance_and_deepen_the_valley_and_raise_two_humped_peaks() {
    // Measured: stance 0.743, 0.710, 0.690, 0.674, 0.660, 0.648 s; valley 1.030, 0.936,
    // 0.864, 0.784, 0.672, 0.471 BW; one hump at 15 and 17.5 kN/m (peak 1.030, 0.936
    // BW), two from 20 kN/m (first peaks 0.946, 1.024, 1.139, 1.343 BW).
    let points = one_d("k=15000:27500:6", Params::default());
    let w = walked(&points);
    let of =
        |set: &[(f64, &Outcome)], f: fn(&Outcome) -> f64| set.iter().map(|(_, o)| f(o)).collect::<Vec<_>>();
    assert!(
        strictly_falling(&of(&w, |o| o.load.left.duration)),
        "{:?}",
        of(&w, |o| o.load.left.duration)
    );
    assert!(
        strictly_falling(&of(&w, |o| o.load.left.valley)),
        "{:?}",
        of(&w, |o| o.load.left.valley)
    );
    // The paper's higher peaks hold where the force has two humps. Softer legs give
    // one hump, at mid-stance, the valley's instant: that maximum falls with k as the
    // valley does (docs/sweeps.md).
    let humps: Vec<bool> = w.iter().map(|(_, o)| two_humps(o)).collect();
    let first_double = humps
        .iter()
        .position(|&h| h)
        .expect("two humps at some stiffness");
    assert!(humps[first_double..].iter().all(|&h| h), "{humps:?}");
    assert!(first_double >= 2 && w.len() - first_double >= 3, "{humps:?}");
    let (single, double) = w.split_at(first_double);
    assert!(strictly_rising(&of(double, |o| o.load.left.vertical_peaks.0)));
    assert!(strictly_rising(&of(double, |o| o.load.left.vertical_peaks.1)));
    assert!(strictly_falling(&of(single, |o| o.load.left.vertical_peaks.0)));
}

#[test]
fn faster_steps_shorten_the_stance_deepen_the_valley_and_raise_the_peaks() {
    // At the defaults (two humps throughout). Measured: stance 0.766, 0.726, 0.690,
    // 0.658, 0.629, 0.603, 0.580 s; valley 0.920 … 0.705 BW; first peak 0.933, 0.940,
    // 0.946, 0.955, 0.967, 0.987, 1.015 BW; second 0.937, 0.938, 0.939, 0.941, 0.946,
    // 0.964, 0.986 BW.
    let points = one_d("f_step=1.6:2.2:7", Params::default());
    let w = walked(&points);
    let of = |f: fn(&Outcome) -> f64| w.iter().map(|(_, o)| f(o)).collect::<Vec<_>>();
    assert!(w.iter().all(|(_, o)| two_humps(o)));
    assert!(strictly_falling(&of(|o| o.load.left.duration)));
    assert!(strictly_falling(&of(|o| o.load.left.valley)));
    assert!(
        strictly_rising(&of(|o| o.load.left.vertical_peaks.0)),
        "{:?}",
        of(|o| o.load.left.vertical_peaks.0)
    );
    assert!(
        strictly_rising(&of(|o| o.load.left.vertical_peaks.1)),
        "{:?}",
        of(|o| o.load.left.vertical_peaks.1)
    );
    // The speed rises with the step frequency, the step length barely changes (measured
    // 1.060 to 1.429 m/s, 0.663 to 0.650 m).
    assert!(strictly_rising(&of(|o| o.speed)));

    // With soft legs (15 kN/m) the force keeps one hump from 1.6 to 2.2 Hz, and its
    // maximum, the mid-stance force, falls with the step frequency (measured 1.063,
    // 1.030, 1.002, 0.962 BW) while the stance still shortens.
    let soft = Params {
        k: 15_000.0,
        ..Params::default()
    };
    let points = one_d("f_step=1.6:2.2:4", soft);
    let w = walked(&points);
    let of = |f: fn(&Outcome) -> f64| w.iter().map(|(_, o)| f(o)).collect::<Vec<_>>();
    assert!(w.iter().all(|(_, o)| !two_humps(o)));
    assert!(
        strictly_falling(&of(|o| o.load.left.vertical_peaks.0)),
        "{:?}",
        of(|o| o.load.left.vertical_peaks.0)
    );
    assert!(strictly_falling(&of(|o| o.load.left.duration)));
}

#[test]
fn the_lateral_peak_grows_with_the_lateral_angle_as_its_sine() {
    // The apex offset is l sin(theta0) sin(phi0) (docs/model.md §7); a few centimetres,
    // so the lateral force is linear in it. Measured: peaks 0.0062, 0.0157, 0.0235,
    // 0.0288, 0.0312 BW; peak / sin(phi0) 0.03144 to 0.03123 BW, a spread of 0.67 % (a
    // force in proportion to phi0 itself would spread by 50 %).
    let points = one_d("phi0=0.2:1.5:5", Params::default());
    let w = walked(&points);
    let peaks: Vec<f64> = w.iter().map(|(_, o)| o.load.left.lateral_peak).collect();
    assert!(strictly_rising(&peaks), "{peaks:?}");
    let dlf: Vec<f64> = w.iter().map(|(_, o)| o.load.dlf_lateral[0]).collect();
    assert!(strictly_rising(&dlf), "{dlf:?}");
    let per_sine: Vec<f64> = w
        .iter()
        .map(|(phi, o)| o.load.left.lateral_peak / phi.sin())
        .collect();
    let (lo, hi) = per_sine
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(hi / lo - 1.0 < 0.07, "{per_sine:?}");
    // The sagittal force hardly notices (measured: first peak 0.9529 to 0.9462 BW, a
    // spread of 0.0067 BW).
    let first: Vec<f64> = w.iter().map(|(_, o)| o.load.left.vertical_peaks.0).collect();
    assert!(first.iter().all(|p| (p - first[0]).abs() < 0.05), "{first:?}");
}

#[test]
fn a_grid_is_walked_x_major_and_a_point_without_a_gait_is_a_row_with_its_error() {
    // k = 1000 N/m cannot hold 80 kg up (the apex is below the touchdown height).
    let grid = Grid::new(
        parse_axis("k=1000:21000:3").unwrap(),
        Some(parse_axis("f_step=1.7:1.9:2").unwrap()),
        Params::default(),
    )
    .unwrap();
    assert_eq!(grid.len(), 6);
    let points = sweep(&grid, 1e-3);
    let expected = [
        (1000.0, 1.7),
        (1000.0, 1.9),
        (11000.0, 1.7),
        (11000.0, 1.9),
        (21000.0, 1.7),
        (21000.0, 1.9),
    ];
    assert_eq!(points.len(), expected.len());
    for (p, &(k, f)) in points.iter().zip(&expected) {
        assert_eq!((p.x, p.y), (k, Some(f)));
        let direct = evaluate(
            &Params {
                k,
                f_step: f,
                ..Params::default()
            },
            1e-3,
        );
        match (&p.result, &direct) {
            (Ok(o), Ok(d)) => {
                // The same walk whichever thread took it and however the parameter was set.
                assert_eq!(o.stance, d.stance);
                assert_eq!(o.load, d.load);
                assert_eq!(o.load.step_frequency, f);
            }
            (Err(e), Err(d)) => assert_eq!(e, d),
            _ => panic!(
                "({k}, {f}): the sweep says {:?}, a direct walk {:?}",
                p.result.is_ok(),
                direct.is_ok()
            ),
        }
    }
    let e = points[0].result.as_ref().unwrap_err();
    assert!(e.contains("no periodic gait") && e.contains("1.7 Hz"), "{e}");
    assert!(points[4].result.is_ok() && points[5].result.is_ok());

    let text = csv(&grid, &points);
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows.len(), 7);
    let header: Vec<&str> = rows[0].split(',').collect();
    assert_eq!(&header[..2], ["k (N/m)", "f_step (Hz)"]);
    assert_eq!(header.last(), Some(&"error"));
    // A failed row: its values, empty metrics, the error quoted when it holds a comma.
    assert!(rows[1].starts_with("1000,1.7,,"), "{}", rows[1]);
    assert!(rows[1].contains("no periodic gait"));
    // A walked row: every metric a number, no error.
    let fields: Vec<&str> = rows[5].split(',').collect();
    assert_eq!(fields.len(), header.len());
    assert!(
        fields[..fields.len() - 1]
            .iter()
            .all(|f| f.parse::<f64>().is_ok()),
        "{}",
        rows[5]
    );
    assert_eq!(fields.last(), Some(&""));
    assert!(table(&grid, &points).contains("no gait"));
}
