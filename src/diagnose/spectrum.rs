//! The prediction in the spectrum: the band-wise power law (the model's PSD of the irregularity) against the
//! PSD of the record's CUE (the held points' heights, joined by straight lines, overlaps cut out).
//!
//! The power law is fitted to the Burg AR(100) PSD (the tool's default estimate) and judged against the Welch
//! periodogram, which keeps narrow lines: per band, the RMS of `log10(Welch / fit)`; and every bin whose
//! ratio to the fit is too large for a Welch estimate of a power-law process (a chi-square with twice the
//! segments' degrees of freedom, Bonferroni over the bins at p = 0.001) is a line, tied to the span, half
//! span, a harmonic of the span or the double dropper interval when it sits within two bins of one, to none
//! otherwise. Lines are sought at wavelengths over two dropper intervals only: the CUE joins points a dropper
//! interval apart and holds nothing shorter (there, only the straight lines' own spectrum).

use serde::{Deserialize, Serialize};

use crate::signal::fit::{fit_bands, BandFit, FitSettings};
use crate::signal::powerlaw::{PowerLawBand, PowerLawPsd};
use crate::signal::psd::{ar_model, welch, ArSettings, FrequencyGrid, Spectrum};
use crate::signal::stats::chi_square_sf;

/// One band's error: RMS of `log10(Welch / fit)` over its Welch bins.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BandError {
    pub f_lo: f64,
    /// Infinite for the last band (open above); `null` in JSON, which has no infinity.
    #[serde(with = "open_above")]
    pub f_hi: f64,
    pub log10_rms: f64,
}

/// An upper band edge through JSON: infinity (open above) as `null` and back.
mod open_above {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(value: &f64, s: S) -> Result<S::Ok, S::Error> {
        value.is_finite().then_some(*value).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

/// A spectral line standing above the fitted background.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Line {
    pub wavelength_m: f64,
    /// Welch power over the fit.
    pub ratio: f64,
    pub p_value: f64,
    /// `span`, `half_span`, `span_harmonic_K`, `double_dropper_interval` or `none`.
    pub tied_to: String,
}

/// The spectrum level of one CUE.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpectrumLevel {
    pub fits: Vec<BandFit>,
    pub bands: Vec<BandError>,
    pub lines: Vec<Line>,
    /// The mean of the bands' errors.
    pub log10_rms: f64,
    /// The Welch periodogram the errors and lines are read from.
    pub welch: Spectrum,
}

/// The CUE on the record's grid: straight lines between the held points `(x, h)`, each tension section's
/// stretch (sample ranges) on its own, joined end to end.
pub fn cue(x0: f64, dx: f64, points: &[(f64, f64)], sections: &[std::ops::Range<usize>]) -> Vec<f64> {
    let mut out = Vec::new();
    for s in sections {
        let inside: Vec<(f64, f64)> = points
            .iter()
            .copied()
            .filter(|&(x, _)| x >= x0 + s.start as f64 * dx && x <= x0 + (s.end - 1) as f64 * dx)
            .collect();
        if inside.len() < 2 {
            continue;
        }
        let mut j = 0;
        for i in s.clone() {
            let x = x0 + i as f64 * dx;
            if x < inside[0].0 || x > inside[inside.len() - 1].0 {
                continue;
            }
            while j + 2 < inside.len() && inside[j + 1].0 < x {
                j += 1;
            }
            let ((xa, ha), (xb, hb)) = (inside[j], inside[j + 1]);
            out.push(ha + (hb - ha) * (x - xa) / (xb - xa));
        }
    }
    let mean = out.iter().sum::<f64>() / out.len().max(1) as f64;
    out.iter().map(|v| v - mean).collect()
}

