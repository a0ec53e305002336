//! Ensemble EMD (Wu and Huang 2009): the mean of the EMDs of many copies of the signal with white noise added.
//!
//! Trials are grouped in fixed blocks of [`BLOCK`]; each block's sum is computed independently (by a thread, or
//! by a web worker) and the blocks are added in block order, so the result is bit-identical for any number of
//! threads or workers. Trial `t`'s noise is `noise::standard_normal_into(seed, t)`.

use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use super::emd::{emd_into, Decomposition, EmdSettings, EmdWorkspace, SiftStop};
use super::noise::standard_normal_into;
use super::parallel::for_each_block_in_order;

/// Trials per block: the unit of parallel work and of the fixed summation order. With 5, the default 100 trials
/// make 20 blocks, an equal share for 1, 2, 4 or 5 workers (with 4 a trial, 25 blocks left one of two workers a
/// whole block to run alone at the end); a larger block would make progress and cancelling coarser.
pub const BLOCK: usize = 5;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EemdSettings {
    pub emd: EmdSettings,
    /// Ensemble size.
    pub trials: usize,
    /// Standard deviation of the added noise relative to the signal's (sample) standard deviation.
    pub noise: f64,
    pub seed: u64,
}

impl Default for EemdSettings {
    /// Wu and Huang's recommendation, as libeemd: 100 trials, noise 0.2 std, 10 fixed siftings.
    fn default() -> Self {
        EemdSettings { emd: EmdSettings::default(), trials: 100, noise: 0.2, seed: 0 }
    }
}

/// Progress reporting and cancellation for long runs.
#[derive(Default, Clone, Copy)]
pub struct RunControl<'a> {
    /// Called with (trials done, trials in all) after each block.
    pub progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
    /// Set to stop between blocks.
    pub cancel: Option<&'a AtomicBool>,
    /// Threads (native only); 0 uses every core.
    pub threads: usize,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EemdError {
    #[error("cancelled after {done} of {total} trials")]
    Cancelled { done: usize, total: usize },
    #[error("a signal of {n} samples is too short to decompose; at least 4 are needed")]
    TooShort { n: usize },
    #[error("sample {index} is {value}: the signal must be finite")]
    NonFinite { index: usize, value: f64 },
    #[error("{what} is {value}; expected {expected}")]
    BadSetting { what: &'static str, value: String, expected: &'static str },
}

/// Number of blocks for `trials` trials.
pub fn blocks(trials: usize) -> usize {
    trials.div_ceil(BLOCK)
}

/// Trials in block `block` of `trials` (the last block may be short).
pub fn block_trials(block: usize, trials: usize) -> usize {
    trials.saturating_sub(block * BLOCK).min(BLOCK)
}

/// Checks the signal and settings once, before any work.
pub fn check(signal: &[f64], settings: &EemdSettings) -> Result<(), EemdError> {
    if signal.len() < 4 {
        return Err(EemdError::TooShort { n: signal.len() });
    }
    if let Some((index, &value)) = signal.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(EemdError::NonFinite { index, value });
    }
    if signal.len() > crate::limits::max_decomposed_samples() {
        let (value, max) = (signal.len().to_string(), crate::limits::max_decomposed_samples());
        return Err(EemdError::BadSetting { what: "samples", value, expected: limit_text(max) });
    }
    if settings.trials == 0 || settings.trials > crate::limits::MAX_TRIALS {
        let value = settings.trials.to_string();
        return Err(EemdError::BadSetting { what: "trials", value, expected: "1 to 100 000" });
    }
    if settings.emd.modes.is_some_and(|m| m > MAX_MODES) {
        let value = format!("{:?}", settings.emd.modes.unwrap_or(0));
        return Err(EemdError::BadSetting { what: "modes", value, expected: "at most 64 rows (IMFs and residue)" });
    }
    let sifts = match settings.emd.stop {
        SiftStop::Fixed { siftings } => siftings,
        SiftStop::SNumber { s, max } => s.max(max),
        SiftStop::Cauchy { threshold, max } => {
            if !(threshold.is_finite() && threshold > 0.0) {
                let value = threshold.to_string();
                return Err(EemdError::BadSetting { what: "Cauchy threshold", value, expected: "a positive number" });
            }
            max
        }
    };
    if sifts == 0 || sifts > MAX_SIFTS {
        let value = sifts.to_string();
        return Err(EemdError::BadSetting { what: "siftings", value, expected: "1 to 10 000 per IMF" });
    }
    if let Some((index, &value)) = signal.iter().enumerate().find(|(_, v)| v.abs() > MAX_MAGNITUDE) {
        let value = format!("{value:e} at sample {index}");
        return Err(EemdError::BadSetting {
            what: "signal",
            value,
            expected: "magnitudes up to 1e100 (squares stay finite)",
        });
    }
    if !(settings.noise.is_finite() && (0.0..=10.0).contains(&settings.noise)) {
        return Err(EemdError::BadSetting {
            what: "noise",
            value: settings.noise.to_string(),
            expected: "0 to 10 times the signal's standard deviation",
        });
    }
    Ok(())
}

