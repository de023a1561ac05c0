use differential_equations::interpolate::Interpolation;
use differential_equations::methods::{DormandPrince, ExplicitRungeKutta, Ordinary};
use differential_equations::ode::{OrdinaryNumericalMethod, ODE};
struct Osc;
impl ODE<f64, [f64; 2]> for Osc {
    fn diff(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) { dy[0] = y[1]; dy[1] = -250.0 * y[0]; }
}
fn main() {
    let w = 250f64.sqrt();
    for rtol in [1e-8, 1e-10, 1e-12] {
        let mut s: ExplicitRungeKutta<Ordinary, DormandPrince, f64, [f64; 2], 8, 12, 16> = ExplicitRungeKutta::dop853().rtol(rtol).atol(rtol * 1e-2).h0(1e-3);
        s.init(&Osc, 0.0, 10.0, &[1.0, 0.0]).unwrap();
        let mut worst_end = 0.0f64; let mut worst_mid = 0.0f64;
        for _ in 0..200 {
            let t0 = s.t();
            s.step(&Osc).unwrap();
            let t1 = s.t();
            if t1 == t0 { continue; }
            worst_end = worst_end.max((s.y()[0] - (w * t1).cos()).abs());
            for f in [0.25, 0.5, 0.75] {
                let t = t0 + f * (t1 - t0);
                let y = s.interpolate(t).unwrap();
                worst_mid = worst_mid.max((y[0] - (w * t).cos()).abs());
            }
        }
        println!("rtol {rtol:e}: end err {worst_end:.2e}, dense err {worst_mid:.2e}, h {:.2e}", s.h());
    }
}
