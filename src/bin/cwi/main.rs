//! `cwi`: the CWI Lab engine on the command line. Every subcommand prints a human summary, or with `--json`
//! one JSON object; errors go to stderr with a non-zero exit code.

#[cfg(not(target_arch = "wasm32"))]
mod bench;
#[cfg(not(target_arch = "wasm32"))]
mod campaign;
#[cfg(not(target_arch = "wasm32"))]
mod clean;
#[cfg(not(target_arch = "wasm32"))]
mod coverage;
#[cfg(not(target_arch = "wasm32"))]
mod diagnose;
#[cfg(not(target_arch = "wasm32"))]
mod psd;
#[cfg(not(target_arch = "wasm32"))]
mod shape;
#[cfg(not(target_arch = "wasm32"))]
mod simulate;
#[cfg(not(target_arch = "wasm32"))]
mod trailing;

#[cfg(not(target_arch = "wasm32"))]
pub mod cli {
    use std::path::PathBuf;
    use std::process::ExitCode;

    use clap::{Args, Parser, Subcommand, ValueEnum};
    use cwi_lab::io::{self, ColumnKind, ColumnRef, Delimiter, ImportSettings, LengthUnit, NominalHeight, Record};

    use cwi_lab::signal::overlap::OverlapSettings;
    use cwi_lab::signal::powerlaw::PowerLawPsd;
    use cwi_lab::signal::spikes::SpikeSettings;
    use cwi_lab::signal::survey::{survey, Survey};
    use cwi_lab::signal::synth::{expected_variance, history, SynthSettings};

    use super::{bench, campaign, clean, coverage, diagnose, psd, shape, simulate};

