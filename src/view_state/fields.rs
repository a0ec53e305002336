//! What a person types into the dashboard's forms, parsed into values with the field's name and the text in the
//! error. The limits the values must then meet are checked where the request is built ([`crate::limits`]).

/// A form field that did not parse.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field}: '{text}' is not {expected}")]
pub struct FieldError {
    pub field: String,
    pub text: String,
    pub expected: String,
}

fn field_error(field: &str, text: &str, expected: &str) -> FieldError {
    FieldError { field: field.to_owned(), text: text.trim().to_owned(), expected: expected.to_owned() }
}

/// A number (decimal point, optional exponent).
pub fn number(field: &str, text: &str, expected: &str) -> Result<f64, FieldError> {
    text.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| field_error(field, text, expected))
}

/// A whole number of 0 or more that fits in 64 bits (a seed).
pub fn whole(field: &str, text: &str) -> Result<u64, FieldError> {
    text.trim().parse::<u64>().map_err(|_| field_error(field, text, &format!("a whole number from 0 to {}", u64::MAX)))
}

/// A count: a whole number of 1 or more (its largest value is the request's limit to check).
pub fn count(field: &str, text: &str) -> Result<usize, FieldError> {
    text.trim()
        .parse::<usize>()
        .ok()
        .filter(|&n| n >= 1)
        .ok_or_else(|| field_error(field, text, "a whole number of 1 or more"))
}

/// Comma-separated numbers (speeds), at least one.
pub fn numbers(field: &str, text: &str, expected: &str) -> Result<Vec<f64>, FieldError> {
    let values: Vec<f64> = text.split(',').map(|t| number(field, t, expected)).collect::<Result<_, _>>()?;
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_field_names_itself_and_what_it_expected() {
        assert_eq!(numbers("speeds", " 300, 370 ", "a speed in km/h"), Ok(vec![300.0, 370.0]));
        let e = numbers("speeds", "300, fast", "a speed in km/h").unwrap_err();
        assert_eq!(e.to_string(), "speeds: 'fast' is not a speed in km/h");
        assert!(numbers("speeds", "", "a speed").is_err());
        assert!(number("speed", "inf", "a speed").is_err() && number("speed", "NaN", "a speed").is_err());
        assert_eq!(whole("seed", "18446744073709551615"), Ok(u64::MAX));
        let e = whole("seed", "18446744073709551616").unwrap_err();
        assert!(e.to_string().contains("from 0 to 18446744073709551615"), "{e}");
        assert!(whole("seed", "-1").is_err());
        assert_eq!(count("samples", " 20 "), Ok(20));
        assert_eq!(count("samples", "0").unwrap_err().to_string(), "samples: '0' is not a whole number of 1 or more");
        assert!(count("samples", "2.5").is_err());
    }
}
