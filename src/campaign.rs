//! The Monte Carlo campaign (the paper's section V): at each speed, the ideal catenary and `samples` irregular
//! ones (sample `first_seed + k` of a PSD), each run reduced to its contact-force statistics, summarised per
//! speed as boxplots and PDFs beside the ideal catenary's value and the EN 50367 criteria.

use serde::{Deserialize, Serialize};

use crate::catenary::CatenaryDesign;
pub use crate::dynamics::run::RunStats;
use crate::dynamics::run::{Criterion, RunError, RunIrregularity, RunRequest};
use crate::dynamics::{self, DynamicsError, Pantograph};
use crate::limits::{self, OutOfRange};
use crate::signal::powerlaw::PowerLawPsd;

/// A campaign: the design and pantograph it runs (checked once, by [`CampaignPlan::check`]), its speeds, and
/// the irregular samples per speed (sample k has seed `first_seed + k` at every speed: common random numbers).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignPlan {
    /// The catenary: a preset, a design file, or a corrected model from `cwi diagnose`.
    pub design: CatenaryDesign,
    pub pantograph: Pantograph,
    pub speeds_kmh: Vec<f64>,
    /// Irregular catenaries per speed.
    pub samples: usize,
    pub psd: PowerLawPsd,
    pub first_seed: u64,
    pub target_force: bool,
    /// Run speeds at or above the contact wire's wave speed (refused otherwise).
    #[serde(default)]
    pub above_wave_speed: bool,
}

/// Why a campaign cannot run as planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CampaignError {
    #[error(transparent)]
    Limit(#[from] OutOfRange),
    #[error("at {} km/h: {error}", crate::limits::number(*speed_kmh))]
    Speed { speed_kmh: f64, error: DynamicsError },
    #[error(transparent)]
    Run(#[from] RunError),
}

/// One run of a campaign: its speed (index into the plan's speeds) and sample (`None`: the ideal catenary).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct RunKey {
    pub speed: usize,
    pub sample: Option<usize>,
}

impl CampaignPlan {
    /// Every limit the plan's runs depend on: speeds (count, range, wave speed), samples, seeds, design,
    /// pantograph and PSD.
    pub fn check(&self) -> Result<(), CampaignError> {
        let speeds = self.speeds_kmh.len() as u64;
        limits::check_count("speeds", speeds, limits::MAX_SPEEDS as u64, "one run per sample at each speed")?;
        limits::check_count(
            "samples",
            self.samples as u64,
            limits::MAX_SAMPLES as u64,
            "irregular catenaries per speed",
        )?;
        limits::check_seeds(self.first_seed, self.samples as u64)?;
        self.design.validate().map_err(RunError::from)?;
        self.pantograph.validate().map_err(RunError::from)?;
        self.psd.validate()?;
        for &speed_kmh in &self.speeds_kmh {
            dynamics::check_speed(&self.design, speed_kmh / 3.6, self.above_wave_speed)
                .map_err(|error| CampaignError::Speed { speed_kmh, error })?;
        }
        Ok(())
    }

    /// Every run, speed by speed, the ideal catenary first; checked first.
    pub fn runs(&self) -> Result<Vec<(RunKey, RunRequest)>, CampaignError> {
        self.check()?;
        let mut out = Vec::with_capacity(self.speeds_kmh.len() * (self.samples + 1));
        for (s, &speed_kmh) in self.speeds_kmh.iter().enumerate() {
            for sample in std::iter::once(None).chain((0..self.samples).map(Some)) {
                let request = RunRequest {
                    design: self.design.clone(),
                    pantograph: self.pantograph.clone(),
                    speed_kmh,
                    // Seeds cannot overflow: `check_seeds` above.
                    irregularity: match sample {
                        None => RunIrregularity::None,
                        Some(k) => RunIrregularity::Sampled { psd: self.psd.clone(), seed: self.first_seed + k as u64 },
                    },
                    target_force: self.target_force,
                    above_wave_speed: self.above_wave_speed,
                };
                out.push((RunKey { speed: s, sample }, request));
            }
        }
        Ok(out)
    }

