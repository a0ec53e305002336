//! A mass clamped to the contact wire (a section insulator, a feeder or connector clamp): a point load `M g`
//! between held points, which bends the wire down in a `V` by `M g a b / (H L)` at the load. Candidates are
//! the places where that shape matches the residual best, interval by interval (a matched filter over the
//! whole interval: a kink filter over a metre or two is far too noisy at a dropper's scale); each is placed
//! where the fit is best and fitted for `M`. Claimed when `M`'s lower bound is over a kilogram.

use super::super::geometry::{mass_regressor, Geometry};
use super::super::select::{Site, Term};
use super::super::wire::green;
use super::{Kind, Param};

/// Nothing closer than this to a held point is a mass (there it is a dropper's force), m.
pub const CLEAR_OF_POINTS_M: f64 = 0.75;

/// Candidate places for masses: the places, on a quarter-metre grid between the knots (clear of them by
/// [`CLEAR_OF_POINTS_M`]), where a mass's shape matches the residual best, with a t statistic over `min_t`
/// (`noise_m` the residual's noise). The shape is cleared of what the neighbouring held heights can take, by
/// a local fit over the four knots around its interval (the full projection is done once a candidate is
/// fitted).
pub fn terms(g: &Geometry, residual: &[f64], noise_m: f64, min_t: f64) -> Vec<Term> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for j in 0..g.knots.len().saturating_sub(1) {
        let (a, b) = (g.knots[j], g.knots[j + 1]);
        let samples = g.trace.between(a, b);
        let mut best: Option<(f64, f64)> = None;
        let mut x = a + CLEAR_OF_POINTS_M;
        while x < b - CLEAR_OF_POINTS_M {
            let (mut gr, mut gg, mut g1, mut g2, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for i in samples.clone() {
                let r = residual[i];
                if !r.is_finite() {
                    continue;
                }
                let xi = g.trace.x(i);
                let shape = -crate::catenary::design::GRAVITY * green(a, b, x, xi) / g.tension;
                let t = (xi - a) / (b - a);
                gr += shape * r;
                gg += shape * shape;
                // Its projection on the interval's two hat functions (linear pieces).
                g1 += shape * (1.0 - t);
                g2 += shape * t;
                n += 1.0;
            }
            if n >= 4.0 {
                // Gram matrix of the hats over the interval ~ n [1/3 1/6; 1/6 1/3].
                let (p11, p12) = (n / 3.0, n / 6.0);
                let det = p11 * p11 - p12 * p12;
                let projected = gg - (p11 * (g1 * g1 + g2 * g2) - 2.0 * p12 * g1 * g2) / det;
                if projected > 0.0 {
                    let t = gr / (noise_m * projected.sqrt());
                    if best.is_none_or(|(_, bt)| t > bt) {
                        best = Some((x, t));
                    }
                }
            }
            x += 0.25;
        }
        if let Some((x, t)) = best.filter(|&(_, t)| t > min_t) {
            out.push((x, t));
        }
    }
    out.into_iter().filter_map(|(x, _)| term_at(g, x)).collect()
}

/// The term for a mass at `x`.
pub fn term_at(g: &Geometry, x: f64) -> Option<Term> {
    let (a, b) = super::super::geometry::around(&g.knots, x)?;
    Some(Term {
        kind: Kind::ConcentratedMass,
        columns: vec![mass_regressor(g, x)?],
        reach: g.trace.between(g.knots[a], g.knots[b]),
        site: Site::At(x),
    })
}

/// A smooth bump (a raised cosine of half width `half_width_m`, unit height) centred at `x`: the alternative a
/// mass must beat. A mass makes a `V` across its whole interval; a bent or hammered wire a smooth local bump,
/// which two masses either side of it would otherwise be fitted to.
pub fn bump_regressor(g: &Geometry, x: f64, half_width_m: f64) -> Vec<f64> {
    (0..g.trace.z.len())
        .map(|i| {
            let u = (g.trace.x(i) - x) / half_width_m;
            if u.abs() < 1.0 {
                0.5 * (1.0 + libm::cos(std::f64::consts::PI * u))
            } else {
                0.0
            }
        })
        .collect()
}

/// A step of the heights at `x`: one from there on, zero before (a measurement's offset that jumps, which a
/// mass beside a dropper can half fit); never claimed, only tested against a mass.
pub fn step_regressor(g: &Geometry, x: f64) -> Vec<f64> {
    (0..g.trace.z.len()).map(|i| if g.trace.x(i) >= x { 1.0 } else { 0.0 }).collect()
}

/// Mass (kg) at the wire's tension `tension` (the coefficient is in terms of the declared one).
pub fn params(g: &Geometry, x: f64, coef: f64, se: f64, tension: f64) -> Vec<Param> {
    let scale = tension / g.tension;
    vec![
        Param::new("mass", coef * scale, ((coef - 1.96 * se) * scale, (coef + 1.96 * se) * scale), "kg"),
        Param::new("chainage", x, (x, x), "m"),
    ]
}

/// A mass worth naming: over `min_kg` with 95 % confidence.
pub fn matters(params: &[Param], min_kg: f64) -> bool {
    params[0].lo > min_kg
}
