//! The prediction between the dropper points (geometry level) and the effects that act there.
//!
//! The base model holds the contact wire at every point of the record's layout: at its fitted height where the
//! record shows the wire held there, at the upper envelope (the chord of its held neighbours) where it does
//! not; between the points the wire hangs as a string at the declared tension. Linear in the held heights, so
//! every effect is a regressor added to the model, fitted with the heights by the Frisch-Waugh-Lovell route:
//! each regressor and the record are cleared of what the held heights can take (one tridiagonal fit), and
//! the effects' coefficients come from a small QR least-squares on what is left, with a covariance robust to
//! residuals correlated within a span.

use super::line::{fit_hats, sag_at_samples, Trace};
use super::lsq::{fit, Fit, LsqError};
use super::wire::green;
use crate::catenary::design::GRAVITY;

/// Held knots either side of a local disturbance that its projection uses (see [`Geometry::project`]).
pub const LOCAL_KNOTS: usize = 10;

/// The base model over a record.
#[derive(Debug, Clone)]
pub struct Geometry<'a> {
    pub trace: Trace<'a>,
    /// Every layout point, m, and whether the record shows the wire held there.
    pub knots: Vec<f64>,
    pub held: Vec<bool>,
    /// Weight per length (N/m) and declared horizontal tension (N).
    pub w: f64,
    pub tension: f64,
    /// The string's sag shape with every knot (m^2), per sample.
    sag: Vec<f64>,
    held_knots: Vec<f64>,
    /// Samples between the first and last held knots (the hats reach them).
    covered: Vec<bool>,
    /// Span of every sample (for clustered covariances), from the layout's supports.
    pub span_of: Vec<usize>,
}

/// A prediction and its residual, per sample (NaN where the model does not reach).
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Heights at the held knots.
    pub heights: Vec<f64>,
    pub predicted: Vec<f64>,
    pub residual: Vec<f64>,
}

impl<'a> Geometry<'a> {
    pub fn new(trace: Trace<'a>, knots: Vec<f64>, held: Vec<bool>, w: f64, tension: f64, supports: &[f64]) -> Self {
        let sag = sag_at_samples(&trace, &knots);
        let held_knots: Vec<f64> = knots.iter().zip(&held).filter(|(_, h)| **h).map(|(x, _)| *x).collect();
        let span_of = (0..trace.z.len()).map(|i| supports.partition_point(|&s| s <= trace.x(i))).collect();
        let covered = match (held_knots.first(), held_knots.last()) {
            (Some(&a), Some(&b)) => {
                let reach = trace.between(a, b);
                (0..trace.z.len()).map(|i| reach.contains(&i)).collect()
            }
            _ => vec![false; trace.z.len()],
        };
        Geometry { trace, knots, held, w, tension, sag, held_knots, covered, span_of }
    }

    /// The declared string's own sag term at every sample, m (negative: below the chords).
    pub fn sag_term(&self) -> Vec<f64> {
        self.sag.iter().map(|s| -self.w / self.tension * s).collect()
    }

    /// Samples the model covers and may use.
    pub fn usable(&self, i: usize) -> bool {
        self.trace.valid[i] && self.sag[i].is_finite()
    }

    /// `y` less its least-squares fit by the held knots' hat functions (NaN where unusable).
    ///
    /// A `y` that is zero outside a short stretch (a local effect's regressor) is fitted by the knots within
    /// [`LOCAL_KNOTS`] of the stretch only: the hats' fit to a local disturbance dies away by a factor of
    /// about 0.27 a knot (the tridiagonal Gram matrix's decay, `2 - sqrt 3`), so beyond them it is below
    /// 3e-5 of the disturbance, and the projection costs the stretch, not the record.
    pub fn project(&self, y: &[f64]) -> Vec<f64> {
        let support = y.iter().position(|v| *v != 0.0).zip(y.iter().rposition(|v| *v != 0.0));
        let window = support.and_then(|(first, last)| {
            let (a, b) = (self.trace.x(first), self.trace.x(last));
            let lo = self.held_knots.partition_point(|&k| k < a).saturating_sub(LOCAL_KNOTS);
            let hi = (self.held_knots.partition_point(|&k| k <= b) + LOCAL_KNOTS).min(self.held_knots.len());
            (hi - lo < self.held_knots.len() / 2).then_some(lo..hi)
        });
        let (knots, zero_outside) = match &window {
            Some(w) => (&self.held_knots[w.clone()], true),
            None => (&self.held_knots[..], false),
        };
        let (_, fitted, _) = fit_hats(&self.trace, knots, y);
        y.iter()
            .zip(&fitted)
            .enumerate()
            .map(|(i, (v, f))| {
                if !self.usable(i) || !self.covered[i] {
                    f64::NAN
                } else if f.is_finite() {
                    v - f
                } else if zero_outside {
                    *v
                } else {
                    f64::NAN
                }
            })
            .collect()
    }

