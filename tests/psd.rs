//! PSD estimates against statsmodels and scipy (fixtures by tests/fixtures/make_psd_fixtures.py) and
//! against the exact spectrum of an AR(2) process.
#![cfg(not(target_arch = "wasm32"))]

use cwi_lab::signal::noise::standard_normal_into;
use cwi_lab::signal::psd::{burg, periodogram, welch, yule_walker, ArModel};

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

/// Burg (the default estimate) against statsmodels `burg` (fixture by tests/fixtures/make_burg_fixture.py)
/// on the second difference of the CUE, with the tolerances of the Yule-Walker check. Not on the CUE itself:
/// statsmodels' denominator recursion loses digits as |k| nears 1 (the script says more); the CUE is checked
/// against a naive Burg below.
#[test]
fn burg_matches_statsmodels() {
    let fx = Fixture::load();
    let burg_fx: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string("tests/fixtures/psd_burg.json").unwrap()).unwrap();
    let theirs =
        |key: &str| -> Vec<f64> { burg_fx[key].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect() };
    let cue = fx.floats("signal");
    let x: Vec<f64> = cue.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]).collect();
    let (model, _) = burg(&x, fx.number("dx_m"), burg_fx["order"].as_u64().unwrap() as usize).unwrap();
    let phi = theirs("phi");
    let worst_phi = model.phi.iter().zip(&phi).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let largest = phi.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    println!("Burg AR(100) coefficients: largest difference {worst_phi:.2e} (largest coefficient {largest:.2})");
    assert!(worst_phi < 1e-9 * largest);
    assert_relative(&[model.sigma2], &[burg_fx["sigma2"].as_f64().unwrap()], 1e-9, 1e-9, "Burg error variance");
    assert_relative(&model.spectrum(&fx.floats("f")).psd, &theirs("psd"), 1e-9, 1e-8, "Burg PSD");
}

/// Textbook Burg (MATLAB `arburg`): fresh error arrays every order, polynomial `[1, a_1, ..., a_m]`.
fn naive_burg(x: &[f64], order: usize) -> (Vec<f64>, f64) {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let c: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let mut e = c.iter().map(|v| v * v).sum::<f64>() / c.len() as f64;
    let (mut ef, mut eb) = (c[1..].to_vec(), c[..c.len() - 1].to_vec());
    let mut a = vec![1.0];
    for _ in 0..order {
        let num: f64 = ef.iter().zip(&eb).map(|(f, b)| f * b).sum();
        let den: f64 = ef.iter().zip(&eb).map(|(f, b)| f * f + b * b).sum();
        let k = -2.0 * num / den;
        let mut next = a.clone();
        next.push(0.0);
        for j in 1..next.len() {
            next[j] += k * a.get(next.len() - 1 - j).copied().unwrap_or(0.0);
        }
        a = next;
        let f2: Vec<f64> = ef.iter().zip(&eb).map(|(f, b)| f + k * b).collect();
        let b2: Vec<f64> = ef.iter().zip(&eb).map(|(f, b)| b + k * f).collect();
        (ef, eb) = (f2[1..].to_vec(), b2[..b2.len() - 1].to_vec());
        e *= 1.0 - k * k;
    }
    (a[1..].iter().map(|v| -v).collect(), e)
}

