//! The measuring platform's own motion: a roof-mounted system sees the car body's vertical oscillation, at a
//! wavelength `v / f` tied to neither span nor dropper interval. It belongs to the measurement, so the
//! corrected model takes it out of the record rather than adding it to the catenary. Candidates are the lines
//! of the record's own periodogram (long waves taken out; wavelengths 1.5-150 m) that stand far above their
//! neighbourhood, and the residual's strongest line with its images one span harmonic either side (holding the wire at its
//! fitted heights moves part of an oscillation there); each is fitted as a sine and cosine, the best kept and
//! its wavelength refined by least squares. Claimed when its amplitude's lower bound is over
//! `min_amplitude_m`.

use realfft::RealFftPlanner;

use super::super::geometry::{oscillation_regressors, Geometry};
use super::super::select::{Site, Term};
use super::{Kind, Param};

/// The wavelengths searched, m.
pub const WAVELENGTHS_M: (f64, f64) = (1.5, 150.0);

/// The residual's strongest line: wavelength (m) and its power over the median power of the bins within 20 %
/// of its frequency.
pub fn strongest_line(residual: &[f64], dx: f64) -> Option<(f64, f64)> {
    let (power, df) = periodogram(residual, dx)?;
    let bin = |f: f64| (f / df).round() as usize;
    let (lo, hi) = (bin(1.0 / WAVELENGTHS_M.1).max(2), bin(1.0 / WAVELENGTHS_M.0).min(power.len() - 2));
    let k = (lo..=hi).max_by(|&a, &b| power[a].total_cmp(&power[b]))?;
    let width = ((0.2 * k as f64) as usize).max(8);
    let mut near: Vec<f64> = (k.saturating_sub(width)..=(k + width).min(power.len() - 1))
        .filter(|&j| j.abs_diff(k) > 2)
        .map(|j| power[j])
        .collect();
    if near.is_empty() {
        return None;
    }
    let mid = near.len() / 2;
    let median = *near.select_nth_unstable_by(mid, f64::total_cmp).1;
    Some((1.0 / (k as f64 * df), power[k] / median.max(f64::MIN_POSITIVE)))
}

/// The residual's lines as the fit sees them: its periodogram over the share of a sine's power at that
/// frequency that survives the held heights' projection (the knots take most of a long wave, so the residual
/// keeps only a remnant of it, and that remnant's own strongest line lies at an image of the true one: the
/// projected fit's gain is the periodogram over the survival). The survival is computed on a grid an eighth of
/// a span apart in frequency (it varies on the scale of the knot pattern) and interpolated. Up to `count`
/// wavelengths at the score's local maxima, best first.
pub fn projected_lines(g: &Geometry, residual: &[f64], span_m: f64, count: usize) -> Vec<f64> {
    let Some((power, df)) = periodogram(residual, g.trace.dx) else { return Vec::new() };
    let (f_lo, f_hi) = (1.0 / WAVELENGTHS_M.1, (1.0 / WAVELENGTHS_M.0).min(0.5 / g.trace.dx));
    let step = 1.0 / (8.0 * span_m.max(1.0));
    let grid: Vec<f64> = (0..).map(|j| f_lo + j as f64 * step).take_while(|&f| f <= f_hi + step).collect();
    let usable: Vec<bool> = (0..residual.len()).map(|i| residual[i].is_finite()).collect();
    // Over a stretch of twenty spans in the record's middle (the survival is a property of the knot pattern),
    // less two spans at each end where the stretch's own edges disturb it.
    let n = residual.len();
    let stretch = ((20.0 * span_m / g.trace.dx) as usize).min(n);
    let start = (n - stretch) / 2;
    let edge = ((2.0 * span_m / g.trace.dx) as usize).min(stretch / 4);
    let inner = start + edge..start + stretch - edge;
    let survival: Vec<f64> = grid
        .iter()
        .map(|&f| {
            let [s, c] = super::super::geometry::sine_cosine(g.trace.x0, g.trace.dx, n, 1.0 / f);
            let window = |v: Vec<f64>| -> Vec<f64> {
                v.into_iter()
                    .enumerate()
                    .map(|(i, v)| if (start..start + stretch).contains(&i) { v } else { 0.0 })
                    .collect()
            };
            let (s, c) = (window(s), window(c));
            let (ps, pc) = (g.project(&s), g.project(&c));
            let (mut kept, mut total) = (0.0, 0.0);
            for i in inner.clone().filter(|&i| usable[i]) {
                if ps[i].is_finite() && pc[i].is_finite() {
                    kept += ps[i] * ps[i] + pc[i] * pc[i];
                    total += s[i] * s[i] + c[i] * c[i];
                }
            }
            if total > 0.0 {
                kept / total
            } else {
                0.0
            }
        })
        .collect();
    let survival_at = |f: f64| {
        let u = ((f - f_lo) / step).max(0.0);
        let j = (u as usize).min(grid.len().saturating_sub(2));
        let t = (u - j as f64).clamp(0.0, 1.0);
        survival[j] * (1.0 - t) + survival[(j + 1).min(grid.len() - 1)] * t
    };
    let (lo, hi) = (((f_lo / df).ceil() as usize).max(1), ((f_hi / df) as usize).min(power.len() - 2));
    let score: Vec<f64> = (0..power.len())
        .map(|k| if k >= lo && k <= hi { power[k] / survival_at(k as f64 * df).max(0.02) } else { 0.0 })
        .collect();
    let mut peaks: Vec<(usize, f64)> = (lo.max(1)..=hi)
        .filter(|&k| score[k] > 0.0 && score[k] >= score[k - 1] && score[k] >= score[k + 1])
        .map(|k| (k, score[k]))
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    peaks.into_iter().take(count).map(|(k, _)| 1.0 / (k as f64 * df)).collect()
}