    /// The prediction of the base model with `effects` (unprojected regressors, `coefs` each) added.
    pub fn predict(&self, effects: &[Vec<f64>], coefs: &[f64]) -> Prediction {
        let n = self.trace.z.len();
        let mut offset = self.sag_term();
        for (g, c) in effects.iter().zip(coefs) {
            for i in 0..n {
                if g[i].is_finite() {
                    offset[i] += c * g[i];
                }
            }
        }
        let y: Vec<f64> = self.trace.z.iter().zip(&offset).map(|(z, o)| z - o).collect();
        let (heights, fitted, _) = fit_hats(&self.trace, &self.held_knots, &y);
        let predicted: Vec<f64> = fitted.iter().zip(&offset).map(|(f, o)| f + o).collect();
        let residual = (0..n)
            .map(|i| if self.usable(i) && predicted[i].is_finite() { self.trace.z[i] - predicted[i] } else { f64::NAN })
            .collect();
        Prediction { heights, predicted, residual }
    }

    /// The effects' coefficients fitted with the held heights, and their span-clustered covariance.
    pub fn fit_effects(&self, effects: &[Vec<f64>]) -> Result<EffectFit, LsqError> {
        let base = self.predict(&[], &[]);
        let projected: Vec<Vec<f64>> = effects.iter().map(|g| self.project(&zero_nan(g))).collect();
        let rows: Vec<usize> = (0..self.trace.z.len())
            .filter(|&i| base.residual[i].is_finite() && projected.iter().all(|g| g[i].is_finite()))
            .collect();
        let columns: Vec<Vec<f64>> = projected.iter().map(|g| rows.iter().map(|&i| g[i]).collect()).collect();
        let y: Vec<f64> = rows.iter().map(|&i| base.residual[i]).collect();
        let clusters: Vec<usize> = rows.iter().map(|&i| self.span_of[i]).collect();
        let f = fit(&columns, &y, Some(&clusters))?;
        Ok(EffectFit { fit: f, rows })
    }
}

/// Coefficients of effects, and the rows (samples) they were fitted on.
#[derive(Debug, Clone)]
pub struct EffectFit {
    pub fit: Fit,
    pub rows: Vec<usize>,
}

/// NaN outside an effect's reach counts as zero there.
fn zero_nan(g: &[f64]) -> Vec<f64> {
    g.iter().map(|v| if v.is_finite() { *v } else { 0.0 }).collect()
}

/// The knots around chainage `x`: the last one at or before it and the first one after.
pub fn around(knots: &[f64], x: f64) -> Option<(usize, usize)> {
    let j = knots.iter().rposition(|&k| k <= x)?;
    (j + 1 < knots.len()).then_some((j, j + 1))
}

/// Regressor of a tension other than declared over samples `range`: the declared sag term there; its
/// coefficient `beta` makes the sag `(1 + beta)` times the declared one, so the tension is `H / (1 + beta)`.
pub fn tension_regressor(g: &Geometry, range: std::ops::Range<usize>) -> Vec<f64> {
    let sag = g.sag_term();
    (0..sag.len()).map(|i| if range.contains(&i) { sag[i] } else { 0.0 }).collect()
}

/// Regressor of the point at knot `k` hanging free with a force `F` left in it: `G(x; x_k) / H` over its two
/// intervals; the coefficient is `F - w (L1 + L2) / 2` (N), so `F = w (L1 + L2) / 2 + coefficient` (0 when the
/// dropper is missing or broken).
pub fn free_point_regressor(g: &Geometry, k: usize) -> Vec<f64> {
    let (a, m, b) = (g.knots[k - 1], g.knots[k], g.knots[k + 1]);
    let mut out = vec![0.0; g.trace.z.len()];
    for i in g.trace.between(a, b) {
        out[i] = green(a, b, m, g.trace.x(i)) / g.tension;
    }
    out
}

/// The force a free point's coefficient leaves in it, N.
pub fn holding_force(g: &Geometry, k: usize) -> f64 {
    g.w * (g.knots[k + 1] - g.knots[k - 1]) / 2.0
}

/// Regressor of a mass clamped at `x` (between knots): `-g G(x; x_m) / H` over its interval, coefficient in kg.
pub fn mass_regressor(g: &Geometry, x: f64) -> Option<Vec<f64>> {
    let (ja, jb) = around(&g.knots, x)?;
    let (a, b) = (g.knots[ja], g.knots[jb]);
    let mut out = vec![0.0; g.trace.z.len()];
    for i in g.trace.between(a, b) {
        out[i] = -GRAVITY * green(a, b, x, g.trace.x(i)) / g.tension;
    }
    Some(out)
}

/// Regressors of a measuring platform's oscillation at `wavelength` m: its sine and cosine along the record.
pub fn oscillation_regressors(g: &Geometry, wavelength: f64) -> [Vec<f64>; 2] {
    sine_cosine(g.trace.x0, g.trace.dx, g.trace.z.len(), wavelength)
}

