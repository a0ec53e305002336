//! TCUD against the added-displacement shortcut, sample by sample: the same samples run in the four
//! [`IrregularityMode`]s (TCUD, the shortcut, and the two hybrids that take one part from each), and per speed
//! and quantity the shortcut's error (shortcut minus TCUD: mean, spread, worst sample), which samples' EN 50367
//! verdict it changes, and where the error comes from.
//!
//! The attribution is a 2 x 2 design: `T` (TCUD geometry, TCUD dropper forces), `S` (the shortcut's geometry and
//! forces), `G` (TCUD geometry, the shortcut's forces) and `F` (the shortcut's geometry, TCUD forces). The
//! shortcut's error `S - T` splits exactly into the geometry's main effect `((S - G) + (F - T)) / 2` and the
//! dropper forces' `((S - F) + (G - T)) / 2`; the interaction `((S - G) - (F - T)) / 2` says how far the two
//! parts are not additive.

use serde::{Deserialize, Serialize};

use super::runs::Collected;
use super::summary::Quantity;
use super::RunStats;
use crate::dynamics::IrregularityMode;

/// The shortcut against TCUD over a campaign, per speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeComparison {
    pub speeds: Vec<SpeedModes>,
}

/// One speed of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedModes {
    pub speed_kmh: f64,
    pub ideal: Option<RunStats>,
    /// Samples that ran in TCUD and the shortcut (the others failed in one of them).
    pub samples: usize,
    /// Whether the hybrids ran for every one of those samples (the attribution needs them).
    pub attributed: bool,
    pub quantities: Vec<QuantityModes>,
    /// Samples that meet EN 50367 in one mode and not in the other.
    pub verdict_changes: Vec<VerdictChange>,
    /// Samples that fail EN 50367 in each mode.
    pub failing_tcud: usize,
    pub failing_shortcut: usize,
    /// Shares of the samples whose statistical maximum Fm + 3 sigma is over 350 N, in TCUD and the shortcut.
    pub fsmax_over_350_n: (f64, f64),
}

/// One quantity at one speed: both modes and the shortcut's error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QuantityModes {
    pub quantity: Quantity,
    /// Mean over the samples in each mode.
    pub tcud_mean: f64,
    pub shortcut_mean: f64,
    /// Shares of samples worse than the ideal catenary in each mode (`None` for the mean force, or without ideal).
    pub tcud_worse_than_ideal: Option<f64>,
    pub shortcut_worse_than_ideal: Option<f64>,
    /// The shortcut's error, shortcut minus TCUD, over the samples: mean, standard deviation, RMS.
    pub error_mean: f64,
    pub error_std: f64,
    pub error_rms: f64,
    /// The sample with the largest error in magnitude, and that error.
    pub worst_sample: usize,
    pub worst_error: f64,
    /// Mean of |error| / |TCUD value|, %.
    pub mean_relative_error_percent: f64,
    /// The error's parts over the samples (RMS, and mean): from the wire geometry, from the dropper forces,
    /// and their interaction ([`self`]); `None` without the hybrids.
    pub geometry: Option<Part>,
    pub forces: Option<Part>,
    pub interaction: Option<Part>,
}

/// A part of the shortcut's error over the samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Part {
    pub mean: f64,
    pub rms: f64,
}

impl Part {
    /// "mean (RMS)" to 0.01 N, a mean that rounds to zero without a minus sign.
    pub fn show(self) -> String {
        let mean = (self.mean * 100.0).round() / 100.0;
        format!("{:+.2} ({:.2})", if mean == 0.0 { 0.0 } else { mean }, self.rms)
    }

    /// [`Part::show`], or "-" without the hybrids.
    pub fn show_or_dash(part: Option<Part>) -> String {
        part.map_or("-".to_owned(), Part::show)
    }
}

/// A sample whose EN 50367 verdict the shortcut changes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VerdictChange {
    pub sample: usize,
    pub tcud_meets: bool,
    pub shortcut_meets: bool,
}

/// One sample's runs: in TCUD, in the shortcut, and in the hybrids (TCUD geometry, TCUD forces) where both ran.
struct Paired {
    sample: usize,
    tcud: RunStats,
    shortcut: RunStats,
    hybrids: Option<(RunStats, RunStats)>,
}

/// The quantities the comparison reports.
pub const COMPARED: [Quantity; 6] =
    [Quantity::Sigma, Quantity::Fm, Quantity::Fmax, Quantity::Fmin, Quantity::Fsmax, Quantity::Fsmin];

