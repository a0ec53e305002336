//! Every limit a run depends on, with its reason, checked once where a request is built (the CLI's options, the
//! dashboard's forms, a worker's request), so that no value a user can type or send reaches an overflow, an
//! allocation the machine cannot make, or a result the model cannot stand behind.
//!
//! `docs/validation.md` ("Limits") lists them with the same reasons.

use serde::{Deserialize, Serialize};

/// A value outside the range a run can take: what it is, the value as given, the range and why.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, thiserror::Error)]
#[error("{quantity}: {value} is outside {range} ({reason})")]
pub struct OutOfRange {
    pub quantity: String,
    pub value: String,
    pub range: String,
    pub reason: String,
}

/// An inclusive range of a quantity with its unit and the reason for its ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    pub quantity: &'static str,
    pub unit: &'static str,
    pub min: f64,
    pub max: f64,
    pub reason: &'static str,
}

impl Limit {
    /// `value` if it is a finite number within the range, else why not.
    pub fn check(&self, value: f64) -> Result<f64, OutOfRange> {
        if value.is_finite() && value >= self.min && value <= self.max {
            Ok(value)
        } else {
            Err(self.out_of_range(value))
        }
    }

    pub fn out_of_range(&self, value: f64) -> OutOfRange {
        let unit = if self.unit.is_empty() { String::new() } else { format!(" {}", self.unit) };
        OutOfRange {
            quantity: self.quantity.to_owned(),
            value: format!("{}{unit}", number(value)),
            range: format!("{} to {}{unit}", number(self.min), number(self.max)),
            reason: self.reason.to_owned(),
        }
    }
}

/// A number as a person reads it: as typed for ordinary magnitudes, in exponent form for the very small and
/// very large (`1e-300`, not three hundred zeros).
pub fn number(value: f64) -> String {
    let a = value.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e9).contains(&a) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// Train speed of a dynamics run, km/h.
pub const SPEED_KMH: Limit = Limit {
    quantity: "speed",
    unit: "km/h",
    min: 10.0,
    max: 500.0,
    reason: "below 10 km/h a run takes over a million time steps for a quasi-static answer; \
             above 500 km/h no line or pantograph preset has data",
};

/// Most time steps in one run: the histories (time, position, force, filtered force, head) take 40 bytes a
/// step, 80 MB at this count, within a browser worker's memory.
pub const MAX_STEPS: usize = 2_000_000;

/// Time step of the integration, s.
pub const TIME_STEP_S: Limit = Limit {
    quantity: "time step",
    unit: "s",
    min: 1e-5,
    max: 5e-3,
    reason: "the 20 Hz analysis needs steps well under 25 ms and the contact 5 ms or less; under 10 us the \
             step count outgrows memory",
};

/// Penalty contact stiffness, N/m.
pub const CONTACT_STIFFNESS: Limit = Limit {
    quantity: "contact stiffness",
    unit: "N/m",
    min: 1e3,
    max: 1e8,
    reason: "EN 50318 uses 50 000 N/m; outside these the contact is either no contact or too stiff for the step",
};

/// A constant uplift given instead of the pantograph's own, N.
pub const UPLIFT_N: Limit = Limit {
    quantity: "uplift",
    unit: "N",
    min: 0.0,
    max: 1000.0,
    reason: "static uplifts are 50-300 N; the contact model stays in contact well under 1 kN",
};

/// Largest element length of the dynamics mesh, m.
pub const ELEMENT_LENGTH_M: Limit = Limit {
    quantity: "element length",
    unit: "m",
    min: 0.05,
    max: 10.0,
    reason: "1 m is converged; under 5 cm the mesh of a long line outgrows memory, over 10 m it misses droppers",
};

/// Most mesh stations of a catenary (both wires are meshed on them): 4 unknowns a station, and the banded
/// matrices of this many stay under 100 MB.
pub const MAX_STATIONS: usize = 100_000;

/// Most spans of a catenary design.
pub const MAX_SPANS: usize = 1_000;

/// Irregular samples per speed in a campaign.
pub const MAX_SAMPLES: usize = 100_000;

/// Most speeds in one campaign.
pub const MAX_SPEEDS: usize = 50;

/// Length of a generated irregularity history, m.
pub const HISTORY_LENGTH_M: Limit = Limit {
    quantity: "history length",
    unit: "m",
    min: 1.0,
    max: 2_000_000.0,
    reason: "up to 2000 km, longer than any line section",
};

/// Sampling interval of a generated history or of a resampled record, m.
pub const SAMPLING_M: Limit = Limit {
    quantity: "sampling interval",
    unit: "m",
    min: 0.001,
    max: 100.0,
    reason: "inspection cars sample every 0.1-1 m; a millimetre is finer than any height gauge",
};

/// Most samples in one history or record: 8 bytes a sample and a few copies through the stages.
pub const MAX_HISTORY_SAMPLES: usize = 1 << 24;

/// Most histories one `cwi generate` writes.
pub const MAX_HISTORIES: u64 = 100_000;

