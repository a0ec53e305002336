//! Per speed and quantity, what a campaign's samples say against the ideal catenary.

use serde::{Deserialize, Serialize};

use super::runs::{Collected, RunFailure, SpeedResult};
use super::RunStats;

/// Tukey's boxplot: quartiles by linear interpolation between order statistics (numpy's and MATLAB's
/// `prctile` default for this definition: position `p (n - 1)`), whiskers at the furthest values within 1.5
/// IQR of the box, the rest as outliers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Boxplot {
    pub q1: f64,
    pub median: f64,
    pub q3: f64,
    pub whisker_lo: f64,
    pub whisker_hi: f64,
    pub outliers: Vec<f64>,
}

/// The `p` quantile (0..=1) of sorted `v` by linear interpolation at position `p (n - 1)`.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    let pos = p.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos.fract());
    if i + 1 < sorted.len() {
        sorted[i] + frac * (sorted[i + 1] - sorted[i])
    } else {
        sorted[i]
    }
}

pub fn boxplot(values: &[f64]) -> Option<Boxplot> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let (q1, median, q3) = (quantile(&v, 0.25), quantile(&v, 0.5), quantile(&v, 0.75));
    let (lo, hi) = (q1 - 1.5 * (q3 - q1), q3 + 1.5 * (q3 - q1));
    let inside = v.iter().copied().filter(|&x| x >= lo && x <= hi);
    let whisker_lo = inside.clone().fold(f64::INFINITY, f64::min);
    let whisker_hi = inside.fold(f64::NEG_INFINITY, f64::max);
    let outliers = v.iter().copied().filter(|&x| x < lo || x > hi).collect();
    Some(Boxplot { q1, median, q3, whisker_lo, whisker_hi, outliers })
}

/// A histogram estimate of the PDF of `values` on `bins` equal bins over their range: (bin centre, density),
/// the densities integrating to 1.
pub fn histogram_pdf(values: &[f64], bins: usize) -> Vec<(f64, f64)> {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    if v.is_empty() || bins == 0 {
        return Vec::new();
    }
    let width = if hi > lo { (hi - lo) / bins as f64 } else { 1.0 };
    let mut counts = vec![0usize; bins];
    for &x in &v {
        counts[(((x - lo) / width) as usize).min(bins - 1)] += 1;
    }
    let n = v.len() as f64;
    counts.iter().enumerate().map(|(k, &c)| (lo + (k as f64 + 0.5) * width, c as f64 / (n * width))).collect()
}

/// The two-sided 95 % normal quantile.
pub(crate) const Z95: f64 = 1.959_963_984_540_054;

/// A share of samples with its 95 % Wilson score interval (statsmodels `proportion_confint(method="wilson")`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Share {
    pub count: usize,
    pub of: usize,
    /// `count / of`, 0..=1.
    pub share: f64,
    pub lo: f64,
    pub hi: f64,
}

impl Share {
    /// `count` of `of` (`of` > 0) with the Wilson interval: centre `(p + z^2 / 2n) / (1 + z^2 / n)`, half width
    /// `z sqrt(p (1 - p) / n + z^2 / 4n^2) / (1 + z^2 / n)`. It stays inside 0..=1 and is not empty at 0 or n,
    /// where the normal approximation's is.
    pub fn wilson(count: usize, of: usize) -> Option<Share> {
        if of == 0 || count > of {
            return None;
        }
        let (n, p) = (of as f64, count as f64 / of as f64);
        let z2 = Z95 * Z95;
        let denominator = 1.0 + z2 / n;
        let centre = (p + z2 / (2.0 * n)) / denominator;
        let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denominator;
        Some(Share { count, of, share: p, lo: (centre - half).max(0.0), hi: (centre + half).min(1.0) })
    }

    /// Width of the interval.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
}

/// Sample mean and standard deviation (n - 1); `None` for fewer than two values.
pub fn mean_std(values: &[f64]) -> Option<(f64, f64)> {
    let n = values.len();
    if n < 2 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64;
    Some((mean, var.sqrt()))
}

