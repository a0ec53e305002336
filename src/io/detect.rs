//! Detection of the file's structure (delimiter, decimal mark, header, columns) and of units.
//!
//! Structure is read off a sample of the first data lines; units come from header names where they say so,
//! else from magnitudes once the numbers are read ([`resolve_units`]). Every decision is written to
//! [`Detected::notes`] so the import report can say how it was reached.

use serde::{Deserialize, Serialize};

use super::error::ImportError;
use super::median::median;
use super::settings::{ColumnKind, ImportSettings, LengthUnit};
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
    /// Header names when the first data line is a header.
    pub header: Option<Vec<String>>,
    pub chainage_column: usize,
    pub height_column: usize,
    pub chainage_unit: Option<LengthUnit>,
    pub height_unit: Option<LengthUnit>,
    pub height_kind: Option<ColumnKind>,
    /// How each guess was made, for the report.
    pub notes: Vec<String>,
}

/// How many data lines the structure is read from.
const SAMPLE_LINES: usize = 64;

pub(crate) fn detect(file: &str, text: &str, settings: &ImportSettings) -> Result<Detected, ImportError> {
    let mut notes = Vec::new();
    let sample: Vec<&str> =
        text.lines().map(str::trim).filter(|l| !l.is_empty() && !is_comment(l)).take(SAMPLE_LINES).collect();
    if sample.is_empty() {
        return Err(ImportError::NoData { file: file.to_owned() });
    }
    // The first line may be a header; the rest decide the structure when there are enough of them.
    let body: &[&str] = if sample.len() > 2 { &sample[1..] } else { &sample };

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

    let first: Vec<&str> = split(sample[0], delimiter).collect();
    let has_header = match settings.has_header {
        Some(h) => h,
        None => first.iter().any(|f| parse_number(f, decimal_comma).is_none() && !is_missing(f)),
    };
    let header: Option<Vec<String>> = has_header.then(|| first.iter().map(|f| unquote(f).to_owned()).collect());
    notes.push(match &header {
        Some(h) => format!("header: {}", h.join(" | ")),
        None => "header: none (first line is data)".to_owned(),
    });

    let columns = header.as_ref().map_or(first.len(), Vec::len);
    let named = header.as_deref().map(classify_header);
    let chainage_column = settings.chainage_column.or(named.as_ref().and_then(|n| n.chainage)).unwrap_or(0);
    let height_column = settings
        .height_column
        .or(named.as_ref().and_then(|n| n.height))
        .unwrap_or(if chainage_column == 0 { 1 } else { 0 });
    for column in [chainage_column, height_column] {
        if column >= columns.max(2) {
            return Err(ImportError::NoSuchColumn { file: file.to_owned(), column: column + 1, available: columns });
        }
    }
    if chainage_column == height_column {
        return Err(ImportError::BadSetting {
            file: file.to_owned(),
            what: "column choice".to_owned(),
            value: format!("chainage and height both column {}", chainage_column + 1),
            expected: "two different columns".to_owned(),
        });
    }
    let header_name = |c: usize| header.as_ref().and_then(|h| h.get(c));
    let column_name = |c: usize| header_name(c).map_or(format!("column {}", c + 1), |h| format!("'{h}'"));
    notes.push(format!(
        "columns: chainage = {}, height = {}{}",
        column_name(chainage_column),
        column_name(height_column),
        if named.is_some() { " (from the header)" } else { " (first two columns)" }
    ));

    let chainage_unit = settings.chainage_unit.or(header_name(chainage_column).and_then(|n| unit_in_name(n)));
    let height_unit = settings.height_unit.or(header_name(height_column).and_then(|n| unit_in_name(n)));
    let height_kind = settings.height_kind.or(header_name(height_column).and_then(|n| kind_in_name(n)));
    Ok(Detected {
        delimiter,
        decimal_comma,
        header,
        chainage_column,
        height_column,
        chainage_unit,
        height_unit,
        height_kind,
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

struct NamedColumns {
    chainage: Option<usize>,
    height: Option<usize>,
}

fn words(name: &str) -> Vec<String> {
    name.split(|c: char| !c.is_alphanumeric()).filter(|w| !w.is_empty()).map(str::to_lowercase).collect()
}

fn classify_header(names: &[String]) -> NamedColumns {
    const CHAINAGE: [&str; 9] =
        ["chainage", "distance", "dist", "position", "pos", "station", "kilometre", "kilometer", "x"];
    const HEIGHT: [&str; 10] =
        ["height", "wire", "cw", "z", "h", "cwi", "irregularity", "deviation", "elevation", "dev"];
    let find = |keys: &[&str]| {
        names.iter().position(|n| {
            let w = words(n);
            keys.iter().any(|k| w.iter().any(|x| x == k || (k.len() > 3 && x.starts_with(k))))
        })
    };
    let chainage = find(&CHAINAGE);
    let height = find(&HEIGHT).filter(|&h| Some(h) != chainage);
    NamedColumns { chainage, height }
}

fn unit_in_name(name: &str) -> Option<LengthUnit> {
    words(name).iter().rev().find_map(|w| match w.as_str() {
        "mm" => Some(LengthUnit::Mm),
        "m" => Some(LengthUnit::M),
        "km" => Some(LengthUnit::Km),
        _ => None,
    })
}

fn kind_in_name(name: &str) -> Option<ColumnKind> {
    let w = words(name);
    if w.iter().any(|x| ["cwi", "irregularity", "deviation", "dev", "offset"].contains(&x.as_str())) {
        Some(ColumnKind::Irregularity)
    } else if w.iter().any(|x| x == "height" || x == "elevation") {
        Some(ColumnKind::Height)
    } else {
        None
    }
}

fn median_abs_step(x: &[f64]) -> f64 {
    let steps: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]).abs()).filter(|s| *s > 0.0).collect();
    median(&steps)
}
