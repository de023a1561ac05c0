use walker3d::{DeckInput, Params, Walker};

fn main() {
    let mut p = Params::default();
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    if !args.is_empty() { p.f_step = args[0]; }
    let t = std::time::Instant::now();
    let mut w = match Walker::new(p) { Ok(w) => w, Err(e) => { println!("{e}"); return; } };
    let g = w.gait().clone();
    println!("solve {:?}", t.elapsed());
    println!("speed {:.4} step {:.4} width {:.4} T {:.5} DS {:.4}", g.speed, g.step_length, g.step_width, g.orbit.half_cycle.period, g.orbit.half_cycle.double_support);
    println!("apex l {:.5} theta {:.5} phi {:.5} thetadot {:.5} phidot {:.5}", g.apex_length, g.theta0, g.phi0, g.theta_dot0, g.phi_dot0);
    println!("control {:?}", g.orbit.control);
    if let Some(f) = &g.feedback {
        println!("open {:?}", f.open_loop.iter().map(|z| (z.re, z.im)).collect::<Vec<_>>());
        println!("closed {:?}", f.closed_loop.iter().map(|z| (z.re, z.im)).collect::<Vec<_>>());
    }
    let deck = DeckInput::default();
    let mut maxf = [0.0f64; 3]; let mut minf = [0.0f64;3];
    let t = std::time::Instant::now();
    let mut steps_prev = 0;
    for i in 0..10000 {
        let o = match w.advance(1e-3, &deck) { Ok(o) => o, Err(e) => { println!("err at {i}: {e}"); break; } };
        if i > 2000 { for a in 0..3 { maxf[a] = maxf[a].max(o.right.grf[a] / p.weight()); minf[a] = minf[a].min(o.right.grf[a]/p.weight()); } }
        if o.step_count != steps_prev && o.step_count % 20 == 0 { println!("t {:.3} steps {} com {:.4?} v {:.4?} E {:.6}", o.time, o.step_count, o.com.as_slice(), o.com_velocity.as_slice(), o.energy); }
        steps_prev = o.step_count;
    }
    println!("10 s in {:?}", t.elapsed());
    let mut w2 = Walker::new(p).unwrap();
    let mut i = 0;
    w2.run(2.0, 0.02, &mut |o| { i += 1; println!("{:.3} n{} L {} {:.3?} R {} {:.3?} tot {:.3?} th {:.3} {:.3}", o.time, o.step_count, o.left.contact as u8, (o.left.grf/p.weight()).as_slice(), o.right.contact as u8, (o.right.grf/p.weight()).as_slice(), o.grf_bw.as_slice(), o.right.theta, o.right.phi); }).unwrap();
    println!("right foot max {maxf:.4?} min {minf:.4?}");
}
#[allow(dead_code)]
fn unused() {}