/// Silverman's rule of thumb as scipy's `gaussian_kde(bw_method="silverman")` applies it in one dimension:
/// `h = s (3 n / 4)^(-1/5)` (about `1.06 s n^(-1/5)`), `s` the sample standard deviation. Normal-reference: right
/// for a unimodal spread like the samples' sigma, too wide for a strongly skewed or two-peaked one.
pub fn silverman_bandwidth(values: &[f64]) -> Option<f64> {
    let (_, s) = mean_std(values)?;
    let h = s * (3.0 * values.len() as f64 / 4.0).powf(-0.2);
    (h > 0.0 && h.is_finite()).then_some(h)
}

/// A Gaussian kernel density estimate of `values` with bandwidth `h`, at `points`.
pub fn kde_at(values: &[f64], h: f64, points: &[f64]) -> Vec<f64> {
    let norm = 1.0 / (values.len() as f64 * h * (2.0 * std::f64::consts::PI).sqrt());
    points
        .iter()
        .map(|&x| norm * values.iter().map(|&v| libm::exp(-0.5 * ((x - v) / h).powi(2))).sum::<f64>())
        .collect()
}

/// A kernel density estimate on `points` equal steps over the values' range widened by three bandwidths.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Density {
    pub bandwidth: f64,
    pub x: Vec<f64>,
    pub density: Vec<f64>,
}

pub fn density(values: &[f64], points: usize) -> Option<Density> {
    let h = silverman_bandwidth(values)?;
    let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let (a, b) = (lo - 3.0 * h, hi + 3.0 * h);
    let step = (b - a) / (points.max(2) - 1) as f64;
    let x: Vec<f64> = (0..points.max(2)).map(|i| a + i as f64 * step).collect();
    let density = kde_at(values, h, &x);
    Some(Density { bandwidth: h, x, density })
}

/// A contact-force statistic of a run, and which way is worse.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Standard deviation of the filtered force, N.
    Sigma,
    /// Mean force, N.
    Fm,
    /// Largest and smallest filtered force, N.
    Fmax,
    Fmin,
    /// Statistical maximum and minimum `Fm +- 3 sigma`, N.
    Fsmax,
    Fsmin,
    /// Largest uplift at the supports, mm.
    Uplift,
    /// Loss of contact, % of the time.
    LossOfContact,
}

impl Quantity {
    pub const ALL: [Quantity; 8] = [
        Quantity::Sigma,
        Quantity::Fm,
        Quantity::Fmax,
        Quantity::Fmin,
        Quantity::Fsmax,
        Quantity::Fsmin,
        Quantity::Uplift,
        Quantity::LossOfContact,
    ];

    pub fn of(self, s: &RunStats) -> f64 {
        match self {
            Quantity::Sigma => s.std_n,
            Quantity::Fm => s.mean_n,
            Quantity::Fmax => s.max_n,
            Quantity::Fmin => s.min_n,
            Quantity::Fsmax => s.mean_n + 3.0 * s.std_n,
            Quantity::Fsmin => s.mean_n - 3.0 * s.std_n,
            Quantity::Uplift => s.max_uplift_mm,
            Quantity::LossOfContact => s.loss_of_contact_percent,
        }
    }

    /// Whether `value` is worse than the ideal catenary's `ideal`: larger for sigma, the maxima, the uplift
    /// and the loss of contact, smaller for the minima; `None` for the mean force, which is neither.
    pub fn worse(self, value: f64, ideal: f64) -> Option<bool> {
        match self {
            Quantity::Fm => None,
            Quantity::Fmin | Quantity::Fsmin => Some(value < ideal),
            _ => Some(value > ideal),
        }
    }
}

