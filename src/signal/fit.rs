//! Band-wise power-law fit `S(f) = a / f^b` of a PSD, with the goodness-of-fit statistics and 95 % bounds
//! that MATLAB's `fit` reports (dfe = n - m, adj R2 = 1 - SSE (n-1) / (SST dfe), RMSE = sqrt(SSE / dfe)).
//!
//! Two scales. `LogLog` (default): linear least squares of `ln S = ln a - b ln f`; statistics in that space.
//! `Linear` (the paper's): nonlinear least squares of `S - a f^-b`, Levenberg-Marquardt started from the
//! log-log fit; statistics on the linear scale. A linear-scale fit is dominated by the few largest PSD values,
//! which is why it is not the default (see tests/fit.rs).

use serde::{Deserialize, Serialize};

use super::psd::Spectrum;
use super::stats::student_t_quantile;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FitScale {
    #[default]
    LogLog,
    Linear,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FitSettings {
    /// Band edges, 1/m, increasing: band 0 is `f <= e0`, then `e0 < f < e1`, ..., the last `f >= e_last`.
    pub edges: Vec<f64>,
    pub scale: FitScale,
    /// Frequencies used, 1/m (inclusive); `None` uses every f > 0 of the spectrum.
    pub f_range: Option<(f64, f64)>,
    /// Make neighbouring bands meet at their edges: one continuous piecewise-linear fit in log-log space
    /// (log-log scale only). Per-band statistics are then those of the joint fit restricted to the band.
    pub continuous: bool,
    /// What the 95 % bounds of `a` and `b` account for.
    pub bounds: Bounds,
}

/// What the 95 % confidence bounds account for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case", tag = "bounds")]
pub enum Bounds {
    /// MATLAB `fit`'s: every PSD value an independent observation. A PSD estimate on a fine grid is far
    /// smoother than that (neighbouring values of an AR spectrum are nearly equal), so these bounds are much
    /// too narrow: over 100 round trips from Table 1 they covered the true b in 0 to 99 of 100 (tests/fit.rs).
    #[default]
    Independent,
    /// Also the information a record of `samples` samples every `dx_m` holds about the line in each band: a
    /// Gaussian record has one independent spectral value per Fourier frequency `k / (samples dx_m)`, each with
    /// the variance of the log of a two-degree-of-freedom chi-square, `pi^2 / 6` (log-periodogram regression,
    /// Geweke and Porter-Hudak 1983). The standard errors of that regression over the band's Fourier
    /// frequencies are added in quadrature to the fit's own (which measure how far the estimate departs from a
    /// power law), and the t quantile takes the Fourier frequencies' degrees of freedom. Fewer than three
    /// Fourier frequencies in a band give infinite bounds.
    Record { samples: usize, dx_m: f64 },
}

impl Default for FitSettings {
    /// The paper's bands (edges 0.04 and 0.08 1/m), log-log scale, MATLAB's bounds.
    fn default() -> Self {
        FitSettings {
            edges: vec![0.04, 0.08],
            scale: FitScale::LogLog,
            f_range: None,
            continuous: false,
            bounds: Bounds::Independent,
        }
    }
}

/// Fewest cycles of a wave over the record for its frequency to be fitted: the fit of a record's spectrum starts
/// at `MIN_CYCLES / (samples dx)`.
pub const MIN_CYCLES: f64 = 10.0;

impl FitSettings {
    /// The paper's bands for a record of `samples` samples every `dx_m` (m): the fit starts at the frequency the
    /// record holds [`MIN_CYCLES`] cycles of, and the bounds add the record's information
    /// ([`Bounds::Record`]). Below that frequency an AR spectrum is the model's extrapolation, not the line's
    /// (flat, as the record's longest waves are few): fitted from the grid's first frequency, a 20 km history
    /// drawn from Table 1 gave band 1 b = 1.38 against 1.54; from 10 cycles, 1.52 (`tests/cli.rs`).
    pub fn for_record(samples: usize, dx_m: f64) -> Self {
        let (lowest, nyquist) = (MIN_CYCLES / (samples as f64 * dx_m), 0.5 / dx_m);
        FitSettings {
            f_range: Some((lowest, nyquist)),
            bounds: Bounds::Record { samples, dx_m },
            ..FitSettings::default()
        }
    }
}

/// One band's fit, with MATLAB's names for the statistics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BandFit {
    pub f_lo: f64,
    pub f_hi: f64,
    pub a: f64,
    pub b: f64,
    /// 95 % confidence bounds (lower, upper). On the log-log scale those of `a` come from `ln a`'s.
    pub a_bounds: (f64, f64),
    pub b_bounds: (f64, f64),
    pub sse: f64,
    pub rsquare: f64,
    pub adjrsquare: f64,
    pub rmse: f64,
    pub dfe: usize,
    /// PSD values in the band.
    pub n: usize,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("band {band} ({f_lo} to {f_hi} 1/m) holds {n} PSD value(s); a two-parameter fit needs at least 3")]
    TooFewPoints { band: usize, f_lo: f64, f_hi: f64, n: usize },
    #[error("band edges must increase and be positive; got {edges:?}")]
    BadEdges { edges: Vec<f64> },
    #[error("PSD value {value} at {f} 1/m is not positive; a power law cannot fit it on the log scale")]
    NotPositive { f: f64, value: f64 },
    #[error("continuous bands are fitted in log-log space only; choose the log-log scale")]
    ContinuousNeedsLogLog,
}

