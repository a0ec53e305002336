//! The imported record and the report of how it was read.

use serde::{Deserialize, Serialize};

use super::detect::Detected;
use super::grid::{Gap, Gridded};
use super::median::median_in;
use super::settings::{ColumnKind, ImportSettings, LengthUnit, NominalHeight};
use super::table::Table;
use super::threads::map_in_place;

/// A contact-wire irregularity record on a uniform, increasing chainage grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Chainage of the first sample, m.
    pub x0_m: f64,
    /// Sampling interval, m.
    pub dx_m: f64,
    /// CWI (height minus nominal height), m, positive up.
    pub cwi_m: Vec<f64>,
    /// The nominal height that was removed, m (0 for a ready irregularity column).
    pub nominal_height_m: f64,
    pub report: ImportReport,
}

impl Record {
    /// Chainage of sample `i`, m.
    pub fn x_m(&self, i: usize) -> f64 {
        self.x0_m + i as f64 * self.dx_m
    }

    /// Length from the first to the last sample, m.
    pub fn length_m(&self) -> f64 {
        self.cwi_m.len().saturating_sub(1) as f64 * self.dx_m
    }
}

/// What the import found and did: enough to reproduce it, and to judge whether to override a guess.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImportReport {
    pub file: String,
    /// Data rows read (header, comment and blank lines excluded).
    pub rows: usize,
    /// Samples on the output grid.
    pub samples: usize,
    pub dx_m: f64,
    pub length_m: f64,
    pub first_chainage_m: f64,
    pub detected: Detected,
    pub chainage_unit: LengthUnit,
    pub height_unit: LengthUnit,
    pub height_kind: ColumnKind,
    pub comment_lines: usize,
    /// The file ran against the chainage; it was reversed.
    pub reversed: bool,
    /// Rows folded into a neighbour with the same chainage (their heights averaged).
    pub duplicates: usize,
    /// Rows without a height value.
    pub missing_values: usize,
    /// Stretches filled by linear interpolation.
    pub gaps: Vec<Gap>,
    /// The samples were interpolated onto a uniform grid (uneven, rounded or gapped chainage).
    pub resampled: bool,
    /// Largest relative deviation of a chainage step from the sampling interval, before resampling.
    pub step_spread: f64,
    pub warnings: Vec<String>,
}

pub(crate) fn finish(
    file: &str,
    detected: &Detected,
    table: &mut Table,
    gridded: Gridded,
    kind: ColumnKind,
    settings: &ImportSettings,
) -> Record {
    let nominal_height_m = match (kind, settings.nominal_height) {
        (ColumnKind::Irregularity, _) => 0.0,
        (ColumnKind::Height, NominalHeight::Given(h)) => h,
        // The chainage column is no longer needed: its buffer (already in memory) holds the median's copy.
        (ColumnKind::Height, NominalHeight::Median) => median_in(&gridded.z_m, std::mem::take(&mut table.chainage)),
    };
    let mut cwi_m = gridded.z_m;
    map_in_place(&mut cwi_m, |z| z - nominal_height_m);
    let mut warnings = Vec::new();
    if gridded.reversed {
        warnings.push("chainage decreases along the file: the record was reversed".to_owned());
    }
    if gridded.duplicates > 0 {
        warnings.push(format!("{} row(s) repeat a chainage: their heights were averaged", gridded.duplicates));
    }
    if gridded.missing_values > 0 {
        warnings.push(format!("{} row(s) have no height value", gridded.missing_values));
    }
    for gap in &gridded.gaps {
        warnings.push(format!(
            "gap from {:.3} m to {:.3} m (line {}) filled by linear interpolation",
            gap.from_m, gap.to_m, gap.line
        ));
    }
    if gridded.resampled {
        warnings.push(format!(
            "resampled onto a uniform {} m grid (chainage steps deviated by up to {:.1} %)",
            gridded.dx_m,
            100.0 * gridded.step_spread
        ));
    }
    let samples = cwi_m.len();
    let length_m = samples.saturating_sub(1) as f64 * gridded.dx_m;
    Record {
        x0_m: gridded.x0_m,
        dx_m: gridded.dx_m,
        nominal_height_m,
        report: ImportReport {
            file: file.to_owned(),
            rows: table.line.len(),
            samples,
            dx_m: gridded.dx_m,
            length_m,
            first_chainage_m: gridded.x0_m,
            detected: detected.clone(),
            chainage_unit: detected.chainage_unit.unwrap_or(LengthUnit::M),
            height_unit: detected.height_unit.unwrap_or(LengthUnit::M),
            height_kind: kind,
            comment_lines: table.comment_lines,
            reversed: gridded.reversed,
            duplicates: gridded.duplicates,
            missing_values: gridded.missing_values,
            gaps: gridded.gaps,
            resampled: gridded.resampled,
            step_spread: gridded.step_spread,
            warnings,
        },
        cwi_m,
    }
}
