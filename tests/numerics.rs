//! Numerical properties: results independent of the communication step, the force
//! law against the reported CoM trajectory, each foot's force along its leg, exact
//! save/restore, and a checked-in reference trajectory.

use std::path::PathBuf;

use nalgebra::Vector3;
use walker3d::{analysis::csv, DeckInput, Outputs, Params, Walker};

/// Outputs every `every` seconds over `duration`, advancing in steps of `dt`.
fn sampled(dt: f64, every: f64, duration: f64) -> Vec<Outputs> {
    let mut walker = Walker::new(Params::default()).unwrap();
    let per_sample = (every / dt).round() as usize;
    let samples = (duration / every).round() as usize;
    let mut rows = vec![walker.outputs()];
    for _ in 0..samples {
        let mut last = walker.outputs();
        for _ in 0..per_sample {
            last = walker.advance(dt, &DeckInput::default()).unwrap();
        }
        rows.push(last);
    }
    rows
}

fn force_difference_bw(a: &Outputs, b: &Outputs, weight: f64) -> f64 {
    let foot = |o: &Outputs| [o.left.grf, o.right.grf, o.grf];
    foot(a)
        .iter()
        .zip(foot(b).iter())
        .map(|(x, y)| (x - y).amax())
        .fold(0.0, f64::max)
        / weight
}

#[test]
fn outputs_do_not_depend_on_the_communication_step() {
    let weight = Params::default().weight();
    // 4.9 s: at 1.8 Hz the ninth apex falls on t = 5 s itself, where the step count
    // would depend on rounding.
    let fine = sampled(1e-4, 1e-2, 4.9);
    let mid = sampled(1e-3, 1e-2, 4.9);
    let coarse = sampled(1e-2, 1e-2, 4.9);
    let mut worst = 0.0f64;
    for ((a, b), c) in fine.iter().zip(&mid).zip(&coarse) {
        // measured 4.1e-12 s (sums of 49 000 steps of 0.1 ms)
        assert!((a.time - c.time).abs() < 4e-10 && (b.time - c.time).abs() < 4e-10);
        worst = worst
            .max(force_difference_bw(a, b, weight))
            .max(force_difference_bw(a, c, weight));
        assert_eq!(a.step_count, c.step_count);
    }
    println!("largest difference between 0.1, 1 and 10 ms steps: {worst:.3e} BW");
    // measured 5.3e-11 BW (the spec asks for 1e-6)
    assert!(
        worst < 5e-9,
        "forces differ by {worst:.3e} BW between communication steps"
    );
}

/// The spec's force law, by a route independent of the right-hand side: the CoM's
/// acceleration is the second central difference of the reported CoM position,
/// sampled every 0.1 ms, and the reported GRF (in double support the feet's sum) must
/// be m (r̈ + g e_z).
#[test]
fn ground_reaction_force_equals_mass_times_the_acceleration_of_the_reported_com_plus_gravity() {
    let params = Params::default();
    let mut walker = Walker::new(params).unwrap();
    walker.advance(1.0, &DeckInput::default()).unwrap();
    let h = 1e-4;
    let mut rows = Vec::new();
    walker.run(2.0, h, &mut |o| rows.push(*o)).unwrap();
    let (mut worst, mut worst_at) = (0.0f64, 0.0);
    let mut checked = (0, 0);
    for w in rows.windows(3) {
        let same_phase =
            |a: &Outputs, b: &Outputs| a.left.contact == b.left.contact && a.right.contact == b.right.contact;
        if !(same_phase(&w[0], &w[1]) && same_phase(&w[1], &w[2])) {
            continue; // a touchdown or liftoff between the samples: r̈ jumps or kinks there
        }
        let acc = (w[2].com - 2.0 * w[1].com + w[0].com) / (h * h);
        let expected = (acc + Vector3::new(0.0, 0.0, params.g)) * params.m;
        let e = (w[1].grf - expected).amax() / params.weight();
        if e > worst {
            (worst, worst_at) = (e, w[1].time);
        }
        if w[1].left.contact && w[1].right.contact {
            checked.1 += 1
        } else {
            checked.0 += 1
        }
    }
    assert!(
        checked.0 > 10_000 && checked.1 > 3_500,
        "single and double support checked: {checked:?}"
    );
    // measured 4.8e-7 BW: the integration error of the trajectory (rtol 1e-10) in its
    // second difference, not the stencil's truncation (a five-point stencil gives the
    // same); 1e-6 is the bound docs/model.md states, tighter than 100 times that.
    assert!(
        worst < 1e-6,
        "GRF differs from m (r̈ + g) by {worst:.3e} BW at t = {worst_at} s"
    );
}

/// Each foot's GRF acts along the line from its own contact point to the CoM (a
/// massless leg hinged at the CoM carries no moment, docs/model.md §3), and pushes:
/// in double support, where the total alone does not say how it is shared, and in
/// single support.
#[test]
fn each_foots_force_points_from_its_contact_point_to_the_com() {
    let mut walker = Walker::new(Params::default()).unwrap();
    let mut rows = Vec::new();
    walker.run(3.0, 1e-3, &mut |o| rows.push(*o)).unwrap();
    let (mut worst, mut double) = (0.0f64, 0);
    for o in &rows {
        for foot in [&o.left, &o.right] {
            if !foot.contact {
                continue;
            }
            let p = Vector3::new(foot.contact_point.x, foot.contact_point.y, 0.0);
            let along = (o.com - p).normalize();
            assert!(foot.grf.dot(&along) > 0.0, "the foot pulls at t = {}", o.time);
            worst = worst.max((foot.grf.normalize() - along).amax());
        }
        double += usize::from(o.left.contact && o.right.contact);
    }
    // measured 676 samples
    assert!(double > 600, "{double} samples in double support");
    // measured 3.3e-16
    assert!(
        worst < 4e-14,
        "a foot's force is {worst:.3e} off the line to the CoM"
    );
}

