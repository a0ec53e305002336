//! The band fit's uncertainty carried into a campaign: which PSD each sample is also drawn from, and how much of
//! every summary quantity's spread is the fit's and how much the phases'.
//!
//! Every sample runs twice with its seed: on the fitted PSD (the campaign itself, unchanged) and on a member of
//! the fit's joint sample of PSDs (bootstrap replicates of the record, or draws from a fit's bounds), the member
//! shared by a group of [`FitUncertainty::samples_per_psd`] consecutive samples. In each pair's difference the
//! phases cancel, so a one-way random-effects analysis of the differences over the groups finds `s_b^2`, the
//! variance over the fit's PSDs of the quantity's expected value, even where it is far smaller than the phases'
//! spread `s_w^2` (a design without the pairs loses it in the phases' noise and its interval under-covers).
//!
//! Every quantity's mean then has two 95 % intervals:
//! - the phases alone, `mean +- z s_w / sqrt(N)`, what the campaign reports without the fit's uncertainty;
//! - with the fit's uncertainty, the phases' half width and `t s_b` in quadrature: by the bootstrap principle
//!   the spread of the quantity over the fit's PSDs stands for how far its value on the fitted PSD may lie from
//!   its value on the line's (`t` at Satterthwaite's degrees of freedom of `s_b^2`).
//!
//! Shares (worse than ideal, beyond the EN 50367 limits) are means of 0/1 values and get the same analysis:
//! Wilson's interval from the phases alone, and its half widths and `t s_b` in quadrature with the fit, within
//! 0..1. A sample's variance splits into `s_b^2` (the fit's) and `s_w^2` (the phases').

use serde::{Deserialize, Serialize};

use super::runs::{Collected, SpeedResult};
use super::summary::{Share, EXCEEDANCE_TESTS, Z95};
use super::{Quantity, RunStats};
use crate::limits::{self, OutOfRange};
use crate::signal::powerlaw::PowerLawPsd;
use crate::signal::stats::student_t_quantile;

/// The PSDs a campaign's samples are also drawn from, beside its fitted PSD.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitUncertainty {
    /// The fit's joint sample: every band's `(a, b)` of each member.
    pub members: Vec<PowerLawPsd>,
    /// Consecutive samples sharing one member: sample `k` is drawn from member `(k / samples_per_psd) mod
    /// members`, at every speed (common random numbers across speeds, as the seeds).
    pub samples_per_psd: usize,
    /// Where the members come from, as the report says it.
    pub source: String,
}

/// Consecutive samples a campaign draws from one PSD of the fit's sample unless told: five, so that the paper's
/// 500 samples a speed make 100 groups (100 distinct members of a 200-replicate bootstrap, and `s_b^2` on some
/// 99 degrees of freedom), each with enough pairs to measure the differences' own noise.
pub const SAMPLES_PER_PSD: usize = 5;

impl FitUncertainty {
    /// The group sample `k` belongs to.
    pub fn group_of(&self, sample: usize) -> usize {
        sample / self.samples_per_psd.max(1)
    }

    /// The PSD sample `k` is drawn from.
    pub fn psd_of(&self, sample: usize) -> &PowerLawPsd {
        &self.members[self.group_of(sample) % self.members.len()]
    }

    /// At least one member, every member a usable PSD, and groups of 2 or more samples (a group of one cannot
    /// tell the fit's part from the pairs' own noise).
    pub fn check(&self) -> Result<(), OutOfRange> {
        limits::check_count("fit-uncertainty PSDs", self.members.len() as u64, 100_000, "members of the fit's sample")?;
        if !(2..=limits::MAX_SAMPLES).contains(&self.samples_per_psd) {
            return Err(OutOfRange {
                quantity: "samples per PSD".into(),
                value: self.samples_per_psd.to_string(),
                range: format!("2 to {}", limits::MAX_SAMPLES),
                reason: "a group of one sample cannot tell the fit's part from the pairs' own noise".into(),
            });
        }
        for (k, m) in self.members.iter().enumerate() {
            m.validate()
                .map_err(|e| OutOfRange { quantity: format!("fit-uncertainty PSD {k}: {}", e.quantity), ..e })?;
        }
        Ok(())
    }
}

