//! Seeded white Gaussian noise: trial `t` of seed `s` is the same sequence on every machine, thread and worker.
//!
//! ChaCha8 with the seed as key and the trial as stream gives independent sequences per trial; Box-Muller with
//! `libm`'s log, sqrt and sin/cos makes the values bit-identical natively and in WebAssembly.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Fills `out` with standard normal values for `(seed, stream)`.
pub fn standard_normal_into(seed: u64, stream: u64, out: &mut [f64]) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    let mut chunks = out.chunks_exact_mut(2);
    for pair in &mut chunks {
        let (a, b) = box_muller(&mut rng);
        pair[0] = a;
        pair[1] = b;
    }
    if let [last] = chunks.into_remainder() {
        *last = box_muller(&mut rng).0;
    }
}

/// A uniform value in (0, 1], with 53 random bits.
fn unit_open_closed(rng: &mut ChaCha8Rng) -> f64 {
    ((rng.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
}

fn box_muller(rng: &mut ChaCha8Rng) -> (f64, f64) {
    let u1 = unit_open_closed(rng);
    let u2 = unit_open_closed(rng);
    let r = libm::sqrt(-2.0 * libm::log(u1));
    let (s, c) = libm::sincos(2.0 * std::f64::consts::PI * u2);
    (r * c, r * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_are_those_of_a_standard_normal() {
        let mut v = vec![0.0; 200_001];
        standard_normal_into(42, 7, &mut v);
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
        let kurt = v.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / n / (var * var);
        // Standard errors: mean 1/sqrt(n) = 0.0022, variance sqrt(2/n) = 0.0032, kurtosis sqrt(24/n) = 0.011.
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.015, "{var}");
        assert!((kurt - 3.0).abs() < 0.06, "{kurt}");
    }

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let (mut a, mut b, mut c) = (vec![0.0; 1001], vec![0.0; 1001], vec![0.0; 1001]);
        standard_normal_into(1, 3, &mut a);
        standard_normal_into(1, 3, &mut b);
        standard_normal_into(1, 4, &mut c);
        assert_eq!(a, b);
        let corr: f64 = a.iter().zip(&c).map(|(x, y)| x * y).sum::<f64>() / 1001.0;
        assert!(corr.abs() < 0.15, "streams look independent: {corr}");
        // Golden values: these must not change between releases or platforms (the wasm test checks them too).
        assert_eq!([a[0].to_bits(), a[1000].to_bits()], GOLDEN_SEED1_STREAM3);
    }

    /// Samples 0 and 1000 of `(seed 1, stream 3)`; `tests/web.rs` checks the same bits in WebAssembly.
    const GOLDEN_SEED1_STREAM3: [u64; 2] = [13825834534175403803, 4607174251438192575];
}
