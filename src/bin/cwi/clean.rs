//! `cwi eemd` and `cwi envelope`: the measurement-cleaning stage on the command line.

use std::io::{IsTerminal, Write};
use std::path::Path;
use std::time::Instant;

use clap::{Args, ValueEnum};
use cwi_lab::io::{self, ImportSettings, Record};
use cwi_lab::signal::clean::{clean, decompose, CleanSettings, Method};
use cwi_lab::signal::eemd::{EemdSettings, RunControl};
use cwi_lab::signal::emd::{EmdSettings, SiftStop};
use cwi_lab::signal::envelope::EnvelopeSettings;
use cwi_lab::signal::extrema::EndRule;
use cwi_lab::signal::imf::{imf_stats, ImfSelection, ImfStats, DEFAULT_MIN_WAVELENGTH_M};
use cwi_lab::signal::overlap::OverlapSettings;
use cwi_lab::signal::sections::SectionSettings;

#[derive(Args)]
pub struct DecompositionArgs {
    #[arg(long, value_enum, default_value_t = MethodArg::Eemd)]
    method: MethodArg,
    /// Ensemble size (EEMD, CEEMDAN).
    #[arg(long, default_value_t = 100)]
    trials: usize,
    /// Noise standard deviation relative to the signal's.
    #[arg(long, default_value_t = 0.2)]
    noise: f64,
    /// Sifting stop: fixed:N, s:S:MAX (S-number) or cauchy:THRESHOLD:MAX.
    #[arg(long, default_value = "fixed:10", value_parser = parse_stop)]
    stop: SiftStop,
    #[arg(long, value_enum, default_value_t = EndsArg::Extrapolate)]
    ends: EndsArg,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Threads; 0 uses every core. Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Rows (IMFs plus residue); default floor(log2 n).
    #[arg(long)]
    modes: Option<usize>,
}

#[derive(Args)]
pub struct SelectionArgs {
    /// Keep IMFs whose mean wavelength is at least this many metres.
    #[arg(long, default_value_t = DEFAULT_MIN_WAVELENGTH_M, conflicts_with = "keep")]
    min_wavelength_m: f64,
    /// Keep exactly these IMFs (1-based, comma separated), e.g. 6,7,8,9 as the paper's numbering.
    #[arg(long, value_delimiter = ',')]
    keep: Option<Vec<usize>>,
    /// Least separation of envelope peaks, m.
    #[arg(long, default_value_t = EnvelopeSettings::default().window_m)]
    window_m: f64,
    /// Rise above the running median that marks an overlap, m.
    #[arg(long, default_value_t = OverlapSettings::default().min_rise_m)]
    overlap_rise_m: f64,
    /// Decompose the raw record, spikes and all (the paper's way), instead of despiking it first.
    #[arg(long)]
    no_despike: bool,
    /// Clean in sections of at most this many samples, each decomposed with a margin on both sides, so that
    /// the decomposition's memory is a section's and not the record's (the dashboard does so above a million
    /// samples, with 262144).
    #[arg(long)]
    section_samples: Option<usize>,
    /// Length decomposed beyond each section's ends and then dropped, m.
    #[arg(long, default_value_t = SectionSettings::default().margin_m)]
    section_margin_m: f64,
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    Emd,
    Eemd,
    Ceemdan,
}

#[derive(Clone, Copy, ValueEnum)]
enum EndsArg {
    Extrapolate,
    Mirror,
}

pub fn parse_stop(text: &str) -> Result<SiftStop, String> {
    let parts: Vec<&str> = text.split(':').collect();
    let int = |s: &str| s.parse::<u32>().map_err(|_| format!("'{s}' is not a whole number"));
    match parts.as_slice() {
        ["fixed", n] => Ok(SiftStop::Fixed { siftings: int(n)? }),
        ["s", s, max] => Ok(SiftStop::SNumber { s: int(s)?, max: int(max)? }),
        ["cauchy", t, max] => {
            Ok(SiftStop::Cauchy { threshold: t.parse().map_err(|_| format!("'{t}' is not a number"))?, max: int(max)? })
        }
        _ => Err(format!("'{text}': expected fixed:N, s:S:MAX or cauchy:THRESHOLD:MAX")),
    }
}

