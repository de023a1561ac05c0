use nalgebra::Vector3;
use walker3d::{DeckInput, Params, Walker};
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let (az, fz) = (args[0], args[1]);
    let mut w = Walker::new(Params::default()).unwrap();
    let w2 = 2.0 * std::f64::consts::PI * fz;
    let mut hist = vec![];
    for i in 0..20000 {
        let t = i as f64 * 1e-3;
        let deck = DeckInput { displacement: Vector3::new(0.0, 0.0, az * (w2 * t).sin()), velocity: Vector3::new(0.0, 0.0, az * w2 * (w2 * t).cos()) };
        match w.advance(1e-3, &deck) {
            Err(e) => { println!("{e}"); break; }
            Ok(o) => if i % 20 == 0 { hist.push(format!("{:.3} n{} L{} R{} F {:+.3} {:+.3} {:+.3} com {:.3} {:.3} {:.3} v {:+.3} {:+.3} {:+.3} thL {:+.3} thR {:+.3} lL {:.3} lR {:.3}", o.time, o.step_count, o.left.contact as u8, o.right.contact as u8, o.grf_bw.x, o.grf_bw.y, o.grf_bw.z, o.com.x, o.com.y, o.com.z, o.com_velocity.x, o.com_velocity.y, o.com_velocity.z, o.left.theta, o.right.theta, o.left.length, o.right.length)); }
        }
    }
    for h in hist.iter().rev().take(60).rev() { println!("{h}"); }
}