/// What the fit's PSDs do to one quantity, from paired runs: every sample run on the fitted PSD (the campaign
/// itself) and on its group's member of the fit's sample, with the same seed, so that the phases cancel in each
/// pair's difference `d = drawn - fitted`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairedEffects {
    /// The mean over the samples on the fitted PSD (the campaign's own value).
    pub mean: f64,
    /// The mean difference, drawn minus fitted: how far the fit's PSDs move the quantity on average.
    pub shift: f64,
    /// Variance, over the fit's PSDs, of the quantity's expected value (`s_b^2`: a one-way random-effects
    /// analysis of the differences in groups, the method of moments, clipped at 0).
    pub between: f64,
    /// Variance of a sample on the fitted PSD: the phases' (`s_w^2`).
    pub phase: f64,
    pub groups: usize,
    pub samples: usize,
    /// Degrees of freedom of `between` (Satterthwaite, from its two mean squares).
    pub between_dof: f64,
}

impl PairedEffects {
    /// `pairs` of (group, value on the fitted PSD, value on the group's PSD); `None` with fewer than two groups,
    /// no group of two, or a value that is not finite.
    pub fn of(pairs: &[(usize, f64, f64)]) -> Option<PairedEffects> {
        if pairs.iter().any(|(_, a, b)| !(a.is_finite() && b.is_finite())) {
            return None;
        }
        let mut groups: Vec<(usize, Vec<f64>)> = Vec::new();
        for &(g, fitted, drawn) in pairs {
            match groups.iter_mut().find(|(k, _)| *k == g) {
                Some((_, d)) => d.push(drawn - fitted),
                None => groups.push((g, vec![drawn - fitted])),
            }
        }
        let (g, n) = (groups.len(), pairs.len());
        if g < 2 || n <= g {
            return None;
        }
        let nf = n as f64;
        let shift = pairs.iter().map(|(_, a, b)| b - a).sum::<f64>() / nf;
        let (mut ssw, mut ssb, mut squares) = (0.0, 0.0, 0.0);
        for (_, d) in &groups {
            let m = d.iter().sum::<f64>() / d.len() as f64;
            ssw += d.iter().map(|x| (x - m) * (x - m)).sum::<f64>();
            ssb += d.len() as f64 * (m - shift) * (m - shift);
            squares += (d.len() * d.len()) as f64;
        }
        let (msw, msb) = (ssw / (n - g) as f64, ssb / (g - 1) as f64);
        let n0 = (nf - squares / nf) / (g - 1) as f64;
        let between = ((msb - msw) / n0).max(0.0);
        let between_dof = satterthwaite(&[(msb / n0, (g - 1) as f64), (-msw / n0, (n - g) as f64)]);
        let mean = pairs.iter().map(|(_, a, _)| a).sum::<f64>() / nf;
        let phase = pairs.iter().map(|(_, a, _)| (a - mean) * (a - mean)).sum::<f64>() / (nf - 1.0);
        Some(PairedEffects { mean, shift, between, phase, groups: g, samples: n, between_dof })
    }

    /// The fit's share of a sample's variance, 0..=1 (0 when there is none).
    pub fn fit_share(&self) -> f64 {
        let total = self.between + self.phase;
        if total > 0.0 {
            self.between / total
        } else {
            0.0
        }
    }

    /// Half width of the 95 % interval of the mean from the phases alone, `z s_w / sqrt(N)`.
    pub fn phase_half_width(&self) -> f64 {
        Z95 * (self.phase / self.samples as f64).sqrt()
    }

    /// The fit's part of the interval, `t s_b` (t at `between_dof`): by the bootstrap principle, how far the
    /// quantity on the fitted PSD may lie from its value on the line's.
    pub fn fit_half_width(&self) -> f64 {
        if self.between == 0.0 {
            return 0.0;
        }
        student_t_quantile(0.975, self.between_dof.max(1.0)) * self.between.sqrt()
    }

    /// `mean -+ h` with `h` the phases' half width `p` and the fit's `f` in quadrature.
    fn widened(&self, below: f64, above: f64) -> (f64, f64) {
        let f = self.fit_half_width();
        (self.mean - below.hypot(f), self.mean + above.hypot(f))
    }
}

