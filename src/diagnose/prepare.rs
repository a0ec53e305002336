//! The record as the diagnosis reads it: despiked (spikes belong to the sensor), overlaps cut out (another
//! wire is in contact there) with a generous margin, unmeasured gaps left out, split into tension sections at
//! the overlaps, and its noise level.

use crate::io::Record;
use crate::signal::overlap::{record_overlaps, Overlap, OverlapSettings};
use crate::signal::spikes::{despike, SpikeSettings};

use super::noise::noise_level;

/// The prepared record.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub x0: f64,
    pub dx: f64,
    /// Despiked CWI, m.
    pub z: Vec<f64>,
    /// False inside overlaps and unmeasured gaps (and, once the layout is found, inside its odd spans).
    pub valid: Vec<bool>,
    pub spikes: Vec<usize>,
    pub overlaps: Vec<Overlap>,
    /// Gaps the import filled but marked unmeasured (`valid` false inside), chainage m, and their samples.
    pub unmeasured_m: Vec<(f64, f64)>,
    pub unmeasured: Vec<std::ops::Range<usize>>,
    /// Sample ranges of the tension sections (between overlaps).
    pub sections: Vec<std::ops::Range<usize>>,
    /// Sensor noise, m: white noise with the record's noise power per metre.
    pub noise_m: f64,
    /// The noise as the import measured it on the samples as read, for a resampled record (`noise_m` then).
    pub resampled_noise_m: Option<f64>,
}

impl Prepared {
    /// The tension sections cut at the unmeasured gaps: the stretches whose every held point was measured.
    pub fn measured_stretches(&self) -> Vec<std::ops::Range<usize>> {
        let mut out = Vec::new();
        for s in &self.sections {
            let mut start = s.start;
            for g in self.unmeasured.iter().filter(|g| g.start < s.end && g.end > s.start) {
                if g.start > start {
                    out.push(start..g.start);
                }
                start = start.max(g.end);
            }
            if s.end > start {
                out.push(start..s.end);
            }
        }
        out
    }
}

/// Extra length cut either side of an overlap, m.
pub const OVERLAP_MARGIN_M: f64 = 15.0;

pub fn prepare(record: &Record) -> Prepared {
    let (z, spikes) = despike(&record.cwi_m, record.dx_m, &SpikeSettings::default());
    let overlaps = record_overlaps(record, &z, &OverlapSettings::default());
    let n = z.len();
    let mut valid = vec![true; n];
    // An overlap's wire leaves contact gently: the cut is widened by 15 m either side, past where the rise
    // is still a few millimetres.
    let widen = (OVERLAP_MARGIN_M / record.dx_m).round() as usize;
    let overlaps: Vec<Overlap> = overlaps
        .into_iter()
        .map(|o| {
            let (start, end) = (o.start.saturating_sub(widen), (o.end + widen).min(n));
            Overlap { start, end, start_m: record.x_m(start), end_m: record.x_m(end.min(n.saturating_sub(1))), ..o }
        })
        .collect();
    for o in &overlaps {
        valid[o.start.min(n)..o.end.min(n)].iter_mut().for_each(|v| *v = false);
    }
    // An unmeasured gap's grid samples are the import's straight line: a dropper point may lie in it.
    let unmeasured = record.unmeasured_samples();
    for r in &unmeasured {
        valid[r.clone()].iter_mut().for_each(|v| *v = false);
    }
    let unmeasured_m: Vec<(f64, f64)> =
        record.report.gaps.iter().filter(|g| g.unmeasured).map(|g| (g.from_m, g.to_m)).collect();
    // Interpolation onto the grid spreads a spike over the grid samples beside it (each may carry up to half
    // of it, under the despiking threshold): where the record was resampled they are left out.
    if record.report.resampled {
        for &i in &spikes {
            for j in [i.wrapping_sub(1), i + 1] {
                if j < n && spikes.binary_search(&j).is_err() {
                    valid[j] = false;
                }
            }
        }
    }
    let mut sections = Vec::new();
    let mut start = 0;
    for o in &overlaps {
        if o.start > start {
            sections.push(start..o.start);
        }
        start = start.max(o.end);
    }
    if start < n {
        sections.push(start..n);
    }
    // A resampled record's own second differences read its noise low (interpolation averages neighbours);
    // the import measured it on the samples as read.
    let noise_m = record.report.resampled_noise_m.or_else(|| noise_level(&z, &valid)).unwrap_or(0.0);
    let resampled_noise_m = record.report.resampled_noise_m;
    Prepared {
        x0: record.x0_m,
        dx: record.dx_m,
        z,
        valid,
        spikes,
        overlaps,
        unmeasured_m,
        unmeasured,
        sections,
        noise_m,
        resampled_noise_m,
    }
}
