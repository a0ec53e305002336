//! Detection of the file's structure (delimiter, decimal mark, header, columns) and of units.
//!
//! Structure is read off a sample of the first data lines; units come from header names where they say so,
//! else from magnitudes once the numbers are read ([`resolve_units`]). Every decision is written to
//! [`Detected::notes`] so the import report can say how it was reached.

use serde::{Deserialize, Serialize};

use super::channels::ChannelSpec;
use super::columns::{choose, evidence, resolve, summaries};
use super::error::ImportError;
use super::layout::{fields, find_table, is_data_row, sample_lines, Metadata};
use super::median::median;
use super::names::{ColumnName, NamedUnit, Role};
use super::settings::{ColumnKind, ColumnRef, ImportSettings, LengthUnit};
use super::table::Table;

/// Field delimiter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Delimiter {
    Comma,
    Semicolon,
    Tab,
    /// Any run of spaces or tabs.
    Whitespace,
}

impl Delimiter {
    pub fn byte(self) -> u8 {
        match self {
            Delimiter::Comma => b',',
            Delimiter::Semicolon => b';',
            Delimiter::Tab => b'\t',
            Delimiter::Whitespace => b' ',
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Delimiter::Comma => "comma",
            Delimiter::Semicolon => "semicolon",
            Delimiter::Tab => "tab",
            Delimiter::Whitespace => "whitespace",
        }
    }
}

/// What the file looks like, as detected or as the settings forced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Detected {
    pub delimiter: Delimiter,
    pub decimal_comma: bool,
    /// Header names when the file has a header (with a units row's units added).
    pub header: Option<Vec<String>>,
    pub chainage_column: usize,
    pub height_column: usize,
    pub chainage_unit: Option<LengthUnit>,
    pub height_unit: Option<LengthUnit>,
    pub height_kind: Option<ColumnKind>,
    /// The chainage is written as km+m (`194+0418.00`) and read in m.
    #[serde(default)]
    pub chainage_km_plus_m: bool,
    /// Metadata lines before the header (an export's preamble), and values of track and line columns.
    #[serde(default)]
    pub preamble: Vec<Metadata>,
    /// Every column of the header: its name, the role its name gives it, and what the import made of it.
    #[serde(default)]
    pub columns: Vec<ColumnInfo>,
    /// Columns read as side channels.
    #[serde(default)]
    pub channels: Vec<ChannelSpec>,
    /// 1-based line of the first data row.
    #[serde(default)]
    pub first_data_line: usize,
    /// Why the height column was taken.
    #[serde(default)]
    pub height_because: String,
    /// Byte offset of the first data row.
    #[serde(default)]
    pub data_offset: usize,
    /// How each guess was made, for the report.
    pub notes: Vec<String>,
}

/// One column of the header, for the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColumnInfo {
    /// 1-based.
    pub column: usize,
    pub name: String,
    pub unit: Option<String>,
    pub role: Role,
    /// `chainage`, `height`, `side channel` or `not used`.
    pub used_as: String,
}

/// How many lines (neither blank nor comments) the structure is read from: enough for a long preamble.
const SAMPLE_LINES: usize = 256;
/// Rows read to show the candidates of an undecided height column.
const QUESTION_ROWS: usize = 4000;

