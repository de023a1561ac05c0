//! The paper's leg coordinates: 2D angle θ (leg from the plumb line, positive with
//! the CoM ahead of the foot) and 3D angle φ (the leg's ground projection from the
//! forward direction, |φ| < π/2), d = l (sin θ cos φ, sin θ sin φ, cos θ).
//!
//! The chart is singular where d_x = 0 with d_y ≠ 0: there φ jumps by π and θ
//! changes sign as the CoM passes beside the foot. These are outputs and inputs of
//! the interface only; the dynamics never use them.

use nalgebra::Vector3;

/// (θ, φ) of a leg vector d = r − C in the walker's frame.
pub fn leg_angles(d: &Vector3<f64>) -> (f64, f64) {
    let horizontal = (d.x * d.x + d.y * d.y).sqrt();
    if horizontal == 0.0 {
        return (0.0, 0.0);
    }
    let phi = if d.x == 0.0 {
        std::f64::consts::FRAC_PI_2.copysign(d.y)
    } else {
        (d.y / d.x).atan()
    };
    // A leg in contact points up from its foot (d_z > 0): atan suffices.
    let theta = if d.z > 0.0 {
        (horizontal / d.z).atan()
    } else {
        horizontal.atan2(d.z)
    };
    (if d.x < 0.0 { -theta } else { theta }, phi)
}

/// (θ̇, φ̇) of a leg from its vector d and its rate ḋ.
pub fn leg_angle_rates(d: &Vector3<f64>, d_dot: &Vector3<f64>) -> (f64, f64) {
    let rho2 = d.x * d.x + d.y * d.y;
    if rho2 == 0.0 {
        return (0.0, 0.0);
    }
    let rho = rho2.sqrt();
    let phi_dot = (d.x * d_dot.y - d.y * d_dot.x) / rho2;
    let rho_dot = (d.x * d_dot.x + d.y * d_dot.y) / rho;
    let theta_dot = (d.z * rho_dot - rho * d_dot.z) / (rho2 + d.z * d.z);
    (if d.x < 0.0 { -theta_dot } else { theta_dot }, phi_dot)
}

/// The leg vector and its rate from the paper's coordinates: length l, angles θ, φ,
/// their rates, and the length rate l̇.
pub fn leg_from_angles(
    l: f64,
    theta: f64,
    phi: f64,
    l_dot: f64,
    theta_dot: f64,
    phi_dot: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    let u = Vector3::new(st * cp, st * sp, ct);
    let e_theta = Vector3::new(ct * cp, ct * sp, -st);
    let e_phi = Vector3::new(-sp, cp, 0.0);
    (
        u * l,
        u * l_dot + e_theta * (l * theta_dot) + e_phi * (l * st * phi_dot),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_invert_the_chart_away_from_its_singularity() {
        for &(theta, phi) in &[(0.3, 0.2), (-0.25, -1.1), (0.04, 1.5), (-0.02, 0.7)] {
            let (d, d_dot) = leg_from_angles(0.77, theta, phi, 0.1, 0.8, -3.0);
            let (t, p) = leg_angles(&d);
            assert!((t - theta).abs() < 1e-14 && (p - phi).abs() < 1e-14, "{t} {p}");
            let (td, pd) = leg_angle_rates(&d, &d_dot);
            assert!((td - 0.8).abs() < 1e-12 && (pd + 3.0).abs() < 1e-12, "{td} {pd}");
        }
    }
}
