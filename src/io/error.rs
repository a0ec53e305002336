//! Typed import errors: each names the file and, where there is one, the line, column and value.

use super::columns::ColumnSummary;

/// Why a measurement file could not be imported. Lines and columns are 1-based, as an editor shows them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImportError {
    #[error("{file}: cannot read the file: {reason}")]
    Unreadable { file: String, reason: String },
    #[error("{file}: line {line}: not UTF-8 text (bad byte at offset {byte_offset}); export the file as CSV or text")]
    NotText { file: String, line: usize, byte_offset: usize },
    #[error("{file}: no data lines (only blank or comment lines); expected rows of chainage and height")]
    NoData { file: String },
    #[error("{file}: line {line}: found {found} column(s), expected at least {expected} (chainage and height), delimiter {delimiter}")]
    TooFewColumns { file: String, line: usize, found: usize, expected: usize, delimiter: String },
    #[error("{file}: line {line}, column {column}: '{value}' is not a number; expected {expected}")]
    NotANumber { file: String, line: usize, column: usize, value: String, expected: String },
    #[error("{file}: line {line}, column {column}: '{value}' is not finite; expected {expected}")]
    NotFinite { file: String, line: usize, column: usize, value: String, expected: String },
    #[error("{file}: column {column} was asked for but lines have only {available} column(s)")]
    NoSuchColumn { file: String, column: usize, available: usize },
    #[error("{file}: header has no column named '{name}'; it has: {available}")]
    NoSuchColumnName { file: String, name: String, available: String },
    #[error("{file}: only {rows} usable row(s); at least {min} are needed")]
    TooFewRows { file: String, rows: usize, min: usize },
    #[error("{file}: line {line}: chainage {value} goes back after {previous} on the line before; expected chainage that only increases or only decreases")]
    NotMonotonic { file: String, line: usize, value: f64, previous: f64 },
    #[error("{file}: all chainage values are equal ({value} m); expected a record along the line")]
    ZeroLength { file: String, value: f64 },
    #[error("{file}: line {line}: {message}")]
    Malformed { file: String, line: usize, message: String },
    #[error("{file}: {what} {value} is invalid: {expected}")]
    BadSetting { file: String, what: String, value: String, expected: String },
    #[error("{file}: no data rows: no line of numbers in the first {lines} line(s); expected rows of chainage and height after any header")]
    NoNumbers { file: String, lines: usize },
    /// The import does not guess: the user picks the height column among `candidates`.
    #[error("{file}: which column is the contact-wire height? {reason}; candidates: {}; choose one with --height-column NAME|NUMBER", list_candidates(.candidates))]
    AmbiguousHeight { file: String, reason: String, candidates: Vec<ColumnSummary> },
    /// More samples than a record of this build holds ([`crate::limits::max_record_samples`]).
    #[error("{file}: {samples} lines or samples, more than the {max} a record may have here ({}); split the file, or take a coarser sampling interval", if *max == crate::limits::MAX_BROWSER_SAMPLES { "the browser's limit: 8 388 608 samples, about 50 bytes each through the stages, in a page's 4 GB; the CLI takes twice as many" } else { "what fits in memory through every stage" })]
    TooLarge { file: String, samples: usize, max: usize },
    /// A column taken as the height whose values cannot be one.
    #[error("{0}")]
    Implausible(Box<Implausible>),
}

/// What is wrong with a column taken as the height, and why it was taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: column {column} {name} was taken as the {what} ({because}), but its values (median {median}, from {min} to {max}{unit}) cannot be one: {expected}; choose the column with --height-column NAME|NUMBER or set its unit with --height-unit")]
pub struct Implausible {
    pub file: String,
    /// 1-based.
    pub column: usize,
    pub name: String,
    pub what: String,
    pub because: String,
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub unit: String,
    pub expected: String,
}

fn list_candidates(candidates: &[ColumnSummary]) -> String {
    if candidates.is_empty() {
        return "none".to_owned();
    }
    candidates
        .iter()
        .map(|c| {
            let unit = c.unit.as_deref().map_or(String::new(), |u| format!(" {u}"));
            format!("{} '{}' ({} to {}{unit})", c.column, c.name, c.min, c.max)
        })
        .collect::<Vec<_>>()
        .join(", ")
}
