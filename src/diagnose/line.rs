//! The record as strings between held points: the heights at given points that make the piecewise string
//! (`super::wire`, weight `w`, horizontal tension `H`) closest to the record in least squares, each point's
//! place refined so, and the force each point holds the wire with.
//!
//! The string is linear in the held heights (each sample depends on the two points around it), so the normal
//! equations are tridiagonal and symmetric positive definite: one Thomas sweep. Samples outside `valid`
//! (overlaps, record ends) are left out; a point without samples on either side cannot be fitted and is
//! reported as such.

use super::wire::sag_shape;

/// Heights fitted at points.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldFit {
    /// The points' chainages, m (as given or refined).
    pub x: Vec<f64>,
    /// Fitted heights, m (NaN where a point has no samples around it).
    pub h: Vec<f64>,
    /// Force with which each inner point holds the wire up, N (`w (L1 + L2) / 2` less the tension times the
    /// chords' slope change); NaN at the ends and where a neighbour is not fitted.
    pub force_n: Vec<f64>,
    /// Samples used and their sum of squared residuals, m^2.
    pub samples: usize,
    pub sse: f64,
}

/// The samples `(x, z)` of the record (`z` every `dx` from `x0`) between `points[k]` and `points[k + 1]`.
fn interval_samples(x0: f64, dx: f64, n: usize, a: f64, b: f64) -> std::ops::Range<usize> {
    let first = ((a - x0) / dx).ceil().max(0.0) as usize;
    let last = (((b - x0) / dx).floor().max(-1.0) + 1.0) as usize;
    first.min(n)..last.min(n)
}

/// A record's heights as the diagnosis reads them: every `dx` from chainage `x0`, m; `valid` false where a
/// sample must not be used (overlaps).
#[derive(Debug, Clone, Copy)]
pub struct Trace<'a> {
    pub z: &'a [f64],
    pub valid: &'a [bool],
    pub x0: f64,
    pub dx: f64,
}

impl Trace<'_> {
    pub fn x(&self, i: usize) -> f64 {
        self.x0 + i as f64 * self.dx
    }

    /// The samples between chainages `a` and `b`.
    pub fn between(&self, a: f64, b: f64) -> std::ops::Range<usize> {
        interval_samples(self.x0, self.dx, self.z.len(), a, b)
    }
}

/// Fits the heights at `points` (increasing chainage). `sag_per_m`: `w / H`, 1/m.
pub fn fit_heights(trace: &Trace, points: &[f64], sag_per_m: f64) -> HeldFit {
    // Only the samples between the first and last point matter: work on that window.
    let window = match (points.first(), points.last()) {
        (Some(&a), Some(&b)) => trace.between(a, b),
        _ => 0..0,
    };
    let trace = &Trace {
        z: &trace.z[window.clone()],
        valid: &trace.valid[window.clone()],
        x0: trace.x(window.start),
        dx: trace.dx,
    };
    let sag = sag_at_samples(trace, points);
    let y: Vec<f64> = trace.z.iter().zip(&sag).map(|(z, s)| z + sag_per_m * s).collect();
    let (h, fitted, used) = fit_hats(trace, points, &y);
    let sse = y
        .iter()
        .zip(&fitted)
        .zip(trace.valid)
        .filter(|((_, f), v)| **v && f.is_finite())
        .map(|((y, f), _)| (y - f) * (y - f))
        .sum();
    HeldFit { x: points.to_vec(), h, force_n: vec![f64::NAN; points.len()], samples: used, sse }
}

/// `sag_shape` at every sample between consecutive `knots` (0 at the knots; NaN outside them), m^2.
pub fn sag_at_samples(trace: &Trace, knots: &[f64]) -> Vec<f64> {
    let mut out = vec![f64::NAN; trace.z.len()];
    for w in knots.windows(2) {
        for i in trace.between(w[0], w[1]) {
            out[i] = sag_shape(w[0], w[1], trace.x(i));
        }
    }
    out
}

