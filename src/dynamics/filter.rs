//! The contact-force low-pass: a Butterworth filter designed by the bilinear transform with the cut-off
//! prewarped, in second-order sections (transposed direct form II; the single transfer-function form is
//! ill-conditioned at 20 Hz for kHz sampling), run forwards and backwards (zero phase, so the magnitude is
//! squared: `|H(f)|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^(2 N))` per pass, -6 dB at fc overall).
//! The ends are padded by odd reflection (`3 (2 sections + 1)` samples) and each pass starts in the steady
//! state for its first sample, as scipy's `sosfiltfilt` does.

/// One biquad `(b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    pub b: [f64; 3],
    pub a: [f64; 2],
}

/// An even-order Butterworth low-pass in sections.
#[derive(Debug, Clone, PartialEq)]
pub struct LowPass {
    pub sections: Vec<Biquad>,
}

impl LowPass {
    /// Order `2 * sections.len()`; `order` must be even and positive, `0 < cutoff < fs / 2`.
    pub fn butterworth(order: usize, cutoff_hz: f64, sample_hz: f64) -> Self {
        assert!(order >= 2 && order.is_multiple_of(2), "even order");
        assert!(cutoff_hz > 0.0 && cutoff_hz < 0.5 * sample_hz, "cut-off below Nyquist");
        let k = libm::tan(std::f64::consts::PI * cutoff_hz / sample_hz);
        let sections = (0..order / 2)
            .map(|i| {
                // Analogue pole pair at angle theta from the negative real axis: s^2 + 2 cos(theta) s + 1.
                let theta = std::f64::consts::PI * (2 * i + 1) as f64 / (2 * order) as f64;
                let q_inv = 2.0 * libm::cos(theta);
                let norm = 1.0 / (1.0 + q_inv * k + k * k);
                let b0 = k * k * norm;
                Biquad { b: [b0, 2.0 * b0, b0], a: [2.0 * (k * k - 1.0) * norm, (1.0 - q_inv * k + k * k) * norm] }
            })
            .collect();
        LowPass { sections }
    }

    /// One causal pass in place, starting from the steady state for `x[0]`.
    fn pass(&self, x: &mut [f64]) {
        let Some(&x0) = x.first() else { return };
        for s in &self.sections {
            let [b0, b1, b2] = s.b;
            let [a1, a2] = s.a;
            // Steady state of the section for a constant input (unit DC gain): y = x0.
            let mut z2 = (b2 - a2) * x0;
            let mut z1 = (b1 - a1) * x0 + z2;
            for v in x.iter_mut() {
                let input = *v;
                let y = b0 * input + z1;
                z1 = b1 * input - a1 * y + z2;
                z2 = b2 * input - a2 * y;
                *v = y;
            }
        }
    }

    /// Zero-phase filtering (forward, then backward).
    pub fn filtfilt(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        if n < 2 {
            return x.to_vec();
        }
        let pad = (3 * (2 * self.sections.len() + 1)).min(n - 1);
        let mut ext = Vec::with_capacity(n + 2 * pad);
        ext.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
        self.pass(&mut ext);
        ext.reverse();
        self.pass(&mut ext);
        ext.reverse();
        ext[pad..pad + n].to_vec()
    }
}

/// The ideal (brick-wall) low-pass, for comparison with the Butterworth: every Fourier component of the
/// signal's even extension `[x, x reversed]` (periodic without a jump, so no wrap-around ringing) at or below
/// `cutoff_hz` kept as it is, every one above removed. A flat 0-`cutoff_hz` pass band, where the zero-phase
/// Butterworth is already -6 dB at the cut-off.
pub fn brick_wall(x: &[f64], cutoff_hz: f64, sample_hz: f64) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return x.to_vec();
    }
    let m = 2 * n;
    let mut planner = realfft::RealFftPlanner::<f64>::new();
    let (forward, inverse) = (planner.plan_fft_forward(m), planner.plan_fft_inverse(m));
    let mut time: Vec<f64> = x.iter().chain(x.iter().rev()).copied().collect();
    let mut spectrum = forward.make_output_vec();
    // The lengths are the plan's own: the transforms cannot fail.
    forward.process(&mut time, &mut spectrum).expect("buffers of the plan's length");
    for (k, c) in spectrum.iter_mut().enumerate() {
        if k as f64 * sample_hz / m as f64 > cutoff_hz {
            *c = realfft::num_complex::Complex::new(0.0, 0.0);
        }
    }
    inverse.process(&mut spectrum, &mut time).expect("buffers of the plan's length");
    time.truncate(n);
    time.iter_mut().for_each(|v| *v /= m as f64);
    time
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_brick_wall_keeps_what_is_below_the_cut_off_and_removes_what_is_above() {
        let (fs, n) = (1000.0, 8000);
        let sine =
            |f: f64| -> Vec<f64> { (0..n).map(|i| (2.0 * std::f64::consts::PI * f * i as f64 / fs).sin()).collect() };
        let (low, high) = (sine(10.0), sine(30.0));
        let mixed: Vec<f64> = low.iter().zip(&high).map(|(a, b)| a + 0.5 * b + 2.0).collect();
        let y = brick_wall(&mixed, 20.0, fs);
        // Middle half, away from the ends where the even extension's kinked slope leaks a little.
        let worst = (n / 4..3 * n / 4).map(|i| (y[i] - (low[i] + 2.0)).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-3, "{worst}");
        // At 20 Hz the Butterworth passes half the amplitude; a brick wall just above it (the even extension of a
        // sine spreads a little around its frequency) all of it.
        let at_cutoff = sine(20.0);
        let (b, w) = (LowPass::butterworth(4, 20.0, fs).filtfilt(&at_cutoff), brick_wall(&at_cutoff, 22.0, fs));
        let amplitude = |v: &[f64]| v[n / 4..3 * n / 4].iter().fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(
            (amplitude(&b) - 0.5).abs() < 1e-3 && (amplitude(&w) - 1.0).abs() < 0.02,
            "{} {}",
            amplitude(&b),
            amplitude(&w)
        );
    }

    /// Steady sine response of the zero-phase filter against `|H|^2` of the bilinear Butterworth.
    #[test]
    fn a_sine_comes_through_with_the_squared_butterworth_gain_and_no_phase() {
        let (fs, fc) = (1000.0, 20.0);
        let f = LowPass::butterworth(4, fc, fs);
        for &freq in &[2.0, 10.0, 20.0, 30.0, 60.0] {
            let n = 20_000;
            let x: Vec<f64> = (0..n).map(|i| (2.0 * std::f64::consts::PI * freq * i as f64 / fs).sin()).collect();
            let y = f.filtfilt(&x);
            let r = libm::tan(std::f64::consts::PI * freq / fs) / libm::tan(std::f64::consts::PI * fc / fs);
            let gain = 1.0 / (1.0 + r.powi(8));
            // Middle half: far from the ends, where padding transients (time constant ~ 1 / fc) have died out.
            for i in n / 4..3 * n / 4 {
                assert!((y[i] - gain * x[i]).abs() < 1e-9, "{freq} Hz at {i}: {} vs {}", y[i], gain * x[i]);
            }
        }
        let constant = f.filtfilt(&[3.5; 100]);
        assert!(constant.iter().all(|v| (v - 3.5).abs() < 1e-12));
    }
}
