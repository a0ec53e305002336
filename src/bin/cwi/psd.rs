//! `cwi psd`: the spectrum of a measurement's upper envelope (or of a signal as it is) and its band fit.

use std::path::Path;

use clap::{Args, ValueEnum};
use cwi_lab::io::{self, ImportSettings};
use cwi_lab::signal::clean::{clean, CleanSettings};
use cwi_lab::signal::eemd::RunControl;
use cwi_lab::signal::fit::{fit_bands, Bounds, FitScale, FitSettings};
use cwi_lab::signal::fit_uncertainty::{band_spread, psd_of, BandSpread, BlockBootstrap, BootstrapSettings};
use cwi_lab::signal::psd::{ar_model, welch, ArMethod, ArSettings, FrequencyGrid};
use rayon::prelude::*;

#[derive(Args)]
pub struct PsdArgs {
    /// Use the file's signal as it is (a generated history, a ready CUE) instead of cleaning it first.
    #[arg(long)]
    raw: bool,
    /// Band edges, 1/m, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "0.04,0.08")]
    bands: Vec<f64>,
    /// AR estimator. Burg (the default) keeps the eight decades of a spectrum like the paper's Table 1 above
    /// 0.08 1/m; Yule-Walker (the paper's, MATLAB pyulear) flattens that band's slope from 5.84 to about 2.3
    /// on histories drawn from Table 1, because its biased autocorrelation leaks power from the steep low
    /// frequencies (docs/validation.md).
    #[arg(long, value_enum, default_value_t = MethodArg::Burg)]
    method: MethodArg,
    /// AR order.
    #[arg(long, default_value_t = 100)]
    order: usize,
    #[arg(long, value_enum, default_value_t = ScaleArg::Loglog)]
    scale: ScaleArg,
    /// Welch segment length, samples (Hann, 50 % overlap).
    #[arg(long, default_value_t = 1024)]
    welch_segment: usize,
    /// Lowest and highest frequency fitted, 1/m, as LO,HI (default: from the frequency the record holds ten
    /// cycles of, 10 / length, to the top).
    #[arg(long, value_delimiter = ',')]
    fit_range: Option<Vec<f64>>,
    /// Prewhiten with y_t = x_t - RHO x_(t-1) before Yule-Walker (1: first difference; 0: none). Recovers
    /// steep high-frequency bands at some cost to the lowest one (docs/validation.md).
    #[arg(long, default_value_t = 0.0)]
    prewhiten: f64,
    /// Make the fitted bands meet at the edges (one continuous fit in log-log space).
    #[arg(long)]
    continuous: bool,
    /// What the 95 % bounds account for: `record` (default) adds the information the record's length holds
    /// (one independent value per Fourier frequency); `independent` is MATLAB fit's, every PSD value an
    /// independent observation, far too narrow for a smooth AR spectrum (docs/validation.md).
    #[arg(long, value_enum, default_value_t = BoundsArg::Record)]
    bounds: BoundsArg,
    /// Resample the record N times (a block bootstrap over whole spans) and refit each replicate as the record
    /// was fitted: the bands' joint (a, b) sample that `cwi campaign --psd THIS.json --fit-uncertainty` draws
    /// from (written with --json, under "bootstrap"). At least 200 for a campaign's intervals.
    #[arg(long, value_name = "N")]
    bootstrap: Option<usize>,
    /// Spans a bootstrap block (default: the spans in one wavelength of the lowest fitted frequency, the
    /// record's length over ten).
    #[arg(long, requires = "bootstrap")]
    block_spans: Option<usize>,
    /// Seed of the bootstrap's draws of blocks.
    #[arg(long, default_value_t = 1, requires = "bootstrap")]
    bootstrap_seed: u64,
    /// The span, m, that blocks are made of (default: the span the upper envelope found; needed with --raw).
    #[arg(long, requires = "bootstrap")]
    span_m: Option<f64>,
    /// Threads of the bootstrap (default: all).
    #[arg(long, requires = "bootstrap")]
    threads: Option<usize>,
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    Burg,
    YuleWalker,
}

#[derive(Clone, Copy, ValueEnum)]
enum BoundsArg {
    Record,
    Independent,
}

#[derive(Clone, Copy, ValueEnum)]
enum ScaleArg {
    Loglog,
    Linear,
}

