//! Lists the trials of Schreiber & Moissenet (2019) as the fits will see them: body
//! mass, leg length, speed, step frequency from the heel strikes, each stance's time
//! and vertical peak: `cargo run --release --example trials`.

use walker3d::measured::data_dir::{data_dir, schreiber_dir};
use walker3d::measured::schreiber::read_dataset;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("trial           mass kg  leg m  speed m/s  f_step Hz  stance s (first, second)  peak BW (first, second)");
    for t in read_dataset(&schreiber_dir(&data_dir(None)?))? {
        let weight = t.body_weight(9.81);
        let per_stance: Vec<(f64, f64)> = t
            .stances
            .iter()
            .map(|s| {
                let force = &t.record.plate(s.plate).expect("the stance's plate").force[s.first..=s.last];
                let peak = force.iter().map(|f| f[2]).fold(0.0, f64::max) / weight;
                ((s.last - s.first) as f64 / t.record.sample_rate, peak)
            })
            .collect();
        println!(
            "{:<15} {:>7.1} {:>6.3} {:>10.3} {:>10.3}  {:.3}, {:.3}              {:.3}, {:.3}",
            t.name,
            t.subject.mass,
            t.subject.leg_length,
            t.speed,
            t.step_frequency(),
            per_stance[0].0,
            per_stance[1].0,
            per_stance[0].1,
            per_stance[1].1
        );
    }
    println!("Data: Schreiber & Moissenet (2019), Scientific Data 6: 111, doi:10.1038/s41597-019-0124-4, CC-BY-4.0.");
    Ok(())
}
