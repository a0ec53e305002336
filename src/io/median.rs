//! Exact medians of long columns (a million heights or chainage steps), by selection.
//!
//! [`median`] is the order statistic of `f64::total_cmp` (for an even count, the mean of the two middle
//! values), so it does not depend on how it is found. [`median_in`] finds it in one of two ways:
//! - a long column is first narrowed by two pivots taken from an evenly spaced sample of it: one pass (split
//!   over threads natively) counts the values below the lower pivot and keeps those between the pivots, and
//!   only they are selected from. The pivots lie 3 standard deviations of the sample's median rank either
//!   side of it, so the kept values hold the middle ranks unless the column is far from what its sample says,
//!   and then (as for a short column) the whole column is selected from;
//! - that selection, `select_nth_unstable_by` on a copy of the column.

use super::threads::join;

/// Columns shorter than this are selected from directly.
const NARROWED_FROM: usize = 1 << 16;
/// Values in the pivots' sample.
const SAMPLE: usize = 1024;
/// The pivots' distance from the sample's middle, in sample ranks: 3 standard deviations of the median
/// rank of a sample of 1024 (sqrt(1024 / 4) = 16).
const PIVOT_RANKS: usize = 48;

/// Median by selection, O(n); 0 for an empty slice.
pub(crate) fn median(values: &[f64]) -> f64 {
    median_in(values, Vec::new())
}

/// [`median`], with `scratch`'s buffer for the copy that selection needs (a fresh buffer of a million values
/// costs as much in first-touch page faults as the selection).
pub(crate) fn median_in(values: &[f64], scratch: Vec<f64>) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let ranks = middle_ranks(values.len());
    narrowed(values, ranks).unwrap_or_else(|| selected(values, ranks, scratch))
}

/// The ranks (0-based, in increasing order) whose mean is the median: one for an odd count, two for even.
fn middle_ranks(n: usize) -> (usize, usize) {
    (if n % 2 == 1 { n / 2 } else { n / 2 - 1 }, n / 2)
}

/// The mean of the values of ranks `lower` and `upper` (the same value when they are one rank).
fn mean_of(lower: f64, upper: f64) -> f64 {
    if lower.to_bits() == upper.to_bits() {
        upper
    } else {
        0.5 * (lower + upper)
    }
}

/// The median by selection on a copy of all the values.
fn selected(values: &[f64], ranks: (usize, usize), mut scratch: Vec<f64>) -> f64 {
    scratch.clear();
    scratch.extend_from_slice(values);
    select_median(&mut scratch, ranks)
}

/// The mean of the values of ranks `lower` and `upper` of `values`, found by selection (which reorders them).
fn select_median(values: &mut [f64], (lower, upper): (usize, usize)) -> f64 {
    let (below, &mut value, _) = values.select_nth_unstable_by(upper, f64::total_cmp);
    let lower_value =
        if lower == upper { value } else { *below.iter().max_by(|a, b| a.total_cmp(b)).expect("two values") };
    mean_of(lower_value, value)
}

/// `f64::total_cmp`'s order as a signed integer (the sign bit flips the magnitude bits of negatives).
#[inline(always)]
fn order_key(v: f64) -> i64 {
    let bits = v.to_bits() as i64;
    bits ^ (((bits >> 63) as u64) >> 1) as i64
}

/// What one pass over a stretch of the values found: how many lie below the lower pivot, and those between.
struct Narrowing {
    below: usize,
    between: Vec<f64>,
}

/// Counts the values of `values` below `low` and keeps those from `low` to `high` (order keys); no branch on
/// a value's side (that is a coin toss near the median): every value is written and the count advanced by 0
/// or 1.
fn narrow(values: &[f64], (low, high): (i64, i64)) -> Narrowing {
    let mut between = vec![0.0; values.len() / 8 + 1];
    let (mut kept, mut below) = (0usize, 0usize);
    for &v in values {
        let key = order_key(v);
        below += usize::from(key < low);
        between[kept] = v;
        kept += usize::from((key >= low) & (key <= high));
        if kept == between.len() {
            // More between the pivots than the sample suggests: grow (rare; the result stays exact).
            between.resize(2 * between.len(), 0.0);
        }
    }
    between.truncate(kept);
    Narrowing { below, between }
}

