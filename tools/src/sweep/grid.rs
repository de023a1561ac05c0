//! The grid of a sweep.
//!
//! An axis NAME=FROM:TO:COUNT holds the values v_i = FROM + (TO − FROM) i / (COUNT − 1),
//! i = 0 … COUNT − 1, to 12 significant digits (the ends exact). A 2-D sweep's points are
//! in x-major order: point j has x_{j / n_y} and y_{j mod n_y}. Points are independent
//! and are evaluated in parallel; the result keeps the grid's order.

use walker3d::variables::{Access, Variable, VARIABLES};
use walker3d::Params;

/// One swept parameter and its values.
#[derive(Clone, Debug)]
pub struct Axis {
    pub variable: &'static Variable,
    pub values: Vec<f64>,
}

impl Axis {
    /// `count` evenly spaced values of the real model parameter `name` from `from` to
    /// `to`, each in the parameter's range.
    pub fn new(name: &str, from: f64, to: f64, count: usize) -> Result<Axis, String> {
        let variable = VARIABLES
            .iter()
            .find(|v| v.name == name && matches!(v.access, Access::Model(_)))
            .ok_or_else(|| {
                let names: Vec<&str> = VARIABLES
                    .iter()
                    .filter(|v| matches!(v.access, Access::Model(_)))
                    .map(|v| v.name)
                    .collect();
                format!(
                    "no real model parameter is called {name:?}; they are {}",
                    names.join(", ")
                )
            })?;
        if count == 0 || count > 1000 {
            return Err(format!("{name}: the count must be 1 to 1000, not {count}"));
        }
        if count == 1 && from != to {
            return Err(format!(
                "{name}: one value from {from} to {to}? Give a count of 2 or more, or FROM = TO"
            ));
        }
        for x in [from, to] {
            variable.check(x).map_err(|e| e.to_string())?;
        }
        let values = (0..count)
            .map(|i| match i {
                0 => from,
                i if i == count - 1 => to,
                // To 12 significant digits: 1.8, not 1.6 + 0.2 = 1.8000000000000003.
                i => {
                    let x = from + (to - from) * i as f64 / (count - 1) as f64;
                    format!("{x:.11e}").parse().expect("a formatted number parses")
                }
            })
            .collect();
        Ok(Axis { variable, values })
    }

    pub fn name(&self) -> &'static str {
        self.variable.name
    }

    pub fn unit(&self) -> &'static str {
        self.variable.unit.unwrap_or("1")
    }

    /// The name with its unit, e.g. `k (N/m)`.
    pub fn label(&self) -> String {
        format!("{} ({})", self.name(), self.unit())
    }

    fn set(&self, params: &mut Params, value: f64) {
        match self.variable.access {
            Access::Model(field) => *field(params) = value,
            _ => unreachable!("an axis is made of model parameters only"),
        }
    }
}

/// Reads `NAME=FROM:TO:COUNT`.
pub fn parse_axis(text: &str) -> Result<Axis, String> {
    let (name, range) = text
        .split_once('=')
        .ok_or_else(|| format!("{text:?}: expected NAME=FROM:TO:COUNT, e.g. k=15000:30000:7"))?;
    let parts: Vec<&str> = range.split(':').map(str::trim).collect();
    let [from, to, count] = parts[..] else {
        return Err(format!(
            "{text:?}: expected NAME=FROM:TO:COUNT (three numbers after the =), e.g. k=15000:30000:7"
        ));
    };
    let number = |s: &str| {
        s.parse::<f64>()
            .map_err(|e| format!("{text:?}: {s:?} is no number: {e}"))
    };
    let count: usize = count
        .parse()
        .map_err(|e| format!("{text:?}: the count {count:?} is no whole number: {e}"))?;
    Axis::new(name.trim(), number(from)?, number(to)?, count)
}

/// The points of a sweep: one or two axes over a base parameter set.
#[derive(Clone, Debug)]
pub struct Grid {
    pub x: Axis,
    pub y: Option<Axis>,
    pub base: Params,
}

impl Grid {
    pub fn new(x: Axis, y: Option<Axis>, base: Params) -> Result<Grid, String> {
        if let Some(y) = &y {
            if y.name() == x.name() {
                return Err(format!(
                    "{} is swept twice: --x and --y need two parameters",
                    x.name()
                ));
            }
        }
        Ok(Grid { x, y, base })
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.x.values.len() * self.y.as_ref().map_or(1, |y| y.values.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every point's swept values, x-major.
    pub fn coordinates(&self) -> Vec<(f64, Option<f64>)> {
        let ys: Vec<Option<f64>> = match &self.y {
            Some(y) => y.values.iter().map(|&v| Some(v)).collect(),
            None => vec![None],
        };
        self.x
            .values
            .iter()
            .flat_map(|&x| ys.iter().map(move |&y| (x, y)))
            .collect()
    }

    /// The parameters at a point.
    pub fn params_at(&self, x: f64, y: Option<f64>) -> Params {
        let mut p = self.base;
        self.x.set(&mut p, x);
        if let (Some(axis), Some(y)) = (&self.y, y) {
            axis.set(&mut p, y);
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_axis_holds_its_ends_exactly_and_bad_axes_are_refused_by_name() {
        let a = parse_axis("f_step=1.6:2.2:7").unwrap();
        assert_eq!(a.values.len(), 7);
        assert_eq!((a.values[0], a.values[6]), (1.6, 2.2));
        // Evenly spaced: measured equal to 2.2e-16.
        for w in a.values.windows(2) {
            assert!((w[1] - w[0] - 0.1).abs() < 1e-14, "{:?}", a.values);
        }
        // Interior values to 12 significant digits: 1.6 + 0.2 alone is 1.8000000000000003.
        assert_eq!(parse_axis("f_step=1.6:2.4:5").unwrap().values[1], 1.8);
        assert_eq!(parse_axis("k=15000:30000:7").unwrap().values[3], 22500.0);
        assert!(parse_axis("k=15000:30000").unwrap_err().contains("FROM:TO:COUNT"));
        assert!(parse_axis("kk=1:2:3")
            .unwrap_err()
            .contains("no real model parameter"));
        assert!(parse_axis("push_off=0:1:2")
            .unwrap_err()
            .contains("no real model parameter"));
        assert!(parse_axis("x0=0:1:2")
            .unwrap_err()
            .contains("no real model parameter"));
        let e = parse_axis("k=-5:30000:3").unwrap_err();
        assert!(e.contains('k') && e.contains("range"), "{e}");
        assert!(parse_axis("k=1e4:2e4:0").unwrap_err().contains("count"));
        assert!(parse_axis("k=1e4:2e4:1").unwrap_err().contains("count"));
        assert_eq!(parse_axis("k=2e4:2e4:1").unwrap().values, vec![2e4]);
        assert!(parse_axis("k=1e4:two:3").unwrap_err().contains("no number"));
    }
}