/// The level's figures for `signal` (a CUE every `dx`), given the layout's span and dropper interval.
pub fn spectrum_level(signal: &[f64], dx: f64, span_m: f64, interval_m: f64) -> Option<SpectrumLevel> {
    let segment = 2048.min(signal.len() / 2).max(64);
    if signal.len() < 2 * segment.min(256) {
        return None;
    }
    let (model, _) = ar_model(signal, dx, &ArSettings::default()).ok()?;
    let ar = model.spectrum_on(&FrequencyGrid::default(), signal.len());
    let settings = FitSettings::for_record(signal.len(), dx);
    let fits = fit_bands(&ar, &settings).ok()?;
    let law = PowerLawPsd {
        bands: fits.iter().map(|b| PowerLawBand { f_lo: b.f_lo, f_hi: b.f_hi, a: b.a, b: b.b }).collect(),
    };
    let w = welch(signal, dx, segment).ok()?;
    // Welch with 50 % overlap: about 2 (segments) degrees of freedom, the overlap's correlation discounted.
    let segments = ((signal.len() - segment) / (segment / 2) + 1) as f64;
    let dof = (2.0 * segments * 0.9).round().max(2.0) as usize;
    let df = w.f.get(1).copied().unwrap_or(1.0) - w.f.first().copied().unwrap_or(0.0);
    let usable: Vec<usize> =
        (1..w.f.len()).filter(|&k| w.f[k] > 0.0 && law.at(w.f[k]) > 0.0 && w.psd[k] > 0.0).collect();
    let edges: Vec<f64> =
        std::iter::once(0.0).chain(settings.edges.iter().copied()).chain(std::iter::once(f64::INFINITY)).collect();
    let bands: Vec<BandError> = edges
        .windows(2)
        .map(|e| {
            let logs: Vec<f64> = usable
                .iter()
                .filter(|&&k| w.f[k] > e[0] && w.f[k] <= e[1])
                .map(|&k| libm::log10(w.psd[k] / law.at(w.f[k])))
                .collect();
            BandError {
                f_lo: e[0],
                f_hi: e[1],
                log10_rms: (logs.iter().map(|v| v * v).sum::<f64>() / logs.len().max(1) as f64).sqrt(),
            }
        })
        .collect();
    // The CUE joins points a dropper interval apart: it holds nothing shorter than two intervals.
    let limit = 0.5 / interval_m;
    let searched: Vec<usize> = usable.iter().copied().filter(|&k| w.f[k] < limit).collect();
    let threshold = 0.001 / searched.len().max(1) as f64;
    let ties = [("span", 1.0 / span_m), ("half_span", 2.0 / span_m), ("double_dropper_interval", 0.5 / interval_m)];
    let mut lines: Vec<Line> = searched
        .iter()
        .filter(|&&k| k > 0 && k + 1 < w.psd.len())
        .filter(|&&k| w.psd[k] >= w.psd[k - 1] && w.psd[k] >= w.psd[k + 1])
        .filter_map(|&k| {
            let ratio = w.psd[k] / law.at(w.f[k]);
            let p = chi_square_sf(ratio * dof as f64, dof);
            (p < threshold).then(|| {
                let harmonic = (w.f[k] * span_m).round();
                let tied_to = ties
                    .iter()
                    .find(|(_, f)| (w.f[k] - f).abs() <= 2.0 * df)
                    .map(|(name, _)| name.to_string())
                    .or_else(|| {
                        ((w.f[k] - harmonic / span_m).abs() <= 2.0 * df && harmonic >= 1.0)
                            .then(|| format!("span_harmonic_{harmonic}"))
                    })
                    .unwrap_or_else(|| "none".to_owned());
                Line { wavelength_m: 1.0 / w.f[k], ratio, p_value: p, tied_to }
            })
        })
        .collect();
    lines.sort_by(|a, b| b.ratio.total_cmp(&a.ratio));
    let log10_rms = bands.iter().map(|b| b.log10_rms).sum::<f64>() / bands.len().max(1) as f64;
    Some(SpectrumLevel { fits, bands, lines, log10_rms, welch: w })
}
