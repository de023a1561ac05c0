//! The fits of a fits.json as the correlation reads them: each asked quantity's value
//! per fit, and every pair's correlation.

use serde_json::Value;

use super::quantities::{quantity_named, Quantity, Source};
use super::statistics::{pearson, Pearson, Undefined};

/// The fits of a fits.json as the correlation sees them: per fit its trial and every
/// asked quantity's value (`None` where the trial does not know it), and the fits
/// skipped for having no gait.
#[derive(Debug)]
pub struct Table {
    pub trials: Vec<String>,
    pub quantities: Vec<Quantity>,
    /// `values[q][fit]`.
    pub values: Vec<Vec<Option<f64>>>,
    pub skipped: Vec<String>,
}

/// Reads `names` out of the text of a fits.json (`origin` names it in errors).
pub fn read_table(text: &str, origin: &str, names: &[String]) -> Result<Table, String> {
    let mut quantities = Vec::new();
    for name in names {
        let q = quantity_named(name)?;
        if quantities.iter().any(|o: &Quantity| o.name == q.name) {
            return Err(format!("quantity `{name}` is asked for twice"));
        }
        quantities.push(q);
    }
    if quantities.len() < 2 {
        return Err("a correlation needs at least two quantities".into());
    }
    let fits = crate::calibrate::fits_in(text, origin)?;
    let mut table = Table {
        trials: Vec::new(),
        quantities: quantities.clone(),
        values: vec![Vec::new(); quantities.len()],
        skipped: Vec::new(),
    };
    for (i, (trial, fit)) in fits.into_iter().enumerate() {
        let at = |what: &str| format!("{origin}: {trial} (fit #{}): {what}", i + 1);
        let gait = fit.get("gait").ok_or_else(|| {
            at("has no `gait` field: the file was written by an older `walker3d fit`; fit again")
        })?;
        if gait.is_null() {
            table.skipped.push(trial);
            continue;
        }
        for (q, column) in quantities.iter().zip(&mut table.values) {
            let value = match q.source {
                Source::Measured(field) => {
                    let v = fit
                        .get("measured")
                        .and_then(|m| m.get(field))
                        .ok_or_else(|| at(&format!("no measured.{field}")))?;
                    if v.is_null() {
                        None
                    } else {
                        Some(
                            v.as_f64()
                                .ok_or_else(|| at(&format!("measured.{field} is not a number")))?,
                        )
                    }
                }
                Source::Parameter(name) => Some(parameter(&fit, name).ok_or_else(|| {
                    at(&format!(
                        "no numeric parameter `{name}` in `parameters` ([name, value] pairs)"
                    ))
                })?),
                Source::Gait(field) => Some(
                    gait.get(field)
                        .and_then(Value::as_f64)
                        .ok_or_else(|| at(&format!("no numeric gait.{field}")))?,
                ),
            };
            column.push(value);
        }
        table.trials.push(trial);
    }
    if table.trials.len() < 3 {
        return Err(format!(
            "{origin}: {} fits with a gait ({} without), and a correlation needs at least 3",
            table.trials.len(),
            table.skipped.len()
        ));
    }
    Ok(table)
}

fn parameter(fit: &Value, name: &str) -> Option<f64> {
    fit.get("parameters")?.as_array()?.iter().find_map(|pair| {
        let pair = pair.as_array()?;
        (pair.first()?.as_str()? == name)
            .then(|| pair.get(1)?.as_f64())
            .flatten()
    })
}

impl Table {
    /// The fits that know both quantities, as paired samples.
    pub fn paired(&self, a: usize, b: usize) -> (Vec<f64>, Vec<f64>) {
        self.values[a]
            .iter()
            .zip(&self.values[b])
            .filter_map(|(x, y)| Some(((*x)?, (*y)?)))
            .unzip()
    }

    /// Every pair's correlation, `[a][b]`.
    pub fn correlations(&self) -> Vec<Vec<Result<Pearson, Undefined>>> {
        let count = self.quantities.len();
        (0..count)
            .map(|a| {
                (0..count)
                    .map(|b| {
                        let (x, y) = self.paired(a, b);
                        pearson(&x, &y)
                    })
                    .collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fit_json(trial: &str, k: f64, gait: &str) -> String {
        format!(
            r#"{{"trial": "{trial}", "parameters": [["k", {k}], ["zeta", 0.0], ["alpha0", 0.3]],
                "gait": {gait}, "measured": {{"speed": null, "step_frequency": 2.0, "step_length": null, "mass": 70}}}}"#
        )
    }

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_table_skips_fits_without_a_gait_and_names_what_is_wrong() {
        let gait = r#"{"lateral_offset": 0.03, "theta_dot0": 0.1, "phi_dot0": -20}"#;
        let fits: Vec<String> = (0..4)
            .map(|i| {
                fit_json(
                    &format!("t{i}"),
                    1e4 + i as f64,
                    if i == 2 { "null" } else { gait },
                )
            })
            .collect();
        let text = format!("[{}]", fits.join(","));
        let table = read_table(&text, "f.json", &names(&["k", "speed", "lateral_offset"])).unwrap();
        assert_eq!(table.trials, ["t0", "t1", "t3"]);
        assert_eq!(table.skipped, ["t2"]);
        assert_eq!(table.values[0], [Some(1e4), Some(1e4 + 1.0), Some(1e4 + 3.0)]);
        assert_eq!(
            table.values[1],
            [None, None, None],
            "an unknown speed is no value"
        );
        assert_eq!(table.paired(0, 1).0.len(), 0);

        let error = |text: &str, q: &[&str]| read_table(text, "f.json", &names(q)).unwrap_err();
        assert!(error("[{", &["k", "zeta"]).contains("f.json is not valid JSON"));
        let three = format!("[{}]", fits[..3].join(","));
        assert!(error(&three, &["k", "zeta"]).contains("2 fits with a gait (1 without)"));
        assert!(error(&text, &["k", "R"]).contains("t0 (fit #1): no numeric parameter `R`"));
        assert!(error(&text, &["k", "phi0"]).contains("no numeric gait.phi0"));
        assert!(error(&text, &["k", "stiffness"]).contains("unknown quantity `stiffness`"));
        let old = r#"[{"trial": "x", "parameters": []}]"#;
        assert!(error(old, &["k", "zeta"]).contains("no `gait` field"));
    }
}
