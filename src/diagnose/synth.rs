//! Measured records made as a measuring car would see a real line, with optional effects and their truth
//! written apart (`cwi synth-record`): the test bench of the residual loop. Nothing of the truth reaches the
//! diagnosis, which reads only the record's text.
//!
//! The line: supports every `span_m` (each span within `span_jitter_m`), `droppers` droppers a span evenly
//! spaced with the first and last `first_dropper_m` from the supports; the contact wire held at every support
//! and dropper at the nominal height plus a random irregularity (a sample of `psd`, read off at the points as
//! the paper does) and hanging between them as a string at its tension (`super::wire`). Tension sections of
//! `section_m` meet at overlaps where the recorded wire rises by about half a metre. The measurement adds white
//! sensor noise and spikes. Effects change the line or the measurement (see [`Effect`]).

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::wire::{heights, Held, Load};
use crate::catenary::design::GRAVITY;
use crate::catenary::{CatenaryDesign, DropperRef, PointMass};
use crate::signal::powerlaw::PowerLawPsd;
use crate::signal::synth::{at_points, history, SynthSettings};

/// Something the base model lacks, put into a record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Effect {
    /// The contact wire's tension is `factor` times the declared one, in every tension section or in one
    /// (0-based).
    Tension { factor: f64, section: Option<usize> },
    /// The dropper nearest `x_m` is missing (or broken): the wire hangs free across its two intervals.
    MissingDropper { x_m: f64 },
    /// A deterministic pre-sag of the dropper points, `mid_span_m` at mid-span (positive down), parabolic.
    SpanPeriodicPresag { mid_span_m: f64 },
    /// Every registration point `offset_m` above (positive) the line through the dropper pattern.
    RegistrationOffset { offset_m: f64 },
    /// The measuring platform's vertical oscillation: `amplitude_m` at wavelength `wavelength_m` (the car's
    /// speed over the body frequency), amplitude modulated by `modulation` (0: steady) over 700 m.
    PlatformOscillation { wavelength_m: f64, amplitude_m: f64, phase: f64, modulation: f64 },
    /// A mass clamped to the contact wire at `x_m` (a section insulator, a feeder clamp).
    ConcentratedMass { x_m: f64, mass_kg: f64 },
    /// Not in the diagnosis' catalogue, on purpose: a bent wire, a smooth bump of `amplitude_m` (positive up)
    /// over `length_m` centred at `x_m`, as a kinked or hammered wire shows.
    BentWire { x_m: f64, amplitude_m: f64, length_m: f64 },
    /// Not in the diagnosis' catalogue, on purpose: the measurement jumps by `height_m` from `x_m` on (a sensor
    /// re-zeroed, a camera switched); the wire itself is continuous, as a wire is.
    MeasurementStep { x_m: f64, height_m: f64 },
    /// Not in the diagnosis' catalogue, on purpose: the tension changes linearly along the record, from what
    /// its section gives at the record's start to `to_factor` times that at its end (friction along a section,
    /// a tensioner that sticks); the catalogue's tension is one a section.
    TensionGradient { to_factor: f64 },
}

/// How the record is written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RecordFormat {
    /// `,`, `;` or `\t`.
    pub delimiter: char,
    /// Chainage in km instead of m.
    pub chainage_km: bool,
    /// Heights in m instead of mm.
    pub height_m: bool,
    /// Chainage of the record's first sample, m.
    pub start_m: f64,
    /// Write a second-wire column (filled at overlaps).
    pub second_wire: bool,
    /// Write a support-mark column.
    pub support_marks: bool,
}

impl Default for RecordFormat {
    fn default() -> Self {
        RecordFormat {
            delimiter: ',',
            chainage_km: false,
            height_m: false,
            start_m: 0.0,
            second_wire: false,
            support_marks: false,
        }
    }
}

