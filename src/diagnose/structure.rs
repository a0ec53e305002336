//! What the residual is like where no effect explains it: its RMS span by span, and the stretches where it
//! stands out from the noise, each with its signature (where, how large, what wavelength or shape), reported
//! as unexplained rather than forced into the nearest effect.

use serde::{Deserialize, Serialize};

use super::effects::Level;

/// The residual's RMS over one span.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpanRms {
    pub from_m: f64,
    pub to_m: f64,
    pub rms_mm: f64,
}

/// Something the model does not explain, with its signature.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unexplained {
    pub level: Level,
    /// Where: the ends of a stretch, m (empty for the whole record).
    pub locations_m: Vec<f64>,
    /// The residual's largest size there (mm, signed) and where it is, its RMS (mm).
    /// Missing (NaN; `null` in JSON) where the signature has no such size (a spectral line).
    #[serde(with = "crate::io::missing::value")]
    pub peak_mm: f64,
    #[serde(with = "crate::io::missing::value")]
    pub peak_at_m: f64,
    #[serde(with = "crate::io::missing::value")]
    pub rms_mm: f64,
    /// A wavelength, m, when it oscillates or is a spectral line.
    pub wavelength_m: Option<f64>,
    /// `bump` (the wire above the model), `dip` (below), `oscillation`, `span_periodic_profile`,
    /// `spectral_line`, `misfit` (a systematic misfit over a stretch that the claims over the record tried on
    /// it do not account for).
    pub shape: String,
    pub note: String,
}

/// A residual's systematic part, measured as the RMS of its running mean over about two metres (an odd count
/// of samples, at least three) less what the measurement's white noise leaves in that running mean, in
/// quadrature. What the noise leaves is found by putting white noise of the record's level through the very
/// model fit that made the residual (the held heights take out some of the noise's long waves, so a plain
/// `s^2 / m` would over-correct): the noise floor of a record, the same for any stretch of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Systematic {
    pub window: usize,
    /// Mean square of the running mean of the fitted noise, m^2.
    pub floor: f64,
}

/// Means of `residual` over `m` samples centred on each one (NaN where the window is not whole or holds a
/// NaN), by running sums.
fn running_means(residual: &[f64], m: usize) -> Vec<f64> {
    let (mut sum, mut bad) = (vec![0.0; residual.len() + 1], vec![0usize; residual.len() + 1]);
    for (i, r) in residual.iter().enumerate() {
        sum[i + 1] = sum[i] + if r.is_finite() { *r } else { 0.0 };
        bad[i + 1] = bad[i] + usize::from(!r.is_finite());
    }
    let half = m / 2;
    (0..residual.len())
        .map(|i| {
            if i < half || i + half >= residual.len() || bad[i + half + 1] != bad[i - half] {
                return f64::NAN;
            }
            (sum[i + half + 1] - sum[i - half]) / m as f64
        })
        .collect()
}

impl Systematic {
    /// The floor for a record sampled every `dx` with noise `noise_m`, through `fit_residual` (which takes a
    /// record and returns what the model's fit leaves of it, NaN where unused): two seeded noise records.
    pub fn new(n: usize, dx: f64, noise_m: f64, fit_residual: impl Fn(&[f64]) -> Vec<f64>) -> Self {
        let window = (((2.0 / dx).round() as usize) | 1).max(3);
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (mut sum, mut count) = (0.0, 0usize);
        for _ in 0..2 {
            let noise: Vec<f64> = (0..n)
                .map(|_| {
                    noise_m
                        * libm::sqrt(-2.0 * libm::log(uniform()))
                        * libm::cos(2.0 * std::f64::consts::PI * uniform())
                })
                .collect();
            for v in running_means(&fit_residual(&noise), window).into_iter().filter(|v| v.is_finite()) {
                sum += v * v;
                count += 1;
            }
        }
        Systematic { window, floor: if count > 0 { sum / count as f64 } else { 0.0 } }
    }