/// Whether a run meets EN 50367 at `speed_kmh` (every criterion).
pub fn meets_en50367(stats: &RunStats, speed_kmh: f64) -> bool {
    stats.criteria(speed_kmh).iter().all(|c| c.ok())
}

impl ModeComparison {
    /// The comparison of `runs` (each mode's results of the same plan; TCUD and the shortcut needed, the
    /// hybrids for the attribution), speed by speed, over the samples that ran in the modes compared.
    pub fn of(runs: &[(IrregularityMode, &Collected)]) -> Option<ModeComparison> {
        let get = |m: IrregularityMode| runs.iter().find(|(k, _)| *k == m).map(|(_, c)| *c);
        let (tcud, shortcut) = (get(IrregularityMode::Tcud)?, get(IrregularityMode::Displacement)?);
        let (geometry, forces) = (get(IrregularityMode::TcudGeometry), get(IrregularityMode::TcudForces));
        let speeds = tcud
            .speeds
            .iter()
            .enumerate()
            .map(|(s, t)| {
                let at = |c: Option<&Collected>, k: usize| {
                    c.and_then(|c| c.speeds.get(s)).and_then(|r| r.indices.binary_search(&k).ok().map(|i| r.samples[i]))
                };
                // Per sample: T, S, and G, F where they ran.
                let rows: Vec<Paired> = t
                    .indices
                    .iter()
                    .filter_map(|&k| {
                        let (tk, sk) = (at(Some(tcud), k)?, at(Some(shortcut), k)?);
                        let hybrid = at(geometry, k).zip(at(forces, k));
                        Some(Paired { sample: k, tcud: tk, shortcut: sk, hybrids: hybrid })
                    })
                    .collect();
                let attributed = !rows.is_empty() && rows.iter().all(|r| r.hybrids.is_some());
                let quantities = COMPARED
                    .iter()
                    .map(|&q| {
                        let tv: Vec<f64> = rows.iter().map(|r| q.of(&r.tcud)).collect();
                        let sv: Vec<f64> = rows.iter().map(|r| q.of(&r.shortcut)).collect();
                        let errors: Vec<f64> = sv.iter().zip(&tv).map(|(s, t)| s - t).collect();
                        let (worst_sample, worst_error) = rows.iter().zip(&errors).map(|(r, e)| (r.sample, *e)).fold(
                            (rows.first().map_or(0, |r| r.sample), 0.0f64),
                            |a, b| if b.1.abs() > a.1.abs() { b } else { a },
                        );
                        let relative: Vec<f64> = errors
                            .iter()
                            .zip(&tv)
                            .map(|(e, t)| 100.0 * e.abs() / t.abs().max(f64::MIN_POSITIVE))
                            .collect();
                        let part = |f: &dyn Fn(f64, f64, f64, f64) -> f64| -> Option<Part> {
                            if !attributed {
                                return None;
                            }
                            let v: Vec<f64> = rows
                                .iter()
                                .filter_map(|r| {
                                    r.hybrids.map(|(g, fo)| f(q.of(&r.tcud), q.of(&r.shortcut), q.of(&g), q.of(&fo)))
                                })
                                .collect();
                            Some(Part { mean: mean(&v), rms: rms(&v) })
                        };
                        let worse = |values: &[f64]| {
                            let ideal = q.of(t.ideal.as_ref()?);
                            let worse = values.iter().filter(|&&v| q.worse(v, ideal) == Some(true)).count();
                            q.worse(ideal, ideal).map(|_| worse as f64 / values.len().max(1) as f64)
                        };
                        QuantityModes {
                            quantity: q,
                            tcud_mean: mean(&tv),
                            shortcut_mean: mean(&sv),
                            tcud_worse_than_ideal: worse(&tv),
                            shortcut_worse_than_ideal: worse(&sv),
                            error_mean: mean(&errors),
                            error_std: std(&errors),
                            error_rms: rms(&errors),
                            worst_sample,
                            worst_error,
                            mean_relative_error_percent: mean(&relative),
                            geometry: part(&|t, s, g, f| 0.5 * ((s - g) + (f - t))),
                            forces: part(&|t, s, g, f| 0.5 * ((s - f) + (g - t))),
                            interaction: part(&|t, s, g, f| 0.5 * ((s - g) - (f - t))),
                        }
                    })
                    .collect();
                let v = t.speed_kmh;
                let verdict_changes = rows
                    .iter()
                    .filter_map(|r| {
                        let (tcud_meets, shortcut_meets) = (meets_en50367(&r.tcud, v), meets_en50367(&r.shortcut, v));
                        (tcud_meets != shortcut_meets).then_some(VerdictChange {
                            sample: r.sample,
                            tcud_meets,
                            shortcut_meets,
                        })
                    })
                    .collect();
                SpeedModes {
                    speed_kmh: v,
                    ideal: t.ideal,
                    samples: rows.len(),
                    attributed,
                    quantities,
                    verdict_changes,
                    failing_tcud: rows.iter().filter(|r| !meets_en50367(&r.tcud, v)).count(),
                    failing_shortcut: rows.iter().filter(|r| !meets_en50367(&r.shortcut, v)).count(),
                    fsmax_over_350_n: {
                        let over = |s: &RunStats| Quantity::Fsmax.of(s) > 350.0;
                        let n = rows.len().max(1) as f64;
                        (
                            rows.iter().filter(|r| over(&r.tcud)).count() as f64 / n,
                            rows.iter().filter(|r| over(&r.shortcut)).count() as f64 / n,
                        )
                    },
                }
            })
            .collect();
        Some(ModeComparison { speeds })
    }
}

