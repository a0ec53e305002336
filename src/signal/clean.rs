//! The first half of the paper's section III as one stage: decompose the measured CWI, keep the IMFs that
//! describe the wire, cut out the overlaps (and the gaps the import marked unmeasured) and take the upper envelope
//! (the dropper points).

use serde::{Deserialize, Serialize};

use super::ceemdan::ceemdan;
use super::eemd::{eemd, EemdError, EemdSettings, RunControl};
use super::emd::{emd, Decomposition};
use super::envelope::{cue_through_peaks, EnvelopeError, EnvelopeSettings, UpperEnvelope};
use super::imf::{imf_stats, ImfSelection, ImfStats};
use super::overlap::{clean_segments, record_overlaps, spliced, Overlap, OverlapSettings};
use super::sections::{self, SectionClean, SectionSettings, SectionSummary};
use super::spikes::{despike, SpikeSettings};
use crate::io::Record;
use crate::limits::{Limit, OutOfRange};

/// Which decomposition cleans the record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    Emd,
    /// The paper's choice.
    #[default]
    Eemd,
    Ceemdan,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CleanSettings {
    /// Replace spikes by a short running median before decomposing (`None`: decompose the raw record, as
    /// the paper did). On by default: EEMD spreads a 300 mm spike over IMFs up to 10 m wavelength, where it
    /// would make a false dropper point (docs/validation.md, IMF selection).
    pub despike: Option<SpikeSettings>,
    pub method: Method,
    /// Ensemble settings (for EMD only `emd` is used).
    pub eemd: EemdSettings,
    pub selection: ImfSelection,
    pub overlaps: OverlapSettings,
    pub envelope: EnvelopeSettings,
    /// Clean a record longer than a section section by section ([`super::sections`]); `None`: decompose it
    /// whole (the CLI's default; the dashboard cuts records over a million samples).
    pub sections: Option<SectionSettings>,
}