/// Satterthwaite's degrees of freedom of `sum c_i M_i` from its terms `(c_i M_i, dof_i)`.
fn satterthwaite(terms: &[(f64, f64)]) -> f64 {
    let total: f64 = terms.iter().map(|t| t.0).sum();
    let spread: f64 = terms.iter().map(|(v, dof)| v * v / dof).sum();
    if spread > 0.0 {
        total * total / spread
    } else {
        f64::INFINITY
    }
}

/// A quantity's mean over a campaign's samples at one speed, with its intervals and the split of its spread.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QuantitySpread {
    pub quantity: Quantity,
    /// The campaign's mean (the fitted PSD's samples).
    pub mean: f64,
    /// 95 % interval of the mean, the phases alone.
    pub phase_interval: (f64, f64),
    /// 95 % interval of the mean with the fit's uncertainty.
    pub fit_interval: (f64, f64),
    /// A sample's standard deviation over the fit's PSDs and over the phases, in the quantity's unit.
    pub std_fit: f64,
    pub std_phase: f64,
    /// The fit's share of a sample's variance, 0..=1.
    pub fit_share: f64,
    /// Mean of the fit's PSDs' samples less the fitted PSD's (same seeds).
    pub shift: f64,
    /// Samples worse than the ideal catenary (not for the mean force).
    pub worse_than_ideal: Option<ShareSpread>,
}

/// A share of samples with its interval from the phases alone (Wilson) and with the fit's uncertainty (Wilson's
/// half widths and the fit's, `t s_b` of the 0/1 values, in quadrature, within 0..1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShareSpread {
    pub phase: Share,
    pub fit_lo: f64,
    pub fit_hi: f64,
    /// The fit's share of the 0/1 values' variance.
    pub fit_share: f64,
    /// The share on the fit's PSDs less the share on the fitted one.
    pub shift: f64,
}

impl ShareSpread {
    fn of(pairs: &[(usize, bool, bool)]) -> Option<ShareSpread> {
        let values: Vec<(usize, f64, f64)> =
            pairs.iter().map(|&(g, a, b)| (g, f64::from(u8::from(a)), f64::from(u8::from(b)))).collect();
        let effects = PairedEffects::of(&values)?;
        let phase = Share::wilson(pairs.iter().filter(|p| p.1).count(), pairs.len())?;
        let (lo, hi) = effects.widened(phase.share - phase.lo, phase.hi - phase.share);
        Some(ShareSpread {
            phase,
            fit_lo: lo.max(0.0),
            fit_hi: hi.min(1.0),
            fit_share: effects.fit_share(),
            shift: effects.shift,
        })
    }
}

/// One speed of a campaign with the fit's uncertainty.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedSpread {
    pub speed_kmh: f64,
    /// PSDs (groups) the paired samples came from, and the paired samples.
    pub groups: usize,
    pub samples: usize,
    pub quantities: Vec<QuantitySpread>,
    /// The EN 50367 exceedances: Fmax over 350 N, Fsmax over 350 N, sigma over 0.3 Fm, Fsmin below 0.
    pub fmax_over_350_n: Option<ShareSpread>,
    pub fsmax_over_350_n: Option<ShareSpread>,
    pub sigma_over_0_3_fm: Option<ShareSpread>,
    pub fsmin_below_0: Option<ShareSpread>,
}

/// A campaign's results with the fit's uncertainty, speed by speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitSpread {
    pub source: String,
    pub members: usize,
    pub samples_per_psd: usize,
    pub speeds: Vec<SpeedSpread>,
}

impl FitSpread {
    /// The analysis of a campaign run with `fit`: `fitted` its runs on the fitted PSD (the campaign itself),
    /// `drawn` the same samples on the fit's PSDs ([`CampaignPlan::drawn_runs`](super::CampaignPlan)). Samples
    /// that ran in both are paired; a speed whose pairs make fewer than two groups, or no group of two, is left
    /// out.
    pub fn of(fit: &FitUncertainty, fitted: &Collected, drawn: &Collected) -> FitSpread {
        FitSpread {
            source: fit.source.clone(),
            members: fit.members.len(),
            samples_per_psd: fit.samples_per_psd,
            speeds: fitted.speeds.iter().zip(&drawn.speeds).filter_map(|(a, b)| SpeedSpread::of(fit, a, b)).collect(),
        }
    }
}

