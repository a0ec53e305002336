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
    /// Median distance between neighbouring peaks, m.
    pub dropper_interval_m: f64,
    /// Lag of the largest autocorrelation of the CUE between 20 and 120 m: the span length, if one shows.
    pub span_m: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvelopeError {
    #[error("window {window_m} m is not a positive length of at least one sample ({dx_m} m)")]
    BadWindow { window_m: f64, dx_m: f64 },
    #[error("only {found} peak(s) at least {window_m} m apart in {length_m:.1} m; expected at least 2")]
    TooFewPeaks { found: usize, window_m: f64, length_m: f64 },
}

/// The upper envelope of `signal` sampled every `dx_m`.
pub fn upper_envelope(signal: &[f64], dx_m: f64, settings: &EnvelopeSettings) -> Result<UpperEnvelope, EnvelopeError> {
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
    let cue_m = spline(&x, &y, signal.len());
    let mut spacing: Vec<f64> = peaks.windows(2).map(|w| (w[1] - w[0]) as f64 * dx_m).collect();
    let mid = spacing.len() / 2;
    let dropper_interval_m = *spacing.select_nth_unstable_by(mid, f64::total_cmp).1;
    let span_m = dominant_lag(&cue_m, dx_m, 20.0, 120.0);
    Ok(UpperEnvelope { cue_m, peaks, dropper_interval_m, span_m })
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
        for (q, r) in removed.iter_mut().enumerate().take((p + reach + 1).min(signal.len())).skip(first) {
            if ((q as f64) - (p as f64)).abs() < window {
                *r = true;
            }
        }
    }
    kept.sort_unstable();
    kept
}

/// Lag (m) in `[lo_m, hi_m]` of the largest autocorrelation of `s` (mean removed); `None` when the record is
/// too short or the autocorrelation has no positive peak there.
fn dominant_lag(s: &[f64], dx_m: f64, lo_m: f64, hi_m: f64) -> Option<f64> {
    let n = s.len();
    let (lo, hi) = ((lo_m / dx_m).round() as usize, (hi_m / dx_m).round() as usize);
    if n < 3 * hi.max(1) {
        return None;
    }
    let mean = s.iter().sum::<f64>() / n as f64;
    let c: Vec<f64> = s.iter().map(|v| v - mean).collect();
    let r = |lag: usize| c[..n - lag].iter().zip(&c[lag..]).map(|(a, b)| a * b).sum::<f64>();
    let r0 = r(0);
    let (best, value) = (lo..=hi).map(|lag| (lag, r(lag))).max_by(|a, b| a.1.total_cmp(&b.1))?;
    (value > 0.0 && r0 > 0.0).then_some(best as f64 * dx_m)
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
        assert!((env.dropper_interval_m - 8.25).abs() <= 0.25, "{}", env.dropper_interval_m);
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
