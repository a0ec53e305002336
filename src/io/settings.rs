//! Import settings: every detection guess can be overridden; `Default` detects everything.

use serde::{Deserialize, Serialize};

use super::detect::Delimiter;

/// A length unit of a chainage or height column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    Mm,
    M,
    Km,
}

impl LengthUnit {
    /// Metres per unit.
    pub fn to_m(self) -> f64 {
        match self {
            LengthUnit::Mm => 1e-3,
            LengthUnit::M => 1.0,
            LengthUnit::Km => 1e3,
        }
    }

    pub fn symbol(self) -> &'static str {
        match self {
            LengthUnit::Mm => "mm",
            LengthUnit::M => "m",
            LengthUnit::Km => "km",
        }
    }

    /// The unit a user names by its symbol (`mm`, `m`, `km`), as the CLI's options and the Data view's
    /// choices give it.
    pub fn from_symbol(text: &str) -> Option<Self> {
        [LengthUnit::Mm, LengthUnit::M, LengthUnit::Km].into_iter().find(|u| u.symbol() == text.trim())
    }
}

impl ColumnKind {
    /// `height` or `irregularity`, as the CLI's `--kind` and the Data view's choice name it.
    pub fn name(self) -> &'static str {
        match self {
            ColumnKind::Height => "height",
            ColumnKind::Irregularity => "irregularity",
        }
    }

    pub fn from_name(text: &str) -> Option<Self> {
        [ColumnKind::Height, ColumnKind::Irregularity].into_iter().find(|k| k.name() == text.trim())
    }
}

/// What the vertical column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ColumnKind {
    /// Absolute contact-wire height above rail; the nominal height is removed.
    Height,
    /// A ready irregularity (deviation from nominal); used as it is.
    Irregularity,
}

/// How the nominal contact-wire height is found before it is removed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase", tag = "kind", content = "value_m")]
pub enum NominalHeight {
    /// The median of the heights (robust to spikes and overlaps).
    #[default]
    Median,
    /// A given nominal height, in m.
    Given(f64),
}

/// A column chosen by the user: by its 0-based position or by its header name.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ColumnRef {
    /// 0-based.
    Index(usize),
    /// A header name: matched whole (case and spaces aside), then without its group prefix and unit, then as
    /// the one name that contains it.
    Name(String),
}

impl ColumnRef {
    /// What a user typed: a 1-based column number or a name.
    pub fn parse_user(text: &str) -> Option<ColumnRef> {
        let t = text.trim();
        if t.is_empty() {
            return None;
        }
        Some(match t.parse::<usize>() {
            Ok(n) if n >= 1 => ColumnRef::Index(n - 1),
            _ => ColumnRef::Name(t.to_owned()),
        })
    }
}

impl ColumnRef {
    /// What a user typed in a column field: empty for "detect", a 1-based number or a header name; 0 is
    /// refused (columns are numbered from 1).
    pub fn parse_field(field: &str, text: &str) -> Result<Option<ColumnRef>, crate::view_state::fields::FieldError> {
        if text.trim() == "0" {
            return Err(crate::view_state::fields::FieldError {
                field: field.to_owned(),
                text: "0".to_owned(),
                expected: "a column number from 1, or a header name (columns are numbered from 1)".to_owned(),
            });
        }
        Ok(ColumnRef::parse_user(text))
    }
}

impl std::fmt::Display for ColumnRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ColumnRef::Index(i) => write!(f, "column {}", i + 1),
            ColumnRef::Name(n) => write!(f, "column '{n}'"),
        }
    }
}

/// Import settings. `None` means "detect and report".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ImportSettings {
    pub delimiter: Option<Delimiter>,
    pub has_header: Option<bool>,
    /// The chainage column.
    pub chainage_column: Option<ColumnRef>,
    /// The height (or irregularity) column.
    pub height_column: Option<ColumnRef>,
    pub chainage_unit: Option<LengthUnit>,
    pub height_unit: Option<LengthUnit>,
    pub height_kind: Option<ColumnKind>,
    /// `Some(true)` reads `5301,25` as 5301.25.
    pub decimal_comma: Option<bool>,
    pub nominal_height: NominalHeight,
    /// Sampling interval of the output grid in m; `None` takes the median chainage step.
    pub dx_m: Option<f64>,
    /// Gaps up to this length (m) are filled by linear interpolation and read as measured.
    pub max_gap_m: f64,
    /// Longer gaps up to this length (m) are filled too but marked unmeasured (a dropper point may lie in
    /// them: the diagnosis leaves them out); a longer gap splits the file into sections, records of their own.
    pub max_unmeasured_m: f64,
    /// Which section (1-based) of a file whose chainage restarts or breaks off is imported; `None`: the longest.
    pub section: Option<usize>,
}

impl Default for ImportSettings {
    fn default() -> Self {
        ImportSettings {
            delimiter: None,
            has_header: None,
            chainage_column: None,
            height_column: None,
            chainage_unit: None,
            height_unit: None,
            height_kind: None,
            decimal_comma: None,
            nominal_height: NominalHeight::Median,
            dx_m: None,
            // A dropper interval is about 5-10 m: a gap up to 2 m cannot hide a dropper point.
            max_gap_m: 2.0,
            // A few spans: a sensor's dropout at a bridge or a clamp, not a tunnel or a station the car
            // crossed without measuring (the wire either side is then two records).
            max_unmeasured_m: 200.0,
            section: None,
        }
    }
}
