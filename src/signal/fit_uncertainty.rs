//! The band fit's own uncertainty, as a joint sample of every band's `(a, b)`: PSDs a campaign can draw from so
//! that its results carry the fit's uncertainty beside the phases' randomness.
//!
//! Two sources:
//! - [`BlockBootstrap`], from the measured signal itself: each replicate is a record of the same length made of
//!   blocks of whole spans drawn with replacement from the record (a moving-block bootstrap whose blocks start on
//!   the span grid, so the span's periodic pattern keeps its phase), its AR spectrum estimated over the blocks
//!   as separate stretches ([`ar_model_segments`]: no sum crosses a join, so the joins add no power), and fitted
//!   with the record's own settings. It keeps whatever correlation the bands' parameters have, within and
//!   between bands.
//! - [`draws_from_bounds`], from a fit's 95 % bounds alone: per band a bivariate normal in `(ln a, b)` whose
//!   marginal 95 % intervals are the bounds, with the correlation of the log-log regression's intercept and slope
//!   ([`BandLaw`]); bands independent.

use rand::RngCore;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::fit::{fit_bands, BandFit, Bounds, FitError, FitScale, FitSettings, MIN_CYCLES};
use super::powerlaw::{PowerLawBand, PowerLawPsd};
use super::psd::{ar_model_segments, ArSettings, FrequencyGrid, PsdError};
use super::stats::student_t_quantile;

/// How a record is resampled.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BootstrapSettings {
    /// Replicates (at least 200 for a campaign's intervals).
    pub replicates: usize,
    /// Spans per block; `None`: as many as one wavelength of the lowest fitted frequency holds (the record's
    /// length over [`MIN_CYCLES`]), so a block carries the slowest fitted wave whole.
    pub block_spans: Option<usize>,
    pub seed: u64,
}

impl Default for BootstrapSettings {
    fn default() -> Self {
        BootstrapSettings { replicates: 200, block_spans: None, seed: 1 }
    }
}

/// Why a record cannot be resampled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BootstrapError {
    #[error("span {span_m} m: expected a span of at least two samples ({dx_m} m each) and finite")]
    BadSpan { span_m: f64, dx_m: f64 },
    #[error(
        "the record holds {spans} whole span(s) of {span_m} m; a block bootstrap of {block} span(s) a block needs at least \
         two blocks' worth ({needed} spans): use a longer record or fewer spans a block"
    )]
    TooShort { spans: usize, span_m: f64, block: usize, needed: usize },
    #[error("replicates: {0}; expected 1 to 100000")]
    Replicates(usize),
    #[error("replicate {replicate}: {error}")]
    Psd { replicate: usize, error: PsdError },
    #[error("replicate {replicate}: {error}")]
    Fit { replicate: usize, error: FitError },
}

/// A block bootstrap of one record: the blocks it draws from and how each replicate is estimated and fitted.
#[derive(Debug, Clone)]
pub struct BlockBootstrap<'a> {
    signal: &'a [f64],
    dx_m: f64,
    /// Samples a span.
    span: usize,
    /// Spans a block, and blocks a replicate.
    block_spans: usize,
    blocks: usize,
    ar: ArSettings,
    fit: FitSettings,
    seed: u64,
}

impl<'a> BlockBootstrap<'a> {
    /// The bootstrap of `signal` (every `dx_m`, spans of `span_m`), fitted as `ar` and `fit` say (the record's
    /// own settings, so that replicate and record differ by the data alone).
    pub fn new(
        signal: &'a [f64],
        dx_m: f64,
        span_m: f64,
        ar: ArSettings,
        fit: FitSettings,
        settings: &BootstrapSettings,
    ) -> Result<Self, BootstrapError> {
        if !(1..=100_000).contains(&settings.replicates) {
            return Err(BootstrapError::Replicates(settings.replicates));
        }
        let span = (span_m / dx_m).round();
        if !(span.is_finite() && span >= 2.0 && span <= signal.len() as f64) {
            return Err(BootstrapError::BadSpan { span_m, dx_m });
        }
        let span = span as usize;
        let spans = signal.len() / span;
        let longest_m = signal.len() as f64 * dx_m / MIN_CYCLES;
        let block_spans = settings.block_spans.unwrap_or(((longest_m / span_m).ceil() as usize).max(1));
        if block_spans == 0 || spans < 2 * block_spans {
            return Err(BootstrapError::TooShort { spans, span_m, block: block_spans, needed: 2 * block_spans.max(1) });
        }
        Ok(BlockBootstrap {
            signal,
            dx_m,
            span,
            block_spans,
            blocks: (spans as f64 / block_spans as f64).round() as usize,
            ar,
            fit,
            seed: settings.seed,
        })
    }

