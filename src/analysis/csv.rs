//! Walks on disk: rows of outputs in the columns of the variable table (time, then
//! every output, named as the FMU's variables), as CSV with every digit kept.

use std::io::Write;
use std::path::Path;

use crate::analysis::metrics::{FootSeries, ForceSeries};
use crate::variables::{
    columns, Variable, COLUMNS, CONTACT_LEFT, CONTACT_RIGHT, FX_LEFT, FX_RIGHT, FY_LEFT, FY_RIGHT, FZ_LEFT,
    FZ_RIGHT, TIME,
};
use crate::walker::outputs::Outputs;

/// One sample: the value of each column of [`columns`], in its order.
pub type Row = [f64; COLUMNS];

/// The outputs as a row.
pub fn row(o: &Outputs) -> Row {
    let mut row = [0.0; COLUMNS];
    for (x, v) in row.iter_mut().zip(columns()) {
        *x = v.output_value(o).expect("a column is an output");
    }
    row
}

/// The column names, time first.
pub fn column_names() -> Vec<&'static str> {
    columns().map(|v| v.name).collect()
}

/// The position of the output `v` in a [`Row`].
pub fn column(v: &Variable) -> usize {
    columns()
        .position(|c| c.value_reference == v.value_reference)
        .unwrap_or_else(|| panic!("{} is not an output column", v.name))
}

/// Writes outputs as CSV with a header row; full precision (round-trip f64).
pub fn write_csv(path: &Path, rows: &[Outputs]) -> std::io::Result<()> {
    write_rows(path, &rows.iter().map(row).collect::<Vec<_>>())
}

/// Writes rows (as an FMU's outputs give them) as [`write_csv`] does.
pub fn write_rows(path: &Path, rows: &[Row]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "{}", column_names().join(","))?;
    for row in rows {
        let values: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
        writeln!(out, "{}", values.join(","))?;
    }
    out.flush()
}

/// Reads a CSV of numbers with a header row: the header and the rows.
pub fn read_csv(path: &Path) -> std::io::Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text = std::fs::read_to_string(path)?;
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(str::to_owned)
        .collect();
    let bad = |e: std::num::ParseFloatError| std::io::Error::new(std::io::ErrorKind::InvalidData, e);
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|v| v.parse::<f64>().map_err(bad)).collect())
        .collect::<Result<_, _>>()?;
    Ok((header, rows))
}

/// The per-foot forces of uniformly sampled outputs, for [`crate::analysis::metrics`].
pub fn force_series(rows: &[Outputs]) -> ForceSeries {
    force_series_of_rows(&rows.iter().map(row).collect::<Vec<_>>())
}

/// [`force_series`] of rows (as an FMU's outputs give them).
pub fn force_series_of_rows(rows: &[Row]) -> ForceSeries {
    let time = column(&TIME);
    let foot = |[fx, fy, fz, touching]: [&Variable; 4]| {
        let [x, y, z] = [fx, fy, fz].map(column);
        let contact = column(touching);
        FootSeries {
            force: rows.iter().map(|r| [r[x], r[y], r[z]]).collect(),
            contact: rows.iter().map(|r| r[contact] != 0.0).collect(),
        }
    };
    let dt = if rows.len() > 1 {
        rows[1][time] - rows[0][time]
    } else {
        0.0
    };
    ForceSeries {
        t0: rows.first().map_or(0.0, |r| r[time]),
        dt,
        left: foot([&FX_LEFT, &FY_LEFT, &FZ_LEFT, &CONTACT_LEFT]),
        right: foot([&FX_RIGHT, &FY_RIGHT, &FZ_RIGHT, &CONTACT_RIGHT]),
    }
}
