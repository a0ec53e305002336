//! Empirical mode decomposition (Huang et al. 1998) by sifting with cubic-spline envelopes.
//!
//! A decomposition always has `modes` rows (default `floor(log2 n)`, as libeemd): `modes - 1` IMFs and the
//! residue, so that decompositions of different noisy copies of a signal line up row by row in an ensemble.
//! When the residue runs out of extrema early, the remaining IMFs are zero.

use serde::{Deserialize, Serialize};

use super::extrema::{knots_into, zero_crossings, EndRule, Extrema};
use super::spline::{for_each_sample_pair, SplineWorkspace};

/// When to stop sifting one IMF.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "rule")]
pub enum SiftStop {
    /// Exactly this many siftings (Wu and Huang recommend 10).
    Fixed { siftings: u32 },
    /// Stop once the numbers of extrema and zero crossings differ by at most one and have been stable (changed
    /// by at most one in all, as libeemd counts) for `s` consecutive siftings (Huang et al. 2003), or after `max`.
    SNumber { s: u32, max: u32 },
    /// Cauchy-type: stop when `sum (h_prev - h)^2 / sum h_prev^2 < threshold` (Huang 1998's SD), or after `max`.
    Cauchy { threshold: f64, max: u32 },
}

impl Default for SiftStop {
    fn default() -> Self {
        SiftStop::Fixed { siftings: 10 }
    }
}

impl SiftStop {
    /// The S-number rule with the usual S = 4 and a cap of 50 siftings.
    pub const S_NUMBER: SiftStop = SiftStop::SNumber { s: 4, max: 50 };
    /// Huang's SD criterion with the usual threshold 0.2, capped at 1000 siftings.
    pub const CAUCHY: SiftStop = SiftStop::Cauchy { threshold: 0.2, max: 1000 };
}

/// EMD settings; the default is libeemd's: fixed 10 siftings, extrapolated ends, `floor(log2 n)` rows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(default)]
pub struct EmdSettings {
    pub stop: SiftStop,
    pub ends: EndRule,
    /// Rows of the decomposition (IMFs plus the residue); `None` is `floor(log2 n)`.
    pub modes: Option<usize>,
}

impl EmdSettings {
    /// Rows for a signal of `n` samples.
    pub fn rows(&self, n: usize) -> usize {
        self.modes.unwrap_or_else(|| default_rows(n)).max(1)
    }
}

/// `floor(log2 n)`, at least 1.
pub fn default_rows(n: usize) -> usize {
    (usize::BITS - 1 - n.max(2).leading_zeros()) as usize
}

/// IMFs (fastest first) and the residue; `imfs.len() + 1` rows in all.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Decomposition {
    pub imfs: Vec<Vec<f64>>,
    pub residue: Vec<f64>,
}

impl Decomposition {
    /// Sum of the IMFs in `keep` (0-based) and, if `with_residue`, the residue.
    pub fn reconstruct(&self, keep: impl IntoIterator<Item = usize>, with_residue: bool) -> Vec<f64> {
        let mut out = if with_residue { self.residue.clone() } else { vec![0.0; self.residue.len()] };
        for k in keep {
            for (o, v) in out.iter_mut().zip(&self.imfs[k]) {
                *o += v;
            }
        }
        out
    }
}

/// Scratch space for sifting; reuse it across calls (an EEMD trial needs no allocation after the first).
#[derive(Debug, Default, Clone)]
pub struct EmdWorkspace {
    extrema: Extrema,
    upper_knots: (Vec<f64>, Vec<f64>),
    lower_knots: (Vec<f64>, Vec<f64>),
    upper: Vec<f64>,
    /// Scratch for [`for_each_sample_pair`].
    piece_ends: (Vec<u32>, Vec<u32>),
    previous: Vec<f64>,
    upper_spline: SplineWorkspace,
    lower_spline: SplineWorkspace,
}

/// Decomposes `signal` into `settings.rows(n)` rows.
pub fn emd(signal: &[f64], settings: &EmdSettings) -> Decomposition {
    let rows = settings.rows(signal.len());
    let mut out = vec![vec![0.0; signal.len()]; rows];
    emd_into(signal, settings, &mut out, &mut EmdWorkspace::default());
    let residue = out.pop().expect("at least one row");
    Decomposition { imfs: out, residue }
}

