//! The dashboard's domain state as a plain struct: what is loaded, what is loading, what went wrong.
//! Signals hold it; its rules (a failed load keeps the previous record) are tested natively.

use crate::io::Record;
use crate::signal::clean::Cleaned;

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
            }
            Err(message) => self.error = Some(message),
        }
    }

    pub fn begin_clean(&mut self) {
        self.cleaning = true;
        self.clean_error = None;
    }

    /// A finished cleaning job; a failure keeps the previous result.
    pub fn finish_clean(&mut self, result: Result<Cleaned, String>) {
        self.cleaning = false;
        match result {
            Ok(c) => self.cleaned = Some(c),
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
}
