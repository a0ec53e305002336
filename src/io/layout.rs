//! Where the table starts: metadata lines before the header (an export's preamble), the header, a units row
//! beneath it, and the first row of numbers.
//!
//! Read off the first lines of the file: the first data row is the first line whose fields are mostly numbers
//! (at least two); the line above it is the header when it holds names, and a line of units between the two
//! (`(km)  (mm)`) is taken into the names. Everything before the header is the preamble, kept as key-value
//! metadata (`"Running Date","03/10/2022 ..."`, `Strecke;4010`, `Ligne : 830000`).

use serde::{Deserialize, Serialize};

use super::detect::{is_comment, is_missing, parse_number, Delimiter};
use super::names::metadata_kind;

/// A line of the file that is neither blank nor a comment.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SampleLine<'a> {
    pub text: &'a str,
    /// 1-based line number.
    pub line: usize,
    /// Byte offset of the line's start in the text.
    pub start: usize,
}

/// The first `max` lines that are neither blank nor comments, with their line numbers and offsets.
pub(crate) fn sample_lines(text: &str, max: usize) -> Vec<SampleLine<'_>> {
    let mut out = Vec::new();
    let mut start = 0;
    for (k, raw) in text.split_inclusive('\n').enumerate() {
        let line = raw.trim();
        if !line.is_empty() && !is_comment(line) {
            out.push(SampleLine { text: line, line: k + 1, start });
            if out.len() == max {
                break;
            }
        }
        start += raw.len();
    }
    out
}

/// One metadata entry of the preamble.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metadata {
    /// As written (empty for a line without a key).
    pub key: String,
    pub value: String,
    /// `run date`, `track` or `line` when the key says so.
    #[serde(default)]
    pub kind: Option<String>,
    /// 1-based line.
    pub line: usize,
}

/// Where the table is.
#[derive(Debug, Clone)]
pub(crate) struct TableStart {
    pub preamble: Vec<Metadata>,
    /// The header line's fields, if there is a header.
    pub header: Option<Vec<String>>,
    /// The units row's fields, if there is one.
    pub units: Option<Vec<String>>,
    /// Index into the sample of the first data row.
    pub first_data: usize,
}

/// Fields of a line split by `delimiter`, trimmed, double quotes honoured (a quoted field may hold the
/// delimiter) and removed.
pub(crate) fn fields(line: &str, delimiter: Delimiter) -> Vec<String> {
    if delimiter == Delimiter::Whitespace {
        return line.split_whitespace().map(|f| f.trim_matches('"').to_owned()).collect();
    }
    let d = delimiter.byte() as char;
    let mut out = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            c if c == d && !quoted => out.push(std::mem::take(&mut field).trim().to_owned()),
            c => field.push(c),
        }
    }
    out.push(field.trim().to_owned());
    out
}

/// Whether a field reads as a number (with a decimal comma if `decimal_comma`) or a km+m chainage.
pub(crate) fn is_numeric(field: &str, decimal_comma: bool) -> bool {
    parse_number(field, decimal_comma).is_some_and(f64::is_finite) || super::chainage::km_plus_m(field).is_some()
}

/// A data row: at least two numbers, and more numbers than words.
pub(crate) fn is_data_row(fields: &[String], decimal_comma: bool) -> bool {
    let numbers = fields.iter().filter(|f| is_numeric(f, decimal_comma)).count();
    let words = fields.iter().filter(|f| !is_missing(f) && !is_numeric(f, decimal_comma)).count();
    numbers >= 2 && numbers > words
}

/// A units row: every non-empty field is a unit written alone (`(km)`, `[mm]`, `mm`, `km/h`, `-`).
fn is_units_row(fields: &[String]) -> bool {
    let unit = |f: &str| {
        let inner = f.trim().trim_start_matches(['[', '(']).trim_end_matches([']', ')']).trim();
        inner.len() <= 8
            && !inner.is_empty()
            && inner.chars().all(|c| c.is_alphabetic() || "/+%°2³-".contains(c))
            && (f.starts_with(['[', '(']) || ["mm", "m", "km", "cm", "km/h", "m/s", "-", "%", "°"].contains(&inner))
    };
    fields.iter().any(|f| !f.is_empty()) && fields.iter().all(|f| f.is_empty() || unit(f))
}

