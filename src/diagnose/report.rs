//! The diagnosis as a report: the errors at the three levels before and after, the effects found with their
//! parameters, bounds and places, what stays unexplained with its signature, what was tested and why it was or
//! was not claimed, and what the corrected model changes in the ideal catenary's contact force.

use serde::{Deserialize, Serialize};

use super::effects::{Found, Level};
use super::layout::SupportEvidence;
use super::points::Folded;
use super::select::Considered;
use super::spectrum::SpectrumLevel;
use super::structure::{SpanRms, Unexplained};

impl LayoutReport {
    /// The odd spans, for a summary line: `"; 1 odd span left out (1485.0-1525.0 m, 40.0 m)"`, or empty.
    pub fn odd_spans_note(&self) -> String {
        if self.odd_spans_m.is_empty() {
            return String::new();
        }
        let list: Vec<String> =
            self.odd_spans_m.iter().map(|(a, b)| format!("{a:.1}-{b:.1} m, {:.1} m", b - a)).collect();
        let n = self.odd_spans_m.len();
        format!("; {n} odd span{} left out ({})", if n == 1 { "" } else { "s" }, list.join("; "))
    }
}

/// The layout the record shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LayoutReport {
    pub span_m: f64,
    pub dropper_interval_m: f64,
    pub droppers_per_span: usize,
    /// Dropper places from the span's first support, m.
    pub pattern_m: Vec<f64>,
    pub supports: usize,
    /// Where the layout puts them, m of chainage (those within the record).
    #[serde(default)]
    pub supports_m: Vec<f64>,
    pub support_evidence: SupportEvidence,
    /// Layout points where the record shows no held wire, m.
    pub points_not_held_m: Vec<f64>,
    /// Spans at another length than the pattern's, standing alone, support to support, m: left out.
    #[serde(default)]
    pub odd_spans_m: Vec<(f64, f64)>,
}

/// One level's error, before and after.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelError {
    /// What the error is, in words.
    pub measure: String,
    /// Missing (NaN; `null` in JSON) where the level cannot be measured (a record too short for a spectrum).
    #[serde(with = "crate::io::missing::value")]
    pub before: f64,
    #[serde(with = "crate::io::missing::value")]
    pub after: f64,
    pub unit: String,
}

/// A contact-force statistic of the ideal catenary, base model against corrected model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForceComparison {
    pub speed_kmh: f64,
    pub base: Option<ForceFigures>,
    pub corrected: Option<ForceFigures>,
    /// Why a run could not be made.
    pub note: Option<String>,
}

/// Sigma, Fmax, Fsmax = Fm + 3 sigma, Fsmin = Fm - 3 sigma, N.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ForceFigures {
    pub sigma_n: f64,
    pub fmax_n: f64,
    pub fsmax_n: f64,
    pub fsmin_n: f64,
}

/// The record and its residual along the chainage, before and after, on the record's grid: what the
/// dashboard's Residual view draws (kept beside the [`Report`], out of `cwi diagnose --json`, which prints
/// figures, not the record again).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ResidualTrace {
    /// Chainage of the first sample and the sampling interval, m.
    pub x0_m: f64,
    pub dx_m: f64,
    /// The record as diagnosed (spikes out), m.
    #[serde(with = "crate::io::missing::values")]
    pub measured_m: Vec<f64>,
    /// The declared design's residual (its wire between the held points) and the corrected model's, m; NaN
    /// (`null` in JSON) where the record holds no sample the diagnosis used (overlaps).
    #[serde(with = "crate::io::missing::values")]
    pub before_m: Vec<f64>,
    #[serde(with = "crate::io::missing::values")]
    pub after_m: Vec<f64>,
    /// The supports the layout found, and the points the wire is held at, m.
    pub supports_m: Vec<f64>,
    pub held_m: Vec<f64>,
}

impl ResidualTrace {
    /// The three series end to end (to travel as one typed array), and back.
    pub fn take_series(&mut self) -> Vec<f64> {
        let mut all = std::mem::take(&mut self.measured_m);
        all.append(&mut self.before_m);
        all.append(&mut self.after_m);
        all
    }

    pub fn put_series(&mut self, mut all: Vec<f64>) {
        let n = all.len() / 3;
        self.after_m = all.split_off(2 * n);
        self.before_m = all.split_off(n);
        self.measured_m = all;
    }
}

/// Everything `cwi diagnose --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub file: String,
    pub catenary: String,
    pub length_m: f64,
    pub noise_mm: f64,
    pub spikes: usize,
    pub overlaps_m: Vec<(f64, f64)>,
    /// Gaps the import filled but marked unmeasured, left out of every fit, chainage m.
    #[serde(default)]
    pub unmeasured_m: Vec<(f64, f64)>,
    pub layout: LayoutReport,
    /// The level of the effect that explains the most (geometry when none is found), and its error over the
    /// whole record before and after.
    pub primary_level: Level,
    pub rms_before_mm: f64,
    pub rms_after_mm: f64,
    pub geometry: LevelError,
    pub dropper_points: LevelError,
    pub spectrum: LevelError,
    /// The geometry residual's RMS as measured (noise in), before and after, mm.
    pub geometry_raw_rms_mm: (f64, f64),
    pub residual_per_span: Vec<SpanRms>,
    pub folded_before: Folded,
    pub folded_after: Folded,
    pub spectrum_before: Option<SpectrumLevel>,
    pub spectrum_after: Option<SpectrumLevel>,
    pub effects: Vec<Found>,
    pub unexplained: Vec<Unexplained>,
    pub considered: Vec<Considered>,
    pub contact_force: Vec<ForceComparison>,
    /// Stretches of the record left out, m: another layout lies between them and the stretch diagnosed (each
    /// such layout change is an unexplained `layout_change`).
    #[serde(default)]
    pub left_out_m: Vec<(f64, f64)>,
}

