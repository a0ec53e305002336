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
    (0..buckets)
        .map(|b| {
            let (start, end) = (b * n / buckets, ((b + 1) * n / buckets).max(b * n / buckets + 1));
            let slice = &y[start..end];
            let lo = slice.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = slice.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (x0 + 0.5 * (start + end - 1) as f64 * dx, lo, hi)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::min_max_decimate;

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
    fn short_records_are_kept_whole() {
        assert_eq!(min_max_decimate(1.0, 0.5, &[1.0, 2.0], 10), vec![(1.0, 1.0, 1.0), (1.5, 2.0, 2.0)]);
        assert!(min_max_decimate(0.0, 1.0, &[], 10).is_empty());
    }
}
