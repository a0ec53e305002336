//! `cwi shape`: TCUD shape-finding of a catenary preset, ideal or with an irregularity (a measured or generated
//! history read off at the dropper and registration points).

use std::path::{Path, PathBuf};

use clap::Args;
use cwi_lab::catenary::{self, CatenaryDesign, Irregularity, Layout, Shape, TcudSettings};
use cwi_lab::io::{self, ImportSettings};

/// Where the contact-wire irregularity comes from (none: the ideal catenary).
#[derive(Args, Clone)]
pub struct IrregularityArgs {
    /// A history file (chainage, CWI or height; anything `cwi inspect` reads), read off at the points.
    #[arg(long, conflicts_with = "psd")]
    pub irregularity: Option<PathBuf>,
    /// Chainage in the history file of the catenary's first support, m (default: the file's first sample).
    #[arg(long, requires = "irregularity")]
    pub start: Option<f64>,
    /// Generate the history instead: `song2020` (Table 1) or a fit JSON from `cwi psd --json`.
    #[arg(long)]
    pub psd: Option<String>,
    /// Sample (seed, 0) of the generated histories.
    #[arg(long, default_value_t = 0, requires = "psd")]
    pub seed: u64,
}

impl IrregularityArgs {
    /// The irregularity at the layout's points, and a one-line description of its source.
    pub fn resolve(&self, design: &CatenaryDesign, layout: &Layout) -> Result<(Irregularity, String), String> {
        if let Some(path) = &self.irregularity {
            let record = io::import_file(path, &ImportSettings::default()).map_err(|e| e.to_string())?;
            let start = self.start.unwrap_or(record.x0_m);
            let irr = Irregularity::from_history(layout, &record.cwi_m, record.dx_m, start - record.x0_m).map_err(
                |e| {
                    format!(
                        "{}: the catenary ({:.0} m from chainage {start} m) does not fit in the record ({:.0} to {:.0} m): {e}",
                        path.display(),
                        design.length(),
                        record.x0_m,
                        record.x0_m + record.length_m()
                    )
                },
            )?;
            return Ok((irr, format!("{} from chainage {start} m", path.display())));
        }
        if let Some(spec) = &self.psd {
            let psd = super::cli::load_psd(spec)?;
            let irr = Irregularity::sampled(layout, design.length(), &psd, self.seed).map_err(|e| e.to_string())?;
            return Ok((irr, format!("PSD {spec}, sample ({}, 0)", self.seed)));
        }
        Ok((Irregularity::none(layout), "none (ideal catenary)".to_string()))
    }
}

pub fn run(
    preset: &str,
    model: Option<&Path>,
    source: &IrregularityArgs,
    out: Option<&Path>,
    json: bool,
) -> Result<(), String> {
    let (design, _) = super::cli::load_catenary(preset, model)?;
    let layout = Layout::new(&design);
    let (irr, described) = source.resolve(&design, &layout)?;
    let shape = catenary::solve(&design, &irr, &TcudSettings::default()).map_err(|e| e.to_string())?;
    if let Some(path) = out {
        write_profile(path, &shape)?;
    }
    if json {
        println!("{}", to_json(&design, &shape, &irr, &described));
    } else {
        print!("{}", summary(&design, &shape, &described));
    }
    Ok(())
}

/// x_m, contact_z_m, messenger_z_m at every station.
fn write_profile(path: &Path, s: &Shape) -> Result<(), String> {
    let mut text = String::from("x_m,contact_z_m,messenger_z_m\n");
    for k in 0..s.layout.stations() {
        text += &format!("{},{:.9},{:.9}\n", s.layout.x[k], s.contact_z[k], s.messenger_z[k]);
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

fn to_json(d: &CatenaryDesign, s: &Shape, irr: &Irregularity, source: &str) -> serde_json::Value {
    let droppers: Vec<_> = s
        .droppers
        .iter()
        .map(|x| {
            serde_json::json!({
                "span": x.site.span, "index": x.site.index, "x_m": x.site.x,
                "unstrained_length_m": x.unstrained_length, "loaded_length_m": x.loaded_length, "force_n": x.force,
                "stitch": x.stitch,
            })
        })
        .collect();
    serde_json::json!({
        "catenary": d.name,
        "irregularity_source": source,
        "irregularity": irr,
        "iterations": s.info.iterations,
        "residual_n": s.info.residual_n,
        "height_error_m": s.info.height_error_m,
        "stations": s.layout.stations(),
        "contact_horizontal_tension_n": s.contact[0].horizontal(),
        "messenger_horizontal_tension_n": s.messenger[0].horizontal(),
        "contact_anchor_tension_n": s.contact[0].tension_left,
        "messenger_anchor_tension_n": s.messenger[0].tension_left,
        "droppers": droppers,
        "stitches": s.stitches.iter().map(|st| serde_json::json!({
            "support": st.support,
            "first_x_m": s.layout.x[st.first_station],
            "tension_n": st.elements[0].tension_left,
            "lowest_z_m": st.z.iter().copied().fold(f64::INFINITY, f64::min),
        })).collect::<Vec<_>>(),
        "reactions": s.reactions,
    })
}

fn summary(d: &CatenaryDesign, s: &Shape, source: &str) -> String {
    let mut t = format!(
        "{}: {} spans, {:.0} m, {} droppers, {} stations; irregularity: {source}\n",
        d.name,
        d.spans.len(),
        d.length(),
        s.droppers.len(),
        s.layout.stations()
    );
    t += &format!(
        "converged in {} iterations, largest force residual {:.2e} N, contact wire within {:.2e} mm of its targets\n",
        s.info.iterations,
        s.info.residual_n,
        s.info.height_error_m * 1e3
    );
    t += &format!(
        "tension at the first anchor: contact {:.1} N (horizontal {:.1} N), messenger {:.1} N (horizontal {:.1} N)\n",
        s.contact[0].tension_left,
        s.contact[0].horizontal(),
        s.messenger[0].tension_left,
        s.messenger[0].horizontal()
    );
    if !s.stitches.is_empty() {
        t += &format!(
            "{} stitch wires at {:.1} N; droppers hanging from them are marked *\n",
            s.stitches.len(),
            s.stitches[0].elements[0].tension_left
        );
    }
    t += "span  dropper     x (m)  unstrained (mm)  loaded (mm)  force (N)\n";
    for x in &s.droppers {
        t += &format!(
            "{:>4}  {:>6}{} {:>8.3}  {:>15.2}  {:>11.2}  {:>9.2}\n",
            x.site.span + 1,
            x.site.index + 1,
            if x.stitch.is_some() { "*" } else { " " },
            x.site.x,
            x.unstrained_length * 1e3,
            x.loaded_length * 1e3,
            x.force
        );
    }
    t
}
