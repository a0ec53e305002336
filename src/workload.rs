//! Reproducible inputs for benchmarks, shared by `cwi bench` and the browser benchmark, so that native and
//! WebAssembly figures measure the same work.

use crate::limits::OutOfRange;
use crate::signal::noise::standard_normal_into;

/// A stand-in for a measured record, 0.25 m sampling, in m: contact-wire sag between droppers every
/// 8.25 m, a long-wave irregularity, 1 mm sensor noise and a spike every 997 samples.
pub fn cwi_like(n: usize) -> Vec<f64> {
    let mut noise = vec![0.0; n];
    standard_normal_into(2020, 0, &mut noise);
    (0..n)
        .map(|i| {
            let x = i as f64 * 0.25;
            let u = (x / 8.25).fract();
            let spike = if i % 997 == 500 { 0.2 } else { 0.0 };
            -0.08 * u * (1.0 - u)
                + 0.008 * libm::sin(x / 130.0)
                + 0.003 * libm::cos(x / 37.0)
                + 0.001 * noise[i]
                + spike
        })
        .collect()
}

/// Why a benchmark workload could not be made or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorkloadError {
    #[error(transparent)]
    Size(#[from] OutOfRange),
    #[error(transparent)]
    Synth(#[from] crate::signal::synth::SynthError),
    #[error(transparent)]
    Psd(#[from] crate::signal::psd::PsdError),
    #[error(transparent)]
    Fit(#[from] crate::signal::fit::FitError),
    #[error(transparent)]
    Dynamics(#[from] crate::dynamics::DynamicsError),
}

/// A benchmark's size: `samples` within a record's limit on this build, `repeat` (trials, repetitions) 1 to
/// 100 000.
pub fn check_size(samples: usize, repeat: usize) -> Result<(), WorkloadError> {
    let max = crate::limits::max_decomposed_samples() as u64;
    crate::limits::check_count("benchmark samples", samples as u64, max, "a record's size on this build")?;
    crate::limits::check_count("benchmark repetitions", repeat as u64, 100_000, "trials or repeats of one benchmark")?;
    Ok(())
}

/// A history of `samples` samples (0.25 m) drawn from the paper's Table 1 PSD, sample 0 of seed 0.
pub fn table1_history(samples: usize) -> Result<Vec<f64>, WorkloadError> {
    let table1 = crate::signal::powerlaw::PowerLawPsd::song2020();
    let settings = crate::signal::synth::SynthSettings { length_m: samples as f64 * 0.25, ..Default::default() };
    Ok(crate::signal::synth::history(|f| table1.at(f), &settings, 0)?)
}

/// What a band-edge change recomputes: the default AR PSD (Burg) of `order` on MATLAB's grid, Welch (1024)
/// and the default three-band fit. Returns the first band's exponent (a check that the same work was done).
pub fn psd_and_fit(x: &[f64], order: usize) -> Result<f64, WorkloadError> {
    psd_and_fit_with(x, order, crate::signal::psd::ArMethod::default())
}

/// [`psd_and_fit`] with a chosen AR estimator (the paper's Yule-Walker, or the default Burg).
pub fn psd_and_fit_with(x: &[f64], order: usize, method: crate::signal::psd::ArMethod) -> Result<f64, WorkloadError> {
    use crate::signal::{fit, psd};
    let settings = psd::ArSettings { order, method, ..Default::default() };
    let (model, _) = psd::ar_model(x, 0.25, &settings)?;
    let spectrum = model.spectrum_on(&psd::FrequencyGrid::default(), x.len());
    let welch = psd::welch(x, 0.25, 1024.min(x.len()))?;
    std::hint::black_box(welch);
    let fits = fit::fit_bands(&spectrum, &fit::FitSettings::for_record(x.len(), 0.25))?;
    Ok(fits[0].b)
}

/// One EN 50318 reference run (its catenary and pantograph, default dynamics settings) at `speed_kmh`: the
/// work of `cwi bench simulate` and of the browser's benchmark job.
pub fn en50318_run(speed_kmh: f64) -> Result<crate::dynamics::SimulationResult, WorkloadError> {
    use crate::dynamics::{simulate_design, DynamicsError, DynamicsSettings, Pantograph};
    let design = crate::catenary::CatenaryDesign::preset("en50318").map_err(|e| DynamicsError::Tcud(e.into()))?;
    let pantograph = Pantograph::preset("en50318").map_err(DynamicsError::Pantograph)?;
    Ok(simulate_design(&design, None, &pantograph, speed_kmh / 3.6, &DynamicsSettings::default())?)
}