/// The least-squares fit of `y` (valid samples between the first and last knot) by the hat functions of
/// `knots` (piecewise linear through a height at each knot): the heights (NaN at a knot without samples on
/// either side), the fitted values at every sample (NaN outside the knots) and the samples used.
pub fn fit_hats(trace: &Trace, knots: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>, usize) {
    let k = knots.len();
    let (mut diag, mut off, mut rhs) = (vec![0.0; k], vec![0.0; k.saturating_sub(1)], vec![0.0; k]);
    let mut used = 0;
    for j in 0..k.saturating_sub(1) {
        let (a, b) = (knots[j], knots[j + 1]);
        for i in trace.between(a, b) {
            if !trace.valid[i] || !y[i].is_finite() {
                continue;
            }
            let t = (trace.x(i) - a) / (b - a);
            diag[j] += (1.0 - t) * (1.0 - t);
            off[j] += t * (1.0 - t);
            diag[j + 1] += t * t;
            rhs[j] += (1.0 - t) * y[i];
            rhs[j + 1] += t * y[i];
            used += 1;
        }
    }
    // A knot without data gets a weak tie so that the system stays solvable; it is marked NaN afterwards.
    let empty: Vec<bool> = diag.iter().map(|&d| d < 1e-9).collect();
    for j in 0..k {
        if empty[j] {
            diag[j] += 1e-9;
        }
    }
    let h = thomas(&diag, &off, &rhs);
    let h: Vec<f64> = h.iter().zip(&empty).map(|(&v, &e)| if e { f64::NAN } else { v }).collect();
    let mut fitted = vec![f64::NAN; y.len()];
    for j in 0..k.saturating_sub(1) {
        let (a, b) = (knots[j], knots[j + 1]);
        for i in trace.between(a, b) {
            let t = (trace.x(i) - a) / (b - a);
            fitted[i] = h[j] * (1.0 - t) + h[j + 1] * t;
        }
    }
    (h, fitted, used)
}

impl HeldFit {
    /// Fills `force_n` for weight `w` N/m and horizontal tension `tension` N.
    pub fn with_forces(mut self, w: f64, tension: f64) -> Self {
        let k = self.x.len();
        for j in 1..k.saturating_sub(1) {
            let (l1, l2) = (self.x[j] - self.x[j - 1], self.x[j + 1] - self.x[j]);
            let chords = (self.h[j + 1] - self.h[j]) / l2 - (self.h[j] - self.h[j - 1]) / l1;
            self.force_n[j] = w * (l1 + l2) / 2.0 - tension * chords;
        }
        self
    }
}

/// The tridiagonal system `diag, off` (symmetric) solved for `rhs`.
fn thomas(diag: &[f64], off: &[f64], rhs: &[f64]) -> Vec<f64> {
    let n = diag.len();
    if n == 0 {
        return Vec::new();
    }
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    let mut m = diag[0];
    c[0] = if n > 1 { off[0] / m } else { 0.0 };
    d[0] = rhs[0] / m;
    for i in 1..n {
        m = diag[i] - off[i - 1] * c[i - 1];
        c[i] = if i + 1 < n { off[i] / m } else { 0.0 };
        d[i] = (rhs[i] - off[i - 1] * d[i - 1]) / m;
    }
    let mut x = vec![0.0; n];
    x[n - 1] = d[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = d[i] - c[i] * x[i + 1];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::wire::{heights, Held};

    #[test]
    fn heights_and_forces_of_a_held_wire_are_recovered() {
        let (w, h) = (13.2, 27_000.0);
        let truth: Vec<Held> = (0..12)
            .map(|k| Held { x: 3.1 + 7.7 * k as f64 + 0.1 * (k % 2) as f64, z: 5.3 + 0.003 * ((k * 7) % 5) as f64 })
            .collect();
        let dx = 0.25;
        let xs: Vec<f64> = (0..360).map(|i| i as f64 * dx).collect();
        let z: Vec<f64> = heights(&truth, w, h, &[], &xs).iter().map(|v| if v.is_nan() { 5.3 } else { *v }).collect();
        let valid: Vec<bool> = xs.iter().map(|&x| x >= truth[0].x && x <= truth[11].x).collect();
        let places: Vec<f64> = truth.iter().map(|p| p.x).collect();
        let trace = Trace { z: &z, valid: &valid, x0: 0.0, dx };
        let fit = fit_heights(&trace, &places, w / h).with_forces(w, h);
        for k in 1..11 {
            assert!((fit.h[k] - truth[k].z).abs() < 1e-9, "point {k}: {}", fit.h[k] - truth[k].z);
            let (l1, l2) = (truth[k].x - truth[k - 1].x, truth[k + 1].x - truth[k].x);
            let chords = (truth[k + 1].z - truth[k].z) / l2 - (truth[k].z - truth[k - 1].z) / l1;
            let force = w * (l1 + l2) / 2.0 - h * chords;
            assert!((fit.force_n[k] - force).abs() < 1e-6, "point {k}: {} vs {force}", fit.force_n[k]);
        }
        assert!(fit.sse < 1e-20, "{}", fit.sse);
    }
}
