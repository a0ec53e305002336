//! A missing or broken dropper: the record's layout has a dropper there, the wire shows none holding it (no
//! kink), so the base model, holding the wire at the envelope, puts it too high by up to the sag of a double
//! interval. Fitted as the force `F` left in the point (the wire free across both intervals with `F` pulling
//! up at the point): about 0 for a missing or broken dropper, the holding force `w (L1 + L2) / 2` for one
//! that holds. Claimed when `F`'s upper bound is under half the holding force.

use super::super::geometry::{free_point_regressor, holding_force, Geometry};
use super::super::layout::PointKind;
use super::super::select::{Site, Term};
use super::{Kind, Param};

/// A term for every dropper of the layout that the record does not show held (`held` false), with held
/// neighbours.
pub fn terms(g: &Geometry, kinds: &[PointKind]) -> Vec<Term> {
    (1..g.knots.len().saturating_sub(1))
        .filter(|&k| !g.held[k] && matches!(kinds[k], PointKind::Dropper(_)) && g.held[k - 1] && g.held[k + 1])
        .map(|k| Term {
            kind: Kind::MissingDropper,
            columns: vec![free_point_regressor(g, k)],
            reach: g.trace.between(g.knots[k - 1], g.knots[k + 1]),
            site: Site::Knot(k),
        })
        .collect()
}

/// The force left in the point (N) at the wire's tension `tension` (the fit's coefficient is in terms of the
/// declared one), with bounds, and the holding force for comparison.
pub fn params(g: &Geometry, k: usize, coef: f64, se: f64, tension: f64) -> Vec<Param> {
    let scale = tension / g.tension;
    let hold = holding_force(g, k);
    let f = |c: f64| hold + c * scale;
    vec![
        Param::new("force_left", f(coef), (f(coef - 1.96 * se), f(coef + 1.96 * se)), "N"),
        Param::new("holding_force", hold, (hold, hold), "N"),
        Param::new("chainage", g.knots[k], (g.knots[k], g.knots[k]), "m"),
    ]
}

/// Missing or broken: the force left is under half the holding force, with 95 % confidence.
pub fn matters(params: &[Param]) -> bool {
    params[0].hi < 0.5 * params[1].value
}
