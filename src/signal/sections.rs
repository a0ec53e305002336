//! Cleaning a long record section by section, so that the decomposition's memory is set by a section's length
//! and not by the record's: a 250 km record at 0.05 m (5 million samples) has 22 IMFs of 40 MB each, 880 MB
//! for one ensemble mean and as much again for every worker's running sum; in sections of 2^18 samples each
//! worker holds 19 rows of 2.2 MB.
//!
//! Each section is decomposed with a margin on both sides (200 m by default: fifty times the longest IMF the
//! cleaning removes, 4 m, so the spline ends' errors die out before the part that is kept), the IMF selection
//! is applied to the section's own IMFs, and only the section's core of the reconstruction is kept. The cores
//! tile the record; the overlaps and the upper envelope are then found on the joined reconstruction, as for a
//! record cleaned whole. The added noise has the whole record's amplitude in every section (`noise` times the
//! record's standard deviation), so that a section with an overlap's 500 mm ramp does not get more noise than
//! its neighbours; CEEMDAN scales its noise stage by stage, from each section's own residue.
//!
//! How close this comes to cleaning the record whole is measured in the tests: closer than two whole-record
//! EEMDs with different seeds are to each other.

use serde::{Deserialize, Serialize};

use super::clean::{decompose_with_amplitude, CleanError, CleanSettings};
use super::eemd::{sample_std, EemdError, RunControl};
use super::emd::Decomposition;
use super::imf::{imf_stats, ImfStats};

/// How a long record is cut.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SectionSettings {
    /// Most samples of a section's core (the part it contributes).
    pub samples: usize,
    /// Length decomposed beyond the core on each side and then dropped, m.
    pub margin_m: f64,
}

impl Default for SectionSettings {
    fn default() -> Self {
        SectionSettings { samples: DEFAULT_SECTION_SAMPLES, margin_m: 200.0 }
    }
}

/// 2^18 samples: 65.5 km at 0.25 m, 13.1 km at 0.05 m; the EEMD of one with its margins keeps 82 MB of IMFs
/// in a worker at 0.05 m, and at most about 120 MB (margins of a quarter core at the finest sampling).
pub const DEFAULT_SECTION_SAMPLES: usize = 1 << 18;

/// Fewest samples of a section's core: shorter sections would be mostly margin.
pub const MIN_SECTION_SAMPLES: usize = 1 << 12;

/// One section: the core it contributes and the stretch decomposed, as sample ranges `[start, end)` of the
/// record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Section {
    pub index: usize,
    pub core: (usize, usize),
    pub decomposed: (usize, usize),
}

impl Section {
    /// The core as a range of the decomposed stretch.
    pub fn core_within(&self) -> std::ops::Range<usize> {
        (self.core.0 - self.decomposed.0)..(self.core.1 - self.decomposed.0)
    }
}

/// The settings as a stage can use them, or why not.
pub fn check(settings: &SectionSettings) -> Result<(), crate::limits::OutOfRange> {
    let samples = crate::limits::Limit {
        quantity: "section length",
        unit: "samples",
        min: MIN_SECTION_SAMPLES as f64,
        max: crate::limits::MAX_BROWSER_DECOMPOSED as f64 / 2.0,
        reason: "shorter sections are mostly margin; longer ones and their margins outgrow a browser worker",
    };
    samples.check(settings.samples as f64)?;
    crate::limits::Limit {
        quantity: "section margin",
        unit: "m",
        min: 0.0,
        max: 100_000.0,
        reason: "beyond the longest IMF the cleaning removes (4 m by default) by as much as the ends need",
    }
    .check(settings.margin_m)?;
    Ok(())
}

/// The sections of a record of `n` samples every `dx_m`: as few equal cores as hold at most `settings.samples`
/// each, and margins of `margin_m` (at most a quarter of a core) where the record goes on.
pub fn plan(n: usize, dx_m: f64, settings: &SectionSettings) -> Vec<Section> {
    let count = n.div_ceil(settings.samples.max(1)).max(1);
    let core_len = n.div_ceil(count);
    let margin = ((settings.margin_m / dx_m).ceil() as usize).min(core_len / 4);
    (0..count)
        .map(|index| {
            let core = (index * core_len, ((index + 1) * core_len).min(n));
            let decomposed = (core.0.saturating_sub(margin), (core.1 + margin).min(n));
            Section { index, core, decomposed }
        })
        .filter(|s| s.core.1 > s.core.0)
        .collect()
}

