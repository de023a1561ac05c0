//! What `walker3d population` reports: population.json, and population.md (printed
//! too) with its tables of spreads, regressions, the typical pedestrian, the group's
//! fitness and the loads.

use serde::Serialize;

use super::joint::{JointFit, JointSearch, UNIDENTIFIED};
use super::lateral::THETA0;
use super::loads::LoadRow;
use super::preset::{Laws, Preset};
use super::quantities::{Regression, SpreadRow};
use super::statistics::Line;

/// What `walker3d population` writes to population.json.
#[derive(Serialize)]
pub(super) struct Report<'a> {
    pub fits: String,
    pub trials: usize,
    pub group: &'a str,
    pub group_trials: Vec<String>,
    pub spread_all: Vec<SpreadRow>,
    pub spread_group: Vec<SpreadRow>,
    pub regressions: &'a [Regression],
    pub laws: Laws,
    pub joint: Option<&'a JointFit>,
    pub joint_search: Option<JointSearch>,
    pub presets: &'a [Preset],
    pub group_fitness: Vec<(&'static str, f64, Option<f64>)>,
    pub loads: &'a [LoadRow],
}

/// What the text says beyond population.json: which of the typical pedestrian's
/// conditions the command line gave, and how many trials the comparisons are over.
pub(super) struct Context {
    pub mass_given: bool,
    pub f_step_given: bool,
    /// Members of the joint fit.
    pub members: usize,
    /// The group's trials with a measured load.
    pub measured_loads: usize,
}

/// population.md.
pub(super) fn markdown(r: &Report, c: &Context) -> String {
    let mut md = String::new();
    md += &spread_table(
        &format!("The spread over the {} fits of {}", r.trials, r.fits),
        &r.spread_all,
    );
    md += "\n";
    md += &spread_table(
        &format!("The spread over the {} `{}` fits", r.group_trials.len(), r.group),
        &r.spread_group,
    );
    md += &format!(
        "\nLeast-squares regressions over the {} fits (p: two-sided, slope 0)\n\n",
        r.trials
    );
    md += &regression_table(r.regressions);
    md += &preset_table(r, c);
    md += &fitness_table(&r.group_fitness, c.members, r.group);
    md += &format!(
        "\nLoads: the {} measured `{}` trials against the typical pedestrian and the paper's default walker\n\n",
        c.measured_loads, r.group
    );
    md += &load_table(r.loads, r.presets, &format!("`{}`", r.group));
    md
}

/// Where the typical pedestrian's parameter `name` comes from.
fn source_of(name: &str, r: &Report, c: &Context) -> String {
    match name {
        "m" => if c.mass_given {
            "--mass"
        } else {
            "the fits' median mass"
        }
        .to_string(),
        "f_step" => if c.f_step_given {
            "--f-step"
        } else {
            "the group's median step frequency"
        }
        .to_string(),
        "k" => format!("m ({}) N/m, the regression of k/m on f", affine(&r.laws.k_per_kg)),
        "zeta" => "the fits' median".to_string(),
        "phi0" | "theta0" => format!(
            "the lateral offset {} m (its regression on f) at the solved apex length{}",
            affine(&r.laws.lateral_offset),
            if name == "theta0" {
                format!(": the fits' {THETA0} unless phi0 is at its bound 1.5")
            } else {
                String::new()
            }
        ),
        n if UNIDENTIFIED.contains(&n) => match &r.joint {
            Some(_) => format!("the joint fit over the `{}` trials", r.group),
            None => format!("the best-fitting `{}` trial (--no-joint)", r.group),
        },
        _ => "the paper's default".to_string(),
    }
}

/// The typical pedestrians' parameters, where each comes from, and their gaits.
fn preset_table(r: &Report, c: &Context) -> String {
    let presets = r.presets;
    let names: String = presets.iter().map(|p| format!(" {} |", p.name)).collect();
    let mut md = format!(
        "\nThe typical pedestrian at {} kg\n\n| parameter |{names} from |\n|---|{}---|\n",
        presets[0].params.m,
        "---|".repeat(presets.len())
    );
    for (i, (name, _)) in presets[0].parameters.iter().enumerate() {
        let values: String = presets
            .iter()
            .map(|p| format!(" {} |", p.parameters[i].1))
            .collect();
        md += &format!("| {name} |{values} {} |\n", source_of(name, r, c));
    }
    for (what, of) in [
        (
            "speed (m/s)",
            (|p: &Preset| format!("{:.3}", p.speed)) as fn(&Preset) -> String,
        ),
        ("step length (m)", |p| format!("{:.3}", p.step_length)),
        ("step width (m)", |p| format!("{:.3}", p.step_width)),
        ("lateral offset (m)", |p| format!("{:.4}", p.lateral_offset)),
    ] {
        let values: String = presets.iter().map(|p| format!(" {} |", of(p))).collect();
        md += &format!("| its gait: {what} |{values} the periodic solve |\n");
    }
    md
}

