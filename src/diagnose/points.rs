//! The prediction at the dropper points: the heights the record holds the wire at, against the model's
//! deterministic part (the declared pre-sag; zero in today's purely stochastic model).
//!
//! Long waves of the irregularity are far longer than a span, so they are taken out by subtracting from each
//! point the mean of one whole pattern around it (the nearest point of every position in the span): what is
//! left of a span-periodic profile is that profile less its mean over the span, and of the long waves almost
//! nothing. Folded by position in the span, the mean per position is the deterministic profile the record
//! shows; its standard error comes from the scatter between spans, and a chi-square over the positions says
//! whether it differs from the model's.

use serde::{Deserialize, Serialize};

use super::layout::PointKind;
use crate::signal::stats::chi_square_sf;

/// The held points' heights as the dropper-point level reads them.
#[derive(Debug, Clone, PartialEq)]
pub struct PointHeights {
    pub x: Vec<f64>,
    pub h: Vec<f64>,
    /// Position in the pattern: 0 the support, 1 + j dropper j.
    pub position: Vec<usize>,
    /// Position in the span, 0 to 1.
    pub in_span: Vec<f64>,
    pub span: Vec<usize>,
    pub positions: usize,
    pub span_m: f64,
}

impl PointHeights {
    pub fn position_of(kind: PointKind) -> usize {
        match kind {
            PointKind::Support => 0,
            PointKind::Dropper(j) => 1 + j,
        }
    }

    /// For each point, the indices of the nearest point of every position (one whole pattern around it), or
    /// `None` when the record does not hold a whole pattern there.
    fn patterns(&self) -> Vec<Option<Vec<usize>>> {
        (0..self.x.len())
            .map(|k| {
                (0..self.positions)
                    .map(|p| {
                        (0..self.x.len())
                            .filter(|&j| self.position[j] == p)
                            .min_by(|&a, &b| (self.x[a] - self.x[k]).abs().total_cmp(&(self.x[b] - self.x[k]).abs()))
                            .filter(|&j| (self.x[j] - self.x[k]).abs() <= 0.55 * self.span_m)
                    })
                    .collect()
            })
            .collect()
    }

    /// `values` (one per point) less the mean of each point's whole pattern (NaN without one).
    pub fn detrend(&self, values: &[f64]) -> Vec<f64> {
        self.patterns()
            .iter()
            .enumerate()
            .map(|(k, p)| match p {
                Some(idx) => values[k] - idx.iter().map(|&j| values[j]).sum::<f64>() / idx.len() as f64,
                None => f64::NAN,
            })
            .collect()
    }
}

/// A detrended profile folded by position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Folded {
    /// Mean, its standard error and the count at each position (0: the support), m.
    pub mean_m: Vec<f64>,
    pub se_m: Vec<f64>,
    pub count: Vec<usize>,
    /// RMS over the positions of the mean, m, and of it less its noise (the standard errors).
    pub rms_m: f64,
    pub excess_rms_m: f64,
    /// Chi-square of the means against zero, its degrees of freedom and p-value.
    pub chi_square: f64,
    pub dof: usize,
    pub p_value: f64,
}

/// Folds `d` (detrended, NaN skipped) by position.
pub fn fold(points: &PointHeights, d: &[f64]) -> Folded {
    let p = points.positions;
    let (mut sum, mut sq, mut count) = (vec![0.0; p], vec![0.0; p], vec![0usize; p]);
    for (k, &v) in d.iter().enumerate() {
        if v.is_finite() {
            let j = points.position[k];
            sum[j] += v;
            sq[j] += v * v;
            count[j] += 1;
        }
    }
    let mean: Vec<f64> = (0..p).map(|j| if count[j] > 0 { sum[j] / count[j] as f64 } else { f64::NAN }).collect();
    let se: Vec<f64> = (0..p)
        .map(|j| {
            if count[j] > 1 {
                let var = (sq[j] - count[j] as f64 * mean[j] * mean[j]) / (count[j] - 1) as f64;
                (var.max(0.0) / count[j] as f64).sqrt()
            } else {
                f64::NAN
            }
        })
        .collect();
    let used: Vec<usize> = (0..p).filter(|&j| mean[j].is_finite() && se[j].is_finite() && se[j] > 0.0).collect();
    let rms = (used.iter().map(|&j| mean[j] * mean[j]).sum::<f64>() / used.len().max(1) as f64).sqrt();
    let noise = used.iter().map(|&j| se[j] * se[j]).sum::<f64>() / used.len().max(1) as f64;
    let chi_square: f64 = used.iter().map(|&j| (mean[j] / se[j]).powi(2)).sum();
    // One constraint: the detrend makes the means sum to about zero over a pattern.
    let dof = used.len().saturating_sub(1).max(1);
    Folded {
        mean_m: mean,
        se_m: se,
        count,
        rms_m: rms,
        excess_rms_m: (rms * rms - noise).max(0.0).sqrt(),
        chi_square,
        dof,
        p_value: chi_square_sf(chi_square, dof),
    }
}

