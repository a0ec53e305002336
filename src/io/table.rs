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
    /// Least and greatest step `chainage[i + 1] - chainage[i]` (infinite with fewer than two rows), counted
    /// while reading so that the grid need not pass over the column again.
    pub step_range: (f64, f64),
    /// Rows without a height (NaN in `height`).
    pub missing: usize,
    /// The side channels' columns (`Detected::channels`, in that order), as read: numbers in file units (NaN
    /// where missing), marks as 1.
    pub extra: Vec<Vec<f64>>,
    /// Per side channel: fields that were neither numbers nor missing (kept as missing), and the first one.
    pub extra_bad: Vec<(usize, Option<(u32, String)>)>,
    /// Line breaks read (the chunk's lines, for the line numbers of the chunks after it).
    newlines: u32,
}

/// No steps yet.
const NO_STEPS: (f64, f64) = (f64::INFINITY, f64::NEG_INFINITY);

/// `range` widened to take in `step`. (Plain comparisons: `f64::min` with its NaN rule is slower.)
#[inline(always)]
fn widen((lo, hi): (f64, f64), step: f64) -> (f64, f64) {
    (if step < lo { step } else { lo }, if step > hi { step } else { hi })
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

/// Reads the chosen columns. Natively, a long text is split at line breaks into chunks read on separate
/// threads (each by its own csv reader); the rows and line numbers come out as from one reader. A chunk with a
/// double quote (a quoted field may hold a line break, so the split may be wrong) sends the whole text to one
/// reader. Each chunk also counts its own comment lines.
/// The rows start at the first data row (`Detected::data_offset`, after any preamble, header and units row).
pub(crate) fn read_columns(file: &str, text: &str, detected: &Detected) -> Result<Table, ImportError> {
    let data = &text[detected.data_offset..];
    let lines_before = detected.first_data_line.saturating_sub(1) as u32;
    // Comment lines among the preamble and header are counted too.
    let before = comment_lines(&text[..detected.data_offset]);
    #[cfg(not(target_arch = "wasm32"))]
    if data.len() >= PARALLEL_BYTES {
        if let Some(table) = read_in_chunks(file, data, detected, lines_before)? {
            return finish(file, Table { comment_lines: before + table.comment_lines, ..table });
        }
    }
    let table = read_chunk(file, data, detected, lines_before, estimate_rows(data))?;
    finish(file, Table { comment_lines: before + comment_lines(data), ..table })
}

/// The chunked read on threads; `None` if a chunk has a double quote. Each chunk numbers its lines from 1
/// (counting the line breaks before it would be a pass over the text on one thread) and reports its line
/// breaks; the numbers are shifted as the chunks are joined into one table. `lines_before` lines precede
/// `text` in the file.
#[cfg(not(target_arch = "wasm32"))]
fn read_in_chunks(
    file: &str,
    text: &str,
    detected: &Detected,
    lines_before: u32,
) -> Result<Option<Table>, ImportError> {
    use rayon::prelude::*;
    let threads = rayon::current_num_threads().clamp(1, 8);
    let starts = split_at_lines(text, threads);
    let chunk = |k: usize| &text[starts[k]..starts.get(k + 1).copied().unwrap_or(text.len())];
    let parts: Vec<Option<Result<Table, ImportError>>> = (0..starts.len())
        .into_par_iter()
        .map(|k| {
            let chunk = chunk(k);
            // One scan for all three marks: most files have none of them.
            let marked = memchr::memchr3(b'"', b'#', b'%', chunk.as_bytes()).is_some();
            if marked && memchr::memchr(b'"', chunk.as_bytes()).is_some() {
                return None;
            }
            // The first chunk's columns are reserved for the whole text: the others are appended to them.
            let rows = if k == 0 { estimate_rows(text) } else { estimate_rows(chunk) };
            let offset = if k == 0 { lines_before } else { 0 };
            Some(
                read_chunk(file, chunk, detected, offset, rows)
                    .map(|t| Table { comment_lines: if marked { comment_lines(chunk) } else { 0 }, ..t }),
            )
        })
        .collect();
    let Some(parts) = parts.into_iter().collect::<Option<Vec<_>>>() else { return Ok(None) };
    // Lines before each chunk; a chunk's error is read again with its true line numbers (errors are rare).
    let mut offsets = Vec::with_capacity(parts.len());
    let mut tables = Vec::with_capacity(parts.len());
    let mut before = lines_before;
    for (k, part) in parts.into_iter().enumerate() {
        match part {
            Ok(t) => {
                offsets.push(before);
                before += t.newlines;
                tables.push(t);
            }
            Err(e) if k == 0 => return Err(e),
            // The same chunk and settings fail the same way; the relative line is only a fallback.
            Err(relative) => return Err(read_chunk(file, chunk(k), detected, before, 16).err().unwrap_or(relative)),
        }
    }
    Ok(Some(concatenate(tables, &offsets)))
}

/// The chunks' tables as one, chunk `k`'s line numbers shifted by `offsets[k]`. The first chunk's columns
/// were reserved for the whole text, and the others are appended to them: copying into fresh columns, even
/// on threads, took 4-6 ms against 1.2 ms, in first-touch page faults.
#[cfg(not(target_arch = "wasm32"))]
fn concatenate(tables: Vec<Table>, offsets: &[u32]) -> Table {
    let mut tables = tables.into_iter();
    let mut table = tables.next().expect("at least one chunk");
    for (part, &offset) in tables.zip(&offsets[1..]) {
        if let (Some(x), Some(y)) = (table.chainage.last(), part.chainage.first()) {
            table.step_range = widen(table.step_range, y - x);
        }
        table.step_range = (table.step_range.0.min(part.step_range.0), table.step_range.1.max(part.step_range.1));
        table.line.extend(part.line.iter().map(|line| line + offset));
        table.chainage.extend_from_slice(&part.chainage);
        table.height.extend_from_slice(&part.height);
        table.comment_lines += part.comment_lines;
        table.missing += part.missing;
        for (column, part_column) in table.extra.iter_mut().zip(&part.extra) {
            column.extend_from_slice(part_column);
        }
        for (bad, part_bad) in table.extra_bad.iter_mut().zip(&part.extra_bad) {
            bad.0 += part_bad.0;
            if bad.1.is_none() {
                bad.1 = part_bad.1.as_ref().map(|(line, v)| (line + offset, v.clone()));
            }
        }
        table.newlines += part.newlines;
    }
    table
}

/// Rows estimated from the second line's length (the first may be a header).
fn estimate_rows(text: &str) -> usize {
    text.len() / text.lines().nth(1).map_or(16, |l| l.len() + 1).max(4) + 16
}

/// Chunk starts (byte offsets) splitting `text` into about `parts` pieces at line breaks.
#[cfg(not(target_arch = "wasm32"))]
fn split_at_lines(text: &str, parts: usize) -> Vec<usize> {
    let bytes = text.as_bytes();
    let mut starts = vec![0usize];
    let mut from = 0;
    for k in 1..parts {
        let target = k * bytes.len() / parts;
        if target <= from {
            continue;
        }
        let Some(nl) = memchr::memchr(b'\n', &bytes[target..]) else { break };
        let start = target + nl + 1;
        if start >= bytes.len() {
            break;
        }
        starts.push(start);
        from = start;
    }
    starts
}

/// Comment lines (`#` or `%` first) in `text`; memchr first: most files have no comment marker at all, and
/// scanning lines costs more than parsing.
fn comment_lines(text: &str) -> usize {
    if memchr::memchr2(b'#', b'%', text.as_bytes()).is_some() {
        text.lines().filter(|l| is_comment(l)).count()
    } else {
        0
    }
}

fn finish(file: &str, table: Table) -> Result<Table, ImportError> {
    if table.chainage.is_empty() {
        return Err(ImportError::NoData { file: file.to_owned() });
    }
    Ok(table)
}

/// What a record's fields say, as the column reader needs it.
struct Fields<'a> {
    first: &'a [u8],
    x: Option<&'a [u8]>,
    z: Option<&'a [u8]>,
    count: usize,
    blank: bool,
}

