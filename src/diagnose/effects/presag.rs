//! A deterministic, span-periodic profile of the dropper points that the power-law PSD cannot carry: a
//! pre-sag, the dropper points lower towards mid-span along the parabola `-4 P u (1 - u)` (`u` the position in
//! the span, `P` the mid-span pre-sag, positive down), as designs give it (0 to about a thousandth of the
//! span). Fitted on the points' heights less each pattern's mean. Claimed when `|P|`'s interval clears
//! `min_m`.

use super::super::points::PointHeights;
use super::Param;

/// The profile per unit pre-sag at every point (m per m).
pub fn regressor(points: &PointHeights) -> Vec<f64> {
    points.in_span.iter().map(|&u| -4.0 * u * (1.0 - u)).collect()
}

pub fn params(coef: f64, se: f64) -> Vec<Param> {
    vec![Param::new("mid_span_presag", coef, (coef - 1.96 * se, coef + 1.96 * se), "m")]
}

pub fn matters(params: &[Param], min_m: f64) -> bool {
    params[0].lo > min_m || params[0].hi < -min_m
}
