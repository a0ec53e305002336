//! What each IMF holds, in physical units, and which IMFs to keep.

use serde::{Deserialize, Serialize};

use super::emd::Decomposition;
use super::extrema::{find_extrema_into, zero_crossings};

/// One IMF's physical description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImfStats {
    /// 1-based, as the paper numbers them.
    pub index: usize,
    /// Record length over half the number of extrema (one maximum and one minimum per wave), m;
    /// infinite for an IMF without extrema (`null` in JSON).
    #[serde(with = "infinite_as_null")]
    pub mean_wavelength_m: f64,
    /// Mean square, m^2.
    pub mean_square_m2: f64,
    /// Share of the summed mean squares of all IMFs and the residue.
    pub energy_fraction: f64,
    pub extrema: usize,
    pub zero_crossings: usize,
}

/// An IMF without extrema has an infinite wavelength, which JSON cannot write: `null` there, read back as
/// infinite (so that a worker's reply keeps such an IMF among the long ones).
mod infinite_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(value: &f64, s: S) -> Result<S::Ok, S::Error> {
        value.is_finite().then_some(*value).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

/// Stats of every IMF of `d` for sampling interval `dx_m`.
pub fn imf_stats(d: &Decomposition, dx_m: f64) -> Vec<ImfStats> {
    let n = d.residue.len();
    let length = n as f64 * dx_m;
    let mean_square = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>() / n.max(1) as f64;
    let total: f64 = d.imfs.iter().map(|v| mean_square(v)).sum::<f64>() + mean_square(&d.residue);
    let (mut max, mut min) = (Vec::new(), Vec::new());
    d.imfs
        .iter()
        .enumerate()
        .map(|(k, v)| {
            find_extrema_into(v, &mut max, &mut min);
            let extrema = max.len() + min.len();
            let ms = mean_square(v);
            ImfStats {
                index: k + 1,
                mean_wavelength_m: if extrema == 0 { f64::INFINITY } else { 2.0 * length / extrema as f64 },
                mean_square_m2: ms,
                energy_fraction: if total > 0.0 { ms / total } else { 0.0 },
                extrema,
                zero_crossings: zero_crossings(v),
            }
        })
        .collect()
}

/// Which IMFs go into the cleaned record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "rule")]
pub enum ImfSelection {
    /// Keep IMFs whose mean wavelength is at least this long (m), and the residue. Stated in metres because an
    /// IMF's index means a different wavelength at every sampling interval.
    MinWavelength { metres: f64 },
    /// Keep exactly these IMFs (1-based, as the paper numbers them), and the residue.
    Indices { keep: Vec<usize> },
}

impl Default for ImfSelection {
    fn default() -> Self {
        ImfSelection::MinWavelength { metres: DEFAULT_MIN_WAVELENGTH_M }
    }
}

/// Default shortest kept wavelength, m: about half the nominal dropper interval (8.25 m), the shortest
/// wavelength that still shapes the wire between two dropper points; shorter IMFs hold sensor noise and
/// spikes. See `docs/validation.md` (IMF selection) for the measurements behind it.
pub const DEFAULT_MIN_WAVELENGTH_M: f64 = 4.0;

impl ImfSelection {
    /// 0-based indices of the IMFs kept.
    pub fn kept(&self, stats: &[ImfStats]) -> Vec<usize> {
        match self {
            ImfSelection::MinWavelength { metres } => {
                stats.iter().filter(|s| s.mean_wavelength_m >= *metres).map(|s| s.index - 1).collect()
            }
            ImfSelection::Indices { keep } => {
                keep.iter().filter(|&&k| k >= 1 && k <= stats.len()).map(|k| k - 1).collect()
            }
        }
    }
}
