//! The imported record and the report of how it was read.

use serde::{Deserialize, Serialize};

use super::chainage::{Section, SectionStart};
use super::channels::{Channel, ChannelRole};
use super::columns::{REFUSE_HEIGHT_M, REFUSE_IRREGULARITY_M};
use super::detect::Detected;
use super::error::{Implausible, ImportError};
use super::grid::{Gap, Gridded};
use super::median::{median, median_in};
use super::names::Role;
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
    /// Side channels on the same grid (second wire, stagger, wear, speed, support marks).
    #[serde(default)]
    pub channels: Vec<Channel>,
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

    /// Sample ranges inside the gaps marked unmeasured (the import's straight line), in chainage order.
    pub fn unmeasured_samples(&self) -> Vec<std::ops::Range<usize>> {
        let n = self.cwi_m.len();
        self.report
            .gaps
            .iter()
            .filter(|g| g.unmeasured)
            .filter_map(|g| {
                // Strictly between the valid samples either side.
                let first = ((g.from_m - self.x0_m) / self.dx_m).floor() + 1.0;
                let end = ((g.to_m - self.x0_m) / self.dx_m).ceil();
                let (first, end) = (first.max(0.0) as usize, (end.max(0.0) as usize).min(n));
                (first < end).then_some(first..end)
            })
            .collect()
    }

    /// The first side channel with this role.
    pub fn channel(&self, role: ChannelRole) -> Option<&Channel> {
        self.channels.iter().find(|c| c.role == role)
    }

    /// Chainages of the support marks, m, when the file has a support column.
    pub fn support_marks_m(&self) -> Option<Vec<f64>> {
        let marks = self.channel(ChannelRole::Support)?;
        Some(marks.values.iter().enumerate().filter(|(_, v)| !v.is_nan()).map(|(i, _)| self.x_m(i)).collect())
    }

    /// Samples `range` of the record (clamped to it), side channels with them; the import's report is the
    /// whole file's.
    pub fn window(&self, range: std::ops::Range<usize>) -> Record {
        let n = self.cwi_m.len();
        let range = range.start.min(n)..range.end.min(n).max(range.start.min(n));
        Record {
            x0_m: self.x_m(range.start),
            dx_m: self.dx_m,
            cwi_m: self.cwi_m[range.clone()].to_vec(),
            nominal_height_m: self.nominal_height_m,
            report: self.report.clone(),
            channels: self
                .channels
                .iter()
                .map(|c| Channel {
                    values: c.values.get(range.clone()).map_or_else(Vec::new, <[f64]>::to_vec),
                    ..c.clone()
                })
                .collect(),
        }
    }
}

fn default_max_gap_m() -> f64 {
    ImportSettings::default().max_gap_m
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
    /// The longest gap read as measured (m): shorter gaps are filled and read as measured, longer ones are
    /// filled but marked unmeasured (the setting the file was read with; projects saved before it was kept
    /// were read with the default).
    #[serde(default = "default_max_gap_m")]
    pub max_gap_m: f64,
    /// The samples were interpolated onto a uniform grid (uneven, rounded or gapped chainage).
    pub resampled: bool,
    /// Largest relative deviation of a chainage step from the sampling interval, before resampling.
    pub step_spread: f64,
    /// For a resampled record, the white noise of the samples as read, scaled to a grid sample's share of its
    /// power per metre, m (the grid's own second differences read it low: interpolation averages neighbours).
    #[serde(default)]
    pub resampled_noise_m: Option<f64>,
    /// The file's sections: more than one when its chainage restarts or breaks off (each a record of its own).
    #[serde(default)]
    pub sections: Vec<Section>,
    /// Which of them (0-based) this record is.
    #[serde(default)]
    pub section: usize,
    pub warnings: Vec<String>,
}

