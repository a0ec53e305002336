//! EMD, EEMD and CEEMDAN against closed forms, their own invariants, and PyEMD (fixtures made by
//! tests/fixtures/make_emd_fixtures.py).
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::needless_range_loop)] // index loops read like the formulas they check

use cwi_lab::signal::ceemdan::ceemdan;
use cwi_lab::signal::eemd::{eemd, EemdSettings, RunControl};
use cwi_lab::signal::emd::{emd, Decomposition, EmdSettings, SiftStop};
use cwi_lab::signal::extrema::{find_extrema_into, zero_crossings, EndRule};

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

fn sum_rows(d: &Decomposition) -> Vec<f64> {
    d.reconstruct(0..d.imfs.len(), true)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn tones(n: usize) -> Vec<f64> {
    (0..n)
        .map(|t| {
            let t = t as f64;
            (2.0 * std::f64::consts::PI * t / 11.0).sin() + 0.6 * (2.0 * std::f64::consts::PI * t / 57.0).sin()
        })
        .collect()
}

#[test]
fn components_add_back_to_the_input_to_rounding() {
    let s: Vec<f64> = tones(3000).iter().enumerate().map(|(i, v)| v + 1e-3 * i as f64).collect();
    for stop in [SiftStop::default(), SiftStop::S_NUMBER, SiftStop::CAUCHY] {
        for ends in [EndRule::Extrapolate, EndRule::Mirror] {
            let d = emd(&s, &EmdSettings { stop, ends, modes: None });
            assert_eq!(d.imfs.len() + 1, 11, "floor(log2 3000) rows");
            // The residue is the input minus each IMF in turn: only rounding separates the sum from the input.
            assert!(max_abs_diff(&sum_rows(&d), &s) < 1e-12, "{stop:?} {ends:?}");
        }
    }
}

#[test]
fn s_number_imfs_satisfy_the_imf_definition() {
    let s: Vec<f64> = (0..4000)
        .map(|i| {
            let t = i as f64;
            (t / 7.0).sin() + 0.8 * (t / 31.0 + (t / 400.0).sin()).sin() + 0.5 * (t / 150.0).cos()
        })
        .collect();
    let d = emd(&s, &EmdSettings { stop: SiftStop::S_NUMBER, ..Default::default() });
    let (mut max, mut min) = (Vec::new(), Vec::new());
    let mut checked = 0;
    for (k, imf) in d.imfs.iter().enumerate() {
        find_extrema_into(imf, &mut max, &mut min);
        if max.len() + min.len() < 3 {
            continue; // an all-zero row after the trend was reached
        }
        let (e, z) = (max.len() + min.len(), zero_crossings(imf));
        assert!(e.abs_diff(z) <= 1, "IMF {}: {e} extrema, {z} zero crossings", k + 1);
        checked += 1;
    }
    assert!(checked >= 4);
}

#[test]
fn a_trend_gives_one_component() {
    let s: Vec<f64> = (0..1000).map(|i| 0.002 * (i as f64).powi(2) - 3.0 * i as f64).collect();
    let d = emd(&s, &EmdSettings::default());
    assert!(d.imfs.iter().all(|imf| imf.iter().all(|&v| v == 0.0)));
    assert_eq!(d.residue, s);
}

#[test]
fn well_separated_tones_come_apart() {
    let n = 4000;
    let fast: Vec<f64> = (0..n).map(|t| (2.0 * std::f64::consts::PI * t as f64 / 12.0).sin()).collect();
    let slow: Vec<f64> = (0..n).map(|t| 2.0 * (2.0 * std::f64::consts::PI * t as f64 / 230.0).sin()).collect();
    let s: Vec<f64> = fast.iter().zip(&slow).map(|(a, b)| a + b).collect();
    // Away from the ends (two slow periods on each side), where the end rules differ.
    let inner = 460..n - 460;
    for ends in [EndRule::Extrapolate, EndRule::Mirror] {
        let d = emd(&s, &EmdSettings { ends, ..Default::default() });
        let r = correlation(&d.imfs[0][inner.clone()], &fast[inner.clone()]);
        assert!(r > 0.99, "{ends:?}: {r}");
        // The slow tone lands in one of the next IMFs (which one depends on sifting); take the best.
        let best = d.imfs[1..]
            .iter()
            .map(|imf| correlation(&imf[inner.clone()], &slow[inner.clone()]))
            .fold(f64::MIN, f64::max);
        assert!(best > 0.99, "{ends:?}: {best}");
    }
}

/// PyEMD's EMD output for one fixture signal.
fn pyemd(name: &str) -> (Vec<f64>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(format!("tests/fixtures/pyemd_{name}.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let floats = |a: &serde_json::Value| a.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect::<Vec<_>>();
    (floats(&v["signal"]), v["imfs"].as_array().unwrap().iter().map(floats).collect())
}

#[test]
fn emd_matches_pyemd_imfs_1_to_6() {
    // Same method as the fixtures: mirror ends, fixed 10 siftings. The issue asks for a correlation of at least
    // 0.99; the definitions (not-a-knot splines, Rilling mirror, plateau centres) are the same, so we hold the
    // IMFs to 1 - 1e-6. What separates them is rounding of plateau centres (PyEMD rounds half to even) on the
    // measured record, whose 0.01 mm resolution makes plateaus: there 1 - r is about 1e-7; elsewhere 1e-15.
    for name in ["emd_tones", "emd_chirp", "emd_cwi"] {
        let (s, reference) = pyemd(name);
        let d = emd(&s, &EmdSettings { stop: SiftStop::Fixed { siftings: 10 }, ends: EndRule::Mirror, modes: None });
        let compared = reference.len().saturating_sub(1).min(6);
        assert!(compared >= 3, "{name}: {} PyEMD rows", reference.len());
        for k in 0..compared {
            let r = correlation(&d.imfs[k], &reference[k]);
            println!("{name} IMF {}: 1 - correlation with PyEMD = {:.2e}", k + 1, 1.0 - r);
            assert!(r >= 1.0 - 1e-6, "{name} IMF {}: correlation {r}", k + 1);
        }
    }
}

#[test]
fn eemd_ensemble_mean_agrees_with_pyemd_statistically() {
    // Different noise draws (ours from ChaCha8, PyEMD's from numpy), so only the ensemble statistics can agree:
    // each of the leading ensemble IMFs correlates strongly with PyEMD's, and their energies are close.
    let (s, reference) = pyemd("eemd_tones");
    let settings = EemdSettings {
        emd: EmdSettings { ends: EndRule::Mirror, ..Default::default() },
        trials: 100,
        noise: 0.2,
        seed: 7,
    };
    let d = eemd(&s, &settings, &RunControl::default()).unwrap();
    let energy = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
    for k in 0..4 {
        let r = correlation(&d.imfs[k], &reference[k]);
        let ratio = energy(&d.imfs[k]) / energy(&reference[k]);
        println!("EEMD IMF {}: correlation {r:.4}, energy ratio {ratio:.3}", k + 1);
        assert!(r > 0.95, "IMF {}: {r}", k + 1);
        assert!((ratio - 1.0).abs() < 0.15, "IMF {}: energy ratio {ratio}", k + 1);
    }
}

#[test]
fn eemd_is_bit_identical_for_any_thread_count() {
    let s = tones(2500);
    let settings = EemdSettings { trials: 22, seed: 99, ..Default::default() };
    let one = eemd(&s, &settings, &RunControl { threads: 1, ..Default::default() }).unwrap();
    for threads in [2, 3, 5] {
        let many = eemd(&s, &settings, &RunControl { threads, ..Default::default() }).unwrap();
        assert!(one == many, "{threads} threads differ");
    }
    let c1 = ceemdan(&s, &EemdSettings { trials: 10, ..settings }, &RunControl { threads: 1, ..Default::default() });
    let c3 = ceemdan(&s, &EemdSettings { trials: 10, ..settings }, &RunControl { threads: 3, ..Default::default() });
    assert!(c1.unwrap() == c3.unwrap());
}

#[test]
fn eemd_reports_progress_and_can_be_cancelled() {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    let s = tones(1000);
    let settings = EemdSettings { trials: 20, ..Default::default() };
    let seen = AtomicUsize::new(0);
    let progress = |done: usize, total: usize| {
        assert_eq!(total, 20);
        seen.fetch_max(done, Ordering::Relaxed);
    };
    eemd(&s, &settings, &RunControl { progress: Some(&progress), threads: 2, ..Default::default() }).unwrap();
    assert_eq!(seen.load(Ordering::Relaxed), 20);
    let cancel = AtomicBool::new(true);
    let e = eemd(&s, &settings, &RunControl { cancel: Some(&cancel), ..Default::default() });
    assert_eq!(e.unwrap_err().to_string(), "cancelled after 0 of 20 trials");
}

#[test]
fn ceemdan_reconstructs_exactly_and_separates_tones() {
    let s: Vec<f64> = tones(3000).iter().enumerate().map(|(i, v)| v + 5e-4 * i as f64).collect();
    let d = ceemdan(&s, &EemdSettings { trials: 30, seed: 3, ..Default::default() }, &RunControl::default()).unwrap();
    let scale = s.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(max_abs_diff(&sum_rows(&d), &s) < 1e-12 * scale.max(1.0), "exact reconstruction");
    let fast: Vec<f64> = (0..3000).map(|t| (2.0 * std::f64::consts::PI * t as f64 / 11.0).sin()).collect();
    let best = d.imfs.iter().map(|imf| correlation(imf, &fast)).fold(f64::MIN, f64::max);
    assert!(best > 0.95, "{best}");
}

#[test]
fn bad_input_is_refused_with_reasons() {
    let settings = EemdSettings::default();
    let e = eemd(&[1.0, 2.0], &settings, &RunControl::default()).unwrap_err();
    assert!(e.to_string().contains("2 samples"), "{e}");
    let e = eemd(&[1.0, f64::NAN, 2.0, 3.0, 1.0], &settings, &RunControl::default()).unwrap_err();
    assert!(e.to_string().contains("sample 1 is NaN"), "{e}");
    let e = eemd(&tones(100), &EemdSettings { trials: 0, ..settings }, &RunControl::default()).unwrap_err();
    assert!(e.to_string().contains("trials"), "{e}");
}
