//! Reading the two chosen columns as numbers, with the `csv` crate.

use super::detect::{is_comment, is_missing, parse_number, Delimiter, Detected};
use super::error::ImportError;

/// The raw numeric columns, in file units and file order.
#[derive(Debug, Clone, Default)]
pub(crate) struct Table {
    /// 1-based line number of each row in the file.
    pub line: Vec<usize>,
    pub chainage: Vec<f64>,
    /// `None` where the height is missing (empty, NaN, NA, ...).
    pub height: Vec<Option<f64>>,
    /// Lines skipped as comments or blank.
    pub comment_lines: usize,
}

pub(crate) fn read_columns(file: &str, text: &str, detected: &Detected) -> Result<Table, ImportError> {
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(detected.delimiter.byte())
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let whitespace = detected.delimiter == Delimiter::Whitespace;
    let (xc, zc) = (detected.chainage_column, detected.height_column);
    let needed = xc.max(zc) + 1;
    let mut table = Table::default();
    let mut record = csv::StringRecord::new();
    let mut header_pending = detected.header.is_some();
    loop {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                let line = e.position().map_or(0, |p| p.line() as usize);
                return Err(ImportError::Malformed { file: file.to_owned(), line, message: e.to_string() });
            }
        }
        let line = record.position().map_or(0, |p| p.line() as usize);
        let fields: Vec<&str> = record.iter().filter(|f| !(whitespace && f.is_empty())).collect();
        if fields.iter().all(|f| f.is_empty()) || fields.first().is_some_and(|f| is_comment(f)) {
            continue;
        }
        if header_pending {
            header_pending = false;
            continue;
        }
        if fields.len() < needed {
            return Err(ImportError::TooFewColumns {
                file: file.to_owned(),
                line,
                found: fields.len(),
                expected: needed,
                delimiter: detected.delimiter.name().to_owned(),
            });
        }
        let x =
            number(file, line, xc, fields[xc], detected.decimal_comma, "a chainage", "1234.25")?.ok_or_else(|| {
                ImportError::NotANumber {
                    file: file.to_owned(),
                    line,
                    column: xc + 1,
                    value: fields[xc].to_owned(),
                    expected: "a chainage (every row needs one)".to_owned(),
                }
            })?;
        let z = number(file, line, zc, fields[zc], detected.decimal_comma, "a height", "5301.25")?;
        table.line.push(line);
        table.chainage.push(x);
        table.height.push(z);
    }
    table.comment_lines = text.lines().filter(|l| is_comment(l)).count();
    if table.chainage.is_empty() {
        return Err(ImportError::NoData { file: file.to_owned() });
    }
    Ok(table)
}

/// A field as a number: `Ok(None)` when it is a missing-value marker, an error when it is anything else.
fn number(
    file: &str,
    line: usize,
    column: usize,
    field: &str,
    decimal_comma: bool,
    what: &str,
    example: &str,
) -> Result<Option<f64>, ImportError> {
    if is_missing(field) {
        return Ok(None);
    }
    let expected = || {
        if decimal_comma {
            format!("{what} such as {}", example.replace('.', ","))
        } else {
            format!("{what} such as {example}")
        }
    };
    match parse_number(field, decimal_comma) {
        Some(v) if v.is_finite() => Ok(Some(v)),
        Some(_) => Err(ImportError::NotFinite {
            file: file.to_owned(),
            line,
            column: column + 1,
            value: field.to_owned(),
            expected: expected(),
        }),
        None => Err(ImportError::NotANumber {
            file: file.to_owned(),
            line,
            column: column + 1,
            value: field.to_owned(),
            expected: expected(),
        }),
    }
}
