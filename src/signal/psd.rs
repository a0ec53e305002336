//! Power spectral density of an irregularity signal: Yule-Walker AR (the paper's choice, MATLAB `pyulear`
//! convention), Welch and the periodogram beside it.
//!
//! Units: the signal in m sampled every `dx_m`; spatial frequency in 1/m; one-sided PSD in m^2/(1/m), whose
//! integral over 0..1/(2 dx) is the signal's variance. DC and Nyquist are not doubled.

use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};

/// Frequencies at which a PSD is given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "grid")]
pub enum FrequencyGrid {
    /// `k / (nfft dx)` for `k = 0..=nfft/2`; `nfft: None` is MATLAB's `max(256, 2^nextpow2(n))`.
    Fft { nfft: Option<usize> },
    /// `count` frequencies evenly spaced from `from` to `to` (1/m).
    Linear { from: f64, to: f64, count: usize },
    /// `count` frequencies evenly spaced in log from `from` to `to` (1/m).
    Log { from: f64, to: f64, count: usize },
}

impl Default for FrequencyGrid {
    fn default() -> Self {
        FrequencyGrid::Fft { nfft: None }
    }
}

impl FrequencyGrid {
    /// The frequencies (1/m) for a signal of `n` samples every `dx_m`.
    pub fn frequencies(&self, n: usize, dx_m: f64) -> Vec<f64> {
        match *self {
            FrequencyGrid::Fft { nfft } => {
                let nfft = nfft.unwrap_or_else(|| n.next_power_of_two().max(256));
                (0..=nfft / 2).map(|k| k as f64 / (nfft as f64 * dx_m)).collect()
            }
            FrequencyGrid::Linear { from, to, count } => {
                (0..count).map(|k| from + (to - from) * k as f64 / (count.max(2) - 1) as f64).collect()
            }
            FrequencyGrid::Log { from, to, count } => {
                let (a, b) = (from.ln(), to.ln());
                (0..count).map(|k| (a + (b - a) * k as f64 / (count.max(2) - 1) as f64).exp()).collect()
            }
        }
    }
}

/// A one-sided PSD.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spectrum {
    /// Spatial frequency, 1/m.
    pub f: Vec<f64>,
    /// PSD, m^2/(1/m).
    pub psd: Vec<f64>,
}

/// An AR model fitted by Yule-Walker: `x_t = sum_k phi_k x_{t-k} + e_t`, `var(e) = sigma2`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArModel {
    pub phi: Vec<f64>,
    /// Innovation variance, m^2.
    pub sigma2: f64,
    /// Sampling interval, m.
    pub dx_m: f64,
    /// Prewhitening coefficient `rho` the model was fitted after (`y_t = x_t - rho x_{t-1}`; 0: none). The
    /// PSD divides the model's spectrum by `|1 - rho exp(-i w)|^2` to return to the signal's.
    #[serde(default)]
    pub prewhiten: f64,
}

/// Order suggestions from the Levinson-Durbin prediction errors up to the maximum order tried.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrderCriteria {
    pub aic: usize,
    pub fpe: usize,
    pub mdl: usize,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PsdError {
    #[error("AR order {order} needs more than {order} samples; the signal has {n}")]
    OrderTooHigh { order: usize, n: usize },
    #[error("AR order {order} needs stretches of more than {order} samples; the shortest of them has {n}")]
    StretchTooShort { order: usize, n: usize },
    #[error("the signal is constant: its autocorrelation is zero and it has no spectrum")]
    Constant,
    #[error("segment length {segment} is invalid for {n} samples; expected 2..={n}")]
    BadSegment { segment: usize, n: usize },
}

/// Biased autocovariance `r_k = (1/n) sum_t x_t x_{t+k}` of the mean-removed signal, `k = 0..=max_lag`.
pub fn autocovariance(x: &[f64], max_lag: usize) -> Vec<f64> {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let c: Vec<f64> = x.iter().map(|v| v - mean).collect();
    (0..=max_lag.min(n.saturating_sub(1))).map(|k| dot(&c[..n - k], &c[k..]) / n as f64).collect()
}

/// Dot product with eight running sums (the compiler vectorises it; a single running sum is one long chain
/// of dependent additions). The order of additions is fixed, so results are the same on every platform.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            acc[i] += x[i] * y[i];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

thread_local! {
    /// FFT plans (and their twiddle factors) are reused across calls on this thread.
    static PLANNER: std::cell::RefCell<RealFftPlanner<f64>> = std::cell::RefCell::new(RealFftPlanner::new());
}

