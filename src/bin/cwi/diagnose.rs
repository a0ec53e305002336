//! `cwi diagnose` (the residual loop: a measured record against the declared design, the effects the model
//! lacks, the corrected model) and `cwi synth-record` (measured records with known effects, their truth apart).

use std::path::{Path, PathBuf};

use clap::Args;
use cwi_lab::catenary::CatenaryDesign;
use cwi_lab::diagnose::synth::{synth_record, Effect, RecordSpec};
use cwi_lab::diagnose::{diagnose, DiagnoseSettings};
use cwi_lab::io;

use super::cli::ImportArgs;

#[derive(Args)]
pub struct DiagnoseArgs {
    /// The measured record (anything `cwi inspect` reads).
    file: PathBuf,
    #[command(flatten)]
    import: ImportArgs,
    /// The line's declared design: a preset (china350, en50318, benchmark2015) or a design JSON file (the format
    /// of assets/catenaries/). It gives the wires; the layout is found in the record.
    #[arg(long)]
    catenary: String,
    /// Write the corrected model (design, deterministic profile, PSD, measurement corrections) to this file;
    /// `cwi shape|simulate|campaign --model` read it.
    #[arg(long)]
    model_out: Option<PathBuf>,
    /// Pantograph of the contact-force comparison (en50318, benchmark2015, dsa380).
    #[arg(long, default_value = "dsa380")]
    pantograph: String,
    /// Speeds of the contact-force comparison, km/h.
    #[arg(long, value_delimiter = ',', default_values_t = vec![300.0, 350.0])]
    speeds: Vec<f64>,
    /// Skip the contact-force comparison (the slowest part: two simulations per speed).
    #[arg(long)]
    no_contact_force: bool,
    /// Print the report as one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
}

pub fn run_diagnose(args: &DiagnoseArgs) -> Result<(), String> {
    let design = CatenaryDesign::load(&args.catenary).map_err(|e| e.to_string())?;
    let record = io::import_file(&args.file, &args.import.settings()).map_err(|e| e.to_string())?;
    let settings = DiagnoseSettings {
        pantograph: cwi_lab::dynamics::Pantograph::preset(&args.pantograph).map_err(|e| e.to_string())?,
        speeds_kmh: args.speeds.clone(),
        contact_force: !args.no_contact_force,
        ..DiagnoseSettings::default()
    };
    let d =
        diagnose(&record, &design, &settings).map_err(|e| format!("{}: {e}; nothing claimed", args.file.display()))?;
    if let Some(path) = &args.model_out {
        std::fs::write(path, d.model.to_json()).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&d.report).map_err(|e| e.to_string())?);
    } else {
        print!("{}", d.report.summary());
        if let Some(path) = &args.model_out {
            println!("corrected model written to {}", path.display());
        }
    }
    Ok(())
}

#[derive(Args)]
pub struct SynthRecordArgs {
    /// A record specification as JSON (the fields of `RecordSpec`, any subset); the flags below override it.
    #[arg(long)]
    spec: Option<PathBuf>,
    /// Record length, m.
    #[arg(long)]
    length: Option<f64>,
    /// Sampling interval, m.
    #[arg(long)]
    dx: Option<f64>,
    /// Span, m.
    #[arg(long)]
    span: Option<f64>,
    /// Droppers a span.
    #[arg(long)]
    droppers: Option<usize>,
    /// Sensor noise, mm (standard deviation).
    #[arg(long)]
    noise_mm: Option<f64>,
    #[arg(long)]
    seed: Option<u64>,
    /// An effect as JSON, repeatable: `{"kind":"tension","factor":0.9,"section":null}`,
    /// `{"kind":"missing_dropper","x_m":612}`, `{"kind":"span_periodic_presag","mid_span_m":0.012}`,
    /// `{"kind":"registration_offset","offset_m":0.01}`,
    /// `{"kind":"platform_oscillation","wavelength_m":23.7,"amplitude_m":0.001,"phase":0,"modulation":0}`,
    /// `{"kind":"concentrated_mass","x_m":611,"mass_kg":12}`,
    /// `{"kind":"bent_wire","x_m":800,"amplitude_m":0.004,"length_m":3}`, `{"kind":"measurement_step","x_m":900,"height_m":0.008}`, `{"kind":"tension_gradient","to_factor":0.9}` (the last three outside the diagnosis' catalogue).
    #[arg(long, value_parser = effect)]
    effect: Vec<Effect>,
    /// The record, as CSV.
    #[arg(long)]
    out: PathBuf,
    /// The truth (supports, droppers, sections and their tensions, overlaps, effects as placed) as JSON, kept
    /// apart from the record.
    #[arg(long)]
    truth: Option<PathBuf>,
}

fn effect(text: &str) -> Result<Effect, String> {
    serde_json::from_str(text).map_err(|e| format!("not an effect: {e}"))
}

pub fn run_synth_record(args: &SynthRecordArgs) -> Result<(), String> {
    let mut spec = match &args.spec {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
            serde_json::from_str::<RecordSpec>(&text)
                .map_err(|e| format!("{}: not a record specification: {e}", path.display()))?
        }
        None => RecordSpec::default(),
    };
    let set = |target: &mut f64, v: Option<f64>| {
        if let Some(v) = v {
            *target = v;
        }
    };
    set(&mut spec.length_m, args.length);
    set(&mut spec.dx_m, args.dx);
    set(&mut spec.span_m, args.span);
    set(&mut spec.noise_m, args.noise_mm.map(|v| v / 1000.0));
    if let Some(d) = args.droppers {
        spec.droppers = d;
    }
    if let Some(s) = args.seed {
        spec.seed = s;
    }
    spec.effects.extend(args.effect.iter().cloned());
    let made = synth_record(&spec).map_err(|e| e.to_string())?;
    write(&args.out, &made.text)?;
    if let Some(path) = &args.truth {
        write(path, &serde_json::to_string_pretty(&made.truth).map_err(|e| e.to_string())?)?;
    }
    println!(
        "{}: {:.0} m every {} m, span {} m, {} droppers a span, {} effect(s){}",
        args.out.display(),
        spec.length_m,
        spec.dx_m,
        spec.span_m,
        spec.droppers,
        spec.effects.len(),
        args.truth.as_ref().map_or(String::new(), |p| format!("; truth in {}", p.display()))
    );
    Ok(())
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}