    /// Per-speed results of `runs`, in sample order whatever order they come in, with each failure's reason
    /// beside its run.
    pub fn collect<E: std::fmt::Display>(
        &self,
        runs: impl IntoIterator<Item = (RunKey, Result<RunStats, E>)>,
    ) -> Collected {
        let mut runs: Vec<_> = runs.into_iter().collect();
        runs.sort_by_key(|(key, _)| *key);
        let mut out = Collected { speeds: self.empty_results(), failures: Vec::new() };
        for (key, result) in runs {
            out.add(self, key, result);
        }
        out
    }

    /// One empty result per speed.
    pub fn empty_results(&self) -> Vec<SpeedResult> {
        self.speeds_kmh.iter().map(|&v| SpeedResult { speed_kmh: v, ..SpeedResult::default() }).collect()
    }
}

/// Runs gathered per speed, and the runs that failed with their reasons.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Collected {
    pub speeds: Vec<SpeedResult>,
    pub failures: Vec<RunFailure>,
}

/// A run that failed: which, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunFailure {
    pub speed_kmh: f64,
    /// `None`: the ideal catenary.
    pub sample: Option<usize>,
    pub seed: u64,
    pub reason: String,
}

impl std::fmt::Display for RunFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.sample {
            None => write!(f, "{} km/h, the ideal catenary: {}", self.speed_kmh, self.reason),
            Some(k) => write!(f, "{} km/h, sample {k} (seed {}): {}", self.speed_kmh, self.seed, self.reason),
        }
    }
}

impl Collected {
    /// Files one run's result under its speed, or its failure.
    pub fn add<E: std::fmt::Display>(&mut self, plan: &CampaignPlan, key: RunKey, result: Result<RunStats, E>) {
        match result {
            Ok(stats) => match key.sample {
                None => self.speeds[key.speed].ideal = Some(stats),
                Some(_) => self.speeds[key.speed].samples.push(stats),
            },
            Err(e) => self.failures.push(RunFailure {
                speed_kmh: plan.speeds_kmh[key.speed],
                sample: key.sample,
                seed: plan.first_seed.saturating_add(key.sample.unwrap_or(0) as u64),
                reason: e.to_string(),
            }),
        }
    }
}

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

/// What a campaign found at one speed.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SpeedResult {
    pub speed_kmh: f64,
    pub ideal: Option<RunStats>,
    pub samples: Vec<RunStats>,
}

impl SpeedResult {
    pub fn std_boxplot(&self) -> Option<Boxplot> {
        boxplot(&self.samples.iter().map(|s| s.std_n).collect::<Vec<_>>())
    }

    /// Share of the irregular samples that meet every EN 50367 criterion, 0..=1.
    pub fn share_meeting_en50367(&self) -> f64 {
        let ok = self.samples.iter().filter(|s| s.criteria(self.speed_kmh).iter().all(Criterion::ok)).count();
        ok as f64 / self.samples.len().max(1) as f64
    }
}

