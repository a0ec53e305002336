//! EEMD split over workers: one job per fixed block of trials, block sums arriving in any order, added in block
//! order, so the ensemble mean is bit-identical to `signal::eemd::eemd` for any number of workers.

use std::collections::BTreeMap;

use crate::signal::eemd::{block_trials, blocks, Accumulator, EemdSettings};
use crate::signal::emd::Decomposition;

/// Block sums received so far, and the ordered sum of those that can be added.
pub struct EnsembleAssembly {
    settings: EemdSettings,
    rows: usize,
    n: usize,
    total_blocks: usize,
    accumulator: Option<Accumulator>,
    next: usize,
    waiting: BTreeMap<usize, Vec<f64>>,
}

impl EnsembleAssembly {
    pub fn new(settings: &EemdSettings, n: usize) -> Self {
        let rows = settings.emd.rows(n);
        EnsembleAssembly {
            settings: *settings,
            rows,
            n,
            total_blocks: blocks(settings.trials),
            accumulator: Some(Accumulator::new(rows, n)),
            next: 0,
            waiting: BTreeMap::new(),
        }
    }

    /// The blocks to run, one job each.
    pub fn blocks(&self) -> std::ops::Range<usize> {
        0..self.total_blocks
    }

    /// Takes block `block`'s sum, `rows * n` values row after row (as a worker sends it).
    pub fn add(&mut self, block: usize, flat: Vec<f64>) -> Result<(), String> {
        if flat.len() != self.rows * self.n || block >= self.total_blocks {
            return Err(format!(
                "block {block}: {} values, expected {} rows of {} for one of {} blocks",
                flat.len(),
                self.rows,
                self.n,
                self.total_blocks
            ));
        }
        self.waiting.insert(block, flat);
        let acc = self.accumulator.as_mut().expect("not finished");
        while let Some(flat) = self.waiting.remove(&self.next) {
            let rows: Vec<Vec<f64>> = flat.chunks_exact(self.n).map(<[f64]>::to_vec).collect();
            acc.add(self.next, &rows);
            self.next += 1;
        }
        Ok(())
    }

    /// Trials whose blocks have arrived, and the total.
    pub fn progress(&self) -> (usize, usize) {
        let trials = self.settings.trials;
        let added: usize = (0..self.next).map(|b| block_trials(b, trials)).sum();
        let waiting: usize = self.waiting.keys().map(|&b| block_trials(b, trials)).sum();
        (added + waiting, trials)
    }

    pub fn complete(&self) -> bool {
        self.next == self.total_blocks
    }

    /// The ensemble mean, once every block has been added.
    pub fn finish(&mut self) -> Option<Decomposition> {
        if !self.complete() {
            return None;
        }
        self.accumulator.take().map(|acc| acc.finish(self.settings.trials))
    }
}

/// A block sum flattened row after row, as it travels from a worker.
pub fn flatten(sum: &[Vec<f64>]) -> Vec<f64> {
    sum.iter().flat_map(|row| row.iter().copied()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::eemd::{block_sum, eemd, RunControl};
    use crate::workload::cwi_like;

    #[test]
    fn blocks_in_any_order_give_the_cli_ensemble_bit_for_bit() {
        let signal = cwi_like(1500);
        let settings = EemdSettings { trials: 23, ..EemdSettings::default() };
        let reference = eemd(&signal, &settings, &RunControl::default()).unwrap();
        let mut assembly = EnsembleAssembly::new(&settings, signal.len());
        // Blocks of 5, 5, 5, 5 and 3 trials; the short one arrives third.
        let order: Vec<usize> = vec![3, 0, 4, 2, 1];
        let done_after = [5, 10, 13, 18, 23];
        assert_eq!(assembly.blocks().len(), order.len());
        for (&b, &done) in order.iter().zip(&done_after) {
            assert!(assembly.finish().is_none());
            assembly.add(b, flatten(&block_sum(&signal, &settings, b))).unwrap();
            assert_eq!(assembly.progress(), (done, 23));
        }
        assert_eq!(assembly.finish().unwrap(), reference);
        let mut other = EnsembleAssembly::new(&settings, signal.len());
        assert!(other.add(0, vec![0.0; 3]).unwrap_err().contains("expected"));
    }
}