    /// The systematic RMS of `residual` over `range`, m (NaN without a usable window).
    pub fn rms(&self, residual: &[f64], range: std::ops::Range<usize>) -> f64 {
        let means = running_means(residual, self.window);
        let v: Vec<f64> = means[range.start.min(means.len())..range.end.min(means.len())]
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        if v.is_empty() {
            return f64::NAN;
        }
        (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64 - self.floor).max(0.0).sqrt()
    }
}

/// The residual's RMS per span (between consecutive supports), mm.
pub fn rms_per_span(residual: &[f64], x0: f64, dx: f64, supports: &[f64]) -> Vec<SpanRms> {
    supports
        .windows(2)
        .filter_map(|w| {
            let (a, b) = (
                ((w[0] - x0) / dx).ceil().max(0.0) as usize,
                (((w[1] - x0) / dx).floor() as usize + 1).min(residual.len()),
            );
            let v: Vec<f64> = residual.get(a..b)?.iter().copied().filter(|r| r.is_finite()).collect();
            (v.len() > 4).then(|| SpanRms {
                from_m: w[0],
                to_m: w[1],
                rms_mm: 1e3 * (v.iter().map(|r| r * r).sum::<f64>() / v.len() as f64).sqrt(),
            })
        })
        .collect()
}

/// Stretches of `residual` whose mean square stands out from the noise `noise_m`: windows of `window_m`
/// (half overlapping) whose mean square exceeds the noise's by more than six of its standard deviations (a
/// chi-square's, with the window's samples discounted by `inflation` for their correlation) and by at least
/// `min_excess_m` in RMS; touching windows are one stretch.
pub fn anomalies(
    residual: &[f64],
    x0: f64,
    dx: f64,
    noise_m: f64,
    inflation: f64,
    window_m: f64,
    min_excess_m: f64,
) -> Vec<Unexplained> {
    let n = residual.len();
    let w = ((window_m / dx).round() as usize).max(4);
    let step = (w / 2).max(1);
    let mut flagged: Vec<(usize, usize)> = Vec::new();
    let mut start = 0;
    while start + w <= n {
        let v: Vec<f64> = residual[start..start + w].iter().copied().filter(|r| r.is_finite()).collect();
        if v.len() >= w / 2 {
            let ms = v.iter().map(|r| r * r).sum::<f64>() / v.len() as f64;
            let n_eff = (v.len() as f64 / inflation).max(1.0);
            let limit = noise_m * noise_m * (1.0 + 6.0 / (n_eff / 2.0).sqrt());
            let excess = (ms - noise_m * noise_m).max(0.0).sqrt();
            if ms > limit && excess >= min_excess_m {
                match flagged.last_mut() {
                    Some(last) if start <= last.1 => last.1 = start + w,
                    _ => flagged.push((start, start + w)),
                }
            }
        }
        start += step;
    }
    flagged
        .into_iter()
        .map(|(a, b)| {
            let idx: Vec<usize> = (a..b).filter(|&i| residual[i].is_finite()).collect();
            // Its largest excursion, on the residual averaged over half a metre (a sample's noise would add
            // to the size of a bump, not tell it).
            let near = ((0.25 / dx).round() as usize).max(1);
            let local = |i: usize| -> f64 {
                let v: Vec<f64> = residual[i.saturating_sub(near)..(i + near + 1).min(n)]
                    .iter()
                    .copied()
                    .filter(|r| r.is_finite())
                    .collect();
                v.iter().sum::<f64>() / v.len().max(1) as f64
            };
            let peak = idx.iter().copied().max_by(|&p, &q| local(p).abs().total_cmp(&local(q).abs())).unwrap_or(a);
            let peak_m = local(peak);
            let rms = (idx.iter().map(|&i| residual[i] * residual[i]).sum::<f64>() / idx.len().max(1) as f64).sqrt();
            let mean = idx.iter().map(|&i| residual[i]).sum::<f64>() / idx.len().max(1) as f64;
            // Zero crossings of the residual less its mean, smoothed over a metre to leave the noise out.
            let half = ((0.5 / dx).round() as usize).max(1);
            let smooth: Vec<f64> = idx
                .iter()
                .map(|&i| {
                    let (lo, hi) = (i.saturating_sub(half), (i + half + 1).min(n));
                    let v: Vec<f64> = residual[lo..hi].iter().copied().filter(|r| r.is_finite()).collect();
                    v.iter().sum::<f64>() / v.len().max(1) as f64 - mean
                })
                .collect();
            let crossings = smooth.windows(2).filter(|p| p[0].signum() != p[1].signum()).count();
            let length = (b - a) as f64 * dx;
            // Its sign from its largest excursion (the fitted heights around a bump shift towards it, which
            // leaves the mean of the stretch on the other side).
            let (shape, wavelength) = if crossings >= 4 {
                ("oscillation", Some(2.0 * length / crossings as f64))
            } else if peak_m > 0.0 {
                ("bump", None)
            } else {
                ("dip", None)
            };
            Unexplained {
                level: Level::Geometry,
                locations_m: vec![x0 + a as f64 * dx, x0 + (b - 1) as f64 * dx],
                peak_mm: 1e3 * peak_m,
                peak_at_m: x0 + peak as f64 * dx,
                rms_mm: 1e3 * rms,
                wavelength_m: wavelength,
                shape: shape.to_owned(),
                note: format!(
                    "{:.1} m where the residual's RMS is {:.1} mm against {:.1} mm of noise",
                    length,
                    1e3 * rms,
                    1e3 * noise_m
                ),
            }
        })
        .collect()
}