pub(crate) fn detect(file: &str, text: &str, settings: &ImportSettings) -> Result<Detected, ImportError> {
    let mut notes = Vec::new();
    let sample = sample_lines(text, SAMPLE_LINES);
    if sample.is_empty() {
        return Err(ImportError::NoData { file: file.to_owned() });
    }
    // The structure is decided on the later sample lines, past any preamble and header.
    let texts: Vec<&str> = sample.iter().map(|l| l.text).collect();
    let body: &[&str] = match texts.len() {
        n if n > 8 => &texts[n / 2..],
        n if n > 2 => &texts[1..],
        _ => &texts,
    };

    let (delimiter, how) = match settings.delimiter {
        Some(d) => (d, "as set"),
        None => (detect_delimiter(body), "detected"),
    };
    notes.push(format!("delimiter: {} ({how})", delimiter.name()));

    let decimal_comma = match settings.decimal_comma {
        Some(dc) => dc,
        None => delimiter != Delimiter::Comma && body.iter().any(|l| split(l, delimiter).any(is_decimal_comma_number)),
    };
    if decimal_comma {
        notes.push("decimal comma: numbers like 5301,25 read as 5301.25".to_owned());
    }

    let table = find_table(&sample, delimiter, decimal_comma, settings.has_header)
        .ok_or(ImportError::NoNumbers { file: file.to_owned(), lines: sample.len() })?;
    let Some(first) = sample.get(table.first_data) else { return Err(ImportError::NoData { file: file.to_owned() }) };
    if !table.preamble.is_empty() {
        notes.push(format!("preamble: {} line(s) before the header kept as metadata", table.preamble.len()));
    }
    // A units row's units join the names that have none (`PK` over `(km)` reads as `PK [km]`).
    let header: Option<Vec<String>> = table.header.as_ref().map(|h| {
        h.iter()
            .enumerate()
            .map(|(i, raw)| {
                let unit =
                    table.units.as_ref().and_then(|u| u.get(i)).map(|u| u.trim_matches(['[', ']', '(', ')', ' ']));
                match unit {
                    Some(u) if !u.is_empty() && ColumnName::parse(raw).unit_text.is_none() => format!("{raw} [{u}]"),
                    _ => raw.clone(),
                }
            })
            .collect()
    });
    let names: Option<Vec<ColumnName>> = header.as_ref().map(|h| h.iter().map(|n| ColumnName::parse(n)).collect());
    notes.push(match &header {
        Some(h) => format!("header (line {}): {}", first.line - 1 - usize::from(table.units.is_some()), h.join(" | ")),
        None => "header: none (the first row is data)".to_owned(),
    });
    if table.units.is_some() {
        notes.push("units row under the header: its units added to the names".to_owned());
    }

    let rows: Vec<Vec<String>> = sample[table.first_data..].iter().map(|l| fields(l.text, delimiter)).collect();
    let columns = rows.iter().map(Vec::len).max().unwrap_or(0).max(header.as_ref().map_or(0, Vec::len));
    let evidence = evidence(&rows, columns, decimal_comma);
    let resolve_set =
        |c: &Option<ColumnRef>| c.as_ref().map(|c| resolve(file, names.as_deref(), columns.max(2), c)).transpose();
    let (chainage_set, height_set) = (resolve_set(&settings.chainage_column)?, resolve_set(&settings.height_column)?);
    let choice = match choose(file, names.as_deref(), &evidence, chainage_set, height_set)? {
        Ok(choice) => choice,
        Err(undecided) => {
            let more: Vec<Vec<String>> = sample_lines(&text[first.start..], QUESTION_ROWS)
                .iter()
                .map(|l| fields(l.text, delimiter))
                .filter(|f| is_data_row(f, decimal_comma))
                .collect();
            return Err(ImportError::AmbiguousHeight {
                file: file.to_owned(),
                reason: undecided.reason.to_owned(),
                candidates: summaries(&undecided.candidates, names.as_deref(), &more, decimal_comma),
            });
        }
    };
    let (chainage_column, height_column) = (choice.chainage, choice.height);
    let name = |c: usize| names.as_ref().and_then(|n| n.get(c));
    let column_name = |c: usize| name(c).map_or(format!("column {}", c + 1), |n| format!("'{}'", n.raw));
    notes.push(format!(
        "columns: chainage = {} ({}), height = {} ({})",
        column_name(chainage_column),
        choice.chainage_because,
        column_name(height_column),
        choice.height_because
    ));
    if choice.chainage_km_plus_m {
        notes.push("chainage written as km+m (194+0418.00 is 194 418.00 m), read in m".to_owned());
    }
    for c in &choice.channels {
        notes.push(format!("side channel: '{}' ({}, column {})", c.name, c.role.describe(), c.column + 1));
    }

    let mut preamble = table.preamble;
    let length_unit = |c: usize| match name(c).and_then(|n| n.unit) {
        Some(NamedUnit::Length(u)) => Some(u),
        Some(NamedUnit::KmPlusM) => Some(LengthUnit::M),
        _ => None,
    };
    let columns_info: Vec<ColumnInfo> = names
        .iter()
        .flatten()
        .enumerate()
        .map(|(c, n)| {
            let used_as = if c == chainage_column {
                "chainage".to_owned()
            } else if c == height_column {
                "height".to_owned()
            } else if let Some(ch) = choice.channels.iter().find(|ch| ch.column == c) {
                format!("side channel ({})", ch.role.describe())
            } else {
                "not used".to_owned()
            };
            if matches!(n.role, Role::Track | Role::Line) {
                if let Some(value) = rows.first().and_then(|r| r.get(c)).filter(|v| !v.is_empty()) {
                    let kind = if n.role == Role::Track { "track" } else { "line" };
                    preamble.push(Metadata {
                        key: n.raw.clone(),
                        value: value.clone(),
                        kind: Some(kind.to_owned()),
                        line: first.line,
                    });
                }
            }
            ColumnInfo { column: c + 1, name: n.raw.clone(), unit: n.unit_text.clone(), role: n.role, used_as }
        })
        .collect();

    let chainage_unit =
        settings.chainage_unit.or(choice.chainage_km_plus_m.then_some(LengthUnit::M)).or(length_unit(chainage_column));
    let height_unit = settings.height_unit.or(length_unit(height_column));
    let height_kind = settings.height_kind.or(name(height_column).and_then(|n| match n.role {
        Role::Irregularity => Some(ColumnKind::Irregularity),
        // A bare `z` or `h` may hold either; magnitudes decide.
        Role::Height if !n.weak_height() => Some(ColumnKind::Height),
        _ => None,
    }));
    Ok(Detected {
        delimiter,
        decimal_comma,
        header,
        chainage_column,
        height_column,
        chainage_unit,
        height_unit,
        height_kind,
        chainage_km_plus_m: choice.chainage_km_plus_m,
        preamble,
        columns: columns_info,
        channels: choice.channels,
        first_data_line: first.line,
        height_because: choice.height_because,
        data_offset: first.start,
        notes,
    })
}

