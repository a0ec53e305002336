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

/// Import settings. `None` means "detect and report".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ImportSettings {
    pub delimiter: Option<Delimiter>,
    pub has_header: Option<bool>,
    /// 0-based index of the chainage column.
    pub chainage_column: Option<usize>,
    /// 0-based index of the height (or irregularity) column.
    pub height_column: Option<usize>,
    pub chainage_unit: Option<LengthUnit>,
    pub height_unit: Option<LengthUnit>,
    pub height_kind: Option<ColumnKind>,
    /// `Some(true)` reads `5301,25` as 5301.25.
    pub decimal_comma: Option<bool>,
    pub nominal_height: NominalHeight,
    /// Sampling interval of the output grid in m; `None` takes the median chainage step.
    pub dx_m: Option<f64>,
    /// Gaps up to this length (m) are filled by linear interpolation; longer gaps are refused.
    pub max_gap_m: f64,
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
        }
    }
}
