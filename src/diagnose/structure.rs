//! What the residual is like where no effect explains it: its RMS span by span, and the stretches where it
//! stands out from the noise, each with its signature (where, how large, what wavelength or shape), reported
//! as unexplained rather than forced into the nearest effect.

use serde::{Deserialize, Serialize};

use super::effects::Level;

/// The residual's RMS over one span.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpanRms {
    pub from_m: f64,
    pub to_m: f64,
    pub rms_mm: f64,
}

/// Something the model does not explain, with its signature.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unexplained {
    pub level: Level,
    /// Where: the ends of a stretch, m (empty for the whole record).
    pub locations_m: Vec<f64>,
    /// The residual's largest size there (mm, signed) and where it is, its RMS (mm).
    /// Missing (NaN; `null` in JSON) where the signature has no such size (a spectral line).
    #[serde(with = "crate::io::missing::value")]
    pub peak_mm: f64,
    #[serde(with = "crate::io::missing::value")]
    pub peak_at_m: f64,
    #[serde(with = "crate::io::missing::value")]
    pub rms_mm: f64,
    /// A wavelength, m, when it oscillates or is a spectral line.
    pub wavelength_m: Option<f64>,
    /// `bump` (the wire above the model), `dip` (below), `oscillation`, `span_periodic_profile`,
    /// `spectral_line`.
    pub shape: String,
    pub note: String,
}

/// A residual's systematic part, measured as the RMS of its running mean over about two metres (an odd count
/// of samples, at least three) less what the measurement's white noise leaves in that running mean, in
/// quadrature. What the noise leaves is found by putting white noise of the record's level through the very
/// model fit that made the residual (the held heights take out some of the noise's long waves, so a plain
/// `s^2 / m` would over-correct): the noise floor of a record, the same for any stretch of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Systematic {
    pub window: usize,
    /// Mean square of the running mean of the fitted noise, m^2.
    pub floor: f64,
}

fn running_means(residual: &[f64], m: usize) -> Vec<f64> {
    let half = m / 2;
    (0..residual.len())
        .map(|i| {
            if i < half || i + half >= residual.len() {
                return f64::NAN;
            }
            let window = &residual[i - half..=i + half];
            if window.iter().all(|v| v.is_finite()) {
                window.iter().sum::<f64>() / m as f64
            } else {
                f64::NAN
            }
        })
        .collect()
}

impl Systematic {
    /// The floor for a record sampled every `dx` with noise `noise_m`, through `fit_residual` (which takes a
    /// record and returns what the model's fit leaves of it, NaN where unused): two seeded noise records.
    pub fn new(n: usize, dx: f64, noise_m: f64, fit_residual: impl Fn(&[f64]) -> Vec<f64>) -> Self {
        let window = (((2.0 / dx).round() as usize) | 1).max(3);
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (mut sum, mut count) = (0.0, 0usize);
        for _ in 0..2 {
            let noise: Vec<f64> = (0..n)
                .map(|_| {
                    noise_m
                        * libm::sqrt(-2.0 * libm::log(uniform()))
                        * libm::cos(2.0 * std::f64::consts::PI * uniform())
                })
                .collect();
            for v in running_means(&fit_residual(&noise), window).into_iter().filter(|v| v.is_finite()) {
                sum += v * v;
                count += 1;
            }
        }
        Systematic { window, floor: if count > 0 { sum / count as f64 } else { 0.0 } }
    }

    /// The systematic RMS of `residual` over `range`, m (NaN without a usable window).
    pub fn rms(&self, residual: &[f64], range: std::ops::Range<usize>) -> f64 {
        let means = running_means(residual, self.window);
        let v: Vec<f64> = means[range.start.min(means.len())..range.end.min(means.len())]
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        if v.is_empty() {
            return f64::NAN;
        }
        (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64 - self.floor).max(0.0).sqrt()
    }
}

/// The residual's RMS per span (between consecutive supports), mm.
pub fn rms_per_span(residual: &[f64], x0: f64, dx: f64, supports: &[f64]) -> Vec<SpanRms> {
    supports
        .windows(2)
        .filter_map(|w| {
            let (a, b) = (
                ((w[0] - x0) / dx).ceil().max(0.0) as usize,
                (((w[1] - x0) / dx).floor() as usize + 1).min(residual.len()),
            );
            let v: Vec<f64> = residual.get(a..b)?.iter().copied().filter(|r| r.is_finite()).collect();
            (v.len() > 4).then(|| SpanRms {
                from_m: w[0],
                to_m: w[1],
                rms_mm: 1e3 * (v.iter().map(|r| r * r).sum::<f64>() / v.len() as f64).sqrt(),
            })
        })
        .collect()
}