/// Which band `f` belongs to.
fn band_of(f: f64, edges: &[f64]) -> usize {
    match edges.iter().position(|&e| f <= e) {
        None => edges.len(),
        Some(0) => 0,
        Some(j) if f == edges[j] => j + 1,
        Some(j) => j,
    }
}

/// Fits every band of `spectrum`.
pub fn fit_bands(spectrum: &Spectrum, settings: &FitSettings) -> Result<Vec<BandFit>, FitError> {
    let edges = &settings.edges;
    if edges.iter().any(|e| !(e.is_finite() && *e > 0.0)) || edges.windows(2).any(|w| w[1] <= w[0]) {
        return Err(FitError::BadEdges { edges: edges.clone() });
    }
    let (lo, hi) = settings.f_range.unwrap_or((f64::MIN_POSITIVE, f64::INFINITY));
    let mut bands: Vec<(Vec<f64>, Vec<f64>)> = vec![(Vec::new(), Vec::new()); edges.len() + 1];
    for (&f, &s) in spectrum.f.iter().zip(&spectrum.psd) {
        if f > 0.0 && f >= lo && f <= hi {
            let band = &mut bands[band_of(f, edges)];
            band.0.push(f);
            band.1.push(s);
        }
    }
    let limits = |k: usize, f: &[f64]| {
        let f_lo = if k == 0 { f.first().copied().unwrap_or(0.0) } else { edges[k - 1] };
        let f_hi = if k == edges.len() { f.last().copied().unwrap_or(f64::INFINITY) } else { edges[k] };
        (f_lo, f_hi)
    };
    for (k, (f, s)) in bands.iter().enumerate() {
        let (f_lo, f_hi) = limits(k, f);
        if f.len() < 3 {
            return Err(FitError::TooFewPoints { band: k, f_lo, f_hi, n: f.len() });
        }
        if let Some((&f, &value)) = f.iter().zip(s).find(|(_, v)| v.is_nan() || **v <= 0.0) {
            return Err(FitError::NotPositive { f, value });
        }
    }
    if settings.continuous {
        if settings.scale != FitScale::LogLog {
            return Err(FitError::ContinuousNeedsLogLog);
        }
        let fits = continuous_log_log(&bands, edges);
        return Ok(fits
            .into_iter()
            .enumerate()
            .map(|(k, fit)| {
                let (f_lo, f_hi) = limits(k, &bands[k].0);
                widen(BandFit { f_lo, f_hi, ..fit }, k, edges, (lo, hi), settings)
            })
            .collect());
    }
    Ok(bands
        .iter()
        .enumerate()
        .map(|(k, (f, s))| {
            let (f_lo, f_hi) = limits(k, f);
            let fit = match settings.scale {
                FitScale::LogLog => log_log(f, s),
                FitScale::Linear => linear(f, s),
            };
            widen(BandFit { f_lo, f_hi, ..fit }, k, edges, (lo, hi), settings)
        })
        .collect())
}