pub fn run(file: &Path, import: &ImportSettings, args: &PsdArgs) -> Result<(), String> {
    let record = io::import_file(file, import).map_err(|e| e.to_string())?;
    let (signal, found_span_m) = if args.raw {
        (record.cwi_m.clone(), None)
    } else {
        let envelope =
            clean(&record, &CleanSettings::default(), &RunControl::default()).map_err(|e| e.to_string())?.envelope;
        (envelope.cue_m, envelope.span_m)
    };
    let dx = record.dx_m;
    let f_range = match args.fit_range.as_deref() {
        None => FitSettings::for_record(signal.len(), dx).f_range,
        Some([lo, hi]) if lo < hi => Some((*lo, *hi)),
        Some(other) => return Err(format!("--fit-range {other:?}: expected LO,HI with LO < HI (1/m)")),
    };
    if !(0.0..=1.0).contains(&args.prewhiten) {
        return Err(format!(
            "--prewhiten {}: expected a coefficient from 0 (none) to 1 (first difference)",
            args.prewhiten
        ));
    }
    let method = match args.method {
        MethodArg::Burg => ArMethod::Burg,
        MethodArg::YuleWalker => ArMethod::YuleWalker,
    };
    let ar = ArSettings { method, order: args.order, prewhiten: args.prewhiten };
    let (model, criteria) = ar_model(&signal, dx, &ar).map_err(|e| e.to_string())?;
    let spectrum = model.spectrum_on(&FrequencyGrid::default(), signal.len());
    let welch = welch(&signal, dx, args.welch_segment.min(signal.len())).map_err(|e| e.to_string())?;
    let settings = FitSettings {
        edges: args.bands.clone(),
        scale: match args.scale {
            ScaleArg::Loglog => FitScale::LogLog,
            ScaleArg::Linear => FitScale::Linear,
        },
        f_range,
        continuous: args.continuous,
        bounds: match args.bounds {
            BoundsArg::Record => Bounds::Record { samples: signal.len(), dx_m: dx },
            BoundsArg::Independent => Bounds::Independent,
        },
    };
    let fits = fit_bands(&spectrum, &settings).map_err(|e| e.to_string())?;
    let bootstrap = match args.bootstrap {
        None => None,
        Some(replicates) => {
            let span_m = args.span_m.or(found_span_m).ok_or_else(|| {
                format!(
                    "--bootstrap: {}; give the span its blocks are made of with --span-m",
                    if args.raw { "with --raw no span is looked for" } else { "the upper envelope found no span" }
                )
            })?;
            let bootstrap_settings =
                BootstrapSettings { replicates, block_spans: args.block_spans, seed: args.bootstrap_seed };
            let b = BlockBootstrap::new(&signal, dx, span_m, ar, settings.clone(), &bootstrap_settings)
                .map_err(|e| format!("--bootstrap: {e}"))?;
            let pool = super::cli::thread_pool(args.threads.unwrap_or(0))?;
            let members = pool
                .install(|| {
                    (0..replicates)
                        .into_par_iter()
                        .map(|r| b.replicate(r).map(|f| psd_of(&f)))
                        .collect::<Result<Vec<_>, _>>()
                })
                .map_err(|e| format!("--bootstrap: {e}"))?;
            Some(serde_json::json!({
                "replicates": replicates,
                "span_m": span_m,
                "block_spans": b.block_spans(),
                "blocks": b.blocks(),
                "block_starts": b.block_starts(),
                "seed": args.bootstrap_seed,
                "spread": band_spread(&members),
                "members": members,
            }))
        }
    };
    let empty = cwi_lab::signal::coverage::empty_stretches(&spectrum, &fits, 3.0);
    for e in &empty {
        eprintln!(
            "warning: band {} ({}-{} 1/m): above {:.3} 1/m the spectrum lies {:.1} decades below the band's trend; the record has no content there (a history generated only down to {:.2} m wavelengths, a filter), and the fit is bent by it: narrow the band or --fit-range",
            e.band + 1,
            fits[e.band].f_lo,
            fits[e.band].f_hi,
            e.from_f,
            e.decades,
            1.0 / e.from_f
        );
    }
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "file": record.report.file,
                "signal": if args.raw { "as read" } else { "upper envelope (CUE) of the cleaned record" },
                "samples": signal.len(),
                "dx_m": dx,
                "method": ar.method,
                "order": args.order,
                "prewhiten": args.prewhiten,
                "order_suggestions": criteria,
                "scale": settings.scale,
                "bounds": settings.bounds,
                "bands": fits,
                "empty_stretches": empty,
                "spectrum": { "f": spectrum.f, "psd": spectrum.psd },
                "welch": { "segment": args.welch_segment, "f": welch.f, "psd": welch.psd },
                "bootstrap": bootstrap,
            })
        );
    } else {
        println!(
            "{}: {} order {} PSD of {} ({} samples every {dx} m); AIC, FPE, MDL suggest orders {}, {}, {}",
            record.report.file,
            match ar.method {
                ArMethod::Burg => "Burg",
                ArMethod::YuleWalker => "Yule-Walker",
            },
            args.order,
            if args.raw { "the signal" } else { "the upper envelope" },
            signal.len(),
            criteria.aic,
            criteria.fpe,
            criteria.mdl
        );
        println!("  band (1/m)           a            b     a 95 % bounds            b 95 % bounds      SSE        R2      adj R2   RMSE       dfe");
        for b in &fits {
            println!(
                "  {:>8.4}-{:<8.4} {:>11.4e} {:>6.3}  [{:.3e}, {:.3e}]  [{:.3}, {:.3}]  {:>9.3e}  {:.4}  {:.4}  {:.3e}  {}",
                b.f_lo, b.f_hi, b.a, b.b, b.a_bounds.0, b.a_bounds.1, b.b_bounds.0, b.b_bounds.1, b.sse, b.rsquare,
                b.adjrsquare, b.rmse, b.dfe
            );
        }
        if let Some(boot) = &bootstrap {
            println!(
                "  block bootstrap: {} replicates of {} blocks of {} spans of {} m (from {} starts), seed {}",
                boot["replicates"],
                boot["blocks"],
                boot["block_spans"],
                boot["span_m"],
                boot["block_starts"],
                boot["seed"]
            );
            println!(
                "  band (1/m)           b: bootstrap 95 %     fit's bounds        sd(b)   sd(ln a)  corr(ln a, b)"
            );
            let spread: Vec<BandSpread> = serde_json::from_value(boot["spread"].clone()).map_err(|e| e.to_string())?;
            for (s, b) in spread.iter().zip(&fits) {
                println!(
                    "  {:>8.4}-{:<8.4} [{:.3}, {:.3}]      [{:.3}, {:.3}]    {:.3}   {:.3}    {:+.3}",
                    s.f_lo,
                    s.f_hi,
                    s.b_interval.0,
                    s.b_interval.1,
                    b.b_bounds.0,
                    b.b_bounds.1,
                    s.std_b,
                    s.std_ln_a,
                    s.correlation
                );
            }
        }
    }
    Ok(())
}
