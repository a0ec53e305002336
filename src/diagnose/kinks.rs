//! Where the wire is held: a dropper or a steady arm pulls the contact wire up at one point, so its slope
//! drops there by `F / H` (a kink, `Λ`); a mass clamped to it makes the opposite kink (`V`). Everywhere else the
//! wire is smooth (a parabola), and so is a measuring platform's slow oscillation.
//!
//! The kink at each sample is the coefficient of `|u|` in a least-squares fit of `a + b u + c u^2 + k |u|` to
//! the samples within `half_width_m` either side (`u` from the sample): the quadratic takes the wire's own sag
//! and any smooth motion, so only a true change of slope is left for `k`, and the slope change is `2 k`. The fit
//! is the same linear filter at every sample, so the whole record is one convolution. Kinks are the profile's
//! local extremes beyond a threshold in units of its noise; each is then refined by a fit with the kink at its
//! exact place, which gives its height and slope change.

use nalgebra::{DMatrix, DVector};

use super::line::Trace;

/// The filter for one sampling interval and window.
#[derive(Debug, Clone)]
pub struct KinkFilter {
    /// Samples either side.
    pub half: usize,
    pub dx: f64,
    /// Weights giving the slope change (rad) and the height at the centre (m) from the window's samples.
    slope: Vec<f64>,
    height: Vec<f64>,
}

impl KinkFilter {
    /// At least 4 samples either side.
    pub fn new(dx: f64, half_width_m: f64) -> Self {
        let half = ((half_width_m / dx).round() as usize).max(4);
        let us: Vec<f64> = (-(half as i64)..=half as i64).map(|j| j as f64 * dx).collect();
        let pinv = pseudo_inverse(&us, 0.0);
        let n = us.len();
        KinkFilter {
            half,
            dx,
            slope: (0..n).map(|j| 2.0 * pinv[(3, j)]).collect(),
            height: (0..n).map(|j| pinv[(0, j)]).collect(),
        }
    }

    /// The filter with the wire's curvature known (`curvature` = `w / H`, 1/m, the string's between held
    /// points): `a + b u + k |u|` fitted to the record less `curvature u^2 / 2`. Three parameters instead of
    /// four make the kink some ten times less noisy over a window long enough to span most of a dropper
    /// interval; a smooth wave, which the free curvature would have taken, now leaks into the kink, but
    /// incommensurate with the span it averages out of a profile folded over many spans.
    pub fn with_curvature(dx: f64, half_width_m: f64, curvature: f64) -> (Self, f64) {
        let half = ((half_width_m / dx).round() as usize).max(4);
        let us: Vec<f64> = (-(half as i64)..=half as i64).map(|j| j as f64 * dx).collect();
        let x = DMatrix::from_fn(us.len(), 3, |i, j| match j {
            0 => 1.0,
            1 => us[i],
            _ => us[i].abs(),
        });
        let pinv = x.pseudo_inverse(1e-12).expect("a window of at least 9 samples has full rank");
        let n = us.len();
        let slope: Vec<f64> = (0..n).map(|j| 2.0 * pinv[(2, j)]).collect();
        let height: Vec<f64> = (0..n).map(|j| pinv[(0, j)]).collect();
        // What the known curvature adds to the slope change estimate, to be taken off.
        let offset = slope.iter().zip(&us).map(|(w, u)| w * 0.5 * curvature * u * u).sum();
        (KinkFilter { half, dx, slope, height }, offset)
    }

    /// Standard deviation of the slope change estimated from white noise of standard deviation `sigma`.
    pub fn slope_noise(&self, sigma: f64) -> f64 {
        sigma * self.slope.iter().map(|w| w * w).sum::<f64>().sqrt()
    }
}