impl DecompositionArgs {
    pub fn settings(&self) -> (Method, EemdSettings, usize) {
        let method = match self.method {
            MethodArg::Emd => Method::Emd,
            MethodArg::Eemd => Method::Eemd,
            MethodArg::Ceemdan => Method::Ceemdan,
        };
        let ends = match self.ends {
            EndsArg::Extrapolate => EndRule::Extrapolate,
            EndsArg::Mirror => EndRule::Mirror,
        };
        let eemd = EemdSettings {
            emd: EmdSettings { stop: self.stop, ends, modes: self.modes },
            trials: self.trials,
            noise: self.noise,
            seed: self.seed,
        };
        (method, eemd, self.threads)
    }
}

impl SelectionArgs {
    fn apply(&self, settings: &mut CleanSettings) {
        settings.selection = match &self.keep {
            Some(keep) => ImfSelection::Indices { keep: keep.clone() },
            None => ImfSelection::MinWavelength { metres: self.min_wavelength_m },
        };
        settings.envelope.window_m = self.window_m;
        settings.overlaps.min_rise_m = self.overlap_rise_m;
        if self.no_despike {
            settings.despike = None;
        }
        settings.sections =
            self.section_samples.map(|samples| SectionSettings { samples, margin_m: self.section_margin_m });
    }
}

/// Progress on stderr when it is a terminal.
fn progress_line(done: usize, total: usize) {
    let mut err = std::io::stderr();
    if err.is_terminal() {
        let _ = write!(err, "\r{done}/{total} trials");
        if done == total {
            let _ = writeln!(err);
        }
    }
}

fn clean_settings(decomposition: &DecompositionArgs) -> (CleanSettings, usize) {
    let (method, eemd, threads) = decomposition.settings();
    (CleanSettings { method, eemd, ..CleanSettings::default() }, threads)
}