fn forward_plan(n: usize) -> std::sync::Arc<dyn realfft::RealToComplex<f64>> {
    PLANNER.with(|p| p.borrow_mut().plan_fft_forward(n))
}

/// Levinson-Durbin on autocovariances `r`: the AR coefficients of order `r.len() - 1` and the prediction
/// error variance of every order `0..=p`.
pub fn levinson(r: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let p = r.len() - 1;
    let mut phi = vec![0.0; p];
    let mut previous = vec![0.0; p];
    let mut errors = Vec::with_capacity(p + 1);
    let mut e = r[0];
    errors.push(e);
    for m in 0..p {
        let acc: f64 = (0..m).map(|j| phi[j] * r[m - j]).sum();
        let k = (r[m + 1] - acc) / e;
        previous[..m].copy_from_slice(&phi[..m]);
        for j in 0..m {
            phi[j] = previous[j] - k * previous[m - 1 - j];
        }
        phi[m] = k;
        e *= 1.0 - k * k;
        errors.push(e);
    }
    (phi, errors)
}

/// Yule-Walker AR model of order `order` (biased autocovariance, mean removed; statsmodels `method="mle"`),
/// and the AIC, FPE and MDL order suggestions up to `order`.
pub fn yule_walker(x: &[f64], dx_m: f64, order: usize) -> Result<(ArModel, OrderCriteria), PsdError> {
    yule_walker_segments(&[x], dx_m, order)
}

/// Yule-Walker over separate stretches of one process (a block bootstrap's blocks): the autocovariance sums
/// the lag products within each stretch, never across a join, over the samples of all (one mean removed from
/// all). One stretch is [`yule_walker`].
pub fn yule_walker_segments(
    segments: &[&[f64]],
    dx_m: f64,
    order: usize,
) -> Result<(ArModel, OrderCriteria), PsdError> {
    let n = check_stretches(segments, order)?;
    let mean = segments.iter().map(|s| s.iter().sum::<f64>()).sum::<f64>() / n as f64;
    let centred: Vec<Vec<f64>> = segments.iter().map(|s| s.iter().map(|v| v - mean).collect()).collect();
    let r: Vec<f64> =
        (0..=order).map(|k| centred.iter().map(|c| dot(&c[..c.len() - k], &c[k..])).sum::<f64>() / n as f64).collect();
    if r[0] <= 0.0 {
        return Err(PsdError::Constant);
    }
    let (phi, errors) = levinson(&r);
    let criteria = order_criteria(&errors, n);
    Ok((ArModel { phi, sigma2: errors[order], dx_m, prewhiten: 0.0 }, criteria))
}

/// Samples in all stretches, each of which must be longer than `order`.
fn check_stretches(segments: &[&[f64]], order: usize) -> Result<usize, PsdError> {
    let shortest = segments.iter().map(|s| s.len()).min().unwrap_or(0);
    match segments {
        [one] if order >= one.len() => Err(PsdError::OrderTooHigh { order, n: one.len() }),
        _ if order >= shortest => Err(PsdError::StretchTooShort { order, n: shortest }),
        _ => Ok(segments.iter().map(|s| s.len()).sum()),
    }
}

/// Yule-Walker after prewhitening with `y_t = x_t - rho x_{t-1}` (0 < rho <= 1; 1 is the first difference).
/// A PSD that falls by many decades (Table 1's third band: eight) exceeds the dynamic range of a plain
/// Yule-Walker estimate, whose biased autocorrelation leaks the steep low frequencies into the high ones;
/// prewhitening flattens the spectrum first and [`ArModel::psd_at`] divides the filter back out. It trades
/// accuracy at the lowest frequencies for the highest (docs/validation.md, band fit).
pub fn yule_walker_prewhitened(
    x: &[f64],
    dx_m: f64,
    order: usize,
    rho: f64,
) -> Result<(ArModel, OrderCriteria), PsdError> {
    ar_model(x, dx_m, &ArSettings { method: ArMethod::YuleWalker, order, prewhiten: rho })
}

/// Which AR estimator fits the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ArMethod {
    /// Burg (MATLAB `arburg`/`pburg`): reflection coefficients that minimise the forward and backward
    /// prediction errors over the data, with nothing assumed outside the record. The default: its spectrum
    /// keeps the many decades of the paper's Table 1 that a Yule-Walker estimate cannot (docs/validation.md).
    #[default]
    Burg,
    /// Yule-Walker (MATLAB `pyulear`, the paper's): Levinson-Durbin on the biased autocovariance, whose
    /// implied zero data outside the record leaks power from steep low frequencies into the high ones.
    YuleWalker,
}

