//! `cwi campaign`: the Monte Carlo campaign of the Campaign view on the command line, runs in parallel over
//! threads (each run's result depends only on its speed and seed).

use std::path::{Path, PathBuf};

use clap::Args;
use cwi_lab::campaign::{runs_csv, CampaignPlan, Collected, SpeedResult};
use cwi_lab::dynamics::run::force_run;
use cwi_lab::dynamics::Pantograph;
use rayon::prelude::*;

#[derive(Args)]
pub struct CampaignArgs {
    /// Catenary preset (en50318, benchmark2015, china350) or a design file.
    #[arg(long, default_value = "en50318")]
    catenary: String,
    /// A corrected model (`cwi diagnose --model-out`): its design instead of `--catenary`, and its PSD unless
    /// `--psd` is given.
    #[arg(long, conflicts_with = "catenary")]
    model: Option<PathBuf>,
    /// Pantograph preset (en50318, benchmark2015, dsa380).
    #[arg(long, default_value = "en50318")]
    pantograph: String,
    /// Speeds, km/h, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "250,300")]
    speeds: Vec<f64>,
    /// Irregular catenaries per speed (the ideal one runs too).
    #[arg(long, default_value_t = 100)]
    samples: usize,
    /// `song2020` (Table 1, the default) or a fit JSON from `cwi psd --json`.
    #[arg(long)]
    psd: Option<String>,
    /// Seed of the first sample; sample k uses seed + k (as `cwi simulate --seed`).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Keep the pantograph's own uplift instead of the EN 50367 target mean force (Eq. 13).
    #[arg(long)]
    preset_uplift: bool,
    /// Run speeds at or above the contact wire's wave speed (refused otherwise: the model means nothing there).
    #[arg(long)]
    above_wave_speed: bool,
    /// Threads (default: all).
    #[arg(long)]
    threads: Option<usize>,
    /// Write every run's statistics as CSV (the Campaign view's export).
    #[arg(long)]
    out: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

pub fn run(args: &CampaignArgs) -> Result<(), String> {
    let (design, model) = super::cli::load_catenary(&args.catenary, args.model.as_deref())?;
    let (psd, psd_name) = match (&args.psd, model.as_ref().and_then(|m| m.psd.clone())) {
        (Some(spec), _) => (super::cli::load_psd(spec)?, spec.clone()),
        (None, Some(p)) => (p, "the model's PSD".to_owned()),
        (None, None) => (super::cli::load_psd("song2020")?, "song2020".to_owned()),
    };
    let pantograph = Pantograph::preset(&args.pantograph).map_err(|e| e.to_string())?;
    let plan = CampaignPlan {
        design,
        pantograph,
        speeds_kmh: args.speeds.clone(),
        samples: args.samples,
        psd,
        first_seed: args.seed,
        target_force: !args.preset_uplift,
        above_wave_speed: args.above_wave_speed,
    };
    let runs = plan.runs().map_err(|e| e.to_string())?;
    let pool = super::cli::thread_pool(args.threads.unwrap_or(0))?;
    let results: Vec<_> =
        pool.install(|| runs.par_iter().map(|(key, request)| (*key, force_run(request).map(|r| r.stats))).collect());
    let Collected { speeds, failures } = plan.collect(results);
    for failure in &failures {
        eprintln!("warning: run failed, kept out of the statistics: {failure}");
    }
    if failures.len() == runs.len() {
        return Err(format!("every one of the {} runs failed; the first: {}", runs.len(), failures[0]));
    }
    if let Some(path) = &args.out {
        write_csv(path, &speeds)?;
    }
    if args.json {
        let summary: Vec<_> = speeds
            .iter()
            .map(|r| {
                serde_json::json!({
                    "speed_kmh": r.speed_kmh,
                    "ideal": r.ideal,
                    "std_boxplot_n": r.std_boxplot(),
                    "share_meeting_en50367": r.share_meeting_en50367(),
                    "samples": r.samples,
                })
            })
            .collect();
        println!("{}", serde_json::json!({ "plan": plan, "speeds": summary, "failures": failures }));
    } else {
        println!(
            "{} over {}: the ideal catenary and {} samples of {} per speed, uplift {}",
            plan.pantograph.name,
            plan.design.name,
            plan.samples,
            psd_name,
            if plan.target_force { "the EN 50367 target mean force" } else { "the pantograph's" }
        );
        println!("speed (km/h)  ideal std (N)  median std (N)  IQR (N)        meeting EN 50367");
        for r in &speeds {
            let b = r.std_boxplot();
            println!(
                "{:>12}  {:>13}  {:>14}  {:<13}  {:>5.0} %",
                r.speed_kmh,
                r.ideal.map_or("-".into(), |i| format!("{:.2}", i.std_n)),
                b.as_ref().map_or("-".into(), |b| format!("{:.2}", b.median)),
                b.as_ref().map_or("-".into(), |b| format!("{:.2}-{:.2}", b.q1, b.q3)),
                100.0 * r.share_meeting_en50367()
            );
        }
    }
    Ok(())
}

fn write_csv(path: &Path, speeds: &[SpeedResult]) -> Result<(), String> {
    std::fs::write(path, runs_csv(speeds)).map_err(|e| format!("{}: {e}", path.display()))
}