/// A line and its measurement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RecordSpec {
    pub length_m: f64,
    pub dx_m: f64,
    /// Each sample taken up to this fraction of `dx_m` either side of its place on the grid, uniformly (uneven
    /// chainage, as a car sampling by time or by odometer pulses gives; the chainage written is where it was
    /// taken, so the import resamples); 0 for a uniform grid. Drawn apart from the line's randomness.
    pub chainage_jitter: f64,
    pub span_m: f64,
    pub span_jitter_m: f64,
    pub droppers: usize,
    pub first_dropper_m: f64,
    /// Nominal contact-wire height, m.
    pub nominal_height_m: f64,
    /// Contact wire mass per length (kg/m) and declared tension (N).
    pub mass_per_length: f64,
    pub tension_n: f64,
    /// Irregularity of the held points.
    pub psd: PowerLawPsd,
    /// Tension sections, m (overlaps between them).
    pub section_m: f64,
    pub overlap_m: f64,
    /// Standard deviation of the sensor noise, m.
    pub noise_m: f64,
    pub spikes_per_km: f64,
    pub effects: Vec<Effect>,
    pub seed: u64,
    pub format: RecordFormat,
}

impl Default for RecordSpec {
    fn default() -> Self {
        RecordSpec {
            length_m: 3000.0,
            dx_m: 0.25,
            chainage_jitter: 0.0,
            span_m: 55.0,
            span_jitter_m: 0.3,
            droppers: 7,
            first_dropper_m: 4.5,
            nominal_height_m: 5.3,
            mass_per_length: 1.35,
            tension_n: 27_000.0,
            psd: PowerLawPsd::song2020(),
            section_m: 1400.0,
            overlap_m: 60.0,
            noise_m: 0.001,
            spikes_per_km: 4.0,
            effects: Vec::new(),
            seed: 0,
            format: RecordFormat::default(),
        }
    }
}

/// What was made: the layout, the effects as placed, and what a diagnosis must not see.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Chainage of every support, m (record chainage).
    pub supports_m: Vec<f64>,
    /// Chainage of every dropper that is there.
    pub droppers_m: Vec<f64>,
    /// Chainage of the droppers that are missing.
    pub missing_droppers_m: Vec<f64>,
    /// Tension of each section, N, and where sections meet (overlap centres), m.
    pub section_tension_n: Vec<f64>,
    pub section_ends_m: Vec<f64>,
    /// The overlaps' stretches, m.
    pub overlaps_m: Vec<(f64, f64)>,
    pub effects: Vec<Effect>,
    pub noise_m: f64,
    /// The wire without measurement effects (noise, spikes, overlaps' rise, platform motion), m above rail, on
    /// the record's grid.
    #[serde(skip)]
    pub wire_m: Vec<f64>,
}

