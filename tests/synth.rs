//! Sample histories from a PSD: their variance and their estimated PSD against the target.
#![cfg(not(target_arch = "wasm32"))]

use cwi_lab::signal::powerlaw::PowerLawPsd;
use cwi_lab::signal::psd::welch;
use cwi_lab::signal::synth::{at_points, expected_variance, history, SynthSettings};

#[test]
fn a_history_has_exactly_the_variance_of_its_spectrum() {
    let psd = PowerLawPsd::song2020();
    for (length, dx) in [(2000.0, 0.25), (20_000.0, 0.25), (1000.0, 0.1), (999.75, 0.25)] {
        let settings = SynthSettings { length_m: length, dx_m: dx, wavelength_min_m: 2.0 * dx, ..Default::default() };
        let want = expected_variance(|f| psd.at(f), &settings).unwrap();
        for index in 0..3 {
            let x = history(|f| psd.at(f), &settings, index).unwrap();
            let n = x.len() as f64;
            let mean = x.iter().sum::<f64>() / n;
            let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
            // Phases only: Parseval makes it exact; only rounding remains.
            assert!((var / want - 1.0).abs() < 1e-10, "{length} m at {dx} m, sample {index}: {var:e} vs {want:e}");
            assert!(mean.abs() < 1e-15, "no DC");
        }
    }
}

#[test]
fn histories_are_reproducible_by_seed_and_index() {
    let psd = PowerLawPsd::song2020();
    let s = SynthSettings { seed: 11, ..Default::default() };
    let a = history(|f| psd.at(f), &s, 4).unwrap();
    assert_eq!(a, history(|f| psd.at(f), &s, 4).unwrap());
    assert_ne!(a, history(|f| psd.at(f), &s, 5).unwrap());
    assert_ne!(a, history(|f| psd.at(f), &SynthSettings { seed: 12, ..s }, 4).unwrap());
}

#[test]
fn the_mean_welch_psd_of_200_histories_is_the_target_in_every_band() {
    // 2 km histories, wavelengths 2 m to 2 km. Welch with one 2 km Hann segment per history; the mean of
    // 200 such estimates scatters by about 7 % per bin, averaged over each band's bins. The first three bins
    // are left out (the window spreads them), and so is everything above 0.5 1/m (no power generated there,
    // only leakage).
    let psd = PowerLawPsd::song2020();
    for rayleigh in [false, true] {
        let settings = SynthSettings { wavelength_min_m: 2.0, rayleigh, seed: 3, ..Default::default() };
        let segment = (settings.length_m / settings.dx_m) as usize;
        let mut mean: Vec<f64> = Vec::new();
        let mut f: Vec<f64> = Vec::new();
        for index in 0..200 {
            let x = history(|f| psd.at(f), &settings, index).unwrap();
            let w = welch(&x, settings.dx_m, segment).unwrap();
            if mean.is_empty() {
                mean = vec![0.0; w.psd.len()];
                f = w.f.clone();
            }
            for (m, p) in mean.iter_mut().zip(&w.psd) {
                *m += p / 200.0;
            }
        }
        for band in &psd.bands {
            let bins: Vec<usize> = (3..f.len()).filter(|&k| f[k] >= band.f_lo && f[k] < band.f_hi.min(0.5)).collect();
            let ratio = bins.iter().map(|&k| mean[k] / psd.at(f[k])).sum::<f64>() / bins.len() as f64;
            println!(
                "rayleigh {rayleigh}: band {:.4}-{:.2} 1/m, {} bins: mean Welch / target = {ratio:.4}",
                band.f_lo,
                band.f_hi,
                bins.len()
            );
            assert!((ratio - 1.0).abs() < 0.05, "band {band:?}: {ratio}");
        }
    }
}

#[test]
fn dropper_points_are_read_off_a_history_by_interpolation() {
    let psd = PowerLawPsd::song2020();
    let s = SynthSettings { length_m: 500.0, ..Default::default() };
    let x = history(|f| psd.at(f), &s, 0).unwrap();
    // The paper's layout: registration at each support, droppers at 4.375 + 8.25 k m in 50 m spans.
    let points: Vec<f64> = (0..9)
        .flat_map(|span| {
            let start = 50.0 * span as f64;
            std::iter::once(start).chain((0..6).map(move |k| start + 4.375 + 8.25 * k as f64))
        })
        .collect();
    let z = at_points(&x, s.dx_m, &points).unwrap();
    for (p, v) in points.iter().zip(&z) {
        let i = (p / s.dx_m).floor() as usize;
        let (lo, hi) = (x[i].min(x[i + 1]), x[i].max(x[i + 1]));
        assert!(*v >= lo - 1e-15 && *v <= hi + 1e-15, "between its samples at {p} m");
        if (p / s.dx_m).fract() == 0.0 {
            assert_eq!(*v, x[i], "on a sample it is the sample");
        }
    }
    let e = at_points(&x, s.dx_m, &[10.0, 600.0]).unwrap_err().to_string();
    assert!(e.contains("point chainage is 600"), "{e}");
}
