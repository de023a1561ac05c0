use nalgebra::{Vector2, Vector3};
use walker3d::dynamics::Constants;
use walker3d::gait::Control;
use walker3d::integrate::Settings;
use walker3d::orbit::{solve, Apex, OrbitSpec};
use walker3d::Params;

fn main() {
    let p = Params::default();
    let k = Constants::new(&p);
    let s = Settings { rtol: 1e-12, atol: 1e-13 };
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let apex = Apex { d: Vector3::new(args[0], args[1], args[2]), w: Vector2::new(args[3], args[4]) };
    let c = Control { alpha: p.alpha0, step_offset: args[6], push_rate: args[5] };
    let spec = OrbitSpec { lateral_ratio: args[7], alpha: p.alpha0, f_step: args[8], push_enabled: true };
    let t = std::time::Instant::now();
    let o = solve(&k, &spec, (&apex, &c), &s, 1e-10);
    println!("{:#?} {:?}", o, t.elapsed());
}