/// The fields of one record, trimmed; with the whitespace delimiter, runs of spaces are collapsed (empty
/// fields dropped). Field `i` is `out[ends[i - 1]..ends[i]]`.
#[inline(always)]
fn fields<'a>(out: &'a [u8], ends: &[usize], whitespace: bool, xc: usize, zc: usize) -> Fields<'a> {
    let field = |i: usize| trim(&out[if i == 0 { 0 } else { ends[i - 1] }..ends[i]]);
    let n = ends.len();
    if !whitespace {
        let first = if n > 0 { field(0) } else { b"" };
        let (x, z) = ((xc < n).then(|| field(xc)), (zc < n).then(|| field(zc)));
        // Blank when every field is empty; the fields already at hand usually settle it.
        let blank = first.is_empty()
            && x.is_none_or(<[u8]>::is_empty)
            && z.is_none_or(<[u8]>::is_empty)
            && (0..n).all(|i| field(i).is_empty());
        return Fields { first, x, z, count: n, blank };
    }
    let mut f = Fields { first: b"", x: None, z: None, count: 0, blank: true };
    for value in (0..n).map(field).filter(|v| !v.is_empty()) {
        if f.count == 0 {
            f.first = value;
        }
        if f.count == xc {
            f.x = Some(value);
        }
        if f.count == zc {
            f.z = Some(value);
        }
        f.blank = false;
        f.count += 1;
    }
    f
}

