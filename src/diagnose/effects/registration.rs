//! A systematic offset of the registration points: every steady arm holding the wire `R` above (positive) the
//! line its span's droppers would give it (installation, steady-arm geometry): a span-periodic pattern at the
//! supports only. Fitted with the pre-sag on the points' heights less each pattern's mean. Claimed when
//! `|R|`'s interval clears `min_m`.

use super::super::points::PointHeights;
use super::Param;

/// 1 at the supports, 0 at the droppers.
pub fn regressor(points: &PointHeights) -> Vec<f64> {
    points.position.iter().map(|&p| if p == 0 { 1.0 } else { 0.0 }).collect()
}

pub fn params(coef: f64, se: f64) -> Vec<Param> {
    vec![Param::new("offset", coef, (coef - 1.96 * se, coef + 1.96 * se), "m")]
}

pub fn matters(params: &[Param], min_m: f64) -> bool {
    params[0].lo > min_m || params[0].hi < -min_m
}