/// `sin` and `cos` of `2 pi x / wavelength` at `x0 + i dx`, `i < n`: by rotation (a complex multiply a sample),
/// restarted from `libm` every 512 samples so the rounding cannot grow past about 1e-13.
pub fn sine_cosine(x0: f64, dx: f64, n: usize, wavelength: f64) -> [Vec<f64>; 2] {
    let k = 2.0 * std::f64::consts::PI / wavelength;
    let (step_s, step_c) = (libm::sin(k * dx), libm::cos(k * dx));
    let (mut sines, mut cosines) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut s, mut c) = (0.0, 1.0);
    for i in 0..n {
        if i % 512 == 0 {
            let phase = k * (x0 + i as f64 * dx);
            (s, c) = (libm::sin(phase), libm::cos(phase));
        }
        sines.push(s);
        cosines.push(c);
        (s, c) = (s * step_c + c * step_s, c * step_c - s * step_s);
    }
    [sines, cosines]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::wire::{heights, Held, Load};

    fn line(tension: f64, loads: &[Load], skip: Option<usize>) -> (Vec<f64>, Vec<f64>) {
        let knots: Vec<f64> = (0..40).map(|k| 2.0 + 7.7 * k as f64).collect();
        let held: Vec<Held> = knots
            .iter()
            .enumerate()
            .filter(|(k, _)| Some(*k) != skip)
            .map(|(k, &x)| Held { x, z: 5.3 + 0.002 * ((k * 3) % 7) as f64 })
            .collect();
        let xs: Vec<f64> = (0..1250).map(|i| i as f64 * 0.25).collect();
        let z = heights(&held, 13.2, tension, loads, &xs).iter().map(|v| if v.is_nan() { 5.3 } else { *v }).collect();
        (z, knots)
    }

    #[test]
    fn tension_a_free_point_and_a_mass_are_recovered_exactly_from_a_noise_free_wire() {
        let valid = vec![true; 1250];
        // The wire at 0.9 of the declared tension, a dropper missing at knot 20, 12 kg at 101.3 m.
        let (z, knots) = line(24_300.0, &[Load { x: 101.3, force: 12.0 * GRAVITY }], Some(20));
        let trace = Trace { z: &z, valid: &valid, x0: 0.0, dx: 0.25 };
        let mut held = vec![true; knots.len()];
        held[20] = false;
        let g = Geometry::new(trace, knots.clone(), held, 13.2, 27_000.0, &[0.0]);
        let effects =
            vec![tension_regressor(&g, 0..1250), free_point_regressor(&g, 20), mass_regressor(&g, 101.3).unwrap()];
        let f = g.fit_effects(&effects).unwrap();
        let tension = 27_000.0 / (1.0 + f.fit.params[0]);
        // The free point's force and the mass are in terms of the declared tension; at the true tension they
        // scale with it.
        let force = holding_force(&g, 20) + f.fit.params[1] * 24_300.0 / 27_000.0;
        let mass = f.fit.params[2] * 24_300.0 / 27_000.0;
        assert!((tension - 24_300.0).abs() < 1.0, "{tension}");
        assert!(force.abs() < 0.2, "{force}");
        assert!((mass - 12.0).abs() < 0.05, "{mass}");
        assert!(f.fit.sse < 1e-14, "{}", f.fit.sse);
        // The base model alone leaves it all in the residual.
        let base = g.predict(&[], &[]);
        let rms = (base.residual.iter().filter(|v| v.is_finite()).map(|v| v * v).sum::<f64>() / 1000.0).sqrt();
        assert!(rms > 1e-3, "{rms}");
        let after = g.predict(&effects, &f.fit.params);
        let worst = after.residual.iter().filter(|v| v.is_finite()).fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(worst < 1e-7, "{worst}");
    }

    #[test]
    fn a_local_regressor_is_projected_by_its_own_knots_as_by_all_of_them() {
        let valid = vec![true; 1250];
        let (z, knots) = line(27_000.0, &[], None);
        let trace = Trace { z: &z, valid: &valid, x0: 0.0, dx: 0.25 };
        let g = Geometry::new(trace, knots.clone(), vec![true; knots.len()], 13.2, 27_000.0, &[0.0]);
        let mass = mass_regressor(&g, 150.1).unwrap();
        let local = g.project(&mass);
        // The same projection by every knot: the regressor plus a vanishing constant defeats the local path.
        let (_, fitted, _) = fit_hats(&g.trace, &g.held_knots, &mass);
        let scale = mass.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for i in 0..1250 {
            let full = if fitted[i].is_finite() { mass[i] - fitted[i] } else { f64::NAN };
            assert_eq!(full.is_nan(), local[i].is_nan(), "{i}");
            if full.is_finite() {
                assert!((full - local[i]).abs() < 1e-4 * scale, "{i}: {full} vs {}", local[i]);
            }
        }
    }

    #[test]
    fn sines_by_rotation_match_libm() {
        let [s, c] = sine_cosine(12.5, 0.1, 60_000, 23.7);
        for i in (0..60_000).step_by(97) {
            let phase = 2.0 * std::f64::consts::PI * (12.5 + i as f64 * 0.1) / 23.7;
            assert!((s[i] - libm::sin(phase)).abs() < 1e-12 && (c[i] - libm::cos(phase)).abs() < 1e-12, "{i}");
        }
    }
}