    pub fn block_spans(&self) -> usize {
        self.block_spans
    }

    /// Blocks a replicate is made of (the record's whole spans over the spans a block, rounded).
    pub fn blocks(&self) -> usize {
        self.blocks
    }

    /// Where blocks can start: every span boundary that leaves a whole block.
    pub fn block_starts(&self) -> usize {
        self.signal.len() / self.span - self.block_spans + 1
    }

    /// The first sample of each block of replicate `r` (seeded: stream `r` of the bootstrap's seed).
    pub fn starts(&self, r: usize) -> Vec<usize> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(r as u64);
        let choices = self.block_starts() as u64;
        (0..self.blocks).map(|_| (below(&mut rng, choices) as usize) * self.span).collect()
    }

    /// Replicate `r`'s band fits. Each replicate depends on `r` alone, so they can run in any order or in parallel.
    pub fn replicate(&self, r: usize) -> Result<Vec<BandFit>, BootstrapError> {
        let length = self.block_spans * self.span;
        let segments: Vec<&[f64]> = self.starts(r).into_iter().map(|s| &self.signal[s..s + length]).collect();
        let (model, _) = ar_model_segments(&segments, self.dx_m, &self.ar)
            .map_err(|error| BootstrapError::Psd { replicate: r, error })?;
        // On the record's frequency grid, so that every band holds the record's frequencies.
        let spectrum = model.spectrum_on(&FrequencyGrid::default(), self.signal.len());
        fit_bands(&spectrum, &self.fit).map_err(|error| BootstrapError::Fit { replicate: r, error })
    }
}

/// A uniform draw from `0..n` (`n > 0`) without modulo bias.
fn below(rng: &mut ChaCha8Rng, n: u64) -> u64 {
    let zone = u64::MAX - u64::MAX % n;
    loop {
        let v = rng.next_u64();
        if v < zone {
            return v % n;
        }
    }
}

/// The power law of a set of band fits (their `f_lo`, `f_hi`, `a`, `b`).
pub fn psd_of(fits: &[BandFit]) -> PowerLawPsd {
    PowerLawPsd { bands: fits.iter().map(|b| PowerLawBand { f_lo: b.f_lo, f_hi: b.f_hi, a: b.a, b: b.b }).collect() }
}

/// One band's fitted `(ln a, b)` as a bivariate normal: the estimates, their standard errors and correlation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BandLaw {
    pub ln_a: f64,
    pub b: f64,
    pub se_ln_a: f64,
    pub se_b: f64,
    /// Correlation of `ln a` and `b`.
    pub correlation: f64,
}

/// Why a fit's bounds cannot be drawn from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BoundsError {
    #[error(
        "band {band} ({f_lo} to {f_hi} 1/m): its 95 % bounds {what} are not finite and ordered around the estimate"
    )]
    NotUsable { band: usize, f_lo: f64, f_hi: f64, what: &'static str },
    #[error("band {band} ({f_lo} to {f_hi} 1/m): a = {a} is not positive; ln a has no law")]
    NotPositive { band: usize, f_lo: f64, f_hi: f64, a: f64 },
}