/// What one section gives: its IMFs' description, the IMFs kept (1-based), the core of its reconstruction, and
/// its decomposition when asked for (the dashboard keeps the first section's for the EEMD view).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionClean {
    pub section: Section,
    pub stats: Vec<ImfStats>,
    pub kept: Vec<usize>,
    /// Reconstruction from the kept IMFs and the residue over the core, m.
    pub core_m: Vec<f64>,
    pub decomposition: Option<Decomposition>,
}

/// What each section of a sectioned cleaning did, without its samples (kept in [`super::clean::Cleaned`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionSummary {
    pub section: Section,
    pub imfs: usize,
    pub kept: Vec<usize>,
}

/// The EEMD noise amplitude for every section of `signal` (the whole, prepared record), m.
pub fn noise_amplitude(signal: &[f64], settings: &CleanSettings) -> f64 {
    settings.eemd.noise * sample_std(signal)
}

/// Decomposes one section (`stretch` is the record's samples over `section.decomposed`), selects its IMFs and
/// keeps its core. `amplitude` is the EEMD noise's ([`noise_amplitude`] of the whole record).
pub fn clean_section(
    stretch: &[f64],
    section: &Section,
    amplitude: f64,
    dx_m: f64,
    settings: &CleanSettings,
    keep_decomposition: bool,
    control: &RunControl,
) -> Result<SectionClean, CleanError> {
    let expected = section.decomposed.1 - section.decomposed.0;
    if stretch.len() != expected || section.core.0 < section.decomposed.0 || section.core.1 > section.decomposed.1 {
        return Err(CleanError::Decomposition(EemdError::BadSetting {
            what: "section",
            value: format!("{} samples for {section:?}", stretch.len()),
            expected: "the samples of the stretch it decomposes, its core inside",
        }));
    }
    let decomposition = decompose_with_amplitude(stretch, settings, Some(amplitude), control)?;
    let stats = imf_stats(&decomposition, dx_m);
    let kept0 = settings.selection.kept(&stats);
    let whole = decomposition.reconstruct(kept0.iter().copied(), true);
    let core_m = whole[section.core_within()].to_vec();
    Ok(SectionClean {
        section: *section,
        stats,
        kept: kept0.iter().map(|k| k + 1).collect(),
        core_m,
        decomposition: keep_decomposition.then_some(decomposition),
    })
}