/// Reads one chunk; `line_offset` lines precede it in the file. Records come from `csv-core`, the `csv`
/// crate's parser, directly: the `csv` crate's reader on top of it copied each record into a `ByteRecord`
/// through an 8 KiB buffer and kept a position per record.
fn read_chunk(
    file: &str,
    text: &str,
    detected: &Detected,
    line_offset: u32,
    rows: usize,
) -> Result<Table, ImportError> {
    use csv_core::ReadRecordResult;
    let mut reader = csv_core::ReaderBuilder::new().delimiter(detected.delimiter.byte()).comment(Some(b'#')).build();
    let whitespace = detected.delimiter == Delimiter::Whitespace;
    let (xc, zc) = (detected.chainage_column, detected.height_column);
    let needed = xc.max(zc) + 1;
    let mut table = Table { step_range: NO_STEPS, ..Table::default() };
    table.line.reserve(rows);
    table.chainage.reserve(rows);
    table.height.reserve(rows);
    let channels = detected.channels.as_slice();
    let (km_plus_m, decimal_comma) = (detected.chainage_km_plus_m, detected.decimal_comma);
    table.extra = channels.iter().map(|_| Vec::with_capacity(rows)).collect();
    table.extra_bad = vec![(0, None); channels.len()];
    let (mut out, mut ends) = (vec![0u8; 1024], vec![0usize; 32]);
    let mut input = text.as_bytes();
    loop {
        // The record's line: where the reader stands, plus the line breaks of what it will skip before the
        // record (the `\n` of a CRLF whose `\r` ended the last record, blank lines, `#` comments). One test
        // in the common case: the record starts right here.
        let mut line = reader.line() as usize + line_offset as usize;
        if matches!(input.first(), Some(b'\n' | b'\r' | b'#')) {
            line += skipped_lines(input);
        }
        let (mut out_len, mut ends_len) = (0, 0);
        let more = loop {
            let (result, nin, nout, nend) = reader.read_record(input, &mut out[out_len..], &mut ends[ends_len..]);
            input = &input[nin..];
            out_len += nout;
            ends_len += nend;
            match result {
                ReadRecordResult::InputEmpty => {}
                ReadRecordResult::OutputFull => out.resize(2 * out.len(), 0),
                ReadRecordResult::OutputEndsFull => ends.resize(2 * ends.len(), 0),
                ReadRecordResult::Record => break true,
                ReadRecordResult::End => break false,
            }
        };
        if !more {
            break;
        }
        let f = fields(&out[..out_len], &ends[..ends_len], whitespace, xc, zc);
        if f.blank || matches!(f.first.first(), Some(b'#' | b'%')) {
            continue;
        }
        let (Some(xf), Some(zf)) = (f.x, f.z) else {
            return Err(ImportError::TooFewColumns {
                file: file.to_owned(),
                line,
                found: f.count,
                expected: needed,
                delimiter: detected.delimiter.name().to_owned(),
            });
        };
        let at = |column: usize, what: &'static str, example: &'static str| FieldContext {
            file,
            line,
            column,
            decimal_comma,
            what,
            example,
        };
        let x = if km_plus_m {
            km_plus_m_field(xf, &at(xc, "a km+m chainage", "194+0418.00"))?
        } else {
            number(xf, &at(xc, "a chainage", "1234.25"))?
        };
        let x = x.ok_or_else(|| ImportError::NotANumber {
            file: file.to_owned(),
            line,
            column: xc + 1,
            value: String::from_utf8_lossy(xf).into_owned(),
            expected: "a chainage (every row needs one)".to_owned(),
        })?;
        let z = number(zf, &at(zc, "a height", "5301.25"))?;
        if let Some(&previous) = table.chainage.last() {
            table.step_range = widen(table.step_range, x - previous);
        }
        table.missing += usize::from(z.is_none());
        table.line.push(line as u32);
        table.chainage.push(x);
        table.height.push(z.unwrap_or(f64::NAN));
        if !channels.is_empty() {
            let record = (&out[..out_len], &ends[..ends_len]);
            read_channels(&mut table, channels, record, whitespace, decimal_comma, line);
        }
    }
    table.newlines = (reader.line() - 1) as u32;
    Ok(table)
}

