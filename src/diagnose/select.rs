//! Choosing the effects: each candidate is fitted with those already taken, and claimed only if
//! - its coefficient stands clear of the noise (a t statistic: span-clustered for effects over the record,
//!   noise-based for local ones, whose few samples make a clustered error meaningless),
//! - it predicts what it was not fitted on: an effect over the record fitted on the even spans must lower the
//!   residual of the odd spans and the other way round; a local one fitted on every other sample of its
//!   stretch must lower the residual of the samples in between,
//! - and its size matters to a line engineer (each effect's own threshold).
//!
//! Local effects come first (a missing dropper's residual would bend a tension fit), then the tension of each
//! section, then the platform's oscillation, then masses; at the end every claim is tested again with all the
//! others in, and dropped if it no longer holds.

use serde::{Deserialize, Serialize};

use super::effects::{concentrated_mass, missing_dropper, platform_oscillation, tension, Found, Kind, Level, Param};
use super::geometry::{tension_regressor, Geometry};
use super::layout::{golden, PointKind};
use super::lsq::{fit, Fit};
use super::structure::{standing_out, Systematic, Unexplained};

/// What an effect is about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Site {
    Section(usize),
    Knot(usize),
    At(f64),
    Wavelength(f64),
    /// A smooth bump (centre and half width, m): the alternative a mass is tested against, never claimed.
    Bump(f64, f64),
    /// A step of the heights from a place on, m: the other alternative a mass is tested against, never claimed.
    Step(f64),
    /// A tension over the samples from..to of a section claimed, never claimed itself: the halves a claimed
    /// tension is tried on to tell whether it varies along the section ([`varying_tension`]).
    Part(usize, usize),
}

/// A candidate effect at the geometry level: its regressors (unprojected) and where it acts.
#[derive(Debug, Clone)]
pub struct Term {
    pub kind: Kind,
    pub columns: Vec<Vec<f64>>,
    pub reach: std::ops::Range<usize>,
    pub site: Site,
}

/// Thresholds of the claims.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SelectSettings {
    /// Least t statistic of an effect over the record (span-clustered), and of a local one (noise-based,
    /// against many candidates).
    pub t_global: f64,
    pub t_local: f64,
    /// A tension within this fraction of the declared one is a free-running tensioner's, not an effect.
    pub tension_margin: f64,
    pub mass_min_kg: f64,
    /// A place whose mass shape matches the residual with this t statistic is a mass candidate.
    pub mass_min_score: f64,
    pub oscillation_min_m: f64,
    /// A line must stand this many times over its neighbourhood's median power.
    pub oscillation_min_ratio: f64,
    pub presag_min_m: f64,
    pub registration_min_m: f64,
}

impl Default for SelectSettings {
    fn default() -> Self {
        SelectSettings {
            t_global: 5.0,
            t_local: 6.0,
            tension_margin: 0.03,
            mass_min_kg: 1.0,
            mass_min_score: 4.0,
            oscillation_min_m: 3e-4,
            oscillation_min_ratio: 30.0,
            presag_min_m: 3e-3,
            registration_min_m: 3e-3,
        }
    }
}

/// A candidate considered and what became of it (for the report).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Considered {
    pub kind: Kind,
    pub where_m: f64,
    pub t: f64,
    pub claimed: bool,
    pub why: String,
}

/// The geometry level's choice.
#[derive(Debug, Clone)]
pub struct Selection {
    pub terms: Vec<Term>,
    pub coefs: Vec<Vec<f64>>,
    pub found: Vec<Found>,
    pub considered: Vec<Considered>,
    /// For the report's unexplained: sections whose claimed tension varies along them ([`varying_tension`]),
    /// and the misfit a claim over the record was withdrawn from ([`judge_misfit`]).
    pub varying: Vec<Unexplained>,
}

/// The fitted coefficients of `terms` with two covariances: span-clustered and noise-based.
struct Fitted {
    coefs: Vec<Vec<f64>>,
    robust_se: Vec<Vec<f64>>,
    local_se: Vec<Vec<f64>>,
    robust: Fit,
}

struct Problem<'g, 'a> {
    g: &'g Geometry<'a>,
    base: Vec<f64>,
    /// Lag-one autocorrelation inflation of noise-based variances.
    inflation: f64,
    noise: f64,
    /// Projected regressors by term (kind and site), computed once: a projection is a fit over the record.
    cache: std::cell::RefCell<std::collections::HashMap<String, std::rc::Rc<Vec<Vec<f64>>>>>,
}

/// The accepted terms' projected columns, orthonormalised (Gram-Schmidt QR, each column cleared twice for
/// stability), and what they leave of the base residual: a candidate's least-squares gain with them is then
/// a few dot products, the candidate's columns cleared the same way. Rows where the base residual is NaN
/// count as zero in every column, which leaves them out.
struct Screen {
    basis: Vec<Vec<f64>>,
    residual: Vec<f64>,
    sse: f64,
}

impl Screen {
    /// `column` cleared of the basis and of `extra` (already cleared and unit), and its length before.
    fn clear(&self, mut column: Vec<f64>, extra: &[Vec<f64>]) -> (Vec<f64>, f64) {
        let before = dot(&column, &column).sqrt();
        for _ in 0..2 {
            for q in self.basis.iter().chain(extra) {
                let a = dot(&column, q);
                column.iter_mut().zip(q).for_each(|(c, q)| *c -= a * q);
            }
        }
        (column, before)
    }

    /// The sum of squares left when `columns` (projected, NaN as zero) are fitted with the basis.
    fn sse_with(&self, columns: Vec<Vec<f64>>) -> f64 {
        let mut added: Vec<Vec<f64>> = Vec::new();
        let mut gain = 0.0;
        for c in columns {
            let (mut c, before) = self.clear(c, &added);
            let norm = dot(&c, &c).sqrt();
            if norm <= 1e-9 * before.max(f64::MIN_POSITIVE) {
                continue;
            }
            c.iter_mut().for_each(|v| *v /= norm);
            let a = dot(&c, &self.residual);
            gain += a * a;
            added.push(c);
        }
        (self.sse - gain).max(0.0)
    }
}

