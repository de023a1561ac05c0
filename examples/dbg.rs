use walker3d::{DeckInput, Params, Walker, Tolerances, Placement};
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let tol = Tolerances { rtol: args[0], atol: args[1], ..Default::default() };
    let mut w = Walker::with(Params{ f_step: 1.7, ..Params::default()}, Placement::default(), tol).unwrap();
    let s = w.gait().feedback.as_ref().unwrap().s_star;
    let mut last = w.last_apex().time - 1.0;
    let mut n = 0;
    for _ in 0..400 {
        w.advance(0.05, &DeckInput::default()).unwrap();
        let a = *w.last_apex();
        if a.time != last { last = a.time; n += 1; if n % 4 == 0 { let f = a.feedback_state(); println!("{:.4} {:?} {}", a.time, a.stance, (0..6).map(|i| format!("{:.2e}", f[i]-s[i])).collect::<Vec<_>>().join(" ")); } }
    }
}