pub(crate) fn finish(
    file: &str,
    detected: &Detected,
    table: &mut Table,
    gridded: Gridded,
    kind: ColumnKind,
    settings: &ImportSettings,
) -> Result<Record, ImportError> {
    let nominal_height_m = match (kind, settings.nominal_height) {
        (ColumnKind::Irregularity, _) => 0.0,
        (ColumnKind::Height, NominalHeight::Given(h)) => h,
        // The chainage column is no longer needed: its buffer (already in memory) holds the median's copy.
        (ColumnKind::Height, NominalHeight::Median) => median_in(&gridded.z_m, std::mem::take(&mut table.chainage)),
    };
    check_plausible(file, detected, &gridded.z_m, kind, nominal_height_m)?;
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
        warnings.push(if gap.unmeasured {
            format!(
                "gap of {:.3} m from {:.3} m to {:.3} m (line {}) not measured: longer than {} m, so a dropper \
                 point may lie in it; filled by linear interpolation on the grid, left out of the diagnosis",
                gap.to_m - gap.from_m,
                gap.from_m,
                gap.to_m,
                gap.line,
                settings.max_gap_m
            )
        } else {
            format!(
                "gap from {:.3} m to {:.3} m (line {}) filled by linear interpolation",
                gap.from_m, gap.to_m, gap.line
            )
        });
    }
    if gridded.resampled {
        warnings.push(if gridded.step_spread > super::grid::UNIFORM_TOLERANCE || gridded.gaps.is_empty() {
            format!(
                "resampled onto a uniform {} m grid (chainage steps deviated by up to {:.1} %)",
                gridded.dx_m,
                100.0 * gridded.step_spread
            )
        } else {
            format!("put on a uniform {} m grid to fill the gaps (the steps between them are even)", gridded.dx_m)
        });
    }
    if let Some(info) = detected.columns.iter().find(|c| c.column == detected.height_column + 1) {
        if !matches!(info.role, Role::Height | Role::Irregularity | Role::Other) {
            warnings.push(format!(
                "the height column '{}' is named as a {}: check that it holds the contact wire's height",
                info.name,
                info.role.describe()
            ));
        }
    }
    if gridded.sections.len() > 1 {
        let s = &gridded.sections[gridded.section];
        let breaks: Vec<String> = gridded.sections[1..]
            .iter()
            .map(|s| match s.begins {
                SectionStart::AfterGap { gap_m } => {
                    format!("a gap of {gap_m:.1} m without heights before line {}", s.first_line)
                }
                _ => format!("a restart at line {}", s.first_line),
            })
            .collect();
        warnings.push(format!(
            "the file holds {} sections (each a record of its own, never joined; broken by {}); section {} \
             (lines {}-{}, {:.2} to {:.2} m) was imported{}",
            gridded.sections.len(),
            breaks.join(", "),
            gridded.section + 1,
            s.first_line,
            s.last_line,
            s.from_m,
            s.to_m,
            if settings.section.is_some() { "" } else { ", the longest; choose another with --section K" }
        ));
    }
    for (spec, (bad, first)) in detected.channels.iter().zip(&table.extra_bad) {
        if let (n @ 1.., Some((line, value))) = (*bad, first) {
            warnings.push(format!(
                "side channel '{}': {n} value(s) are not numbers (first on line {line}: '{value}'), kept as missing",
                spec.name
            ));
        }
    }
    let channels = detected
        .channels
        .iter()
        .zip(gridded.channels)
        .map(|(spec, mut values)| {
            if spec.role == ChannelRole::SecondWire {
                map_in_place(&mut values, |z| z - nominal_height_m);
            }
            Channel {
                name: spec.name.clone(),
                column: spec.column + 1,
                role: spec.role,
                wire: spec.wire,
                unit: spec.role.si_unit().to_owned(),
                values,
            }
        })
        .collect();
    let samples = cwi_m.len();
    let max = crate::limits::max_record_samples();
    if samples > max {
        return Err(ImportError::TooLarge { file: file.to_owned(), samples, max });
    }
    let length_m = samples.saturating_sub(1) as f64 * gridded.dx_m;
    Ok(Record {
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
            max_gap_m: settings.max_gap_m,
            resampled: gridded.resampled,
            step_spread: gridded.step_spread,
            resampled_noise_m: gridded.resampled_noise_m,
            sections: gridded.sections,
            section: gridded.section,
            warnings,
        },
        cwi_m,
        channels,
    })
}

/// A column taken as the height must hold a wire's heights: 3-8 m above the rail (as a height), or a
/// deviation of at most a metre (as an irregularity). Anything else is refused, naming the column and why it
/// was taken, rather than imported as a record of nonsense.
fn check_plausible(
    file: &str,
    detected: &Detected,
    z_m: &[f64],
    kind: ColumnKind,
    nominal_height_m: f64,
) -> Result<(), ImportError> {
    let center = match kind {
        ColumnKind::Height => nominal_height_m,
        ColumnKind::Irregularity => median(z_m),
    };
    let fine = match kind {
        ColumnKind::Height => (REFUSE_HEIGHT_M.0..=REFUSE_HEIGHT_M.1).contains(&center),
        ColumnKind::Irregularity => center.abs() <= REFUSE_IRREGULARITY_M,
    };
    if fine {
        return Ok(());
    }
    let unit = detected.height_unit.unwrap_or(LengthUnit::M);
    let in_unit = |m: f64| (m / unit.to_m() * 1e6).round() / 1e6;
    let (lo, hi) = z_m.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &z| (a.min(z), b.max(z)));
    let c = detected.height_column;
    Err(ImportError::Implausible(Box::new(Implausible {
        file: file.to_owned(),
        column: c + 1,
        name: detected.header.as_ref().and_then(|h| h.get(c)).map_or(String::new(), |n| format!("'{n}'")),
        what: match kind {
            ColumnKind::Height => "contact-wire height".to_owned(),
            ColumnKind::Irregularity => "contact-wire irregularity".to_owned(),
        },
        because: if detected.height_because.is_empty() {
            "as detected".to_owned()
        } else {
            detected.height_because.clone()
        },
        median: in_unit(center),
        min: in_unit(lo),
        max: in_unit(hi),
        unit: format!(" {}", unit.symbol()),
        expected: match kind {
            ColumnKind::Height => {
                format!("a contact-wire height is {}-{} m above the rail", REFUSE_HEIGHT_M.0, REFUSE_HEIGHT_M.1)
            }
            ColumnKind::Irregularity => {
                format!("an irregularity (deviation from the nominal height) stays within {REFUSE_IRREGULARITY_M} m")
            }
        },
    })))
}
