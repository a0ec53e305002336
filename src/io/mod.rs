//! Measurement import: text exported by inspection cars and spreadsheets in, a [`Record`] out.
//!
//! [`import_text`] detects the delimiter, header, columns and units (every guess can be overridden through
//! [`ImportSettings`]), parses the numbers with the `csv` crate, orients the chainage, folds duplicate
//! chainages, fills short gaps, puts the samples on a uniform grid, removes the nominal height and reports
//! everything it did in [`ImportReport`]. Bad input yields an [`ImportError`] that names the file, line,
//! column and value; nothing panics.

mod chainage;
mod channels;
mod columns;
mod detect;
mod error;
mod grid;
mod layout;
mod median;
pub mod missing;
mod names;
mod record;
mod settings;
mod table;
mod threads;

pub use chainage::{km_plus_m, Section, SectionStart};
pub use channels::{Channel, ChannelRole, ChannelSpec};
pub use columns::{ColumnQuestion, ColumnSummary, SPARKLINE};
pub use detect::{ColumnInfo, Delimiter, Detected};
pub use error::{Implausible, ImportError};
pub use grid::Gap;
pub use layout::Metadata;
pub use names::{ColumnName, NamedUnit, Role};
pub use record::{ImportReport, Record};
pub use settings::{ColumnKind, ColumnRef, ImportSettings, LengthUnit, NominalHeight};

/// Parses a measurement file's text into a uniform-grid [`Record`] of CWI in m.
///
/// `file` names the source in reports and errors (a path or a dropped file's name).
pub fn import_text(file: &str, text: &str, settings: &ImportSettings) -> Result<Record, ImportError> {
    check_size(file, text)?;
    let mut detected = detect::detect(file, text, settings)?;
    let mut table = table::read_columns(file, text, &detected)?;
    let (chainage_unit, height_unit, kind) = detect::resolve_units(&mut detected, &table);
    let gridded = grid::to_uniform_grid(file, &mut table, &detected, (chainage_unit, height_unit), settings)?;
    record::finish(file, &detected, &mut table, gridded, kind, settings)
}

/// Lines of a file beyond its samples that a record may have (header, preamble, blank lines).
const NON_DATA_LINES: usize = 10_000;

/// Refuses a text with more lines than a record of this build may have samples, before anything is parsed
/// (a data line is at least 4 bytes, `0,1` and its newline, so short texts are not counted).
fn check_size(file: &str, text: &str) -> Result<(), ImportError> {
    let max = crate::limits::max_record_samples();
    if text.len() / 4 <= max + NON_DATA_LINES {
        return Ok(());
    }
    let lines = memchr::memchr_iter(b'\n', text.as_bytes()).count() + 1;
    if lines > max + NON_DATA_LINES {
        return Err(ImportError::TooLarge { file: file.to_owned(), samples: lines, max });
    }
    Ok(())
}

/// Reads a file from disk and imports it (native only: the browser hands over text).
#[cfg(not(target_arch = "wasm32"))]
pub fn import_file(path: &std::path::Path, settings: &ImportSettings) -> Result<Record, ImportError> {
    let file = path.display().to_string();
    let bytes =
        std::fs::read(path).map_err(|e| ImportError::Unreadable { file: file.clone(), reason: e.to_string() })?;
    let text = decode_text(&file, &bytes)?;
    import_text(&file, &text, settings)
}

/// Decodes file bytes as UTF-8 (a leading byte-order mark is dropped), naming the line of the first bad byte.
pub fn decode_text(file: &str, bytes: &[u8]) -> Result<String, ImportError> {
    let bytes = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]).unwrap_or(bytes);
    match std::str::from_utf8(bytes) {
        Ok(text) => Ok(text.to_owned()),
        Err(e) => {
            let at = e.valid_up_to();
            let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
            Err(ImportError::NotText { file: file.to_owned(), line, byte_offset: at })
        }
    }
}
