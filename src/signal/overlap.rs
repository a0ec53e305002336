//! Overlaps: where two tension sections meet, the measured wire rises by hundreds of mm over one or two spans
//! while the pantograph runs on the other wire. They are found as long stretches well above a running median
//! and cut out, so the rest describes only the dropper points (the paper's Fig. 6 b). When the record carries
//! the second wire's height (an export with a `... 2 [mm]` column), the overlaps are where that wire is in
//! reach: known for certain, not inferred from the rise ([`record_overlaps`]).

use serde::{Deserialize, Serialize};

use super::median::{half_window, running_median};
use crate::io::{ChannelRole, Record};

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
    /// Largest rise above the running median, m, and where it is (with a second wire's column: the largest
    /// height difference between the two wires).
    pub rise_m: f64,
    pub peak_m: f64,
    /// Found from the second wire's column (the measurement saw both wires), not from the rise.
    #[serde(default)]
    pub from_second_wire: bool,
}

/// The overlaps of `signal` (the record's CWI or a cleaned version of it, on the record's grid): from the
/// record's second-wire column when it has one, else from the rise ([`find_overlaps`]).
pub fn record_overlaps(record: &Record, signal: &[f64], settings: &OverlapSettings) -> Vec<Overlap> {
    match record.channel(ChannelRole::SecondWire) {
        Some(second) if second.values.len() == signal.len() => {
            overlaps_from_second_wire(record.x0_m, record.dx_m, signal, &second.values, settings)
        }
        _ => find_overlaps(record.x0_m, record.dx_m, signal, settings),
    }
}

/// Holes in the second wire's values up to this length are bridged (the wire lost for a few samples), m.
const SECOND_WIRE_BRIDGE_M: f64 = 2.0;

/// Stretches where `second` (the second wire's CWI, NaN where out of reach) holds values, holes up to
/// [`SECOND_WIRE_BRIDGE_M`] bridged, each widened by the settings' margin and merged where they touch.
pub fn overlaps_from_second_wire(
    x0_m: f64,
    dx_m: f64,
    signal: &[f64],
    second: &[f64],
    settings: &OverlapSettings,
) -> Vec<Overlap> {
    let n = signal.len().min(second.len());
    let samples = |m: f64| (m / dx_m).round().max(0.0) as usize;
    let (bridge, margin) = (samples(SECOND_WIRE_BRIDGE_M), samples(settings.margin_m));
    let diff = |k: usize| if second[k].is_nan() { f64::NEG_INFINITY } else { (second[k] - signal[k]).abs() };
    let mut out: Vec<Overlap> = Vec::new();
    let mut i = 0;
    while i < n {
        if second[i].is_nan() {
            i += 1;
            continue;
        }
        let start = i;
        let mut end = i + 1;
        let mut j = end;
        while j < n && j - end <= bridge {
            if !second[j].is_nan() {
                end = j + 1;
            }
            j += 1;
        }
        i = end;
        let (a, b) = (start.saturating_sub(margin), (end + margin).min(n));
        let peak = (start..end).max_by(|&p, &q| diff(p).total_cmp(&diff(q))).unwrap_or(start);
        let overlap = Overlap {
            start: a,
            end: b,
            start_m: x0_m + a as f64 * dx_m,
            end_m: x0_m + b as f64 * dx_m,
            rise_m: diff(peak),
            peak_m: x0_m + peak as f64 * dx_m,
            from_second_wire: true,
        };
        match out.last_mut() {
            Some(last) if overlap.start <= last.end => {
                last.end = overlap.end;
                last.end_m = overlap.end_m;
                if overlap.rise_m > last.rise_m {
                    last.rise_m = overlap.rise_m;
                    last.peak_m = overlap.peak_m;
                }
            }
            _ => out.push(overlap),
        }
    }
    out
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
            from_second_wire: false,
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

/// The samples between the cut-out stretches (overlaps and unmeasured gaps, sample ranges sorted by start):
/// `(start, end)` ranges in order, each at least two samples long.
pub fn clean_segments(n: usize, cuts: &[std::ops::Range<usize>]) -> Vec<(usize, usize)> {
    let mut segments = Vec::new();
    let mut start = 0;
    for o in cuts {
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

/// `signal`'s clean segments ([`clean_segments`]) joined end to end.
pub fn spliced(signal: &[f64], segments: &[(usize, usize)]) -> Vec<f64> {
    segments.iter().flat_map(|&(a, b)| signal[a..b].iter().copied()).collect()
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
        let cut: Vec<std::ops::Range<usize>> = o.iter().map(|o| o.start..o.end).collect();
        let segments = clean_segments(s.len(), &cut);
        assert_eq!(segments, vec![(0, o[0].start), (o[0].end, 8000)]);
        assert_eq!(spliced(&s, &segments).len(), 8000 - (o[0].end - o[0].start));
        // Cuts that overlap or touch leave no segment between them.
        assert_eq!(clean_segments(100, &[10..30, 20..40, 40..50]), vec![(0, 10), (50, 100)]);
    }

    #[test]
    fn a_second_wire_marks_its_overlap_with_short_holes_bridged() {
        let dx = 0.25;
        let s = vec![0.0; 4000];
        let mut second = vec![f64::NAN; 4000];
        for (i, v) in second.iter_mut().enumerate().take(1400).skip(1200) {
            *v = 0.3 + i as f64 * 1e-4;
        }
        second[1300] = f64::NAN; // lost for one sample
        second[3000] = 0.2; // a lone reading far away: an overlap of its own
        let o = overlaps_from_second_wire(100.0, dx, &s, &second, &OverlapSettings::default());
        assert_eq!(o.len(), 2, "{o:?}");
        assert_eq!((o[0].start, o[0].end), (1200 - 20, 1400 + 20));
        assert!(o[0].from_second_wire && (o[0].start_m - (100.0 + 1180.0 * dx)).abs() < 1e-9);
        assert!((o[0].rise_m - (0.3 + 1399e-4)).abs() < 1e-12);
    }
}