impl Screen {
    /// One column fitted with the basis: its coefficient, the coefficient's length scale (its standard error
    /// is the noise over it) and the sum of squares left.
    fn fit_one(&self, column: Vec<f64>) -> Option<(f64, f64, f64)> {
        let (c, before) = self.clear(column, &[]);
        let norm2 = dot(&c, &c);
        if norm2.sqrt() <= 1e-9 * before.max(f64::MIN_POSITIVE) {
            return None;
        }
        let a = dot(&c, &self.residual);
        Some((a / norm2, norm2.sqrt(), (self.sse - a * a / norm2).max(0.0)))
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl<'g, 'a> Problem<'g, 'a> {
    /// The selection's problem on `g`, with the record's `noise` (m): the base residual and its inflation.
    fn new(g: &'g Geometry<'a>, noise: f64) -> Self {
        let base = g.predict(&[], &[]).residual;
        Problem { g, inflation: inflation(&base), base, noise, cache: Default::default() }
    }

    /// What `terms`, fitted, leave of the record (the base residual where the fit fails).
    fn residual(&self, terms: &[Term]) -> Vec<f64> {
        match self.fit(terms) {
            Some(f) => {
                let columns: Vec<Vec<f64>> = terms.iter().flat_map(|t| t.columns.clone()).collect();
                let coefs: Vec<f64> = f.coefs.iter().flatten().copied().collect();
                self.g.predict(&columns, &coefs).residual
            }
            None => self.base.clone(),
        }
    }

    /// A term's projected columns with NaN rows (and rows the base leaves out) as zero.
    fn zeroed(&self, columns: &[Vec<f64>]) -> Vec<Vec<f64>> {
        columns
            .iter()
            .map(|c| {
                c.iter().zip(&self.base).map(|(v, b)| if v.is_finite() && b.is_finite() { *v } else { 0.0 }).collect()
            })
            .collect()
    }

    /// The screen of `accepted` (see [`Screen`]).
    fn screen(&self, accepted: &[Term]) -> Screen {
        let mut s = Screen {
            basis: Vec::new(),
            residual: self.base.iter().map(|v| if v.is_finite() { *v } else { 0.0 }).collect(),
            sse: 0.0,
        };
        for t in accepted {
            for c in self.zeroed(&self.projected(t)) {
                let (mut c, before) = s.clear(c, &[]);
                let norm = dot(&c, &c).sqrt();
                if norm > 1e-9 * before.max(f64::MIN_POSITIVE) {
                    c.iter_mut().for_each(|v| *v /= norm);
                    s.basis.push(c);
                }
            }
        }
        for q in &s.basis {
            let a = dot(&s.residual, q);
            s.residual.iter_mut().zip(q).for_each(|(r, q)| *r -= a * q);
        }
        s.sse = dot(&s.residual, &s.residual);
        s
    }

    /// The sum of squares left with `candidate` added to the screen's terms (its projection not cached: for
    /// the many trial places and wavelengths of a search).
    fn trial_sse(&self, screen: &Screen, candidate: &Term) -> f64 {
        let projected: Vec<Vec<f64>> = candidate
            .columns
            .iter()
            .map(|c| self.g.project(&c.iter().map(|v| if v.is_finite() { *v } else { 0.0 }).collect::<Vec<_>>()))
            .collect();
        screen.sse_with(self.zeroed(&projected))
    }

    fn projected(&self, term: &Term) -> std::rc::Rc<Vec<Vec<f64>>> {
        let key = format!("{:?}{:?}", term.kind, term.site);
        if let Some(p) = self.cache.borrow().get(&key) {
            return p.clone();
        }
        let p: Vec<Vec<f64>> = term
            .columns
            .iter()
            .map(|c| self.g.project(&c.iter().map(|v| if v.is_finite() { *v } else { 0.0 }).collect::<Vec<_>>()))
            .collect();
        let p = std::rc::Rc::new(p);
        self.cache.borrow_mut().insert(key, p.clone());
        p
    }

    fn rows(&self, columns: &[Vec<f64>]) -> Vec<usize> {
        (0..self.base.len()).filter(|&i| self.base[i].is_finite() && columns.iter().all(|c| c[i].is_finite())).collect()
    }

    fn fit(&self, terms: &[Term]) -> Option<Fitted> {
        let projected: Vec<std::rc::Rc<Vec<Vec<f64>>>> = terms.iter().map(|t| self.projected(t)).collect();
        let flat: Vec<&Vec<f64>> = projected.iter().flat_map(|p| p.iter()).collect();
        if flat.is_empty() {
            return None;
        }
        let owned: Vec<Vec<f64>> = flat.iter().map(|c| (*c).clone()).collect();
        let rows = self.rows(&owned);
        let columns: Vec<Vec<f64>> = owned.iter().map(|c| rows.iter().map(|&i| c[i]).collect()).collect();
        let y: Vec<f64> = rows.iter().map(|&i| self.base[i]).collect();
        let clusters: Vec<usize> = rows.iter().map(|&i| self.g.span_of[i]).collect();
        let robust = fit(&columns, &y, Some(&clusters)).ok()?;
        let classical = fit(&columns, &y, None).ok()?;
        let p = robust.params.len();
        // The noise-based variance: the residual's variance, never below the measurement's, inflated for its
        // correlation from sample to sample.
        let s2 = (classical.sse / classical.dof.max(1) as f64).max(self.noise * self.noise) * self.inflation;
        let scale = s2 / (classical.sse / classical.dof.max(1) as f64).max(f64::MIN_POSITIVE);
        let mut coefs = Vec::new();
        let (mut rse, mut lse) = (Vec::new(), Vec::new());
        let mut k = 0;
        for t in terms {
            let m = t.columns.len();
            coefs.push(robust.params[k..k + m].to_vec());
            rse.push((k..k + m).map(|j| robust.cov[j * p + j].max(0.0).sqrt()).collect());
            lse.push((k..k + m).map(|j| (classical.cov[j * p + j] * scale).max(0.0).sqrt()).collect());
            k += m;
        }
        Some(Fitted { coefs, robust_se: rse, local_se: lse, robust })
    }

    /// The residual after `terms` fitted on `fit_rows` only, at `test_rows`: its sum of squares.
    fn held_out_sse(&self, terms: &[Term], fit_rows: &[usize], test_rows: &[usize]) -> Option<f64> {
        let projected: Vec<Vec<f64>> = terms.iter().flat_map(|t| self.projected(t).as_ref().clone()).collect();
        let y_test = |coef: &[f64]| -> f64 {
            test_rows
                .iter()
                .filter(|&&i| self.base[i].is_finite() && projected.iter().all(|c| c[i].is_finite()))
                .map(|&i| {
                    let r = self.base[i] - projected.iter().zip(coef).map(|(c, b)| c[i] * b).sum::<f64>();
                    r * r
                })
                .sum()
        };
        if projected.is_empty() {
            return Some(y_test(&[]));
        }
        let rows: Vec<usize> = fit_rows
            .iter()
            .copied()
            .filter(|&i| self.base[i].is_finite() && projected.iter().all(|c| c[i].is_finite()))
            .collect();
        let columns: Vec<Vec<f64>> = projected.iter().map(|c| rows.iter().map(|&i| c[i]).collect()).collect();
        let y: Vec<f64> = rows.iter().map(|&i| self.base[i]).collect();
        let f = fit(&columns, &y, None).ok()?;
        Some(y_test(&f.params))
    }

    /// Whether `candidate`, added to `accepted`, predicts the half of the data it was not fitted on, both ways:
    /// for an effect over the record, the odd spans from a fit on the even ones (with the accepted effects
    /// refitted alongside); for a local one, every other sample of its stretch from a fit on the samples in
    /// between (on what the accepted effects leave).
    fn predicts(&self, accepted: &[Term], candidate: &Term, local: bool) -> bool {
        if local {
            let residual = match self.fit(accepted) {
                Some(f) => {
                    let columns: Vec<Vec<f64>> =
                        accepted.iter().flat_map(|t| self.projected(t).as_ref().clone()).collect();
                    let coefs: Vec<f64> = f.coefs.iter().flatten().copied().collect();
                    (0..self.base.len())
                        .map(|i| {
                            self.base[i]
                                - columns
                                    .iter()
                                    .zip(&coefs)
                                    .map(|(c, b)| if c[i].is_finite() { c[i] * b } else { 0.0 })
                                    .sum::<f64>()
                        })
                        .collect()
                }
                None => self.base.clone(),
            };
            let c = &self.projected(candidate)[0];
            let rows: Vec<usize> =
                candidate.reach.clone().filter(|&i| residual[i].is_finite() && c[i].is_finite()).collect();
            let (a, b): (Vec<usize>, Vec<usize>) = rows.iter().partition(|&&i| i % 2 == 0);
            let gain = |fit_rows: &[usize], test_rows: &[usize]| -> f64 {
                let (cc, cr) =
                    fit_rows.iter().fold((0.0, 0.0), |(cc, cr), &i| (cc + c[i] * c[i], cr + c[i] * residual[i]));
                if cc <= 0.0 {
                    return 0.0;
                }
                let k = cr / cc;
                test_rows.iter().map(|&i| residual[i] * residual[i] - (residual[i] - k * c[i]).powi(2)).sum()
            };
            return gain(&a, &b) > 0.0 && gain(&b, &a) > 0.0;
        }
        let n = self.base.len();
        let (a, b): (Vec<usize>, Vec<usize>) = (0..n).partition(|&i| self.g.span_of[i].is_multiple_of(2));
        let with: Vec<Term> = accepted.iter().cloned().chain(std::iter::once(candidate.clone())).collect();
        let gain = |fit_rows: &[usize], test_rows: &[usize]| -> Option<f64> {
            Some(self.held_out_sse(accepted, fit_rows, test_rows)? - self.held_out_sse(&with, fit_rows, test_rows)?)
        };
        matches!((gain(&a, &b), gain(&b, &a)), (Some(x), Some(y)) if x > 0.0 && y > 0.0)
    }
}

/// Lag-one autocorrelation of a residual (NaN skipped), and the variance inflation `(1 + r) / (1 - r)`.
pub(crate) fn inflation(residual: &[f64]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for w in residual.windows(2) {
        if w[0].is_finite() && w[1].is_finite() {
            num += w[0] * w[1];
            den += w[0] * w[0];
        }
    }
    let r = if den > 0.0 { (num / den).clamp(0.0, 0.9) } else { 0.0 };
    (1.0 + r) / (1.0 - r)
}

/// The tension a site sees: the claimed tension of its section, else the declared one.
fn tension_at(g: &Geometry, terms: &[Term], coefs: &[Vec<f64>], sample: usize) -> f64 {
    terms
        .iter()
        .zip(coefs)
        .find(|(t, _)| t.kind == Kind::Tension && t.reach.contains(&sample))
        .map_or(g.tension, |(_, c)| g.tension / (1.0 + c[0]))
}

/// Selects the geometry level's effects (their claims over the record judged afterwards by [`judge_misfit`]).
pub fn select_geometry(
    g: &Geometry,
    kinds: &[PointKind],
    sections: &[std::ops::Range<usize>],
    noise: f64,
    span_m: f64,
    systematic: &Systematic,
    settings: &SelectSettings,
) -> Selection {
    let problem = Problem::new(g, noise);
    let mut accepted: Vec<Term> = Vec::new();
    let mut considered = Vec::new();

    // A candidate is claimed if its test, its prediction of unseen data and its size all pass.
    let consider = |accepted: &mut Vec<Term>, candidate: Term, considered: &mut Vec<Considered>| {
        let with: Vec<Term> = accepted.iter().cloned().chain(std::iter::once(candidate.clone())).collect();
        let Some(f) = problem.fit(&with) else { return };
        let last = with.len() - 1;
        let (coef, local) =
            (&f.coefs[last], candidate.kind != Kind::Tension && candidate.kind != Kind::PlatformOscillation);
        let se = if local { &f.local_se[last] } else { &f.robust_se[last] };
        let t = match candidate.kind {
            Kind::PlatformOscillation => {
                coef[0].hypot(coef[1]) / se[0].hypot(se[1]).max(f64::MIN_POSITIVE) * std::f64::consts::SQRT_2
            }
            _ => coef[0].abs() / se[0].max(f64::MIN_POSITIVE),
        };
        let threshold = if local { settings.t_local } else { settings.t_global };
        let tension = tension_at(g, &with, &f.coefs, candidate.reach.start + candidate.reach.len() / 2);
        let (size_ok, what) = match candidate.site {
            Site::Section(_) => (
                tension::matters(coef[0], se[0], settings.tension_margin),
                "the tension's interval within the tensioner's band",
            ),
            Site::Knot(k) => (
                missing_dropper::matters(&missing_dropper::params(g, k, coef[0], se[0], tension)),
                "the dropper holds (force left over half the holding force)",
            ),
            Site::At(x) => (
                concentrated_mass::matters(
                    &concentrated_mass::params(g, x, coef[0], se[0], tension),
                    settings.mass_min_kg,
                ),
                "under the least mass that matters",
            ),
            Site::Bump(..) | Site::Step(_) => (false, "a smooth bump or a step is not an effect"),
            Site::Part(..) => (false, "part of a section's tension is not an effect"),
            Site::Wavelength(w) => {
                let cov = oscillation_cov(&f.robust, f.robust.params.len() - 2);
                (
                    platform_oscillation::matters(
                        &platform_oscillation::params(w, coef[0], coef[1], cov, 0.0),
                        settings.oscillation_min_m,
                    ),
                    "under the least amplitude that matters",
                )
            }
        };
        let where_m = where_of(g, &candidate);
        // A mass must explain its stretch better than a smooth local bump (up to 3 m long, as a bent wire's)
        // does, by 25 noise variances (five standard deviations of a one-parameter chi-square), and better than a
        // step of the heights within 2 m of it (a measurement's offset that jumps: a 6 mm step 0.1 m from a
        // dropper was read as a 23 kg mass beside it, fitting 11 noise variances worse than the step): else it
        // is something the catalogue lacks. Against the step no margin: a step half fits a true mass's `V`, and
        // a 10 kg mass between droppers 7 m apart (t = 10) fitted only 12-15 noise variances better than one.
        // Tried only for a mass that stands clear of the noise (17 + 9 trial fits).
        let alternative = || match candidate.site {
            Site::At(x) => {
                let screen = problem.screen(accepted);
                let sse_with = |columns: Vec<f64>, site: Site| {
                    problem.trial_sse(
                        &screen,
                        &Term {
                            kind: Kind::ConcentratedMass,
                            columns: vec![columns],
                            reach: candidate.reach.clone(),
                            site,
                        },
                    )
                };
                let mass = problem.trial_sse(&screen, &candidate);
                let bump = [0.5, 1.0, 1.5]
                    .iter()
                    .flat_map(|&h| [-0.5, 0.0, 0.5].map(|d| (h, x + d)))
                    .map(|(h, c)| sse_with(concentrated_mass::bump_regressor(g, c, h), Site::Bump(c, h)))
                    .fold(f64::INFINITY, f64::min);
                let step = (-8..=8)
                    .map(|k| x + 0.25 * k as f64)
                    .map(|c| sse_with(concentrated_mass::step_regressor(g, c), Site::Step(c)))
                    .fold(f64::INFINITY, f64::min);
                let margin = 25.0 * noise * noise;
                if mass > bump - margin {
                    Some("a smooth local bump explains it as well: not a point load")
                } else if mass > step {
                    Some("a step of the heights explains it better: not a point load")
                } else {
                    None
                }
            }
            _ => None,
        };
        let (claimed, why) = if t < threshold {
            (false, format!("t = {t:.1} under {threshold}"))
        } else if let Some(alternative) = alternative() {
            (false, alternative.to_owned())
        } else if !size_ok {
            (false, what.to_owned())
        } else if !problem.predicts(accepted, &candidate, local) {
            (
                false,
                if local {
                    "does not predict the samples it was not fitted on"
                } else {
                    "does not predict the spans it was not fitted on"
                }
                .to_owned(),
            )
        } else {
            (true, format!("t = {t:.1}"))
        };
        considered.push(Considered { kind: candidate.kind, where_m, t, claimed, why });
        if claimed {
            accepted.push(candidate);
        }
    };

    // 1. Missing or broken droppers.
    for term in missing_dropper::terms(g, kinds) {
        consider(&mut accepted, term, &mut considered);
    }
    // 2. The tension of each section, with the others' as nuisance terms fitted alongside.
    for term in tension::terms(g, sections) {
        consider(&mut accepted, term, &mut considered);
    }
    // 3. The platform's oscillation: candidates from the record's lines and the residual's, the one that fits
    // best refined and tested.
    let residual_now = |accepted: &[Term]| problem.residual(accepted);
    for _ in 0..2 {
        let r = residual_now(&accepted);
        let mut candidates =
            platform_oscillation::record_lines(g.trace.z, g.trace.valid, g.trace.dx, settings.oscillation_min_ratio, 5);
        candidates.extend(platform_oscillation::projected_lines(g, &r, span_m, 3));
        if let Some((w, _)) = platform_oscillation::strongest_line(&r, g.trace.dx) {
            for k in -2i32..=2 {
                let f = 1.0 / w + k as f64 / span_m;
                if f > 1.0 / platform_oscillation::WAVELENGTHS_M.1 && f < 1.0 / platform_oscillation::WAVELENGTHS_M.0 {
                    candidates.push(1.0 / f);
                }
            }
        }
        let screen = problem.screen(&accepted);
        let sse = |w: f64| problem.trial_sse(&screen, &platform_oscillation::term(g, w));
        // Each candidate refined first (a periodogram bin off is half a cycle over the record). Held at the
        // points, the wire takes an oscillation's samples there, so a wave and its images one knot spacing
        // away leave nearly the same residual: of the candidates that fit within 25 noise variances of the
        // best, the one that is a line of the record itself (the wire has none of its own) is taken.
        let refined: Vec<(f64, f64)> =
            candidates.into_iter().map(|w| refine_wavelength(&problem, &screen, w)).map(|w| (w, sse(w))).collect();
        let Some(least) = refined.iter().map(|c| c.1).min_by(f64::total_cmp) else { break };
        let raw = |w: f64| platform_oscillation::line_ratio(g.trace.z, g.trace.valid, g.trace.dx, w);
        let Some(wavelength) = refined
            .iter()
            .filter(|c| c.1 <= least + 25.0 * noise * noise)
            .map(|c| (c.0, raw(c.0)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|c| c.0)
        else {
            break;
        };
        let before = accepted.len();
        consider(&mut accepted, platform_oscillation::term(g, wavelength), &mut considered);
        if accepted.len() == before {
            break;
        }
    }
    // 4. Masses at the residual's V kinks, each placed where it fits best.
    let r = residual_now(&accepted);
    for candidate in concentrated_mass::terms(g, &r, noise, settings.mass_min_score) {
        let Site::At(x0) = candidate.site else { continue };
        let place = best_place(&problem, &accepted, x0, g);
        if let Some(term) = concentrated_mass::term_at(g, place) {
            consider(&mut accepted, term, &mut considered);
        }
    }

    // 5. Every claim again with all the others in.
    for _ in 0..3 {
        let Some(f) = problem.fit(&accepted) else { break };
        let drop = (0..accepted.len()).find(|&k| {
            let t = &accepted[k];
            let local = t.kind != Kind::Tension && t.kind != Kind::PlatformOscillation;
            let se = if local { &f.local_se[k] } else { &f.robust_se[k] };
            let stat = match t.kind {
                Kind::PlatformOscillation => {
                    f.coefs[k][0].hypot(f.coefs[k][1]) / se[0].hypot(se[1]).max(f64::MIN_POSITIVE)
                        * std::f64::consts::SQRT_2
                }
                _ => f.coefs[k][0].abs() / se[0].max(f64::MIN_POSITIVE),
            };
            stat < if local { settings.t_local } else { settings.t_global }
        });
        match drop {
            Some(k) => {
                let t = accepted.remove(k);
                if let Some(c) = considered.iter_mut().rev().find(|c| c.kind == t.kind && c.claimed) {
                    c.claimed = false;
                    c.why = "no longer stands with the other effects fitted".to_owned();
                }
            }
            None => break,
        }
    }

    // 7 (before 6, which judges each claim by the residual about it). Masses that recur at one place of the
    // span are not masses clamped to the wire one by one but something of the pattern the layout lacks: a held
    // point that barely kinks the wire (a first dropper beside a steady arm set high, a support set low), whose
    // small `V` span after span read as masses of 1.5-3 kg at 3.5-4.5 m from the supports, 5 to 13 on one
    // record of the Python generator's sweep. They are withdrawn, and the stretches stay for the report to
    // leave unexplained.
    let supports: Vec<f64> =
        g.knots.iter().zip(kinds).filter(|(_, k)| matches!(k, PointKind::Support)).map(|(x, _)| *x).collect();
    if let (Some(&first), true) = (supports.first(), span_m > 0.0) {
        let in_span = |x: f64| {
            let s = supports.iter().rev().find(|&&s| s <= x).copied().unwrap_or(first);
            (x - s).rem_euclid(span_m)
        };
        let apart = |a: f64, b: f64| {
            let d = (a - b).abs();
            d.min(span_m - d)
        };
        let masses: Vec<(usize, f64)> = accepted
            .iter()
            .enumerate()
            .filter(|(_, t)| t.kind == Kind::ConcentratedMass)
            .filter_map(|(k, t)| place_of(g, t).map(|x| (k, in_span(x))))
            .collect();
        // Each with how many masses stand within reach of its place (itself among them), counting every
        // candidate that stood clear of the noise, whether it was taken or turned down (a bump or a step fits
        // as well, it is out of the range of masses, it did not predict): the same feature of the pattern,
        // recurring, is not a mass where it happens to fit one better.
        let mass_like: Vec<f64> = considered
            .iter()
            .filter(|c| c.kind == Kind::ConcentratedMass && c.t >= settings.t_local)
            .map(|c| in_span(c.where_m))
            .collect();
        let recurring: Vec<(usize, f64, usize)> = masses
            .iter()
            .map(|&(k, p)| (k, p, mass_like.iter().filter(|&&q| apart(p, q) <= RECURRING_MASS_M).count()))
            .filter(|&(_, _, count)| count >= RECURRING_MASSES)
            .collect();
        for &(k, place, count) in recurring.iter().rev() {
            let t = accepted.remove(k);
            let why = format!(
                "one of {count} masses within {RECURRING_MASS_M} m of {place:.1} m from their supports: a feature of \
                 the span pattern (a held point the layout lacks?), not a mass"
            );
            withdraw(&mut considered, g, &t, why);
        }
    }

    // 6. A local claim must account for what is there. Where the residual with every claim fitted still
    // stands out about a mass or a missing dropper (a stretch the report would leave unexplained), the wire
    // shows a shape the claim only half fits: a measurement's 8 mm step was read as a 17.5 kg mass with the
    // stretch beside it unexplained, a 15 mm step as a 43 kg mass and a missing dropper. Such a claim is
    // withdrawn, the worst first, and the stretch is reported whole with what was tried there.
    while accepted.iter().any(is_local) {
        let Some(f) = problem.fit(&accepted) else { break };
        let columns: Vec<Vec<f64>> = accepted.iter().flat_map(|t| t.columns.clone()).collect();
        let coefs: Vec<f64> = f.coefs.iter().flatten().copied().collect();
        let after = g.predict(&columns, &coefs).residual;
        let stretches = standing_out(&after, g.trace.x0, g.trace.dx, noise, inflation(&after));
        let inside = |x: f64| stretches.iter().find(|u| u.locations_m[0] - 1.0 <= x && x <= u.locations_m[1] + 1.0);
        let Some((k, stretch)) = accepted
            .iter()
            .enumerate()
            .filter(|(_, t)| is_local(t))
            .filter_map(|(k, t)| inside(place_of(g, t)?).map(|u| (k, u)))
            .max_by(|a, b| a.1.rms_mm.total_cmp(&b.1.rms_mm))
        else {
            break;
        };
        let t = accepted.remove(k);
        let why = format!(
            "fitted, it left {:.2}-{:.2} m standing out ({:.1} mm RMS against {:.1} mm of noise): not the shape there",
            stretch.locations_m[0],
            stretch.locations_m[1],
            stretch.rms_mm,
            1e3 * noise
        );
        withdraw(&mut considered, g, &t, why);
    }

    let fitted = problem.fit(&accepted);
    let coefs = fitted.as_ref().map_or(Vec::new(), |f| f.coefs.clone());
    let found = describe(g, &problem, &accepted, fitted.as_ref(), systematic);
    let varying = varying_tension(&problem, g, &accepted, settings.tension_margin);
    Selection { terms: accepted, coefs, found, considered, varying }
}

/// `sel` (a selection on `g`, with the record's `noise` and `systematic`) with its claims over the record
/// judged by the misfit they leave.
///
/// A claim over the record must account for the misfit it is fitted to. Where the layout's string is wrong
/// (held points it lacks, laid at a period of the droppers' lattice), the record keeps a systematic misfit span
/// after span, and a tension (or an oscillation) that bends the string a little takes some of it, clear of the
/// noise and on every span alike: 44.7 kN claimed on 43 m spans laid over 58 m ones took the misfit only from
/// 0.34 to 0.30 mm. A tension that is there takes most of it: 0.29 to 0.10 mm at 1.5 mm of noise, to nothing
/// at all on most records of `tests/sweep/sweep.py`. So a claim over the record is withdrawn, the one that
/// leaves the most of its misfit first, where with every claim fitted its reach keeps more than
/// [`MOST_MISFIT_LEFT`] of the systematic RMS it has without it, and more than [`LEAST_MISFIT_NOISE`] times the
/// noise (below, the measure's own scatter); the misfit is reported unexplained (in `varying`) with what each
/// withdrawn claim would have been. The diagnosis judges its last pass only: the passes before it lay the
/// record out again with what they claim, and a claim that does not hold may still lead the next pass to the
/// right layout (an oscillation read on 37.5 m spans, taken out of the record, let it be laid out at its 45 m).
pub fn judge_misfit(
    g: &Geometry,
    sel: Selection,
    noise: f64,
    systematic: &Systematic,
    settings: &SelectSettings,
) -> Selection {
    if sel.terms.iter().all(is_local) {
        return sel;
    }
    let problem = Problem::new(g, noise);
    let Selection { terms: mut accepted, mut considered, .. } = sel.clone();
    let residual_now = |accepted: &[Term]| problem.residual(accepted);
    // Each withdrawn claim: what it was, how far it reached (samples), the misfit it left and had without it.
    let mut withdrawn: Vec<(String, std::ops::Range<usize>, f64, f64)> = Vec::new();
    while accepted.iter().any(|t| !is_local(t)) {
        let after = residual_now(&accepted);
        let worst = accepted
            .iter()
            .enumerate()
            .filter(|(_, t)| !is_local(t))
            .filter_map(|(k, t)| {
                let others: Vec<Term> =
                    accepted.iter().enumerate().filter(|(j, _)| *j != k).map(|(_, t)| t.clone()).collect();
                let without = systematic.rms(&residual_now(&others), t.reach.clone());
                let with = systematic.rms(&after, t.reach.clone());
                (with > MOST_MISFIT_LEFT * without && with > LEAST_MISFIT_NOISE * noise).then_some((k, with, without))
            })
            .max_by(|a, b| (a.1 / a.2).total_cmp(&(b.1 / b.2)));
        let Some((k, with, without)) = worst else { break };
        let Some(f) = problem.fit(&accepted) else { break };
        let t = accepted.remove(k);
        let c = &f.coefs[k];
        let (from, to) = (g.trace.x(t.reach.start), g.trace.x(t.reach.end.saturating_sub(1)));
        let what = match t.site {
            Site::Wavelength(w) => {
                format!("a platform oscillation of {:.2} mm at {w:.2} m", 1e3 * c[0].hypot(c[1]))
            }
            _ => format!("a tension of {:.0} N", g.tension / (1.0 + c[0])),
        };
        let why = format!(
            "fitted, it takes the systematic misfit over {from:.0}-{to:.0} m only from {:.2} to {:.2} mm: most of \
             it is something else",
            1e3 * without,
            1e3 * with
        );
        let at = where_of(g, &t);
        if let Some(c) = considered.iter_mut().find(|c| c.kind == t.kind && c.claimed && c.where_m == at) {
            c.claimed = false;
            c.why = why;
        }
        withdrawn.push((what, t.reach.clone(), without, with));
    }
    // One misfit named for them all, over the stretch they reached, as the residual keeps it now.
    let unaccounted = (!withdrawn.is_empty()).then(|| {
        let reach = withdrawn.iter().map(|w| w.1.start).min().unwrap_or(0)
            ..withdrawn.iter().map(|w| w.1.end).max().unwrap_or(0);
        let left = systematic.rms(&residual_now(&accepted), reach.clone());
        let (from, to) = (g.trace.x(reach.start), g.trace.x(reach.end.saturating_sub(1)));
        let tried: Vec<String> = withdrawn
            .iter()
            .map(|(what, _, without, with)| format!("{what} took it only from {:.2} to {:.2} mm", 1e3 * without, 1e3 * with))
            .collect();
        Unexplained {
            level: Level::Geometry,
            locations_m: vec![from, to],
            peak_mm: f64::NAN,
            peak_at_m: f64::NAN,
            rms_mm: 1e3 * left,
            wavelength_m: None,
            shape: "misfit".to_owned(),
            note: format!(
                "the residual keeps a systematic misfit of {:.2} mm RMS (2 m means, noise out) over {from:.0}-{to:.0} m \
                 that no claim accounts for: fitted, {}; so none of these is claimed. The wire does not follow the model here \
                 (a layout the record does not follow, or an effect the catalogue lacks)",
                1e3 * left,
                tried.join("; ")
            ),
        }
    });

    if withdrawn.is_empty() {
        return sel;
    }
    let fitted = problem.fit(&accepted);
    let coefs = fitted.as_ref().map_or(Vec::new(), |f| f.coefs.clone());
    let found = describe(g, &problem, &accepted, fitted.as_ref(), systematic);
    let mut varying = varying_tension(&problem, g, &accepted, settings.tension_margin);
    varying.extend(unaccounted);
    Selection { terms: accepted, coefs, found, considered, varying }
}

/// Of a claim over the record, the most of its reach's systematic misfit (RMS, without it) it may leave, with
/// every claim fitted (see [`judge_misfit`]): tensions on the sweeps' right layouts left 0 to 0.4
/// of it, those on layouts laid at the droppers' lattice 0.88 to 1.
const MOST_MISFIT_LEFT: f64 = 0.5;

/// The least misfit left (systematic RMS, in noise standard deviations) that withdraws a claim over the record:
/// on a record of a few thousand samples the measure scatters by about a tenth of the noise.
const LEAST_MISFIT_NOISE: f64 = 0.15;

/// Where a candidate acts, as [`Considered::where_m`] gives it: a section's start, a knot's place, a mass's,
/// an oscillation's wavelength.
fn where_of(g: &Geometry, t: &Term) -> f64 {
    match t.site {
        Site::Section(_) | Site::Part(..) => g.trace.x(t.reach.start),
        Site::Knot(k) => g.knots[k],
        Site::At(x) | Site::Bump(x, _) | Site::Step(x) => x,
        Site::Wavelength(w) => w,
    }
}

/// A claimed tension is one tension over its section. Where the section's two halves, each fitted a tension
/// of its own with every other claim in, ask for tensions apart by more than three of their difference's
/// span-clustered standard errors and by more than the tensioner's `margin`, the tension varies along the
/// section (friction along it, a tensioner that sticks), which no entry of the catalogue carries: the claim
/// stands as the section's mean, and the variation is reported unexplained with both halves' tensions.
fn varying_tension(problem: &Problem, g: &Geometry, accepted: &[Term], margin: f64) -> Vec<Unexplained> {
    accepted
        .iter()
        .enumerate()
        .filter(|(_, t)| t.kind == Kind::Tension && t.reach.len() >= 8)
        .filter_map(|(k, t)| {
            let r = t.reach.clone();
            let mid = r.start + r.len() / 2;
            let mut terms: Vec<Term> =
                accepted.iter().enumerate().filter(|(j, _)| *j != k).map(|(_, t)| t.clone()).collect();
            let n = terms.len();
            for part in [r.start..mid, mid..r.end] {
                terms.push(Term {
                    kind: Kind::Tension,
                    columns: vec![tension_regressor(g, part.clone())],
                    site: Site::Part(part.start, part.end),
                    reach: part,
                });
            }
            let f = problem.fit(&terms)?;
            let (b, se) = ([f.coefs[n][0], f.coefs[n + 1][0]], [f.robust_se[n][0], f.robust_se[n + 1][0]]);
            let tension = |b: f64| g.tension / (1.0 + b);
            let (first, second) = (tension(b[0]), tension(b[1]));
            let z = (b[0] - b[1]).abs() / se[0].hypot(se[1]).max(f64::MIN_POSITIVE);
            let bounds = |k: usize| (tension(b[k] + 1.96 * se[k]), tension(b[k] - 1.96 * se[k]));
            let ((lo1, hi1), (lo2, hi2)) = (bounds(0), bounds(1));
            (z > 3.0 && (first - second).abs() > margin * g.tension).then(|| Unexplained {
                level: Level::Geometry,
                locations_m: vec![g.trace.x(r.start), g.trace.x(r.end.saturating_sub(1))],
                peak_mm: f64::NAN,
                peak_at_m: f64::NAN,
                rms_mm: f64::NAN,
                wavelength_m: None,
                shape: "tension_varies".to_owned(),
                note: format!(
                    "the tension varies along the section: {first:.0} [{lo1:.0}, {hi1:.0}] N over its first half, \
                     {second:.0} [{lo2:.0}, {hi2:.0}] N over its second ({z:.1} standard errors apart); the claim \
                     is their mean, and no entry of the catalogue carries a tension that changes within a section"
                ),
            })
        })
        .collect()
}

/// Marks local claim `t`, withdrawn, as not claimed among those `considered`, with `why`: its own entry (two
/// masses may stand), the claimed one of its kind nearest its place.
fn withdraw(considered: &mut [Considered], g: &Geometry, t: &Term, why: String) {
    let at = place_of(g, t).unwrap_or(f64::NAN);
    let entry = considered
        .iter_mut()
        .filter(|c| c.kind == t.kind && c.claimed)
        .min_by(|a, b| (a.where_m - at).abs().total_cmp(&(b.where_m - at).abs()));
    if let Some(c) = entry {
        c.claimed = false;
        c.why = why;
    }
}

/// Masses claimed at one place of the span, within this much of each other (m), in at least this many spans,
/// are a feature of the span pattern, not masses (see step 7 of [`select_geometry`]).
const RECURRING_MASS_M: f64 = 1.5;
const RECURRING_MASSES: usize = 3;

/// A local effect's: a mass's or a missing dropper's (not the tension's or the oscillation's, over the record).
fn is_local(t: &Term) -> bool {
    matches!(t.kind, Kind::ConcentratedMass | Kind::MissingDropper)
}

/// Where a local effect acts, m.
fn place_of(g: &Geometry, t: &Term) -> Option<f64> {
    match t.site {
        Site::At(x) => Some(x),
        Site::Knot(j) => g.knots.get(j).copied(),
        Site::Section(_) | Site::Wavelength(_) | Site::Bump(..) | Site::Step(_) | Site::Part(..) => None,
    }
}

/// Covariance of the two oscillation coefficients at `k`, `k + 1` of a fit.
fn oscillation_cov(f: &Fit, k: usize) -> [[f64; 2]; 2] {
    let p = f.params.len();
    [[f.cov[k * p + k], f.cov[k * p + k + 1]], [f.cov[(k + 1) * p + k], f.cov[(k + 1) * p + k + 1]]]
}

/// The wavelength near `start` where the oscillation's fit (with `accepted`) leaves the least residual.
fn refine_wavelength(problem: &Problem, screen: &Screen, start: f64) -> f64 {
    let sse = |w: f64| problem.trial_sse(screen, &platform_oscillation::term(problem.g, w));
    // The periodogram's bin is about start^2 / (2 N dx) wide in wavelength.
    let length = problem.base.len() as f64 * problem.g.trace.dx;
    let half = (start * start / length).max(1e-3 * start);
    golden(start - half, start + half, 14, sse)
}

/// Where a mass found near `x0` fits best in its interval (clear of the held points): a quarter-metre scan of
/// the interval, then golden section between the best step's neighbours.
fn best_place(problem: &Problem, accepted: &[Term], x0: f64, g: &Geometry) -> f64 {
    let screen = problem.screen(accepted);
    let sse = |x: f64| {
        if g.knots.iter().any(|&k| (k - x).abs() <= concentrated_mass::CLEAR_OF_POINTS_M) {
            return f64::INFINITY;
        }
        let Some(term) = concentrated_mass::term_at(g, x) else { return f64::INFINITY };
        problem.trial_sse(&screen, &term)
    };
    let Some((a, b)) = super::geometry::around(&g.knots, x0) else { return x0 };
    let (lo, hi) =
        (g.knots[a] + concentrated_mass::CLEAR_OF_POINTS_M, g.knots[b] - concentrated_mass::CLEAR_OF_POINTS_M);
    let steps = ((hi - lo) / 0.25).floor().max(0.0) as usize;
    let coarse = (0..=steps)
        .map(|k| lo + k as f64 * 0.25)
        .map(|x| (x, sse(x)))
        .min_by(|p, q| p.1.total_cmp(&q.1))
        .map_or(x0, |p| p.0);
    let best = golden((coarse - 0.25).max(lo), (coarse + 0.25).min(hi), 12, sse);
    if sse(best).is_finite() {
        best
    } else {
        coarse
    }
}

/// The standard error of an oscillation's wavelength from the curvature of the sum of squares about it (the
/// profile over the wavelength, the other terms in): `sqrt(2 sigma^2 / S'')` with the noise's variance
/// inflated for correlated noise. The step is a hundredth of the wavelength change that drifts the phase by a
/// whole cycle over the record.
fn wavelength_se(problem: &Problem, others: &[Term], w: f64) -> f64 {
    let g = problem.g;
    let screen = problem.screen(others);
    let length = g.trace.dx * g.trace.z.len() as f64;
    let h = 0.01 * w * w / length.max(w);
    let sse = |w: f64| problem.trial_sse(&screen, &platform_oscillation::term(g, w));
    let curvature = (sse(w + h) - 2.0 * sse(w) + sse(w - h)) / (h * h);
    let sigma2 = problem.noise * problem.noise * problem.inflation;
    if curvature > 0.0 {
        (2.0 * sigma2 / curvature).sqrt()
    } else {
        f64::INFINITY
    }
}

/// A mass's profile over its place: the places between the two held points around `x` (0.4 m clear) whose
/// fit leaves a sum of squares within the 95 % chi-square of one parameter (3.84 noise variances, inflated for
/// correlated noise) of the best, and over them the least and greatest 95 % bound of the coefficient, with the
/// places' extent.
fn mass_profile(problem: &Problem, others: &[Term], x: f64) -> Option<((f64, f64), (f64, f64))> {
    let g = problem.g;
    let screen = problem.screen(others);
    let (a, b) = super::geometry::around(&g.knots, x)?;
    // Closer to the held points than a claim may be placed (0.4 m, not 0.75): a held point's own place is
    // estimated, and a mass beside it pulls it.
    let (lo, hi) = (g.knots[a] + 0.4, g.knots[b] - 0.4);
    let sigma = problem.noise * problem.inflation.sqrt();
    let places: Vec<f64> =
        (0..).map(|k| lo + k as f64 * 0.125).take_while(|&p| p <= hi).chain(std::iter::once(x)).collect();
    let fits: Vec<(f64, f64, f64, f64)> = places
        .iter()
        .filter_map(|&p| {
            let term = concentrated_mass::term_at(g, p)?;
            let column = problem
                .zeroed(&[g.project(
                    &term.columns[0].iter().map(|v| if v.is_finite() { *v } else { 0.0 }).collect::<Vec<_>>(),
                )])
                .remove(0);
            screen.fit_one(column).map(|(coef, scale, sse)| (p, coef, sigma / scale, sse))
        })
        .collect();
    let best = fits.iter().map(|f| f.3).fold(f64::INFINITY, f64::min);
    let within: Vec<&(f64, f64, f64, f64)> = fits.iter().filter(|f| f.3 <= best + 3.84 * sigma * sigma).collect();
    if within.is_empty() {
        return None;
    }
    let (mut coef, mut place) = ((f64::INFINITY, f64::NEG_INFINITY), (f64::INFINITY, f64::NEG_INFINITY));
    for &&(p, c, se, _) in &within {
        coef = (coef.0.min(c - 1.96 * se), coef.1.max(c + 1.96 * se));
        place = (place.0.min(p), place.1.max(p));
    }
    Some((coef, place))
}

/// The claims in a line engineer's words, with the error where each acts before and after.
fn describe(
    g: &Geometry,
    problem: &Problem,
    terms: &[Term],
    fitted: Option<&Fitted>,
    systematic: &Systematic,
) -> Vec<Found> {
    let Some(f) = fitted else { return Vec::new() };
    let columns: Vec<Vec<f64>> = terms.iter().flat_map(|t| t.columns.clone()).collect();
    let coefs: Vec<f64> = f.coefs.iter().flatten().copied().collect();
    let after = g.predict(&columns, &coefs).residual;
    let mut k0 = 0;
    terms
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let c = &f.coefs[k];
            let local = t.kind != Kind::Tension && t.kind != Kind::PlatformOscillation;
            let se = if local { &f.local_se[k] } else { &f.robust_se[k] };
            let tension_here = tension_at(g, terms, &f.coefs, t.reach.start + t.reach.len() / 2);
            let (params, locations): (Vec<Param>, Vec<f64>) = match t.site {
                Site::Section(s) => (
                    tension::params(g, c[0], se[0], s),
                    vec![g.trace.x(t.reach.start), g.trace.x(t.reach.end.saturating_sub(1))],
                ),
                Site::Knot(j) => (missing_dropper::params(g, j, c[0], se[0], tension_here), vec![g.knots[j]]),
                Site::At(x) => {
                    let mut params = concentrated_mass::params(g, x, c[0], se[0], tension_here);
                    // Where the wire shows a mass is uncertain too (beside a dropper, a smaller mass further
                    // from it bends the wire alike): the bounds over every place the fit cannot tell apart.
                    let others: Vec<Term> =
                        terms.iter().enumerate().filter(|(j, _)| *j != k).map(|(_, t)| t.clone()).collect();
                    if let Some(((lo, hi), (x_lo, x_hi))) = mass_profile(problem, &others, x) {
                        let scale = tension_here / g.tension;
                        params[0].lo = params[0].lo.min(lo * scale);
                        params[0].hi = params[0].hi.max(hi * scale);
                        params[1].lo = x_lo.min(x);
                        params[1].hi = x_hi.max(x);
                    }
                    (params, vec![x])
                }
                Site::Bump(..) | Site::Step(_) | Site::Part(..) => {
                    unreachable!("a bump, a step or part of a section is never claimed")
                }
                Site::Wavelength(w) => {
                    let cov = oscillation_cov(&f.robust, k0);
                    let others: Vec<Term> =
                        terms.iter().enumerate().filter(|(j, _)| *j != k).map(|(_, t)| t.clone()).collect();
                    // The clustered errors' excess over the noise's, carried over to the wavelength.
                    let excess = (se[0] / f.local_se[k][0].max(f64::MIN_POSITIVE)).max(1.0);
                    (
                        platform_oscillation::params(w, c[0], c[1], cov, excess * wavelength_se(problem, &others, w)),
                        vec![g.trace.x(0), g.trace.x(g.trace.z.len() - 1)],
                    )
                }
            };
            k0 += t.columns.len();
            let stat = match t.kind {
                Kind::PlatformOscillation => {
                    c[0].hypot(c[1]) / se[0].hypot(se[1]).max(f64::MIN_POSITIVE) * std::f64::consts::SQRT_2
                }
                _ => c[0].abs() / se[0].max(f64::MIN_POSITIVE),
            };
            Found {
                kind: t.kind,
                level: t.kind.level(),
                params,
                locations_m: locations,
                local_error_before_mm: 1e3 * systematic.rms(&problem.base, t.reach.clone()),
                local_error_after_mm: 1e3 * systematic.rms(&after, t.reach.clone()),
                evidence: format!(
                    "t = {stat:.1} ({}); predicts the {} it was not fitted on",
                    if local { "noise-based" } else { "span-clustered" },
                    if local { "samples" } else { "spans" }
                ),
            }
        })
        .collect()
}