/// The median from the values between two sampled pivots, or `None` where the middle ranks fall outside them
/// (or the column is short).
fn narrowed(values: &[f64], (lower, upper): (usize, usize)) -> Option<f64> {
    let n = values.len();
    if n < NARROWED_FROM {
        return None;
    }
    // In 64 bits: `k * n` overflows a 32-bit usize (WebAssembly) from 4 million values.
    let at = |k: usize| (k as u64 * n as u64 / SAMPLE as u64) as usize;
    let mut sample: Vec<i64> = (0..SAMPLE).map(|k| order_key(values[at(k)])).collect();
    sample.sort_unstable();
    let pivots = (sample[SAMPLE / 2 - PIVOT_RANKS], sample[SAMPLE / 2 + PIVOT_RANKS]);
    let parts = narrow_in_parts(values, pivots);
    let below: usize = parts.iter().map(|p| p.below).sum();
    let kept: usize = parts.iter().map(|p| p.between.len()).sum();
    if lower < below || upper >= below + kept {
        return None;
    }
    let mut between = Vec::with_capacity(kept);
    for p in &parts {
        between.extend_from_slice(&p.between);
    }
    Some(select_median(&mut between, (lower - below, upper - below)))
}

/// [`narrow`] over the values, in halves on two threads natively.
fn narrow_in_parts(values: &[f64], pivots: (i64, i64)) -> Vec<Narrowing> {
    let (a, b) = values.split_at(values.len() / 2);
    let (a, b) = join(|| narrow(a, pivots), || narrow(b, pivots));
    vec![a, b]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The median as defined: sort by `total_cmp`, the middle value or the mean of the two.
    fn by_sorting(values: &[f64]) -> f64 {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let (lower, upper) = middle_ranks(v.len());
        mean_of(v[lower], v[upper])
    }

    #[test]
    fn narrowed_and_selected_medians_equal_the_sorted_one_bit_for_bit() {
        let mut state = 17u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 200_001;
        let columns: Vec<(&str, Vec<f64>)> = vec![
            ("heights", (0..n).map(|i| 5.3 + 0.05 * (i as f64 * 1e-3).sin() + 1e-3 * next()).collect()),
            ("even count", (0..n - 1).map(|_| next() - 0.5).collect()),
            ("equal steps", vec![0.25; n]),
            ("two values", (0..n).map(|i| if i % 3 == 0 { 1.0 } else { 2.0 }).collect()),
            // Sorted halves: the evenly spaced sample still represents them.
            ("sorted", (0..n).map(|i| i as f64).collect()),
            // The sample sees only the spikes: the pivots miss and the whole column is selected from.
            ("adversarial", (0..n).map(|i| if i % (n / SAMPLE) == 0 { 1e9 } else { next() }).collect()),
            ("signed zeros", (0..n).map(|i| if i % 2 == 0 { 0.0 } else { -0.0 }).collect()),
        ];
        for (name, column) in &columns {
            let expected = by_sorting(column);
            assert_eq!(median(column).to_bits(), expected.to_bits(), "{name}");
            let ranks = middle_ranks(column.len());
            assert_eq!(selected(column, ranks, Vec::new()).to_bits(), expected.to_bits(), "{name}");
        }
        // The narrowing does the work on the usual columns.
        assert!(narrowed(&columns[0].1, middle_ranks(n)).is_some());
        assert!(narrowed(&columns[1].1, middle_ranks(n - 1)).is_some());
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_eq!(median(&[]), 0.0);
    }
}
