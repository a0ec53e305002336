//! Reading the two chosen columns as numbers, with the `csv` crate.

use super::detect::{is_comment, is_missing, Delimiter, Detected};
use super::error::ImportError;

/// The raw numeric columns, in file units and file order.
#[derive(Debug, Clone, Default)]
pub(crate) struct Table {
    /// 1-based line number of each row in the file.
    pub line: Vec<u32>,
    pub chainage: Vec<f64>,
    /// NaN where the height is missing (empty, NaN, NA, ...); every other value is finite.
    pub height: Vec<f64>,
    /// Lines skipped as comments or blank.
    pub comment_lines: usize,
}

impl Table {
    /// The height of row `i`, `None` if missing.
    pub fn height_at(&self, i: usize) -> Option<f64> {
        let z = self.height[i];
        (!z.is_nan()).then_some(z)
    }

    pub fn line_at(&self, i: usize) -> usize {
        self.line[i] as usize
    }
}

/// Texts at least this long are read in two halves on two threads (natively).
#[cfg(not(target_arch = "wasm32"))]
const PARALLEL_BYTES: usize = 1 << 20;

/// Reads the chosen columns. Natively, a long text without quotes is split at a line break into chunks read
/// on separate threads (each by its own csv reader); the rows and line numbers come out as from one reader.
pub(crate) fn read_columns(file: &str, text: &str, detected: &Detected) -> Result<Table, ImportError> {
    #[cfg(not(target_arch = "wasm32"))]
    if text.len() >= PARALLEL_BYTES && memchr::memchr(b'"', text.as_bytes()).is_none() {
        let threads = rayon::current_num_threads().clamp(1, 8);
        let chunks = split_at_lines(text, threads);
        let header_in_first = detected.header.is_some();
        let parts: Vec<Result<Table, ImportError>> = {
            use rayon::prelude::*;
            chunks
                .par_iter()
                .enumerate()
                .map(|(k, &(start, line_offset))| {
                    let end = chunks.get(k + 1).map_or(text.len(), |c| c.0);
                    // The first chunk's columns are reserved for the whole file: the others append to them.
                    let rows = if k == 0 { estimate_rows(text) } else { estimate_rows(&text[start..end]) };
                    read_chunk(file, &text[start..end], detected, header_in_first && k == 0, line_offset, rows)
                })
                .collect()
        };
        let mut parts = parts.into_iter();
        let mut table = parts.next().expect("at least one chunk")?;
        for part in parts {
            let part = part?;
            table.line.extend_from_slice(&part.line);
            table.chainage.extend_from_slice(&part.chainage);
            table.height.extend_from_slice(&part.height);
        }
        return finish(file, text, table);
    }
    let table = read_chunk(file, text, detected, detected.header.is_some(), 0, estimate_rows(text))?;
    finish(file, text, table)
}

/// Rows estimated from the second line's length (the first may be a header).
fn estimate_rows(text: &str) -> usize {
    text.len() / text.lines().nth(1).map_or(16, |l| l.len() + 1).max(4) + 16
}

/// Chunk starts (byte offset, lines before it) splitting `text` into about `parts` pieces at line breaks.
#[cfg(not(target_arch = "wasm32"))]
fn split_at_lines(text: &str, parts: usize) -> Vec<(usize, u32)> {
    let bytes = text.as_bytes();
    let mut starts = vec![(0usize, 0u32)];
    let mut lines_before = 0u32;
    let mut from = 0;
    for k in 1..parts {
        let target = k * bytes.len() / parts;
        if target <= from {
            continue;
        }
        let Some(nl) = bytes[target..].iter().position(|&b| b == b'\n') else { break };
        let start = target + nl + 1;
        if start >= bytes.len() {
            break;
        }
        lines_before += bytes[from..start].iter().filter(|&&b| b == b'\n').count() as u32;
        starts.push((start, lines_before));
        from = start;
    }
    starts
}

