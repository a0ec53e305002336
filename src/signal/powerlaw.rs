//! The band-wise power-law PSD of the paper, `S(f) = a / f^b` in each band of spatial frequency, and its
//! Table 1 preset.

use serde::{Deserialize, Serialize};

use crate::limits::OutOfRange;

/// One band: `S(f) = a / f^b` for `f_lo <= f < f_hi` (1/m; S in m^2/(1/m)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PowerLawBand {
    pub f_lo: f64,
    pub f_hi: f64,
    pub a: f64,
    pub b: f64,
}

/// A PSD made of power-law bands that tile a frequency range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PowerLawPsd {
    pub bands: Vec<PowerLawBand>,
}

impl PowerLawPsd {
    /// The paper's Table 1 (Song et al.): bands at 0.04 and 0.08 1/m, meeting continuously there. The
    /// outer edges are those of the generation range: 1/2000 1/m (2 km wavelength) and 2 1/m (Nyquist at
    /// 0.25 m sampling).
    pub fn song2020() -> Self {
        PowerLawPsd {
            bands: vec![
                PowerLawBand { f_lo: 1.0 / 2000.0, f_hi: 0.04, a: 6.135e-7, b: 1.54 },
                PowerLawBand { f_lo: 0.04, f_hi: 0.08, a: 4.494e-15, b: 7.358 },
                PowerLawBand { f_lo: 0.08, f_hi: 2.0, a: 2.084e-13, b: 5.84 },
            ],
        }
    }

    /// A preset by name (`song2020`).
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "song2020" => Some(Self::song2020()),
            _ => None,
        }
    }

    /// Every band's edges and parameters usable for sampling: 1 to 50 bands, `0 < f_lo < f_hi`, `a >= 0` and
    /// `b` finite, with `S(f)` finite over the band.
    pub fn validate(&self) -> Result<(), OutOfRange> {
        let bad = |quantity: String, value: f64, range: &str, reason: &str| OutOfRange {
            quantity,
            value: crate::limits::number(value),
            range: range.to_owned(),
            reason: reason.to_owned(),
        };
        if self.bands.is_empty() || self.bands.len() > 50 {
            let n = self.bands.len() as f64;
            return Err(bad("PSD bands".into(), n, "1 to 50 bands", "a fit has one band per frequency range"));
        }
        for (i, band) in self.bands.iter().enumerate() {
            let name = |what: &str| format!("PSD band {} {what}", i + 1);
            if !(band.f_lo.is_finite() && band.f_lo > 0.0) {
                return Err(bad(name("lower edge (1/m)"), band.f_lo, "above 0", "a power law is infinite at f = 0"));
            }
            if !(band.f_hi.is_finite() && band.f_hi > band.f_lo) {
                return Err(bad(name("upper edge (1/m)"), band.f_hi, "above the lower edge", "a band has width"));
            }
            if !(band.a.is_finite() && band.a >= 0.0) {
                return Err(bad(name("a"), band.a, "0 or more, finite", "a PSD is not negative"));
            }
            let ends = [band.f_lo, band.f_hi].map(|f| band.a * f.powf(-band.b));
            if !(band.b.is_finite() && ends.iter().all(|v| v.is_finite())) {
                return Err(bad(name("b"), band.b, "a finite exponent", "S(f) must stay finite over the band"));
            }
        }
        Ok(())
    }

    /// `S(f)`, 0 outside the bands. The last band includes its upper edge.
    pub fn at(&self, f: f64) -> f64 {
        let last = self.bands.len().saturating_sub(1);
        self.bands
            .iter()
            .enumerate()
            .find(|(i, band)| f >= band.f_lo && (f < band.f_hi || (*i == last && f <= band.f_hi)))
            .map_or(0.0, |(_, band)| band.a * f.powf(-band.b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_1_bands_meet_at_their_edges_and_give_the_stated_rms() {
        let p = PowerLawPsd::song2020();
        for w in p.bands.windows(2) {
            let (left, right) = (w[0].a * w[0].f_hi.powf(-w[0].b), w[1].a * w[1].f_lo.powf(-w[1].b));
            // Table 1 gives three or four significant digits: continuity holds to about 1 %.
            assert!((left / right - 1.0).abs() < 0.02, "{left:e} vs {right:e}");
        }
        // REFERENCE.md: about 8 mm RMS over 1/2000..0.5 1/m, 2.7 mm between 25 and 100 m wavelength.
        let rms = |lo: f64, hi: f64| {
            let n = 200_000;
            let (l, h) = (lo.ln(), hi.ln());
            let step = (h - l) / n as f64;
            // Integrate S(f) df in log f: sum S(f) f dln f.
            ((0..n).map(|k| (l + (k as f64 + 0.5) * step).exp()).map(|f| p.at(f) * f).sum::<f64>() * step).sqrt()
        };
        let total = rms(1.0 / 2000.0, 0.5);
        let mid = rms(0.01, 0.04);
        assert!((total - 0.008).abs() < 0.001, "{total}");
        assert!((mid - 0.0027).abs() < 0.0003, "{mid}");
    }
}
