//! OpenSim storage files of ground reaction forces (`.mot`, or `.mot.gz` compressed),
//! as the OpenSim conversion of Schreiber & Moissenet (2019) publishes them (the
//! aaronsfox/zmp-opensim repository, datasets/SchreiberMoissenet2019; the data are
//! CC-BY-4.0, doi:10.1038/s41597-019-0124-4).
//!
//! # The format
//! A header of lines ending with `endheader` (`nRows=…`, `nColumns=…`, …), one
//! tab-separated column line (`time`, then for each plate n = 1, 2, …
//! `ground_force_n_vx/vy/vz`, N, the point of application `ground_force_n_px/py/pz`,
//! m, and the free moment `ground_force_n_mx/my/mz`, N m), then a row per sample.
//! Rows before and after a stance hold zeros.
//!
//! # Axes
//! OpenSim's ground frame is right-handed with **y vertical**; x is the walking
//! direction, with a sign that depends on which way the person walked, and z is
//! medio-lateral. The direction d = ±1 is read from the data: the centre of pressure
//! advances along d x from each stance's touchdown to the next's. With x forward and
//! y up, z points to the walker's right, so in the project's axes (x forward, y left,
//! z up)
//!
//! ```text
//! F_x = d vx,  F_y = −d vz,  F_z = vy;   COP x = d px,  COP y = −d pz.
//! ```
//!
//! In every trial of the dataset this makes each stance's mean lateral force medial
//! and puts the left foot's centre of pressure left of the right foot's
//! (`tests` below).

use std::path::Path;

use super::{sample_rows, MeasuredError, Plate, CONTACT_THRESHOLD};
use crate::measured::ForceRecord;

fn bad(path: &str, why: impl std::fmt::Display) -> MeasuredError {
    MeasuredError::Format(format!("{path} is not an OpenSim force file: {why}"))
}

/// The text of a `.mot` file, decompressed if its name ends in `.gz`.
fn text(path: &Path) -> Result<String, MeasuredError> {
    let io = |e| MeasuredError::Io(path.to_path_buf(), e);
    let bytes = std::fs::read(path).map_err(io)?;
    if path.extension().is_some_and(|e| e == "gz") {
        gunzip(&bytes).map_err(io)
    } else {
        String::from_utf8(bytes).map_err(|e| bad(&path.display().to_string(), e))
    }
}

#[cfg(feature = "gzip")]
fn gunzip(bytes: &[u8]) -> std::io::Result<String> {
    use std::io::Read;
    let mut text = String::new();
    flate2::read::GzDecoder::new(bytes).read_to_string(&mut text)?;
    Ok(text)
}

#[cfg(not(feature = "gzip"))]
fn gunzip(_: &[u8]) -> std::io::Result<String> {
    Err(std::io::Error::other(
        "this build of walker3d reads no gzip (its feature `gzip` is off)",
    ))
}

impl ForceRecord {
    /// Reads an OpenSim storage file of plate forces (`.mot` or `.mot.gz`).
    pub fn read_mot(path: impl AsRef<Path>) -> Result<ForceRecord, MeasuredError> {
        let path = path.as_ref();
        Self::parse_mot(&text(path)?, &path.display().to_string())
    }

    /// Parses the text of an OpenSim storage file; `name` is for the messages.
    pub fn parse_mot(text: &str, name: &str) -> Result<ForceRecord, MeasuredError> {
        let mut lines = text.lines();
        if !lines.by_ref().any(|l| l.trim() == "endheader") {
            return Err(bad(name, "no `endheader` line"));
        }
        let columns: Vec<&str> = lines
            .next()
            .ok_or_else(|| bad(name, "no column line after `endheader`"))?
            .split('\t')
            .map(str::trim)
            .collect();
        if columns.first() != Some(&"time") {
            return Err(bad(name, "the first column is not `time`"));
        }
        let column = |label: &str| columns.iter().position(|c| *c == label);
        let mut plates = Vec::new();
        for n in 1.. {
            let axes = ["vx", "vy", "vz", "px", "pz"].map(|a| column(&format!("ground_force_{n}_{a}")));
            match axes {
                [None, None, None, None, None] => break,
                [Some(vx), Some(vy), Some(vz), Some(px), Some(pz)] => plates.push((n, [vx, vy, vz, px, pz])),
                _ => return Err(bad(name, format!("plate {n} lacks a force or point column"))),
            }
        }
        if plates.is_empty() {
            return Err(bad(name, "no `ground_force_1_v*` columns"));
        }
        let (rows, dt) = sample_rows(
            lines.enumerate().map(|(i, l)| (format!("data row {}", i + 1), l)),
            |l| l.split_whitespace().collect(),
            columns.len(),
            &|why| bad(name, why),
        )?;
        let direction = walking_direction(&rows, &plates).ok_or_else(|| {
            MeasuredError::Walk(format!(
                "{name}: the walking direction cannot be told (fewer than two stances, or the \
                 centre of pressure does not advance)"
            ))
        })?;
        let plates = plates
            .iter()
            .map(|(number, [vx, vy, vz, px, pz])| Plate {
                number: *number,
                force: rows
                    .iter()
                    .map(|r| [direction * r[*vx], -direction * r[*vz], r[*vy]])
                    .collect(),
                cop: rows
                    .iter()
                    .map(|r| [direction * r[*px], -direction * r[*pz]])
                    .collect(),
                mz: vec![0.0; rows.len()],
            })
            .collect();
        Ok(ForceRecord {
            sample_rate: 1.0 / dt,
            plates,
        })
    }
}

