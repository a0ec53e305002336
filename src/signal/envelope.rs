//! The CWI upper envelope (CUE): local maxima at least a window apart (the dropper points), joined by a
//! not-a-knot cubic spline, with MATLAB `envelope(x, np, 'peak')` semantics (`findpeaks` with
//! `MinPeakDistance`: the tallest peak wins, lower ones within the window are dropped).

use serde::{Deserialize, Serialize};

use super::extrema::find_extrema_into;
use super::spline::spline;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EnvelopeSettings {
    /// Least separation of two envelope peaks, m: a little less than the nominal dropper interval (the paper
    /// uses 7 m for 8.25 m).
    pub window_m: f64,
}

impl Default for EnvelopeSettings {
    fn default() -> Self {
        EnvelopeSettings { window_m: 7.0 }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UpperEnvelope {
    /// The envelope on the record's grid, m.
    pub cue_m: Vec<f64>,
    /// Sample indices of the peaks (dropper-point estimates), increasing.
    pub peaks: Vec<usize>,
    /// Mean distance between neighbouring peaks, over the spacings within 25 % of their median (so a missed
    /// or an extra dropper does not bias it), m.
    pub dropper_interval_m: f64,
    /// Period of the pattern of peak positions between 30 and 80 m (see [`span_from_peaks`]), if one shows.
    pub span_m: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvelopeError {
    #[error("window {window_m} m is not a positive length of at least one sample ({dx_m} m)")]
    BadWindow { window_m: f64, dx_m: f64 },
    #[error("only {found} peak(s) at least {window_m} m apart in {length_m:.1} m; expected at least 2")]
    TooFewPeaks { found: usize, window_m: f64, length_m: f64 },
}

/// The upper envelope of `signal` sampled every `dx_m`, its dropper interval and span measured on the
/// signal's own grid.
pub fn upper_envelope(signal: &[f64], dx_m: f64, settings: &EnvelopeSettings) -> Result<UpperEnvelope, EnvelopeError> {
    let (cue_m, peaks) = cue_through_peaks(signal, dx_m, settings)?;
    let peaks_m: Vec<f64> = peaks.iter().map(|&p| p as f64 * dx_m).collect();
    Ok(UpperEnvelope::with_peak_chainages(cue_m, peaks, &peaks_m))
}

impl UpperEnvelope {
    /// The envelope with its dropper interval and span measured from the peaks' chainages `peaks_m` (m), which
    /// may differ from their grid positions when the signal was spliced.
    pub fn with_peak_chainages(cue_m: Vec<f64>, peaks: Vec<usize>, peaks_m: &[f64]) -> Self {
        let dropper_interval_m = typical_spacing(peaks_m);
        let span_m = span_from_peaks(peaks_m, SPAN_RANGE_M);
        UpperEnvelope { cue_m, peaks, dropper_interval_m, span_m }
    }
}

/// The CUE (on the signal's grid, m) and the peaks it joins (sample indices, increasing).
pub fn cue_through_peaks(
    signal: &[f64],
    dx_m: f64,
    settings: &EnvelopeSettings,
) -> Result<(Vec<f64>, Vec<usize>), EnvelopeError> {
    let window = settings.window_m / dx_m;
    if !(window.is_finite() && window >= 1.0) {
        return Err(EnvelopeError::BadWindow { window_m: settings.window_m, dx_m });
    }
    let peaks = separated_peaks(signal, window);
    if peaks.len() < 2 {
        return Err(EnvelopeError::TooFewPeaks {
            found: peaks.len(),
            window_m: settings.window_m,
            length_m: signal.len() as f64 * dx_m,
        });
    }
    let x: Vec<f64> = peaks.iter().map(|&p| p as f64).collect();
    let y: Vec<f64> = peaks.iter().map(|&p| signal[p]).collect();
    Ok((spline(&x, &y, signal.len()), peaks))
}

/// Local maxima, tallest first, each dropping the lower maxima closer than `window` samples; in index order.
pub fn separated_peaks(signal: &[f64], window: f64) -> Vec<usize> {
    let (mut maxima, mut minima) = (Vec::new(), Vec::new());
    find_extrema_into(signal, &mut maxima, &mut minima);
    let mut by_height = maxima.clone();
    by_height.sort_by(|&a, &b| signal[b].total_cmp(&signal[a]).then(a.cmp(&b)));
    let mut removed = vec![false; signal.len()];
    let mut kept = Vec::new();
    let reach = window.ceil() as usize;
    for p in by_height {
        if removed[p] {
            continue;
        }
        kept.push(p);
        let first = p.saturating_sub(reach);
        for (q, r) in
            removed.iter_mut().enumerate().take(p.saturating_add(reach).saturating_add(1).min(signal.len())).skip(first)
        {
            if ((q as f64) - (p as f64)).abs() < window {
                *r = true;
            }
        }
    }
    kept.sort_unstable();
    kept
}

/// Spans searched for, m: every catenary span in service lies between these.
pub const SPAN_RANGE_M: (f64, f64) = (30.0, 80.0);

/// Mean spacing of `positions_m` over the spacings within 25 % of the median spacing.
pub fn typical_spacing(positions_m: &[f64]) -> f64 {
    let mut spacing: Vec<f64> = positions_m.windows(2).map(|w| w[1] - w[0]).collect();
    if spacing.is_empty() {
        return f64::NAN;
    }
    let mid = spacing.len() / 2;
    let median = *spacing.select_nth_unstable_by(mid, f64::total_cmp).1;
    let near: Vec<f64> = spacing.iter().copied().filter(|s| (s - median).abs() <= 0.25 * median).collect();
    near.iter().sum::<f64>() / near.len() as f64
}

/// The span as the period of the dropper pattern: the period L in `range_m` whose harmonics 1..12 carry the
/// most power in the point process of the peak positions, `sum_h |sum_p exp(2 pi i h p / L)|^2`. Droppers
/// repeat at the dropper interval, but the registration point breaks that rhythm once per span, which
/// puts power into every harmonic of 1/span. Searched on a 0.5 m grid, refined to 0.01 m. `None` when the
/// best period is not at least three times the median power (no pattern) or there are too few peaks.
pub fn span_from_peaks(positions_m: &[f64], range_m: (f64, f64)) -> Option<f64> {
    const HARMONICS: usize = 12;
    let (lo, hi) = range_m;
    if positions_m.len() < 8 || positions_m.last()? - positions_m.first()? < 3.0 * hi {
        return None;
    }
    // Harmonic h of a peak is the h-th power of its first harmonic's phasor: one sine and cosine per peak and
    // period, then complex products (relative error about h ulp, far below what moves the argmax).
    let power = |period: f64| {
        let w = 2.0 * std::f64::consts::PI / period;
        let mut sums = [(0.0f64, 0.0f64); HARMONICS];
        for &p in positions_m {
            let (s1, c1) = libm::sincos(w * p);
            let (mut s, mut c) = (s1, c1);
            for sum in sums.iter_mut() {
                sum.0 += s;
                sum.1 += c;
                (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
            }
        }
        sums.iter().map(|(s, c)| s * s + c * c).sum::<f64>()
    };
    let grid = |from: f64, to: f64, step: f64| {
        let steps = ((to - from) / step).round() as usize;
        (0..=steps).map(move |i| from + i as f64 * step)
    };
    let coarse: Vec<(f64, f64)> = grid(lo, hi, 0.5).map(|l| (l, power(l))).collect();
    let mut powers: Vec<f64> = coarse.iter().map(|c| c.1).collect();
    let mid = powers.len() / 2;
    let median = *powers.select_nth_unstable_by(mid, f64::total_cmp).1;
    let &(best, best_power) = coarse.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
    if best_power < 3.0 * median {
        return None;
    }
    let (refined, _) = grid((best - 0.5).max(lo), (best + 0.5).min(hi), 0.01)
        .map(|l| (l, power(l)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    Some(refined)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peaks_closer_than_the_window_keep_only_the_tallest() {
        let mut s = vec![0.0; 40];
        s[5] = 1.0;
        s[8] = 2.0; // within 5 samples of 5: wins
        s[14] = 0.5; // 6 samples from 8: kept
        s[30] = 3.0;
        assert_eq!(separated_peaks(&s, 5.0), vec![8, 14, 30]);
        assert_eq!(separated_peaks(&s, 6.5), vec![8, 30]);
    }

    #[test]
    fn the_envelope_of_a_dropper_pattern_passes_through_every_dropper() {
        // Parabolic sag of 30 mm between droppers every 8.25 m, sampled every 0.25 m.
        let dx = 0.25;
        let s: Vec<f64> = (0..8000)
            .map(|i| {
                let u = (i as f64 * dx / 8.25).fract();
                -0.12 * u * (1.0 - u) + 0.002 * (i as f64 * dx / 300.0).sin()
            })
            .collect();
        let env = upper_envelope(&s, dx, &EnvelopeSettings::default()).unwrap();
        assert!((env.dropper_interval_m - 8.25).abs() <= 0.13, "{}", env.dropper_interval_m);
        let expected = (8000.0 * dx / 8.25) as usize;
        assert!(env.peaks.len().abs_diff(expected) <= 2, "{} peaks", env.peaks.len());
        for &p in &env.peaks {
            assert!((env.cue_m[p] - s[p]).abs() < 1e-12);
        }
        // Between droppers the envelope stays near the dropper heights, not the sag.
        let max_gap = s.iter().zip(&env.cue_m).map(|(a, b)| b - a).fold(0.0_f64, f64::max);
        assert!(max_gap > 0.025 && max_gap < 0.035, "{max_gap}");
    }
}

#[cfg(test)]
mod span_tests {
    use super::*;

    #[test]
    fn the_span_is_the_period_of_the_dropper_pattern() {
        // 50 m spans: droppers at 4.375 + 8.25 k (k = 0..5) and the registration point at the support, with
        // the position scatter (+-0.5 m) that noise gives measured peaks.
        let mut positions = Vec::new();
        let mut jitter = 0.37_f64;
        for span in 0..40 {
            for k in 0..6 {
                jitter = (jitter * 7919.0 + 0.113).fract();
                positions.push(50.0 * span as f64 + 4.375 + 8.25 * k as f64 + (jitter - 0.5));
            }
            positions.push(50.0 * span as f64 + 50.0);
        }
        let span = span_from_peaks(&positions, SPAN_RANGE_M).unwrap();
        assert!((span - 50.0).abs() < 0.05, "{span}");
        let interval = typical_spacing(&positions);
        assert!((interval - 8.25).abs() < 0.2, "{interval}");
        // A strictly regular comb repeats at every multiple of its spacing: any of them is a fair answer.
        let comb: Vec<f64> = (0..300).map(|i| 8.25 * i as f64).collect();
        let period = span_from_peaks(&comb, SPAN_RANGE_M).unwrap();
        assert!(((period / 8.25).round() * 8.25 - period).abs() < 0.02, "{period}");
        // Positions without a rhythm have no span.
        let mut x = 0.0;
        let mut u = 0.5_f64;
        let random: Vec<f64> = (0..300)
            .map(|_| {
                u = (u * 9301.0 + 0.4927).fract();
                x += 2.0 + 14.0 * u;
                x
            })
            .collect();
        assert_eq!(span_from_peaks(&random, SPAN_RANGE_M), None);
    }
}
