//! CEEMDAN: complete ensemble EMD with adaptive noise, in the improved form of Colominas, Schlotthauer and
//! Torres (2014), after Torres et al. (2011).
//!
//! With `M(y) = y - E_1(y)` the local mean (one sifted mode removed) and `E_k(w)` the k-th EMD mode of white
//! noise realisation `w_i`:
//! `r_1 = <M(x + b_0 E_1(w_i))>`, `b_0 = eps std(x) / std(E_1(w_i))`, IMF_1 = x - r_1;
//! `r_k = <M(r_{k-1} + b_{k-1} E_k(w_i))>`, `b_{k-1} = eps std(r_{k-1})`, IMF_k = r_{k-1} - r_k.
//! The IMFs and the last residue add back to `x` exactly (up to rounding) by construction.

use std::sync::Mutex;

use super::eemd::{check, sample_std, EemdError, EemdSettings, RunControl, BLOCK};
use super::emd::{sift, Decomposition, EmdWorkspace};
use super::extrema::find_extrema_into;
use super::noise::standard_normal_into;
use super::parallel::for_each_block_in_order;

/// CEEMDAN takes the same settings as EEMD (`noise` is the paper's epsilon).
pub type CeemdanSettings = EemdSettings;

/// Per-trial noise state: what is left of `w_i` after removing its first `k - 1` modes.
struct NoiseTrial {
    residue: Vec<f64>,
    ws: EmdWorkspace,
}

/// CEEMDAN of `signal`; bit-identical for any `control.threads`.
pub fn ceemdan(signal: &[f64], settings: &CeemdanSettings, control: &RunControl) -> Result<Decomposition, EemdError> {
    check(signal, settings)?;
    let n = signal.len();
    let rows = settings.emd.rows(n);
    let trials = settings.trials;
    let noise: Vec<Mutex<NoiseTrial>> = (0..trials)
        .map(|t| {
            let mut residue = vec![0.0; n];
            standard_normal_into(settings.seed, t as u64, &mut residue);
            Mutex::new(NoiseTrial { residue, ws: EmdWorkspace::default() })
        })
        .collect();
    let blocks = trials.div_ceil(BLOCK);
    let total_work = (rows - 1) * trials;
    let mut imfs: Vec<Vec<f64>> = Vec::with_capacity(rows - 1);
    let mut r_prev = signal.to_vec();
    let mut extrema = (Vec::new(), Vec::new());
    for k in 0..rows - 1 {
        find_extrema_into(&r_prev, &mut extrema.0, &mut extrema.1);
        if extrema.0.len() + extrema.1.len() < 3 {
            break; // the residue is a trend
        }
        let std_r = sample_std(&r_prev);
        let r_in = &r_prev;
        let mut r_next = vec![0.0; n];
        for_each_block_in_order(
            blocks,
            control,
            |b| {
                let mut sum = vec![0.0; n];
                let mut y = vec![0.0; n];
                let mut mode = vec![0.0; n];
                for state in &noise[b * BLOCK..((b + 1) * BLOCK).min(trials)] {
                    let mut trial = state.lock().expect("noise state");
                    let NoiseTrial { residue, ws } = &mut *trial;
                    // E_{k+1}(w_t): the next mode of this noise realisation.
                    mode.copy_from_slice(residue);
                    if sift(&mut mode, &settings.emd, ws) {
                        for (r, m) in residue.iter_mut().zip(&mode) {
                            *r -= m;
                        }
                    } else {
                        mode.fill(0.0);
                    }
                    let beta = if k == 0 {
                        let s = sample_std(&mode);
                        if s > 0.0 {
                            settings.noise * std_r / s
                        } else {
                            0.0
                        }
                    } else {
                        settings.noise * std_r
                    };
                    for ((v, r), m) in y.iter_mut().zip(r_in).zip(&mode) {
                        *v = r + beta * m;
                    }
                    // M(y) = y - E_1(y).
                    mode.copy_from_slice(&y);
                    let sifted = sift(&mut mode, &settings.emd, ws);
                    for ((s, v), m) in sum.iter_mut().zip(&y).zip(&mode) {
                        *s += if sifted { v - m } else { *v };
                    }
                }
                sum
            },
            |b, sum| {
                for (r, s) in r_next.iter_mut().zip(&sum) {
                    *r += s;
                }
                if let Some(progress) = control.progress {
                    progress(k * trials + ((b + 1) * BLOCK).min(trials), total_work);
                }
            },
        )
        .map_err(|done| EemdError::Cancelled { done: k * trials + done * BLOCK, total: total_work })?;
        let scale = 1.0 / trials as f64;
        for r in r_next.iter_mut() {
            *r *= scale;
        }
        imfs.push(r_prev.iter().zip(&r_next).map(|(a, b)| a - b).collect());
        r_prev = r_next;
    }
    imfs.resize(rows - 1, vec![0.0; n]);
    Ok(Decomposition { imfs, residue: r_prev })
}