impl SpeedModes {
    /// What the shortcut does to the verdicts at this speed, as a sentence.
    pub fn verdicts(&self) -> String {
        let changed: Vec<String> = self
            .verdict_changes
            .iter()
            .map(|v| {
                let how = if v.tcud_meets { "fails only with the shortcut" } else { "meets only with the shortcut" };
                format!("{} ({how})", v.sample)
            })
            .collect();
        format!(
            "at {} km/h, {} samples: EN 50367 failed by {} with TCUD and {} with the shortcut; verdict changed for {}; \
             Fm + 3 sigma over 350 N in {:.1} % with TCUD and {:.1} % with the shortcut",
            self.speed_kmh,
            self.samples,
            self.failing_tcud,
            self.failing_shortcut,
            if changed.is_empty() { "none".to_owned() } else { changed.join(", ") },
            100.0 * self.fsmax_over_350_n.0,
            100.0 * self.fsmax_over_350_n.1,
        )
    }
}

/// Every run of every mode, one line each: speed, sample, mode, its statistics and its EN 50367 verdict.
pub fn modes_csv(runs: &[(IrregularityMode, &Collected)]) -> String {
    let mut out = String::from(
        "speed_kmh,sample,mode,mean_n,std_n,max_n,min_n,loss_of_contact_percent,max_uplift_mm,meets_en50367\n",
    );
    let Some((_, first)) = runs.first() else { return out };
    for s in 0..first.speeds.len() {
        let mut lines: Vec<(usize, usize, String)> = Vec::new();
        for (m, (mode, c)) in runs.iter().enumerate() {
            let Some(r) = c.speeds.get(s) else { continue };
            for (k, st) in r.indices.iter().zip(&r.samples) {
                let line = format!(
                    "{},{k},{mode},{},{},{},{},{},{},{}\n",
                    r.speed_kmh,
                    st.mean_n,
                    st.std_n,
                    st.max_n,
                    st.min_n,
                    st.loss_of_contact_percent,
                    st.max_uplift_mm,
                    meets_en50367(st, r.speed_kmh)
                );
                lines.push((*k, m, line));
            }
        }
        lines.sort_by_key(|l| (l.0, l.1));
        out.extend(lines.into_iter().map(|l| l.2));
    }
    out
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.iter().sum::<f64>() / v.len() as f64
}

fn rms(v: &[f64]) -> f64 {
    mean(&v.iter().map(|x| x * x).collect::<Vec<_>>()).sqrt()
}

