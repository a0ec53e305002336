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
    let l = find_layout(
        &z,
        &valid,
        record.x0_m,
        record.dx_m,
        None,
        1.35 * 9.81 / 27_000.0,
        record.report.resampled_noise_m,
        &LayoutSettings::default(),
    )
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

/// A line made here, apart from `diagnose::synth` (which lays out one span): spans as given, each with its
/// droppers `first_m` from its supports and the rest evenly between, about `interval_m` apart (so a longer
/// span has more); the held heights an AR(1) sequence (0.9, 1.5 mm steps: every dropper holding between about
/// 0.7 and 1.3 times the wire's weight between its neighbours); the wire a string (china350's contact wire at
/// 30 kN) between held points, with `mass` (chainage m, kg) clamped to it if given; 1 mm of white noise; every
/// `dx_m` from chainage 10 m. Returns the CSV text.
fn line_text(spans_m: &[f64], first_m: f64, interval_m: f64, dx_m: f64, seed: u64, mass: Option<(f64, f64)>) -> String {
    line_text_noisy(spans_m, first_m, interval_m, dx_m, seed, mass, 1e-3, 30_000.0)
}

/// [`line_text`] with `noise_m` of white noise and the wire at `tension_n`.
#[allow(clippy::too_many_arguments)]
fn line_text_noisy(
    spans_m: &[f64],
    first_m: f64,
    interval_m: f64,
    dx_m: f64,
    seed: u64,
    mass: Option<(f64, f64)>,
    noise_m: f64,
    tension_n: f64,
) -> String {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut uniform = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        ((state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let mut gauss = move || (-2.0 * uniform().ln()).sqrt() * (std::f64::consts::TAU * uniform()).cos();
    let mut held: Vec<f64> = vec![0.0];
    for &span in spans_m {
        let a = *held.last().unwrap();
        let n = ((span - 2.0 * first_m) / interval_m).round() as usize + 1;
        for k in 0..n {
            held.push(a + first_m + k as f64 * (span - 2.0 * first_m) / (n - 1) as f64);
        }
        held.push(a + span);
    }
    let mut e = 0.0;
    let heights: Vec<f64> = held
        .iter()
        .map(|_| {
            e = 0.9 * e + 0.0015 * gauss();
            e
        })
        .collect();
    let (w, tension) = (1.35 * 9.81, tension_n);
    let length = held.last().unwrap() - 20.0;
    let mut text = String::from("chainage [m],height [mm]\n");
    let mut j = 0;
    for i in 0..(length / dx_m) as usize {
        let x = 10.0 + i as f64 * dx_m;
        while held[j + 1] < x {
            j += 1;
        }
        let (a, b) = (held[j], held[j + 1]);
        let t = (x - a) / (b - a);
        let mut z = heights[j] * (1.0 - t) + heights[j + 1] * t - w * (x - a) * (b - x) / (2.0 * tension);
        if let Some((c, kg)) = mass.filter(|&(c, _)| a <= c && c <= b) {
            // A point load on a string between held points: a triangle under the load.
            let p = kg * 9.81;
            z -= if x <= c { p * (x - a) * (b - c) } else { p * (c - a) * (b - x) } / (tension * (b - a));
        }
        z += noise_m * gauss();
        text += &format!("{x:.3},{:.2}\n", (5.3 + z) * 1e3);
    }
    text
}

fn diagnosed(text: &str) -> Result<cwi_lab::diagnose::Diagnosis, cwi_lab::diagnose::DiagnoseError> {
    let record = import_text("line.csv", text, &ImportSettings::default()).unwrap();
    let design = cwi_lab::catenary::CatenaryDesign::preset("china350").unwrap();
    let settings = cwi_lab::diagnose::DiagnoseSettings { contact_force: false, ..Default::default() };
    cwi_lab::diagnose::diagnose(&record, &design, &settings)
}

#[test]
fn a_stretch_with_another_layout_is_left_out_and_named_not_read_as_effects() {
    // Twenty 50 m spans with 6 droppers, twenty of 60 m with 7, twenty of 50 m again (a line's spans shorten
    // on curves and near structures, and the dropper count with them). Before the layout was checked, the
    // 60 m stretch laid out as 50 m spans claimed a 13.8 kg mass at 1834 m and left 12 unexplained bumps.
    let spans: Vec<f64> = [50.0; 20].iter().chain(&[60.0; 20]).chain(&[50.0; 20]).copied().collect();
    let d = diagnosed(&line_text(&spans, 5.0, 8.0, 0.2, 4, None)).unwrap();
    let r = &d.report;
    eprintln!("{}", r.summary());
    assert!(r.effects.is_empty(), "claimed {:?}", r.effects.iter().map(|f| f.kind.name()).collect::<Vec<_>>());
    assert_eq!(r.layout.droppers_per_span, 6);
    assert!((r.layout.span_m - 50.0).abs() < 0.5, "span {}", r.layout.span_m);
    // The diagnosed stretch is one of the 50 m stretches (10-1000 m or 2200-3190 m), whole but for a span.
    let (from, to) = (d.trace.x0_m, d.trace.x0_m + d.trace.dx_m * (d.trace.measured_m.len() - 1) as f64);
    assert!(to <= 1000.0 + 5.0 || from >= 2200.0 - 5.0, "diagnosed {from:.0}-{to:.0} m");
    assert!(to - from > 900.0, "diagnosed {from:.0}-{to:.0} m");
    assert!(!r.left_out_m.is_empty());
    // The 60 m stretch is left out whole, and named as a layout change over at least half of it (a layout laid
    // over 50 m and 60 m spans meets the 60 m ones again every 300 m, and holds for a few spans there).
    assert!(r.left_out_m.iter().any(|&(a, b)| a <= 1000.0 + 5.0 && b >= 2200.0 - 5.0), "left out {:?}", r.left_out_m);
    let named: f64 = r
        .unexplained
        .iter()
        .filter(|u| u.shape == "layout_change")
        .map(|u| (u.locations_m[1].min(2200.0) - u.locations_m[0].max(1000.0)).max(0.0))
        .sum();
    assert!(named >= 0.5 * 1200.0, "layout change named over {named:.0} m of the 1200 m");
}

#[test]
fn an_effect_in_a_stretch_of_one_layout_is_still_found_beside_a_layout_change() {
    // A line of 24, 20 and 16 spans with a 14 kg mass at 617 m (between droppers) in the first, longest 50 m
    // stretch: the layout laid over all three stretches is pulled off for several spans before the change at
    // 1200 m and breaks from about 500 m; the first stretch's own layout, grown back toward the change, holds
    // there, and the mass is found in it.
    let spans: Vec<f64> = [50.0; 24].iter().chain(&[60.0; 20]).chain(&[50.0; 16]).copied().collect();
    let d = diagnosed(&line_text(&spans, 5.0, 8.0, 0.2, 4, Some((617.0, 14.0)))).unwrap();
    let r = &d.report;
    eprintln!("{}", r.summary());
    let masses: Vec<_> = r.effects.iter().filter(|f| f.kind.name() == "concentrated_mass").collect();
    assert_eq!(r.effects.len(), 1, "{}", r.summary());
    assert_eq!(masses.len(), 1, "{}", r.summary());
    assert!((masses[0].locations_m[0] - 617.0).abs() < 0.5, "{}", r.summary());
    assert!(d.trace.x0_m < 100.0, "diagnosed from {:.0} m", d.trace.x0_m);
}

#[test]
fn a_record_of_two_layouts_half_and_half_is_diagnosed_on_one_not_refused() {
    // Two stretches of one length each, 50 m spans with 5 droppers then 60 m spans with 7 (a record over two
    // lines of other designs): laid out as one, the best layout (about 60 m spans with 11 droppers) has a third
    // of its points holding nothing, and the record was refused whole. Each half is now laid out alone, grown
    // toward the other while its layout holds, and the longer kept; the other is named with its own layout. A
    // 14 kg mass (midway between two droppers) in the 50 m stretch, a line at 27 kN in the second record.
    let mut halves = 0;
    for (n50, n60, seed, mass, tension) in
        [(34, 22, 3, Some((505.0 + 5.0, 14.0)), 30_000.0), (25, 30, 4, None, 27_000.0)]
    {
        let spans: Vec<f64> = [50.0].repeat(n50).into_iter().chain([60.0].repeat(n60)).collect();
        let change = 50.0 * n50 as f64;
        let d = diagnosed(&line_text_noisy(&spans, 5.0, 9.0, 0.2, seed, mass, 1e-3, tension)).unwrap();
        let r = &d.report;
        eprintln!("{n50} x 50 m, {n60} x 60 m, seed {seed}: {}", r.summary());
        let (from, to) = (d.trace.x0_m, d.trace.x0_m + d.trace.dx_m * (d.trace.measured_m.len() - 1) as f64);
        let (span, droppers, lo, hi) =
            if r.layout.droppers_per_span == 5 { (50.0, 5, 0.0, change) } else { (60.0, 7, change, 1e9) };
        assert_eq!(r.layout.droppers_per_span, droppers, "{}", r.summary());
        assert!((r.layout.span_m - span).abs() < 0.5, "{}", r.summary());
        // Within its own stretch but for a span at the change (its edge is known to a span), whole but for two.
        let end = 10.0 + spans.iter().sum::<f64>() - 20.0;
        assert!(from >= lo - span && to <= hi.min(end) + span, "diagnosed {from:.0}-{to:.0} m");
        assert!(to - from >= (hi.min(end) - lo.max(10.0)) - 2.0 * span - 1.0, "diagnosed {from:.0}-{to:.0} m");
        // The rest left out and named; where no one layout held on the whole, with its own layout.
        let named = r.unexplained.iter().find(|u| u.shape == "layout_change").expect("the change named");
        if named.note.starts_with("no one layout holds") {
            let own: f64 =
                named.note.split(" of it has ").nth(1).and_then(|t| t.split(' ').next()?.parse().ok()).unwrap();
            assert!((own - (110.0 - span)).abs() < 0.5, "{}", named.note);
            halves += 1;
        }
        assert!(!r.left_out_m.is_empty());
        // Nothing claimed but what was made (the mass where it lies in the stretch diagnosed).
        let mass_inside = mass.filter(|&(x, _)| (from..=to).contains(&x));
        let claimed: Vec<&str> = r.effects.iter().map(|f| f.kind.name()).collect();
        let mut expected = Vec::new();
        if tension < 30_000.0 {
            expected.push("tension");
        }
        if mass_inside.is_some() {
            expected.push("concentrated_mass");
        }
        let mut sorted = claimed.clone();
        sorted.sort();
        expected.sort();
        assert_eq!(sorted, expected, "{}", r.summary());
        for f in &r.effects {
            let p = &f.params[0];
            match f.kind.name() {
                "tension" => assert!(p.lo <= tension && tension <= p.hi, "{} [{}, {}] N", p.value, p.lo, p.hi),
                _ => assert!((p.value - 14.0).abs() < 0.25 * 14.0, "{} [{}, {}] kg", p.value, p.lo, p.hi),
            }
        }
    }
    // At least one of them laid out as one found no layout holding anywhere (the records once refused).
    assert!(halves >= 1, "every record took the path of a layout that breaks in one stretch");
}

#[test]
fn spans_that_change_every_few_spans_are_refused_not_guessed() {
    // Spans of 45-63 m changing every four spans: no one layout holds for eight spans in a row. Before the
    // check the diagnosis laid 36 m spans with 7 droppers over it and claimed the wire at 1.94 times its
    // declared tension.
    let choices = [45.0, 50.0, 55.0, 60.0, 63.0];
    let spans: Vec<f64> = (0..60).map(|k| choices[(k / 4 * 7 + 3) % 5]).collect();
    match diagnosed(&line_text(&spans, 5.0, 8.5, 0.2, 1, None)) {
        Err(
            e @ (cwi_lab::diagnose::DiagnoseError::LayoutVaries { .. }
            | cwi_lab::diagnose::DiagnoseError::NoPattern { .. }),
        ) => {
            eprintln!("{e}")
        }
        Err(e) => panic!("another error: {e}"),
        Ok(d) => panic!("diagnosed: {}", d.report.summary()),
    }
}

#[test]
fn a_line_of_one_layout_made_apart_is_diagnosed_whole() {
    // The same generator with one span throughout (the control): nothing left out, nothing claimed.
    // The third: the droppers' lattice runs on across the supports (8.67 m apart, 8 m across a support), so
    // every multiple of the interval folds them together; at 1.5 mm of noise the span search scored 42.8 m
    // best and laid the record out as 42.8 m spans with 4 droppers, claiming the wire at 1.14 times its
    // declared tension and two platform oscillations (at 12 and 20 m, a fifth and a third of the span).
    for (span, first, interval, dx, seed, noise) in
        [(55.0, 5.0, 9.0, 0.25, 7, 1e-3), (60.0, 4.0, 6.5, 0.5, 8, 1e-3), (60.0, 4.0, 8.67, 0.5, 11, 1.5e-3)]
    {
        let spans = vec![span; 55];
        let d = diagnosed(&line_text_noisy(&spans, first, interval, dx, seed, None, noise, 30_000.0)).unwrap();
        let r = &d.report;
        assert!(r.left_out_m.is_empty(), "{span} m: left out {:?}", r.left_out_m);
        assert!(r.layout.odd_spans_m.is_empty(), "{}", r.summary());
        assert!(r.unexplained.iter().all(|u| u.shape != "layout_change"), "{}", r.summary());
        assert!(r.effects.is_empty(), "{}", r.summary());
        assert!((r.layout.span_m - span).abs() < 0.5, "{}", r.summary());
    }
    // And a record of the project's generator over 6 km: with a metre's tolerance the kink filter's peak beside
    // a support (its first dropper 4.5 m away, inside the filter's window) read as stray kinks, and 928 m of
    // it were left out.
    let r = synth_record(&RecordSpec { length_m: 6000.0, section_m: 1500.0, seed: 1, ..Default::default() }).unwrap();
    let d = diagnosed(&r.text).unwrap();
    assert!(d.report.left_out_m.is_empty(), "{}", d.report.summary());
    assert!(d.report.layout.odd_spans_m.is_empty(), "{}", d.report.summary());
}

#[test]
fn an_odd_span_standing_alone_is_left_out_not_the_stretch_around_it() {
    // A span of another length among the pattern's (a structure, an overlap laid out apart) moves every
    // support after it. Before the support search could take one, a 40 m span among 55 m ones was laid out as
    // 36.7 m spans with 5 droppers (seed 3) or refused ("no one layout holds": 11 droppers a span, two phases
    // folded together), and a mass beyond it was lost.
    let mut covered = 0;
    for (odd, at, seed) in [(40.0, 27, 3), (40.0, 27, 4), (70.0, 20, 5), (45.0, 6, 6), (40.0, 3, 6), (44.0, 41, 23)] {
        let spans: Vec<f64> = (0..58).map(|k| if k == at { odd } else { 55.0 }).collect();
        let from = 55.0 * at as f64;
        // The mass midway between two droppers of a span near 2400 m (a mass under a dropper is held by it).
        let supports: Vec<f64> = spans.iter().scan(0.0, |x, s| Some(std::mem::replace(x, *x + s))).collect();
        let near = supports.iter().copied().find(|&x| x >= 2380.0).unwrap();
        let mass = (near + 5.0 + 9.0 * (seed as f64 - 2.0) + 4.5, 14.0);
        // The last at 27 kN against the 30 kN declared: the tension is claimed, and the record laid out again
        // with it, the odd span already left out (its inner side blank to the support search).
        let tension = if seed == 23 { 27_000.0 } else { 30_000.0 };
        let d = diagnosed(&line_text_noisy(&spans, 5.0, 9.0, 0.25, seed, Some(mass), 1e-3, tension)).unwrap();
        let r = &d.report;
        eprintln!("{odd} m span at {from} m, seed {seed}: {}not held {:?}", r.summary(), r.layout.points_not_held_m);
        if at < 5 {
            // Three spans from the start, the support search may keep the pattern's phase over them (an odd
            // span costs about what two spans of the pattern score); the layout check then leaves them out
            // and names the change.
            if r.layout.odd_spans_m.is_empty() {
                assert!(r.left_out_m.iter().any(|&(a, b)| a <= 10.0 && b >= from - 5.0), "{}", r.summary());
                assert!(r.unexplained.iter().any(|u| u.shape == "layout_change"), "{}", r.summary());
            }
        } else {
            assert_eq!(r.layout.odd_spans_m.len(), 1, "{}", r.summary());
            let (a, b) = r.layout.odd_spans_m[0];
            assert!((a - from).abs() < 0.5 && (b - from - odd).abs() < 0.5, "odd span {a:.2}-{b:.2} m");
            assert!(r.left_out_m.is_empty(), "left out {:?}", r.left_out_m);
            let note = format!("; 1 odd span left out ({a:.1}-{b:.1} m, {:.1} m)", b - a);
            assert!(r.summary().contains(&note), "{}", r.summary());
        }
        assert_eq!(r.layout.droppers_per_span, 6, "{}", r.summary());
        assert!((r.layout.span_m - 55.0).abs() < 0.2, "{}", r.summary());
        // The mass beyond the odd span found where it was clamped, and nothing else claimed (but the tension).
        let claimed: Vec<_> = r.effects.iter().filter(|f| f.kind.name() != "tension").collect();
        assert_eq!(claimed.len(), 1, "{}", r.summary());
        assert_eq!(r.effects.len(), if seed == 23 { 2 } else { 1 }, "{}", r.summary());
        let found = claimed[0];
        assert_eq!(found.kind.name(), "concentrated_mass", "{}", r.summary());
        assert!((found.locations_m[0] - mass.0).abs() < 0.5, "{}", r.summary());
        let kg = &found.params[0];
        assert!((kg.value - mass.1).abs() < 0.15 * mass.1, "{} [{}, {}] kg", kg.value, kg.lo, kg.hi);
        covered += usize::from(kg.lo <= mass.1 && mass.1 <= kg.hi);
    }
    // 95 % bounds: one miss in six is chance (seed 6 with the odd span at 165 m: 12.63 [11.22, 13.95] kg).
    assert!(covered >= 5, "the mass within its bounds in {covered} of 6");
}

#[test]
fn a_first_dropper_close_to_its_support_is_found_not_merged_into_it() {
    // Droppers 2-3.5 m from their supports (a stitched line's first droppers): within the kink filter's
    // window, the support's kink (which then holds only the few metres of wire between them) merges into the
    // two droppers' beside it, and the fold shows the droppers alone. Before the pattern's cleaning could
    // place a point within 2.5 m of another, the first two were laid out with 6 droppers a span (7 made) and
    // an ambiguous support, and the third with 7 (8 made), claiming five masses of 4.9-6.3 kg and leaving 11
    // stretches unexplained.
    for (span, first, interval, dx, seed, noise) in [
        (55.0, 2.5, 8.5, 0.25, 3, 1e-3),
        (55.0, 2.0, 8.5, 0.25, 4, 1e-3),
        (65.0, 2.5, 8.57, 0.1, 5, 0.5e-3),
        (65.0, 3.5, 8.5, 0.25, 6, 1e-3),
    ] {
        let spans = vec![span; 50];
        let d = diagnosed(&line_text_noisy(&spans, first, interval, dx, seed, None, noise, 30_000.0)).unwrap();
        let r = &d.report;
        eprintln!("{span} m, first {first} m: {} pattern {:?}", r.summary(), r.layout.pattern_m);
        let n = ((span - 2.0 * first) / interval).round() as usize + 1;
        assert_eq!(r.layout.droppers_per_span, n, "{span} m, first {first} m: {}", r.summary());
        assert!((r.layout.span_m - span).abs() < 0.2, "{}", r.summary());
        // Each dropper within 0.3 m of where it was made (with 1 mm of noise a kink 2.5 m from another is
        // placed to a decimetre or two).
        for (k, &x) in r.layout.pattern_m.iter().enumerate() {
            let made = first + k as f64 * (span - 2.0 * first) / (n - 1) as f64;
            assert!((x - made).abs() < 0.3, "{span} m, first {first} m: dropper {k} at {x:.2} m, made at {made:.2} m");
        }
        assert_eq!(r.layout.support_evidence, cwi_lab::diagnose::layout::SupportEvidence::Pattern);
        assert!(r.left_out_m.is_empty(), "left out {:?}", r.left_out_m);
        assert!(r.effects.is_empty(), "{}", r.summary());
    }
}

#[test]
fn a_first_dropper_close_to_its_support_is_found_beside_a_mass_and_at_any_span() {
    // Lines found laid out with a dropper fewer (the support merged with a first dropper 2.5 m away into one
    // point, the support "ambiguous"), by an independent generator of the same kind as this file's, varying
    // span, interval, sampling and noise: the fold may place that point nearer the dropper than the support,
    // and a point added beside it on the dropper's side was pressed against it and refused; and a mass
    // clamped in one span gained more there than the support did over the whole record, so the support was
    // never tried. A clean line of 45 m spans at 1.5 mm of noise was then read as a tension of 32 kN (30 kN
    // made). The places to add are now ranked by what they gain over the record less the most they gain in
    // one span, and each is refined beside the point it stands next to, on both sides of it.
    for (span, first, interval, dx, seed, noise, mass) in [
        (45.0f64, 2.5f64, 9.0f64, 0.25, 11u64, 1.5e-3, None::<(f64, f64)>),
        (70.0, 2.5, 9.0, 0.25, 12, 1e-3, None),
        (48.0, 2.5, 9.0, 0.1, 13, 1.5e-3, None),
        (60.0, 2.5, 7.0, 0.25, 14, 0.5e-3, Some((25.0, 16.0))),
        (65.0, 2.5, 7.0, 0.25, 15, 1e-3, Some((20.0, 12.0))),
    ] {
        let spans = vec![span; (3000.0 / span) as usize];
        let n = ((span - 2.0 * first) / interval).round() as usize + 1;
        let gap = (span - 2.0 * first) / (n - 1) as f64;
        // The mass half way between the third and fourth droppers of span `s`.
        let mass = mass.map(|(s, kg)| (s * span + first + 2.5 * gap, kg));
        let d = diagnosed(&line_text_noisy(&spans, first, interval, dx, seed, mass, noise, 30_000.0)).unwrap();
        let r = &d.report;
        eprintln!("{span} m, first {first} m, mass {mass:?}: {} pattern {:?}", r.summary(), r.layout.pattern_m);
        assert_eq!(r.layout.droppers_per_span, n, "{span} m: {}", r.summary());
        assert!((r.layout.span_m - span).abs() < 0.2, "{}", r.summary());
        for (k, &x) in r.layout.pattern_m.iter().enumerate() {
            let made = first + k as f64 * gap;
            assert!((x - made).abs() < 0.3, "{span} m: dropper {k} at {x:.2} m, made at {made:.2} m");
        }
        assert_eq!(r.layout.support_evidence, cwi_lab::diagnose::layout::SupportEvidence::Pattern);
        match mass {
            None => assert!(r.effects.is_empty(), "{}", r.summary()),
            Some((at, kg)) => {
                // The mass and nothing else; its bounds cover what was made.
                assert_eq!(r.effects.len(), 1, "{}", r.summary());
                let e = &r.effects[0];
                assert_eq!(e.kind, cwi_lab::diagnose::effects::Kind::ConcentratedMass, "{}", r.summary());
                assert!((e.locations_m[0] - at).abs() < 1.0, "{}", r.summary());
                let p = &e.params[0];
                assert!(p.lo <= kg && kg <= p.hi, "{kg} kg made: {}", r.summary());
            }
        }
    }
}

#[test]
fn a_noisy_line_whose_droppers_stand_evenly_across_its_supports_is_laid_out_on_its_span() {
    // 55 m spans, droppers 5 m from their supports and 9 m apart: the droppers' lattice (9.17 m) runs on
    // across the supports, so every multiple of it folds them together. At 2 mm of noise sampled every 0.5 m
    // the free kink profile that scans for the span is noisy enough that 36.7, 45.8 and 64.1 m scored as well
    // as 55 m or better, and 55 m was not always among the candidates: 5 seeds of 30 of this generator (and 6
    // of 20 of the Python one, four of them claiming the wire at 1.16-1.22 times its declared tension) were
    // laid out on a multiple. Seeds 17, 22 and 28 are three of them (45.8, 36.7 and 64.1 m); seed 1 was right.
    for seed in [1, 17, 22, 28] {
        let spans = vec![55.0; 55];
        let d = diagnosed(&line_text_noisy(&spans, 5.0, 9.0, 0.5, seed, None, 2e-3, 30_000.0)).unwrap();
        let r = &d.report;
        assert!((r.layout.span_m - 55.0).abs() < 0.3, "seed {seed}: {}", r.summary());
        assert_eq!(r.layout.droppers_per_span, 6, "seed {seed}: {}", r.summary());
        assert!(r.effects.is_empty(), "seed {seed}: {}", r.summary());
    }
}

#[test]
fn a_support_whose_gaps_differ_little_from_the_dropper_interval_is_told_by_the_droppers_even_between() {
    // The first dropper 5-6 m from its support and the rest 5.5-7 m apart: the gaps beside the support are
    // 9-11 % longer than the dropper interval, under the 12 % that told it before, and every point read as the
    // support ("ambiguous"), the strongest kink taken. On 4 of the Python generator's 80 records that was a
    // dropper's, and the supports lay 6-17 m off their places, on a layout of the right span and count. Only
    // at the support are the droppers between the first and the last evenly spaced: it is taken there, said
    // to be told by the pattern, and each support is found within 0.5 m of where it was made.
    use cwi_lab::diagnose::layout::SupportEvidence;
    for (span, first, interval, dx, seed) in
        [(65.0, 6.0, 7.0, 0.5, 1), (55.0, 5.0, 5.5, 0.5, 2), (60.0, 5.0, 5.5, 0.25, 3), (45.0, 6.0, 5.5, 0.25, 4)]
    {
        let spans = vec![span; 3000 / span as usize];
        let d = diagnosed(&line_text_noisy(&spans, first, interval, dx, seed, None, 0.5e-3, 30_000.0)).unwrap();
        let r = &d.report;
        let case = format!("{span} m, first {first} m, {interval} m apart");
        assert_eq!(r.layout.support_evidence, SupportEvidence::Pattern, "{case}: {}", r.summary());
        for &x in &r.layout.supports_m {
            let off = (x - (x / span).round() * span).abs();
            assert!(off < 0.5, "{case}: a support at {x:.2} m, {off:.2} m from one made");
        }
        assert!(r.effects.is_empty(), "{case}: {}", r.summary());
    }
    // Where every point reads alike (the support's gaps the droppers' too) none is taken for the support by
    // its evenness: `evenly_between`'s unit tests in src/diagnose/layout.rs.
}

#[test]
fn a_span_whose_double_scans_better_is_laid_out_on_the_span_when_its_layout_covers_the_doubles() {
    // 45 m spans, the first dropper 2.5 m from its support and eight 5.7 m apart, sampled every 0.5 m at 1 mm of
    // noise: the support and the droppers 2.5 m either side merge in the kink profile, and the free profile's
    // scan (noisy at long periods, where a block holds few spans) gave 90 m the most structure and 45 m 0.84 of
    // it, under the nine tenths `span_of_scan` asks to take a half, behind three other candidates. 45 m was never
    // laid out: 90 m spans of 15 droppers won, supports "ambiguous", and nothing wrong was said. The half of the
    // span chosen is now laid out and taken where it is that layout's pattern repeated. The record is the
    // Python generator's, the `one` sweep's record 27, made by `python3 tests/sweep/line_record.py '{"seed": 27,
    // "span": 45, "first": 2.5, "interval": 5.5, "dx": 0.5, "noise": 0.001, "n": 66, "out":
    // "tests/fixtures/line_record_45m_first_2.5m.csv"}'`; not this file's `line_text_noisy`, of whose records
    // like it (seeds 1-8) three are right and four are laid out on a multiple of the lattice the supports and
    // droppers make (39-79 m), before as after: there the information criterion asks more of the 45 m layout's
    // extra heights than they gain.
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/line_record_45m_first_2.5m.csv"))
            .unwrap();
    let d = diagnosed(&text).unwrap();
    let r = &d.report;
    assert!((r.layout.span_m - 45.0).abs() < 0.3, "{}", r.summary());
    assert_eq!(r.layout.droppers_per_span, 8, "{}", r.summary());
    assert_eq!(r.layout.support_evidence, cwi_lab::diagnose::layout::SupportEvidence::Pattern, "{}", r.summary());
    for &x in &r.layout.supports_m {
        let off = (x - (x / 45.0).round() * 45.0).abs();
        assert!(off < 1.0, "a support at {x:.2} m, {off:.2} m from one made");
    }
    assert!(r.effects.is_empty(), "{}", r.summary());
}

/// Each support found lies within a metre of one made, the made ones at the running sums of `spans` from 0 m.
fn assert_supports_within_a_metre_of_those_made(found: &[f64], spans: &[f64]) {
    let made: Vec<f64> = std::iter::once(0.0)
        .chain(spans.iter().scan(0.0, |x, s| {
            *x += s;
            Some(*x)
        }))
        .collect();
    for &x in found {
        let off = made.iter().map(|m| (x - m).abs()).fold(f64::INFINITY, f64::min);
        assert!(off < 1.0, "a support at {x:.2} m, {off:.2} m from one made");
    }
}

#[test]
fn spans_that_vary_from_one_to_the_next_are_laid_out_span_by_span() {
    // A line on curves and near structures: 50 spans of 47-53 m, each with its droppers as designers set them
    // (the first and last 5 m from the supports, the others evenly between: 6 a span), 1 mm of noise every
    // 0.5 m. No one period folds eight such spans together, and the record was refused ("the kinks do not
    // repeat span after span"). It is now scanned and laid out span by span, each span's fold aligned on its
    // own. The Python generator's record, made by `python3 tests/sweep/line_record.py '{"seed": 1, "spans":
    // SPANS, "first": 5.0, "interval": 8.0, "dx": 0.5, "noise": 0.001, "out":
    // "tests/fixtures/line_record_varying_spans.csv"}'` with the spans below (drawn as
    // `round(50 + random.Random(1).uniform(-3, 3), 1)`, 50 times), as `tests/sweep/sweep.py varying` makes them.
    const SPANS: [f64; 50] = [
        47.8, 52.1, 51.6, 48.5, 50.0, 49.7, 50.9, 51.7, 47.6, 47.2, 52.0, 49.6, 51.6, 47.0, 49.7, 51.3, 48.4, 52.7,
        52.4, 47.2, 47.2, 50.2, 52.6, 49.3, 48.3, 49.5, 47.2, 48.3, 49.6, 50.0, 48.4, 48.4, 48.3, 49.8, 48.7, 47.1,
        52.0, 50.3, 50.9, 48.1, 53.0, 52.2, 47.7, 49.0, 51.3, 51.3, 52.6, 49.5, 52.0, 51.0,
    ];
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/line_record_varying_spans.csv"))
            .unwrap();
    let d = diagnosed(&text).unwrap();
    let r = &d.report;
    assert_eq!(r.layout.droppers_per_span, 6, "{}", r.summary());
    assert!((r.layout.span_m - 50.0).abs() < 0.5, "{}", r.summary());
    assert_eq!(r.layout.support_evidence, cwi_lab::diagnose::layout::SupportEvidence::Pattern, "{}", r.summary());
    assert!(r.layout.supports_m.len() >= 45, "{}", r.summary());
    assert_supports_within_a_metre_of_those_made(&r.layout.supports_m, &SPANS);
    assert!(r.effects.is_empty(), "{}", r.summary());
    assert!(r.unexplained.is_empty(), "{}", r.summary());
}

#[test]
fn a_layout_whose_supports_are_ambiguous_at_one_span_gives_way_to_one_told_span_by_span() {
    // 42 spans of 69-71 m, 9 droppers each (the first and last 6 m from the supports), 1.5 mm of noise every
    // 0.5 m. The one-period fold still finds a period, but smeared: it laid 55.88 m spans whose supports it could
    // not tell from the droppers ("ambiguous"), and on them claimed a tension and platform oscillations that
    // are not there. Laid out span by span, the supports are told by the pattern and the string fit is better
    // by the information criterion, so that layout is taken. Made by `python3 tests/sweep/line_record.py
    // '{"seed": 1, "spans": SPANS, "first": 6.0, "interval": 7.0, "dx": 0.5, "noise": 0.0015, "out":
    // "tests/fixtures/line_record_varying_ambiguous.csv"}'` with the spans below (drawn as
    // `round(70 + random.Random(1).uniform(-1, 1), 1)`, 42 times).
    const SPANS: [f64; 42] = [
        69.3, 70.7, 70.5, 69.5, 70.0, 69.9, 70.3, 70.6, 69.2, 69.1, 70.7, 69.9, 70.5, 69.0, 69.9, 70.4, 69.5, 70.9,
        70.8, 69.1, 69.1, 70.1, 70.9, 69.8, 69.4, 69.8, 69.1, 69.4, 69.9, 70.0, 69.5, 69.5, 69.4, 69.9, 69.6, 69.0,
        70.7, 70.1, 70.3, 69.4, 71.0, 70.7,
    ];
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/line_record_varying_ambiguous.csv"
    ))
    .unwrap();
    let d = diagnosed(&text).unwrap();
    let r = &d.report;
    assert_eq!(r.layout.droppers_per_span, 9, "{}", r.summary());
    assert!((r.layout.span_m - 70.0).abs() < 0.5, "{}", r.summary());
    assert_eq!(r.layout.support_evidence, cwi_lab::diagnose::layout::SupportEvidence::Pattern, "{}", r.summary());
    assert!(r.layout.supports_m.len() >= 38, "{}", r.summary());
    assert_supports_within_a_metre_of_those_made(&r.layout.supports_m, &SPANS);
    assert!(r.effects.is_empty(), "{}", r.summary());
    assert!(r.unexplained.is_empty(), "{}", r.summary());
}

