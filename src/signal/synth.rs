//! Sample irregularity histories with a given one-sided PSD: random-phase inverse FFT (the paper's Eq. 2-3).
//!
//! With `N` samples every `dx`, `df = 1/(N dx)` and bin frequencies `f_k = k df`, the spectrum is
//! `X_k = N sqrt(G(f_k) df / 2) exp(i phi_k)` for `0 < k < N/2` (conjugate-symmetric above), zero at DC and
//! Nyquist and outside the wavelength range, and `x_n = (1/N) sum_k X_k exp(i 2 pi k n / N)`. Then
//! `var(x) = sum_k G(f_k) df` exactly (phases only). Sample `index` of `seed` is the ChaCha8 stream `index`:
//! the same history on every machine, thread and worker.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use realfft::num_complex::Complex;
use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};

use crate::limits::{self, OutOfRange};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SynthSettings {
    /// History length, m.
    pub length_m: f64,
    /// Sampling interval, m.
    pub dx_m: f64,
    /// Shortest and longest wavelength generated, m.
    pub wavelength_min_m: f64,
    pub wavelength_max_m: f64,
    /// Rayleigh-distributed amplitudes (mean square kept) instead of the exact PSD amplitude in each bin.
    pub rayleigh: bool,
    pub seed: u64,
}

impl Default for SynthSettings {
    /// A 2 km history at 0.25 m, wavelengths 0.5 m (the Nyquist limit) to 2 km.
    fn default() -> Self {
        SynthSettings {
            length_m: 2000.0,
            dx_m: 0.25,
            wavelength_min_m: 0.5,
            wavelength_max_m: 2000.0,
            rayleigh: false,
            seed: 0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SynthError {
    #[error("{what} is {value}; expected {expected}")]
    BadSetting { what: &'static str, value: f64, expected: &'static str },
    #[error(transparent)]
    Limit(#[from] OutOfRange),
}

/// Sample `index` of the history series defined by `settings`, with one-sided PSD `g` (m^2/(1/m) at f in 1/m).
pub fn history(g: impl Fn(f64) -> f64, settings: &SynthSettings, index: u64) -> Result<Vec<f64>, SynthError> {
    let n = samples(settings)?;
    let df = 1.0 / (n as f64 * settings.dx_m);
    let (f_lo, f_hi) = (1.0 / settings.wavelength_max_m, 1.0 / settings.wavelength_min_m);
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    rng.set_stream(index);
    let unit = |rng: &mut ChaCha8Rng| ((rng.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64);
    let mut planner = RealFftPlanner::<f64>::new();
    let ifft = planner.plan_fft_inverse(n);
    let mut spectrum = ifft.make_input_vec();
    for (k, bin) in spectrum.iter_mut().enumerate() {
        // Draw for every bin, used or not, so that a history does not change when the band changes.
        let phase = 2.0 * std::f64::consts::PI * unit(&mut rng);
        let rayleigh = libm::sqrt(-libm::log(unit(&mut rng)));
        let f = k as f64 * df;
        let inside = k > 0 && 2 * k < n && f >= f_lo * (1.0 - 1e-12) && f <= f_hi * (1.0 + 1e-12);
        *bin = if inside {
            let amplitude =
                n as f64 * libm::sqrt(g(f).max(0.0) * df / 2.0) * if settings.rayleigh { rayleigh } else { 1.0 };
            let (s, c) = libm::sincos(phase);
            Complex::new(amplitude * c, amplitude * s)
        } else {
            Complex::new(0.0, 0.0)
        };
    }
    let mut out = ifft.make_output_vec();
    ifft.process(&mut spectrum, &mut out).expect("buffer sizes from the plan");
    let scale = 1.0 / n as f64;
    for v in out.iter_mut() {
        *v *= scale;
    }
    Ok(out)
}

/// The variance a history has (phases only): `sum_k G(f_k) df` over the generated bins.
pub fn expected_variance(g: impl Fn(f64) -> f64, settings: &SynthSettings) -> Result<f64, SynthError> {
    let n = samples(settings)?;
    let df = 1.0 / (n as f64 * settings.dx_m);
    let (f_lo, f_hi) = (1.0 / settings.wavelength_max_m, 1.0 / settings.wavelength_min_m);
    Ok((1..n.div_ceil(2))
        .map(|k| k as f64 * df)
        .filter(|&f| f >= f_lo * (1.0 - 1e-12) && f <= f_hi * (1.0 + 1e-12))
        .map(|f| g(f).max(0.0) * df)
        .sum())
}

/// The irregularity at given chainages (dropper and registration points of a catenary layout, m from the
/// history's first sample), by linear interpolation between samples (the paper's Fig. 11). Points outside the
/// history are an error naming the first one.
pub fn at_points(history: &[f64], dx_m: f64, points_m: &[f64]) -> Result<Vec<f64>, SynthError> {
    let last = (history.len().saturating_sub(1)) as f64 * dx_m;
    points_m
        .iter()
        .map(|&x| {
            if !(x.is_finite() && (0.0..=last).contains(&x)) || history.len() < 2 {
                return Err(SynthError::BadSetting {
                    what: "point chainage",
                    value: x,
                    expected: "a chainage within the history (0 to its length)",
                });
            }
            let t = x / dx_m;
            let i = (t.floor() as usize).min(history.len() - 2);
            let u = t - i as f64;
            Ok(history[i] + u * (history[i + 1] - history[i]))
        })
        .collect()
}

fn samples(s: &SynthSettings) -> Result<usize, SynthError> {
    let positive = |what, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(SynthError::BadSetting { what, value, expected: "a positive number of metres" })
        }
    };
    positive("length", s.length_m)?;
    positive("sampling interval", s.dx_m)?;
    positive("shortest wavelength", s.wavelength_min_m)?;
    positive("longest wavelength", s.wavelength_max_m)?;
    limits::HISTORY_LENGTH_M.check(s.length_m)?;
    limits::SAMPLING_M.check(s.dx_m)?;
    limits::check_grid("history", s.length_m, s.dx_m, limits::MAX_HISTORY_SAMPLES)?;
    let n = (s.length_m / s.dx_m).round() as usize;
    if n < 4 {
        return Err(SynthError::BadSetting { what: "length", value: s.length_m, expected: "at least 4 samples" });
    }
    Ok(n)
}