/// Sample standard deviation (n - 1); 0 for one value.
fn std(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return 0.0;
    }
    let m = mean(v);
    (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::SpeedResult;

    fn stats(std_n: f64, max_n: f64) -> RunStats {
        RunStats { mean_n: 200.0, std_n, max_n, min_n: 100.0, loss_of_contact_percent: 0.0, max_uplift_mm: 50.0 }
    }

    fn collected(samples: &[(usize, RunStats)]) -> Collected {
        Collected {
            speeds: vec![SpeedResult {
                speed_kmh: 300.0,
                ideal: Some(stats(40.0, 300.0)),
                samples: samples.iter().map(|s| s.1).collect(),
                indices: samples.iter().map(|s| s.0).collect(),
            }],
            failures: Vec::new(),
        }
    }

    #[test]
    fn the_shortcuts_error_splits_into_geometry_and_forces_exactly() {
        // sigma: T = 40 + k, S = T + 3 (the forces' part 2, the geometry's 1, additive);
        // Fmax: sample 2 crosses 350 N in the shortcut only.
        let t = collected(&[(0, stats(40.0, 300.0)), (1, stats(41.0, 310.0)), (2, stats(42.0, 349.0))]);
        let s = collected(&[(0, stats(43.0, 300.0)), (1, stats(44.0, 310.0)), (2, stats(45.0, 351.0))]);
        let g = collected(&[(0, stats(42.0, 300.0)), (1, stats(43.0, 310.0)), (2, stats(44.0, 350.0))]);
        let f = collected(&[(0, stats(41.0, 300.0)), (1, stats(42.0, 310.0)), (2, stats(43.0, 350.0))]);
        let runs = [
            (IrregularityMode::Tcud, &t),
            (IrregularityMode::Displacement, &s),
            (IrregularityMode::TcudGeometry, &g),
            (IrregularityMode::TcudForces, &f),
        ];
        let c = ModeComparison::of(&runs).unwrap();
        let sp = &c.speeds[0];
        assert_eq!((sp.samples, sp.attributed), (3, true));
        let sigma = &sp.quantities[0];
        assert_eq!(sigma.quantity, Quantity::Sigma);
        assert_eq!((sigma.tcud_mean, sigma.shortcut_mean, sigma.error_mean, sigma.error_std), (41.0, 44.0, 3.0, 0.0));
        // The geometry's effect with either forces: S - G = 1, F - T = 1; the forces' with either geometry:
        // S - F = 2, G - T = 2.
        let (geo, forces, inter) = (sigma.geometry.unwrap(), sigma.forces.unwrap(), sigma.interaction.unwrap());
        assert_eq!((geo.mean, forces.mean, inter.mean), (1.0, 2.0, 0.0));
        assert!((geo.mean + forces.mean - sigma.error_mean).abs() < 1e-12);
        assert_eq!(sigma.tcud_worse_than_ideal, Some(2.0 / 3.0));
        assert_eq!(sigma.shortcut_worse_than_ideal, Some(1.0));
        let fmax = sp.quantities.iter().find(|q| q.quantity == Quantity::Fmax).unwrap();
        assert_eq!((fmax.worst_sample, fmax.worst_error), (2, 2.0));
        assert_eq!(sp.verdict_changes, vec![VerdictChange { sample: 2, tcud_meets: true, shortcut_meets: false }]);
        assert_eq!((sp.failing_tcud, sp.failing_shortcut), (0, 1));
        // Fm + 3 sigma = 200 + 3 sigma: over 350 N from sigma 50 on, in neither mode here.
        assert_eq!(sp.fsmax_over_350_n, (0.0, 0.0));
        assert!(sp.verdicts().ends_with("verdict changed for 2 (fails only with the shortcut); Fm + 3 sigma over 350 N in 0.0 % with TCUD and 0.0 % with the shortcut"), "{}", sp.verdicts());
        // Without the hybrids: the error, no attribution; a sample missing in one mode is left out.
        let s2 = collected(&[(0, stats(43.0, 300.0)), (2, stats(45.0, 351.0))]);
        let c = ModeComparison::of(&[(IrregularityMode::Tcud, &t), (IrregularityMode::Displacement, &s2)]).unwrap();
        assert_eq!((c.speeds[0].samples, c.speeds[0].attributed), (2, false));
        assert_eq!(c.speeds[0].quantities[0].geometry, None);
        assert!(ModeComparison::of(&[(IrregularityMode::Tcud, &t)]).is_none());
        assert_eq!(Part { mean: -1e-8, rms: 2e-7 }.show(), "+0.00 (0.00)");
        assert_eq!(Part::show_or_dash(Some(geo)), "+1.00 (1.00)");
        assert_eq!(Part::show_or_dash(None), "-");
        let csv = modes_csv(&runs);
        assert_eq!(csv.lines().count(), 1 + 12);
        assert!(csv.lines().nth(1).unwrap().starts_with("300,0,tcud,200,40,"), "{csv}");
        assert!(csv.lines().nth(10).unwrap().starts_with("300,2,displacement,200,45,351,"), "{csv}");
        assert!(csv.lines().nth(10).unwrap().ends_with(",false"));
    }
}