/// How an AR spectrum is estimated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ArSettings {
    pub method: ArMethod,
    /// AR order.
    pub order: usize,
    /// Prewhitening coefficient `rho` (`y_t = x_t - rho x_{t-1}` before the estimate, divided back out of the
    /// PSD; 0: none, 1: the first difference).
    pub prewhiten: f64,
}

impl Default for ArSettings {
    /// Burg of order 100 (the paper's order), no prewhitening.
    fn default() -> Self {
        ArSettings { method: ArMethod::Burg, order: 100, prewhiten: 0.0 }
    }
}

/// The AR model of `x` (sampled every `dx_m`) that `settings` ask for, with the AIC, FPE and MDL order
/// suggestions up to its order.
pub fn ar_model(x: &[f64], dx_m: f64, settings: &ArSettings) -> Result<(ArModel, OrderCriteria), PsdError> {
    ar_model_segments(&[x], dx_m, settings)
}

/// [`ar_model`] over separate stretches of one process: every sum of the estimator stays within a stretch
/// (prewhitening too), so a join adds nothing to the spectrum.
pub fn ar_model_segments(
    segments: &[&[f64]],
    dx_m: f64,
    settings: &ArSettings,
) -> Result<(ArModel, OrderCriteria), PsdError> {
    let rho = settings.prewhiten;
    let filtered: Vec<Vec<f64>>;
    let plain: Vec<&[f64]>;
    let y: &[&[f64]] = if rho == 0.0 {
        segments
    } else {
        filtered = segments.iter().map(|x| x.windows(2).map(|w| w[1] - rho * w[0]).collect()).collect();
        plain = filtered.iter().map(Vec::as_slice).collect();
        &plain
    };
    let (model, criteria) = match settings.method {
        ArMethod::Burg => burg_segments(y, dx_m, settings.order)?,
        ArMethod::YuleWalker => yule_walker_segments(y, dx_m, settings.order)?,
    };
    Ok((ArModel { prewhiten: rho, ..model }, criteria))
}

/// The AIC, FPE and MDL orders from the prediction-error variances of orders `0..=p` of `n` samples.
fn order_criteria(errors: &[f64], n: usize) -> OrderCriteria {
    let nf = n as f64;
    let argmin = |score: &dyn Fn(usize, f64) -> f64| {
        (0..errors.len()).min_by(|&a, &b| score(a, errors[a]).total_cmp(&score(b, errors[b]))).unwrap_or(0)
    };
    OrderCriteria {
        aic: argmin(&|p, e| nf * e.ln() + 2.0 * p as f64),
        fpe: argmin(&|p, e| e * (nf + p as f64 + 1.0) / (nf - p as f64 - 1.0)),
        mdl: argmin(&|p, e| nf * e.ln() + p as f64 * nf.ln()),
    }
}

/// Burg's AR model of order `order` (mean removed; MATLAB `arburg`): at each order the reflection coefficient
/// `k = -2 sum f_t b_(t-1) / sum (f_t^2 + b_(t-1)^2)` of the forward and backward prediction errors, the
/// polynomial updated as in Levinson-Durbin, and the error variance `E_m = E_(m-1) (1 - k^2)` from
/// `E_0 = sum x^2 / n` (MATLAB's; statsmodels' `burg` gives the same coefficients, tests/psd.rs).
pub fn burg(x: &[f64], dx_m: f64, order: usize) -> Result<(ArModel, OrderCriteria), PsdError> {
    burg_segments(&[x], dx_m, order)
}