/// What the samples at one speed say about one quantity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QuantitySummary {
    pub quantity: Quantity,
    pub ideal: Option<f64>,
    pub boxplot: Option<Boxplot>,
    pub mean: Option<f64>,
    pub std: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The largest and smallest sample over the ideal, % of the ideal.
    pub max_excess_percent: Option<f64>,
    pub min_excess_percent: Option<f64>,
    /// Samples worse than the ideal catenary.
    pub worse_than_ideal: Option<Share>,
    pub density: Option<Density>,
}

/// The EN 50367 limits a run is tested against (AC lines; REFERENCE.md section 4), in [`Exceedances`]' field
/// order: Fmax over 350 N, Fm + 3 sigma over 350 N, sigma over 0.3 Fm, Fm - 3 sigma below 0.
pub const EXCEEDANCE_TESTS: [fn(&RunStats) -> bool; 4] = [
    |s| s.max_n > 350.0,
    |s| s.mean_n + 3.0 * s.std_n > 350.0,
    |s| s.std_n > 0.3 * s.mean_n,
    |s| s.mean_n - 3.0 * s.std_n < 0.0,
];

/// Shares of samples beyond the EN 50367 limits (AC lines; REFERENCE.md section 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Exceedances {
    /// Fmax over 350 N, Fsmax over 350 N, sigma over 0.3 Fm, Fsmin below 0.
    pub fmax_over_350_n: Option<Share>,
    pub fsmax_over_350_n: Option<Share>,
    pub sigma_over_0_3_fm: Option<Share>,
    pub fsmin_below_0: Option<Share>,
}

/// One speed of a campaign, summarised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedSummary {
    pub speed_kmh: f64,
    pub ideal: Option<RunStats>,
    pub samples: usize,
    pub failed: usize,
    pub quantities: Vec<QuantitySummary>,
    pub exceedances: Exceedances,
}

/// Points of each kernel density estimate.
const DENSITY_POINTS: usize = 200;

impl SpeedSummary {
    pub fn of(result: &SpeedResult, failed: usize) -> Self {
        let n = result.samples.len();
        let share =
            |test: &dyn Fn(&RunStats) -> bool| Share::wilson(result.samples.iter().filter(|s| test(s)).count(), n);
        let quantities = Quantity::ALL
            .iter()
            .map(|&q| {
                let values: Vec<f64> = result.samples.iter().map(|s| q.of(s)).filter(|v| v.is_finite()).collect();
                let ideal = result.ideal.map(|s| q.of(&s));
                let (lo, hi) =
                    values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
                let (min, max) = if values.is_empty() { (None, None) } else { (Some(lo), Some(hi)) };
                let excess =
                    |v: Option<f64>| v.zip(ideal).filter(|(_, i)| *i != 0.0).map(|(v, i)| 100.0 * (v - i) / i.abs());
                // The mean force has no worse side: no share for it.
                let worse = ideal.filter(|_| q != Quantity::Fm).and_then(|i| {
                    Share::wilson(values.iter().filter(|&&v| q.worse(v, i) == Some(true)).count(), values.len())
                });
                let ms = mean_std(&values);
                QuantitySummary {
                    quantity: q,
                    ideal,
                    boxplot: boxplot(&values),
                    mean: ms.map(|m| m.0),
                    std: ms.map(|m| m.1),
                    min,
                    max,
                    max_excess_percent: excess(max),
                    min_excess_percent: excess(min),
                    worse_than_ideal: worse,
                    density: density(&values, DENSITY_POINTS),
                }
            })
            .collect();
        let [fmax_over_350_n, fsmax_over_350_n, sigma_over_0_3_fm, fsmin_below_0] =
            EXCEEDANCE_TESTS.map(|test| share(&test));
        SpeedSummary {
            speed_kmh: result.speed_kmh,
            ideal: result.ideal,
            samples: n,
            failed,
            quantities,
            exceedances: Exceedances { fmax_over_350_n, fsmax_over_350_n, sigma_over_0_3_fm, fsmin_below_0 },
        }
    }

    pub fn quantity(&self, q: Quantity) -> &QuantitySummary {
        self.quantities.iter().find(|s| s.quantity == q).expect("every quantity is summarised")
    }
}

