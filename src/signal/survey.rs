//! A first look at an imported record, before any decomposition: where the spikes and overlaps are.
//! Cheap (running medians only), so import reports can include it.

use serde::{Deserialize, Serialize};

use super::overlap::{record_overlaps, Overlap, OverlapSettings};
use super::spikes::{despike, SpikeSettings};
use crate::io::Record;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spike {
    pub index: usize,
    pub chainage_m: f64,
    /// Deviation from the running median, m.
    pub jump_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Survey {
    pub spikes: Vec<Spike>,
    /// Overlaps of the despiked record.
    pub overlaps: Vec<Overlap>,
}

pub fn survey(record: &Record, spikes: &SpikeSettings, overlaps: &OverlapSettings) -> Survey {
    let (clean, at) = despike(&record.cwi_m, record.dx_m, spikes);
    Survey {
        spikes: at
            .iter()
            .map(|&i| Spike { index: i, chainage_m: record.x_m(i), jump_m: record.cwi_m[i] - clean[i] })
            .collect(),
        overlaps: record_overlaps(record, &clean, overlaps),
    }
}