fn finish(file: &str, text: &str, mut table: Table) -> Result<Table, ImportError> {
    // memchr first: most files have no comment marker at all, and scanning lines costs more than parsing.
    table.comment_lines = if memchr::memchr2(b'#', b'%', text.as_bytes()).is_some() {
        text.lines().filter(|l| is_comment(l)).count()
    } else {
        0
    };
    if table.chainage.is_empty() {
        return Err(ImportError::NoData { file: file.to_owned() });
    }
    Ok(table)
}

/// Reads one chunk; `line_offset` lines precede it in the file.
fn read_chunk(
    file: &str,
    text: &str,
    detected: &Detected,
    skip_header: bool,
    line_offset: u32,
    rows: usize,
) -> Result<Table, ImportError> {
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(detected.delimiter.byte())
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let whitespace = detected.delimiter == Delimiter::Whitespace;
    let (xc, zc) = (detected.chainage_column, detected.height_column);
    let needed = xc.max(zc) + 1;
    let mut table = Table::default();
    table.line.reserve(rows);
    table.chainage.reserve(rows);
    table.height.reserve(rows);
    let mut record = csv::ByteRecord::new();
    let mut header_pending = skip_header;
    loop {
        match reader.read_byte_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                let line = e.position().map_or(0, |p| p.line() as usize) + line_offset as usize;
                return Err(ImportError::Malformed { file: file.to_owned(), line, message: e.to_string() });
            }
        }
        let line = record.position().map_or(0, |p| p.line() as usize) + line_offset as usize;
        // The row's fields, trimmed (runs of spaces collapsed when the delimiter is whitespace).
        let fields = record.iter().map(trim).filter(|f| !(whitespace && f.is_empty()));
        let (mut x_field, mut z_field, mut count, mut blank) = (None, None, 0, true);
        let mut first: &[u8] = b"";
        for (i, f) in fields.enumerate() {
            if i == 0 {
                first = f;
            }
            if i == xc {
                x_field = Some(f);
            }
            if i == zc {
                z_field = Some(f);
            }
            blank &= f.is_empty();
            count += 1;
        }
        if blank || matches!(first.first(), Some(b'#' | b'%')) {
            continue;
        }
        if header_pending {
            header_pending = false;
            continue;
        }
        let (Some(xf), Some(zf)) = (x_field, z_field) else {
            return Err(ImportError::TooFewColumns {
                file: file.to_owned(),
                line,
                found: count,
                expected: needed,
                delimiter: detected.delimiter.name().to_owned(),
            });
        };
        let at = |column: usize, what: &'static str, example: &'static str| FieldContext {
            file,
            line,
            column,
            decimal_comma: detected.decimal_comma,
            what,
            example,
        };
        let x = number(xf, &at(xc, "a chainage", "1234.25"))?.ok_or_else(|| ImportError::NotANumber {
            file: file.to_owned(),
            line,
            column: xc + 1,
            value: String::from_utf8_lossy(xf).into_owned(),
            expected: "a chainage (every row needs one)".to_owned(),
        })?;
        let z = number(zf, &at(zc, "a height", "5301.25"))?;
        table.line.push(line as u32);
        table.chainage.push(x);
        table.height.push(z.unwrap_or(f64::NAN));
    }
    Ok(table)
}

fn trim(field: &[u8]) -> &[u8] {
    field.trim_ascii()
}

/// Parses a number: the fast path for plain decimals, a decimal comma turned into a point.
fn parse(field: &[u8], decimal_comma: bool) -> Option<f64> {
    if decimal_comma && field.contains(&b',') {
        let mut buffer = [0u8; 64];
        let bytes = buffer.get_mut(..field.len())?;
        bytes.copy_from_slice(field);
        if let Some(c) = bytes.iter_mut().find(|b| **b == b',') {
            *c = b'.';
        }
        return fast_float2::parse(&*bytes).ok();
    }
    fast_float2::parse(field).ok()
}

/// Where a field sits and what it should hold: all an error message needs.
struct FieldContext<'a> {
    file: &'a str,
    line: usize,
    /// 0-based.
    column: usize,
    decimal_comma: bool,
    what: &'static str,
    example: &'static str,
}

