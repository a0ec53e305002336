//! The dashboard's domain state as a plain struct: what is loaded, what is loading, what went wrong.
//! Signals hold it; its rules (a failed load keeps the previous record) are tested natively.

use crate::fitting::{spectra, FitState, Spectra};
use crate::io::Record;
use crate::sampling::SampleSet;
use crate::signal::clean::Cleaned;
use crate::signal::psd::ArSettings;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Session {
    /// The record the views work on.
    pub record: Option<Record>,
    /// The file being imported, if any.
    pub loading: Option<String>,
    /// The last load's error, shown until the next successful load.
    pub error: Option<String>,
    /// The cleaning stage's result for `record` (EEMD, overlaps, upper envelope).
    pub cleaned: Option<Cleaned>,
    /// Whether a cleaning job is running, and the last one's error.
    pub cleaning: bool,
    pub clean_error: Option<String>,
    /// The CUE's spectra and the band fit the user is editing (from `cleaned`).
    pub spectra: Option<Spectra>,
    pub fit: Option<FitState>,
    /// The last generated sample set, whether one is being generated, and the last attempt's error.
    pub samples: Option<SampleSet>,
    pub sampling: bool,
    pub samples_error: Option<String>,
}

impl Session {
    pub fn begin_load(&mut self, file: &str) {
        self.loading = Some(file.to_owned());
    }

    /// A finished import: success replaces the record and clears the error; failure keeps the record.
    pub fn finish_load(&mut self, result: Result<Record, String>) {
        self.loading = None;
        match result {
            Ok(record) => {
                self.record = Some(record);
                self.error = None;
                self.cleaned = None;
                self.clean_error = None;
                self.spectra = None;
                self.fit = None;
            }
            Err(message) => self.error = Some(message),
        }
    }

    pub fn begin_samples(&mut self) {
        self.sampling = true;
        self.samples_error = None;
    }

    /// A finished sample set; a failure keeps the previous one.
    pub fn finish_samples(&mut self, result: Result<SampleSet, String>) {
        self.sampling = false;
        match result {
            Ok(set) => self.samples = Some(set),
            Err(e) => self.samples_error = Some(e),
        }
    }

    pub fn begin_clean(&mut self) {
        self.cleaning = true;
        self.clean_error = None;
    }

    /// A finished cleaning job: the CUE's spectra and a fit with the paper's bands follow. A failure keeps the
    /// previous result.
    pub fn finish_clean(&mut self, result: Result<Cleaned, String>) {
        self.cleaning = false;
        let dx = self.record.as_ref().map_or(1.0, |r| r.dx_m);
        let result = result.and_then(|c| {
            let s = spectra(&c.envelope.cue_m, dx, &ArSettings::default())?;
            let fit = FitState::new(&s)?;
            Ok((c, s, fit))
        });
        match result {
            Ok((c, s, fit)) => {
                self.cleaned = Some(c);
                self.spectra = Some(s);
                self.fit = Some(fit);
            }
            Err(e) => self.clean_error = Some(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::{import_text, ImportSettings};

    #[test]
    fn a_failed_load_keeps_the_previous_record() {
        let good = import_text("a.csv", "x,h\n0,5.3\n1,5.31\n2,5.30\n3,5.29\n", &ImportSettings::default()).unwrap();
        let mut s = Session::default();
        s.begin_load("a.csv");
        s.finish_load(Ok(good.clone()));
        assert_eq!((s.record.as_ref(), s.loading.as_ref(), s.error.as_ref()), (Some(&good), None, None));
        s.begin_load("bad.csv");
        s.finish_load(Err("bad.csv: line 2 ...".into()));
        assert_eq!(s.record.as_ref(), Some(&good));
        assert_eq!(s.error.as_deref(), Some("bad.csv: line 2 ..."));
        s.finish_load(Ok(good));
        assert_eq!(s.error, None);
    }

    #[test]
    fn cleaning_brings_the_spectrum_and_a_fit_and_a_failure_keeps_them() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/line_b.tsv"));
        let Ok(text) = text else { return eprintln!("shared sample data not present; skipped") };
        let record = import_text("line_b.tsv", &text, &ImportSettings::default()).unwrap();
        let mut s = Session::default();
        s.finish_load(Ok(record.clone()));
        s.begin_clean();
        assert!(s.cleaning);
        let settings = crate::signal::clean::CleanSettings {
            eemd: crate::signal::eemd::EemdSettings { trials: 4, ..Default::default() },
            ..Default::default()
        };
        let c = crate::signal::clean::clean(&record, &settings, &Default::default()).unwrap();
        s.finish_clean(Ok(c));
        assert!(!s.cleaning && s.cleaned.is_some());
        assert_eq!(s.fit.as_ref().unwrap().fits.len(), 3);
        let kept = s.clone();
        s.begin_clean();
        s.finish_clean(Err("worker died".into()));
        assert_eq!((&s.cleaned, &s.fit), (&kept.cleaned, &kept.fit));
        assert_eq!(s.clean_error.as_deref(), Some("worker died"));
        s.finish_load(Ok(record));
        assert!(s.cleaned.is_none() && s.fit.is_none(), "a new record starts the stages afresh");
    }
}
