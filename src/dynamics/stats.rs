//! Contact-force statistics over the analysis section (EN 50318 / EN 50367 quantities).

use serde::Serialize;

/// The eight EN 50318 quantities (plus the sample count).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ForceStats {
    /// Mean of the filtered force, N.
    pub mean: f64,
    /// Standard deviation of the filtered force (population, divisor n), N.
    pub std: f64,
    /// `mean + 3 std`, N.
    pub stat_max: f64,
    /// `mean - 3 std`, N.
    pub stat_min: f64,
    /// Largest and smallest filtered force, N.
    pub max: f64,
    pub min: f64,
    /// Share of time steps with no contact (unfiltered force zero), %.
    pub loss_of_contact_percent: f64,
    /// Largest contact-wire rise at the registration points of the section (ends included), over the run, m.
    pub max_uplift: f64,
    pub samples: usize,
}

impl ForceStats {
    /// Statistics of `filtered` (and `raw` for contact loss) over the samples for which `keep` holds.
    pub fn of(filtered: &[f64], raw: &[f64], keep: impl Fn(usize) -> bool, max_uplift: f64) -> Option<Self> {
        let idx: Vec<usize> = (0..filtered.len()).filter(|&i| keep(i)).collect();
        if idx.is_empty() {
            return None;
        }
        let n = idx.len() as f64;
        let mean = idx.iter().map(|&i| filtered[i]).sum::<f64>() / n;
        let var = idx.iter().map(|&i| (filtered[i] - mean).powi(2)).sum::<f64>() / n;
        let std = var.sqrt();
        let (min, max) = idx
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &i| (lo.min(filtered[i]), hi.max(filtered[i])));
        let lost = idx.iter().filter(|&&i| raw[i] <= 0.0).count() as f64;
        Some(ForceStats {
            mean,
            std,
            stat_max: mean + 3.0 * std,
            stat_min: mean - 3.0 * std,
            max,
            min,
            loss_of_contact_percent: 100.0 * lost / n,
            max_uplift,
            samples: idx.len(),
        })
    }
}
