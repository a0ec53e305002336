//! Reducing long records to what a plot can show: min/max per horizontal bucket keeps every spike visible.

/// Min and max of `y` in `buckets` equal slices of the samples: `(x_m, lo, hi)` at each slice's centre,
/// with `x = x0 + i dx`. Returns one point per sample when there are fewer samples than buckets.
pub fn min_max_decimate(x0: f64, dx: f64, y: &[f64], buckets: usize) -> Vec<(f64, f64, f64)> {
    let n = y.len();
    if n == 0 || buckets == 0 {
        return Vec::new();
    }
    if n <= buckets {
        return y.iter().enumerate().map(|(i, &v)| (x0 + i as f64 * dx, v, v)).collect();
    }
    // Bucket edges in 64 bits: `b n` overflows a 32-bit usize (wasm32) from about 4 300 buckets x 1 000 000
    // samples.
    let edge = |b: usize| (b as u64 * n as u64 / buckets as u64) as usize;
    (0..buckets)
        .map(|b| {
            let (start, end) = (edge(b), edge(b + 1).max(edge(b) + 1));
            let slice = &y[start..end];
            let lo = slice.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = slice.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (x0 + 0.5 * (start + end - 1) as f64 * dx, lo, hi)
        })
        .collect()
}

/// The sample of a grid `x0 + i dx` (`n` samples) nearest chainage `x`, clamped to the grid; `None` for an
/// empty grid.
pub fn nearest_sample(x0: f64, dx: f64, n: usize, x: f64) -> Option<usize> {
    let last = n.checked_sub(1)?;
    let i = ((x - x0) / dx).round();
    Some(if i.is_nan() || i <= 0.0 { 0 } else { (i as usize).min(last) })
}

/// The first index of increasing `xs` at or after `x`, clamped to the last; `None` when `xs` is empty.
pub fn index_at(xs: &[f64], x: f64) -> Option<usize> {
    Some(xs.partition_point(|&v| v < x).min(xs.len().checked_sub(1)?))
}

#[cfg(test)]
mod tests {
    use super::{index_at, min_max_decimate, nearest_sample};

    #[test]
    fn read_outs_find_the_nearest_sample_and_nothing_on_empty_data() {
        assert_eq!(nearest_sample(10.0, 0.25, 5, 10.6), Some(2));
        assert_eq!(nearest_sample(10.0, 0.25, 5, -1e300), Some(0));
        assert_eq!(nearest_sample(10.0, 0.25, 5, 1e300), Some(4));
        assert_eq!(nearest_sample(10.0, 0.25, 5, f64::NAN), Some(0));
        assert_eq!(nearest_sample(10.0, 0.25, 0, 10.0), None);
        assert_eq!(index_at(&[1.0, 2.0, 3.0], 2.5), Some(2));
        assert_eq!(index_at(&[1.0, 2.0, 3.0], 9.0), Some(2));
        assert_eq!(index_at(&[], 1.0), None);
    }

    #[test]
    fn every_spike_survives_decimation() {
        let mut y = vec![0.0; 10_000];
        y[1234] = 5.0;
        y[8765] = -3.0;
        let d = min_max_decimate(0.0, 0.25, &y, 300);
        assert_eq!(d.len(), 300);
        assert_eq!(d.iter().map(|p| p.2).fold(f64::MIN, f64::max), 5.0);
        assert_eq!(d.iter().map(|p| p.1).fold(f64::MAX, f64::min), -3.0);
        assert!(d.windows(2).all(|w| w[1].0 > w[0].0), "x increases");
        assert!(d[0].0 >= 0.0 && d[299].0 <= 0.25 * 9999.0);
    }

    #[test]
    fn bucket_edges_do_not_overflow_on_long_records() {
        // 5 000 000 samples into 1 000 buckets: b n reaches 5e9, past a 32-bit usize. Checked through the
        // 64-bit edges against the exact split of an arithmetic ramp.
        let n = 5_000_000;
        let y: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let d = min_max_decimate(0.0, 1.0, &y, 1000);
        assert_eq!(d.len(), 1000);
        assert_eq!((d[0].1, d[0].2), (0.0, 4999.0));
        assert_eq!((d[999].1, d[999].2), (4_995_000.0, 4_999_999.0));
    }

    #[test]
    fn short_records_are_kept_whole() {
        assert_eq!(min_max_decimate(1.0, 0.5, &[1.0, 2.0], 10), vec![(1.0, 1.0, 1.0), (1.5, 2.0, 2.0)]);
        assert!(min_max_decimate(0.0, 1.0, &[], 10).is_empty());
    }
}