/// Rows: intercept, slope, curvature, kink; columns: samples at `us` (relative to the kink at `at`). (A
/// quartic term to take more of a smooth wave was tried: `|u|` is nearly a mix of `u^2` and `u^4` over the
/// window, so the kink became unstable.)
fn pseudo_inverse(us: &[f64], at: f64) -> DMatrix<f64> {
    let x = DMatrix::from_fn(us.len(), 4, |i, j| {
        let u = us[i] - at;
        match j {
            0 => 1.0,
            1 => u,
            2 => u * u,
            _ => u.abs(),
        }
    });
    x.clone().pseudo_inverse(1e-12).expect("a window of at least 9 samples has full rank")
}

/// The slope change and centre height at every sample; NaN where the window reaches an invalid sample.
#[derive(Debug, Clone)]
pub struct KinkProfile {
    pub slope_change: Vec<f64>,
    pub height: Vec<f64>,
}

pub fn profile(z: &[f64], valid: &[bool], filter: &KinkFilter) -> KinkProfile {
    let n = z.len();
    let h = filter.half;
    let mut slope_change = vec![f64::NAN; n];
    let mut height = vec![f64::NAN; n];
    // Invalid samples seen so far, to test each window in O(1).
    let mut bad = vec![0usize; n + 1];
    for i in 0..n {
        bad[i + 1] = bad[i] + usize::from(!valid[i]);
    }
    for i in h..n.saturating_sub(h) {
        if bad[i + h + 1] - bad[i - h] > 0 {
            continue;
        }
        let window = &z[i - h..=i + h];
        slope_change[i] = window.iter().zip(&filter.slope).map(|(a, b)| a * b).sum();
        height[i] = window.iter().zip(&filter.height).map(|(a, b)| a * b).sum();
    }
    KinkProfile { slope_change, height }
}

/// One kink found: where, how strong, at what height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kink {
    /// Chainage, m (between samples).
    pub x: f64,
    /// Change of slope across it, rad (negative: the wire is held up there).
    pub slope_change: f64,
    /// Height of the wire at it, m.
    pub height: f64,
    /// The slope change in units of its noise.
    pub score: f64,
}

/// Which kinks to look for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sign {
    /// `Λ`: held up (droppers, registration points).
    Held,
    /// `V`: pulled down (point masses).
    Loaded,
}

/// Kinks of `sign` whose slope change exceeds `threshold` (rad), at least `separation_m` apart, refined.
pub fn find(
    trace: &Trace,
    filter: &KinkFilter,
    profile: &KinkProfile,
    sign: Sign,
    threshold: f64,
    separation_m: f64,
) -> Vec<Kink> {
    let Trace { z, valid, x0, .. } = *trace;
    let s = match sign {
        Sign::Held => -1.0,
        Sign::Loaded => 1.0,
    };
    let v = |i: usize| s * profile.slope_change[i];
    let n = z.len();
    let radius = ((separation_m / filter.dx).round() as usize).max(1);
    // Local maxima of the signed profile over the separation, strongest first.
    let mut peaks: Vec<usize> =
        (1..n.saturating_sub(1)).filter(|&i| v(i) > threshold && v(i) >= v(i - 1) && v(i) > v(i + 1)).collect();
    peaks.sort_by(|&a, &b| v(b).total_cmp(&v(a)));
    let mut taken = vec![false; n];
    let mut out = Vec::new();
    for i in peaks {
        let (lo, hi) = (i.saturating_sub(radius), (i + radius).min(n - 1));
        if taken[lo..=hi].iter().any(|&t| t) {
            continue;
        }
        taken[i] = true;
        // Sub-sample place from the parabola through the profile's three samples.
        let (a, b, c) = (v(i - 1), v(i), v(i + 1));
        let denominator = a - 2.0 * b + c;
        let delta = if denominator.abs() > 0.0 && a.is_finite() && c.is_finite() {
            (0.5 * (a - c) / denominator).clamp(-0.5, 0.5)
        } else {
            0.0
        };
        let at = (i as f64 + delta) * filter.dx;
        if let Some(k) = refine(z, valid, filter, at) {
            out.push(Kink { x: x0 + at, slope_change: k.1, height: k.0, score: 0.0 });
        }
    }
    out.sort_by(|a, b| a.x.total_cmp(&b.x));
    out
}