/// A campaign summarised speed by speed, with its failed runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignSummary {
    pub speeds: Vec<SpeedSummary>,
    pub failures: Vec<RunFailure>,
    /// The widest 95 % interval of any share worse than ideal or exceedance, at this campaign's size.
    pub widest_interval: Option<f64>,
}

impl CampaignSummary {
    pub fn of(collected: &Collected) -> Self {
        let speeds: Vec<SpeedSummary> = collected
            .speeds
            .iter()
            .map(|r| {
                let failed = collected.failures.iter().filter(|f| f.speed_kmh == r.speed_kmh).count();
                SpeedSummary::of(r, failed)
            })
            .collect();
        let widest = speeds
            .iter()
            .flat_map(|s| {
                let e = &s.exceedances;
                let shares = s.quantities.iter().filter_map(|q| q.worse_than_ideal);
                shares.chain(
                    [e.fmax_over_350_n, e.fsmax_over_350_n, e.sigma_over_0_3_fm, e.fsmin_below_0].into_iter().flatten(),
                )
            })
            .map(|s| s.width())
            .fold(None, |m: Option<f64>, w| Some(m.map_or(w, |m| m.max(w))));
        CampaignSummary { speeds, failures: collected.failures.clone(), widest_interval: widest }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture() -> serde_json::Value {
        serde_json::from_str(include_str!("../../tests/fixtures/summary.json")).unwrap()
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    #[test]
    fn quartiles_mean_std_and_the_kernel_density_match_numpy_and_scipy() {
        // tests/fixtures/make_summary_fixtures.py: numpy percentiles (linear), mean, std (ddof 1); scipy
        // gaussian_kde(bw_method="silverman"). The same formulas in the same order of magnitude: agreement to
        // rounding, 1e-12 relative.
        let f = fixture();
        let v: Vec<f64> = f["values"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        let b = boxplot(&v).unwrap();
        let p = &f["percentiles"];
        for (ours, theirs) in [(b.q1, &p["q1"]), (b.median, &p["median"]), (b.q3, &p["q3"])] {
            assert!(close(ours, theirs.as_f64().unwrap(), 1e-12), "{ours} vs {theirs}");
        }
        let (mean, std) = mean_std(&v).unwrap();
        assert!(close(mean, f["mean"].as_f64().unwrap(), 1e-12) && close(std, f["std"].as_f64().unwrap(), 1e-12));
        let h = silverman_bandwidth(&v).unwrap();
        assert!(close(h, f["kde"]["bandwidth"].as_f64().unwrap(), 1e-12), "{h}");
        let points: Vec<f64> = f["kde"]["points"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        let theirs: Vec<f64> = f["kde"]["density"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        for (ours, theirs) in kde_at(&v, h, &points).iter().zip(&theirs) {
            assert!((ours - theirs).abs() <= 1e-12 * theirs.max(1e-6), "{ours} vs {theirs}");
        }
        // The estimate on its own grid integrates to 1 (trapezoid over +-3 bandwidths beyond the data: the tails
        // hold under 0.3 % of the mass).
        let d = density(&v, 400).unwrap();
        let step = d.x[1] - d.x[0];
        let area: f64 = d.density.windows(2).map(|w| 0.5 * (w[0] + w[1]) * step).sum();
        assert!((area - 1.0).abs() < 3e-3, "{area}");
    }

    #[test]
    fn wilson_intervals_match_statsmodels() {
        for case in fixture()["wilson"].as_array().unwrap() {
            let (k, n) = (case["k"].as_u64().unwrap() as usize, case["n"].as_u64().unwrap() as usize);
            let s = Share::wilson(k, n).unwrap();
            let (lo, hi) = (case["lo"].as_f64().unwrap(), case["hi"].as_f64().unwrap());
            assert!((s.lo - lo).abs() < 1e-12 && (s.hi - hi).abs() < 1e-12, "{k}/{n}: {s:?} vs {lo}-{hi}");
        }
        assert_eq!(Share::wilson(1, 0), None);
        assert_eq!(Share::wilson(3, 2), None);
    }

    fn stats(sigma: f64, max: f64) -> RunStats {
        RunStats {
            mean_n: 150.0,
            std_n: sigma,
            max_n: max,
            min_n: 60.0,
            loss_of_contact_percent: 0.0,
            max_uplift_mm: 50.0,
        }
    }

    #[test]
    fn shares_worse_than_ideal_and_exceedances_count_the_right_side() {
        let r = SpeedResult {
            speed_kmh: 370.0,
            ideal: Some(stats(40.0, 300.0)),
            samples: vec![stats(38.0, 290.0), stats(41.0, 360.0), stats(45.0, 340.0), stats(52.0, 355.0)],
            indices: vec![0, 1, 2, 3],
        };
        let s = SpeedSummary::of(&r, 1);
        let sigma = s.quantity(Quantity::Sigma);
        assert_eq!(sigma.worse_than_ideal.map(|w| (w.count, w.of)), Some((3, 4)));
        assert_eq!(sigma.max, Some(52.0));
        assert!(close(sigma.max_excess_percent.unwrap(), 30.0, 1e-12));
        assert!(close(sigma.min_excess_percent.unwrap(), -5.0, 1e-12));
        // Fsmin = 150 - 3 sigma: lower is worse, so the samples with a larger sigma are the worse ones.
        let fsmin = s.quantity(Quantity::Fsmin);
        assert_eq!(fsmin.worse_than_ideal.map(|w| w.count), Some(3));
        assert_eq!(s.quantity(Quantity::Fm).worse_than_ideal, None, "the mean force is neither better nor worse");
        let e = &s.exceedances;
        assert_eq!(e.fmax_over_350_n.map(|w| w.count), Some(2));
        // Fsmax = 150 + 3 sigma is over 350 N for sigma over 66.7 N: none; sigma over 0.3 Fm = 45 N: one (52 N);
        // Fsmin = 150 - 3 sigma below 0 for sigma over 50 N: the same one.
        assert_eq!(e.fsmax_over_350_n.map(|w| w.count), Some(0));
        assert_eq!(e.sigma_over_0_3_fm.map(|w| w.count), Some(1));
        assert_eq!(e.fsmin_below_0.map(|w| w.count), Some(1));
        assert_eq!((s.samples, s.failed), (4, 1));
    }

    #[test]
    fn quartiles_follow_the_linear_interpolation_definition() {
        // numpy.percentile([1, 2, 3, 4], [25, 50, 75]) = 1.75, 2.5, 3.25.
        let b = boxplot(&[4.0, 1.0, 3.0, 2.0]).unwrap();
        assert_eq!((b.q1, b.median, b.q3), (1.75, 2.5, 3.25));
        assert_eq!((b.whisker_lo, b.whisker_hi), (1.0, 4.0));
        assert!(b.outliers.is_empty());
        // An outlier beyond 1.5 IQR is listed and the whisker stops at the last value inside.
        let b = boxplot(&[1.0, 2.0, 3.0, 4.0, 5.0, 100.0]).unwrap();
        assert_eq!(b.outliers, vec![100.0]);
        assert_eq!(b.whisker_hi, 5.0);
        assert_eq!(boxplot(&[]), None);
    }

    #[test]
    fn the_histogram_pdf_integrates_to_one() {
        let v: Vec<f64> = (0..1000).map(|i| ((i * 7919) % 1000) as f64 / 10.0).collect();
        let pdf = histogram_pdf(&v, 20);
        let width = pdf[1].0 - pdf[0].0;
        let area: f64 = pdf.iter().map(|p| p.1 * width).sum();
        assert!((area - 1.0).abs() < 1e-12, "{area}");
        // Uniform values: every bin near 1 / range.
        assert!(pdf.iter().all(|p| (p.1 - 1.0 / 99.9).abs() < 0.002), "{pdf:?}");
    }
}
