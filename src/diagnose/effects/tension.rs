//! A contact-wire tension other than declared: the wire sags between its held points as `1 / H`, so a tension
//! `H` instead of the declared `H0` scales every interval's sag by `H0 / H`. One coefficient per tension
//! section (sections meet at overlaps): `beta`, the sag's excess over the declared, so `H = H0 / (1 + beta)`.
//! Claimed only when its 95 % interval leaves the band of a free-running tensioner (a few per cent).

use super::super::geometry::{tension_regressor, Geometry};
use super::super::select::{Site, Term};
use super::{Kind, Param};

/// One term per tension section (sample ranges).
pub fn terms(g: &Geometry, sections: &[std::ops::Range<usize>]) -> Vec<Term> {
    sections
        .iter()
        .enumerate()
        .map(|(s, r)| Term {
            kind: Kind::Tension,
            columns: vec![tension_regressor(g, r.clone())],
            reach: r.clone(),
            site: Site::Section(s),
        })
        .collect()
}

/// Tension (N) from the coefficient and its bounds.
pub fn params(g: &Geometry, beta: f64, se: f64, section: usize) -> Vec<Param> {
    let t = |b: f64| g.tension / (1.0 + b);
    vec![
        Param::new(
            &format!("section_{}_tension", section + 1),
            t(beta),
            (t(beta + 1.96 * se), t(beta - 1.96 * se)),
            "N",
        ),
        Param::new(
            &format!("section_{}_ratio_to_declared", section + 1),
            1.0 / (1.0 + beta),
            (1.0 / (1.0 + beta + 1.96 * se), 1.0 / (1.0 + beta - 1.96 * se)),
            "",
        ),
    ]
}

/// A contact-wire tension this many times the declared one, or its inverse, is no tension error but something
/// else that bends the sag (the diagnosis then says unexplained).
pub const PLAUSIBLE_RATIO: f64 = 3.0;

/// Whether the tension's 95 % interval lies outside the declared tension's `margin` (a fraction), with the
/// tension itself within [`PLAUSIBLE_RATIO`] of the declared one.
pub fn matters(beta: f64, se: f64, margin: f64) -> bool {
    let ratio = 1.0 / (1.0 + beta);
    let plausible = 1.0 + beta > 0.0 && (1.0 / PLAUSIBLE_RATIO..=PLAUSIBLE_RATIO).contains(&ratio);
    let (lo, hi) = (1.0 / (1.0 + beta + 1.96 * se), 1.0 / (1.0 + beta - 1.96 * se));
    plausible && (lo > 1.0 + margin || (hi > 0.0 && hi < 1.0 - margin))
}
