//! A set of sample histories from a band-wise power-law PSD, summarised for the Samples view: the first
//! history, each one's RMS against the PSD's, and their mean Welch PSD beside the target (the paper's Fig. 9).

use serde::{Deserialize, Serialize};

use crate::limits::{self, OutOfRange};
use crate::signal::powerlaw::PowerLawPsd;
use crate::signal::psd::{welch, Spectrum};
use crate::signal::synth::{expected_variance, history, SynthError, SynthSettings};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleRequest {
    pub psd: PowerLawPsd,
    pub settings: SynthSettings,
    /// Histories `(seed, 0..count)`.
    pub count: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleSet {
    pub request: SampleRequest,
    /// History 0, m, every `settings.dx_m`.
    pub first: Vec<f64>,
    /// RMS of each history, m, and the PSD's over the generated band.
    pub rms_m: Vec<f64>,
    pub expected_rms_m: f64,
    /// Mean Welch PSD of the histories (segments of 4096 samples or the whole history), and the target there.
    pub mean_welch: Spectrum,
    pub target: Vec<f64>,
}

/// Why a sample set was not made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SampleError {
    #[error(transparent)]
    Limit(#[from] OutOfRange),
    #[error(transparent)]
    Synth(#[from] SynthError),
    #[error(transparent)]
    Psd(#[from] crate::signal::psd::PsdError),
}

/// Most sample values one set generates (histories x samples each), a few seconds of work.
const MAX_VALUES: u64 = 1 << 28;

impl SampleRequest {
    /// The count (1 to 10 000), the PSD, the synthesis settings, and the work they make together.
    pub fn check(&self) -> Result<(), SampleError> {
        limits::check_count("samples", self.count as u64, 10_000, "histories in one set")?;
        self.psd.validate()?;
        let n = limits::check_grid("history", self.settings.length_m, self.settings.dx_m, limits::MAX_HISTORY_SAMPLES)?;
        expected_variance(|f| self.psd.at(f), &self.settings)?;
        let values = (n as u64).saturating_mul(self.count as u64);
        limits::check_count("sample values (histories x samples)", values, MAX_VALUES, "a few seconds of work")?;
        Ok(())
    }
}

/// Generates and summarises `request.count` histories.
pub fn sample_set(request: &SampleRequest) -> Result<SampleSet, SampleError> {
    request.check()?;
    let g = |f: f64| request.psd.at(f);
    let expected = expected_variance(g, &request.settings)?;
    let mut first = Vec::new();
    let mut rms_m = Vec::with_capacity(request.count);
    let mut sum: Option<Spectrum> = None;
    for i in 0..request.count {
        let h = history(g, &request.settings, i as u64)?;
        rms_m.push((h.iter().map(|v| v * v).sum::<f64>() / h.len() as f64).sqrt());
        let w = welch(&h, request.settings.dx_m, 4096.min(h.len()))?;
        match sum.as_mut() {
            None => sum = Some(w),
            Some(s) => s.psd.iter_mut().zip(&w.psd).for_each(|(a, b)| *a += b),
        }
        if i == 0 {
            first = h;
        }
    }
    let mut mean_welch = sum.expect("at least one sample");
    mean_welch.psd.iter_mut().for_each(|v| *v /= request.count as f64);
    let target = mean_welch.f.iter().map(|&f| g(f)).collect();
    Ok(SampleSet { request: request.clone(), first, rms_m, expected_rms_m: expected.sqrt(), mean_welch, target })
}

impl SampleSet {
    /// History 0 as CSV (`chainage_m,cwi_m`), readable by `cwi inspect` and `cwi shape --irregularity`.
    pub fn first_csv(&self) -> String {
        let mut s = String::from("chainage_m,cwi_m\n");
        for (k, v) in self.first.iter().enumerate() {
            s += &format!("{},{v:.9e}\n", k as f64 * self.request.settings.dx_m);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_set_has_the_psd_s_variance_and_its_mean_welch_follows_the_target() {
        let request = SampleRequest { psd: PowerLawPsd::song2020(), settings: SynthSettings::default(), count: 20 };
        let set = sample_set(&request).unwrap();
        assert_eq!(set.rms_m.len(), 20);
        // Phases only: every history has exactly the PSD's variance (tests/synth.rs checks 1e-10).
        for r in &set.rms_m {
            assert!((r / set.expected_rms_m - 1.0).abs() < 1e-9, "{r} {}", set.expected_rms_m);
        }
        assert_eq!(set.first, history(|f| request.psd.at(f), &request.settings, 0).unwrap());
        // Welch of 4096-sample Hann segments leaks the steep spectrum's low frequencies upwards, so compare
        // where it resolves the law: 0.01 to 0.5 1/m, within a factor of 2 everywhere and 25 % on average.
        let (mut n, mut log_sum) = (0, 0.0f64);
        for ((&f, &w), &t) in set.mean_welch.f.iter().zip(&set.mean_welch.psd).zip(&set.target) {
            if (0.01..=0.5).contains(&f) && t > 0.0 {
                assert!(w / t > 0.5 && w / t < 2.0, "at {f}: {w} vs {t}");
                log_sum += (w / t).ln();
                n += 1;
            }
        }
        assert!((log_sum / n as f64).abs() < 0.25_f64.ln_1p(), "mean log ratio {}", log_sum / n as f64);
        assert!(set.first_csv().starts_with("chainage_m,cwi_m\n0,"));
        assert!(sample_set(&SampleRequest { count: 0, ..request }).is_err());
    }
}