/// Most samples of a record the browser takes: 2^23, 419 km at 0.05 m. The page holds the file's text while it
/// is read, the record, its cleaning, the envelope and the saved session's JSON: its WebAssembly memory rose to
/// 786-853 MB for the 5 million samples of the long-record spec (under 171 bytes a sample at the high-water
/// mark), so about 1.4 GB at this count, inside a wasm32 page's 4 GB; the decomposition's memory is bounded apart (a record over [`MAX_BROWSER_DECOMPOSED`] is
/// cleaned section by section, `signal::sections`). The CLI takes [`MAX_HISTORY_SAMPLES`].
pub const MAX_BROWSER_SAMPLES: usize = 1 << 23;

/// Most samples the browser decomposes in one piece: the EEMD keeps `floor(log2 N)` IMFs of the signal for
/// each worker's block of trials (8 N log2 N bytes, 160 MB at a million samples). Longer records are cleaned
/// in sections of 2^18 samples, at most about 120 MB a worker (82 MB at 0.05 m).
pub const MAX_BROWSER_DECOMPOSED: usize = 1_000_000;

/// Largest file the browser reads: 48 bytes a row for [`MAX_BROWSER_SAMPLES`] rows (an inspection export's
/// rows are 15-40 bytes). Checked before the file is read, so that an oversized file is refused at once.
pub const MAX_BROWSER_FILE_BYTES: f64 = 48.0 * MAX_BROWSER_SAMPLES as f64;

/// Most samples of a record on this build.
pub const fn max_record_samples() -> usize {
    if cfg!(target_arch = "wasm32") {
        MAX_BROWSER_SAMPLES
    } else {
        MAX_HISTORY_SAMPLES
    }
}

/// Most samples this build decomposes in one piece.
pub const fn max_decomposed_samples() -> usize {
    if cfg!(target_arch = "wasm32") {
        MAX_BROWSER_DECOMPOSED
    } else {
        MAX_HISTORY_SAMPLES
    }
}

/// EEMD ensemble size.
pub const MAX_TRIALS: usize = 100_000;

/// Seeds `first, first + 1, ..., first + count - 1` for `count` samples, or why they do not fit in a `u64`.
pub fn check_seeds(first: u64, count: u64) -> Result<(), OutOfRange> {
    match first.checked_add(count.saturating_sub(1)) {
        Some(_) => Ok(()),
        None => Err(OutOfRange {
            quantity: "seed".to_owned(),
            value: first.to_string(),
            range: format!("0 to {} for {count} samples", u64::MAX - (count - 1)),
            reason: "sample k uses seed + k, which must stay a 64-bit whole number".to_owned(),
        }),
    }
}

/// A count that must lie in `1..=max`.
pub fn check_count(quantity: &str, value: u64, max: u64, reason: &str) -> Result<(), OutOfRange> {
    if (1..=max).contains(&value) {
        Ok(())
    } else {
        Err(OutOfRange {
            quantity: quantity.to_owned(),
            value: value.to_string(),
            range: format!("1 to {max}"),
            reason: reason.to_owned(),
        })
    }
}

/// The number of samples `length_m / dx_m + 1` a grid needs, or why it is too many for this build.
pub fn check_grid(quantity: &str, length_m: f64, dx_m: f64, max: usize) -> Result<usize, OutOfRange> {
    let count = (length_m / dx_m).floor() + 1.0;
    if count.is_finite() && count >= 1.0 && count <= max as f64 {
        Ok(count as usize)
    } else {
        Err(OutOfRange {
            quantity: quantity.to_owned(),
            value: format!("{} samples ({} m every {} m)", number(count), number(length_m), number(dx_m)),
            range: format!("1 to {max} samples"),
            reason: "the largest grid this build holds in memory; take a coarser interval or a shorter stretch"
                .to_owned(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_outside_its_range_is_named_with_the_range_and_reason() {
        assert_eq!(SPEED_KMH.check(300.0), Ok(300.0));
        let e = SPEED_KMH.check(1e-9).unwrap_err();
        assert_eq!(e.to_string().split(" (").next().unwrap(), "speed: 1e-9 km/h is outside 10 to 500 km/h");
        assert_eq!(number(1e-300), "1e-300");
        assert_eq!(number(0.00001), "1e-5");
        assert_eq!(number(2_000_000.0), "2000000");
        assert!(SPEED_KMH.check(f64::NAN).is_err() && SPEED_KMH.check(f64::INFINITY).is_err());
    }

    #[test]
    fn seeds_that_would_overflow_are_refused_with_the_largest_first_seed() {
        assert!(check_seeds(u64::MAX, 1).is_ok());
        assert!(check_seeds(u64::MAX - 1, 2).is_ok());
        let e = check_seeds(u64::MAX, 2).unwrap_err();
        assert!(e.range.contains("18446744073709551614 for 2 samples"), "{e}");
        assert!(check_seeds(0, 0).is_ok());
    }

    #[test]
    fn a_grid_too_fine_for_memory_is_refused_before_it_is_allocated() {
        assert_eq!(check_grid("history", 100.0, 0.25, 1000), Ok(401));
        assert!(check_grid("history", 1e12, 0.25, MAX_HISTORY_SAMPLES).is_err());
        assert!(check_grid("history", 100.0, 0.0, MAX_HISTORY_SAMPLES).is_err());
        assert!(check_grid("history", f64::NAN, 0.25, MAX_HISTORY_SAMPLES).is_err());
    }
}