/// `fit` (band `k`) with its bounds widened by the record's information ([`Bounds::Record`]).
fn widen(fit: BandFit, k: usize, edges: &[f64], (lo, hi): (f64, f64), settings: &FitSettings) -> BandFit {
    let Bounds::Record { samples, dx_m } = settings.bounds else {
        return fit;
    };
    // ln f at the record's Fourier frequencies in this band and in the fitted range.
    let df = 1.0 / (samples as f64 * dx_m);
    let below = if k == 0 { lo } else { lo.max(edges[k - 1]) };
    let above = if k == edges.len() { hi } else { hi.min(edges[k]) };
    let first = ((below / df).floor() as usize).max(1);
    let last = ((above / df).ceil().min(1e15) as usize).min(samples / 2);
    let x: Vec<f64> = (first..=last)
        .map(|j| j as f64 * df)
        .filter(|&f| f >= lo && f <= hi && band_of(f, edges) == k)
        .map(f64::ln)
        .collect();
    let infinite = ((f64::NEG_INFINITY, f64::INFINITY), (f64::NEG_INFINITY, f64::INFINITY));
    let (a_bounds, b_bounds) = if x.len() < 3 {
        infinite
    } else {
        let n = x.len() as f64;
        let mx = x.iter().sum::<f64>() / n;
        let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
        let v = std::f64::consts::PI * std::f64::consts::PI / 6.0;
        let (var_slope, var_intercept) = (v / sxx, v * (1.0 / n + mx * mx / sxx));
        // The fit's own standard errors, back from its bounds (t quantile of its dfe).
        let t_fit = student_t_quantile(0.975, fit.dfe as f64);
        let t = student_t_quantile(0.975, n - 2.0);
        let se_b = ((fit.b_bounds.1 - fit.b_bounds.0) / (2.0 * t_fit)).hypot(var_slope.sqrt());
        let b_bounds = (fit.b - t * se_b, fit.b + t * se_b);
        let a_bounds = match settings.scale {
            // ln a's bounds are symmetric about ln a.
            FitScale::LogLog => {
                let se = ((fit.a_bounds.1 / fit.a_bounds.0).ln() / (2.0 * t_fit)).hypot(var_intercept.sqrt());
                ((fit.a.ln() - t * se).exp(), (fit.a.ln() + t * se).exp())
            }
            // a's standard error in a's units: the record's term is that of ln a times a.
            FitScale::Linear => {
                let se = ((fit.a_bounds.1 - fit.a_bounds.0) / (2.0 * t_fit)).hypot(fit.a * var_intercept.sqrt());
                (fit.a - t * se, fit.a + t * se)
            }
        };
        (a_bounds, b_bounds)
    };
    BandFit { a_bounds, b_bounds, ..fit }
}