/// Burg over separate stretches of one process (Burg for segments, de Waele and Broersen 2003): each
/// reflection coefficient from the forward and backward errors of every stretch, no error pairing samples
/// across a join; one mean removed from all, `E_0` over all samples. One stretch is [`burg`].
pub fn burg_segments(segments: &[&[f64]], dx_m: f64, order: usize) -> Result<(ArModel, OrderCriteria), PsdError> {
    let n = check_stretches(segments, order)?;
    let mean = segments.iter().map(|s| s.iter().sum::<f64>()).sum::<f64>() / n as f64;
    // Forward errors at time t in `fwd[t]`; after m orders the backward error at time t sits in
    // `bwd[t - m]`, so each update pairs `fwd[t]` with `bwd[t - 1 - m]` element by element (vectorised).
    let mut fwd: Vec<Vec<f64>> = segments.iter().map(|x| x.iter().map(|v| v - mean).collect()).collect();
    let mut bwd = fwd.clone();
    let mut e = fwd.iter().map(|f| dot(f, f)).sum::<f64>() / n as f64;
    if e <= 0.0 {
        return Err(PsdError::Constant);
    }
    let mut a = vec![0.0; order];
    let mut previous = vec![0.0; order];
    let mut errors = Vec::with_capacity(order + 1);
    errors.push(e);
    for m in 0..order {
        let (mut num, mut den) = (0.0, 0.0);
        for (f, b) in fwd.iter().zip(&bwd) {
            let (cross, power) = cross_and_power(&f[m + 1..], &b[..f.len() - 1 - m]);
            num += cross;
            den += power;
        }
        let k = if den > 0.0 { -2.0 * num / den } else { 0.0 };
        for (f, b) in fwd.iter_mut().zip(bwd.iter_mut()) {
            let len = f.len();
            for (fi, bi) in f[m + 1..].iter_mut().zip(b[..len - 1 - m].iter_mut()) {
                let (fo, bo) = (*fi, *bi);
                *fi = fo + k * bo;
                *bi = bo + k * fo;
            }
        }
        previous[..m].copy_from_slice(&a[..m]);
        for j in 0..m {
            a[j] = previous[j] + k * previous[m - 1 - j];
        }
        a[m] = k;
        e *= 1.0 - k * k;
        errors.push(e);
    }
    let phi = a.iter().map(|v| -v).collect();
    Ok((ArModel { phi, sigma2: e, dx_m, prewhiten: 0.0 }, order_criteria(&errors, n)))
}

/// `(sum f b, sum f^2 + b^2)` with eight running sums each, in a fixed order (see [`dot`]).
fn cross_and_power(f: &[f64], b: &[f64]) -> (f64, f64) {
    let (mut cross, mut power) = ([0.0; 8], [0.0; 8]);
    let (cf, cb) = (f.chunks_exact(8), b.chunks_exact(8));
    let (rf, rb) = (cf.remainder(), cb.remainder());
    for (x, y) in cf.zip(cb) {
        for i in 0..8 {
            cross[i] += x[i] * y[i];
            power[i] += x[i] * x[i] + y[i] * y[i];
        }
    }
    let sum = |a: [f64; 8]| ((a[0] + a[4]) + (a[1] + a[5])) + ((a[2] + a[6]) + (a[3] + a[7]));
    let tail_cross: f64 = rf.iter().zip(rb).map(|(x, y)| x * y).sum();
    let tail_power: f64 = rf.iter().zip(rb).map(|(x, y)| x * x + y * y).sum();
    (sum(cross) + tail_cross, sum(power) + tail_power)
}

impl ArModel {
    /// One-sided PSD at `f` (1/m): `2 sigma2 dx / |1 - sum phi_k exp(-i 2 pi f k dx)|^2`, not doubled at DC
    /// and Nyquist (MATLAB `pyulear`).
    pub fn psd_at(&self, f: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f * self.dx_m;
        let (mut re, mut im) = (1.0, 0.0);
        for (k, p) in self.phi.iter().enumerate() {
            let (s, c) = libm::sincos(w * (k + 1) as f64);
            re -= p * c;
            im += p * s;
        }
        let nyquist = 0.5 / self.dx_m;
        let sides = if f == 0.0 || (f - nyquist).abs() <= 1e-12 * nyquist { 1.0 } else { 2.0 };
        sides * self.sigma2 * self.dx_m / (re * re + im * im) / self.prewhitening_gain(f)
    }

    /// `|1 - rho exp(-i 2 pi f dx)|^2`, 1 without prewhitening.
    fn prewhitening_gain(&self, f: f64) -> f64 {
        let rho = self.prewhiten;
        if rho == 0.0 {
            return 1.0;
        }
        1.0 - 2.0 * rho * libm::cos(2.0 * std::f64::consts::PI * f * self.dx_m) + rho * rho
    }

    pub fn spectrum(&self, f: &[f64]) -> Spectrum {
        Spectrum { f: f.to_vec(), psd: f.iter().map(|&f| self.psd_at(f)).collect() }
    }