#[test]
fn restored_state_continues_bit_identically() {
    let mut walker = Walker::new(Params::default()).unwrap();
    let deck = |i: usize| DeckInput {
        displacement: Vector3::new(0.0, 0.0, 1e-3 * (i as f64 * 0.013).sin()),
        velocity: Vector3::new(
            1e-3 * (i as f64 * 0.02).cos(),
            0.0,
            1e-3 * 13.0 * (i as f64 * 0.013).cos(),
        ),
    };
    for i in 0..1234 {
        walker.advance(1e-3, &deck(i)).unwrap();
    }
    let saved = walker.save();
    let run = |w: &mut Walker| {
        (1234..3000)
            .map(|i| w.advance(1e-3, &deck(i)).unwrap())
            .collect::<Vec<_>>()
    };
    let first = run(&mut walker);
    walker.restore(&saved);
    let second = run(&mut walker);
    // A copy restored into a fresh walker continues identically too.
    let mut other = Walker::new(Params::default()).unwrap();
    other.restore(&saved);
    let third = run(&mut other);
    assert!(first == second && second == third, "continuations differ");
    assert!(
        first.iter().any(|o| o.left.contact && o.right.contact),
        "the span includes double support"
    );
}

/// A master that allows early returns steps on a 10 ms grid and lets the walker
/// stop at each touchdown and liftoff: every stop is a contact change (and every
/// contact change of the walk is a stop), and back on the grid the forces are those of
/// plain 10 ms steps (the step independence of the integration).
#[test]
fn early_returns_stop_at_each_contact_change_and_change_nothing_else() {
    let (grid, duration): (f64, f64) = (1e-2, 4.0);
    let weight = Params::default().weight();
    let mut walker = Walker::new(Params::default()).unwrap();
    let mut plain = Walker::new(Params::default()).unwrap();
    let contacts = |o: &Outputs| [o.left.contact, o.right.contact];
    let (mut t, mut n) = (0.0, 0usize);
    let mut last = walker.outputs();
    let (mut stops, mut changes, mut worst) = (0, 0, 0.0f64);
    while n < (duration / grid).round() as usize {
        let next = (n + 1) as f64 * grid;
        let (o, early) = walker
            .advance_to_contact_change(next - t, &DeckInput::default())
            .unwrap();
        if contacts(&o) != contacts(&last) {
            changes += 1;
        }
        match early {
            Some(elapsed) => {
                assert!(elapsed > 0.0 && t + elapsed < next, "a stop inside the step");
                assert_ne!(
                    contacts(&o),
                    contacts(&last),
                    "a stop at {} s changes no contact",
                    o.time
                );
                stops += 1;
                t += elapsed;
            }
            None => {
                t = next;
                n += 1;
                let p = plain.advance(grid, &DeckInput::default()).unwrap();
                worst = worst.max(force_difference_bw(&o, &p, weight));
                // measured 4.1e-14 s (100 times would be looser than this bound)
                assert!((o.time - p.time).abs() < 1e-12, "back on the grid");
            }
        }
        last = o;
    }
    // Two touchdowns and two liftoffs per gait cycle of 1/0.9 s: 14.4 in 4 s
    // (measured 14).
    assert!(stops >= 14, "{stops} early returns in {duration} s");
    assert_eq!(stops, changes, "every contact change of the walk was a stop");
    // measured 4.1e-13 BW
    assert!(
        worst < 4e-11,
        "on the grid the forces differ from plain steps by {worst:e} BW"
    );
}

fn reference_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference_walk.csv")
}

/// The default walk, every 10 ms for 2 s: what the reference file holds.
pub fn reference_walk() -> Vec<Outputs> {
    sampled(1e-2, 1e-2, 2.0)
}

#[test]
fn default_walk_matches_the_checked_in_reference() {
    let path = reference_path();
    let (header, rows) = csv::read_csv(&path).unwrap_or_else(|e| {
        panic!(
            "cannot read {} ({e}); regenerate it with `cargo run --example reference`",
            path.display()
        )
    });
    let now: Vec<csv::Row> = reference_walk().iter().map(csv::row).collect();
    assert_eq!(
        header,
        csv::column_names(),
        "the reference has every output column"
    );
    assert_eq!(rows.len(), now.len(), "the reference has one row per 10 ms");
    // Column by column, relative to the column's own size: a change anywhere, in a
    // small lateral force as in the large vertical one, shows. The walk is the same
    // code on the same machine, so it agrees to the bit; 1e-10 of a column's size
    // (the integrator's rtol) leaves room for a compiler's reordering, not for a
    // change of the physics or of the numerics.
    for (c, name) in header.iter().enumerate() {
        let expected: Vec<f64> = rows.iter().map(|r| r[c]).collect();
        let size = expected.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let (worst, at) = now
            .iter()
            .zip(&expected)
            .map(|(r, e)| (r[c] - e).abs())
            .enumerate()
            .fold(
                (0.0f64, 0),
                |(w, at), (i, d)| if d > w { (d, i) } else { (w, at) },
            );
        let tolerance = if size == 0.0 { 0.0 } else { 1e-10 * size };
        assert!(
            worst <= tolerance,
            "the walk changed: {name} differs by {worst:.3e} (column size {size:.3e}) at row {at}"
        );
    }
}