/// A field as a number: `Ok(None)` when it is a missing-value marker, an error when it is anything else.
/// The plain decimal is tried inline; everything else (decimal comma, quotes, markers, errors) is cold.
#[inline(always)]
fn number(field: &[u8], at: &FieldContext) -> Result<Option<f64>, ImportError> {
    if !at.decimal_comma {
        if let Some(v) = plain_decimal(field) {
            return Ok(Some(v));
        }
        if let Ok(v) = fast_float2::parse::<f64, _>(field) {
            if v.is_finite() {
                return Ok(Some(v));
            }
        }
    }
    number_slow(field, at)
}

/// Exact powers of ten representable in f64.
const POW10: [f64; 16] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15];

/// `[-]digits[.digits]` with at most 15 digits in all, as measurement files write numbers: the mantissa and
/// the power of ten are both exact in f64, so one division is correctly rounded and equals what `str::parse`
/// gives (Clinger's fast path). Anything else returns `None` for the general parser.
#[inline(always)]
fn plain_decimal(field: &[u8]) -> Option<f64> {
    let (negative, digits) = match field.first()? {
        b'-' => (true, &field[1..]),
        b'+' => (false, &field[1..]),
        _ => (false, field),
    };
    let mut mantissa = 0u64;
    let mut count = 0usize;
    let mut fraction: Option<usize> = None;
    for (i, &b) in digits.iter().enumerate() {
        match b {
            b'0'..=b'9' => {
                mantissa = mantissa * 10 + u64::from(b - b'0');
                count += 1;
            }
            b'.' if fraction.is_none() => fraction = Some(digits.len() - i - 1),
            _ => return None,
        }
    }
    if count == 0 || count > 15 {
        return None;
    }
    let value = mantissa as f64 / POW10[fraction.unwrap_or(0)];
    Some(if negative { -value } else { value })
}

#[cold]
#[inline(never)]
fn number_slow(field: &[u8], at: &FieldContext) -> Result<Option<f64>, ImportError> {
    let parsed = parse(unquote(field), at.decimal_comma);
    if let Some(v) = parsed {
        if v.is_finite() {
            return Ok(Some(v));
        }
    }
    let text = String::from_utf8_lossy(field);
    if is_missing(&text) {
        return Ok(None);
    }
    let (what, example) = (at.what, at.example);
    let expected = if at.decimal_comma {
        format!("{what} such as {}", example.replace('.', ","))
    } else {
        format!("{what} such as {example}")
    };
    let (file, line, column, value) = (at.file.to_owned(), at.line, at.column, text.into_owned());
    Err(match parsed {
        Some(_) => ImportError::NotFinite { file, line, column: column + 1, value, expected },
        None => ImportError::NotANumber { file, line, column: column + 1, value, expected },
    })
}

/// Drops one pair of surrounding double quotes left by a sloppy exporter (`"5301.2"` inside a field).
fn unquote(field: &[u8]) -> &[u8] {
    match field {
        [b'"', inner @ .., b'"'] => inner.trim_ascii(),
        _ => field,
    }
}

#[cfg(test)]
mod tests {
    use super::plain_decimal;

    #[test]
    fn the_fast_path_equals_the_standard_parser_bit_for_bit() {
        let mut x = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let digits = (x % 15 + 1) as usize;
            let point = (x >> 8) as usize % (digits + 1);
            let mut s: String = (0..digits).map(|k| char::from(b'0' + ((x >> (k * 4 % 60)) % 10) as u8)).collect();
            if point < digits {
                s.insert(point, '.');
            }
            if x & 1 == 1 {
                s.insert(0, '-');
            }
            let expected: f64 = s.parse().unwrap();
            assert_eq!(plain_decimal(s.as_bytes()).map(f64::to_bits), Some(expected.to_bits()), "{s}");
        }
        for s in ["", "-", ".", "1.2.3", "1e5", "12a", "1234567890123456", " 1"] {
            assert_eq!(plain_decimal(s.as_bytes()), None, "{s}");
        }
    }
}