/// Stretches of `residual` whose mean square stands out from the noise `noise_m`: windows of `window_m`
/// (half overlapping) whose mean square exceeds the noise's by more than six of its standard deviations (a
/// chi-square's, with the window's samples discounted by `inflation` for their correlation) and by at least
/// `min_excess_m` in RMS; touching windows are one stretch.
pub fn anomalies(
    residual: &[f64],
    x0: f64,
    dx: f64,
    noise_m: f64,
    inflation: f64,
    window_m: f64,
    min_excess_m: f64,
) -> Vec<Unexplained> {
    let n = residual.len();
    let w = ((window_m / dx).round() as usize).max(4);
    let step = (w / 2).max(1);
    let mut flagged: Vec<(usize, usize)> = Vec::new();
    let mut start = 0;
    while start + w <= n {
        let v: Vec<f64> = residual[start..start + w].iter().copied().filter(|r| r.is_finite()).collect();
        if v.len() >= w / 2 {
            let ms = v.iter().map(|r| r * r).sum::<f64>() / v.len() as f64;
            let n_eff = (v.len() as f64 / inflation).max(1.0);
            let limit = noise_m * noise_m * (1.0 + 6.0 / (n_eff / 2.0).sqrt());
            let excess = (ms - noise_m * noise_m).max(0.0).sqrt();
            if ms > limit && excess >= min_excess_m {
                match flagged.last_mut() {
                    Some(last) if start <= last.1 => last.1 = start + w,
                    _ => flagged.push((start, start + w)),
                }
            }
        }
        start += step;
    }
    flagged
        .into_iter()
        .map(|(a, b)| {
            let idx: Vec<usize> = (a..b).filter(|&i| residual[i].is_finite()).collect();
            // Its largest excursion, on the residual averaged over half a metre (a sample's noise would add
            // to the size of a bump, not tell it).
            let near = ((0.25 / dx).round() as usize).max(1);
            let local = |i: usize| -> f64 {
                let v: Vec<f64> = residual[i.saturating_sub(near)..(i + near + 1).min(n)]
                    .iter()
                    .copied()
                    .filter(|r| r.is_finite())
                    .collect();
                v.iter().sum::<f64>() / v.len().max(1) as f64
            };
            let peak = idx.iter().copied().max_by(|&p, &q| local(p).abs().total_cmp(&local(q).abs())).unwrap_or(a);
            let peak_m = local(peak);
            let rms = (idx.iter().map(|&i| residual[i] * residual[i]).sum::<f64>() / idx.len().max(1) as f64).sqrt();
            let mean = idx.iter().map(|&i| residual[i]).sum::<f64>() / idx.len().max(1) as f64;
            // Zero crossings of the residual less its mean, smoothed over a metre to leave the noise out.
            let half = ((0.5 / dx).round() as usize).max(1);
            let smooth: Vec<f64> = idx
                .iter()
                .map(|&i| {
                    let (lo, hi) = (i.saturating_sub(half), (i + half + 1).min(n));
                    let v: Vec<f64> = residual[lo..hi].iter().copied().filter(|r| r.is_finite()).collect();
                    v.iter().sum::<f64>() / v.len().max(1) as f64 - mean
                })
                .collect();
            let crossings = smooth.windows(2).filter(|p| p[0].signum() != p[1].signum()).count();
            let length = (b - a) as f64 * dx;
            // Its sign from its largest excursion (the fitted heights around a bump shift towards it, which
            // leaves the mean of the stretch on the other side).
            let (shape, wavelength) = if crossings >= 4 {
                ("oscillation", Some(2.0 * length / crossings as f64))
            } else if peak_m > 0.0 {
                ("bump", None)
            } else {
                ("dip", None)
            };
            Unexplained {
                level: Level::Geometry,
                locations_m: vec![x0 + a as f64 * dx, x0 + (b - 1) as f64 * dx],
                peak_mm: 1e3 * peak_m,
                peak_at_m: x0 + peak as f64 * dx,
                rms_mm: 1e3 * rms,
                wavelength_m: wavelength,
                shape: shape.to_owned(),
                note: format!(
                    "{:.1} m where the residual's RMS is {:.1} mm against {:.1} mm of noise",
                    length,
                    1e3 * rms,
                    1e3 * noise_m
                ),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bump_above_the_noise_is_found_and_the_noise_is_not() {
        // Pseudo-random noise of 1 mm RMS (a uniform sequence scaled) with a 6 mm bump 3 m long at 500 m.
        let mut state = 12345u64;
        let mut noise = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.001 * 12f64.sqrt()
        };
        let r: Vec<f64> = (0..8000)
            .map(|i| {
                let x = i as f64 * 0.25;
                let u = (x - 500.0) / 1.5;
                noise() + if u.abs() < 1.0 { 0.006 * 0.5 * (1.0 + (std::f64::consts::PI * u).cos()) } else { 0.0 }
            })
            .collect();
        let a = anomalies(&r, 0.0, 0.25, 0.001, 1.0, 4.0, 5e-4);
        assert_eq!(a.len(), 1, "{a:?}");
        assert!(a[0].locations_m[0] < 500.0 && a[0].locations_m[1] > 500.0);
        assert!((a[0].peak_mm - 6.0).abs() < 1.5 && (a[0].peak_at_m - 500.0).abs() < 0.75, "{:?}", a[0]);
        assert_eq!(a[0].shape, "bump");
    }
}