/// Finds the table in the sample. `has_header`: `Some` forces the choice. `None` if no line is a data row.
pub(crate) fn find_table(
    sample: &[SampleLine],
    delimiter: Delimiter,
    decimal_comma: bool,
    has_header: Option<bool>,
) -> Option<TableStart> {
    let split: Vec<Vec<String>> = sample.iter().map(|l| fields(l.text, delimiter)).collect();
    let first_data = split.iter().position(|f| is_data_row(f, decimal_comma))?;
    let width = split[first_data].len();
    // A header: about as wide as the data (a trailing delimiter may add or drop one field), names only.
    let names = |k: usize| {
        let f = &split[k];
        f.len().abs_diff(width) <= 1
            && (f.len() >= 2 || width == 1)
            && !f.iter().any(|x| is_numeric(x, decimal_comma))
            && 2 * f.iter().filter(|x| !x.is_empty()).count() >= f.len()
    };
    let (header_at, units_at) = match has_header {
        Some(false) => (None, None),
        Some(true) if first_data == 0 => return Some(table_start(sample, &split, Some(0), None, 1)),
        _ if first_data >= 2 && is_units_row(&split[first_data - 1]) && names(first_data - 2) => {
            (Some(first_data - 2), Some(first_data - 1))
        }
        _ if first_data >= 1 && names(first_data - 1) => (Some(first_data - 1), None),
        Some(true) => (Some(first_data - 1), None),
        None => (None, None),
    };
    Some(table_start(sample, &split, header_at, units_at, first_data))
}

fn table_start(
    sample: &[SampleLine],
    split: &[Vec<String>],
    header: Option<usize>,
    units: Option<usize>,
    first_data: usize,
) -> TableStart {
    let preamble_end = header.unwrap_or(first_data).min(first_data);
    let preamble = (0..preamble_end).map(|k| metadata(sample[k].text, &split[k], sample[k].line)).collect();
    TableStart {
        preamble,
        header: header.map(|k| split[k].clone()),
        units: units.map(|k| split[k].clone()),
        first_data: first_data.max(header.map_or(0, |h| h + 1)),
    }
}

/// A preamble line as key and value: `key<delimiter>value...`, `key : value`, `key = value`, or a bare text.
fn metadata(text: &str, fields: &[String], line: usize) -> Metadata {
    let parts: Vec<&str> =
        fields.iter().map(String::as_str).filter(|f| !f.is_empty() && *f != ":" && *f != "=").collect();
    let (key, value) = if parts.len() >= 2 {
        (parts[0].trim_end_matches([':', '=']).trim().to_owned(), parts[1..].join(" "))
    } else if let Some((k, v)) = text.split_once([':', '=']) {
        (k.trim().trim_matches('"').to_owned(), v.trim().trim_matches('"').to_owned())
    } else {
        (String::new(), text.trim_matches('"').to_owned())
    };
    let kind = metadata_kind(&key).map(str::to_owned);
    Metadata { key, value, kind, line }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn find(text: &str, delimiter: Delimiter, decimal_comma: bool) -> (TableStart, Vec<SampleLine<'_>>) {
        let sample = sample_lines(text, 256);
        (find_table(&sample, delimiter, decimal_comma, None).unwrap(), sample)
    }

    #[test]
    fn preamble_header_and_units_row_are_found() {
        let text = "\"Running Date\",\"03/10/2022 9:12:10 AM\"\r\n\"a\",\"b [mm]\",\"c\"\r\n1,\"x, y\",3\r\n2,5,6\r\n";
        let (t, s) = find(text, Delimiter::Comma, false);
        assert_eq!(t.preamble.len(), 1);
        assert_eq!(
            (t.preamble[0].key.as_str(), t.preamble[0].value.as_str()),
            ("Running Date", "03/10/2022 9:12:10 AM")
        );
        assert_eq!(t.preamble[0].kind.as_deref(), Some("run date"));
        assert_eq!(t.header.as_deref(), Some(&["a".to_owned(), "b [mm]".to_owned(), "c".to_owned()][..]));
        assert_eq!(s[t.first_data].line, 3);

        let text = "Ligne : 830000\nVoie : 1\n  PK  Hauteur\n (km)  (mm)\n 12.5  5301.2\n 12.6 5302\n";
        let (t, s) = find(text, Delimiter::Whitespace, false);
        assert_eq!(
            t.preamble.iter().map(|m| (m.key.as_str(), m.value.as_str())).collect::<Vec<_>>(),
            [("Ligne", "830000"), ("Voie", "1")]
        );
        assert_eq!(t.units.as_deref(), Some(&["(km)".to_owned(), "(mm)".to_owned()][..]));
        assert_eq!(s[t.first_data].line, 5);

        let text = "Strecke;4010 Hamburg - Berlin\nGleis;1\n\nkm;Höhe\n12,345;5,301\n12,346;5,302\n";
        let (t, s) = find(text, Delimiter::Semicolon, true);
        assert_eq!(t.preamble.len(), 2);
        assert_eq!(t.preamble[1].kind.as_deref(), Some("track"));
        assert_eq!(s[t.first_data].line, 5);
    }

    #[test]
    fn a_file_without_header_or_preamble_starts_at_its_first_line() {
        let (t, _) = find("0,5300\n0.25,5301\n", Delimiter::Comma, false);
        assert!(t.header.is_none() && t.preamble.is_empty() && t.first_data == 0);
    }

    #[test]
    fn quoted_fields_keep_their_delimiters() {
        assert_eq!(fields("1,\"a, b\",\"say \"\"hi\"\"\",", Delimiter::Comma), ["1", "a, b", "say \"hi\"", ""]);
    }
}