/// Periodogram of `x` (NaN as 0) zero-padded to twice its length: power per bin and the bin width, 1/m.
fn periodogram(x: &[f64], dx: f64) -> Option<(Vec<f64>, f64)> {
    let x: Vec<f64> = x.iter().map(|v| if v.is_finite() { *v } else { 0.0 }).collect();
    let n = (2 * x.len()).next_power_of_two();
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(n);
    let mut input = fft.make_input_vec();
    input[..x.len()].copy_from_slice(&x);
    let mut spectrum = fft.make_output_vec();
    fft.process(&mut input, &mut spectrum).ok()?;
    Some((spectrum.iter().map(|c| c.norm_sqr()).collect(), 1.0 / (n as f64 * dx)))
}

/// Lines of the record `z` (valid samples; a 100 m running mean taken out) standing `min_ratio` times over
/// their neighbourhood's median power: up to `count` wavelengths, strongest first. Lines of the wire's own sag
/// pattern (the span's harmonics) are among them; the fit that judges the candidates leaves them out, as the
/// string already explains them.
pub fn record_lines(z: &[f64], valid: &[bool], dx: f64, min_ratio: f64, count: usize) -> Vec<f64> {
    let high = high_passed(z, valid, dx);
    let Some((power, df)) = periodogram(&high, dx) else { return Vec::new() };
    let bin = |f: f64| (f / df).round() as usize;
    let (lo, hi) = (bin(1.0 / WAVELENGTHS_M.1).max(2), bin(1.0 / WAVELENGTHS_M.0).min(power.len() - 2));
    let mut lines: Vec<(f64, f64)> = (lo..=hi)
        .filter(|&k| power[k] >= power[k - 1] && power[k] >= power[k + 1])
        .filter_map(|k| {
            let width = ((0.2 * k as f64) as usize).max(8);
            let mut near: Vec<f64> = (k.saturating_sub(width)..=(k + width).min(power.len() - 1))
                .filter(|&j| j.abs_diff(k) > 3)
                .map(|j| power[j])
                .collect();
            let mid = near.len() / 2;
            let median = *near.select_nth_unstable_by(mid, f64::total_cmp).1;
            let ratio = power[k] / median.max(f64::MIN_POSITIVE);
            (ratio >= min_ratio).then_some((1.0 / (k as f64 * df), ratio))
        })
        .collect();
    lines.sort_by(|a, b| b.1.total_cmp(&a.1));
    lines.into_iter().take(count).map(|l| l.0).collect()
}