/// A measured record as text, and its truth.
#[derive(Debug, Clone)]
pub struct SynthRecord {
    pub text: String,
    pub truth: Truth,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SynthRecordError {
    #[error("synth-record: {what} is {value}; expected {expected}")]
    Bad { what: &'static str, value: f64, expected: &'static str },
}

/// Makes the record.
pub fn synth_record(spec: &RecordSpec) -> Result<SynthRecord, SynthRecordError> {
    check(spec)?;
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let n = (spec.length_m / spec.dx_m).round() as usize + 1;
    let mut shake = ChaCha8Rng::seed_from_u64(spec.seed ^ 0x6a17_7e12);
    let xs: Vec<f64> = (0..n)
        .map(|i| i as f64 * spec.dx_m + spec.chainage_jitter * spec.dx_m * (2.0 * uniform(&mut shake) - 1.0))
        .collect();

    // Supports and droppers, from 0 (the record starts a little into the first span).
    let lead = 0.3 * spec.span_m * uniform(&mut rng);
    let mut supports = vec![-lead];
    while *supports.last().unwrap() < spec.length_m + spec.span_m {
        let s = spec.span_m + spec.span_jitter_m * (2.0 * uniform(&mut rng) - 1.0);
        supports.push(supports.last().unwrap() + s);
    }
    let mut droppers: Vec<(f64, f64)> = Vec::new(); // chainage, position in span (0..1)
    for w in supports.windows(2) {
        let span = w[1] - w[0];
        let interval = (span - 2.0 * spec.first_dropper_m) / (spec.droppers - 1) as f64;
        for j in 0..spec.droppers {
            let x = spec.first_dropper_m + j as f64 * interval;
            droppers.push((w[0] + x, x / span));
        }
    }
    let mut missing = Vec::new();
    for e in &spec.effects {
        if let Effect::MissingDropper { x_m } = e {
            if let Some(k) = nearest(&droppers, *x_m) {
                missing.push(droppers.remove(k).0);
            }
        }
    }

    // Heights at the held points: nominal, pre-sag and registration offsets, and a sample of the PSD.
    let margin = 2.0 * spec.span_m;
    let settings = SynthSettings {
        length_m: spec.length_m + 2.0 * margin + lead,
        dx_m: 0.25,
        seed: spec.seed,
        ..SynthSettings::default()
    };
    let irregularity = history(|f| spec.psd.at(f), &settings, 7).map_err(|_| SynthRecordError::Bad {
        what: "length",
        value: spec.length_m,
        expected: "a record of at least a few spans",
    })?;
    let at = |points: &[f64]| {
        let shifted: Vec<f64> = points.iter().map(|x| x + margin + lead).collect();
        at_points(&irregularity, settings.dx_m, &shifted).expect("points inside the history")
    };
    let presag = spec.effects.iter().fold(0.0, |p, e| match e {
        Effect::SpanPeriodicPresag { mid_span_m } => p + mid_span_m,
        _ => p,
    });
    let offset = spec.effects.iter().fold(0.0, |p, e| match e {
        Effect::RegistrationOffset { offset_m } => p + offset_m,
        _ => p,
    });
    let dropper_x: Vec<f64> = droppers.iter().map(|d| d.0).collect();
    let support_z = at(&supports);
    let dropper_z = at(&dropper_x);
    let mut held: Vec<Held> = supports
        .iter()
        .zip(&support_z)
        .map(|(&x, &z)| Held { x, z: spec.nominal_height_m + offset + z })
        .chain(
            droppers
                .iter()
                .zip(&dropper_z)
                .map(|(&(x, u), &z)| Held { x, z: spec.nominal_height_m - presag * 4.0 * u * (1.0 - u) + z }),
        )
        .collect();
    held.sort_by(|a, b| a.x.total_cmp(&b.x));

    // Tension sections and the wire between its held points.
    let sections = ((spec.length_m / spec.section_m).round() as usize).max(1);
    let section_ends: Vec<f64> = (1..sections).map(|k| k as f64 * spec.length_m / sections as f64).collect();
    let section_of = |x: f64| section_ends.iter().filter(|&&e| x >= e).count();
    let section_tension: Vec<f64> = (0..sections)
        .map(|s| {
            spec.effects.iter().fold(spec.tension_n, |t, e| match e {
                Effect::Tension { factor, section } if section.is_none_or(|k| k == s) => t * factor,
                _ => t,
            })
        })
        .collect();
    let loads: Vec<Load> = spec
        .effects
        .iter()
        .filter_map(|e| match e {
            Effect::ConcentratedMass { x_m, mass_kg } => Some(Load { x: *x_m, force: mass_kg * GRAVITY }),
            _ => None,
        })
        .collect();
    let w = spec.mass_per_length * GRAVITY;
    let mut wire = vec![0.0; n];
    let gradient = spec.effects.iter().find_map(|e| match e {
        Effect::TensionGradient { to_factor } => Some(*to_factor),
        _ => None,
    });
    for (s, &tension) in section_tension.iter().enumerate() {
        let idx: Vec<usize> = (0..n).filter(|&i| section_of(xs[i]) == s).collect();
        let x_s: Vec<f64> = idx.iter().map(|&i| xs[i]).collect();
        match gradient {
            None => {
                for (&i, z) in idx.iter().zip(heights(&held, w, tension, &loads, &x_s)) {
                    wire[i] = z;
                }
            }
            // Sample by sample at the tension there (it changes by a few parts in ten thousand over an interval).
            Some(to) => {
                for &i in &idx {
                    let here = tension * (1.0 + (to - 1.0) * xs[i] / spec.length_m);
                    wire[i] = heights(&held, w, here, &loads, &[xs[i]])[0];
                }
            }
        }
    }
    for e in &spec.effects {
        if let Effect::BentWire { x_m, amplitude_m, length_m } = e {
            for (i, z) in wire.iter_mut().enumerate() {
                let u = (xs[i] - x_m) / (0.5 * length_m);
                if u.abs() < 1.0 {
                    *z += amplitude_m * 0.5 * (1.0 + libm::cos(std::f64::consts::PI * u));
                }
            }
        }
    }

    // The measurement: the overlaps' rise (the recorded wire leaves contact), platform motion, noise, spikes.
    let mut measured = wire.clone();
    let mut second = vec![f64::NAN; n];
    let mut overlaps = Vec::new();
    for &end in &section_ends {
        let (a, b) = (end - 0.5 * spec.overlap_m, end + 0.5 * spec.overlap_m);
        overlaps.push((a, b));
        for i in 0..n {
            let u = (xs[i] - a) / spec.overlap_m;
            if (0.0..=1.0).contains(&u) {
                let outgoing = 0.5 * u * u;
                let incoming = 0.5 * (1.0 - u) * (1.0 - u);
                measured[i] += outgoing;
                second[i] = wire[i] + incoming;
            }
        }
    }
    for e in &spec.effects {
        if let Effect::PlatformOscillation { wavelength_m, amplitude_m, phase, modulation } = e {
            for (i, z) in measured.iter_mut().enumerate() {
                let a = amplitude_m * (1.0 + modulation * libm::sin(2.0 * std::f64::consts::PI * xs[i] / 700.0));
                *z += a * libm::sin(2.0 * std::f64::consts::PI * xs[i] / wavelength_m + phase);
            }
        }
    }
    for e in &spec.effects {
        if let Effect::MeasurementStep { x_m, height_m } = e {
            for (z, &x) in measured.iter_mut().zip(&xs) {
                if x >= *x_m {
                    *z += height_m;
                }
            }
        }
    }
    for z in measured.iter_mut() {
        *z += spec.noise_m * gaussian(&mut rng);
    }
    let spikes = (spec.spikes_per_km * spec.length_m / 1000.0).round() as usize;
    for _ in 0..spikes {
        let i = (uniform(&mut rng) * n as f64) as usize % n;
        measured[i] += (0.05 + 0.1 * uniform(&mut rng)) * if uniform(&mut rng) < 0.5 { -1.0 } else { 1.0 };
    }

    let text = write(spec, &xs, &measured, &second, &supports);
    let shift = |x: f64| x + spec.format.start_m;
    let truth = Truth {
        supports_m: supports.iter().copied().filter(|&x| (0.0..=spec.length_m).contains(&x)).map(shift).collect(),
        droppers_m: dropper_x.iter().copied().filter(|&x| (0.0..=spec.length_m).contains(&x)).map(shift).collect(),
        missing_droppers_m: missing.iter().copied().map(shift).collect(),
        section_tension_n: section_tension,
        section_ends_m: section_ends.iter().copied().map(shift).collect(),
        overlaps_m: overlaps.iter().map(|&(a, b)| (shift(a), shift(b))).collect(),
        effects: spec.effects.clone(),
        noise_m: spec.noise_m,
        wire_m: wire,
    };
    Ok(SynthRecord { text, truth })
}

/// The line a record was made from, as a design for the dynamics (the true line of the contact-force
/// comparison): `declared`'s wires and number of spans, with the record's span, droppers and declared
/// tension; then the effects on the line: the tension factor (a section's factor when it is one section's),
/// pre-sag and registration offset as pre-sag, and the local effects (a missing dropper, a mass) in the middle
/// span at their place in their span, where the corrected model puts what it finds so that the two compare.
/// The platform's oscillation is the measurement's and changes nothing here.
pub fn true_design(declared: &CatenaryDesign, spec: &RecordSpec, truth: &Truth) -> CatenaryDesign {
    let mut d = declared.clone();
    let span = spec.span_m;
    d.name = format!("{}-true", declared.name);
    d.spans = vec![span; declared.spans.len()];
    d.dropper_span = span;
    let interval = (span - 2.0 * spec.first_dropper_m) / (spec.droppers - 1) as f64;
    d.droppers = (0..spec.droppers).map(|j| spec.first_dropper_m + j as f64 * interval).collect();
    d.contact_wire.tension = spec.tension_n;
    d.contact_wire.mass_per_length = spec.mass_per_length;
    let (mut presag, mut registration) = (0.0, 0.0);
    for e in &spec.effects {
        match *e {
            Effect::Tension { factor, .. } => d.contact_wire.tension = spec.tension_n * factor,
            Effect::SpanPeriodicPresag { mid_span_m } => presag += mid_span_m,
            Effect::RegistrationOffset { offset_m } => registration += offset_m,
            _ => {}
        }
    }
    d.presag = d.droppers.iter().map(|&x| presag * 4.0 * (x / span) * (1.0 - x / span) + registration).collect();
    if d.presag.iter().all(|p| p.abs() < 1e-12) {
        d.presag.clear();
    }
    let middle = declared.spans.len() / 2;
    // Where `x` (record chainage) sits in its span, 0..1.
    let in_span = |x: f64| -> f64 {
        let k = truth.supports_m.partition_point(|&s| s <= x).saturating_sub(1);
        match (truth.supports_m.get(k), truth.supports_m.get(k + 1)) {
            (Some(a), Some(b)) => (x - a) / (b - a),
            _ => 0.5,
        }
    };
    for &x in &truth.missing_droppers_m {
        let j = ((in_span(x) * span - spec.first_dropper_m) / interval).round().clamp(0.0, (spec.droppers - 1) as f64)
            as usize;
        d.missing_droppers.push(DropperRef { span: middle + 1, dropper: j + 1 });
    }
    for e in &spec.effects {
        if let Effect::ConcentratedMass { x_m, mass_kg } = *e {
            d.point_masses.push(PointMass {
                x: middle as f64 * span + in_span(x_m) * span,
                mass: mass_kg,
                what: "the record's true mass".to_owned(),
            });
        }
    }
    d
}

fn check(spec: &RecordSpec) -> Result<(), SynthRecordError> {
    let bad = |what, value, expected| Err(SynthRecordError::Bad { what, value, expected });
    if !(spec.dx_m >= 0.01 && spec.dx_m <= 2.0) {
        return bad("the sampling interval (m)", spec.dx_m, "0.01 to 2 m");
    }
    if !(spec.span_m >= 20.0 && spec.span_m <= 100.0) {
        return bad("the span (m)", spec.span_m, "20 to 100 m");
    }
    if !(spec.length_m >= 2.0 * spec.span_m && spec.length_m <= 100_000.0) {
        return bad("the length (m)", spec.length_m, "two spans to 100 km");
    }
    if !(2..=20).contains(&spec.droppers) {
        return bad("the droppers per span", spec.droppers as f64, "2 to 20");
    }
    if !(spec.first_dropper_m > 0.0 && 2.0 * spec.first_dropper_m < spec.span_m) {
        return bad("the first dropper's distance (m)", spec.first_dropper_m, "inside the first half of the span");
    }
    if !(spec.tension_n > 1000.0 && spec.mass_per_length > 0.1) {
        return bad("the tension (N)", spec.tension_n, "a contact wire's: over 1 kN, over 0.1 kg/m");
    }
    if !(spec.chainage_jitter >= 0.0 && spec.chainage_jitter < 0.5) {
        return bad("the chainage jitter (of the sampling interval)", spec.chainage_jitter, "0 to under 0.5");
    }
    if !(spec.noise_m >= 0.0 && spec.noise_m < 0.05) {
        return bad("the noise (m)", spec.noise_m, "0 to 50 mm");
    }
    if !(spec.section_m >= 4.0 * spec.span_m && spec.overlap_m > 0.0 && spec.overlap_m < spec.section_m / 2.0) {
        return bad("the tension section (m)", spec.section_m, "at least four spans, with a shorter overlap");
    }
    Ok(())
}

fn nearest(points: &[(f64, f64)], x: f64) -> Option<usize> {
    (0..points.len()).min_by(|&a, &b| (points[a].0 - x).abs().total_cmp(&(points[b].0 - x).abs()))
}

fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let (u, v) = (uniform(rng), uniform(rng));
    libm::sqrt(-2.0 * libm::log(u)) * libm::cos(2.0 * std::f64::consts::PI * v)
}