/// One continuous piecewise-linear fit of `ln S` against `ln f` with hinges at the edges:
/// `y = c + s0 x + sum_j d_j max(0, x - ln e_j)`. Band k then has slope `s0 + d_1 + ... + d_k` and intercept
/// `c - sum_{j<=k} d_j ln e_j`; their bounds come from the joint covariance.
fn continuous_log_log(bands: &[(Vec<f64>, Vec<f64>)], edges: &[f64]) -> Vec<BandFit> {
    let hinges: Vec<f64> = edges.iter().map(|e| e.ln()).collect();
    let p = hinges.len() + 2;
    let row = |x: f64| {
        let mut r = vec![1.0, x];
        r.extend(hinges.iter().map(|h| (x - h).max(0.0)));
        r
    };
    let mut xtx = vec![vec![0.0; p]; p];
    let mut xty = vec![0.0; p];
    let mut total = 0;
    for (f, s) in bands {
        for (fi, si) in f.iter().zip(s) {
            let (r, y) = (row(fi.ln()), si.ln());
            for i in 0..p {
                xty[i] += r[i] * y;
                for j in 0..p {
                    xtx[i][j] += r[i] * r[j];
                }
            }
            total += 1;
        }
    }
    let inverse = invert(xtx);
    let theta: Vec<f64> = (0..p).map(|i| (0..p).map(|j| inverse[i][j] * xty[j]).sum()).collect();
    let predict = |x: f64| row(x).iter().zip(&theta).map(|(r, t)| r * t).sum::<f64>();
    let sse_total: f64 =
        bands.iter().flat_map(|(f, s)| f.iter().zip(s).map(|(fi, si)| (si.ln() - predict(fi.ln())).powi(2))).sum();
    let dfe_total = total - p;
    let s2 = sse_total / dfe_total as f64;
    let t = student_t_quantile(0.975, dfe_total as f64);
    let variance =
        |g: &[f64]| (0..p).map(|i| (0..p).map(|j| g[i] * inverse[i][j] * g[j]).sum::<f64>()).sum::<f64>() * s2;
    bands
        .iter()
        .enumerate()
        .map(|(k, (f, s))| {
            let mut g_slope = vec![0.0; p];
            let mut g_intercept = vec![0.0; p];
            g_slope[1] = 1.0;
            g_intercept[0] = 1.0;
            for j in 0..k {
                g_slope[2 + j] = 1.0;
                g_intercept[2 + j] = -hinges[j];
            }
            let slope: f64 = g_slope.iter().zip(&theta).map(|(g, t)| g * t).sum();
            let intercept: f64 = g_intercept.iter().zip(&theta).map(|(g, t)| g * t).sum();
            let (se_slope, se_intercept) = (variance(&g_slope).sqrt(), variance(&g_intercept).sqrt());
            let y: Vec<f64> = s.iter().map(|v| v.ln()).collect();
            let sse: f64 = f.iter().zip(&y).map(|(fi, yi)| (yi - predict(fi.ln())).powi(2)).sum();
            with_statistics(&y, sse, power_law_from_line(intercept, slope, se_intercept, se_slope, t))
        })
        .collect()
}

/// Gauss-Jordan inverse with partial pivoting of a small symmetric positive definite matrix.
fn invert(mut a: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
    let n = a.len();
    let mut inv: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| f64::from(u8::from(i == j))).collect()).collect();
    for c in 0..n {
        let pivot = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs())).unwrap_or(c);
        a.swap(c, pivot);
        inv.swap(c, pivot);
        let d = a[c][c];
        for j in 0..n {
            a[c][j] /= d;
            inv[c][j] /= d;
        }
        for r in 0..n {
            if r != c {
                let factor = a[r][c];
                for j in 0..n {
                    a[r][j] -= factor * a[c][j];
                    inv[r][j] -= factor * inv[c][j];
                }
            }
        }
    }
    inv
}

/// Coefficients and their 95 % bounds, before the goodness-of-fit statistics are added.
struct Coefficients {
    a: f64,
    b: f64,
    a_bounds: (f64, f64),
    b_bounds: (f64, f64),
}

/// `a = exp(intercept)`, `b = -slope` of a line in log-log space; `a`'s bounds are those of the intercept,
/// exponentiated.
fn power_law_from_line(intercept: f64, slope: f64, se_intercept: f64, se_slope: f64, t: f64) -> Coefficients {
    let b = -slope;
    Coefficients {
        a: intercept.exp(),
        b,
        a_bounds: ((intercept - t * se_intercept).exp(), (intercept + t * se_intercept).exp()),
        b_bounds: (b - t * se_slope, b + t * se_slope),
    }
}

/// The band's fit with MATLAB's statistics for two parameters: `y` the observations in the fitted space,
/// `sse` their residual sum of squares. The band's edges are filled in by the caller.
fn with_statistics(y: &[f64], sse: f64, c: Coefficients) -> BandFit {
    let n = y.len();
    let mean = y.iter().sum::<f64>() / n as f64;
    let sst = y.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>();
    let dfe = n - 2;
    BandFit {
        f_lo: 0.0,
        f_hi: 0.0,
        a: c.a,
        b: c.b,
        a_bounds: c.a_bounds,
        b_bounds: c.b_bounds,
        sse,
        rsquare: 1.0 - sse / sst,
        adjrsquare: 1.0 - sse * (n - 1) as f64 / (sst * dfe as f64),
        rmse: (sse / dfe as f64).sqrt(),
        dfe,
        n,
    }
}

