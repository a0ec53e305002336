//! The catalogue of effects the base model lacks, one file each: what each looks like as a regressor, where
//! its candidates are, and what its fitted coefficients mean in a line engineer's words and units.

pub mod concentrated_mass;
pub mod missing_dropper;
pub mod platform_oscillation;
pub mod presag;
pub mod registration;
pub mod tension;

use serde::{Deserialize, Serialize};

/// An effect's name, as a line engineer says it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    Tension,
    MissingDropper,
    SpanPeriodicPresag,
    RegistrationOffset,
    PlatformOscillation,
    ConcentratedMass,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Tension => "tension",
            Kind::MissingDropper => "missing_dropper",
            Kind::SpanPeriodicPresag => "span_periodic_presag",
            Kind::RegistrationOffset => "registration_offset",
            Kind::PlatformOscillation => "platform_oscillation",
            Kind::ConcentratedMass => "concentrated_mass",
        }
    }

    /// The level the effect lives at, where its error is measured.
    pub fn level(self) -> Level {
        match self {
            Kind::Tension | Kind::MissingDropper | Kind::ConcentratedMass | Kind::PlatformOscillation => {
                Level::Geometry
            }
            Kind::SpanPeriodicPresag | Kind::RegistrationOffset => Level::DropperPoints,
        }
    }
}

/// The three levels of the prediction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Level {
    /// Between the dropper points: the wire's shape.
    Geometry,
    /// At the dropper points: their heights' deterministic part.
    DropperPoints,
    /// In the spectrum: the CUE's PSD against the band fit.
    Spectrum,
}

/// A fitted parameter with its 95 % bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Param {
    pub name: String,
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
    pub unit: String,
}

impl Param {
    pub fn new(name: &str, value: f64, (lo, hi): (f64, f64), unit: &str) -> Self {
        Param { name: name.to_owned(), value, lo: lo.min(hi), hi: hi.max(lo), unit: unit.to_owned() }
    }
}

/// An effect found and claimed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Found {
    pub kind: Kind,
    pub level: Level,
    pub params: Vec<Param>,
    /// Where it acts, m: a point, or the ends of stretches.
    pub locations_m: Vec<f64>,
    /// The error where it acts (the level's residual RMS there), before and after, mm.
    pub local_error_before_mm: f64,
    pub local_error_after_mm: f64,
    /// The evidence: the test statistics it passed.
    pub evidence: String,
}
