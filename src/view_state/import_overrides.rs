//! The Data view's "Override what was detected": every guess of the importer (and every import setting the
//! CLI's `cwi import` takes) as the text a person typed or chose, kept with the other forms, and parsed into
//! [`ImportSettings`] when the file is read again. An empty field is "auto": the importer detects it.

use serde::{Deserialize, Serialize};

use super::fields::{number, FieldError};
use crate::io::{ColumnKind, ColumnRef, ImportSettings, LengthUnit, NominalHeight};

/// The overrides as typed. `Default` is every field on "auto", and the gap lengths of
/// [`ImportSettings::default`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ImportOverrides {
    /// A 1-based column number or a header name.
    pub chainage_column: String,
    pub height_column: String,
    /// Which section (1-based) of a file whose chainage restarts or breaks off.
    pub section: String,
    /// A unit's symbol (`m`, `km`, `mm`).
    pub chainage_unit: String,
    pub height_unit: String,
    /// `height` or `irregularity`.
    pub kind: String,
    /// `yes` or `no`.
    pub decimal_comma: String,
    pub header: String,
    /// mm.
    pub nominal_mm: String,
    /// The output grid's interval, m.
    pub dx_m: String,
    /// Gaps up to this length (m) are filled and read as measured.
    pub max_gap_m: String,
    /// Longer gaps up to this length (m) are filled and marked unmeasured; a longer one splits the file.
    pub max_unmeasured_m: String,
}

impl Default for ImportOverrides {
    fn default() -> Self {
        let d = ImportSettings::default();
        ImportOverrides {
            chainage_column: String::new(),
            height_column: String::new(),
            section: String::new(),
            chainage_unit: String::new(),
            height_unit: String::new(),
            kind: String::new(),
            decimal_comma: String::new(),
            header: String::new(),
            nominal_mm: String::new(),
            dx_m: String::new(),
            max_gap_m: d.max_gap_m.to_string(),
            max_unmeasured_m: d.max_unmeasured_m.to_string(),
        }
    }
}

impl ImportOverrides {
    /// The settings to read the file with, or the first field that does not parse, named with its text. The
    /// ranges the values must meet are the importer's to check (it names the setting and the file).
    pub fn settings(&self) -> Result<ImportSettings, FieldError> {
        let section = match self.section.trim() {
            "" => None,
            v => Some(v.parse::<usize>().ok().filter(|&k| k >= 1).ok_or_else(|| FieldError {
                field: "section".to_owned(),
                text: v.to_owned(),
                expected: "a section number (1, 2, ...)".to_owned(),
            })?),
        };
        let yes_no = |t: &str| match t.trim() {
            "yes" => Some(true),
            "no" => Some(false),
            _ => None,
        };
        let nominal_height = match self.nominal_mm.trim() {
            "" => NominalHeight::Median,
            v => NominalHeight::Given(number("nominal height", v, "a number of mm")? * 1e-3),
        };
        let dx_m = match self.dx_m.trim() {
            "" => None,
            v => Some(number("sampling interval", v, "a number of metres")?),
        };
        let metres = |field: &str, text: &str| number(field, text, "zero or a positive number of metres");
        Ok(ImportSettings {
            chainage_column: ColumnRef::parse_field("chainage column", &self.chainage_column)?,
            height_column: ColumnRef::parse_field("height column", &self.height_column)?,
            chainage_unit: LengthUnit::from_symbol(&self.chainage_unit),
            height_unit: LengthUnit::from_symbol(&self.height_unit),
            height_kind: ColumnKind::from_name(&self.kind),
            decimal_comma: yes_no(&self.decimal_comma),
            has_header: yes_no(&self.header),
            nominal_height,
            dx_m,
            max_gap_m: metres("longest gap read as measured", &self.max_gap_m)?,
            max_unmeasured_m: metres("longest gap filled as unmeasured", &self.max_unmeasured_m)?,
            section,
            ..ImportSettings::default()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_read_as_the_importers_defaults() {
        assert_eq!(ImportOverrides::default().settings(), Ok(ImportSettings::default()));
    }

    #[test]
    fn each_override_reaches_its_setting() {
        let o = ImportOverrides {
            chainage_column: "1".into(),
            height_column: "height_mm".into(),
            section: " 2 ".into(),
            chainage_unit: "km".into(),
            height_unit: "mm".into(),
            kind: "irregularity".into(),
            decimal_comma: "yes".into(),
            header: "no".into(),
            nominal_mm: "5300".into(),
            dx_m: "0.1".into(),
            max_gap_m: "0.5".into(),
            max_unmeasured_m: "50".into(),
        };
        let s = o.settings().unwrap();
        assert_eq!(s.chainage_column, Some(ColumnRef::Index(0)));
        assert_eq!(s.height_column, Some(ColumnRef::Name("height_mm".into())));
        assert_eq!(s.section, Some(2));
        assert_eq!((s.chainage_unit, s.height_unit), (Some(LengthUnit::Km), Some(LengthUnit::Mm)));
        assert_eq!(s.height_kind, Some(ColumnKind::Irregularity));
        assert_eq!((s.decimal_comma, s.has_header), (Some(true), Some(false)));
        assert_eq!(s.nominal_height, NominalHeight::Given(5.3));
        assert_eq!((s.dx_m, s.max_gap_m, s.max_unmeasured_m), (Some(0.1), 0.5, 50.0));
    }

    #[test]
    fn a_field_that_does_not_parse_is_named_with_its_text() {
        let bad = |f: fn(&mut ImportOverrides)| {
            let mut o = ImportOverrides::default();
            f(&mut o);
            o.settings().unwrap_err().to_string()
        };
        assert_eq!(bad(|o| o.section = "0".into()), "section: '0' is not a section number (1, 2, ...)");
        assert_eq!(bad(|o| o.nominal_mm = "5,3 m".into()), "nominal height: '5,3 m' is not a number of mm");
        assert_eq!(
            bad(|o| o.max_gap_m = "two".into()),
            "longest gap read as measured: 'two' is not zero or a positive number of metres"
        );
        assert_eq!(
            bad(|o| o.max_unmeasured_m = String::new()),
            "longest gap filled as unmeasured: '' is not zero or a positive number of metres"
        );
        assert!(bad(|o| o.height_column = "0".into()).starts_with("height column: '0' is not a column number from 1"));
        assert_eq!(bad(|o| o.dx_m = "fine".into()), "sampling interval: 'fine' is not a number of metres");
    }
}