fn log_log(f: &[f64], s: &[f64]) -> BandFit {
    let x: Vec<f64> = f.iter().map(|v| v.ln()).collect();
    let y: Vec<f64> = s.iter().map(|v| v.ln()).collect();
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let sse: f64 = x.iter().zip(&y).map(|(a, b)| (b - intercept - slope * a).powi(2)).sum();
    let dfe = x.len() - 2;
    let t = student_t_quantile(0.975, dfe as f64);
    let s2 = sse / dfe as f64;
    let se_slope = (s2 / sxx).sqrt();
    let se_intercept = (s2 * (1.0 / n + mx * mx / sxx)).sqrt();
    with_statistics(&y, sse, power_law_from_line(intercept, slope, se_intercept, se_slope, t))
}

/// Levenberg-Marquardt on `(ln a, b)` (well scaled whatever a's magnitude), from the log-log fit; the
/// covariance is then formed in `(a, b)` at the optimum, as MATLAB and scipy report it.
fn linear(f: &[f64], s: &[f64]) -> BandFit {
    let start = log_log(f, s);
    let ln_f: Vec<f64> = f.iter().map(|v| v.ln()).collect();
    let model = |la: f64, b: f64, i: usize| (la - b * ln_f[i]).exp();
    let cost = |la: f64, b: f64| (0..f.len()).map(|i| (s[i] - model(la, b, i)).powi(2)).sum::<f64>();
    let (mut la, mut b) = (start.a.ln(), start.b);
    let mut lambda = 1e-3;
    let mut current = cost(la, b);
    for _ in 0..500 {
        // J in (ln a, b): d model / d ln a = model, d model / d b = -model ln f.
        let (mut jtj, mut jtr) = ([[0.0; 2]; 2], [0.0; 2]);
        for i in 0..f.len() {
            let m = model(la, b, i);
            let j = [m, -m * ln_f[i]];
            let r = s[i] - m;
            for p in 0..2 {
                jtr[p] += j[p] * r;
                for q in 0..2 {
                    jtj[p][q] += j[p] * j[q];
                }
            }
        }
        let (a11, a12, a22) = (jtj[0][0] * (1.0 + lambda), jtj[0][1], jtj[1][1] * (1.0 + lambda));
        let det = a11 * a22 - a12 * a12;
        let step = [(a22 * jtr[0] - a12 * jtr[1]) / det, (a11 * jtr[1] - a12 * jtr[0]) / det];
        let trial = cost(la + step[0], b + step[1]);
        if trial < current {
            la += step[0];
            b += step[1];
            let converged = (current - trial) <= 1e-15 * current && step[0].abs().max(step[1].abs()) < 1e-12;
            current = trial;
            lambda = (lambda * 0.3).max(1e-12);
            if converged {
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e12 {
                break;
            }
        }
    }
    let a = la.exp();
    let (sse, dfe) = (current, f.len() - 2);
    // Covariance in (a, b): s2 (J'J)^-1 with d/da = f^-b, d/db = -a f^-b ln f.
    let mut jtj = [[0.0; 2]; 2];
    for &lf in &ln_f {
        let g = (-b * lf).exp();
        let j = [g, -a * g * lf];
        for p in 0..2 {
            for q in 0..2 {
                jtj[p][q] += j[p] * j[q];
            }
        }
    }
    let det = jtj[0][0] * jtj[1][1] - jtj[0][1] * jtj[0][1];
    let s2 = sse / dfe as f64;
    let (var_a, var_b) = (s2 * jtj[1][1] / det, s2 * jtj[0][0] / det);
    let t = student_t_quantile(0.975, dfe as f64);
    let bounds = |v: f64, var: f64| (v - t * var.sqrt(), v + t * var.sqrt());
    with_statistics(s, sse, Coefficients { a, b, a_bounds: bounds(a, var_a), b_bounds: bounds(b, var_b) })
}
