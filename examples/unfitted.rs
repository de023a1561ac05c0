//! The default walker, unfitted, against every trial of Schreiber & Moissenet (2019)
//! (Scientific Data 6: 111, CC-BY-4.0) at the trial's body mass and step frequency:
//! the RMSE per axis (BW) with and without the first 50 ms of each stance, and the
//! CPU time of one evaluation (gait solve and stance): `cargo run --release --example
//! unfitted`. The baseline the calibration starts from.

use std::time::Instant;

use walker3d::measured::data_dir::{data_dir, schreiber_dir};
use walker3d::measured::fit::trial_errors;
use walker3d::measured::schreiber::read_dataset;
use walker3d::Params;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("trial           f_step Hz   RMSE x / y / z (BW)      after 50 ms x / y / z    evaluation ms");
    for t in read_dataset(&schreiber_dir(&data_dir(None)?))? {
        let clock = Instant::now();
        let result = trial_errors(&Params::default(), &t);
        let ms = clock.elapsed().as_secs_f64() * 1e3;
        match result {
            Ok(e) => println!(
                "{:<15} {:>9.3}   {:.3} / {:.3} / {:.3}    {:.3} / {:.3} / {:.3}    {ms:.1}",
                t.name,
                t.step_frequency(),
                e.whole[0],
                e.whole[1],
                e.whole[2],
                e.after_transient[0],
                e.after_transient[1],
                e.after_transient[2]
            ),
            Err(e) => println!(
                "{:<15} {:>9.3}   no gait ({e})  {ms:.1}",
                t.name,
                t.step_frequency()
            ),
        }
    }
    Ok(())
}