#[test]
fn a_tension_that_leaves_most_of_the_misfit_on_a_wrong_layout_is_named_unexplained_not_claimed() {
    // 50 spans of 56.5-61.5 m whose droppers stand 4 m from the supports and about 6 m apart: held points every
    // 4-6.4 m, nearly a lattice, with 1.2 mm of noise every 0.4 m. The layout search lays them out at 49.4 m
    // with 7 droppers: the string misses a held point now and then, span after span, and a 48 kN tension (1.6
    // times the declared) bent it enough to take the misfit from 0.35 to 0.29 mm, clear of the noise and on
    // every span alike: it was claimed. A tension the record has takes most of its misfit (0.29 to 0.10 mm at
    // most on the sweeps' records), so it is no longer claimed; the misfit is named, with the tension that
    // would not account for it. Made by `python3 tests/sweep/line_record.py
    // '{"seed": 5, "spans": SPANS, "first": 4.0, "interval": 6.0, "dx": 0.4, "noise": 0.0012, "out":
    // "tests/fixtures/line_record_lattice.csv"}'` with the spans below (drawn as
    // `round(59 + random.Random(505).uniform(-2.5, 2.5), 1)`, 50 times).
    const SPANS: [f64; 50] = [
        57.2, 60.7, 57.9, 60.0, 58.0, 60.5, 59.7, 56.8, 61.3, 60.7, 58.5, 59.2, 60.1, 60.2, 60.7, 61.3, 61.2, 57.7,
        56.6, 57.9, 57.6, 60.3, 60.4, 61.4, 60.8, 60.4, 61.5, 60.2, 58.4, 60.5, 60.6, 58.1, 57.7, 57.4, 56.9, 60.2,
        61.5, 60.5, 59.4, 61.0, 58.5, 58.4, 56.5, 57.4, 59.9, 58.6, 61.3, 56.6, 60.8, 60.6,
    ];
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/line_record_lattice.csv"))
        .unwrap();
    let d = diagnosed(&text).unwrap();
    let r = &d.report;
    assert!(r.effects.is_empty(), "{}", r.summary());
    let mean = SPANS.iter().sum::<f64>() / SPANS.len() as f64;
    let laid_right = r.layout.droppers_per_span == 9 && (r.layout.span_m - mean).abs() < 0.5;
    if !laid_right {
        // The misfit over the record is named, with the tension tried on it.
        let misfit = r.unexplained.iter().find(|u| u.shape == "misfit").unwrap_or_else(|| panic!("{}", r.summary()));
        assert!(misfit.locations_m[1] - misfit.locations_m[0] > 0.9 * r.length_m, "{}", r.summary());
        assert!(misfit.rms_mm > 0.15 * r.noise_mm, "{}", r.summary());
        assert!(misfit.note.contains("a tension of"), "{}", misfit.note);
        let tried = r.considered.iter().find(|c| c.kind == cwi_lab::diagnose::effects::Kind::Tension).unwrap();
        assert!(!tried.claimed && tried.why.contains("most of it is something else"), "{tried:?}");
    }
}
