//! Chainage as inspection systems write it, and records whose chainage restarts.
//!
//! - `km+m`: `194+0418.00` is 194 km plus 418.00 m (194 418.00 m); also `194 + 418.00`, `km 194+418,00` with a
//!   decimal comma, and a leading `-` for chainage before the origin.
//! - Sections: a line section's chainage restarts (jumps back by far more than a sampling step, then runs on).
//!   Each section is a record of its own: the import takes one (the longest, or the one asked for) and reports
//!   every section, never joining them.

use serde::{Deserialize, Serialize};

use super::median::median;

/// Metres of a `km+m` chainage, `None` if the field is not one.
pub fn km_plus_m(field: &str) -> Option<f64> {
    let f = field.trim().trim_matches('"').trim();
    let f = f.strip_prefix("km").or_else(|| f.strip_prefix("KM")).or_else(|| f.strip_prefix("Km")).unwrap_or(f).trim();
    let (negative, f) = match f.strip_prefix('-') {
        Some(rest) => (true, rest.trim_start()),
        None => (false, f),
    };
    let (km, m) = f.split_once('+')?;
    let (km, m) = (km.trim(), m.trim());
    if km.is_empty() || !km.bytes().all(|b| b.is_ascii_digit()) || m.is_empty() {
        return None;
    }
    if !m.bytes().all(|b| b.is_ascii_digit() || b == b'.' || b == b',')
        || m.bytes().filter(|b| !b.is_ascii_digit()).count() > 1
    {
        return None;
    }
    let km: f64 = km.parse().ok()?;
    let m: f64 = m.replace(',', ".").parse().ok()?;
    let value = km * 1000.0 + m;
    Some(if negative { -value } else { value })
}

/// A stretch of rows whose chainage runs one way without restarting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Section {
    /// 1-based file lines of its first and last rows.
    pub first_line: usize,
    pub last_line: usize,
    /// Chainage of its first and last rows, m.
    pub from_m: f64,
    pub to_m: f64,
    pub rows: usize,
}

/// A backward jump longer than this many median steps (and at least [`MIN_RESTART_M`]) is a restart.
const RESTART_STEPS: f64 = 10.0;
const MIN_RESTART_M: f64 = 1.0;

/// Row ranges of the sections of `chainage` (file units, `to_m` metres per unit), in file order. One range
/// when the chainage never restarts. The direction of each section is that of its first step; a step against
/// it is a restart only when it is long (see [`RESTART_STEPS`]): a short step back is left for the grid to
/// refuse as an error.
pub(crate) fn sections(chainage: &[f64], to_m: f64) -> Vec<std::ops::Range<usize>> {
    let n = chainage.len();
    let steps: Vec<f64> = chainage.windows(2).map(|w| (w[1] - w[0]).abs()).filter(|s| *s > 0.0).collect();
    let threshold = (RESTART_STEPS * median(&steps)).max(MIN_RESTART_M / to_m);
    let mut out = Vec::new();
    let (mut start, mut direction) = (0, 0.0_f64);
    for i in 1..n {
        let step = chainage[i] - chainage[i - 1];
        if direction == 0.0 {
            if step != 0.0 {
                direction = step.signum();
            }
            continue;
        }
        if step * direction < 0.0 && step.abs() > threshold {
            out.push(start..i);
            start = i;
            direction = 0.0;
        }
    }
    out.push(start..n);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn km_plus_m_forms() {
        assert_eq!(km_plus_m("194+0418.00"), Some(194_418.0));
        assert_eq!(km_plus_m("\"194+0418.25\""), Some(194_418.25));
        assert_eq!(km_plus_m("194 + 418.5"), Some(194_418.5));
        assert_eq!(km_plus_m("km 12+345,5"), Some(12_345.5));
        assert_eq!(km_plus_m("-0+012.5"), Some(-12.5));
        for bad in ["194", "194.5", "+12", "12+", "a+1", "1+2+3", "12+3.4.5", "1e3+2"] {
            assert_eq!(km_plus_m(bad), None, "{bad}");
        }
    }

    #[test]
    fn a_restart_splits_and_a_short_step_back_does_not() {
        let mut x: Vec<f64> = (0..100).map(|i| 5000.0 + i as f64 * 0.25).collect();
        x.extend((0..50).map(|i| i as f64 * 0.25));
        assert_eq!(sections(&x, 1.0), vec![0..100, 100..150]);
        let jitter = [0.0, 0.5, 0.25, 1.0, 1.25];
        assert_eq!(sections(&jitter, 1.0), vec![0..5]);
        let decreasing: Vec<f64> = (0..20).map(|i| 100.0 - i as f64).collect();
        assert_eq!(sections(&decreasing, 1.0), vec![0..20]);
        // Decreasing, then a restart that runs decreasing again from higher up.
        let mut x: Vec<f64> = (0..20).map(|i| 100.0 - i as f64 * 0.25).collect();
        x.extend((0..20).map(|i| 900.0 - i as f64 * 0.25));
        assert_eq!(sections(&x, 1.0), vec![0..20, 20..40]);
    }
}