/// Fills the units and the height kind that neither the settings nor the header gave, from magnitudes.
pub(crate) fn resolve_units(detected: &mut Detected, table: &Table) -> (LengthUnit, LengthUnit, ColumnKind) {
    let chainage_unit = match detected.chainage_unit {
        Some(u) => {
            detected.notes.push(format!("chainage unit: {} (from the header or settings)", u.symbol()));
            u
        }
        None => {
            let step = median_abs_step(&table.chainage);
            // Inspection cars sample every 0.1-1 m: a step under 5 mm means km, over 20 units means mm.
            let u = if step < 0.005 {
                LengthUnit::Km
            } else if step > 20.0 {
                LengthUnit::Mm
            } else {
                LengthUnit::M
            };
            detected.notes.push(format!("chainage unit: {} (guessed from the median step {step})", u.symbol()));
            u
        }
    };
    // Magnitudes are needed only for what the header and settings left open.
    let (median, max_abs) = if detected.height_kind.is_some() && detected.height_unit.is_some() {
        (f64::NAN, f64::NAN)
    } else {
        let values: Vec<f64> = table.height.iter().copied().filter(|z| !z.is_nan()).collect();
        (median(&values).abs(), values.iter().fold(0.0_f64, |m, v| m.max(v.abs())))
    };
    let kind = match detected.height_kind {
        Some(k) => k,
        // Contact wires hang 4.8-6.5 m above rail (4-7 m with margin); anything else is a deviation from nominal.
        None if (4.0..=7.0).contains(&median) || (4000.0..=7000.0).contains(&median) => ColumnKind::Height,
        None => ColumnKind::Irregularity,
    };
    let height_unit = match detected.height_unit {
        Some(u) => {
            detected.notes.push(format!("height unit: {} (from the header or settings)", u.symbol()));
            u
        }
        None => {
            let u = match kind {
                ColumnKind::Height if median > 100.0 => LengthUnit::Mm,
                ColumnKind::Height => LengthUnit::M,
                // An irregularity over 2 m is impossible: such values are mm.
                ColumnKind::Irregularity if max_abs > 2.0 => LengthUnit::Mm,
                ColumnKind::Irregularity => LengthUnit::M,
            };
            detected.notes.push(format!("height unit: {} (guessed from the median {median})", u.symbol()));
            u
        }
    };
    if detected.height_kind.is_none() {
        detected.notes.push(format!(
            "vertical column: {} (guessed from magnitudes)",
            match kind {
                ColumnKind::Height => "absolute height",
                ColumnKind::Irregularity => "irregularity (deviation from nominal)",
            }
        ));
    }
    detected.chainage_unit = Some(chainage_unit);
    detected.height_unit = Some(height_unit);
    detected.height_kind = Some(kind);
    (chainage_unit, height_unit, kind)
}