/// The dropper-point level's effects chosen, and the folded profile before and after.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSelection {
    pub found: Vec<super::effects::Found>,
    pub considered: Vec<super::select::Considered>,
    /// The deviation from the model's deterministic part, folded, before and after the effects.
    pub before: Folded,
    pub after: Folded,
    /// The fitted pre-sag (m, positive down at mid-span) and registration offset (m, supports up), 0 when not
    /// claimed.
    pub presag_m: f64,
    pub registration_m: f64,
}

/// The most of the folded points' misfit (excess RMS without the claim) a claim may leave where what is left
/// stands out of the noise (see [`select_points`]).
const MOST_MISFIT_LEFT: f64 = 0.5;

/// The chi-square p-value under which the folded points' means stand out of their noise.
const MISFIT_P: f64 = 1e-4;

/// Chooses the pre-sag and registration offset at the dropper points. `declared`: the model's deterministic
/// height at every point (from the design's pre-sag), m.
pub fn select_points(
    points: &PointHeights,
    declared: &[f64],
    settings: &super::select::SelectSettings,
) -> PointSelection {
    use super::effects::{presag, registration, Found, Kind};
    use super::lsq::fit;
    use super::select::Considered;

    let d0: Vec<f64> = points.h.iter().zip(declared).map(|(h, m)| h - m).collect();
    let d = points.detrend(&d0);
    let before = fold(points, &d);
    let regressors = [
        (Kind::SpanPeriodicPresag, points.detrend(&presag::regressor(points))),
        (Kind::RegistrationOffset, points.detrend(&registration::regressor(points))),
    ];
    let rows = |idx: &[usize]| -> Vec<usize> {
        (0..d.len()).filter(|&k| d[k].is_finite() && idx.iter().all(|&j| regressors[j].1[k].is_finite())).collect()
    };
    let fit_on = |idx: &[usize], subset: &dyn Fn(usize) -> bool| {
        let r: Vec<usize> = rows(idx).into_iter().filter(|&k| subset(k)).collect();
        let columns: Vec<Vec<f64>> = idx.iter().map(|&j| r.iter().map(|&k| regressors[j].1[k]).collect()).collect();
        let y: Vec<f64> = r.iter().map(|&k| d[k]).collect();
        let clusters: Vec<usize> = r.iter().map(|&k| points.span[k]).collect();
        fit(&columns, &y, Some(&clusters)).ok().map(|f| (f, r))
    };
    // The held-out check: fitted on the even spans, the effects must lower the odd spans' residual, and back.
    let predicts = |idx: &[usize], candidate: usize| -> bool {
        let with: Vec<usize> = idx.iter().copied().chain(std::iter::once(candidate)).collect();
        let gain = |parity: usize| -> Option<f64> {
            let sse_test = |set: &[usize]| -> Option<f64> {
                let coef =
                    if set.is_empty() { Vec::new() } else { fit_on(set, &|k| points.span[k] % 2 == parity)?.0.params };
                Some(
                    rows(&with)
                        .into_iter()
                        .filter(|&k| points.span[k] % 2 != parity)
                        .map(|k| {
                            (d[k] - set.iter().zip(&coef).map(|(&j, c)| c * regressors[j].1[k]).sum::<f64>()).powi(2)
                        })
                        .sum(),
                )
            };
            Some(sse_test(idx)? - sse_test(&with)?)
        };
        matches!((gain(0), gain(1)), (Some(a), Some(b)) if a > 0.0 && b > 0.0)
    };
    let min = [settings.presag_min_m, settings.registration_min_m];
    let mut accepted: Vec<usize> = Vec::new();
    let mut considered = Vec::new();
    for j in 0..regressors.len() {
        let with: Vec<usize> = accepted.iter().copied().chain(std::iter::once(j)).collect();
        let Some((f, _)) = fit_on(&with, &|_| true) else { continue };
        let last = with.len() - 1;
        let (c, se) = (f.params[last], f.se(last));
        let t = c.abs() / se.max(f64::MIN_POSITIVE);
        let params = if j == 0 { presag::params(c, se) } else { registration::params(c, se) };
        let size = if j == 0 { presag::matters(&params, min[0]) } else { registration::matters(&params, min[1]) };
        let (claimed, why) = if t < settings.t_global {
            (false, format!("t = {t:.1} under {}", settings.t_global))
        } else if !size {
            (false, format!("under the least that matters ({} mm)", min[j] * 1e3))
        } else if !predicts(&accepted, j) {
            (false, "does not predict the spans it was not fitted on".to_owned())
        } else {
            (true, format!("t = {t:.1}"))
        };
        considered.push(Considered { kind: regressors[j].0, where_m: 0.0, t, claimed, why });
        if claimed {
            accepted.push(j);
        }
    }
    // Every claim again with the other in: dropped if it no longer holds.
    while accepted.len() > 1 {
        let Some((f, _)) = fit_on(&accepted, &|_| true) else { break };
        let weak = (0..accepted.len()).find(|&i| {
            let (c, se) = (f.params[i], f.se(i));
            let params = if accepted[i] == 0 { presag::params(c, se) } else { registration::params(c, se) };
            let size = if accepted[i] == 0 {
                presag::matters(&params, min[0])
            } else {
                registration::matters(&params, min[1])
            };
            c.abs() / se.max(f64::MIN_POSITIVE) < settings.t_global || !size
        });
        match weak {
            Some(i) => {
                let kind = regressors[accepted.remove(i)].0;
                if let Some(c) = considered.iter_mut().find(|c: &&mut Considered| c.kind == kind) {
                    c.claimed = false;
                    c.why = "no longer stands with the other effect fitted".to_owned();
                }
            }
            None => break,
        }
    }
    // A claim must account for most of what the points show: the folded heights with every claim fitted may
    // keep a misfit that stands out of their noise (chi-square p under 1e-4) only if it is under half of what
    // they keep without the claim. On the sweeps' records a registration offset took the folded misfit from
    // 2-5 mm to 0.11 mm at most; a pre-sag fitted on 35 m spans laid over 57-63 m ones took it from 1.48 to
    // 0.80 mm and was claimed. Such a claim is withdrawn (the one that leaves the most first); what stays is
    // reported as the span-periodic profile it is.
    let folded_with = |set: &[usize]| -> Option<Folded> {
        if set.is_empty() {
            return Some(fold(points, &d));
        }
        let (f, _) = fit_on(set, &|_| true)?;
        let left: Vec<f64> = (0..d.len())
            .map(|k| d[k] - set.iter().zip(&f.params).map(|(&j, c)| c * regressors[j].1[k]).sum::<f64>())
            .collect();
        Some(fold(points, &left))
    };
    while let Some(all) = (!accepted.is_empty()).then(|| folded_with(&accepted)).flatten() {
        if all.p_value >= MISFIT_P {
            break;
        }
        let worst = (0..accepted.len())
            .filter_map(|i| {
                let others: Vec<usize> =
                    accepted.iter().enumerate().filter(|(k, _)| *k != i).map(|(_, &j)| j).collect();
                let without = folded_with(&others)?.excess_rms_m;
                (all.excess_rms_m > MOST_MISFIT_LEFT * without).then_some((i, without))
            })
            .max_by(|a, b| (all.excess_rms_m / a.1).total_cmp(&(all.excess_rms_m / b.1)));
        let Some((i, without)) = worst else { break };
        let kind = regressors[accepted.remove(i)].0;
        if let Some(c) = considered.iter_mut().find(|c: &&mut Considered| c.kind == kind && c.claimed) {
            c.claimed = false;
            c.why = format!(
                "fitted, it takes the folded points' misfit only from {:.2} to {:.2} mm: most of it is something else",
                1e3 * without,
                1e3 * all.excess_rms_m
            );
        }
    }
    let (mut presag_m, mut registration_m) = (0.0, 0.0);
    let mut found = Vec::new();
    let mut residual = d.clone();
    if let Some((f, _)) = (!accepted.is_empty()).then(|| fit_on(&accepted, &|_| true)).flatten() {
        for (k, r) in residual.iter_mut().enumerate() {
            if r.is_finite() {
                *r -= accepted.iter().zip(&f.params).map(|(&j, c)| c * regressors[j].1[k]).sum::<f64>();
            }
        }
        let after = fold(points, &residual);
        for (i, &j) in accepted.iter().enumerate() {
            let (c, se) = (f.params[i], f.se(i));
            let kind = regressors[j].0;
            if j == 0 {
                presag_m = c;
            } else {
                registration_m = c;
            }
            found.push(Found {
                kind,
                level: kind.level(),
                params: if j == 0 { presag::params(c, se) } else { registration::params(c, se) },
                locations_m: Vec::new(),
                local_error_before_mm: before.excess_rms_m * 1e3,
                local_error_after_mm: after.excess_rms_m * 1e3,
                evidence: format!("t = {:.1} (span-clustered); predicts the spans it was not fitted on", c.abs() / se),
            });
        }
    }
    let after = fold(points, &residual);
    PointSelection { found, considered, before, after, presag_m, registration_m }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::effects::Kind;
    use crate::diagnose::select::SelectSettings;

    /// Forty spans of 48 m held at a support and five droppers (at sixths of the span), each point at
    /// `profile(position)` plus 0.3 mm of seeded white noise.
    fn line(profile: impl Fn(usize) -> f64) -> PointHeights {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let mut gauss = || (-2.0 * uniform().ln()).sqrt() * (2.0 * std::f64::consts::PI * uniform()).cos();
        let mut p = PointHeights {
            x: vec![],
            h: vec![],
            position: vec![],
            in_span: vec![],
            span: vec![],
            positions: 6,
            span_m: 48.0,
        };
        for s in 0..40 {
            for q in 0..6 {
                let u = q as f64 / 6.0;
                p.x.push(48.0 * (s as f64 + u));
                p.h.push(profile(q) + 0.3e-3 * gauss());
                p.position.push(q);
                p.in_span.push(u);
                p.span.push(s);
            }
        }
        p
    }

    fn claimed(p: &PointHeights) -> Vec<Kind> {
        select_points(p, &vec![0.0; p.x.len()], &SelectSettings::default()).found.iter().map(|f| f.kind).collect()
    }

    #[test]
    fn a_presag_that_is_there_is_claimed() {
        // 8 mm at mid-span: the folded points then keep nothing but their noise.
        let p = line(|q| {
            let u = q as f64 / 6.0;
            -4.0 * 8e-3 * u * (1.0 - u)
        });
        let s = select_points(&p, &vec![0.0; p.x.len()], &SelectSettings::default());
        assert_eq!(
            s.found.iter().map(|f| f.kind).collect::<Vec<_>>(),
            vec![Kind::SpanPeriodicPresag],
            "{:?}",
            s.considered
        );
        assert!((s.presag_m - 8e-3).abs() < 0.5e-3, "{}", s.presag_m);
        assert!(s.after.p_value > 1e-4, "{:?}", s.after);
    }

    #[test]
    fn a_presag_that_leaves_most_of_the_points_misfit_is_not_claimed() {
        // The same pre-sag with a zigzag of 4 mm from dropper to dropper beside it, which neither a pre-sag nor
        // a registration offset carries (a pattern the layout has wrong): the pre-sag stands clear of the noise
        // and predicts the spans it was not fitted on, but fitted it leaves most of the misfit.
        let p = line(|q| {
            let u = q as f64 / 6.0;
            let zigzag = if q == 0 {
                0.0
            } else if q % 2 == 1 {
                4e-3
            } else {
                -4e-3
            };
            -4.0 * 8e-3 * u * (1.0 - u) + zigzag
        });
        let s = select_points(&p, &vec![0.0; p.x.len()], &SelectSettings::default());
        assert!(s.found.is_empty(), "{:?}", s.considered);
        let presag = s.considered.iter().find(|c| c.kind == Kind::SpanPeriodicPresag).unwrap();
        assert!(presag.why.contains("most of it is something else"), "{presag:?}");
        assert_eq!(claimed(&line(|_| 0.0)), Vec::<Kind>::new());
    }
}
