//! Chainage as inspection systems write it, and records whose chainage restarts or breaks off.
//!
//! - `km+m`: `194+0418.00` is 194 km plus 418.00 m (194 418.00 m); also `194 + 418.00`, `km 194+418,00` with a
//!   decimal comma, and a leading `-` for chainage before the origin.
//! - Sections: a line section's chainage restarts (jumps back by far more than a sampling step, then runs on).
//!   Each section is a record of its own: the import takes one (the longest, or the one asked for) and reports
//!   every section, never joining them.
//! - A gap without heights longer than the longest filled (`max_unmeasured_m`, a few spans: a tunnel, a
//!   station crossed without measuring) breaks the file into sections the same way.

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

/// A stretch of rows whose chainage runs one way without restarting or breaking off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Section {
    /// 1-based file lines of its first and last rows with a height.
    pub first_line: usize,
    pub last_line: usize,
    /// Chainage of its first and last rows with a height, m.
    pub from_m: f64,
    pub to_m: f64,
    pub rows: usize,
    /// What ends the section before it.
    #[serde(default)]
    pub begins: SectionStart,
}

/// Why a section begins where it does.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SectionStart {
    /// The file's first section.
    #[default]
    FileStart,
    /// The chainage restarted.
    Restart,
    /// A gap without heights longer than the longest that is filled (m).
    AfterGap { gap_m: f64 },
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

/// `range` of the rows split where consecutive rows with a height (`height` NaN where missing) lie more than
/// `longest` apart (file units, `to_m` metres per unit): the car measured nothing there, and the wire either
/// side is a record of its own. The rows without a height in such a gap end the section before it.
pub(crate) fn split_at_gaps(
    chainage: &[f64],
    height: &[f64],
    range: std::ops::Range<usize>,
    longest: f64,
    to_m: f64,
) -> Vec<(std::ops::Range<usize>, Option<f64>)> {
    let mut out = Vec::new();
    let (mut start, mut gap_before, mut last) = (range.start, None, None::<usize>);
    for i in range.clone() {
        if height[i].is_nan() {
            continue;
        }
        if let Some(j) = last {
            let gap = (chainage[i] - chainage[j]).abs();
            if gap > longest {
                out.push((start..j + 1, gap_before));
                (start, gap_before) = (j + 1, Some(gap * to_m));
            }
        }
        last = Some(i);
    }
    out.push((start..range.end, gap_before));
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
    fn a_gap_longer_than_the_longest_filled_splits_and_its_missing_rows_end_the_section_before() {
        // Rows every 1 m; heights missing at 10-14 (a 6 m gap); a chainage jump of 50 m after row 30.
        let mut x: Vec<f64> = (0..31).map(f64::from).collect();
        x.extend((0..20).map(|i| 80.0 + f64::from(i)));
        let z: Vec<f64> = (0..x.len()).map(|i| if (10..15).contains(&i) { f64::NAN } else { 0.0 }).collect();
        assert_eq!(split_at_gaps(&x, &z, 0..x.len(), 10.0, 1.0), vec![(0..31, None), (31..51, Some(50.0))]);
        assert_eq!(
            split_at_gaps(&x, &z, 0..x.len(), 5.0, 1000.0),
            vec![(0..10, None), (10..31, Some(6000.0)), (31..51, Some(50_000.0))]
        );
        assert_eq!(split_at_gaps(&x, &z, 0..x.len(), 60.0, 1.0), vec![(0..51, None)]);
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