/// The scales of [`local_departures`], m: a kink of a metre or two, the lobes of a step between two droppers.
pub const DEPARTURE_SCALES_M: [f64; 4] = [0.75, 1.5, 3.0, 6.0];

/// The smallest local departure reported, m: under a millimetre a wire's own small misfits (a tension a few per
/// cent off the declared one leaves 0.7 mm means over 6 m on a `line_record.py` record) are not told from an effect.
pub const DEPARTURE_MIN_M: f64 = 1e-3;

/// How often a record of pure noise may show a departure or a local line anywhere ([`local_departures`],
/// [`local_lines`]), were the local means normal and the bins exponential. They are not quite: on clean
/// `line_record.py` records 1e-3 gave about one false stretch in fifty records (local means 5.3-5.7 spreads out),
/// so the rate is set ten times lower.
const DEPARTURE_FALSE_ALARMS: f64 = 1e-4;

/// The least bar of [`local_departures`], in spreads, however short the record.
const DEPARTURE_LEAST_BAR: f64 = 5.5;

/// The median of `v` (reordered), or NaN when empty.
fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The two-sided normal quantile: the `k` with P(|Z| > k) = `p`.
fn normal_two_sided(p: f64) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, 40.0_f64);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if libm::erfc(mid / std::f64::consts::SQRT_2) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Stretches where the residual's local mean departs from zero further than the record's own local means do:
/// at each of `scales_m`, the mean over that length about every sample against the spread of those means
/// along the whole record (1.4826 times their median absolute deviation, so that the few windows an effect
/// covers do not widen it, and whatever the noise's correlation and the model's small misfits leave everywhere
/// sets the bar). A departure beyond the normal quantile that `DEPARTURE_FALSE_ALARMS` over all the record's
/// windows gives (at least `DEPARTURE_LEAST_BAR` spreads) and of at least `min_excess_m` is kept as the window
/// it is the mean of; overlapping windows are one stretch.
///
/// A signed mean sees what [`anomalies`]' mean square over four metres misses: a wire kinked over a metre or
/// two, or a step's two lobes, of a few millimetres under a noise of one or two.
pub fn local_departures(residual: &[f64], x0: f64, dx: f64, scales_m: &[f64], min_excess_m: f64) -> Vec<Unexplained> {
    let n = residual.len();
    let windows: Vec<usize> = {
        let mut w: Vec<usize> = scales_m.iter().map(|s| (((s / dx).round() as usize) | 1).max(3)).collect();
        w.dedup();
        w
    };
    let means: Vec<(usize, Vec<f64>, f64)> = windows
        .iter()
        .map(|&m| {
            let means = running_means(residual, m);
            let mut finite: Vec<f64> = means.iter().copied().filter(|v| v.is_finite()).collect();
            let centre = median(&mut finite);
            let mut deviations: Vec<f64> = finite.iter().map(|v| (v - centre).abs()).collect();
            (m, means, 1.4826 * median(&mut deviations))
        })
        .collect();
    let tests: f64 = means.iter().map(|(m, v, _)| v.iter().filter(|x| x.is_finite()).count() as f64 / *m as f64).sum();
    if tests < 1.0 {
        return Vec::new();
    }
    let k = normal_two_sided(DEPARTURE_FALSE_ALARMS / tests).max(DEPARTURE_LEAST_BAR);
    let mut flagged: Vec<(usize, usize)> = Vec::new();
    for (m, v, spread) in &means {
        if !(spread.is_finite() && *spread > 0.0) {
            continue;
        }
        for (i, x) in v.iter().enumerate() {
            if x.is_finite() && x.abs() > k * spread && x.abs() >= min_excess_m {
                flagged.push((i - m / 2, (i + m / 2 + 1).min(n)));
            }
        }
    }
    flagged.sort_unstable();
    let mut stretches: Vec<(usize, usize)> = Vec::new();
    for (a, b) in flagged {
        match stretches.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => stretches.push((a, b)),
        }
    }
    stretches
        .into_iter()
        .map(|(a, b)| {
            // Its peak: the largest departure at any scale, in units of that scale's bar.
            let (peak, peak_m, times) = means
                .iter()
                .flat_map(|(_, v, spread)| (a..b).filter(|&i| v[i].is_finite()).map(move |i| (i, v[i], v[i].abs() / spread)))
                .max_by(|p, q| p.2.total_cmp(&q.2))
                .unwrap_or((a, f64::NAN, f64::NAN));
            let idx: Vec<f64> = residual[a..b].iter().copied().filter(|r| r.is_finite()).collect();
            let rms = (idx.iter().map(|r| r * r).sum::<f64>() / idx.len().max(1) as f64).sqrt();
            let length = (b - a) as f64 * dx;
            Unexplained {
                level: Level::Geometry,
                locations_m: vec![x0 + a as f64 * dx, x0 + (b - 1) as f64 * dx],
                peak_mm: 1e3 * peak_m,
                peak_at_m: x0 + peak as f64 * dx,
                rms_mm: 1e3 * rms,
                wavelength_m: None,
                shape: if peak_m > 0.0 { "bump" } else { "dip" }.to_owned(),
                note: format!(
                    "{length:.1} m where the residual's local mean reaches {:.1} mm, {times:.1} times the spread of such \
                     means along the record (the bar is {k:.1})",
                    1e3 * peak_m
                ),
            }
        })
        .collect()
}