/// Line breaks in the blank lines, line-break remainders and `#` comment lines that the reader skips at the
/// start of `input` before its next record.
#[cold]
#[inline(never)]
fn skipped_lines(input: &[u8]) -> usize {
    let (mut lines, mut i) = (0, 0);
    while let Some(&b) = input.get(i) {
        match b {
            b'\n' => lines += 1,
            b'\r' => {}
            b'#' => match memchr::memchr(b'\n', &input[i..]) {
                Some(end) => {
                    i += end;
                    lines += 1;
                }
                None => return lines,
            },
            _ => return lines,
        }
        i += 1;
    }
    lines
}

/// The side channels of one record: a missing or unreadable number is NaN (an unreadable one counted), a
/// mark is 1 wherever its field holds anything. Kept out of the row loop (`inline(never)`): inlined, it cost
/// files without side channels 9 % more instructions per row.
#[inline(never)]
fn read_channels(
    table: &mut Table,
    channels: &[super::channels::ChannelSpec],
    (out, ends): (&[u8], &[usize]),
    whitespace: bool,
    decimal_comma: bool,
    line: usize,
) {
    let field = |i: usize| -> &[u8] {
        if whitespace {
            let mut k = 0;
            for j in 0..ends.len() {
                let f = trim(&out[if j == 0 { 0 } else { ends[j - 1] }..ends[j]]);
                if !f.is_empty() {
                    if k == i {
                        return f;
                    }
                    k += 1;
                }
            }
            b""
        } else if i < ends.len() {
            trim(&out[if i == 0 { 0 } else { ends[i - 1] }..ends[i]])
        } else {
            b""
        }
    };
    for (k, spec) in channels.iter().enumerate() {
        let raw = unquote(field(spec.column));
        let text = String::from_utf8_lossy(raw);
        let value = if spec.role.is_mark() {
            if is_missing(&text) || text.trim() == "0" {
                f64::NAN
            } else {
                1.0
            }
        } else if is_missing(&text) {
            f64::NAN
        } else if let Some(v) = parse(raw, decimal_comma).filter(|v| v.is_finite()) {
            v * spec.scale
        } else {
            let bad = &mut table.extra_bad[k];
            bad.0 += 1;
            bad.1.get_or_insert((line as u32, text.into_owned()));
            f64::NAN
        };
        table.extra[k].push(value);
    }
}