fn write(spec: &RecordSpec, xs: &[f64], measured: &[f64], second: &[f64], supports: &[f64]) -> String {
    let f = &spec.format;
    let d = f.delimiter;
    let (xu, zu) = (if f.chainage_km { "km" } else { "m" }, if f.height_m { "m" } else { "mm" });
    let mut header = vec![format!("chainage [{xu}]"), format!("contact wire height 1 [{zu}]")];
    if f.second_wire {
        header.push(format!("contact wire height 2 [{zu}]"));
    }
    if f.support_marks {
        header.push("pole".to_owned());
    }
    let mut text = header.join(&d.to_string()) + "\n";
    let decimal = |s: String| if d == ';' { s.replace('.', ",") } else { s };
    let marks: Vec<usize> =
        supports.iter().map(|s| (s / spec.dx_m).round() as i64).filter(|&k| k >= 0).map(|k| k as usize).collect();
    for (i, &x) in xs.iter().enumerate() {
        let chainage = x + f.start_m;
        let mut row = vec![
            decimal(if f.chainage_km { format!("{:.6}", chainage / 1000.0) } else { format!("{chainage:.3}") }),
            decimal(if f.height_m { format!("{:.5}", measured[i]) } else { format!("{:.2}", measured[i] * 1e3) }),
        ];
        if f.second_wire {
            row.push(if second[i].is_nan() {
                String::new()
            } else {
                decimal(if f.height_m { format!("{:.5}", second[i]) } else { format!("{:.2}", second[i] * 1e3) })
            });
        }
        if f.support_marks {
            row.push(if marks.contains(&i) { format!("P{i}") } else { String::new() });
        }
        text += &row.join(&d.to_string());
        text.push('\n');
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::{import_text, ImportSettings};

    #[test]
    fn a_record_imports_and_holds_the_wire_at_its_points() {
        let spec =
            RecordSpec { length_m: 600.0, noise_m: 0.0, spikes_per_km: 0.0, section_m: 600.0, ..Default::default() };
        let r = synth_record(&spec).unwrap();
        let record = import_text("s.csv", &r.text, &ImportSettings::default()).unwrap();
        assert_eq!(record.cwi_m.len(), r.truth.wire_m.len());
        // Without noise the record is the wire (to the 0.01 mm the file is written with).
        for (z, w) in record.cwi_m.iter().zip(&r.truth.wire_m) {
            assert!((z + record.nominal_height_m - w).abs() < 1e-5 + 1e-9);
        }
        // 600 m of 55 m spans: about eleven supports and seven droppers in each span.
        assert!((10..=12).contains(&r.truth.supports_m.len()), "{:?}", r.truth.supports_m);
        assert!(r.truth.droppers_m.len() >= 7 * 10);
        let again = synth_record(&spec).unwrap();
        assert_eq!(again.text, r.text, "seeded: the same record every time");
    }

    #[test]
    fn effects_are_where_the_truth_says() {
        let spec = RecordSpec {
            length_m: 800.0,
            noise_m: 0.0,
            spikes_per_km: 0.0,
            section_m: 800.0,
            effects: vec![
                Effect::MissingDropper { x_m: 300.0 },
                Effect::ConcentratedMass { x_m: 500.0, mass_kg: 10.0 },
            ],
            ..Default::default()
        };
        let r = synth_record(&spec).unwrap();
        let t = &r.truth;
        assert_eq!(t.missing_droppers_m.len(), 1);
        assert!((t.missing_droppers_m[0] - 300.0).abs() < 5.0);
        assert!(!t.droppers_m.iter().any(|&x| x == t.missing_droppers_m[0]));
        let plain = synth_record(&RecordSpec { effects: vec![], ..spec.clone() }).unwrap();
        // The free wire sags about four dropper-interval sags below where the dropper held it.
        let k = (t.missing_droppers_m[0] / 0.25).round() as usize;
        let extra = plain.truth.wire_m[k] - t.wire_m[k];
        assert!(extra > 0.01 && extra < 0.03, "{extra}");
        // The clamp pulls the wire down at 500 m by P a b / (H L).
        let m = (500.0 / 0.25) as usize;
        assert!(plain.truth.wire_m[m] - t.wire_m[m] > 0.001);
    }
}
