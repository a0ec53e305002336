//! PSD estimates against statsmodels and scipy (fixtures by tests/fixtures/make_psd_fixtures.py) and
//! against the exact spectrum of an AR(2) process.
#![cfg(not(target_arch = "wasm32"))]

use cwi_lab::signal::noise::standard_normal_into;
use cwi_lab::signal::psd::{periodogram, welch, yule_walker, ArModel};

struct Fixture(serde_json::Value);

impl Fixture {
    fn load() -> Self {
        Fixture(serde_json::from_str(&std::fs::read_to_string("tests/fixtures/psd_cue.json").unwrap()).unwrap())
    }
    fn floats(&self, key: &str) -> Vec<f64> {
        self.0[key].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
    }
    fn number(&self, key: &str) -> f64 {
        self.0[key].as_f64().unwrap()
    }
}

/// Relative agreement: `tight` where the reference is within six decades of its peak, `loose` below that.
/// FFT and Levinson rounding errors are relative to the total power (about 1e-16 of it), so a value 1e-12 of
/// the peak carries relative errors near 1e-9 in both implementations: the deep bins cannot agree better.
fn assert_relative(ours: &[f64], theirs: &[f64], tight: f64, loose: f64, what: &str) {
    assert_eq!(ours.len(), theirs.len(), "{what}: lengths");
    let peak = theirs.iter().fold(0.0_f64, |m, v| m.max(*v));
    let mut worst = (0.0_f64, 0.0_f64);
    for (a, b) in ours.iter().zip(theirs) {
        let r = ((a - b) / b).abs();
        if *b >= 1e-6 * peak {
            worst.0 = worst.0.max(r);
        } else {
            worst.1 = worst.1.max(r);
        }
    }
    println!(
        "{what}: largest relative difference {:.2e} within six decades of the peak, {:.2e} below",
        worst.0, worst.1
    );
    assert!(worst.0 < tight && worst.1 < loose, "{what}: {worst:?}");
}

// Tolerance 1e-9 relative (the issue's) within six decades of the peak; see `assert_relative`.
#[test]
fn yule_walker_matches_statsmodels_and_pyulear() {
    let fx = Fixture::load();
    let x = fx.floats("signal");
    let (model, _) = yule_walker(&x, fx.number("dx_m"), fx.number("order") as usize).unwrap();
    let phi = fx.floats("phi");
    let worst_phi = model.phi.iter().zip(&phi).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let largest = phi.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    println!("AR(100) coefficients: largest difference {worst_phi:.2e} (largest coefficient {largest:.2})");
    assert!(worst_phi < 1e-9 * largest);
    assert_relative(&[model.sigma2], &[fx.number("sigma2")], 1e-9, 1e-9, "innovation variance");
    let f = fx.floats("f");
    assert_relative(&model.spectrum(&f).psd, &fx.floats("psd"), 1e-9, 1e-8, "Yule-Walker PSD");
}

#[test]
fn welch_and_periodogram_match_scipy() {
    let fx = Fixture::load();
    let x = fx.floats("signal");
    let dx = fx.number("dx_m");
    let w = welch(&x, dx, fx.number("welch_segment") as usize).unwrap();
    let wf = fx.floats("welch_f");
    assert_eq!(w.f.len(), wf.len());
    assert!(w.f.iter().zip(&wf).all(|(a, b)| (a - b).abs() < 1e-12), "Welch frequencies");
    assert_relative(&w.psd, &fx.floats("welch_psd"), 1e-9, 1e-8, "Welch PSD");
    let p = periodogram(&x, dx).unwrap();
    assert_relative(&p.psd[1..], &fx.floats("periodogram_psd")[1..], 1e-9, 1e-8, "periodogram");
}

#[test]
fn yule_walker_recovers_the_exact_spectrum_of_an_ar2_process() {
    // x_t = 1.2 x_{t-1} - 0.6 x_{t-2} + e_t, var(e) = 1e-6 m^2, dx = 0.25 m: a resonance near 0.27 1/m.
    let (a1, a2, s2, dx): (f64, f64, f64, f64) = (1.2, -0.6, 1e-6, 0.25);
    let n = 400_000;
    let mut e = vec![0.0; n + 500];
    standard_normal_into(5, 0, &mut e);
    let mut x = vec![0.0; n + 500];
    for t in 2..x.len() {
        x[t] = a1 * x[t - 1] + a2 * x[t - 2] + s2.sqrt() * e[t];
    }
    let (model, criteria) = yule_walker(&x[500..], dx, 2).unwrap();
    let exact = ArModel { phi: vec![a1, a2], sigma2: s2, dx_m: dx, prewhiten: 0.0 };
    // Sampling error of the estimates is about 1/sqrt(n) = 0.16 %: allow 2 % on the spectrum.
    for f in [0.01, 0.1, 0.25, 0.3, 0.5, 1.0, 1.9] {
        let (ours, truth) = (model.psd_at(f), exact.psd_at(f));
        assert!((ours / truth - 1.0).abs() < 0.02, "f = {f}: {ours:e} vs {truth:e}");
    }
    // The spectrum integrates to the variance: sum over a fine grid times df.
    let df = 2.0 / 200_000.0;
    let integral: f64 = (0..200_000).map(|k| exact.psd_at((k as f64 + 0.5) * df)).sum::<f64>() * df;
    let variance = s2 * (1.0 - a2) / ((1.0 + a2) * ((1.0 - a2).powi(2) - a1 * a1));
    assert!((integral / variance - 1.0).abs() < 1e-6, "{integral} vs {variance}");
    // And the order criteria see order 2 in an AR(2) (checked up to order 10).
    let (_, c10) = yule_walker(&x[500..], dx, 10).unwrap();
    // MDL is consistent; AIC and FPE may overfit but never underfit here.
    assert_eq!((criteria.mdl, c10.mdl), (2, 2), "{c10:?} {criteria:?}");
    assert!(c10.aic >= 2 && c10.fpe >= 2, "{c10:?}");
}

#[test]
fn the_fft_grid_evaluation_equals_the_direct_sum() {
    let fx = Fixture::load();
    let x = fx.floats("signal");
    let (model, _) = yule_walker(&x, 0.25, 100).unwrap();
    let grid = cwi_lab::signal::psd::FrequencyGrid::default();
    let fast = model.spectrum_on(&grid, x.len());
    let direct = model.spectrum(&grid.frequencies(x.len(), 0.25));
    assert_eq!(fast.f, direct.f);
    assert_relative(&fast.psd, &direct.psd, 1e-9, 1e-8, "FFT-grid AR PSD");
}