/// Every run's statistics as CSV: speed_kmh, sample (`ideal` or 0, 1, ...), mean_n, std_n, max_n, min_n,
/// loss_of_contact_percent, max_uplift_mm.
pub fn runs_csv(speeds: &[SpeedResult]) -> String {
    let mut text = String::from("speed_kmh,sample,mean_n,std_n,max_n,min_n,loss_of_contact_percent,max_uplift_mm\n");
    for r in speeds {
        let ideal = r.ideal.iter().map(|s| ("ideal".to_owned(), s));
        for (name, s) in ideal.chain(r.samples.iter().enumerate().map(|(k, s)| (k.to_string(), s))) {
            text += &format!(
                "{},{name},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3}\n",
                r.speed_kmh, s.mean_n, s.std_n, s.max_n, s.min_n, s.loss_of_contact_percent, s.max_uplift_mm
            );
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn the_runs_csv_has_the_ideal_run_then_each_sample() {
        let st = RunStats {
            mean_n: 1.0,
            std_n: 2.0,
            max_n: 3.0,
            min_n: 0.5,
            loss_of_contact_percent: 0.0,
            max_uplift_mm: 9.0,
        };
        let r = SpeedResult { speed_kmh: 300.0, ideal: Some(st), samples: vec![st, st] };
        let csv = runs_csv(&[r]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[1], "300,ideal,1.000,2.000,3.000,0.500,0.000,9.000");
        assert!(lines[3].starts_with("300,1,"));
    }

    fn plan() -> CampaignPlan {
        CampaignPlan {
            design: CatenaryDesign::preset("en50318").unwrap(),
            pantograph: Pantograph::preset("en50318").unwrap(),
            speeds_kmh: vec![250.0, 300.0],
            samples: 3,
            psd: PowerLawPsd::song2020(),
            first_seed: 10,
            target_force: false,
            above_wave_speed: false,
        }
    }

    #[test]
    fn a_plan_runs_the_ideal_catenary_then_each_sample_at_every_speed() {
        let runs = plan().runs().unwrap();
        assert_eq!(runs.len(), 2 * 4);
        assert_eq!(runs[0].0, RunKey { speed: 0, sample: None });
        assert_eq!(runs[0].1.irregularity, RunIrregularity::None);
        let RunIrregularity::Sampled { seed, .. } = runs[3].1.irregularity else { panic!() };
        assert_eq!((runs[3].0.sample, seed), (Some(2), 12));
        assert_eq!(runs[4].1.speed_kmh, 300.0);
    }

    #[test]
    fn a_plan_whose_seeds_or_speeds_cannot_run_is_refused_before_any_run() {
        let e = CampaignPlan { first_seed: u64::MAX, samples: 2, ..plan() }.runs().unwrap_err();
        assert!(e.to_string().contains("seed: 18446744073709551615 is outside 0 to 18446744073709551614"), "{e}");
        assert!(CampaignPlan { first_seed: u64::MAX, samples: 1, ..plan() }.runs().is_ok());
        let e = CampaignPlan { speeds_kmh: vec![300.0, 1e-9], ..plan() }.runs().unwrap_err();
        assert!(e.to_string().starts_with("at 1e-9 km/h: speed: 1e-9 km/h is outside"), "{e}");
        let e = CampaignPlan { speeds_kmh: vec![480.0], ..plan() }.runs().unwrap_err();
        assert!(e.to_string().contains("wave speed 438.2 km/h"), "{e}");
        assert!(CampaignPlan { speeds_kmh: vec![480.0], above_wave_speed: true, ..plan() }.runs().is_ok());
        assert!(CampaignPlan { speeds_kmh: vec![], ..plan() }.runs().is_err());
        assert!(CampaignPlan { samples: 0, ..plan() }.runs().is_err());
    }

    #[test]
    fn runs_are_filed_by_their_key_whatever_order_they_arrive_in_and_failures_keep_their_run() {
        let p = plan();
        let runs = p.runs().unwrap();
        let st = |v: f64| RunStats {
            mean_n: v,
            std_n: v,
            max_n: v,
            min_n: v,
            loss_of_contact_percent: 0.0,
            max_uplift_mm: 0.0,
        };
        let results: Vec<(RunKey, Result<RunStats, String>)> = runs
            .iter()
            .rev()
            .map(|(k, _)| {
                (
                    *k,
                    if *k == (RunKey { speed: 1, sample: Some(1) }) {
                        Err("diverged".into())
                    } else {
                        Ok(st(k.speed as f64))
                    },
                )
            })
            .collect();
        let c = p.collect(results);
        assert_eq!(c.speeds.len(), 2);
        assert_eq!((c.speeds[0].samples.len(), c.speeds[1].samples.len()), (3, 2));
        assert_eq!(c.speeds[1].ideal.unwrap().mean_n, 1.0);
        let in_order = p.collect(runs.iter().map(|(k, _)| (*k, Ok::<_, String>(st(k.sample.unwrap_or(9) as f64)))));
        assert_eq!(in_order.speeds[0].samples.iter().map(|s| s.mean_n).collect::<Vec<_>>(), [0.0, 1.0, 2.0]);
        let reversed =
            p.collect(runs.iter().rev().map(|(k, _)| (*k, Ok::<_, String>(st(k.sample.unwrap_or(9) as f64)))));
        assert_eq!(reversed, in_order);
        assert_eq!(c.failures.len(), 1);
        assert_eq!(c.failures[0].to_string(), "300 km/h, sample 1 (seed 11): diverged");
    }
}