/// A km+m chainage field (`194+0418.00`); a plain number is read as metres too.
#[inline(never)]
fn km_plus_m_field(field: &[u8], at: &FieldContext) -> Result<Option<f64>, ImportError> {
    let text = String::from_utf8_lossy(unquote(field));
    match super::chainage::km_plus_m(&text) {
        Some(v) => Ok(Some(v)),
        None => number(field, at),
    }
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
    // The integer digits, then (after a point) the fraction digits: two simple loops instead of one that
    // decides per byte between digit, point and anything else.
    let mut mantissa = 0u64;
    let mut i = 0;
    while let Some(d) = digits.get(i).map(|b| b.wrapping_sub(b'0')).filter(|&d| d < 10) {
        mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
        i += 1;
    }
    let integer_digits = i;
    let mut fraction = 0;
    if digits.get(i) == Some(&b'.') {
        i += 1;
        while let Some(d) = digits.get(i).map(|b| b.wrapping_sub(b'0')).filter(|&d| d < 10) {
            mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
            i += 1;
        }
        fraction = i - integer_digits - 1;
    }
    // The whole field read, 1 to 15 digits (so the mantissa, under 10^15 < 2^53, never wrapped and converts
    // exactly, by the signed conversion: one instruction, where the unsigned one is a branchy sequence).
    let count = integer_digits + fraction;
    if i != digits.len() || count == 0 || count > 15 {
        return None;
    }
    let value = mantissa as i64 as f64 / POW10[fraction];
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
    use super::{plain_decimal, read_chunk, read_columns};
    use crate::io::detect::detect;
    use crate::io::ImportSettings;

    /// A text long enough to be read in chunks, with comment lines, blank lines and (optionally) a quoted
    /// field holding a line break.
    fn long_text(quoted: bool) -> String {
        let mut text = String::from("# a comment\nchainage_m,height_mm\n");
        for i in 0..120_000 {
            text.push_str(&format!("{:.2},{:.2}\n", i as f64 * 0.25, 5300.0 + (i % 97) as f64 * 0.01));
            if i % 10_000 == 5 {
                text.push_str("% another comment\n\n");
            }
            if quoted && i == 90_000 {
                text.push_str("\"22500.30\",\"5300.00\n\"\n");
            }
        }
        text
    }

    #[test]
    fn chunked_reading_equals_one_reader() {
        for quoted in [false, true] {
            let text = long_text(quoted);
            assert!(text.len() > 1 << 20, "long enough for chunks");
            let detected = detect("t.csv", &text, &ImportSettings::default()).unwrap();
            let chunked = read_columns("t.csv", &text, &detected).unwrap();
            let one =
                read_chunk("t.csv", &text[detected.data_offset..], &detected, detected.first_data_line as u32 - 1, 16)
                    .unwrap();
            assert_eq!(chunked.line, one.line, "quoted={quoted}");
            assert_eq!(chunked.chainage, one.chainage);
            assert_eq!(chunked.height, one.height);
            assert_eq!(chunked.comment_lines, 13);
            assert_eq!(chunked.chainage.len(), 120_000 + usize::from(quoted));
        }
    }

    #[test]
    fn an_error_late_in_a_chunked_text_names_its_line() {
        let mut text = long_text(false);
        let at = text.len() - 1000;
        let line_start = at + text[at..].find('\n').unwrap() + 1;
        let line = 1 + text[..line_start].matches('\n').count();
        text.insert_str(line_start, "12.5,abc\n");
        let detected = detect("t.csv", &text, &ImportSettings::default()).unwrap();
        let chunked = read_columns("t.csv", &text, &detected).unwrap_err();
        let one =
            read_chunk("t.csv", &text[detected.data_offset..], &detected, detected.first_data_line as u32 - 1, 16)
                .unwrap_err();
        assert_eq!(chunked.to_string(), one.to_string());
        assert!(chunked.to_string().contains(&format!("line {line}")), "{chunked}");
    }

    #[test]
    fn the_steps_range_and_missing_heights_are_counted_across_chunks() {
        let text = long_text(false).replacen("5300.05\n", "\n", 1).replace("\n20000.00,", "\n20000.10,");
        let detected = detect("t.csv", &text, &ImportSettings::default()).unwrap();
        let table = read_columns("t.csv", &text, &detected).unwrap();
        let steps = table.chainage.windows(2).map(|w| w[1] - w[0]);
        let range = steps.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| (lo.min(s), hi.max(s)));
        assert_eq!(table.step_range, range);
        assert!((range.1 - 0.35).abs() < 1e-9 && (range.0 - 0.15).abs() < 1e-9, "{range:?}");
        assert!(table.missing > 0);
        assert_eq!(table.missing, table.height.iter().filter(|z| z.is_nan()).count());
    }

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