pub fn run_eemd(
    file: &Path,
    import: &ImportSettings,
    args: &DecompositionArgs,
    out: Option<&Path>,
    json: bool,
) -> Result<(), String> {
    let record = io::import_file(file, import).map_err(|e| e.to_string())?;
    let (settings, threads) = clean_settings(args);
    cwi_lab::limits::check_count("threads", threads.max(1) as u64, 1024, "threads of one machine")
        .map_err(|e| e.to_string())?;
    let control = RunControl { progress: Some(&progress_line), threads, ..RunControl::default() };
    let start = Instant::now();
    let d = decompose(&record.cwi_m, &settings, &control).map_err(|e| e.to_string())?;
    let seconds = start.elapsed().as_secs_f64();
    let stats = imf_stats(&d, record.dx_m);
    if let Some(path) = out {
        write_imfs(path, &record, &d.imfs, &d.residue)?;
    }
    if json {
        println!(
            "{}",
            serde_json::json!({
                "file": record.report.file,
                "samples": record.cwi_m.len(),
                "dx_m": record.dx_m,
                "method": settings.method,
                "settings": settings.eemd,
                "rows": d.imfs.len() + 1,
                "imfs": stats,
                "seconds": seconds,
                "out": out.map(|p| p.display().to_string()),
            })
        );
    } else {
        println!(
            "{}: {:?} of {} samples every {} m: {} IMFs and the residue in {seconds:.2} s",
            record.report.file,
            settings.method,
            record.cwi_m.len(),
            record.dx_m,
            d.imfs.len()
        );
        print!("{}", stats_table(&stats));
        if let Some(path) = out {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}

pub fn run_envelope(
    file: &Path,
    import: &ImportSettings,
    args: &DecompositionArgs,
    selection: &SelectionArgs,
    out: Option<&Path>,
    json: bool,
) -> Result<(), String> {
    let record = io::import_file(file, import).map_err(|e| e.to_string())?;
    let (mut settings, threads) = clean_settings(args);
    selection.apply(&mut settings);
    cwi_lab::limits::check_count("threads", threads.max(1) as u64, 1024, "threads of one machine")
        .map_err(|e| e.to_string())?;
    let control = RunControl { progress: Some(&progress_line), threads, ..RunControl::default() };
    let c = clean(&record, &settings, &control).map_err(|e| e.to_string())?;
    if let Some(path) = out {
        let mut w = String::from("chainage_m,cleaned_m,cue_m\n");
        // The envelope lives on the record with overlaps cut out: walk the kept segments.
        let mut j = 0;
        for &(a, b) in &c.segments {
            for i in a..b {
                w += &format!("{},{},{}\n", record.x_m(i), c.cleaned_m[i], c.envelope.cue_m[j]);
                j += 1;
            }
        }
        std::fs::write(path, w).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let peaks_m = &c.peaks_m;
    if json {
        println!(
            "{}",
            serde_json::json!({
                "file": record.report.file,
                "spikes": c.spikes.len(),
                "kept_imfs": c.kept,
                "imfs": c.stats,
                "overlaps": c.overlaps,
                "overlaps_m": c.overlaps.iter().map(|o| [o.start_m, o.end_m]).collect::<Vec<_>>(),
                "segments": c.segments,
                "peaks": c.envelope.peaks.len(),
                "peaks_m": peaks_m,
                "dropper_interval_m": c.envelope.dropper_interval_m,
                "span_m": c.envelope.span_m,
                "window_m": settings.envelope.window_m,
                "cue_samples": c.envelope.cue_m.len(),
                "sections": c.sections,
            })
        );
    } else {
        if c.sections.is_empty() {
            println!(
                "{}: {} spike(s) replaced; kept IMFs {:?} (and the residue)",
                record.report.file,
                c.spikes.len(),
                c.kept
            );
        } else {
            println!(
                "{}: {} spike(s) replaced; cleaned in {} sections",
                record.report.file,
                c.spikes.len(),
                c.sections.len()
            );
            for s in &c.sections {
                println!(
                    "section {}: {:.1}-{:.1} m, kept IMFs {:?} of {} (and the residue)",
                    s.section.index + 1,
                    record.x_m(s.section.core.0),
                    record.x_m(s.section.core.1 - 1),
                    s.kept,
                    s.imfs
                );
            }
        }
        for o in &c.overlaps {
            println!(
                "overlap {:.1}-{:.1} m, rising {:.0} mm at {:.1} m: cut out",
                o.start_m,
                o.end_m,
                o.rise_m * 1e3,
                o.peak_m
            );
        }
        println!(
            "{} envelope peaks (dropper points) at least {} m apart; dropper interval {:.2} m; span {}",
            c.envelope.peaks.len(),
            settings.envelope.window_m,
            c.envelope.dropper_interval_m,
            c.envelope.span_m.map_or("not evident".to_owned(), |s| format!("{s:.2} m"))
        );
    }
    Ok(())
}

fn stats_table(stats: &[ImfStats]) -> String {
    let mut s = String::from("  IMF   mean wavelength (m)   RMS (mm)   energy (%)\n");
    for st in stats {
        s += &format!(
            "  {:>3}   {:>19.2}   {:>8.3}   {:>10.2}\n",
            st.index,
            st.mean_wavelength_m,
            st.mean_square_m2.sqrt() * 1e3,
            100.0 * st.energy_fraction
        );
    }
    s
}

fn write_imfs(path: &Path, record: &Record, imfs: &[Vec<f64>], residue: &[f64]) -> Result<(), String> {
    let mut text = String::from("chainage_m");
    for k in 1..=imfs.len() {
        text += &format!(",imf_{k}");
    }
    text += ",residue\n";
    for i in 0..residue.len() {
        text += &format!("{}", record.x_m(i));
        for imf in imfs {
            text += &format!(",{}", imf[i]);
        }
        text += &format!(",{}\n", residue[i]);
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}
