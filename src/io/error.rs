//! Typed import errors: each names the file and, where there is one, the line, column and value.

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
    #[error("{file}: line {line}: gap of {gap_m:.3} m in the chainage (from {from_m:.3} m to {to_m:.3} m) is longer than the {max_m} m that may be interpolated; split the file there or raise the limit")]
    GapTooLong { file: String, line: usize, from_m: f64, to_m: f64, gap_m: f64, max_m: f64 },
    #[error("{file}: line {line}: {message}")]
    Malformed { file: String, line: usize, message: String },
    #[error("{file}: {what} {value} is invalid: {expected}")]
    BadSetting { file: String, what: String, value: String, expected: String },
}
