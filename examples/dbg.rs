use nalgebra::Vector3;
use walker3d::{DeckInput, Params, Walker};
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let (ay, fy, az, fz) = (args[0], args[1], args[2], args[3]);
    let mut w = Walker::new(Params::default()).unwrap();
    let (w1, w2) = (2.0 * std::f64::consts::PI * fy, 2.0 * std::f64::consts::PI * fz);
    let s = w.gait().feedback.as_ref().unwrap().s_star;
    let mut last = 0.0;
    for i in 0..20000 {
        let t = i as f64 * 1e-3;
        let deck = DeckInput {
            displacement: Vector3::new(0.0, ay * (w1 * t).sin(), az * (w2 * t).sin()),
            velocity: Vector3::new(0.0, ay * w1 * (w1 * t).cos(), az * w2 * (w2 * t).cos()),
        };
        if let Err(e) = w.advance(1e-3, &deck) { println!("{e}"); break; }
        let a = *w.last_apex();
        if a.time != last { last = a.time; let f = a.feedback_state(); println!("{:.3} {}", a.time, (0..6).map(|i| format!("{:+.2e}", f[i]-s[i])).collect::<Vec<_>>().join(" ")); }
    }
}
