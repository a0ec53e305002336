//! The loop closed where it matters, in the contact force: for each catalogue effect the generator knows the
//! true line, so its ideal catenary at 300 and 350 km/h is simulated beside the declared (base) model's and the
//! corrected model's; the corrected model must come the closer to the truth. The table this prints (run with
//! `--nocapture`) is the one in docs/validation.md.
#![cfg(not(target_arch = "wasm32"))]

use cwi_lab::catenary::CatenaryDesign;
use cwi_lab::diagnose::report::ForceFigures;
use cwi_lab::diagnose::synth::{synth_record, true_design, Effect, RecordSpec};
use cwi_lab::diagnose::{contact_force, diagnose, DiagnoseSettings};
use cwi_lab::io::{import_text, ImportSettings};

/// The line as declared: china350's wires at the record's tension, with the record's span and droppers (so
/// that the base model differs from the truth by the effect alone).
fn declared(spec: &RecordSpec) -> CatenaryDesign {
    let mut d = CatenaryDesign::preset("china350").unwrap();
    d.contact_wire.tension = spec.tension_n;
    d.contact_wire.mass_per_length = spec.mass_per_length;
    d.spans = vec![spec.span_m; d.spans.len()];
    d.dropper_span = spec.span_m;
    let interval = (spec.span_m - 2.0 * spec.first_dropper_m) / (spec.droppers - 1) as f64;
    d.droppers = (0..spec.droppers).map(|j| spec.first_dropper_m + j as f64 * interval).collect();
    d
}

/// Relative error of sigma, Fmax and Fsmin against the truth, summed.
fn error(f: &ForceFigures, truth: &ForceFigures) -> f64 {
    [(f.sigma_n, truth.sigma_n), (f.fmax_n, truth.fmax_n), (f.fsmin_n, truth.fsmin_n)]
        .iter()
        .map(|(a, t)| ((a - t) / t).abs())
        .sum()
}

#[test]
fn the_corrected_model_predicts_the_true_lines_contact_force_better_than_the_declared_one() {
    let cases: Vec<(&str, Vec<Effect>)> = vec![
        ("tension 0.9", vec![Effect::Tension { factor: 0.9, section: None }]),
        ("missing dropper", vec![Effect::MissingDropper { x_m: 1250.0 }]),
        ("pre-sag 25 mm", vec![Effect::SpanPeriodicPresag { mid_span_m: 0.025 }]),
        ("registration 8 mm", vec![Effect::RegistrationOffset { offset_m: 0.008 }]),
        ("mass 12 kg", vec![Effect::ConcentratedMass { x_m: 1266.0, mass_kg: 12.0 }]),
        (
            "platform 1.5 mm at 11 m",
            vec![Effect::PlatformOscillation { wavelength_m: 11.0, amplitude_m: 0.0015, phase: 0.4, modulation: 0.0 }],
        ),
    ];
    let settings = DiagnoseSettings { contact_force: false, ..Default::default() };
    println!("| effect | speed (km/h) | quantity | true line | base model | corrected model |");
    println!("|---|---|---|---|---|---|");
    for (seed, (name, effects)) in cases.into_iter().enumerate() {
        let spec =
            RecordSpec { seed: 40 + seed as u64, length_m: 2000.0, section_m: 1000.0, effects, ..Default::default() };
        let made = synth_record(&spec).unwrap();
        let record = import_text("synth.csv", &made.text, &ImportSettings::default()).unwrap();
        let base = declared(&spec);
        let d = diagnose(&record, &base, &settings).unwrap_or_else(|e| panic!("{name}: {e}"));
        let truth = true_design(&base, &spec, &made.truth);
        let model_vs_base = contact_force(&base, &d.model.design, &settings);
        let truth_vs_base = contact_force(&base, &truth, &settings);
        for (m, t) in model_vs_base.iter().zip(&truth_vs_base) {
            let figures =
                |f: &Option<ForceFigures>, note: &Option<String>| f.unwrap_or_else(|| panic!("{name}: {note:?}"));
            let (b, c, t) = (figures(&m.base, &m.note), figures(&m.corrected, &m.note), figures(&t.corrected, &t.note));
            let (b, c, t) = (&b, &c, &t);
            for (q, get) in [
                ("sigma (N)", (|f: &ForceFigures| f.sigma_n) as fn(&ForceFigures) -> f64),
                ("Fmax (N)", |f| f.fmax_n),
                ("Fsmin (N)", |f| f.fsmin_n),
            ] {
                println!("| {name} | {:.0} | {q} | {:.2} | {:.2} | {:.2} |", m.speed_kmh, get(t), get(b), get(c));
            }
            let (eb, ec) = (error(b, t), error(c, t));
            // The corrected model the closer; where the effect changes nothing the line carries (the
            // platform's oscillation is the measurement's), both within a tenth of a percent.
            assert!(
                ec < eb || ec < 1e-3,
                "{name} at {} km/h: corrected error {ec:.4} not below base {eb:.4}\n{}",
                m.speed_kmh,
                d.report.summary()
            );
        }
    }
}