    /// The PSD on a grid: on an FFT grid `|A(f_k)|^2` comes from one real FFT of the zero-padded polynomial
    /// `[1, -phi_1, ..., -phi_p]` (O(nfft log nfft) instead of O(nfft p) sines); other grids evaluate directly.
    pub fn spectrum_on(&self, grid: &FrequencyGrid, n: usize) -> Spectrum {
        let FrequencyGrid::Fft { nfft } = *grid else {
            return self.spectrum(&grid.frequencies(n, self.dx_m));
        };
        let nfft = nfft.unwrap_or_else(|| n.next_power_of_two().max(256));
        if nfft <= self.phi.len() {
            return self.spectrum(&grid.frequencies(n, self.dx_m));
        }
        let fft = forward_plan(nfft);
        let mut input = fft.make_input_vec();
        input[0] = 1.0;
        for (slot, p) in input[1..].iter_mut().zip(&self.phi) {
            *slot = -p;
        }
        let mut output = fft.make_output_vec();
        fft.process(&mut input, &mut output).expect("buffer sizes from the plan");
        let last = output.len() - 1;
        let psd = output
            .iter()
            .enumerate()
            .map(|(k, a)| {
                let sides = if k == 0 || (k == last && nfft.is_multiple_of(2)) { 1.0 } else { 2.0 };
                let f = k as f64 / (nfft as f64 * self.dx_m);
                sides * self.sigma2 * self.dx_m / a.norm_sqr() / self.prewhitening_gain(f)
            })
            .collect();
        Spectrum { f: grid.frequencies(n, self.dx_m), psd }
    }
}

/// Welch's PSD: periodic Hann segments of `segment` samples, 50 % overlap, each segment's mean removed,
/// averaged (scipy `welch(x, fs, window="hann", nperseg=segment, noverlap=segment // 2)`).
pub fn welch(x: &[f64], dx_m: f64, segment: usize) -> Result<Spectrum, PsdError> {
    let n = x.len();
    if segment < 2 || segment > n {
        return Err(PsdError::BadSegment { segment, n });
    }
    let window: Vec<f64> =
        (0..segment).map(|i| 0.5 - 0.5 * libm::cos(2.0 * std::f64::consts::PI * i as f64 / segment as f64)).collect();
    let step = segment - segment / 2;
    let starts: Vec<usize> = (0..).map(|k| k * step).take_while(|s| s + segment <= n).collect();
    let mut acc = vec![0.0; segment / 2 + 1];
    let fft = forward_plan(segment);
    let mut input = fft.make_input_vec();
    let mut output = fft.make_output_vec();
    for &s in &starts {
        let seg = &x[s..s + segment];
        let mean = seg.iter().sum::<f64>() / segment as f64;
        for ((o, v), w) in input.iter_mut().zip(seg).zip(&window) {
            *o = (v - mean) * w;
        }
        fft.process(&mut input, &mut output).expect("buffer sizes from the plan");
        for (a, c) in acc.iter_mut().zip(&output) {
            *a += c.norm_sqr();
        }
    }
    let fs = 1.0 / dx_m;
    let scale = 1.0 / (fs * window.iter().map(|w| w * w).sum::<f64>() * starts.len() as f64);
    Ok(one_sided(acc, scale, segment, dx_m))
}

/// The periodogram (rectangular window, mean removed; scipy `periodogram(x, fs)`).
pub fn periodogram(x: &[f64], dx_m: f64) -> Result<Spectrum, PsdError> {
    let n = x.len();
    if n < 2 {
        return Err(PsdError::BadSegment { segment: n, n });
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let fft = forward_plan(n);
    let mut input: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let mut output = fft.make_output_vec();
    fft.process(&mut input, &mut output).expect("buffer sizes from the plan");
    let power: Vec<f64> = output.iter().map(|c| c.norm_sqr()).collect();
    Ok(one_sided(power, dx_m / n as f64, n, dx_m))
}

/// Scales two-sided bin powers to a one-sided density (DC and, for even lengths, Nyquist not doubled).
fn one_sided(mut power: Vec<f64>, scale: f64, n: usize, dx_m: f64) -> Spectrum {
    let last = power.len() - 1;
    for (k, p) in power.iter_mut().enumerate() {
        let doubled = k != 0 && !(n.is_multiple_of(2) && k == last);
        *p *= if doubled { 2.0 * scale } else { scale };
    }
    Spectrum { f: (0..power.len()).map(|k| k as f64 / (n as f64 * dx_m)).collect(), psd: power }
}