/// Non-allocating form: `out` holds the rows (IMFs, then the residue last), each `signal.len()` long.
pub fn emd_into(signal: &[f64], settings: &EmdSettings, out: &mut [Vec<f64>], ws: &mut EmdWorkspace) {
    let rows = out.len();
    let (imfs, residue) = out.split_at_mut(rows - 1);
    let residue = &mut residue[0];
    residue.copy_from_slice(signal);
    let mut exhausted = false;
    for imf in imfs.iter_mut() {
        if exhausted {
            imf.fill(0.0);
            continue;
        }
        imf.copy_from_slice(residue);
        if sift(imf, settings, ws) {
            for (r, v) in residue.iter_mut().zip(imf.iter()) {
                *r -= v;
            }
        } else {
            // Too few extrema: what is left is the trend.
            imf.fill(0.0);
            exhausted = true;
        }
    }
}

/// Sifts `h` in place into an IMF. Returns `false` (leaving `h` unchanged) when `h` has too few extrema to
/// sift, i.e. it is a trend.
pub(crate) fn sift(h: &mut [f64], settings: &EmdSettings, ws: &mut EmdWorkspace) -> bool {
    let n = h.len();
    ws.upper.resize(n, 0.0);
    ws.extrema.scan(h);
    if !has_envelopes(ws.extrema.maxima(), ws.extrema.minima()) {
        return false;
    }
    let max_siftings = match settings.stop {
        SiftStop::Fixed { siftings } => siftings,
        SiftStop::SNumber { max, .. } | SiftStop::Cauchy { max, .. } => max,
    }
    .max(1);
    let mut stable = 0u32;
    // As libeemd: the counts before the first sifting are the first to compare with.
    let mut previous_counts = match settings.stop {
        SiftStop::SNumber { .. } => Some(counts(&ws.extrema, h)),
        _ => None,
    };
    for iteration in 1..=max_siftings {
        let (maxima, minima) = (ws.extrema.maxima(), ws.extrema.minima());
        if !has_envelopes(maxima, minima) {
            break;
        }
        let (ux, uy) = &mut ws.upper_knots;
        knots_into(h, maxima, minima, true, settings.ends, ux, uy);
        let (lx, ly) = &mut ws.lower_knots;
        knots_into(h, maxima, minima, false, settings.ends, lx, ly);
        if let SiftStop::Cauchy { .. } = settings.stop {
            ws.previous.clear();
            ws.previous.extend_from_slice(h);
        }
        let (upper, lower) = SplineWorkspace::fit_pair(&mut ws.upper_spline, &mut ws.lower_spline, (ux, uy), (lx, ly));
        if upper.dense_on(n) || lower.dense_on(n) {
            for_each_sample_pair(upper, lower, n, &mut ws.piece_ends, |t, u, l| h[t] -= 0.5 * (u + l));
        } else {
            let upper_values = &mut ws.upper;
            upper.for_each_sample(n, |t, u| upper_values[t] = u);
            // Evaluate the lower envelope and subtract the mean envelope in one pass.
            lower.for_each_sample(n, |t, l| h[t] -= 0.5 * (upper_values[t] + l));
        }
        if iteration == max_siftings {
            break;
        }
        ws.extrema.scan(h);
        match settings.stop {
            SiftStop::Fixed { .. } => {}
            SiftStop::SNumber { s, .. } => {
                let counts = counts(&ws.extrema, h);
                let change = previous_counts.map_or(usize::MAX, |p: (usize, usize, usize)| {
                    p.0.abs_diff(counts.0) + p.1.abs_diff(counts.1) + p.2.abs_diff(counts.2)
                });
                stable = if change <= 1 { stable + 1 } else { 0 };
                previous_counts = Some(counts);
                if stable >= s && (counts.0 + counts.1).abs_diff(counts.2) <= 1 {
                    break;
                }
            }
            SiftStop::Cauchy { threshold, .. } => {
                let (num, den) = ws
                    .previous
                    .iter()
                    .zip(h.iter())
                    .fold((0.0, 0.0), |(a, b), (p, v)| (a + (p - v) * (p - v), b + p * p));
                if den == 0.0 || num / den < threshold {
                    break;
                }
            }
        }
    }
    true
}

/// Numbers of maxima, minima and zero crossings of `h`, whose extrema `extrema` holds.
fn counts(extrema: &Extrema, h: &[f64]) -> (usize, usize, usize) {
    let crossings = extrema.zero_crossings().unwrap_or_else(|| zero_crossings(h));
    (extrema.maxima().len(), extrema.minima().len(), crossings)
}

/// Envelopes need a maximum and a minimum, and three extrema in all.
fn has_envelopes(maxima: &[usize], minima: &[usize]) -> bool {
    !maxima.is_empty() && !minima.is_empty() && maxima.len() + minima.len() >= 3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_floor_log2_n() {
        assert_eq!(default_rows(16000), 13);
        assert_eq!(default_rows(16384), 14);
        assert_eq!(default_rows(20000), 14);
        assert_eq!(default_rows(2), 1);
    }
}