impl BandLaw {
    /// The law of band `band`'s fit whose bounds came from `bounds` on `scale`:
    /// - the standard errors are the bounds' half widths over the t quantile they were made with (the fit's
    ///   `dfe`; with [`Bounds::Record`], the band's Fourier frequencies less two); on the linear scale `a`'s
    ///   bounds are symmetric in `a`, and `se(ln a) = se(a) / a`;
    /// - the correlation is that of the intercept and minus the slope of a least-squares line in `x = ln f` over
    ///   the band's `n` frequencies spaced evenly from `f_lo` to `f_hi` (the PSD's grid, and the record's Fourier
    ///   frequencies, are both evenly spaced): `mean(x) / sqrt(mean(x^2))`. Exact for the log-log fit, the fit's
    ///   and the record's terms alike (both share it); on the linear scale an approximation, as the weights
    ///   there favour the band's low frequencies.
    pub fn of(band: usize, fit: &BandFit, bounds: &Bounds, scale: FitScale) -> Result<BandLaw, BoundsError> {
        let (f_lo, f_hi) = (fit.f_lo, fit.f_hi);
        if !(fit.a > 0.0 && fit.a.is_finite()) {
            return Err(BoundsError::NotPositive { band, f_lo, f_hi, a: fit.a });
        }
        let dof = match *bounds {
            Bounds::Independent => fit.dfe as f64,
            Bounds::Record { samples, dx_m } => {
                let df = 1.0 / (samples as f64 * dx_m);
                let inside = ((f_hi / df).floor() - (f_lo / df).ceil() + 1.0).max(0.0);
                inside - 2.0
            }
        };
        let t = if dof >= 1.0 { student_t_quantile(0.975, dof) } else { f64::INFINITY };
        let ordered = |lo: f64, v: f64, hi: f64| lo.is_finite() && hi.is_finite() && lo <= v && v <= hi;
        let bad = |what| BoundsError::NotUsable { band, f_lo, f_hi, what };
        if !(ordered(fit.b_bounds.0, fit.b, fit.b_bounds.1) && t.is_finite()) {
            return Err(bad("of b"));
        }
        let se_b = (fit.b_bounds.1 - fit.b_bounds.0) / (2.0 * t);
        let (lo, hi) = fit.a_bounds;
        let se_ln_a = match scale {
            FitScale::LogLog if ordered(lo, fit.a, hi) && lo > 0.0 => (hi / lo).ln() / (2.0 * t),
            FitScale::Linear if ordered(lo, fit.a, hi) => (hi - lo) / (2.0 * t) / fit.a,
            _ => return Err(bad("of a")),
        };
        Ok(BandLaw { ln_a: fit.a.ln(), b: fit.b, se_ln_a, se_b, correlation: even_grid_correlation(f_lo, f_hi, fit.n) })
    }

    /// `(a, b)` from two independent standard normal values.
    pub fn at(&self, z1: f64, z2: f64) -> (f64, f64) {
        let r = self.correlation.clamp(-1.0, 1.0);
        let ln_a = self.ln_a + self.se_ln_a * z1;
        let b = self.b + self.se_b * (r * z1 + (1.0 - r * r).sqrt() * z2);
        (libm::exp(ln_a), b)
    }
}

/// Correlation of a least-squares line's intercept and minus its slope in `x = ln f`, `f` at `n` (at least 2)
/// evenly spaced points from `f_lo` to `f_hi`: `mean(x) / sqrt(mean(x^2))`.
pub fn even_grid_correlation(f_lo: f64, f_hi: f64, n: usize) -> f64 {
    let n = n.max(2);
    let x: Vec<f64> = (0..n).map(|i| libm::log(f_lo + (f_hi - f_lo) * i as f64 / (n - 1) as f64)).collect();
    let mean = x.iter().sum::<f64>() / n as f64;
    let mean_square = x.iter().map(|v| v * v).sum::<f64>() / n as f64;
    if mean_square > 0.0 {
        mean / mean_square.sqrt()
    } else {
        0.0
    }
}

/// `count` PSDs drawn from `fits`' bounds ([`BandLaw::of`]), bands independent, seeded: draw `k` is stream `k`
/// of `seed` (a draw does not depend on how many are made).
pub fn draws_from_bounds(
    fits: &[BandFit],
    bounds: &Bounds,
    scale: FitScale,
    count: usize,
    seed: u64,
) -> Result<Vec<PowerLawPsd>, BoundsError> {
    let laws: Vec<BandLaw> =
        fits.iter().enumerate().map(|(k, f)| BandLaw::of(k, f, bounds, scale)).collect::<Result<_, _>>()?;
    Ok((0..count)
        .map(|k| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(k as u64);
            let bands = fits
                .iter()
                .zip(&laws)
                .map(|(fit, law)| {
                    let (z1, z2) = standard_normal_pair(&mut rng);
                    let (a, b) = law.at(z1, z2);
                    PowerLawBand { f_lo: fit.f_lo, f_hi: fit.f_hi, a, b }
                })
                .collect();
            PowerLawPsd { bands }
        })
        .collect())
}

/// Two independent standard normal values (Box-Muller, libm: the same on every platform).
fn standard_normal_pair(rng: &mut ChaCha8Rng) -> (f64, f64) {
    let unit = |rng: &mut ChaCha8Rng| ((rng.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64);
    let (u1, u2) = (unit(rng), unit(rng));
    let radius = libm::sqrt(-2.0 * libm::log(u1));
    let (s, c) = libm::sincos(2.0 * std::f64::consts::PI * u2);
    (radius * c, radius * s)
}

/// Per band, what a joint sample of fits says about `(ln a, b)`: means, standard deviations, correlation, and
/// the 2.5 and 97.5 % quantiles of `b` (linear interpolation, position `p (n - 1)`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BandSpread {
    pub f_lo: f64,
    pub f_hi: f64,
    pub mean_ln_a: f64,
    pub mean_b: f64,
    pub std_ln_a: f64,
    pub std_b: f64,
    pub correlation: f64,
    pub b_interval: (f64, f64),
}

