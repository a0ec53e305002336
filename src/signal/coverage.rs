//! Where a fitted band spans spectrum the record has no content at: a stretch of the band whose PSD falls far
//! below the trend of the rest of the band (a history generated only down to 2 m wavelengths, fitted up to
//! 2 1/m; a low-pass filter in the measuring chain). A power law fitted over such a stretch is bent by it.

use serde::Serialize;

use super::fit::BandFit;
use super::psd::Spectrum;

/// Parts a band is cut into (equal in log frequency) to compare each with the trend of the parts before it.
const PARTS: usize = 8;

/// A stretch of a band that lies `decades` below the band's trend.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EmptyStretch {
    /// The band (0-based) and the stretch, 1/m.
    pub band: usize,
    pub from_f: f64,
    pub to_f: f64,
    pub decades: f64,
}

/// Stretches of the bands of `fits` where `spectrum` lies more than `decades` (in log10) below the line through
/// the medians of the band's first half: each band is cut into eight parts equal in log frequency, a line is
/// fitted to the first four parts' median log PSD, and a later part whose median is further below its
/// extrapolation than `decades` starts a stretch that runs to the band's end. A power law continues its own
/// line, so a true band is never flagged; 3 decades is a thousand times less power than the band's own trend.
pub fn empty_stretches(spectrum: &Spectrum, fits: &[BandFit], decades: f64) -> Vec<EmptyStretch> {
    let mut out = Vec::new();
    for (band, fit) in fits.iter().enumerate() {
        let (lo, hi) = (fit.f_lo.log10(), fit.f_hi.log10());
        let part = |f: f64| (((f.log10() - lo) / (hi - lo)) * PARTS as f64).floor() as usize;
        let mut parts: Vec<Vec<f64>> = vec![Vec::new(); PARTS];
        for (&f, &p) in spectrum.f.iter().zip(&spectrum.psd) {
            if f >= fit.f_lo && f < fit.f_hi && p > 0.0 {
                parts[part(f).min(PARTS - 1)].push(p.log10());
            }
        }
        let medians: Vec<Option<f64>> = parts
            .iter_mut()
            .map(|v| {
                v.sort_by(f64::total_cmp);
                (!v.is_empty()).then(|| v[v.len() / 2])
            })
            .collect();
        let centre = |i: usize| lo + (i as f64 + 0.5) * (hi - lo) / PARTS as f64;
        let known: Vec<(f64, f64)> = (0..PARTS / 2).filter_map(|i| medians[i].map(|m| (centre(i), m))).collect();
        if known.len() < 2 {
            continue;
        }
        let n = known.len() as f64;
        let (mx, my) = (known.iter().map(|p| p.0).sum::<f64>() / n, known.iter().map(|p| p.1).sum::<f64>() / n);
        let sxx: f64 = known.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
        let slope = known.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / sxx;
        let first_empty = (PARTS / 2..PARTS).find_map(|i| {
            let m = medians[i]?;
            let below = my + slope * (centre(i) - mx) - m;
            (below > decades).then_some((i, below))
        });
        if let Some((i, below)) = first_empty {
            let from_f = 10f64.powf(lo + i as f64 * (hi - lo) / PARTS as f64);
            out.push(EmptyStretch { band, from_f, to_f: fit.f_hi, decades: below });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn band(f_lo: f64, f_hi: f64) -> BandFit {
        BandFit {
            f_lo,
            f_hi,
            a: 1.0,
            b: 1.0,
            a_bounds: (1.0, 1.0),
            b_bounds: (1.0, 1.0),
            sse: 0.0,
            rsquare: 1.0,
            adjrsquare: 1.0,
            rmse: 0.0,
            dfe: 1,
            n: 3,
        }
    }

    #[test]
    fn a_cliff_inside_a_band_is_found_and_a_steep_power_law_is_not() {
        let f: Vec<f64> = (0..400).map(|i| 10f64.powf(-3.3 + 3.6 * i as f64 / 399.0)).collect();
        // Table 1's top band (b = 5.84) down to 0.5 1/m, then a floor 8 decades below: a history generated down to
        // 2 m wavelengths.
        let psd: Vec<f64> = f.iter().map(|&x| if x < 0.5 { 2e-13 * x.powf(-5.84) } else { 1e-22 }).collect();
        let s = Spectrum { f, psd: psd.clone() };
        let found = empty_stretches(&s, &[band(0.04, 0.08), band(0.08, 2.0)], 3.0);
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].band, 1);
        assert!(found[0].from_f > 0.45 && found[0].from_f < 0.75 && found[0].decades > 3.0, "{found:?}");
        // The same power law without the floor: nothing, however steep.
        let steep: Vec<f64> = s.f.iter().map(|&x| 2e-13 * x.powf(-12.0)).collect();
        assert!(empty_stretches(&Spectrum { f: s.f.clone(), psd: steep }, &[band(0.08, 2.0)], 3.0).is_empty());
    }
}
