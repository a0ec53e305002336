//! Band-wise power-law fits against scipy (fixtures by tests/fixtures/make_psd_fixtures.py), and the round
//! trip from the paper's Table 1 through histories, the default PSD estimate (Burg) and the fit.
#![cfg(not(target_arch = "wasm32"))]

use cwi_lab::signal::fit::{fit_bands, BandFit, Bounds, FitScale, FitSettings};
use cwi_lab::signal::powerlaw::PowerLawPsd;
use cwi_lab::signal::psd::{ar_model, yule_walker, ArSettings, FrequencyGrid, Spectrum};
use cwi_lab::signal::synth::{history, SynthSettings};

fn fixture() -> serde_json::Value {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string("tests/fixtures/psd_cue.json").unwrap()).unwrap();
    v["fits"].clone()
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn close(ours: f64, theirs: f64, what: &str) {
    // 1e-6 relative (the issue's): scipy's MINPACK stops at its own tolerances; the log-log fit is closed form.
    assert!((ours / theirs - 1.0).abs() < 1e-6, "{what}: {ours:e} vs scipy {theirs:e}");
}

fn compare(ours: &BandFit, theirs: &serde_json::Value, what: &str) {
    close(ours.a, theirs["a"].as_f64().unwrap(), &format!("{what} a"));
    close(ours.b, theirs["b"].as_f64().unwrap(), &format!("{what} b"));
    let (ab, bb) = (floats(&theirs["a_bounds"]), floats(&theirs["b_bounds"]));
    close(ours.a_bounds.0, ab[0], &format!("{what} a lower"));
    close(ours.a_bounds.1, ab[1], &format!("{what} a upper"));
    close(ours.b_bounds.0, bb[0], &format!("{what} b lower"));
    close(ours.b_bounds.1, bb[1], &format!("{what} b upper"));
    for key in ["sse", "rsquare", "adjrsquare", "rmse"] {
        let value = match key {
            "sse" => ours.sse,
            "rsquare" => ours.rsquare,
            "adjrsquare" => ours.adjrsquare,
            _ => ours.rmse,
        };
        close(value, theirs[key].as_f64().unwrap(), &format!("{what} {key}"));
    }
    assert_eq!(ours.dfe as u64, theirs["dfe"].as_u64().unwrap(), "{what} dfe");
}

#[test]
fn both_fitting_scales_match_scipy() {
    let fx = fixture();
    let spectrum = Spectrum { f: floats(&fx["f"]), psd: floats(&fx["psd"]) };
    for (scale, key) in [(FitScale::LogLog, "loglog"), (FitScale::Linear, "linear")] {
        let fits = fit_bands(&spectrum, &FitSettings { scale, ..Default::default() }).unwrap();
        assert_eq!(fits.len(), 3);
        for (k, fit) in fits.iter().enumerate() {
            compare(fit, &fx[key][k], &format!("{key} band {}", k + 1));
        }
    }
}

/// Yule-Walker (order 100) PSD of a history on MATLAB's default grid.
fn yw_spectrum(x: &[f64], dx: f64) -> Spectrum {
    let (model, _) = yule_walker(x, dx, 100).unwrap();
    model.spectrum_on(&FrequencyGrid::default(), x.len())
}