/// The record's own power at `wavelength` (a single-frequency Fourier sum over the valid samples, a 100 m
/// running mean taken out) over its median power at a dozen nearby frequencies (20 % either side): how far
/// it stands as a line of the measurement.
pub fn line_ratio(z: &[f64], valid: &[bool], dx: f64, wavelength: f64) -> f64 {
    let high = high_passed(z, valid, dx);
    let power = |f: f64| {
        let [sines, cosines] = super::super::geometry::sine_cosine(0.0, dx, high.len(), 1.0 / f);
        let (mut c, mut s) = (0.0, 0.0);
        for ((v, sn), cs) in high.iter().zip(&sines).zip(&cosines) {
            c += v * cs;
            s += v * sn;
        }
        c * c + s * s
    };
    let f0 = 1.0 / wavelength;
    let mut near: Vec<f64> =
        (1..=6).flat_map(|k| [f0 * (1.0 - 0.035 * k as f64), f0 * (1.0 + 0.035 * k as f64)]).map(power).collect();
    let mid = near.len() / 2;
    let median = *near.select_nth_unstable_by(mid, f64::total_cmp).1;
    power(f0) / median.max(f64::MIN_POSITIVE)
}

/// `z` less its 100 m running mean (valid samples; 0 elsewhere).
fn high_passed(z: &[f64], valid: &[bool], dx: f64) -> Vec<f64> {
    let n = z.len();
    let half = ((50.0 / dx) as usize).max(1);
    let mut prefix = vec![(0.0, 0usize); n + 1];
    for i in 0..n {
        let ok = valid[i] && z[i].is_finite();
        prefix[i + 1] = (prefix[i].0 + if ok { z[i] } else { 0.0 }, prefix[i].1 + usize::from(ok));
    }
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half + 1).min(n));
            let (s, c) = (prefix[b].0 - prefix[a].0, prefix[b].1 - prefix[a].1);
            if valid[i] && c > 0 {
                z[i] - s / c as f64
            } else {
                0.0
            }
        })
        .collect()
}

pub fn term(g: &Geometry, wavelength: f64) -> Term {
    Term {
        kind: Kind::PlatformOscillation,
        columns: oscillation_regressors(g, wavelength).to_vec(),
        reach: 0..g.trace.z.len(),
        site: Site::Wavelength(wavelength),
    }
}

/// Amplitude (m) and phase from the sine and cosine coefficients and their covariance.
pub fn params(wavelength: f64, a: f64, b: f64, cov: [[f64; 2]; 2], wavelength_se: f64) -> Vec<Param> {
    let amplitude = a.hypot(b);
    // Delta method for the amplitude.
    let (ga, gb) = if amplitude > 0.0 { (a / amplitude, b / amplitude) } else { (1.0, 0.0) };
    let var = ga * ga * cov[0][0] + 2.0 * ga * gb * cov[0][1] + gb * gb * cov[1][1];
    let se = var.max(0.0).sqrt();
    let phase = libm::atan2(b, a);
    // Delta method for the phase: d(atan2(b, a)) = (a db - b da) / amplitude^2.
    let phase_se = if amplitude > 0.0 {
        ((b * b * cov[0][0] - 2.0 * a * b * cov[0][1] + a * a * cov[1][1]).max(0.0)).sqrt() / (amplitude * amplitude)
    } else {
        std::f64::consts::PI
    };
    vec![
        Param::new("amplitude", amplitude, (amplitude - 1.96 * se, amplitude + 1.96 * se), "m"),
        Param::new(
            "wavelength",
            wavelength,
            (wavelength - 1.96 * wavelength_se, wavelength + 1.96 * wavelength_se),
            "m",
        ),
        Param::new("phase", phase, (phase - 1.96 * phase_se, phase + 1.96 * phase_se), "rad"),
    ]
}

pub fn matters(params: &[Param], min_amplitude_m: f64) -> bool {
    params[0].lo > min_amplitude_m
}
