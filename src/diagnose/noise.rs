//! The measurement's noise level, so that "nothing left" has a number.
//!
//! Between its held points the wire is a parabola, so its second difference is the constant `w dx^2 / H`
//! (a hundredth of a millimetre) except at the kinks; white sensor noise of standard deviation `s` gives
//! second differences of standard deviation `s sqrt(6)`. The median absolute deviation of the second
//! differences (robust to the kinks, a few samples in every dropper interval, and to spikes) over `1.4826
//! sqrt(6)` estimates `s`.

/// Standard deviation of white noise in `z` (valid samples only, where the three samples of a difference are
/// valid), m; `None` with fewer than 16 differences.
pub fn noise_level(z: &[f64], valid: &[bool]) -> Option<f64> {
    let mut d2: Vec<f64> = (1..z.len().saturating_sub(1))
        .filter(|&i| valid[i - 1] && valid[i] && valid[i + 1])
        .map(|i| (z[i + 1] - 2.0 * z[i] + z[i - 1]).abs())
        .collect();
    if d2.len() < 16 {
        return None;
    }
    let mid = d2.len() / 2;
    let mad = *d2.select_nth_unstable_by(mid, f64::total_cmp).1;
    Some(1.4826 * mad / 6f64.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngCore, SeedableRng};

    #[test]
    fn white_noise_on_a_held_wire_is_measured_within_five_percent() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut gauss = || {
            let u = ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
            let v = ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
            (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
        };
        // 4 mm sag between points 8 m apart and a long wave, plus 1 mm noise.
        let z: Vec<f64> = (0..20_000)
            .map(|i| {
                let x = i as f64 * 0.25;
                let t = (x / 8.0).fract();
                -0.016 * t * (1.0 - t) + 0.01 * (x / 300.0).sin() + 0.001 * gauss()
            })
            .collect();
        let s = noise_level(&z, &vec![true; z.len()]).unwrap();
        assert!((s - 0.001).abs() < 0.05e-3, "{s}");
        assert_eq!(noise_level(&z[..10], &[true; 10]), None);
    }
}