/// The group's mean fitness under each way of choosing the parameters (nothing without
/// a joint fit's members).
fn fitness_table(rows: &[(&'static str, f64, Option<f64>)], members: usize, group: &str) -> String {
    if rows.is_empty() {
        return String::new();
    }
    let mut md = format!(
        "\nMean fitness over the {members} `{group}` trials (BW), and the mean model / measured step length\n\n| parameters | mean fitness | step length ratio |\n|---|---|---|\n"
    );
    for (what, value, ratio) in rows {
        md += &format!(
            "| {what} | {value:.4} | {} |\n",
            ratio.map_or("-".into(), |r| format!("{r:.3}"))
        );
    }
    md
}

/// A number for a table: four significant digits, plainly.
fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

/// A line as "a + b f" (or "a − b f").
fn affine(l: &Line) -> String {
    let sign = if l.slope < 0.0 { '−' } else { '+' };
    format!("{} {sign} {} f", num(l.intercept), num(l.slope.abs()))
}

pub(super) fn p_text(p: f64) -> String {
    if p >= 1e-3 {
        format!("{p:.3}")
    } else {
        format!("{p:.1e}")
    }
}

fn spread_table(title: &str, rows: &[SpreadRow]) -> String {
    let mut out = format!("{title}\n\n| quantity | unit | n | min | q1 | median | q3 | max |\n|---|---|---|---|---|---|---|---|\n");
    for (name, unit, s) in rows {
        match s {
            Some(s) => {
                out += &format!(
                    "| {name} | {unit} | {} | {} | {} | {} | {} | {} |\n",
                    s.n,
                    num(s.min),
                    num(s.q1),
                    num(s.median),
                    num(s.q3),
                    num(s.max)
                )
            }
            None => out += &format!("| {name} | {unit} | 0 | | | | | |\n"),
        }
    }
    out
}

fn regression_table(regressions: &[Regression]) -> String {
    let mut out = String::from(
        "| y on x | n | slope ± SE | intercept ± SE | r² | p | residual SD | within-subject slope ± SE (p, subjects) |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in regressions {
        let l = &r.line;
        let within = r.within.map_or("-".into(), |w| {
            format!(
                "{} ± {} ({}, {})",
                num(w.slope),
                num(w.slope_se),
                p_text(w.p),
                w.subjects
            )
        });
        out += &format!(
            "| {} ({}) on {} ({}) | {} | {} ± {} | {} ± {} | {:.3} | {} | {} | {within} |\n",
            r.y,
            r.y_unit,
            r.x,
            r.x_unit,
            l.n,
            num(l.slope),
            num(l.slope_se),
            num(l.intercept),
            num(l.intercept_se),
            l.r2,
            p_text(l.p),
            num(l.residual_sd)
        );
    }
    out
}

fn load_table(rows: &[LoadRow], presets: &[Preset], group: &str) -> String {
    let names: String = presets.iter().map(|p| format!(" {} |", p.name)).collect();
    let mut out = format!(
        "| quantity | measured {group}: median (q1–q3) |{names} paper's default walker (80 kg, 1.8 Hz) |\n|---|---|{}---|\n",
        "---|".repeat(presets.len())
    );
    for r in rows {
        let unit = if r.unit.is_empty() {
            String::new()
        } else {
            format!(" ({})", r.unit)
        };
        let measured = r.measured.map_or("-".into(), |s| {
            format!("{} ({}–{})", num(s.median), num(s.q1), num(s.q3))
        });
        let values: String = r.presets.iter().map(|v| format!(" {} |", num(*v))).collect();
        out += &format!(
            "| {}{unit} | {measured} |{values} {} |\n",
            r.quantity,
            r.paper_default.map_or("-".into(), num)
        );
    }
    out
}