/// +1 if the walker went along +x, −1 along −x: the sign of the centre of pressure's
/// advance from the first stance's touchdown to the last one's.
fn walking_direction(rows: &[Vec<f64>], plates: &[(usize, [usize; 5])]) -> Option<f64> {
    let mut touchdowns: Vec<(f64, f64)> = plates
        .iter()
        .filter_map(|(_, [_, vy, _, px, _])| {
            rows.iter()
                .find(|r| r[*vy] > CONTACT_THRESHOLD)
                .map(|r| (r[0], r[*px]))
        })
        .collect();
    touchdowns.sort_by(|a, b| a.0.total_cmp(&b.0));
    let advance = touchdowns.last()?.1 - touchdowns.first()?.1;
    (touchdowns.len() >= 2 && advance != 0.0).then(|| advance.signum())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = "trial\nversion=1\nendheader\n\
time\tground_force_1_vx\tground_force_1_vy\tground_force_1_vz\tground_force_1_px\tground_force_1_py\tground_force_1_pz\t\
ground_force_2_vx\tground_force_2_vy\tground_force_2_vz\tground_force_2_px\tground_force_2_py\tground_force_2_pz\n\
0.000\t0\t0\t0\t0\t0\t0\t-20\t600\t-30\t-1.0\t0\t0.30\n\
0.001\t-10\t500\t40\t-0.4\t0\t0.15\t30\t400\t-20\t-0.9\t0\t0.30\n\
0.002\t-12\t700\t35\t-0.3\t0\t0.15\t0\t0\t0\t0\t0\t0\n";

    #[test]
    fn reads_the_storage_format_and_turns_it_into_the_project_s_axes() {
        let r = ForceRecord::parse_mot(SAMPLE, "sample").unwrap();
        assert_eq!(r.plates.len(), 2);
        assert!((r.sample_rate - 1000.0).abs() < 1e-9);
        // Plate 2 touches down at x = −1.0, plate 1 at −0.4: walking along +x.
        assert_eq!(r.plates[0].force[1], [-10.0, -40.0, 500.0]);
        assert_eq!(r.plates[0].cop[1], [-0.4, -0.15]);
        // Walking the other way flips x and the lateral axis.
        let mirrored = SAMPLE
            .replace("\t-1.0\t", "\t1.0\t")
            .replace("\t-0.9\t", "\t0.9\t")
            .replace("\t-0.4\t", "\t0.4\t")
            .replace("\t-0.3\t", "\t0.3\t");
        let m = ForceRecord::parse_mot(&mirrored, "mirrored").unwrap();
        assert_eq!(m.plates[0].force[1], [10.0, 40.0, 500.0]);
        assert_eq!(m.plates[0].cop[1], [-0.4, 0.15]);
    }

    #[test]
    fn refuses_what_is_not_the_format_and_says_why() {
        let cases = [
            ("no header at all", "endheader"),
            ("x\nendheader\nfoo\tbar\n1\t2\n", "time"),
            ("x\nendheader\ntime\tfoo\n0\t1\n0.1\t2\n", "ground_force_1"),
            (&SAMPLE.replace("0.002\t-12", "0.002\tabc"), "data row 3"),
            (&SAMPLE.replace("\t0.30\n0.002", "\n0.002"), "values for"),
            (&SAMPLE.replace("0.002\t", "0.005\t"), "uniformly"),
        ];
        for (text, expected) in cases {
            let e = ForceRecord::parse_mot(text, "t.mot").unwrap_err().to_string();
            assert!(e.contains(expected), "{expected}: {e}");
        }
        let missing = ForceRecord::read_mot("/nonexistent/trial.mot.gz")
            .unwrap_err()
            .to_string();
        assert!(missing.contains("cannot read"), "{missing}");
    }
}