/// The spread of every band over `members` (all with the same bands; at least two).
pub fn band_spread(members: &[PowerLawPsd]) -> Vec<BandSpread> {
    let Some(first) = members.first() else { return Vec::new() };
    let n = members.len() as f64;
    (0..first.bands.len())
        .map(|k| {
            let la: Vec<f64> = members.iter().map(|m| m.bands[k].a.ln()).collect();
            let mut b: Vec<f64> = members.iter().map(|m| m.bands[k].b).collect();
            let (ma, mb) = (la.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
            let cov = |x: &[f64], mx: f64, y: &[f64], my: f64| {
                x.iter().zip(y).map(|(x, y)| (x - mx) * (y - my)).sum::<f64>() / (n - 1.0).max(1.0)
            };
            let (va, vb, cab) = (cov(&la, ma, &la, ma), cov(&b, mb, &b, mb), cov(&la, ma, &b, mb));
            b.sort_by(f64::total_cmp);
            let q = |p: f64| crate::campaign::quantile(&b, p);
            BandSpread {
                f_lo: first.bands[k].f_lo,
                f_hi: first.bands[k].f_hi,
                mean_ln_a: ma,
                mean_b: mb,
                std_ln_a: va.sqrt(),
                std_b: vb.sqrt(),
                correlation: if va > 0.0 && vb > 0.0 { cab / (va * vb).sqrt() } else { 0.0 },
                b_interval: (q(0.025), q(0.975)),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::noise::standard_normal_into;
    use crate::signal::psd::Spectrum;

    /// Log-log fits of `n` evenly spaced PSD values of `a f^-b` with log-normal noise, one band.
    fn noisy_fits(n: usize, trials: usize) -> Vec<BandFit> {
        let settings = FitSettings { edges: vec![], ..FitSettings::default() };
        let f: Vec<f64> = (0..n).map(|i| 0.002 + 0.038 * i as f64 / (n - 1) as f64).collect();
        (0..trials)
            .map(|t| {
                let mut e = vec![0.0; n];
                standard_normal_into(3, t as u64, &mut e);
                let psd = f.iter().zip(&e).map(|(f, e)| 6e-7 * f.powf(-1.54) * (0.3 * e).exp()).collect();
                fit_bands(&Spectrum { f: f.clone(), psd }, &settings).unwrap().remove(0)
            })
            .collect()
    }

    #[test]
    fn the_drawn_correlation_of_ln_a_and_b_is_the_one_repeated_fits_show() {
        // Over 3000 noisy spectra the fitted (ln a, b) scatter with the correlation the regression's design
        // implies; the closed form from the band's edges must match it (sampling error of a correlation near
        // -0.99 over 3000 pairs: about 3e-4).
        let fits = noisy_fits(60, 3000);
        let members: Vec<PowerLawPsd> = fits.iter().map(|f| psd_of(std::slice::from_ref(f))).collect();
        let seen = band_spread(&members)[0];
        let first = &fits[0];
        let closed = even_grid_correlation(first.f_lo, first.f_hi, first.n);
        assert!(closed < -0.95, "{closed}");
        assert!((seen.correlation - closed).abs() < 2e-3, "{} vs {closed}", seen.correlation);
        // And a fit's bounds give the spread those fits have: its standard errors, on average over the fits (one
        // fit's rest on its own residuals, 58 degrees of freedom: 9 % each), against theirs.
        let laws: Vec<BandLaw> =
            fits.iter().map(|f| BandLaw::of(0, f, &Bounds::Independent, FitScale::LogLog).unwrap()).collect();
        let mean = |v: &dyn Fn(&BandLaw) -> f64| laws.iter().map(v).sum::<f64>() / laws.len() as f64;
        let (se_b, se_ln_a) = (mean(&|l| l.se_b), mean(&|l| l.se_ln_a));
        assert!((se_b / seen.std_b - 1.0).abs() < 0.03, "{se_b} vs {}", seen.std_b);
        assert!((se_ln_a / seen.std_ln_a - 1.0).abs() < 0.03, "{se_ln_a} vs {}", seen.std_ln_a);
    }

    #[test]
    fn draws_from_bounds_have_the_bounds_as_their_95_percent_interval_and_the_correlation() {
        let fit = noisy_fits(60, 1).remove(0);
        let draws =
            draws_from_bounds(std::slice::from_ref(&fit), &Bounds::Independent, FitScale::LogLog, 8000, 2).unwrap();
        let s = band_spread(&draws)[0];
        let law = BandLaw::of(0, &fit, &Bounds::Independent, FitScale::LogLog).unwrap();
        // Normal draws: the 2.5 and 97.5 % quantiles sit at b +- 1.96 se, the bounds at b +- t(dfe) se; with
        // dfe = 58 the two differ by 2 %. Sampling error of a 2.5 % quantile over 8000 draws: about 0.03 se.
        let z = 1.959964;
        for (q, bound) in [(s.b_interval.0, fit.b - z * law.se_b), (s.b_interval.1, fit.b + z * law.se_b)] {
            assert!((q - bound).abs() < 0.08 * law.se_b, "{q} vs {bound}");
        }
        assert!((s.correlation - law.correlation).abs() < 0.005, "{} vs {}", s.correlation, law.correlation);
        assert!((s.mean_b - fit.b).abs() < 0.05 * law.se_b && (s.std_b / law.se_b - 1.0).abs() < 0.03);
        // Reproducible, and draw k the same however many are made.
        let again =
            draws_from_bounds(std::slice::from_ref(&fit), &Bounds::Independent, FitScale::LogLog, 3, 2).unwrap();
        assert_eq!(again[..], draws[..3]);
    }

    #[test]
    fn record_bounds_are_unwound_with_the_fourier_frequencies_degrees_of_freedom() {
        let fit = noisy_fits(60, 1).remove(0);
        // A 5 km record at 0.25 m: Fourier frequencies every 2e-4 1/m, 191 of them in 0.002..0.04.
        let bounds = Bounds::Record { samples: 20_000, dx_m: 0.25 };
        let law = BandLaw::of(0, &fit, &bounds, FitScale::LogLog).unwrap();
        let t = student_t_quantile(0.975, 189.0);
        assert!((law.se_b - (fit.b_bounds.1 - fit.b_bounds.0) / (2.0 * t)).abs() < 1e-15);
        let infinite = BandFit { b_bounds: (f64::NEG_INFINITY, f64::INFINITY), ..fit.clone() };
        let e = BandLaw::of(2, &infinite, &bounds, FitScale::LogLog).unwrap_err();
        assert!(e.to_string().starts_with("band 2 (0.002 to 0.04 1/m): its 95 % bounds of b"), "{e}");
    }

    #[test]
    fn a_bootstrap_draws_whole_span_blocks_reproducibly_and_refuses_a_record_too_short() {
        let mut x = vec![0.0; 20_000];
        standard_normal_into(1, 0, &mut x);
        // Smooth it a little so the AR fit has something to find.
        for t in 1..x.len() {
            x[t] = 0.9 * x[t - 1] + 0.1 * x[t];
        }
        let ar = ArSettings { order: 10, ..ArSettings::default() };
        let fit = FitSettings::for_record(x.len(), 0.25);
        let b = BlockBootstrap::new(&x, 0.25, 50.0, ar, fit.clone(), &BootstrapSettings::default()).unwrap();
        // 5000 m / 10 = 500 m: blocks of 10 spans, 10 a replicate, from 91 starts.
        assert_eq!((b.block_spans(), b.blocks(), b.block_starts()), (10, 10, 91));
        let starts = b.starts(7);
        assert!(starts.iter().all(|s| s % 200 == 0 && s + 2000 <= x.len()), "{starts:?}");
        assert_eq!(b.starts(7), starts);
        assert_ne!(b.starts(8), starts);
        let (r1, r2) = (b.replicate(3).unwrap(), b.replicate(3).unwrap());
        assert_eq!(r1, r2);
        assert_ne!(b.replicate(4).unwrap()[0].b, r1[0].b);
        assert_eq!(r1.len(), 3);
        let short = BootstrapSettings { block_spans: Some(60), ..BootstrapSettings::default() };
        let e = BlockBootstrap::new(&x, 0.25, 50.0, ar, fit.clone(), &short).unwrap_err();
        assert!(e.to_string().contains("holds 100 whole span(s) of 50 m"), "{e}");
        let e = BlockBootstrap::new(&x, 0.25, 0.25, ar, fit, &BootstrapSettings::default()).unwrap_err();
        assert!(e.to_string().starts_with("span 0.25 m"), "{e}");
    }
}
