//! What `walker3d correlate` prints and writes: the notes on what is skipped or
//! undefined, the r and p matrices, the paper's correlations beside ours, and
//! correlations.csv.

use super::quantities::Quantity;
use super::statistics::{Pearson, Undefined};
use super::table::Table;

/// The paper's correlations (its Figure 12 and text), by our names; `None` where a
/// paper quantity has no identifiable counterpart here.
const PAPER: [(&str, &str, Option<f64>); 10] = [
    ("speed", "step_frequency", Some(0.79)),
    ("speed", "step_length", Some(0.63)),
    ("speed", "k", Some(0.33)),
    ("speed", "alpha0", Some(-0.40)),
    ("step_frequency", "k", Some(0.597)),
    ("step_frequency", "theta_dot0", Some(0.338)),
    ("alpha0", "step_frequency", Some(-0.469)),
    ("alpha0", "theta0", Some(0.394)),
    ("alpha0", "phi0", Some(-0.306)),
    ("alpha0", "zeta", Some(-0.372)),
];

/// Says why a pair is undefined, naming the quantity.
fn why(undefined: &Undefined, a: &Quantity, b: &Quantity) -> String {
    match undefined {
        Undefined::TooFew(n) => format!("only {n} fits have both {} and {}", a.name, b.name),
        Undefined::Constant(side, value) => {
            let q = if *side == "x" { a } else { b };
            format!("{} is constant ({value} {}) over these fits", q.name, q.unit)
        }
    }
}

/// The printed report's header and its notes: the fits skipped, what stands for θ0
/// and φ0, and each r that is undefined (once per constant quantity).
pub(super) fn print_notes(table: &Table, matrix: &[Vec<Result<Pearson, Undefined>>], origin: &str) {
    let qs = &table.quantities;
    for trial in &table.skipped {
        println!("note: {trial} skipped: its fitted model has no periodic gait (gait null)");
    }
    println!(
        "Pearson correlations over {} fitted trials of {origin} (pairs over the fits that know both)",
        table.trials.len()
    );
    if qs.iter().any(|q| q.name == "lateral_offset") {
        println!(
            "note: theta0 and phi0 enter the model only through l sin theta0 sin phi0 (docs/model.md §7): \
             lateral_offset stands in for the two angles"
        );
    }
    let mut reported = Vec::new();
    for (a, row) in matrix.iter().enumerate() {
        if let Err(u @ Undefined::Constant(..)) = &row[a] {
            println!(
                "note: r with {} is undefined: {}",
                qs[a].name,
                why(u, &qs[a], &qs[a])
            );
            reported.push(a);
        }
    }
    for (a, row) in matrix.iter().enumerate() {
        for (b, c) in row.iter().enumerate().skip(a + 1) {
            if let Err(u) = c {
                let constant = |i| reported.contains(&i);
                if !(constant(a) || constant(b)) {
                    println!(
                        "note: r of {} and {} is undefined: {}",
                        qs[a].name,
                        qs[b].name,
                        why(u, &qs[a], &qs[b])
                    );
                }
            }
        }
    }
}

/// One row per pair: a, b, n, r, p (`undefined` for r and p where r is).
pub(super) fn csv_text(table: &Table, matrix: &[Vec<Result<Pearson, Undefined>>]) -> String {
    let mut out = String::from("a,b,n,r,p\n");
    let qs = &table.quantities;
    for (a, row) in matrix.iter().enumerate() {
        for (b, c) in row.iter().enumerate().skip(a + 1) {
            let line = match c {
                Ok(c) => format!("{},{},{},{:e},{:e}\n", qs[a].name, qs[b].name, c.n, c.r, c.p),
                Err(_) => {
                    let n = table.paired(a, b).0.len();
                    format!("{},{},{n},undefined,undefined\n", qs[a].name, qs[b].name)
                }
            };
            out += &line;
        }
    }
    out
}

pub(super) fn print_matrices(table: &Table, matrix: &[Vec<Result<Pearson, Undefined>>]) {
    let qs = &table.quantities;
    for (title, value) in [
        (
            "r (* p < 0.05)",
            (|c: &Pearson| format!("{}{}", fixed(c.r, 3), if c.p < 0.05 { "*" } else { " " }))
                as fn(&Pearson) -> String,
        ),
        ("p (two-sided)", |c: &Pearson| format!("{} ", p_text(c.p))),
    ] {
        println!("\n{title}");
        print!("{:<19}", "");
        for i in 0..qs.len() - 1 {
            print!("{:>8}", format!("{} ", i + 1));
        }
        println!();
        for (a, row) in matrix.iter().enumerate() {
            print!("{:>2} {:<16}", a + 1, qs[a].name);
            for c in &row[..a] {
                print!("{:>8}", c.as_ref().map_or("undef. ".to_string(), value));
            }
            println!();
        }
    }
}

/// r to `digits` decimals, without a "−0.000".
pub(super) fn fixed(r: f64, digits: usize) -> String {
    let s = format!("{r:.digits$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// A p-value in a table column: four decimals, or two digits where smaller.
fn p_text(p: f64) -> String {
    if p >= 1e-4 {
        format!("{p:.4}")
    } else {
        format!("{p:.0e}")
    }
}

pub(super) fn print_paper(table: &Table, matrix: &[Vec<Result<Pearson, Undefined>>]) {
    let index = |name: &str| table.quantities.iter().position(|q| q.name == name);
    println!("\nthe paper's correlations beside ours");
    println!("{:<30} {:>7} {:>8} {:>9}  ", "pair", "paper r", "our r", "our p");
    for (a, b, paper) in PAPER {
        let pair = format!("{a} – {b}");
        let paper = paper.map_or("-".into(), |r| format!("{r:.3}"));
        let ours = match (index(a), index(b)) {
            _ if [a, b].iter().any(|q| ["theta0", "phi0"].contains(q)) => {
                "not identifiable here: theta0 and phi0 set only l sin theta0 sin phi0 (see lateral_offset)"
                    .to_string()
            }
            (Some(i), Some(j)) => match &matrix[i][j] {
                Ok(c) => {
                    let remark = match [a, b] {
                        _ if [a, b].contains(&"alpha0") => "  (alpha0 trades off with l0 and R)",
                        _ if [a, b].contains(&"zeta") => "  (zeta at its bound 0 in most fits)",
                        _ => "",
                    };
                    format!("{:>8} {:>9}{remark}", fixed(c.r, 3), p_text(c.p))
                }
                Err(u) => format!(
                    "undefined: {}",
                    why(u, &table.quantities[i], &table.quantities[j])
                ),
            },
            _ => "not among --quantities".to_string(),
        };
        println!("{pair:<30} {paper:>7} {ours}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::correlate::quantities::{quantity_named, DEFAULT_QUANTITIES};
    use crate::correlate::scatter_matrix::tick;

    #[test]
    fn every_named_quantity_is_known_and_the_paper_pairs_name_quantities() {
        for name in DEFAULT_QUANTITIES {
            quantity_named(name).unwrap();
        }
        for (a, b, _) in PAPER {
            quantity_named(a).unwrap();
            quantity_named(b).unwrap();
        }
        assert_eq!(tick(20000.0), "20k");
        assert_eq!(tick(2500.0), "2500");
        assert_eq!(tick(0.0312), "0.0312");
        assert_eq!(tick(1.5), "1.5");
        assert_eq!(fixed(-0.0001, 3), "0.000");
        assert_eq!(fixed(-0.25, 2), "-0.25");
    }
}