/// The smallest oscillation [`local_lines`] reports, m (its amplitude).
pub const LOCAL_LINE_MIN_M: f64 = 5e-4;

/// How far a local line's bin must stand over the median of its window's bins three to eight away (each
/// against its median over the record): a sine's power sits in two or three bins, a transient's (a kink, a
/// mass's misfit) spreads over them all.
const LOCAL_LINE_NARROW: f64 = 8.0;

/// The window of [`local_lines`], m: long enough to hold a dozen waves of the longest wavelength it looks for.
pub const LOCAL_LINE_WINDOW_M: f64 = 50.0;

/// The wavelengths [`local_lines`] looks for, m: from four samples (at least a metre) to 4 m. Longer waves
/// are the held heights' business and the local means': a mass's misfit between two droppers 8-10 m apart put
/// its power at 5-8 m and was read as a line.
const LOCAL_LINE_WAVELENGTHS_M: (f64, f64) = (1.0, 4.0);

/// Oscillations of the residual confined to a stretch: the periodogram of each window of
/// [`LOCAL_LINE_WINDOW_M`] (half overlapping, Hann-tapered, only windows measured throughout) bin by bin against
/// the median of that bin over every window of the record. A line the whole record carries raises its bin's
/// median and is not flagged here (the whole-record line search names it); one confined to some windows stands
/// out of it. A bin is flagged when its power exceeds the median's exponential tail at `DEPARTURE_FALSE_ALARMS`
/// over all windows and bins and [`LOCAL_LINE_NARROW`] times its window's bins around it, and the wave it implies is
/// at least `min_amplitude_m`; flagged windows at most one
/// apart within two bins are one stretch. Needs eight windows.
pub fn local_lines(residual: &[f64], x0: f64, dx: f64, min_amplitude_m: f64) -> Vec<Unexplained> {
    let w = ((LOCAL_LINE_WINDOW_M / dx).round() as usize).max(16);
    let step = w / 2;
    let starts: Vec<usize> = (0..)
        .map(|j| j * step)
        .take_while(|&a| a + w <= residual.len())
        .filter(|&a| residual[a..a + w].iter().all(|r| r.is_finite()))
        .collect();
    if starts.len() < 8 {
        return Vec::new();
    }
    let bins = (
        ((w as f64 * dx / LOCAL_LINE_WAVELENGTHS_M.1).ceil() as usize).max(2),
        ((w as f64 * dx / LOCAL_LINE_WAVELENGTHS_M.0.max(4.0 * dx)).floor() as usize).min(w / 2 - 1),
    );
    if bins.0 > bins.1 {
        return Vec::new();
    }
    let taper: Vec<f64> =
        (0..w).map(|i| 0.5 - 0.5 * libm::cos(2.0 * std::f64::consts::PI * i as f64 / w as f64)).collect();
    let mut planner = realfft::RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(w);
    let (mut input, mut output) = (fft.make_input_vec(), fft.make_output_vec());
    let power: Vec<Vec<f64>> = starts
        .iter()
        .map(|&a| {
            let v = &residual[a..a + w];
            let mean = v.iter().sum::<f64>() / w as f64;
            for ((x, r), t) in input.iter_mut().zip(v).zip(&taper) {
                *x = (r - mean) * t;
            }
            fft.process(&mut input, &mut output).expect("buffers of the plan's size");
            output.iter().map(|c| c.norm_sqr()).collect()
        })
        .collect();
    // Each bin's mean power over the record, from its median (an exponential's median is ln 2 of its mean),
    // and each window's bins against it.
    let mean: Vec<f64> = (0..power[0].len())
        .map(|b| {
            let mut column: Vec<f64> = power.iter().map(|p| p[b]).collect();
            median(&mut column) / std::f64::consts::LN_2
        })
        .collect();
    let count = bins.1 - bins.0 + 1;
    let bar = (starts.len() as f64 * count as f64 / DEPARTURE_FALSE_ALARMS).ln();
    // A Hann-tapered sine of amplitude A over w samples puts (A w / 4)^2 in its bin.
    let amplitude = |excess: f64| 4.0 * excess.max(0.0).sqrt() / w as f64;
    let mut flagged: Vec<(usize, usize, f64, f64)> = Vec::new(); // window, bin, ratio, amplitude
    for (j, p) in power.iter().enumerate() {
        let relative: Vec<f64> = p.iter().zip(&mean).map(|(p, m)| if *m > 0.0 { p / m } else { f64::NAN }).collect();
        let Some(b) =
            (bins.0..=bins.1).filter(|&b| relative[b].is_finite()).max_by(|&a, &b| relative[a].total_cmp(&relative[b]))
        else {
            continue;
        };
        // A line, not a transient: a sine's power sits in two or three bins, so it stands over the bins three
        // to eight away on either side; a kink's or a misfitted mass's spreads over all of them.
        let mut near: Vec<f64> = (b.saturating_sub(8)..=(b + 8).min(relative.len() - 1))
            .filter(|&c| c.abs_diff(b) >= 3 && c > 0 && relative[c].is_finite())
            .map(|c| relative[c])
            .collect();
        let around = median(&mut near);
        let a = amplitude(p[b] - mean[b]);
        if relative[b] > bar && relative[b] > LOCAL_LINE_NARROW * around && a >= min_amplitude_m {
            flagged.push((j, b, relative[b], a));
        }
    }
    let mut groups: Vec<Vec<(usize, usize, f64, f64)>> = Vec::new();
    for f in flagged {
        match groups.last_mut() {
            Some(g) if f.0 <= g.last().expect("groups are not empty").0 + 2 && f.1.abs_diff(g[0].1) <= 2 => g.push(f),
            _ => groups.push(vec![f]),
        }
    }
    groups
        .into_iter()
        .map(|g| {
            let (a, b) = (starts[g[0].0], starts[g[g.len() - 1].0] + w);
            let strongest = g.iter().max_by(|p, q| p.2.total_cmp(&q.2)).expect("groups are not empty");
            let wavelength = w as f64 * dx / strongest.1 as f64;
            let v = &residual[a..b];
            let rms = (v.iter().map(|r| r * r).sum::<f64>() / v.len() as f64).sqrt();
            Unexplained {
                level: Level::Geometry,
                locations_m: vec![x0 + a as f64 * dx, x0 + (b - 1) as f64 * dx],
                peak_mm: 1e3 * strongest.3,
                peak_at_m: x0 + (starts[strongest.0] + w / 2) as f64 * dx,
                rms_mm: 1e3 * rms,
                wavelength_m: Some(wavelength),
                shape: "oscillation".to_owned(),
                note: format!(
                    "{:.0} m where the residual oscillates at {wavelength:.2} m, about {:.1} mm, {:.0} times the \
                     power that wavelength has along the record (the bar is {bar:.0}): an oscillation confined \
                     to this stretch, which no entry of the catalogue carries",
                    (b - a) as f64 * dx,
                    1e3 * strongest.3,
                    strongest.2
                ),
            }
        })
        .collect()
}

