//! Spikes: isolated samples far from their neighbourhood (a pantograph-mounted sensor losing the wire,
//! reflections). Found against a short running median, reported, and optionally replaced by it.

use serde::{Deserialize, Serialize};

use super::median::{half_window, running_median};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SpikeSettings {
    /// Running-median window, m: short against the dropper interval, long against a spike.
    pub window_m: f64,
    /// Least deviation from the running median that is a spike, m. The wire's own shape departs from a 2 m
    /// median by a few mm at a dropper; spikes in inspection data are tens to hundreds of mm.
    pub min_jump_m: f64,
}

impl Default for SpikeSettings {
    fn default() -> Self {
        SpikeSettings { window_m: 2.0, min_jump_m: 0.02 }
    }
}

/// Sample indices of spikes in `signal`, and the running median they were measured against.
pub fn find_spikes(signal: &[f64], dx_m: f64, settings: &SpikeSettings) -> (Vec<usize>, Vec<f64>) {
    let median = running_median(signal, half_window(settings.window_m, dx_m), 1);
    let spikes = (0..signal.len()).filter(|&i| (signal[i] - median[i]).abs() > settings.min_jump_m).collect();
    (spikes, median)
}

/// `signal` with every spike replaced by its running median.
pub fn despike(signal: &[f64], dx_m: f64, settings: &SpikeSettings) -> (Vec<f64>, Vec<usize>) {
    let (spikes, median) = find_spikes(signal, dx_m, settings);
    let mut out = signal.to_vec();
    for &i in &spikes {
        out[i] = median[i];
    }
    (out, spikes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spikes_are_found_and_the_wire_is_not() {
        // 4 mm sag between droppers every 8.25 m, sampled at 0.25 m, a 0.5 m rise (overlap), three spikes.
        let mut s: Vec<f64> = (0..4000)
            .map(|i| {
                let x = i as f64 * 0.25;
                let u = (x / 8.25).fract();
                let overlap = if (500.0..575.0).contains(&x) {
                    0.5 * ((x - 500.0) / 75.0 * std::f64::consts::PI).sin()
                } else {
                    0.0
                };
                -0.016 * u * (1.0 - u) + overlap
            })
            .collect();
        for (i, jump) in [(100, 0.3), (1500, -0.05), (3001, 0.12)] {
            s[i] += jump;
        }
        let (spikes, _) = find_spikes(&s, 0.25, &SpikeSettings::default());
        assert_eq!(spikes, vec![100, 1500, 3001]);
        let (clean, _) = despike(&s, 0.25, &SpikeSettings::default());
        assert!((clean[100] - s[99]).abs() < 0.002);
    }
}
