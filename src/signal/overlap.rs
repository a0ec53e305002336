//! Overlaps: where two tension sections meet, the measured wire rises by hundreds of mm over one or two spans
//! while the pantograph runs on the other wire. They are found as long stretches well above a running median
//! and cut out, so the rest describes only the dropper points (the paper's Fig. 6 b).

use serde::{Deserialize, Serialize};

use super::median::{half_window, running_median};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct OverlapSettings {
    /// Rise above the running median that marks an overlap, m.
    pub min_rise_m: f64,
    /// Window of the running median, m; much longer than an overlap so that the overlap cannot move it.
    pub baseline_window_m: f64,
    /// Stretches above `min_rise_m` shorter than this are not overlaps (spikes), m.
    pub min_length_m: f64,
    /// An overlap extends to where the rise falls below this fraction of `min_rise_m`.
    pub edge_fraction: f64,
    /// Extra length cut on both sides, m.
    pub margin_m: f64,
}

impl Default for OverlapSettings {
    fn default() -> Self {
        OverlapSettings {
            // The CWI itself stays within a few tens of mm; overlaps lift the wire by 200-500 mm.
            min_rise_m: 0.1,
            baseline_window_m: 300.0,
            min_length_m: 10.0,
            edge_fraction: 0.2,
            margin_m: 5.0,
        }
    }
}

/// One overlap, in sample indices and chainage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Overlap {
    /// First and one-past-last sample cut.
    pub start: usize,
    pub end: usize,
    pub start_m: f64,
    pub end_m: f64,
    /// Largest rise above the running median, m, and where it is.
    pub rise_m: f64,
    pub peak_m: f64,
}

/// Overlaps of `signal` (sampled every `dx_m` from chainage `x0_m`), in increasing order, not overlapping.
pub fn find_overlaps(x0_m: f64, dx_m: f64, signal: &[f64], settings: &OverlapSettings) -> Vec<Overlap> {
    let n = signal.len();
    if n == 0 {
        return Vec::new();
    }
    // Exact every tenth of the window: the baseline only has to follow wavelengths far longer than that.
    let half = half_window(settings.baseline_window_m, dx_m);
    let baseline = running_median(signal, half, half / 5);
    let rise: Vec<f64> = signal.iter().zip(&baseline).map(|(s, b)| s - b).collect();
    let samples = |m: f64| (m / dx_m).round().max(0.0) as usize;
    let (min_len, margin) = (samples(settings.min_length_m).max(1), samples(settings.margin_m));
    let edge = settings.edge_fraction * settings.min_rise_m;
    let mut out: Vec<Overlap> = Vec::new();
    let mut i = 0;
    while i < n {
        if rise[i] <= settings.min_rise_m {
            i += 1;
            continue;
        }
        let mut end = i;
        while end < n && rise[end] > settings.min_rise_m {
            end += 1;
        }
        let core = (i, end);
        i = end;
        if core.1 - core.0 < min_len {
            continue;
        }
        let (mut a, mut b) = core;
        while a > 0 && rise[a - 1] > edge {
            a -= 1;
        }
        while b < n && rise[b] > edge {
            b += 1;
        }
        let (a, b) = (a.saturating_sub(margin), (b + margin).min(n));
        let peak = (a..b).max_by(|&p, &q| rise[p].total_cmp(&rise[q])).unwrap_or(a);
        let overlap = Overlap {
            start: a,
            end: b,
            start_m: x0_m + a as f64 * dx_m,
            end_m: x0_m + b as f64 * dx_m,
            rise_m: rise[peak],
            peak_m: x0_m + peak as f64 * dx_m,
        };
        match out.last_mut() {
            Some(last) if overlap.start <= last.end => {
                last.end = last.end.max(overlap.end);
                last.end_m = x0_m + last.end as f64 * dx_m;
                if overlap.rise_m > last.rise_m {
                    last.rise_m = overlap.rise_m;
                    last.peak_m = overlap.peak_m;
                }
            }
            _ => out.push(overlap),
        }
        i = i.max(b);
    }
    out
}

/// The samples between overlaps: `(start, end)` ranges in order, each at least two samples long.
pub fn clean_segments(n: usize, overlaps: &[Overlap]) -> Vec<(usize, usize)> {
    let mut segments = Vec::new();
    let mut start = 0;
    for o in overlaps {
        if o.start > start + 1 {
            segments.push((start, o.start));
        }
        start = start.max(o.end);
    }
    if n > start + 1 {
        segments.push((start, n));
    }
    segments
}

/// `signal` with the overlaps cut out and the clean segments joined end to end.
pub fn without_overlaps(signal: &[f64], overlaps: &[Overlap]) -> Vec<f64> {
    clean_segments(signal.len(), overlaps).into_iter().flat_map(|(a, b)| signal[a..b].iter().copied()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_raised_stretch_is_found_and_spikes_are_not() {
        let dx = 0.25;
        let mut s: Vec<f64> = (0..8000).map(|i| 0.005 * (i as f64 * 0.03).sin()).collect();
        // A 0.4 m triangular rise over 60 m centred at 1000 m, and two single-sample spikes.
        for (i, v) in s.iter_mut().enumerate() {
            let x = i as f64 * dx;
            let d = (x - 1000.0).abs();
            if d < 30.0 {
                *v += 0.4 * (1.0 - d / 30.0);
            }
        }
        s[400] += 0.3;
        s[6000] -= 0.3;
        let o = find_overlaps(0.0, dx, &s, &OverlapSettings::default());
        assert_eq!(o.len(), 1, "{o:?}");
        assert!((o[0].peak_m - 1000.0).abs() < 1.0);
        assert!((o[0].rise_m - 0.4).abs() < 0.02);
        assert!(o[0].start_m < 976.0 && o[0].end_m > 1024.0, "{:?}", o[0]);
        assert!(o[0].start_m > 960.0 && o[0].end_m < 1040.0, "{:?}", o[0]);
        let segments = clean_segments(s.len(), &o);
        assert_eq!(segments, vec![(0, o[0].start), (o[0].end, 8000)]);
        assert_eq!(without_overlaps(&s, &o).len(), 8000 - (o[0].end - o[0].start));
    }
}