/// The fast Burg (in-place, shifted storage, eight running sums) against the textbook one on the CUE itself,
/// whose first reflection coefficient is 0.99991. The two sum in different orders: the AR(100) coefficients
/// agree to 1e-9 of the largest, as in the statsmodels checks.
#[test]
fn burg_matches_a_naive_burg_on_the_cue() {
    let fx = Fixture::load();
    let x = fx.floats("signal");
    let (model, _) = burg(&x, 0.25, 100).unwrap();
    let (phi, e) = naive_burg(&x, 100);
    let worst = model.phi.iter().zip(&phi).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let largest = phi.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    println!("Burg against naive Burg on the CUE: largest difference {worst:.2e} (largest coefficient {largest:.2})");
    assert!(worst < 1e-9 * largest);
    assert_relative(&[model.sigma2], &[e], 1e-9, 1e-9, "Burg error variance against naive");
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

#[test]
fn ar_estimates_over_separate_stretches_pair_no_samples_across_a_join() {
    use cwi_lab::signal::psd::{burg_segments, yule_walker_segments};
    // 40 independent stretches of 2000 samples of the AR(2) above (each with its own run-in): a block
    // bootstrap's blocks are such stretches.
    let (a1, a2, s2, dx): (f64, f64, f64, f64) = (1.2, -0.6, 1e-6, 0.25);
    let stretches: Vec<Vec<f64>> = (0..40)
        .map(|s| {
            let mut e = vec![0.0; 2500];
            standard_normal_into(9, s, &mut e);
            let mut x = vec![0.0; 2500];
            for t in 2..x.len() {
                x[t] = a1 * x[t - 1] + a2 * x[t - 2] + s2.sqrt() * e[t];
            }
            x.split_off(500)
        })
        .collect();
    let segments: Vec<&[f64]> = stretches.iter().map(Vec::as_slice).collect();
    let (burg2, _) = burg_segments(&segments, dx, 2).unwrap();
    let (yw2, _) = yule_walker_segments(&segments, dx, 2).unwrap();
    // 80 000 samples: the coefficients' sampling error is about 0.3 %; allow 2 %.
    for (model, name) in [(&burg2, "Burg"), (&yw2, "Yule-Walker")] {
        assert!(
            (model.phi[0] / a1 - 1.0).abs() < 0.02 && (model.phi[1] / a2 - 1.0).abs() < 0.02,
            "{name}: {:?}",
            model.phi
        );
        assert!((model.sigma2 / s2 - 1.0).abs() < 0.02, "{name}: {}", model.sigma2);
    }
    // Order 1 in closed form: Burg's reflection coefficient sums the lag-1 products within each stretch only,
    // k = 2 sum x_t x_(t-1) / sum (x_t^2 + x_(t-1)^2) (mean of all removed); Yule-Walker's is r_1 / r_0 of the
    // within-stretch lag sums over all samples.
    let n: usize = segments.iter().map(|s| s.len()).sum();
    let mean = segments.iter().flat_map(|s| s.iter()).sum::<f64>() / n as f64;
    let (mut cross, mut power, mut r0) = (0.0, 0.0, 0.0);
    for s in &segments {
        for t in 1..s.len() {
            cross += (s[t] - mean) * (s[t - 1] - mean);
            power += (s[t] - mean).powi(2) + (s[t - 1] - mean).powi(2);
        }
        r0 += s.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
    }
    let (burg1, _) = burg_segments(&segments, dx, 1).unwrap();
    let (yw1, _) = yule_walker_segments(&segments, dx, 1).unwrap();
    assert!((burg1.phi[0] - 2.0 * cross / power).abs() < 1e-12, "{} vs {}", burg1.phi[0], 2.0 * cross / power);
    assert!((yw1.phi[0] - cross / r0).abs() < 1e-12, "{} vs {}", yw1.phi[0], cross / r0);
    // The stretches' order does not matter (no sum crosses a join), where the joined record's does.
    let reversed: Vec<&[f64]> = segments.iter().rev().copied().collect();
    let (burg_rev, _) = burg_segments(&reversed, dx, 10).unwrap();
    let (burg_fwd, _) = burg_segments(&segments, dx, 10).unwrap();
    for (a, b) in burg_fwd.phi.iter().zip(&burg_rev.phi) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    let joined: Vec<f64> = segments.concat();
    let joined_rev: Vec<f64> = reversed.concat();
    let (j, _) = burg(&joined, dx, 10).unwrap();
    let (jr, _) = burg(&joined_rev, dx, 10).unwrap();
    assert!(j.phi.iter().zip(&jr.phi).any(|(a, b)| (a - b).abs() > 1e-9), "joins enter the plain estimate");
    // One stretch is the plain estimate, bit for bit.
    let (one, _) = burg_segments(&[&joined], dx, 10).unwrap();
    assert_eq!(one, j);
    // A stretch shorter than the order is named.
    let short: Vec<&[f64]> = vec![&joined[..50], &joined[50..60]];
    let e = burg_segments(&short, dx, 20).unwrap_err();
    assert!(e.to_string().contains("the shortest of them has 10"), "{e}");
}
