//! The sweep as text: sweep.csv (every metric) and the printed table (the main ones).

use super::evaluation::Point;
use super::grid::{Axis, Grid};
use super::metrics::{Metric, METRICS};

/// The sweep as CSV: the swept values, every metric, and the error of a point without
/// a gait (empty where the model walks).
pub fn csv(grid: &Grid, points: &[Point]) -> String {
    let mut header = vec![grid.x.label()];
    header.extend(grid.y.as_ref().map(Axis::label));
    header.extend(METRICS.iter().map(Metric::label));
    header.push("error".into());
    let mut text = header.iter().map(|h| quoted(h)).collect::<Vec<_>>().join(",") + "\n";
    for p in points {
        let mut row = vec![format!("{}", p.x)];
        row.extend(p.y.map(|y| format!("{y}")));
        match &p.result {
            Ok(o) => {
                row.extend(METRICS.iter().map(|m| format!("{}", (m.value)(o))));
                row.push(String::new());
            }
            Err(e) => {
                row.extend(METRICS.iter().map(|_| String::new()));
                row.push(quoted(e));
            }
        }
        text += &(row.join(",") + "\n");
    }
    text
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn quoted(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The printed table: the swept values and the main metrics, or the error.
pub fn table(grid: &Grid, points: &[Point]) -> String {
    let mut text = format!("{:>14}", grid.x.label());
    if let Some(y) = &grid.y {
        text += &format!(" {:>14}", y.label());
    }
    text +=
        "  speed  stance   peaks 1 / 2 BW  valley  brake / push BW  lat peak  DLF z f / 2f / 3f  DLF y f/2\n";
    for p in points {
        text += &format!("{:>14}", shown(p.x));
        if let Some(y) = p.y {
            text += &format!(" {:>14}", shown(y));
        }
        match &p.result {
            Ok(o) => {
                let (l, f) = (&o.load.left, &o.load);
                text += &format!(
                    "  {:5.3}  {:6.3}   {:5.3} / {:5.3}   {:6.3}  {:6.3} / {:5.3}    {:6.4}  {:5.3} / {:5.3} / {:5.3}   {:6.4}\n",
                    o.speed,
                    l.duration,
                    l.vertical_peaks.0,
                    l.vertical_peaks.1,
                    l.valley,
                    l.braking,
                    l.propulsion,
                    l.lateral_peak,
                    f.dlf_vertical[0],
                    f.dlf_vertical[1],
                    f.dlf_vertical[2],
                    f.dlf_lateral[0]
                );
            }
            Err(e) => text += &format!("  no gait: {e}\n"),
        }
    }
    text
}

/// A swept value as a table shows it: without trailing float noise (nor a sign on 0).
pub(super) fn shown(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_with_commas_are_quoted() {
        assert_eq!(quoted("a, \"b\""), "\"a, \"\"b\"\"\"");
        assert_eq!(quoted("plain"), "plain");
    }
}