/// Whether a line is a comment: it starts with `#` or `%` (MATLAB exports).
pub(crate) fn is_comment(line: &str) -> bool {
    matches!(line.trim_start().as_bytes().first(), Some(b'#' | b'%'))
}

/// The delimiter that splits most sample lines into the same number of fields (tab, then semicolon, then
/// comma); whitespace otherwise, or when the fields hold decimal-comma numbers separated by spaces.
fn detect_delimiter(lines: &[&str]) -> Delimiter {
    // Fraction of lines with the most common (non-zero) count of `c`.
    let agreement = |c: char| {
        let counts: Vec<usize> = lines.iter().map(|l| l.matches(c).count()).collect();
        let mode = counts.iter().filter(|&&n| n > 0).max_by_key(|&&n| counts.iter().filter(|&&m| m == n).count());
        mode.map_or(0.0, |&m| counts.iter().filter(|&&n| n == m).count() as f64 / lines.len() as f64)
    };
    const MOST: f64 = 0.6;
    let spaced_decimal_commas = lines.iter().filter(|l| {
        let fields: Vec<&str> = l.split_whitespace().collect();
        fields.len() >= 2 && fields.iter().any(|f| is_decimal_comma_number(f))
    });
    if agreement('\t') >= MOST {
        Delimiter::Tab
    } else if agreement(';') >= MOST {
        Delimiter::Semicolon
    } else if spaced_decimal_commas.count() as f64 >= MOST * lines.len() as f64 {
        Delimiter::Whitespace
    } else if agreement(',') >= MOST {
        Delimiter::Comma
    } else {
        Delimiter::Whitespace
    }
}

/// Splits one line as the reader will (used on the detection sample only).
fn split(line: &str, delimiter: Delimiter) -> Box<dyn Iterator<Item = &str> + '_> {
    match delimiter {
        Delimiter::Whitespace => Box::new(line.split_whitespace()),
        d => Box::new(line.split(d.byte() as char).map(str::trim)),
    }
}

fn unquote(field: &str) -> &str {
    field.trim().trim_matches('"').trim()
}

fn is_decimal_comma_number(field: &str) -> bool {
    let f = field.trim().trim_start_matches(['-', '+']);
    match f.split_once(',') {
        Some((int, frac)) => {
            !frac.is_empty()
                && int.bytes().all(|b| b.is_ascii_digit())
                && frac.bytes().all(|b| b.is_ascii_digit() || b == b'e' || b == b'E' || b == b'-')
        }
        None => false,
    }
}

/// Parses a number, with a decimal comma if asked. `None` when it is not one.
pub(crate) fn parse_number(field: &str, decimal_comma: bool) -> Option<f64> {
    let f = unquote(field);
    if decimal_comma && f.contains(',') {
        f.replacen(',', ".", 1).parse().ok()
    } else {
        f.parse().ok()
    }
}

/// Fields that mean "no value here".
pub(crate) fn is_missing(field: &str) -> bool {
    let f = unquote(field);
    f.is_empty() || ["nan", "na", "n/a", "null", "-", "--"].iter().any(|m| f.eq_ignore_ascii_case(m))
}

fn median_abs_step(x: &[f64]) -> f64 {
    let steps: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]).abs()).filter(|s| *s > 0.0).collect();
    median(&steps)
}