/// Everything the stage produced, for the views and the next stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cleaned {
    /// Samples replaced as spikes before the decomposition.
    pub spikes: Vec<usize>,
    /// The record's decomposition; cleaned in sections, the first section's.
    pub decomposition: Decomposition,
    pub stats: Vec<ImfStats>,
    /// 1-based IMFs summed (with the residue) into `cleaned_m`.
    pub kept: Vec<usize>,
    /// Reconstruction from the kept IMFs and the residue, on the record's grid, m.
    pub cleaned_m: Vec<f64>,
    pub overlaps: Vec<Overlap>,
    /// Sample ranges between overlaps and unmeasured gaps.
    pub segments: Vec<(usize, usize)>,
    /// `cleaned_m` with the overlaps and unmeasured gaps cut out and the segments joined, m.
    pub without_overlaps_m: Vec<f64>,
    /// Upper envelope of `without_overlaps_m` (its own grid: indices into that signal). Its `span_m` is
    /// estimated from the peaks' true chainages, so the cut-out overlaps do not shift the pattern.
    pub envelope: UpperEnvelope,
    /// Chainage of each envelope peak (dropper-point estimate), m.
    pub peaks_m: Vec<f64>,
    /// The sections it was cleaned in, each with its own IMF choice; empty for a record decomposed whole.
    #[serde(default)]
    pub sections: Vec<SectionSummary>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CleanError {
    #[error("decomposition: {0}")]
    Decomposition(#[from] EemdError),
    #[error("upper envelope: {0}")]
    Envelope(#[from] EnvelopeError),
    #[error("the IMF selection keeps nothing of {imfs} IMFs: {rule}")]
    NothingKept { imfs: usize, rule: String },
    #[error("cleaning settings: {0}")]
    Settings(#[from] OutOfRange),
    #[error("sections: {0}")]
    Sections(String),
}

impl CleanSettings {
    /// Every length and level of the stage after the decomposition against the range it is made for (the
    /// decomposition's own settings are checked by [`super::eemd::check`]).
    pub fn check(&self) -> Result<(), OutOfRange> {
        let within = |quantity: &'static str, unit: &'static str, value: f64, min: f64, max: f64| {
            Limit { quantity, unit, min, max, reason: "the range the cleaning stage is made for" }
                .check(value)
                .map(|_| ())
        };
        if let Some(d) = &self.despike {
            within("despike window", "m", d.window_m, 0.01, 1000.0)?;
            within("least spike", "m", d.min_jump_m, 0.0, 100.0)?;
        }
        if let ImfSelection::MinWavelength { metres } = self.selection {
            within("shortest kept wavelength", "m", metres, 0.0, 1e6)?;
        }
        if let ImfSelection::Indices { keep } = &self.selection {
            for &k in keep {
                within("kept IMF", "", k as f64, 1.0, 64.0)?;
            }
        }
        let o = &self.overlaps;
        within("overlap rise", "m", o.min_rise_m, 0.0, 100.0)?;
        within("overlap baseline window", "m", o.baseline_window_m, 0.01, 1e5)?;
        within("shortest overlap", "m", o.min_length_m, 0.0, 1e5)?;
        within("overlap edge fraction", "", o.edge_fraction, 0.0, 1.0)?;
        within("overlap margin", "m", o.margin_m, 0.0, 1e4)?;
        within("envelope window", "m", self.envelope.window_m, 0.01, 1000.0)?;
        if let Some(s) = &self.sections {
            sections::check(s)?;
        }
        Ok(())
    }
}

/// Decomposes the record's CWI.
pub fn decompose(signal: &[f64], settings: &CleanSettings, control: &RunControl) -> Result<Decomposition, EemdError> {
    decompose_with_amplitude(signal, settings, None, control)
}

/// [`decompose`] with the EEMD noise's standard deviation given (m; `None`: `noise` times the signal's), as a
/// section of a long record takes the whole record's ([`super::sections`]). CEEMDAN scales its own noise.
pub fn decompose_with_amplitude(
    signal: &[f64],
    settings: &CleanSettings,
    amplitude: Option<f64>,
    control: &RunControl,
) -> Result<Decomposition, EemdError> {
    match (settings.method, amplitude) {
        (Method::Emd, _) => {
            super::eemd::check(signal, &EemdSettings { trials: 1, ..settings.eemd })?;
            Ok(emd(signal, &settings.eemd.emd))
        }
        (Method::Eemd, None) => eemd(signal, &settings.eemd, control),
        (Method::Eemd, Some(a)) => super::eemd::eemd_with_amplitude(signal, &settings.eemd, a, control),
        (Method::Ceemdan, _) => ceemdan(signal, &settings.eemd, control),
    }
}

/// The stage after the decomposition: selection, overlaps, envelope. Cheap, so views can rerun it live.
pub fn from_decomposition(
    record: &Record,
    spikes: Vec<usize>,
    decomposition: Decomposition,
    settings: &CleanSettings,
) -> Result<Cleaned, CleanError> {
    settings.check()?;
    let stats = imf_stats(&decomposition, record.dx_m);
    let kept0 = settings.selection.kept(&stats);
    if kept0.is_empty() && decomposition.residue.iter().all(|&v| v == 0.0) {
        return Err(CleanError::NothingKept { imfs: stats.len(), rule: format!("{:?}", settings.selection) });
    }
    let cleaned_m = decomposition.reconstruct(kept0.iter().copied(), true);
    let kept = kept0.iter().map(|k| k + 1).collect();
    let reconstruction = Reconstruction { decomposition, stats, kept, cleaned_m, sections: Vec::new() };
    from_reconstruction(record, spikes, reconstruction, settings)
}

/// What the decomposition and the IMF choice gave, before overlaps and envelope.
pub struct Reconstruction {
    pub decomposition: Decomposition,
    pub stats: Vec<ImfStats>,
    /// 1-based.
    pub kept: Vec<usize>,
    pub cleaned_m: Vec<f64>,
    pub sections: Vec<SectionSummary>,
}

/// The stage after the reconstruction: overlaps and envelope (a new envelope window reruns only this).
pub fn from_reconstruction(
    record: &Record,
    spikes: Vec<usize>,
    r: Reconstruction,
    settings: &CleanSettings,
) -> Result<Cleaned, CleanError> {
    settings.check()?;
    let cleaned_m = r.cleaned_m;
    let overlaps = record_overlaps(record, &cleaned_m, &settings.overlaps);
    // The unmeasured gaps are cut out with the overlaps: their straight line has no dropper point to give.
    let mut cuts: Vec<std::ops::Range<usize>> = overlaps.iter().map(|o| o.start..o.end).collect();
    cuts.extend(record.unmeasured_samples());
    cuts.sort_by_key(|r| r.start);
    let segments = clean_segments(cleaned_m.len(), &cuts);
    let without_overlaps_m = spliced(&cleaned_m, &segments);
    // The interval and span from the peaks' true chainages, so the cut-out stretches do not shift the pattern.
    let (cue_m, peaks) = cue_through_peaks(&without_overlaps_m, record.dx_m, &settings.envelope)?;
    let peaks_m: Vec<f64> = peaks.iter().map(|&p| record.x_m(spliced_to_record(&segments, p))).collect();
    let envelope = UpperEnvelope::with_peak_chainages(cue_m, peaks, &peaks_m);
    Ok(Cleaned {
        spikes,
        peaks_m,
        kept: r.kept,
        decomposition: r.decomposition,
        stats: r.stats,
        cleaned_m,
        overlaps,
        segments,
        without_overlaps_m,
        envelope,
        sections: r.sections,
    })
}

/// The sections' results joined (in section order) into the record's cleaning: the first section's
/// decomposition and IMF choice stand for the record's in the views, each section's own are in `sections`.
pub fn from_sections(
    record: &Record,
    spikes: Vec<usize>,
    mut parts: Vec<SectionClean>,
    settings: &CleanSettings,
) -> Result<Cleaned, CleanError> {
    parts.sort_by_key(|p| p.section.index);
    let cleaned_m = sections::join(record.cwi_m.len(), &parts).map_err(CleanError::Sections)?;
    if let Some(p) = parts.iter().find(|p| p.kept.is_empty()) {
        let rule = format!("{:?} in section {}", settings.selection, p.section.index + 1);
        return Err(CleanError::NothingKept { imfs: p.stats.len(), rule });
    }
    let summaries = parts
        .iter()
        .map(|p| SectionSummary { section: p.section, imfs: p.stats.len(), kept: p.kept.clone() })
        .collect();
    let first = parts.swap_remove(0);
    let decomposition = first.decomposition.unwrap_or(Decomposition { imfs: Vec::new(), residue: Vec::new() });
    let reconstruction =
        Reconstruction { decomposition, stats: first.stats, kept: first.kept, cleaned_m, sections: summaries };
    from_reconstruction(record, spikes, reconstruction, settings)
}

/// Whether `settings` clean a record of `n` samples in sections, and in which.
pub fn section_plan(n: usize, dx_m: f64, settings: &CleanSettings) -> Option<Vec<sections::Section>> {
    let s = settings.sections.as_ref()?;
    (n > s.samples).then(|| sections::plan(n, dx_m, s))
}

/// Index in the record of sample `p` of the spliced (overlap-free) signal.
pub fn spliced_to_record(segments: &[(usize, usize)], mut p: usize) -> usize {
    for &(a, b) in segments {
        if p < b - a {
            return a + p;
        }
        p -= b - a;
    }
    segments.last().map_or(p, |s| s.1)
}

/// Index in the spliced (overlap-free) signal of record sample `i`; `None` inside a cut-out overlap.
pub fn record_to_spliced(segments: &[(usize, usize)], i: usize) -> Option<usize> {
    let mut before = 0;
    for &(a, b) in segments {
        if (a..b).contains(&i) {
            return Some(before + i - a);
        }
        before += b - a;
    }
    None
}

/// The whole stage.
pub fn clean(record: &Record, settings: &CleanSettings, control: &RunControl) -> Result<Cleaned, CleanError> {
    settings.check()?;
    let (signal, spikes) = prepare(record, settings);
    if let Some(plan) = section_plan(signal.len(), record.dx_m, settings) {
        let amplitude = sections::noise_amplitude(&signal, settings);
        let parts = plan
            .iter()
            .map(|s| {
                let stretch = &signal[s.decomposed.0..s.decomposed.1];
                sections::clean_section(stretch, s, amplitude, record.dx_m, settings, s.index == 0, control)
            })
            .collect::<Result<Vec<_>, _>>()?;
        return from_sections(record, spikes, parts, settings);
    }
    let decomposition = decompose(&signal, settings, control)?;
    from_decomposition(record, spikes, decomposition, settings)
}

/// The signal that is decomposed: the record's CWI, despiked if the settings ask for it, and the spikes.
pub fn prepare(record: &Record, settings: &CleanSettings) -> (Vec<f64>, Vec<usize>) {
    match &settings.despike {
        Some(spike_settings) => despike(&record.cwi_m, record.dx_m, spike_settings),
        None => (record.cwi_m.clone(), Vec::new()),
    }
}

impl Default for CleanSettings {
    fn default() -> Self {
        CleanSettings {
            despike: Some(SpikeSettings::default()),
            method: Method::default(),
            eemd: EemdSettings::default(),
            selection: ImfSelection::default(),
            overlaps: OverlapSettings::default(),
            envelope: EnvelopeSettings::default(),
            sections: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{record_to_spliced, spliced_to_record};

    #[test]
    fn record_and_spliced_indices_map_both_ways_and_overlaps_have_no_spliced_index() {
        // Samples 0-99 and 130-199 kept, 100-129 an overlap.
        let segments = [(0, 100), (130, 200)];
        for i in (0..100).chain(130..200) {
            let p = record_to_spliced(&segments, i).unwrap();
            assert_eq!(spliced_to_record(&segments, p), i);
        }
        assert_eq!(record_to_spliced(&segments, 130), Some(100));
        assert!((100..130).chain(200..210).all(|i| record_to_spliced(&segments, i).is_none()));
    }
}
