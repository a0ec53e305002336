//! The layout found in a record against the layout the record was made with.
#![cfg(not(target_arch = "wasm32"))]

use cwi_lab::diagnose::layout::{find_layout, LayoutSettings, PointKind};
use cwi_lab::diagnose::synth::{synth_record, Effect, RecordSpec};
use cwi_lab::io::{import_text, ImportSettings};
use cwi_lab::signal::overlap::{record_overlaps, OverlapSettings};
use cwi_lab::signal::spikes::{despike, SpikeSettings};

fn layout_of(spec: &RecordSpec) -> (cwi_lab::diagnose::layout::LineLayout, cwi_lab::diagnose::synth::Truth) {
    let r = synth_record(spec).unwrap();
    let record = import_text("s.csv", &r.text, &ImportSettings::default()).unwrap();
    let (z, _) = despike(&record.cwi_m, record.dx_m, &SpikeSettings::default());
    let overlaps = record_overlaps(&record, &z, &OverlapSettings::default());
    let mut valid = vec![true; z.len()];
    for o in &overlaps {
        valid[o.start..o.end].iter_mut().for_each(|v| *v = false);
    }
    let l = find_layout(&z, &valid, record.x0_m, record.dx_m, None, 1.35 * 9.81 / 27_000.0, &LayoutSettings::default())
        .unwrap();
    (l, r.truth)
}

#[test]
fn spans_droppers_and_supports_are_found_where_they_were_made() {
    // The 6 km record: the span found a few centimetres off drifts by metres over kilometres, which the
    // supports must follow across the overlaps.
    for (seed, span, droppers, dx, osc, length) in [
        (11, 55.0, 7, 0.25, false, 3000.0),
        (1, 55.0, 7, 0.25, false, 6000.0),
        (2, 48.0, 5, 0.1, false, 3000.0),
        (3, 65.0, 9, 0.5, false, 3000.0),
        (4, 60.0, 8, 0.25, true, 3000.0),
        (5, 50.0, 6, 0.2, true, 3000.0),
    ] {
        let mut spec = RecordSpec {
            seed,
            span_m: span,
            droppers,
            dx_m: dx,
            length_m: length,
            section_m: 1500.0,
            ..Default::default()
        };
        if seed == 11 {
            spec.noise_m = 0.0;
            spec.spikes_per_km = 0.0;
        }
        if osc {
            // The Envelope view's trouble case: a platform oscillation near the dropper interval.
            let interval = (span - 9.0) / (droppers - 1) as f64;
            spec.effects.push(Effect::PlatformOscillation {
                wavelength_m: 0.93 * interval,
                amplitude_m: 0.002,
                phase: 0.3,
                modulation: 0.0,
            });
        }
        let (l, t) = layout_of(&spec);
        let interval = (span - 9.0) / (droppers - 1) as f64;
        eprintln!(
            "seed {seed}: span {:.2} (made {span}), droppers {} ({droppers}), interval {:.2} ({interval:.2}), {:?}",
            l.span_m, l.droppers_per_span, l.dropper_interval_m, l.support_evidence
        );
        assert!((l.span_m - span).abs() < 0.05 * span, "seed {seed}: span {}", l.span_m);
        assert_eq!(l.droppers_per_span, droppers, "seed {seed}");
        assert!((l.dropper_interval_m - interval).abs() < 0.05 * interval, "seed {seed}");
        // Every support found within 0.5 m of a true one, away from the overlaps.
        let away = |x: f64| {
            x > 10.0 && x < spec.length_m - 10.0 && t.overlaps_m.iter().all(|&(a, b)| x < a - 10.0 || x > b + 10.0)
        };
        let (mut worst, mut squares, mut count): (f64, f64, usize) = (0.0, 0.0, 0);
        for p in l.points.iter().filter(|p| away(p.x_m)) {
            let truth = match p.kind {
                PointKind::Support => &t.supports_m,
                PointKind::Dropper(_) => &t.droppers_m,
            };
            let d = truth.iter().map(|x| (x - p.x_m).abs()).fold(f64::INFINITY, f64::min);
            worst = worst.max(d);
            squares += d * d;
            count += 1;
        }
        let rms = (squares / count as f64).sqrt();
        eprintln!("  points off by {rms:.3} m RMS, {worst:.2} m at most");
        // With 1 mm noise a kink's place is known to about a decimetre (noise free: 0.02 m). A platform
        // oscillation of half the sag, near the dropper interval, pulls the string fit's places by up to a
        // metre until the diagnosis takes it out (the layout is refined again then).
        // (tests/diagnose.rs checks the places once the oscillation is found and taken out).
        if !osc {
            assert!(rms < 0.15 && worst < 0.5, "seed {seed}: points off by {rms} m RMS, {worst} m at most");
        }
    }
}
