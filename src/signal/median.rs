//! Running medians: the robust local level that spikes and overlaps are measured against.

/// Median of `signal[i - half ..= i + half]` (clipped at the ends; the upper middle of an even count),
/// computed exactly every `step` samples and at the last one, linearly interpolated in between. `step = 1`
/// is exact everywhere.
pub fn running_median(signal: &[f64], half: usize, step: usize) -> Vec<f64> {
    let n = signal.len();
    if n == 0 {
        return Vec::new();
    }
    let mut centres: Vec<usize> = (0..n).step_by(step.max(1)).collect();
    if centres.last() != Some(&(n - 1)) {
        centres.push(n - 1);
    }
    let mut buffer = Vec::with_capacity(2 * half + 1);
    let medians: Vec<f64> = centres
        .iter()
        .map(|&c| {
            buffer.clear();
            buffer.extend_from_slice(&signal[c.saturating_sub(half)..(c + half + 1).min(n)]);
            let mid = buffer.len() / 2;
            *buffer.select_nth_unstable_by(mid, f64::total_cmp).1
        })
        .collect();
    let mut out = vec![0.0; n];
    for w in 0..centres.len() - 1 {
        let (a, b) = (centres[w], centres[w + 1]);
        for (i, o) in out.iter_mut().enumerate().take(b).skip(a) {
            let t = (i - a) as f64 / (b - a) as f64;
            *o = medians[w] + t * (medians[w + 1] - medians[w]);
        }
    }
    out[n - 1] = medians[medians.len() - 1];
    out
}

/// Half-window in samples for a window of `window_m` at `dx_m` (at least one sample).
pub fn half_window(window_m: f64, dx_m: f64) -> usize {
    ((0.5 * window_m / dx_m).round() as usize).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_one_is_the_exact_running_median_and_longer_steps_interpolate_it() {
        let s: Vec<f64> = (0..200).map(|i| ((i * 37) % 11) as f64 + 0.01 * i as f64).collect();
        let exact = running_median(&s, 4, 1);
        for (i, m) in exact.iter().enumerate() {
            let mut w = s[i.saturating_sub(4)..(i + 5).min(200)].to_vec();
            w.sort_by(f64::total_cmp);
            assert_eq!(*m, w[w.len() / 2], "sample {i}");
        }
        let coarse = running_median(&s, 4, 10);
        for i in (0..200).step_by(10).chain([199]) {
            assert_eq!(coarse[i], exact[i]);
        }
        assert!(running_median(&[], 3, 2).is_empty());
        assert_eq!(running_median(&[5.0], 3, 2), vec![5.0]);
    }

    #[test]
    fn a_short_excursion_does_not_move_a_long_median() {
        let mut s = vec![1.0; 2000];
        for v in &mut s[900..1000] {
            *v = 5.0;
        }
        let m = running_median(&s, half_window(300.0, 0.25), half_window(300.0, 0.25) / 5);
        assert!(m.iter().all(|&v| v == 1.0));
    }
}