impl SpeedSpread {
    fn of(fit: &FitUncertainty, fitted: &SpeedResult, drawn: &SpeedResult) -> Option<SpeedSpread> {
        // Samples that ran both ways, in sample order: (group, fitted, drawn).
        let pairs: Vec<(usize, &RunStats, &RunStats)> = fitted
            .indices
            .iter()
            .zip(&fitted.samples)
            .filter_map(|(k, a)| {
                let at = drawn.indices.binary_search(k).ok()?;
                Some((fit.group_of(*k), a, &drawn.samples[at]))
            })
            .collect();
        let ideal = fitted.ideal;
        let shares = |test: &dyn Fn(&RunStats) -> bool| {
            ShareSpread::of(&pairs.iter().map(|(g, a, b)| (*g, test(a), test(b))).collect::<Vec<_>>())
        };
        let quantities = Quantity::ALL
            .iter()
            .map(|&q| {
                let values: Vec<(usize, f64, f64)> = pairs.iter().map(|(g, a, b)| (*g, q.of(a), q.of(b))).collect();
                let e = PairedEffects::of(&values)?;
                let phase = e.phase_half_width();
                let worse = ideal
                    .filter(|_| q != Quantity::Fm)
                    .and_then(|ideal| shares(&|s| q.worse(q.of(s), q.of(&ideal)) == Some(true)));
                Some(QuantitySpread {
                    quantity: q,
                    mean: e.mean,
                    phase_interval: (e.mean - phase, e.mean + phase),
                    fit_interval: e.widened(phase, phase),
                    std_fit: e.between.sqrt(),
                    std_phase: e.phase.sqrt(),
                    fit_share: e.fit_share(),
                    shift: e.shift,
                    worse_than_ideal: worse,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        let [fmax_over_350_n, fsmax_over_350_n, sigma_over_0_3_fm, fsmin_below_0] =
            EXCEEDANCE_TESTS.map(|test| shares(&test));
        Some(SpeedSpread {
            speed_kmh: fitted.speed_kmh,
            groups: {
                let mut g: Vec<usize> = pairs.iter().map(|p| p.0).collect();
                g.dedup();
                g.len()
            },
            samples: pairs.len(),
            quantities,
            fmax_over_350_n,
            fsmax_over_350_n,
            sigma_over_0_3_fm,
            fsmin_below_0,
        })
    }

    pub fn quantity(&self, q: Quantity) -> Option<&QuantitySpread> {
        self.quantities.iter().find(|s| s.quantity == q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngCore, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn normal(rng: &mut ChaCha8Rng) -> f64 {
        let unit = |rng: &mut ChaCha8Rng| ((rng.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64;
        (-2.0 * unit(rng).ln()).sqrt() * (2.0 * std::f64::consts::PI * unit(rng)).cos()
    }

    /// The bootstrap principle in miniature. The line's value is `mu`; the fitted PSD's is off by one draw of
    /// `sb`; each sample on the fitted PSD adds its phases' `sw`; its group's PSD moves it by another draw of
    /// `sb` (the fit's PSDs scatter about the fitted one as the fitted one about the line's), plus a little of
    /// its own (`si`, the phases' interaction with the PSD).
    fn paired(
        rng: &mut ChaCha8Rng,
        mu: f64,
        (sb, sw, si): (f64, f64, f64),
        groups: usize,
        size: usize,
    ) -> Vec<(usize, f64, f64)> {
        let fitted = mu + sb * normal(rng);
        (0..groups)
            .flat_map(|g| {
                let member = sb * normal(rng);
                (0..size)
                    .map(|_| {
                        let y = fitted + sw * normal(rng);
                        (g, y, y + member + si * normal(rng))
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    #[test]
    fn the_interval_with_the_fit_covers_the_lines_value_at_the_nominal_rate_and_the_phases_alone_do_not() {
        // 2000 trials a regime: a coverage's binomial sd is 0.5 points. From a fit far smaller than the phases'
        // Monte Carlo error to one twice the phases' spread (100 groups of 5, the campaign's 500 samples).
        // Measured: 97.7, 95.2, 95.3, 94.5 and 95.9 %; the first is above nominal because the interaction's noise
        // passes for a fit's part when there is almost none (a wider interval, not a narrower one).
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for sb in [0.02, 0.1, 0.3, 1.0, 4.0] {
            let (mut fit, mut phase, mut between, trials) = (0, 0, 0.0, 2000);
            for _ in 0..trials {
                let e = PairedEffects::of(&paired(&mut rng, 10.0, (sb, 2.0, 0.2), 100, 5)).unwrap();
                let (lo, hi) = e.widened(e.phase_half_width(), e.phase_half_width());
                fit += usize::from(lo <= 10.0 && 10.0 <= hi);
                phase += usize::from((e.mean - 10.0).abs() <= e.phase_half_width());
                between += e.between;
            }
            let (fit, phase) = (fit as f64 / trials as f64, phase as f64 / trials as f64);
            println!(
                "s_b {sb}: covered {fit:.3} with the fit, {phase:.3} by the phases alone; mean s_b^2 {:.4}",
                between / trials as f64
            );
            assert!((0.935..=0.98).contains(&fit), "s_b {sb}: with the fit {fit}");
            if sb >= 0.3 {
                assert!(phase < 0.8, "s_b {sb}: the phases alone {phase}");
            }
            // The method of moments finds s_b^2 (its mean over the trials within 10 % once it is not lost in
            // the interaction's noise, si^2 / 5 = 0.008).
            if sb >= 0.3 {
                assert!(
                    (between / trials as f64 / (sb * sb) - 1.0).abs() < 0.1,
                    "s_b {sb}: {}",
                    between / trials as f64
                );
            }
        }
    }

    #[test]
    fn groups_of_one_or_a_single_group_cannot_be_analysed_and_unequal_groups_can() {
        assert!(PairedEffects::of(&[(0, 1.0, 1.5), (1, 2.0, 2.5)]).is_none());
        assert!(PairedEffects::of(&[(0, 1.0, 1.0), (0, 2.0, 2.0), (0, 3.0, 3.0)]).is_none());
        assert!(PairedEffects::of(&[(0, 1.0, f64::NAN), (0, 2.0, 2.0), (1, 3.0, 3.0)]).is_none());
        // Differences 1, 3 in group 0 and 5 in group 1: shift 3; within 2 on 1 dof; n0 = (3 - 5/3) / 1.
        let e = PairedEffects::of(&[(0, 0.0, 1.0), (0, 2.0, 5.0), (1, 4.0, 9.0)]).unwrap();
        assert_eq!((e.groups, e.samples), (2, 3));
        assert!((e.shift - 3.0).abs() < 1e-15 && (e.mean - 2.0).abs() < 1e-15 && (e.phase - 4.0).abs() < 1e-15);
        let msb = 2.0 * 1.0 + 1.0 * 4.0;
        assert!((e.between - (msb - 2.0) / (3.0 - 5.0 / 3.0)).abs() < 1e-12, "{}", e.between);
    }

    #[test]
    fn a_share_the_fits_psds_do_not_move_keeps_the_phases_wilson_interval() {
        let same: Vec<(usize, bool, bool)> = (0..50).map(|k| (k / 5, k % 3 == 0, k % 3 == 0)).collect();
        let s = ShareSpread::of(&same).unwrap();
        assert_eq!((s.fit_share, s.shift), (0.0, 0.0));
        assert_eq!((s.fit_lo, s.fit_hi), (s.phase.lo, s.phase.hi));
        // Half the groups' PSDs push every one of their samples over: the interval widens well past Wilson's.
        let moved: Vec<(usize, bool, bool)> = (0..50).map(|k| (k / 5, false, (k / 5) % 2 == 0)).collect();
        let s = ShareSpread::of(&moved).unwrap();
        assert!(s.phase.share == 0.0 && (s.shift - 0.5).abs() < 1e-15 && s.fit_share > 0.9, "{s:?}");
        assert!(s.fit_lo == 0.0 && s.fit_hi > 2.0 * s.phase.hi && s.fit_hi <= 1.0, "{s:?}");
    }
}