/// The cores of every section joined in order into the record's reconstruction, or which section is missing or
/// out of place.
pub fn join(n: usize, parts: &[SectionClean]) -> Result<Vec<f64>, String> {
    let mut out = Vec::with_capacity(n);
    for part in parts {
        if part.section.core.0 != out.len() || part.core_m.len() != part.section.core.1 - part.section.core.0 {
            return Err(format!(
                "section {} covers samples {}-{} with {} values where sample {} was next",
                part.section.index + 1,
                part.section.core.0,
                part.section.core.1,
                part.core_m.len(),
                out.len()
            ));
        }
        out.extend_from_slice(&part.core_m);
    }
    if out.len() != n {
        return Err(format!("the sections cover {} of {n} samples", out.len()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cores_tile_the_record_and_the_margins_stay_inside_it() {
        let settings = SectionSettings { samples: 5000, margin_m: 100.0 };
        for n in [4999, 5000, 5001, 23_456, 100_000] {
            let sections = plan(n, 0.25, &settings);
            assert_eq!(sections.len(), n.div_ceil(5000));
            let mut next = 0;
            for s in &sections {
                assert_eq!(s.core.0, next);
                assert!(s.core.1 - s.core.0 <= 5000);
                assert!(s.decomposed.0 <= s.core.0 && s.decomposed.1 >= s.core.1 && s.decomposed.1 <= n);
                // 100 m at 0.25 m: 400 samples each side, where the record goes on.
                if s.core.0 > 0 {
                    assert_eq!(s.core.0 - s.decomposed.0, 400);
                }
                if s.core.1 < n {
                    assert_eq!(s.decomposed.1 - s.core.1, 400);
                }
                next = s.core.1;
            }
            assert_eq!(next, n);
        }
        assert!(check(&SectionSettings { samples: 100, margin_m: 1.0 }).is_err());
        assert!(check(&SectionSettings::default()).is_ok());
    }

    #[test]
    fn joining_names_a_missing_section() {
        let sections = plan(10_000, 0.25, &SectionSettings { samples: 5000, margin_m: 10.0 });
        let part = |s: &Section| SectionClean {
            section: *s,
            stats: vec![],
            kept: vec![],
            core_m: vec![1.0; s.core.1 - s.core.0],
            decomposition: None,
        };
        let parts: Vec<_> = sections.iter().map(part).collect();
        assert_eq!(join(10_000, &parts).unwrap().len(), 10_000);
        let e = join(10_000, &parts[1..]).unwrap_err();
        assert!(e.contains("section 2 covers samples 5000-10000") && e.contains("sample 0 was next"), "{e}");
        assert!(join(10_000, &parts[..1]).unwrap_err().contains("5000 of 10000"));
    }

    /// Cleaning in sections comes as close to cleaning whole as a second whole cleaning with another seed does:
    /// the same overlaps, the same IMFs removed in every section, the dropper interval and span alike, and an RMS
    /// difference of the cleaned wire (on the chainages both keep) no larger than the seed's.
    #[test]
    fn a_record_cleaned_in_sections_differs_from_one_cleaned_whole_no_more_than_another_seed_does() {
        use crate::diagnose::synth::{synth_record, RecordSpec};
        use crate::io::{import_text, ImportSettings};
        use crate::signal::clean::{clean, CleanSettings, Cleaned};
        let spec = RecordSpec { length_m: 6000.0, seed: 5, ..Default::default() };
        let record = import_text("r.csv", &synth_record(&spec).unwrap().text, &ImportSettings::default()).unwrap();
        let base = CleanSettings {
            eemd: crate::signal::eemd::EemdSettings { trials: 20, ..Default::default() },
            ..CleanSettings::default()
        };
        let run = |settings: &CleanSettings| clean(&record, settings, &RunControl::default()).unwrap();
        let whole = run(&base);
        let mut other_seed = base.clone();
        other_seed.eemd.seed = 1;
        let reseeded = run(&other_seed);
        let sectioned =
            run(&CleanSettings { sections: Some(SectionSettings { samples: 8192, margin_m: 200.0 }), ..base.clone() });
        assert_eq!(sectioned.sections.len(), 3);
        assert!(whole.sections.is_empty());
        let removed = |c: &Cleaned, imfs: usize| (1..=imfs).filter(|k| !c.kept.contains(k)).collect::<Vec<_>>();
        let whole_removed = removed(&whole, whole.stats.len());
        for s in &sectioned.sections {
            let kept_here = Cleaned { kept: s.kept.clone(), ..whole.clone() };
            assert_eq!(removed(&kept_here, s.imfs), whole_removed, "section {}", s.section.index + 1);
        }
        // RMS over the samples outside every overlap of both, m.
        let rms = |a: &Cleaned| {
            let inside = |c: &Cleaned, i: usize| c.overlaps.iter().any(|o| (o.start..o.end).contains(&i));
            let d: Vec<f64> = (0..record.cwi_m.len())
                .filter(|&i| !inside(a, i) && !inside(&whole, i))
                .map(|i| a.cleaned_m[i] - whole.cleaned_m[i])
                .collect();
            (d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt()
        };
        let (by_sections, by_seed) = (rms(&sectioned), rms(&reseeded));
        assert!(by_sections > 0.0 && by_sections <= 1.1 * by_seed, "sections {by_sections} m, seed {by_seed} m");
        assert_eq!(sectioned.overlaps.len(), whole.overlaps.len());
        let interval = |c: &Cleaned| c.envelope.dropper_interval_m;
        let seed_gap = (interval(&reseeded) - interval(&whole)).abs();
        assert!((interval(&sectioned) - interval(&whole)).abs() <= seed_gap.max(0.05));
        assert_eq!(sectioned.envelope.span_m.map(f64::round), whole.envelope.span_m.map(f64::round));
        // The first section's decomposition stands for the record's in the views.
        // Three cores of 8001 samples; the first has 200 m (800 samples) beyond its end.
        assert_eq!(sectioned.sections[0].section, Section { index: 0, core: (0, 8001), decomposed: (0, 8801) });
        assert_eq!(sectioned.decomposition.residue.len(), 8801);
    }
}