/// Height and slope change of a kink exactly at `at` (m from the first sample), by a fit over the filter's
/// window around it; `None` if the window reaches an invalid sample or the record's end.
pub fn refine(z: &[f64], valid: &[bool], filter: &KinkFilter, at: f64) -> Option<(f64, f64)> {
    let centre = (at / filter.dx).round() as i64;
    let (lo, hi) = (centre - filter.half as i64, centre + filter.half as i64);
    if lo < 0 || hi as usize >= z.len() || valid[lo as usize..=hi as usize].iter().any(|v| !v) {
        return None;
    }
    let us: Vec<f64> = (lo..=hi).map(|j| j as f64 * filter.dx).collect();
    let p = pseudo_inverse(&us, at);
    let y = DVector::from_column_slice(&z[lo as usize..=hi as usize]);
    let coef = p * y;
    Some((coef[0], 2.0 * coef[3]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnose::wire::{heights, Held};

    #[test]
    fn droppers_are_found_at_their_place_with_their_force_and_a_smooth_wave_is_not_a_kink() {
        let dx = 0.25;
        let points: Vec<Held> =
            (0..=12).map(|k| Held { x: 4.0 + 8.3 * k as f64, z: 5.3 + 0.002 * (k % 3) as f64 }).collect();
        let (w, h) = (13.2, 27_000.0);
        let xs: Vec<f64> = (0..420).map(|i| i as f64 * dx).collect();
        let mut z = heights(&points, w, h, &[], &xs);
        // A 3 mm wave at 7 m, near the dropper interval.
        for (x, v) in xs.iter().zip(z.iter_mut()) {
            if v.is_nan() {
                *v = 5.3;
            }
            *v += 0.003 * (2.0 * std::f64::consts::PI * x / 7.0).sin();
        }
        let valid = vec![true; z.len()];
        let filter = KinkFilter::new(dx, 1.5);
        let prof = profile(&z, &valid, &filter);
        let expected = w * 8.3 / h; // slope change at an inner dropper holding two half intervals of wire
        let trace = Trace { z: &z, valid: &valid, x0: 0.0, dx };
        let kinks = find(&trace, &filter, &prof, Sign::Held, 0.4 * expected, 3.0);
        let inner: Vec<&Kink> = kinks.iter().filter(|k| k.x > 6.0 && k.x < 100.0).collect();
        assert_eq!(inner.len(), 11, "{kinks:?}");
        for k in inner {
            let j = (0..points.len())
                .min_by(|&a, &b| (points[a].x - k.x).abs().total_cmp(&(points[b].x - k.x).abs()))
                .unwrap();
            let nearest = (points[j].x - k.x).abs();
            assert!(nearest < 0.03, "kink at {} m is {nearest} m off", k.x);
            // The string's slope change there: the chords' and the weight's.
            let chords = (points[j + 1].z - 2.0 * points[j].z + points[j - 1].z) / 8.3;
            let exact = chords - expected;
            // The wave, 3 mm at 7 m, moves it by up to a fifth.
            assert!((k.slope_change - exact).abs() < 0.2 * expected, "{} vs {exact}", k.slope_change);
        }
        // Without the droppers the wave alone gives no kink that large.
        let smooth: Vec<f64> = xs.iter().map(|x| 0.003 * (2.0 * std::f64::consts::PI * x / 7.0).sin()).collect();
        let prof = profile(&smooth, &valid, &filter);
        let strongest = prof.slope_change.iter().filter(|v| v.is_finite()).fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(strongest < 0.25 * expected, "the wave's apparent kinks: {strongest} vs {expected}");
    }
}
