//! The figures' colours: a perceptual map for the heat maps, distinct ones for curves.

use plotters::style::RGBColor;

/// A colour of the perceptual map (viridis, five anchors) at `s` in [0, 1].
pub(super) fn viridis(s: f64) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    interpolate(&ANCHORS, s)
}

/// A colour for the i-th of n curves: plasma from dark blue to orange (its pale end left
/// out, which a white page would hide).
pub(super) fn curve_colour(i: usize, n: usize) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 5] = [
        (13, 8, 135),
        (126, 3, 168),
        (204, 71, 120),
        (248, 149, 64),
        (240, 249, 33),
    ];
    let s = if n < 2 { 0.0 } else { i as f64 / (n - 1) as f64 };
    interpolate(&ANCHORS, 0.8 * s)
}

fn interpolate(anchors: &[(u8, u8, u8)], s: f64) -> RGBColor {
    let t = s.clamp(0.0, 1.0) * (anchors.len() - 1) as f64;
    let i = (t.floor() as usize).min(anchors.len() - 2);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (a as f64 * (1.0 - f) + b as f64 * f).round() as u8;
    let (a, b) = (anchors[i], anchors[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}