impl Report {
    /// What was left out and why, when anything was: `a-b m, ... (the layout changes there: ...)`.
    pub fn left_out_note(&self) -> Option<String> {
        (!self.left_out_m.is_empty()).then(|| {
            format!(
                "{} (the layout changes there: see layout_change below); the figures are of the {:.0} m diagnosed",
                self.left_out_m.iter().map(|(a, b)| format!("{a:.1}-{b:.1} m")).collect::<Vec<_>>().join(", "),
                self.length_m
            )
        })
    }

    /// The unmeasured gaps, when there are any: `1203.4-1208.4 m (5.0 m), ...: not measured, left out of every
    /// fit`.
    pub fn unmeasured_note(&self) -> Option<String> {
        (!self.unmeasured_m.is_empty()).then(|| {
            let list: Vec<String> =
                self.unmeasured_m.iter().map(|(a, b)| format!("{a:.1}-{b:.1} m ({:.1} m)", b - a)).collect();
            format!("{}: not measured (the import filled them), left out of every fit", list.join(", "))
        })
    }

    /// The human summary.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "{}: {:.0} m against {}; noise {:.2} mm, {} spike(s), {} overlap(s)\n",
            self.file,
            self.length_m,
            self.catenary,
            self.noise_mm,
            self.spikes,
            self.overlaps_m.len()
        );
        if let Some(note) = self.unmeasured_note() {
            s += &format!("gaps: {note}\n");
        }
        if let Some(note) = self.left_out_note() {
            s += &format!("left out: {note}\n");
        }
        let l = &self.layout;
        s += &format!(
            "layout: span {:.2} m, {} droppers a span ({:.2} m apart), {} supports ({}){}\n",
            l.span_m,
            l.droppers_per_span,
            l.dropper_interval_m,
            l.supports,
            match l.support_evidence {
                SupportEvidence::Marks => "from the support marks",
                SupportEvidence::Pattern => "from the dropper pattern",
                SupportEvidence::Ambiguous => "ambiguous: every gap alike",
            },
            if l.points_not_held_m.is_empty() {
                String::new()
            } else {
                format!("; {} point(s) not held", l.points_not_held_m.len())
            } + &l.odd_spans_note()
        );
        s += "level            error                                         before      after\n";
        for (name, e) in
            [("geometry", &self.geometry), ("dropper points", &self.dropper_points), ("spectrum", &self.spectrum)]
        {
            s += &format!("{name:<16} {:<44} {:>9.3} {:>9.3} {}\n", e.measure, e.before, e.after, e.unit);
        }
        s += &format!(
            "primary level {:?}: {:.3} mm before, {:.3} mm after\n",
            self.primary_level, self.rms_before_mm, self.rms_after_mm
        );
        if self.effects.is_empty() {
            s += "effects: none claimed\n";
        }
        for f in &self.effects {
            let params: Vec<String> = f
                .params
                .iter()
                .filter(|p| p.name != "chainage" && p.name != "holding_force")
                .map(|p| format!("{} {} [{}, {}] {}", p.name, fmt(p.value), fmt(p.lo), fmt(p.hi), p.unit))
                .collect();
            s += &format!(
                "effect {} ({:?}): {}; at {}; local error {:.2} -> {:.2} mm; {}\n",
                f.kind.name(),
                f.level,
                params.join(", "),
                f.locations_m.iter().map(|x| format!("{x:.2} m")).collect::<Vec<_>>().join(" to "),
                f.local_error_before_mm,
                f.local_error_after_mm,
                f.evidence
            );
        }
        for u in &self.unexplained {
            s += &format!(
                "unexplained ({:?}) {}: {} {}{}\n",
                u.level,
                u.locations_m.iter().map(|x| format!("{x:.2} m")).collect::<Vec<_>>().join(" to "),
                u.shape,
                u.note,
                u.wavelength_m.map_or(String::new(), |w| format!(", wavelength {w:.2} m"))
            );
        }
        for c in &self.contact_force {
            match (&c.base, &c.corrected) {
                (Some(b), Some(a)) => {
                    s += &format!(
                        "ideal catenary at {:.0} km/h: sigma {:.2} -> {:.2} N, Fmax {:.1} -> {:.1} N, Fsmax {:.1} -> {:.1} N, Fsmin {:.1} -> {:.1} N (base -> corrected)\n",
                        c.speed_kmh, b.sigma_n, a.sigma_n, b.fmax_n, a.fmax_n, b.fsmax_n, a.fsmax_n, b.fsmin_n, a.fsmin_n
                    )
                }
                _ => s += &format!("ideal catenary at {:.0} km/h: {}\n", c.speed_kmh, c.note.as_deref().unwrap_or("not run")),
            }
        }
        s
    }
}

fn fmt(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    }
}