/// Largest magnitude of a signal value: its square and the ensemble's sums of squares stay finite.
const MAX_MAGNITUDE: f64 = 1e100;
/// Most rows (IMFs and residue) a decomposition may ask for: `floor(log2 n)` is under 30 for any record.
const MAX_MODES: usize = 64;
/// Most siftings per IMF (the Cauchy rule's usual cap is 1000).
const MAX_SIFTS: u32 = 10_000;

fn limit_text(max: usize) -> &'static str {
    if max == crate::limits::MAX_BROWSER_DECOMPOSED {
        "at most 1 000 000 samples decomposed whole in the browser (the EEMD keeps log2 N IMFs per worker); \
         longer records are cleaned section by section"
    } else {
        "at most 16 777 216 samples"
    }
}

/// Sample standard deviation (n - 1), as libeemd scales its noise.
pub fn sample_std(signal: &[f64]) -> f64 {
    let n = signal.len() as f64;
    let mean = signal.iter().sum::<f64>() / n;
    (signal.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt()
}

/// The sum over the trials of block `block` of their decompositions: `rows` vectors of `signal.len()`.
pub fn block_sum(signal: &[f64], settings: &EemdSettings, block: usize) -> Vec<Vec<f64>> {
    block_sum_with_amplitude(signal, settings, block, settings.noise * sample_std(signal))
}

/// [`block_sum`] with the added noise's standard deviation given, m (a section of a long record takes the whole
/// record's: `signal::sections`).
pub fn block_sum_with_amplitude(
    signal: &[f64],
    settings: &EemdSettings,
    block: usize,
    amplitude: f64,
) -> Vec<Vec<f64>> {
    let n = signal.len();
    let rows = settings.emd.rows(n);
    let mut sum = vec![vec![0.0; n]; rows];
    let mut trial_rows = vec![vec![0.0; n]; rows];
    let mut noisy = vec![0.0; n];
    let mut ws = EmdWorkspace::default();
    let first = block * BLOCK;
    for trial in first..(first + BLOCK).min(settings.trials) {
        if amplitude > 0.0 {
            standard_normal_into(settings.seed, trial as u64, &mut noisy);
            for (v, s) in noisy.iter_mut().zip(signal) {
                *v = s + amplitude * *v;
            }
        } else {
            noisy.copy_from_slice(signal);
        }
        emd_into(&noisy, &settings.emd, &mut trial_rows, &mut ws);
        for (acc, row) in sum.iter_mut().zip(&trial_rows) {
            for (a, v) in acc.iter_mut().zip(row) {
                *a += v;
            }
        }
    }
    sum
}

/// Adds block sums in block order and divides by the trials: the ensemble mean.
pub struct Accumulator {
    total: Vec<Vec<f64>>,
    next_block: usize,
}

impl Accumulator {
    pub fn new(rows: usize, n: usize) -> Self {
        Accumulator { total: vec![vec![0.0; n]; rows], next_block: 0 }
    }

    /// Adds the sum of block `block`, which must be the next one in order.
    pub fn add(&mut self, block: usize, sum: &[Vec<f64>]) {
        assert_eq!(block, self.next_block, "blocks must be added in order");
        for (acc, row) in self.total.iter_mut().zip(sum) {
            for (a, v) in acc.iter_mut().zip(row) {
                *a += v;
            }
        }
        self.next_block += 1;
    }

    pub fn finish(mut self, trials: usize) -> Decomposition {
        let scale = 1.0 / trials as f64;
        for row in &mut self.total {
            for v in row.iter_mut() {
                *v *= scale;
            }
        }
        let residue = self.total.pop().expect("at least one row");
        Decomposition { imfs: self.total, residue }
    }
}

/// EEMD of `signal`. Bit-identical for any `control.threads`.
pub fn eemd(signal: &[f64], settings: &EemdSettings, control: &RunControl) -> Result<Decomposition, EemdError> {
    eemd_with_amplitude(signal, settings, settings.noise * sample_std(signal), control)
}

/// [`eemd`] with the added noise's standard deviation given, m.
pub fn eemd_with_amplitude(
    signal: &[f64],
    settings: &EemdSettings,
    amplitude: f64,
    control: &RunControl,
) -> Result<Decomposition, EemdError> {
    check(signal, settings)?;
    if !(amplitude.is_finite() && amplitude >= 0.0) {
        let value = amplitude.to_string();
        return Err(EemdError::BadSetting {
            what: "noise amplitude",
            value,
            expected: "a finite length, m, 0 or more",
        });
    }
    let total_blocks = blocks(settings.trials);
    let mut acc = Accumulator::new(settings.emd.rows(signal.len()), signal.len());
    for_each_block_in_order(
        total_blocks,
        control,
        |b| block_sum_with_amplitude(signal, settings, b, amplitude),
        |b, sum| {
            acc.add(b, &sum);
            if let Some(progress) = control.progress {
                progress(((b + 1) * BLOCK).min(settings.trials), settings.trials);
            }
        },
    )
    .map_err(|done| EemdError::Cancelled { done: done * BLOCK, total: settings.trials })?;
    Ok(acc.finish(settings.trials))
}