#[test]
fn the_log_log_fit_recovers_table_1_where_the_linear_scale_does_not() {
    // The observation: on 20 km histories from Table 1, the lowest band's exponent (true 1.54) comes
    // back near 1.54 in log-log space and well below on the linear scale, which the largest values dominate.
    let psd = PowerLawPsd::song2020();
    let settings = SynthSettings { length_m: 20_000.0, ..Default::default() };
    let fit = |scale| FitSettings { scale, f_range: Some((1.0 / 2000.0, 2.0)), ..Default::default() };
    let (mut loglog, mut linear) = (Vec::new(), Vec::new());
    for seed in 0..8 {
        let x = history(|f| psd.at(f), &SynthSettings { seed, ..settings }, 0).unwrap();
        let s = yw_spectrum(&x, settings.dx_m);
        loglog.push(fit_bands(&s, &fit(FitScale::LogLog)).unwrap()[0].b);
        linear.push(fit_bands(&s, &fit(FitScale::Linear)).unwrap()[0].b);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    println!("band 1 exponent over 8 histories: log-log {:.3}, linear {:.3} (true 1.54)", mean(&loglog), mean(&linear));
    assert!((mean(&loglog) - 1.54).abs() < 0.04, "{loglog:?}");
    assert!(mean(&linear) < 1.54 - 0.1, "{linear:?}");
}

/// Per-band counts over `seeds` round trips through the default pipeline (Burg of order 100 on MATLAB's grid,
/// log-log fit over 1/2000..2 1/m): b within 5 %, the record's bounds covering the true b, MATLAB's
/// (independent-bin) bounds covering it; and the mean b.
struct RoundTrip {
    within: [usize; 3],
    covered: [usize; 3],
    covered_independent: [usize; 3],
    mean_b: [f64; 3],
}

fn round_trip(seeds: u64, rayleigh: bool) -> RoundTrip {
    let psd = PowerLawPsd::song2020();
    let settings = SynthSettings { length_m: 20_000.0, rayleigh, ..Default::default() };
    let mut r = RoundTrip { within: [0; 3], covered: [0; 3], covered_independent: [0; 3], mean_b: [0.0; 3] };
    for seed in 0..seeds {
        let x = history(|f| psd.at(f), &SynthSettings { seed, ..settings }, 0).unwrap();
        let (model, _) = ar_model(&x, settings.dx_m, &ArSettings::default()).unwrap();
        let spectrum = model.spectrum_on(&FrequencyGrid::default(), x.len());
        let independent = FitSettings { f_range: Some((1.0 / 2000.0, 2.0)), ..Default::default() };
        let record =
            FitSettings { bounds: Bounds::Record { samples: x.len(), dx_m: settings.dx_m }, ..independent.clone() };
        let fits = fit_bands(&spectrum, &record).unwrap();
        let matlab = fit_bands(&spectrum, &independent).unwrap();
        for (k, ((f, m), t)) in fits.iter().zip(&matlab).zip(&psd.bands).enumerate() {
            assert_eq!((f.a, f.b), (m.a, m.b), "the bounds setting changes only the bounds");
            r.within[k] += usize::from((f.b / t.b - 1.0).abs() < 0.05);
            r.covered[k] += usize::from(f.b_bounds.0 <= t.b && t.b <= f.b_bounds.1);
            r.covered_independent[k] += usize::from(m.b_bounds.0 <= t.b && t.b <= m.b_bounds.1);
            r.mean_b[k] += f.b / seeds as f64;
        }
    }
    r
}

/// The goal: every band's b within 5 % for at least 95 of 100 seeds, through the default pipeline.
/// Measured: 100, 100, 100 of 100 (mean b 1.520, 7.360, 5.840 against 1.54, 7.358, 5.84); the paper's
/// Yule-Walker gets 100, 93, 0 (next test). Band 1 sits 1.3 % low: an AR(100) spectrum at 0.25 m resolves
/// about 1 / (2 * 100 * 0.25) = 0.02 1/m, so it rounds off the histories' cut-off at 1/2000 1/m into the band.
///
/// Coverage of the 95 % bounds. Histories with exact amplitudes (the paper's Eq. 2-3, the default) have no
/// amplitude scatter: b comes back the same to 0.003 over the seeds and the error is the estimate's bias.
/// MATLAB's bounds (every PSD value independent) cover the true b in 0, 99 and 76 of 100 (band 1's bias,
/// -0.02, is three times their half-width); the record's bounds (`Bounds::Record`) in 100, 100, 100. Asserted:
/// the record's bounds cover in at least 90 of 100 in every band (2.3 binomial standard deviations below 95).
#[test]
fn round_trip_recovers_the_band_exponents() {
    let r = round_trip(100, false);
    println!(
        "exact amplitudes, 100 seeds: b within 5 % {:?}; mean b {:.3?} (true 1.54, 7.358, 5.84); 95 % bounds \
         cover the true b: record {:?}, independent bins (MATLAB) {:?}",
        r.within, r.mean_b, r.covered, r.covered_independent
    );
    for k in 0..3 {
        assert!(r.within[k] >= 95, "band {}: {:?} of 100 within 5 %", k + 1, r.within);
        assert!(r.covered[k] >= 90, "band {}: record bounds cover {:?}", k + 1, r.covered);
    }
}

/// Histories of a Gaussian process (Rayleigh amplitudes, as a measured record is): the record's bounds are
/// built for these. Measured over 100 seeds: they cover the true b in 97, 100, 100 (the log-periodogram
/// variance they assume is a little above that of the Burg estimate: b scatters by 0.040, 0.152, 0.007
/// against the 0.052, 0.23, 0.009 the bounds assume); b within 5 % in 93, 97, 100: band 1's 1 300 Fourier
/// frequencies do not fix b to 5 % (2.6 % standard deviation), whatever the estimate. Asserted: coverage at
/// least 90 in every band (as above).
#[test]
fn round_trip_bounds_cover_gaussian_histories() {
    let r = round_trip(100, true);
    println!(
        "Rayleigh amplitudes, 100 seeds: b within 5 % {:?}; mean b {:.3?}; 95 % bounds cover the true b: record \
         {:?}, independent bins (MATLAB) {:?}",
        r.within, r.mean_b, r.covered, r.covered_independent
    );
    for k in 0..3 {
        assert!(r.covered[k] >= 90, "band {}: record bounds cover {:?}", k + 1, r.covered);
    }
}

/// Why the default is not the paper's Yule-Walker: on the same histories (20 seeds) it recovers band 3's
/// exponent as about 2.3 against 5.84. Table 1 falls eight decades from 0.08 1/m to Nyquist; the biased
/// autocorrelation (zero data assumed outside the record, a triangular lag window) leaks power from the steep
/// low frequencies into the high ones, beyond the estimate's dynamic range. Burg fits prediction errors within
/// the record only.
#[test]
fn the_papers_yule_walker_flattens_the_steep_third_band() {
    let psd = PowerLawPsd::song2020();
    let settings = SynthSettings { length_m: 20_000.0, ..Default::default() };
    let fit = FitSettings { f_range: Some((1.0 / 2000.0, 2.0)), ..Default::default() };
    let mut band3 = 0.0;
    for seed in 0..20 {
        let x = history(|f| psd.at(f), &SynthSettings { seed, ..settings }, 0).unwrap();
        band3 += fit_bands(&yw_spectrum(&x, settings.dx_m), &fit).unwrap()[2].b / 20.0;
    }
    println!("Yule-Walker band 3 mean b over 20 seeds: {band3:.3} (true 5.84)");
    assert!(band3 < 0.6 * 5.84, "{band3}");
}

#[test]
fn continuous_bands_meet_at_their_edges_and_recover_an_exact_continuous_law() {
    // An exactly continuous three-band law: the continuous fit must return it to rounding.
    let bands = [(1e-6, 1.5), (0.0, 7.0), (0.0, 5.5)];
    let (e1, e2) = (0.04_f64, 0.08_f64);
    let a1 = bands[0].0;
    let a2 = a1 * e1.powf(-bands[0].1) / e1.powf(-bands[1].1);
    let a3 = a2 * e2.powf(-bands[1].1) / e2.powf(-bands[2].1);
    let law = |f: f64| {
        if f <= e1 {
            a1 * f.powf(-1.5)
        } else if f < e2 {
            a2 * f.powf(-7.0)
        } else {
            a3 * f.powf(-5.5)
        }
    };
    let f: Vec<f64> = (1..2000).map(|k| k as f64 * 1e-4).collect();
    let exact = Spectrum { psd: f.iter().map(|&f| law(f)).collect(), f: f.clone() };
    let settings = FitSettings { continuous: true, ..Default::default() };
    let fits = fit_bands(&exact, &settings).unwrap();
    for (fit, (want_a, want_b)) in fits.iter().zip([(a1, 1.5), (a2, 7.0), (a3, 5.5)]) {
        assert!((fit.b - want_b).abs() < 1e-9 && (fit.a / want_a - 1.0).abs() < 1e-8, "{fit:?}");
    }
    // On a noisy estimate the bands still meet exactly, which separate fits do not.
    let fx = fixture();
    let noisy = Spectrum { f: floats(&fx["f"]), psd: floats(&fx["psd"]) };
    let meet = |fits: &[BandFit]| {
        fits.windows(2)
            .map(|w| (w[0].a * w[0].f_hi.powf(-w[0].b)) / (w[1].a * w[1].f_lo.powf(-w[1].b)) - 1.0)
            .fold(0.0_f64, |m, v| m.max(v.abs()))
    };
    let joined = fit_bands(&noisy, &settings).unwrap();
    let separate = fit_bands(&noisy, &FitSettings::default()).unwrap();
    assert!(meet(&joined) < 1e-12, "{}", meet(&joined));
    assert!(meet(&separate) > 1e-3, "{}", meet(&separate));
    let e = fit_bands(&noisy, &FitSettings { scale: FitScale::Linear, ..settings }).unwrap_err();
    assert!(e.to_string().contains("log-log space only"));
}

#[test]
fn prewhitening_recovers_the_steep_third_band() {
    // First-difference prewhitening before Yule-Walker: band 3's exponent (5.84) comes back within 5 % on
    // average where the plain estimate gives about 2.3, and band 2 stays within 5 %; band 1 drifts up by
    // about 4 % (the difference removes power at the lowest frequencies). Measured over 20 seeds.
    let psd = PowerLawPsd::song2020();
    let settings = SynthSettings { length_m: 20_000.0, ..Default::default() };
    let fit = FitSettings { f_range: Some((1.0 / 2000.0, 2.0)), ..Default::default() };
    let mut sums = [0.0; 3];
    for seed in 0..20 {
        let x = history(|f| psd.at(f), &SynthSettings { seed, ..settings }, 0).unwrap();
        let (model, _) = cwi_lab::signal::psd::yule_walker_prewhitened(&x, 0.25, 100, 1.0).unwrap();
        let fits = fit_bands(&model.spectrum_on(&FrequencyGrid::default(), x.len()), &fit).unwrap();
        for (s, f) in sums.iter_mut().zip(&fits) {
            *s += f.b / 20.0;
        }
    }
    println!("prewhitened mean b per band: {sums:?} (true 1.54, 7.358, 5.84)");
    for (mean, band) in sums.iter().zip(&psd.bands) {
        assert!((mean / band.b - 1.0).abs() < 0.05, "{mean} vs {}", band.b);
    }
}