/// What stands out of `residual`: [`anomalies`] (its mean square over four metres), then [`local_departures`]
/// (its local means) and [`local_lines`] (oscillations of a stretch) where they do not overlap one already found.
pub fn standing_out(residual: &[f64], x0: f64, dx: f64, noise_m: f64, inflation: f64) -> Vec<Unexplained> {
    let mut found = anomalies(residual, x0, dx, noise_m, inflation, 4.0, 5e-4);
    let more = local_departures(residual, x0, dx, &DEPARTURE_SCALES_M, DEPARTURE_MIN_M);
    for u in more.into_iter().chain(local_lines(residual, x0, dx, LOCAL_LINE_MIN_M)) {
        let overlaps = |v: &Unexplained| v.locations_m[0] <= u.locations_m[1] && u.locations_m[0] <= v.locations_m[1];
        if !found.iter().any(overlaps) {
            found.push(u);
        }
    }
    found.sort_by(|p, q| p.locations_m[0].total_cmp(&q.locations_m[0]));
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform noise of `rms` (m), seeded.
    fn noise(seed: u64, rms: f64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * rms * 12f64.sqrt()
        }
    }

    #[test]
    fn a_kink_under_the_noise_is_found_by_its_local_mean_and_the_noise_alone_is_not() {
        // 3 km at 0.1 m under 1.5 mm of noise; a kink 6 mm deep falling to nothing 0.8 m either side of 883.8 m
        // (on a `line_record.py` record the mean square over four metres missed it, once the fit's held heights
        // had taken their share).
        let kink = |x: f64| -0.006 * (1.0 - (x - 883.8).abs() / 0.8).max(0.0);
        let mut n = noise(99, 0.0015);
        let clean: Vec<f64> = (0..30_000).map(|_| n()).collect();
        let kinked: Vec<f64> = clean.iter().enumerate().map(|(i, r)| r + kink(i as f64 * 0.1)).collect();
        let found = local_departures(&kinked, 0.0, 0.1, &DEPARTURE_SCALES_M, DEPARTURE_MIN_M);
        assert_eq!(found.len(), 1, "{found:?}");
        assert!(found[0].locations_m[0] < 883.8 && found[0].locations_m[1] > 883.8, "{:?}", found[0]);
        assert!((found[0].peak_at_m - 883.8).abs() < 0.5 && found[0].shape == "dip", "{:?}", found[0]);
        for seed in 1..6 {
            let mut n = noise(seed, 0.0015);
            let clean: Vec<f64> = (0..30_000).map(|_| n()).collect();
            let found = local_departures(&clean, 0.0, 0.1, &DEPARTURE_SCALES_M, 0.0);
            assert!(found.is_empty(), "seed {seed}: {found:?}");
        }
    }

    #[test]
    fn an_oscillation_of_one_stretch_is_found_and_one_along_the_whole_record_is_not() {
        // 2 km at 0.25 m under 1 mm of noise: a 1 mm sine of 2.5 m between 800 and 1000 m, then one everywhere.
        let sine = |x: f64| 0.001 * (2.0 * std::f64::consts::PI * x / 2.5).sin();
        let mut n = noise(7, 0.001);
        let clean: Vec<f64> = (0..8000).map(|_| n()).collect();
        let local: Vec<f64> = clean
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let x = i as f64 * 0.25;
                r + if (800.0..1000.0).contains(&x) { sine(x) } else { 0.0 }
            })
            .collect();
        let found = local_lines(&local, 0.0, 0.25, LOCAL_LINE_MIN_M);
        assert_eq!(found.len(), 1, "{found:?}");
        let u = &found[0];
        assert!(u.locations_m[0] < 1000.0 && u.locations_m[1] > 800.0, "{u:?}");
        assert!(u.locations_m[0] > 700.0 && u.locations_m[1] < 1100.0, "{u:?}");
        assert!((u.wavelength_m.unwrap() - 2.5).abs() < 0.1 && (0.6..1.4).contains(&u.peak_mm), "{u:?}");
        let everywhere: Vec<f64> = clean.iter().enumerate().map(|(i, r)| r + sine(i as f64 * 0.25)).collect();
        assert!(local_lines(&everywhere, 0.0, 0.25, LOCAL_LINE_MIN_M).is_empty());
        assert!(local_lines(&clean, 0.0, 0.25, LOCAL_LINE_MIN_M).is_empty());
    }

    #[test]
    fn a_bump_above_the_noise_is_found_and_the_noise_is_not() {
        // Pseudo-random noise of 1 mm RMS (a uniform sequence scaled) with a 6 mm bump 3 m long at 500 m.
        let mut state = 12345u64;
        let mut noise = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.001 * 12f64.sqrt()
        };
        let r: Vec<f64> = (0..8000)
            .map(|i| {
                let x = i as f64 * 0.25;
                let u = (x - 500.0) / 1.5;
                noise() + if u.abs() < 1.0 { 0.006 * 0.5 * (1.0 + (std::f64::consts::PI * u).cos()) } else { 0.0 }
            })
            .collect();
        let a = anomalies(&r, 0.0, 0.25, 0.001, 1.0, 4.0, 5e-4);
        assert_eq!(a.len(), 1, "{a:?}");
        assert!(a[0].locations_m[0] < 500.0 && a[0].locations_m[1] > 500.0);
        assert!((a[0].peak_mm - 6.0).abs() < 1.5 && (a[0].peak_at_m - 500.0).abs() < 0.75, "{:?}", a[0]);
        assert_eq!(a[0].shape, "bump");
    }
}