    #[derive(Parser)]
    #[command(
        name = "cwi",
        version,
        about = "Contact-wire irregularity stochastics and pantograph-catenary interaction"
    )]
    struct Cli {
        #[command(subcommand)]
        command: Command,
    }

    #[derive(Subcommand)]
    enum Command {
        /// Import a measurement file and report what was detected: columns, units, spacing, length, gaps.
        Inspect {
            file: PathBuf,
            #[command(flatten)]
            import: ImportArgs,
            /// Print one JSON object instead of the summary.
            #[arg(long)]
            json: bool,
        },
        /// Decompose a measurement's CWI by EMD, EEMD or CEEMDAN; report each IMF and optionally write them.
        Eemd {
            file: PathBuf,
            #[command(flatten)]
            import: ImportArgs,
            #[command(flatten)]
            decomposition: clean::DecompositionArgs,
            /// Write the IMFs and the residue as CSV (chainage_m, imf_1, ..., residue) to this file.
            #[arg(long)]
            out: Option<PathBuf>,
            #[arg(long)]
            json: bool,
        },
        /// Clean a measurement (decomposition, IMF selection, overlap removal) and extract its upper envelope.
        Envelope {
            file: PathBuf,
            #[command(flatten)]
            import: ImportArgs,
            #[command(flatten)]
            decomposition: clean::DecompositionArgs,
            #[command(flatten)]
            selection: clean::SelectionArgs,
            /// Write chainage_m, cleaned_m, cue_m (overlaps cut out) as CSV to this file.
            #[arg(long)]
            out: Option<PathBuf>,
            #[arg(long)]
            json: bool,
        },
        /// PSD (Burg AR by default, the paper's Yule-Walker with --method yule-walker; Welch beside it) and
        /// band-wise power-law fit with MATLAB's statistics and bounds that count the record's information.
        Psd {
            file: PathBuf,
            #[command(flatten)]
            import: ImportArgs,
            #[command(flatten)]
            psd: psd::PsdArgs,
        },
        /// Random irregularity histories with a given PSD (random-phase inverse FFT), one CSV per sample.
        Generate {
            /// `song2020` (the paper's Table 1) or a JSON file with `bands: [{f_lo, f_hi, a, b}, ...]`.
            #[arg(long, default_value = "song2020")]
            psd: String,
            /// History length, m.
            #[arg(long, default_value_t = SynthSettings::default().length_m)]
            length: f64,
            /// Sampling interval, m.
            #[arg(long, default_value_t = SynthSettings::default().dx_m)]
            dx: f64,
            /// Shortest and longest wavelength, m (the library's defaults, which `cwi psd` fits back: 0.5 m is the
            /// Nyquist wavelength at 0.25 m, so no band of the fit lies where the history has no content).
            #[arg(long, default_value_t = SynthSettings::default().wavelength_min_m)]
            min_wavelength: f64,
            #[arg(long, default_value_t = SynthSettings::default().wavelength_max_m)]
            max_wavelength: f64,
            /// Rayleigh-distributed amplitudes instead of exact ones.
            #[arg(long)]
            rayleigh: bool,
            #[arg(long, default_value_t = 0)]
            seed: u64,
            /// Samples; sample i is (seed, i) and is the same on every machine.
            #[arg(long, default_value_t = 1)]
            count: u64,
            /// Directory for sample_<i>.csv (chainage_m, cwi_m); created if missing.
            #[arg(long)]
            out: PathBuf,
            #[arg(long)]
            json: bool,
        },
        /// Static shape of a catenary by TCUD, ideal or with the contact wire held at an irregularity:
        /// dropper lengths, tensions, reactions and the residual.
        Shape {
            /// Catenary preset (en50318, benchmark2015, china350, china350-song2020) or a design file in the presets' JSON format
            /// (assets/catenaries/*.json; add `"stitch": {"length": 18, "wire": {...}}` for a stitched catenary).
            #[arg(long, default_value = "china350")]
            catenary: String,
            /// A corrected model (`cwi diagnose --model-out`): its design instead of `--catenary`.
            #[arg(long, conflicts_with = "catenary")]
            model: Option<PathBuf>,
            #[command(flatten)]
            irregularity: shape::IrregularityArgs,
            /// Write x_m, contact_z_m, messenger_z_m at every station as CSV to this file.
            #[arg(long)]
            out: Option<PathBuf>,
            #[arg(long)]
            json: bool,
        },
        /// Pantograph-catenary dynamics: contact force statistics (EN 50318 quantities) of one run.
        Simulate(simulate::SimulateArgs),
        /// Validation cases: `en50318` prints each quantity beside its reference range.
        Validate(simulate::ValidateArgs),
        /// Monte Carlo campaign: the ideal catenary and PSD samples at several speeds; every contact-force
        /// statistic per speed against the ideal catenary and EN 50367 (`--shard K/N` runs a slice of it).
        Campaign(campaign::CampaignArgs),
        /// Joins the slices of a campaign (`cwi campaign --shard K/N --out SLICE`) into the outputs of one
        /// unsharded run, byte for byte.
        Merge(campaign::MergeArgs),
        /// The residual loop: a measured record against the line's declared design; the residual at three
        /// levels, the effects the model lacks (fitted, with 95 % bounds), what stays unexplained, the error
        /// before and after, and the corrected model.
        Diagnose(diagnose::DiagnoseArgs),
        /// A measured record of a synthetic line with optional effects, and its truth written apart.
        SynthRecord(diagnose::SynthRecordArgs),
        /// Whether a campaign's intervals with the fit's uncertainty cover what the true PSD gives: synthetic
        /// records of a known PSD fitted, their uncertainty drawn (block bootstrap, record bounds), a campaign
        /// on each (docs/validation.md).
        FitCoverage(coverage::FitCoverageArgs),
        /// Benchmarks of the engine (see docs/perf.md).
        Bench {
            #[command(subcommand)]
            what: bench::BenchCommand,
        },
    }

    /// Overrides for every guess the importer makes.
    #[derive(Args)]
    pub struct ImportArgs {
        #[arg(long, value_enum)]
        delimiter: Option<DelimiterArg>,
        /// The first data line is a header (default: detected).
        #[arg(long, conflicts_with = "no_header")]
        header: bool,
        /// The first data line is data.
        #[arg(long)]
        no_header: bool,
        /// The chainage column: its 1-based number or its header name (`"Location [km+m]"`, `Location`).
        #[arg(long, value_name = "NAME|NUMBER", value_parser = column_ref)]
        chainage_column: Option<ColumnRef>,
        /// The height (or irregularity) column: its 1-based number or its header name.
        #[arg(long, value_name = "NAME|NUMBER", value_parser = column_ref)]
        height_column: Option<ColumnRef>,
        /// Which section to import when the chainage restarts or breaks off (1-based; default: the longest).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
        section: Option<u32>,
        #[arg(long, value_parser = unit)]
        chainage_unit: Option<LengthUnit>,
        #[arg(long, value_parser = unit)]
        height_unit: Option<LengthUnit>,
        /// What the vertical column holds: height or irregularity.
        #[arg(long, value_parser = kind)]
        kind: Option<ColumnKind>,
        /// Read `5301,25` as 5301.25 (default: detected).
        #[arg(long)]
        decimal_comma: bool,
        /// Nominal height to remove, m (default: the median height).
        #[arg(long)]
        nominal_height_m: Option<f64>,
        /// Output sampling interval, m (default: the median chainage step).
        #[arg(long)]
        dx_m: Option<f64>,
        /// Longest gap filled by interpolation and read as measured, m.
        #[arg(long, default_value_t = ImportSettings::default().max_gap_m)]
        max_gap_m: f64,
        /// Longest gap filled and marked unmeasured (left out of the diagnosis), m; a longer one splits the
        /// file into sections.
        #[arg(long, default_value_t = ImportSettings::default().max_unmeasured_m)]
        max_unmeasured_m: f64,
    }

    #[derive(Clone, Copy, ValueEnum)]
    enum DelimiterArg {
        Comma,
        Semicolon,
        Tab,
        Whitespace,
    }

    fn unit(text: &str) -> Result<LengthUnit, String> {
        LengthUnit::from_symbol(text).ok_or_else(|| format!("'{text}': expected mm, m or km"))
    }

    fn kind(text: &str) -> Result<ColumnKind, String> {
        ColumnKind::from_name(text).ok_or_else(|| format!("'{text}': expected height or irregularity"))
    }

    impl ImportArgs {
        pub fn settings(&self) -> ImportSettings {
            ImportSettings {
                delimiter: self.delimiter.map(|d| match d {
                    DelimiterArg::Comma => Delimiter::Comma,
                    DelimiterArg::Semicolon => Delimiter::Semicolon,
                    DelimiterArg::Tab => Delimiter::Tab,
                    DelimiterArg::Whitespace => Delimiter::Whitespace,
                }),
                has_header: if self.header {
                    Some(true)
                } else if self.no_header {
                    Some(false)
                } else {
                    None
                },
                chainage_column: self.chainage_column.clone(),
                height_column: self.height_column.clone(),
                chainage_unit: self.chainage_unit,
                height_unit: self.height_unit,
                height_kind: self.kind,
                decimal_comma: self.decimal_comma.then_some(true),
                nominal_height: self.nominal_height_m.map_or(NominalHeight::Median, NominalHeight::Given),
                dx_m: self.dx_m,
                max_gap_m: self.max_gap_m,
                max_unmeasured_m: self.max_unmeasured_m,
                section: self.section.map(|k| k as usize),
            }
        }
    }

    fn column_ref(text: &str) -> Result<ColumnRef, String> {
        ColumnRef::parse_field("column", text)
            .map_err(|e| e.expected)?
            .ok_or_else(|| "expected a column number (1, 2, ...) or a header name".to_owned())
    }

    pub fn main() -> ExitCode {
        let cli = Cli::parse();
        let result = match cli.command {
            Command::Inspect { file, import, json } => inspect(&file, &import.settings(), json),
            Command::Eemd { file, import, decomposition, out, json } => {
                clean::run_eemd(&file, &import.settings(), &decomposition, out.as_deref(), json)
            }
            Command::Envelope { file, import, decomposition, selection, out, json } => {
                clean::run_envelope(&file, &import.settings(), &decomposition, &selection, out.as_deref(), json)
            }
            Command::Bench { what } => bench::run(what),
            Command::Shape { catenary, model, irregularity, out, json } => {
                shape::run(&catenary, model.as_deref(), &irregularity, out.as_deref(), json)
            }
            Command::Simulate(args) => simulate::run_simulate(&args),
            Command::Validate(args) => simulate::run_validate(&args),
            Command::Campaign(args) => campaign::run(&args),
            Command::Merge(args) => campaign::run_merge(&args),
            Command::Diagnose(args) => diagnose::run_diagnose(&args),
            Command::SynthRecord(args) => diagnose::run_synth_record(&args),
            Command::FitCoverage(args) => coverage::run(&args),
            Command::Psd { file, import, psd } => psd::run(&file, &import.settings(), &psd),
            Command::Generate { psd, length, dx, min_wavelength, max_wavelength, rayleigh, seed, count, out, json } => {
                let settings = SynthSettings {
                    length_m: length,
                    dx_m: dx,
                    wavelength_min_m: min_wavelength,
                    wavelength_max_m: max_wavelength,
                    rayleigh,
                    seed,
                };
                generate(&psd, &settings, count, &out, json)
            }
        };
        match result {
            Ok(()) => ExitCode::SUCCESS,
            Err(message) => {
                eprintln!("error: {message}");
                ExitCode::FAILURE
            }
        }
    }

    fn inspect(file: &std::path::Path, settings: &ImportSettings, json: bool) -> Result<(), String> {
        let record = io::import_file(file, settings).map_err(|e| e.to_string())?;
        let survey = survey(&record, &SpikeSettings::default(), &OverlapSettings::default());
        if json {
            println!("{}", inspect_json(&record, &survey));
        } else {
            print!("{}", inspect_summary(&record, &survey));
        }
        Ok(())
    }

    fn inspect_json(record: &Record, survey: &Survey) -> serde_json::Value {
        let r = &record.report;
        let (lo, hi) = min_max(&record.cwi_m);
        serde_json::json!({
            "file": r.file,
            "rows": r.rows,
            "samples": r.samples,
            "dx_m": r.dx_m,
            "length_m": r.length_m,
            "first_chainage_m": r.first_chainage_m,
            "nominal_height_m": record.nominal_height_m,
            "cwi_min_m": lo,
            "cwi_max_m": hi,
            "units": { "chainage": r.chainage_unit, "height": r.height_unit, "kind": r.height_kind },
            "delimiter": r.detected.delimiter,
            "decimal_comma": r.detected.decimal_comma,
            "header": r.detected.header,
            "columns": { "chainage": r.detected.chainage_column + 1, "height": r.detected.height_column + 1 },
            "reversed": r.reversed,
            "duplicates": r.duplicates,
            "missing_values": r.missing_values,
            "gaps": r.gaps,
            "resampled": r.resampled,
            "spikes": survey.spikes.len(),
            "spikes_m": survey.spikes.iter().map(|s| s.chainage_m).collect::<Vec<_>>(),
            "overlaps_m": survey.overlaps.iter().map(|o| [o.start_m, o.end_m]).collect::<Vec<_>>(),
            "chainage_km_plus_m": r.detected.chainage_km_plus_m,
            "metadata": r.detected.preamble,
            "column_roles": r.detected.columns,
            "channels": record.channels.iter().map(|c| serde_json::json!({
                "name": c.name, "column": c.column, "role": c.role, "wire": c.wire, "unit": c.unit,
                "present": c.present(), "range": c.range(),
            })).collect::<Vec<_>>(),
            "sections": r.sections,
            "section": r.section + 1,
            "notes": r.detected.notes,
            "warnings": r.warnings,
        })
    }

    fn inspect_summary(record: &Record, survey: &Survey) -> String {
        let r = &record.report;
        let (lo, hi) = min_max(&record.cwi_m);
        let mut s = format!(
            "{}: {} rows -> {} samples every {} m over {:.2} m (from chainage {:.3} m)\n",
            r.file, r.rows, r.samples, r.dx_m, r.length_m, r.first_chainage_m
        );
        s += &format!(
            "nominal height {:.4} m removed; CWI from {:.1} to {:.1} mm\n",
            record.nominal_height_m,
            lo * 1e3,
            hi * 1e3
        );
        for m in &r.detected.preamble {
            let key = m.kind.as_deref().unwrap_or(&m.key);
            s += &format!("{}: {} (line {})\n", if key.is_empty() { "note" } else { key }, m.value, m.line);
        }
        for note in &r.detected.notes {
            s += &format!("  {note}\n");
        }
        for c in &record.channels {
            let range = c.range().map_or("no values".to_owned(), |(lo, hi)| format!("{lo:.4} to {hi:.4} {}", c.unit));
            s += &format!(
                "side channel '{}' ({}): {} of {} samples, {range}\n",
                c.name,
                c.role.describe(),
                c.present(),
                c.values.len()
            );
        }
        for w in &r.warnings {
            s += &format!("warning: {w}\n");
        }
        s += &format!(
            "{} spike(s) over {} mm from a {} m running median\n",
            survey.spikes.len(),
            SpikeSettings::default().min_jump_m * 1e3,
            SpikeSettings::default().window_m
        );
        for o in &survey.overlaps {
            s += &format!("overlap {:.1}-{:.1} m, rising {:.0} mm\n", o.start_m, o.end_m, o.rise_m * 1e3);
        }
        s
    }

    /// The catenary to run: the corrected model's design when `model` (a `cwi diagnose --model-out` file) is
    /// given, else the preset or design file `catenary`; with the model, for its PSD.
    pub fn load_catenary(
        catenary: &str,
        model: Option<&std::path::Path>,
    ) -> Result<(cwi_lab::catenary::CatenaryDesign, Option<cwi_lab::diagnose::model::CorrectedModel>), String> {
        match model {
            Some(path) => {
                let m = cwi_lab::diagnose::model::CorrectedModel::load(path).map_err(|e| e.to_string())?;
                Ok((m.design.clone(), Some(m)))
            }
            None => Ok((cwi_lab::catenary::CatenaryDesign::load(catenary).map_err(|e| e.to_string())?, None)),
        }
    }

    /// A thread pool of `threads` threads (0: one per core), at most 1024.
    pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, String> {
        cwi_lab::limits::check_count("threads", threads.max(1) as u64, 1024, "threads of one machine")
            .map_err(|e| e.to_string())?;
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| format!("threads: {e}"))
    }

    /// A PSD by preset name or from a JSON file with `bands` (what `cwi psd --json` writes).
    pub fn load_psd(spec: &str) -> Result<PowerLawPsd, String> {
        if let Some(p) = PowerLawPsd::preset(spec) {
            return Ok(p);
        }
        let text = std::fs::read_to_string(spec)
            .map_err(|e| format!("{spec}: not a preset (song2020) and not a readable file: {e}"))?;
        serde_json::from_str::<PowerLawPsd>(&text)
            .map_err(|e| format!("{spec}: expected a JSON object with bands [{{f_lo, f_hi, a, b}}, ...]: {e}"))
    }

    fn generate(
        spec: &str,
        settings: &SynthSettings,
        count: u64,
        out: &std::path::Path,
        json: bool,
    ) -> Result<(), String> {
        let psd = load_psd(spec)?;
        psd.validate().map_err(|e| format!("{spec}: {e}"))?;
        cwi_lab::limits::check_count("count", count, cwi_lab::limits::MAX_HISTORIES, "histories one run writes")
            .map_err(|e| e.to_string())?;
        std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
        let expected = expected_variance(|f| psd.at(f), settings).map_err(|e| e.to_string())?;
        let mut files = Vec::new();
        for i in 0..count {
            let x = history(|f| psd.at(f), settings, i).map_err(|e| e.to_string())?;
            let mut text = String::from("chainage_m,cwi_m\n");
            for (k, v) in x.iter().enumerate() {
                text += &format!("{},{v:.9e}\n", k as f64 * settings.dx_m);
            }
            let path = out.join(format!("sample_{i}.csv"));
            std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
            files.push(path.display().to_string());
        }
        if json {
            println!(
                "{}",
                serde_json::json!({"psd": psd, "settings": settings, "rms_m": expected.sqrt(), "files": files})
            );
        } else {
            println!(
                "{count} history(ies) of {} m every {} m, RMS {:.2} mm from the PSD, in {}",
                settings.length_m,
                settings.dx_m,
                expected.sqrt() * 1e3,
                out.display()
            );
        }
        Ok(())
    }

    fn min_max(v: &[f64]) -> (f64, f64) {
        v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)))
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {
    // The CLI is native only; the browser entry is the `app` binary.
}
