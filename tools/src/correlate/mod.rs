//! `walker3d correlate`: Pearson correlations between the quantities of the fitted
//! trials (the source paper's Figures 11 and 12), read from the `fits.json` that
//! `walker3d fit` writes.
//!
//! For each pair of quantities, Pearson's r and its p-value (`statistics`), over the
//! fits that have both.
//!
//! The paper's ten quantities are the walking speed, step frequency and step length,
//! k, ζ, α0, the initial 2D and 3D angles θ0, φ0 and angular velocities θ̇0, φ̇0. θ0
//! and φ0 enter this model only through sin θ0 sin φ0 (docs/model.md §7; the fits hold
//! θ0 at 0.04 rad and fit φ0), so the one identifiable lateral quantity, the apex
//! lateral offset l sin θ0 sin φ0 (`gait.lateral_offset`), stands in for the two
//! angles: nine quantities by default ([`DEFAULT_QUANTITIES`]; every name in
//! [`QUANTITIES`]).
//!
//! The parts: `quantities` (what can be correlated and where a fit holds it), `table`
//! (the fits' values), `statistics`, `report` (the printed matrices, the paper's values
//! beside ours and correlations.csv), `heatmap` and `scatter_matrix` (the figures).

use std::path::PathBuf;

mod heatmap;
mod quantities;
mod report;
mod scatter_matrix;
mod statistics;
mod table;

pub use quantities::{quantity_named, Quantity, DEFAULT_QUANTITIES, QUANTITIES};
pub use statistics::{p_value, pearson, Pearson, Undefined};
pub use table::{read_table, Table};

use heatmap::plot_heatmap;
use report::{csv_text, print_matrices, print_paper};
use scatter_matrix::plot_scatter_matrix;

const CITATION: &str =
    "Data: Schreiber & Moissenet (2019), Scientific Data 6: 111, doi:10.1038/s41597-019-0124-4, CC-BY-4.0; \
     BMClab walk1 (Marcos Duarte, UFABC), CC-BY-4.0.";

fn quantity_parser() -> clap::builder::PossibleValuesParser {
    clap::builder::PossibleValuesParser::new(
        QUANTITIES
            .iter()
            .map(|q| clap::builder::PossibleValue::new(q.name).help(q.description)),
    )
}

/// Options of `walker3d correlate`.
#[derive(clap::Args, Debug)]
pub struct CorrelateOptions {
    /// The fits, as `walker3d fit` writes them.
    #[arg(long, default_value = "target/fit/fits.json")]
    pub fits: PathBuf,
    /// The quantities to correlate, comma-separated (the default: the paper's ten, with
    /// the identifiable lateral_offset for its theta0 and phi0).
    #[arg(long, value_delimiter = ',', value_parser = quantity_parser(),
          default_values_t = DEFAULT_QUANTITIES.map(String::from))]
    pub quantities: Vec<String>,
    /// Folder for correlations.csv, heatmap.png and scatter_matrix.png.
    #[arg(long, default_value = "target/correlate")]
    pub out: PathBuf,
}

/// Runs `walker3d correlate`.
pub fn run(o: &CorrelateOptions) -> Result<(), Box<dyn std::error::Error>> {
    let origin = o.fits.display().to_string();
    let text = std::fs::read_to_string(&o.fits)
        .map_err(|e| format!("cannot read {origin} ({e}): make it with `walker3d fit`"))?;
    let table = read_table(&text, &origin, &o.quantities)?;
    let matrix = table.correlations();
    report::print_notes(&table, &matrix, &origin);
    std::fs::create_dir_all(&o.out)?;
    let csv = o.out.join("correlations.csv");
    std::fs::write(&csv, csv_text(&table, &matrix))?;
    print_matrices(&table, &matrix);
    print_paper(&table, &matrix);
    let heat = o.out.join("heatmap.png");
    let scatter = o.out.join("scatter_matrix.png");
    let caption = format!("{} fitted trials. {CITATION}", table.trials.len());
    plot_heatmap(&heat, &table.quantities, &matrix, &caption)?;
    plot_scatter_matrix(&scatter, &table, &matrix, &caption)?;
    println!(
        "wrote {}, {} and {}",
        csv.display(),
        heat.display(),
        scatter.display()
    );
    println!("{CITATION}");
    Ok(())
}
