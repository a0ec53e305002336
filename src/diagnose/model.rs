//! The corrected model as a file (`cwi diagnose --model-out model.json`) that the rest of the tool reads
//! (`cwi shape|simulate|campaign --model model.json`): the declared design with the wires and layout the record
//! showed, the deterministic profile of the dropper points as its pre-sag, the local effects placed in the
//! design's central spans (where a simulation's statistics are taken), the PSD of what remains stochastic, and
//! the corrections that belong to the measurement.

use serde::{Deserialize, Serialize};

use super::effects::{Found, Kind};
use super::layout::LineLayout;
use crate::catenary::{CatenaryDesign, DropperRef, PointMass};
use crate::signal::powerlaw::PowerLawPsd;

/// A correction of the measurement, not of the line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum MeasurementCorrection {
    PlatformOscillation { wavelength_m: f64, amplitude_m: f64, phase_rad: f64 },
}

/// The deterministic part of the dropper points' heights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Deterministic {
    /// Pre-sag at mid-span, m (positive down), beyond the declared design's.
    pub presag_mid_span_m: f64,
    /// Registration points above the dropper pattern, m.
    pub registration_offset_m: f64,
}

/// The corrected model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CorrectedModel {
    /// Format marker and version.
    pub cwi_lab_model: u32,
    pub record: String,
    pub declared: String,
    pub design: CatenaryDesign,
    /// The PSD of the irregularity that remains stochastic (the CUE less the deterministic profile and the
    /// measurement's corrections); `None` when the record is too short for a spectrum.
    pub psd: Option<PowerLawPsd>,
    pub deterministic: Deterministic,
    pub measurement: Vec<MeasurementCorrection>,
    pub effects: Vec<Found>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("{file}: cannot read the model: {reason}")]
    Unreadable { file: String, reason: String },
    #[error("{file}: not a CWI Lab model file: {reason}")]
    Parse { file: String, reason: String },
    #[error("{file}: model format {found} (this version reads format {expected})")]
    Version { file: String, found: u32, expected: u32 },
    #[error("{file}: its design is invalid: {reason}")]
    Design { file: String, reason: String },
}

impl CorrectedModel {
    pub const VERSION: u32 = 1;

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    pub fn from_json(file: &str, text: &str) -> Result<Self, ModelError> {
        let model: CorrectedModel = serde_json::from_str(text)
            .map_err(|e| ModelError::Parse { file: file.to_owned(), reason: e.to_string() })?;
        if model.cwi_lab_model != Self::VERSION {
            return Err(ModelError::Version {
                file: file.to_owned(),
                found: model.cwi_lab_model,
                expected: Self::VERSION,
            });
        }
        model.design.validate().map_err(|e| ModelError::Design { file: file.to_owned(), reason: e.to_string() })?;
        Ok(model)
    }

    #[cfg(not(target_arch = "wasm32"))]
    pub fn load(path: &std::path::Path) -> Result<Self, ModelError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError::Unreadable { file: file.clone(), reason: e.to_string() })?;
        Self::from_json(&file, &text)
    }
}

/// The declared design with what the diagnosis found.
pub fn corrected_design(
    declared: &CatenaryDesign,
    layout: &LineLayout,
    effects: &[Found],
    tension_n: f64,
    deterministic: &Deterministic,
    dropper_of: impl Fn(f64) -> Option<usize>,
    in_span_of: impl Fn(f64) -> f64,
) -> CatenaryDesign {
    let mut d = declared.clone();
    d.name = format!("{}-corrected", declared.name);
    // The record's layout where it differs from the declared one beyond what the layout estimate itself
    // scatters (a span within 1 %, each dropper within 0.5 m: the declared layout stands).
    let agrees = declared.spans.iter().all(|s| (s - layout.span_m).abs() < 0.01 * layout.span_m)
        && declared.droppers.len() == layout.pattern_m.len()
        && declared
            .droppers
            .iter()
            .zip(&layout.pattern_m)
            .all(|(a, b)| (a * layout.span_m / declared.dropper_span - b).abs() < 0.5);
    let span = if agrees { declared.dropper_span } else { (layout.span_m * 100.0).round() / 100.0 };
    if !agrees {
        d.spans = vec![span; declared.spans.len()];
        d.dropper_span = span;
        d.droppers =
            layout.pattern_m.iter().map(|x| (x * 1000.0).round() / 1000.0).filter(|&x| x > 0.0 && x < span).collect();
    }
    // The declared pre-sag, read off at the found droppers' places in the span, plus the deterministic profile.
    d.presag = d
        .droppers
        .iter()
        .map(|&x| {
            let u = x / span;
            declared_presag_at(declared, u)
                + deterministic.presag_mid_span_m * 4.0 * u * (1.0 - u)
                + deterministic.registration_offset_m
        })
        .collect();
    if d.presag.iter().all(|p| p.abs() < 1e-9) {
        d.presag.clear();
    }
    d.contact_wire.tension = tension_n;
    // Local effects in the central spans (not the end spans), one span each, from the middle outwards.
    let n = declared.spans.len();
    let middle = n / 2;
    let order: Vec<usize> = (0..2 * n)
        .filter_map(|k| if k % 2 == 0 { Some(middle + k / 2) } else { middle.checked_sub(k.div_ceil(2)) })
        .filter(|&s| s >= 1 && s + 1 < n)
        .collect();
    let mut next = 0usize;
    let mut place = || {
        let s = order.get(next % order.len().max(1)).copied().unwrap_or(middle);
        next += 1;
        s
    };
    for f in effects {
        match f.kind {
            Kind::MissingDropper => {
                if let Some(j) = f.locations_m.first().and_then(|&x| dropper_of(x)) {
                    if j < d.droppers.len() {
                        d.missing_droppers.push(DropperRef { span: place() + 1, dropper: j + 1 });
                    }
                }
            }
            Kind::ConcentratedMass => {
                if let (Some(&x), Some(m)) = (f.locations_m.first(), f.params.first()) {
                    let s = place();
                    let at = s as f64 * span + in_span_of(x) * span;
                    d.point_masses.push(PointMass {
                        x: (at * 1000.0).round() / 1000.0,
                        mass: m.value.max(0.01),
                        what: format!("found at {x:.2} m of the record"),
                    });
                }
            }
            _ => {}
        }
    }
    d.notes.push(format!(
        "Corrected by cwi diagnose: span {span} m and {} droppers a span ({}); contact-wire tension {:.0} N; \
         pre-sag {:.1} mm at mid-span and registration offset {:.1} mm beyond the declared design; local effects placed in the central spans.",
        d.droppers.len(),
        if agrees { "as declared: the record agrees within 1 % and 0.5 m" } else { "as the record shows them" },
        tension_n,
        deterministic.presag_mid_span_m * 1e3,
        deterministic.registration_offset_m * 1e3
    ));
    d
}

/// The design's pre-sag at position `u` in the span (0 at the supports, linear between its droppers), m.
pub fn declared_presag_at(design: &CatenaryDesign, u: f64) -> f64 {
    let places: Vec<(f64, f64)> = std::iter::once((0.0, 0.0))
        .chain(design.droppers.iter().enumerate().map(|(j, &x)| (x / design.dropper_span, design.presag_at(j))))
        .chain(std::iter::once((1.0, 0.0)))
        .collect();
    places
        .windows(2)
        .find(|w| u >= w[0].0 && u <= w[1].0)
        .map_or(0.0, |w| w[0].1 + (w[1].1 - w[0].1) * (u - w[0].0) / (w[1].0 - w[0].0).max(1e-12))
}
