//! The apex angles θ0 and φ0 from the lateral offset they give: only the product
//! sin θ0 sin φ0 moves the gait (docs/model.md §7), so the laws give the offset and
//! the angles follow from it.

use crate::calibrate::bounds;

/// The fits' θ0 (`Params::default`'s), kept where it gives the lateral offset.
pub(super) const THETA0: f64 = 0.04;

/// θ0 and φ0 that give the apex lateral offset `d` (m) at apex leg length `l`: θ0 at
/// `theta0` (the fits hold it at 0.04 rad) and φ0 = asin(d / (l sin θ0)) within φ0's
/// fit bounds; where that asks more than φ0's upper bound, φ0 at the bound and
/// θ0 = asin(d / (l sin φ0)) instead (only the product sin θ0 sin φ0 moves the gait:
/// docs/model.md §7).
pub fn lateral_angles(d: f64, l: f64, theta0: f64) -> (f64, f64) {
    let [lo, hi] = bounds("phi0").expect("phi0 is fitted");
    let ratio = d / l;
    if ratio > theta0.sin() * hi.sin() {
        ((ratio / hi.sin()).clamp(-1.0, 1.0).asin(), hi)
    } else {
        (
            theta0,
            (ratio / theta0.sin()).clamp(-1.0, 1.0).asin().clamp(lo, hi),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lateral_angles_give_back_the_lateral_offset() {
        let l = 0.78;
        let (theta0, phi0) = lateral_angles(0.02, l, 0.04);
        assert_eq!(theta0, 0.04, "the fits' theta0 where phi0 can give the offset");
        assert!((l * theta0.sin() * phi0.sin() - 0.02).abs() < 1e-15);
        // More than θ0 = 0.04 can give (l sin 0.04 sin 1.5 = 0.0311 m): φ0 at its bound
        // and θ0 raised.
        let (theta0, phi0) = lateral_angles(0.035, l, 0.04);
        assert_eq!(phi0, 1.5);
        assert!(
            theta0 > 0.04 && (l * theta0.sin() * phi0.sin() - 0.035).abs() < 1e-15,
            "{theta0}"
        );
    }
}
