//! The residual loop on records it has never seen (`diagnose::synth` makes them; nothing of the truth reaches
//! the diagnosis, which reads the record's text): every catalogue effect over seeds, spans, dropper counts,
//! sampling intervals and sizes near the smallest that matter; clean records; an effect kept out of the
//! catalogue on purpose; two effects at once; bad input.
#![cfg(not(target_arch = "wasm32"))]

use cwi_lab::catenary::CatenaryDesign;
use cwi_lab::diagnose::effects::{Found, Kind, Level};
use cwi_lab::diagnose::synth::{synth_record, Effect, RecordSpec, Truth};
use cwi_lab::diagnose::{diagnose, DiagnoseError, DiagnoseSettings, Diagnosis};
use cwi_lab::io::{import_text, ImportSettings};

/// The design the line was declared with: china350's wires at the record's declared tension.
fn declared(spec: &RecordSpec) -> CatenaryDesign {
    let mut d = CatenaryDesign::preset("china350").unwrap();
    d.contact_wire.tension = spec.tension_n;
    d.contact_wire.mass_per_length = spec.mass_per_length;
    d
}

fn run(spec: &RecordSpec) -> (Diagnosis, Truth) {
    let r = synth_record(spec).unwrap();
    let record = import_text("synth.csv", &r.text, &ImportSettings::default()).unwrap();
    let d = diagnose(&record, &declared(spec), &DiagnoseSettings { contact_force: false, ..Default::default() })
        .unwrap_or_else(|e| panic!("{spec:?}: {e}"));
    (d, r.truth)
}

fn param(f: &Found, name: &str) -> (f64, f64, f64) {
    let p = f.params.iter().find(|p| p.name == name).unwrap_or_else(|| panic!("{} has no {name}", f.kind.name()));
    (p.value, p.lo, p.hi)
}

/// The layouts each effect is tried on: span (m), droppers a span, sampling interval (m).
const LAYOUTS: [(f64, usize, f64); 3] = [(48.0, 5, 0.1), (55.0, 7, 0.25), (65.0, 9, 0.5)];

fn spec(seed: u64, (span, droppers, dx): (f64, usize, f64), effects: Vec<Effect>) -> RecordSpec {
    RecordSpec {
        seed,
        span_m: span,
        droppers,
        dx_m: dx,
        length_m: 2000.0,
        section_m: 1000.0,
        effects,
        ..Default::default()
    }
}

/// The diagnosis names `kind` and nothing else, and cuts the error where it acts to at most 0.7.
fn only(d: &Diagnosis, kind: Kind, case: &str) -> Found {
    let kinds: Vec<Kind> = d.report.effects.iter().map(|f| f.kind).collect();
    assert!(
        !kinds.is_empty() && kinds.iter().all(|&k| k == kind),
        "{case}: expected only {kind:?}, found {kinds:?}\n{}",
        d.report.summary()
    );
    for f in &d.report.effects {
        assert!(
            f.local_error_after_mm <= 0.7 * f.local_error_before_mm,
            "{case}: error {:.3} -> {:.3} mm\n{}",
            f.local_error_before_mm,
            f.local_error_after_mm,
            d.report.summary()
        );
    }
    // The figures of docs/validation.md's table (`cargo test --test diagnose -- --nocapture`).
    for f in &d.report.effects {
        let params: Vec<String> = f
            .params
            .iter()
            .filter(|p| p.name != "chainage" && p.name != "holding_force")
            .map(|p| format!("{} {:.4} [{:.4}, {:.4}] {}", p.name, p.value, p.lo, p.hi, p.unit))
            .collect();
        println!(
            "| {case} | {} | {} | {:.2} | {:.3} -> {:.3} |",
            f.kind.name(),
            params.join("; "),
            f.locations_m.first().copied().unwrap_or(f64::NAN),
            f.local_error_before_mm,
            f.local_error_after_mm
        );
    }
    d.report.effects[0].clone()
}

#[test]
fn a_tension_other_than_declared_is_found_section_by_section() {
    for (seed, layout) in LAYOUTS.into_iter().enumerate() {
        // Near the detection limit for each layout (65 m spans sampled every 0.5 m hold the fewest samples).
        let factor = [0.9, 1.1, 0.85][seed];
        let (d, _) = run(&spec(100 + seed as u64, layout, vec![Effect::Tension { factor, section: None }]));
        let case = format!("tension x{factor} on {layout:?}");
        only(&d, Kind::Tension, &case);
        assert_eq!(d.report.effects.len(), 2, "{case}: both sections");
        for f in &d.report.effects {
            let ratio = f.params.iter().find(|p| p.name.ends_with("ratio_to_declared")).unwrap();
            assert!((ratio.value - factor).abs() < 0.03, "{case}: {ratio:?}");
            assert_eq!(f.level, Level::Geometry);
        }
        // One tension a section, as made: none reads as varying along its section.
        let varying: Vec<_> = d.report.unexplained.iter().filter(|u| u.shape == "tension_varies").collect();
        assert!(varying.is_empty(), "{case}: {varying:?}");
    }
    // One section only: the other is left alone.
    let (d, _) = run(&spec(110, LAYOUTS[1], vec![Effect::Tension { factor: 0.9, section: Some(1) }]));
    let f = only(&d, Kind::Tension, "tension in section 2");
    assert_eq!(d.report.effects.len(), 1, "{}", d.report.summary());
    assert!(f.locations_m[0] > 900.0, "{:?}", f.locations_m);
}

/// Out of the catalogue: the tension falls along the record (friction along a section, a tensioner that
/// sticks), from the declared 27 kN to 0.8 of it over one 2 km section. The section's tension is claimed as
/// its mean, and the halves' tensions, apart, are reported unexplained: on `line_record.py` records a fall of 10
/// to 15 % over 3 km was claimed as one tension and nothing said of the fall.
#[test]
fn a_tension_that_falls_along_its_section_is_claimed_as_its_mean_and_reported_as_varying() {
    for (seed, layout) in [LAYOUTS[0], LAYOUTS[1]].into_iter().enumerate() {
        let s = RecordSpec {
            section_m: 2000.0,
            ..spec(130 + seed as u64, layout, vec![Effect::TensionGradient { to_factor: 0.8 }])
        };
        let (d, _) = run(&s);
        let case = format!("tension falling to 0.8 on {layout:?}");
        let f = only(&d, Kind::Tension, &case);
        let ratio = f.params.iter().find(|p| p.name.ends_with("ratio_to_declared")).unwrap();
        assert!((0.85..0.95).contains(&ratio.value), "{case}: {ratio:?}");
        let u = d.report.unexplained.iter().find(|u| u.shape == "tension_varies");
        let u = u.unwrap_or_else(|| panic!("{case}: not reported\n{}", d.report.summary()));
        // The halves' tensions as the note gives them, first then second: the first the higher.
        let numbers: Vec<f64> = u
            .note
            .split(|c: char| !c.is_ascii_digit() && c != '.')
            .filter_map(|w| w.parse::<f64>().ok())
            .filter(|v| *v > 1000.0)
            .collect();
        assert!(numbers.len() >= 6 && numbers[0] > numbers[3], "{case}: {}", u.note);
        // Each half near the mean the gradient gives it (0.95 and 0.85 of 27 kN), within its own bounds' reach.
        assert!((numbers[0] / 27_000.0 - 0.95).abs() < 0.04, "{case}: {}", u.note);
        assert!((numbers[3] / 27_000.0 - 0.85).abs() < 0.04, "{case}: {}", u.note);
    }
}

#[test]
fn a_missing_dropper_is_found_where_it_is_with_nothing_left_in_it() {
    for (seed, layout) in LAYOUTS.into_iter().enumerate() {
        let at = [432.0, 1234.0, 1777.0][seed];
        let (d, t) = run(&spec(200 + seed as u64, layout, vec![Effect::MissingDropper { x_m: at }]));
        let case = format!("missing dropper near {at} m on {layout:?}");
        let f = only(&d, Kind::MissingDropper, &case);
        assert_eq!(d.report.effects.len(), 1, "{case}\n{}", d.report.summary());
        assert!(
            (f.locations_m[0] - t.missing_droppers_m[0]).abs() < 0.5,
            "{case}: at {:?}, truth {:?}",
            f.locations_m,
            t.missing_droppers_m
        );
        let (force, _, hi) = param(&f, "force_left");
        let (hold, ..) = param(&f, "holding_force");
        assert!(force.abs() < 0.15 * hold && hi < 0.5 * hold, "{case}: {force} N left of {hold} N");
    }
}

#[test]
fn a_pre_sag_the_psd_cannot_carry_is_found_at_the_dropper_points() {
    for (seed, layout) in LAYOUTS.into_iter().enumerate() {
        let presag = [0.012, 0.02, 0.01][seed];
        let (d, _) = run(&spec(300 + seed as u64, layout, vec![Effect::SpanPeriodicPresag { mid_span_m: presag }]));
        let case = format!("pre-sag {presag} m on {layout:?}");
        let f = only(&d, Kind::SpanPeriodicPresag, &case);
        assert_eq!(f.level, Level::DropperPoints);
        let (p, ..) = param(&f, "mid_span_presag");
        assert!((p - presag).abs() < 0.002, "{case}: {p}");
        assert_eq!(d.report.primary_level, Level::DropperPoints);
    }
}

#[test]
fn a_registration_offset_is_found_at_the_supports() {
    for (seed, layout) in LAYOUTS.into_iter().enumerate() {
        // Set high (a steady arm set low can only pull the wire down by its own weight).
        let offset = [0.008, 0.01, 0.012][seed];
        let (d, _) = run(&spec(400 + seed as u64, layout, vec![Effect::RegistrationOffset { offset_m: offset }]));
        let case = format!("registration offset {offset} m on {layout:?}");
        let f = only(&d, Kind::RegistrationOffset, &case);
        let (r, ..) = param(&f, "offset");
        assert!((r - offset).abs() < 0.002, "{case}: {r}");
    }
    // Set low, the support presses the wire down (a steady arm alone presses with its weight only, but a record
    // made by setting the heights of the held points, as the Python generator of the sweeps does, holds it
    // there): its kink is a `V`, the fold's peaks miss it, and the layout was laid one dropper short with its
    // support on a dropper, then read as a tension of 17-25 kN (30 kN made) and stray masses.
    for (seed, layout) in LAYOUTS.into_iter().enumerate() {
        let offset = [-0.008, -0.012, -0.01][seed];
        let (d, _) = run(&spec(410 + seed as u64, layout, vec![Effect::RegistrationOffset { offset_m: offset }]));
        let case = format!("registration offset {offset} m on {layout:?}");
        assert_eq!(d.report.layout.droppers_per_span, layout.1, "{case}\n{}", d.report.summary());
        let f = only(&d, Kind::RegistrationOffset, &case);
        let (r, ..) = param(&f, "offset");
        assert!((r - offset).abs() < 0.002, "{case}: {r}");
    }
    // Set high enough that the first and last droppers hold a tenth of their weight or less: they stay in the
    // layout (found once on a record tried by hand, where they were dropped and a false tension followed).
    let (d, _) = run(&RecordSpec {
        seed: 5,
        length_m: 3000.0,
        effects: vec![Effect::RegistrationOffset { offset_m: 0.009 }],
        ..Default::default()
    });
    let f = only(&d, Kind::RegistrationOffset, "registration offset 9 mm, weak end droppers");
    assert_eq!(d.report.layout.droppers_per_span, 7);
    assert!((param(&f, "offset").0 - 0.009).abs() < 0.002);
}

#[test]
fn the_platform_oscillation_is_found_and_taken_out_of_the_measurement() {
    for (seed, layout) in LAYOUTS.into_iter().enumerate() {
        // Near the dropper interval too: the Envelope view's trouble case.
        let interval = (layout.0 - 9.0) / (layout.1 - 1) as f64;
        let wavelength = [23.7, 0.93 * interval, 5.3][seed];
        let effect =
            Effect::PlatformOscillation { wavelength_m: wavelength, amplitude_m: 0.0008, phase: 1.0, modulation: 0.0 };
        let (d, _) = run(&spec(500 + seed as u64, layout, vec![effect]));
        let case = format!("oscillation at {wavelength:.2} m on {layout:?}");
        let f = only(&d, Kind::PlatformOscillation, &case);
        let (w, w_lo, w_hi) = param(&f, "wavelength");
        let (a, ..) = param(&f, "amplitude");
        assert!((w - wavelength).abs() < 0.01 * wavelength, "{case}: {w}");
        // Bounds that mean something: around the wavelength, and holding the truth.
        assert!(w_lo < wavelength && wavelength < w_hi && w_hi - w_lo < 0.01 * wavelength, "{case}: [{w_lo}, {w_hi}]");
        let (phase, p_lo, p_hi) = param(&f, "phase");
        assert!(p_lo < phase && phase < p_hi && p_hi - p_lo < 1.0, "{case}: phase [{p_lo}, {p_hi}]");
        assert!((a - 0.0008).abs() < 0.2 * 0.0008, "{case}: {a}");
        // The layout is not pulled off: within 1 % of the line's.
        assert!((d.report.layout.span_m - layout.0).abs() < 0.01 * layout.0, "{case}: span {}", d.report.layout.span_m);
        assert_eq!(d.report.layout.droppers_per_span, layout.1, "{case}");
        assert_eq!(d.model.measurement.len(), 1, "a measurement correction, not a catenary change");
    }
}

#[test]
fn a_concentrated_mass_is_found_where_it_hangs() {
    for (seed, layout) in LAYOUTS.into_iter().enumerate() {
        let (at, mass) = ([611.3, 1111.1, 1555.5][seed], [14.0, 12.0, 16.0][seed]);
        let (d, _) = run(&spec(600 + seed as u64, layout, vec![Effect::ConcentratedMass { x_m: at, mass_kg: mass }]));
        let case = format!("{mass} kg at {at} m on {layout:?}");
        let f = only(&d, Kind::ConcentratedMass, &case);
        assert!((f.locations_m[0] - at).abs() < 0.5, "{case}: at {:?}", f.locations_m);
        let (m, ..) = param(&f, "mass");
        assert!((m - mass).abs() < 0.35 * mass, "{case}: {m} kg");
    }
    // Beside a dropper (0.9 m from it), a smaller mass further away bends the wire alike: the estimate leans
    // low, and the bounds, taken over every place the fit cannot tell apart, still hold the truth.
    let beside = RecordSpec {
        seed: 202,
        length_m: 2500.0,
        span_m: 49.0,
        droppers: 5,
        dx_m: 0.15,
        noise_m: 0.0005,
        effects: vec![Effect::ConcentratedMass { x_m: 1333.0, mass_kg: 8.0 }],
        ..Default::default()
    };
    let (d, _) = run(&beside);
    let f = only(&d, Kind::ConcentratedMass, "8 kg beside a dropper");
    let (_, lo, hi) = param(&f, "mass");
    let (_, x_lo, x_hi) = param(&f, "chainage");
    assert!(lo < 8.0 && 8.0 < hi, "{:?}", f.params);
    assert!(x_lo - 0.5 < 1333.0 && 1333.0 < x_hi + 0.5, "{:?}", f.params);
}

#[test]
fn masses_at_one_place_of_the_span_in_three_spans_are_left_unexplained_not_claimed() {
    // A held point the layout lacks (one that barely kinks the wire) leaves a small `V` at one place span
    // after span, and the sweep of the Python generator's records read 5 to 13 masses of 1.5-3 kg there. What
    // recurs at one place of the span is not a mass clamped to the wire: none is claimed, each is named as
    // recurring among what was tried, and the stretches stay unexplained. Two at one place are still claimed.
    let layout = LAYOUTS[1];
    // Midway between a span's third and fourth droppers, in spans 10, 15 and 20 of the line.
    let truth = synth_record(&spec(640, layout, Vec::new())).unwrap().truth;
    let midway = |s: usize| {
        let (a, b) = (truth.supports_m[s], truth.supports_m[s + 1]);
        let inside: Vec<f64> = truth.droppers_m.iter().copied().filter(|&x| a < x && x < b).collect();
        (inside[2] + inside[3]) / 2.0
    };
    for count in [3usize, 2] {
        let places: Vec<f64> = (0..count).map(|k| midway(10 + 5 * k)).collect();
        let effects = places.iter().map(|&x_m| Effect::ConcentratedMass { x_m, mass_kg: 10.0 }).collect();
        let (d, _) = run(&spec(640, layout, effects));
        let r = &d.report;
        let claimed: Vec<&Found> = r.effects.iter().filter(|f| f.kind == Kind::ConcentratedMass).collect();
        let recurring =
            r.considered.iter().filter(|c| c.why.contains(&format!("one of {count} masses within"))).count();
        if count == 3 {
            assert!(claimed.is_empty(), "{}", r.summary());
            assert_eq!(recurring, 3, "{:?}", r.considered);
            for x in &places {
                let seen = r
                    .unexplained
                    .iter()
                    .any(|u| u.locations_m.len() == 2 && u.locations_m[0] - 2.0 <= *x && *x <= u.locations_m[1] + 2.0);
                assert!(seen, "{x} m: {}", r.summary());
            }
        } else {
            assert_eq!(claimed.len(), 2, "{}", r.summary());
            assert_eq!(recurring, 0, "{:?}", r.considered);
        }
    }
}

#[test]
fn clean_records_claim_nothing_in_at_least_19_of_20() {
    let claims: Vec<(u64, Vec<Kind>)> = (0..20u64)
        .map(|seed| {
            let layout = LAYOUTS[(seed % 3) as usize];
            let s = spec(700 + seed, layout, Vec::new());
            let (d, t) = run(&s);
            // The report says where the supports are: each one made (away from the record's ends and the
            // overlaps, where no kink is seen) within 0.5 m of one reported, as the layout test asks of
            // `find_layout`, and nothing reported that was not made.
            let l = &d.report.layout;
            assert_eq!(l.supports_m.len(), l.supports, "seed {seed}");
            let away = |x: f64| {
                x > 10.0 && x < s.length_m - 10.0 && t.overlaps_m.iter().all(|&(a, b)| x < a - 10.0 || x > b + 10.0)
            };
            let off = |x: f64, from: &[f64]| from.iter().map(|y| (x - y).abs()).fold(f64::INFINITY, f64::min);
            for &x in t.supports_m.iter().filter(|&&x| away(x)) {
                assert!(off(x, &l.supports_m) < 0.5, "seed {seed}: made at {x} m, reported {:?}", l.supports_m);
            }
            for &x in l.supports_m.iter().filter(|&&x| away(x)) {
                assert!(off(x, &t.supports_m) < 0.5, "seed {seed}: reported at {x} m, made {:?}", t.supports_m);
            }
            let lines: Vec<_> = d
                .report
                .unexplained
                .iter()
                .filter(|u| u.shape == "spectral_line" && u.level == Level::Geometry)
                .collect();
            assert!(lines.is_empty(), "seed {seed}: a line left in a clean record's residual: {lines:?}");
            // One layout throughout: nothing is left out as another (src/diagnose/consistency.rs).
            assert!(
                d.report.left_out_m.is_empty(),
                "seed {seed}: left out {:?}\n{}",
                d.report.left_out_m,
                d.report.summary()
            );
            // Every span of the pattern's length: none odd, not even across the overlaps, where the support
            // search sees no kink (`cwi synth-record --seed 11` had one there before supports unseen were
            // kept from making a span odd).
            assert!(d.report.layout.odd_spans_m.is_empty(), "seed {seed}: {}", d.report.summary());
            (seed, d.report.effects.iter().map(|f| f.kind).collect())
        })
        .collect();
    let dirty: Vec<&(u64, Vec<Kind>)> = claims.iter().filter(|(_, k)| !k.is_empty()).collect();
    assert!(dirty.len() <= 1, "effects claimed on clean records: {dirty:?}");
}

/// A car that samples by time or by odometer pulses writes uneven chainage; the import puts it on a grid by
/// linear interpolation, which averages neighbouring samples, so the grid's own second differences read the
/// noise at 0.6 of what it is (8 % jitter on 0.25 m). Diagnosed with that, a clean 3 km record had 22 stretches
/// of plain noise reported as unexplained. The import now measures the noise on the samples as read.
#[test]
fn a_record_sampled_at_uneven_chainage_is_diagnosed_as_one_on_a_grid() {
    for (seed, (layout, jitter)) in LAYOUTS.into_iter().zip([0.1, 0.05, 0.2]).enumerate() {
        let clean = RecordSpec { chainage_jitter: jitter, ..spec(760 + seed as u64, layout, Vec::new()) };
        let (d, _) = run(&clean);
        let case = format!("clean, {layout:?}, chainage jitter {jitter} of the interval");
        // 1 mm made; the estimate's own scatter is about 1 % (MAD over 4000-20 000 samples).
        assert!((d.report.noise_mm - 1.0).abs() < 0.05, "{case}: noise {} mm", d.report.noise_mm);
        assert!(d.report.effects.is_empty(), "{case}\n{}", d.report.summary());
        let unexplained: Vec<_> = d.report.unexplained.iter().filter(|u| u.shape != "layout_change").collect();
        assert!(unexplained.is_empty(), "{case}: {unexplained:?}\n{}", d.report.summary());
    }
    // An effect is still found as on a grid: the missing dropper of the catalogue's second layout.
    let at = 1234.0;
    let missing =
        RecordSpec { chainage_jitter: 0.1, ..spec(201, LAYOUTS[1], vec![Effect::MissingDropper { x_m: at }]) };
    let (d, t) = run(&missing);
    let f = only(&d, Kind::MissingDropper, "missing dropper, chainage jitter 0.1");
    assert_eq!(d.report.effects.len(), 1, "{}", d.report.summary());
    assert!((f.locations_m[0] - t.missing_droppers_m[0]).abs() < 0.5, "{:?} {:?}", f.locations_m, t.missing_droppers_m);
}

/// The record's text with no height over each `(from, to, cut)` stretch of chainage (m): its rows' heights
/// blanked, or (`cut`) the rows themselves dropped, as a sensor that loses the wire writes either.
fn with_gaps(text: &str, gaps: &[(f64, f64, bool)]) -> String {
    let mut lines = text.lines();
    let mut out = lines.next().unwrap().to_owned() + "\n";
    for line in lines {
        let x: f64 = line.split(',').next().unwrap().parse().unwrap();
        match gaps.iter().find(|(a, b, _)| (*a..*b).contains(&x)) {
            Some((.., true)) => continue,
            Some((.., false)) => out += &(line.split(',').next().unwrap().to_owned() + ",\n"),
            None => out += &(line.to_owned() + "\n"),
        }
    }
    out
}

/// A sensor loses the wire for metres at a clamp, a bridge or in rain, and the export carries rows without a
/// height or a jump in chainage. A gap over 2 m may hide a dropper point, and the import refused every one
/// (the 6 m gap below: "gap of 6.000 m ... is longer than the 2 m that may be interpolated"). It is now filled
/// and marked unmeasured, and the diagnosis leaves it out as it does an overlap.
#[test]
fn unmeasured_gaps_are_left_out_and_the_line_either_side_diagnosed() {
    for (seed, layout) in LAYOUTS.into_iter().enumerate() {
        // The mass test's first record (a mass it finds) and two clean ones.
        let effects = if seed == 0 { vec![Effect::ConcentratedMass { x_m: 611.3, mass_kg: 14.0 }] } else { Vec::new() };
        let s = spec(600 + seed as u64, layout, effects);
        let r = synth_record(&s).unwrap();
        let t = &r.truth;
        let near = |x: f64| *t.droppers_m.iter().min_by(|a, b| (*a - x).abs().total_cmp(&(*b - x).abs())).unwrap();
        let support = |x: f64| *t.supports_m.iter().min_by(|a, b| (*a - x).abs().total_cmp(&(*b - x).abs())).unwrap();
        // 6 m blank about a dropper, 30 m of rows cut across a support, 120 m blank (two spans and more).
        let (d1, s1) = (near(400.0), support(1350.0));
        let gaps = [(d1 - 3.0, d1 + 3.0, false), (s1 - 14.0, s1 + 16.0, true), (1650.0, 1770.0, false)];
        let record = import_text("gaps.csv", &with_gaps(&r.text, &gaps), &ImportSettings::default())
            .unwrap_or_else(|e| panic!("{layout:?}: {e}"));
        let unmeasured: Vec<_> = record.report.gaps.iter().filter(|g| g.unmeasured).collect();
        assert_eq!(unmeasured.len(), 3, "{layout:?}: {:?}", record.report.gaps);
        let d = diagnose(&record, &declared(&s), &DiagnoseSettings { contact_force: false, ..Default::default() })
            .unwrap_or_else(|e| panic!("{layout:?}: {e}"));
        let listed: Vec<String> =
            gaps.iter().map(|(a, b, cut)| format!("{a:.1}-{b:.1} m{}", if *cut { " cut" } else { "" })).collect();
        let case = format!("{layout:?} with gaps {}", listed.join(", "));
        assert_eq!(d.report.unmeasured_m.len(), 3, "{case}");
        let l = &d.report.layout;
        assert!((l.span_m - layout.0).abs() < 0.01 * layout.0, "{case}\n{}", d.report.summary());
        assert_eq!(l.droppers_per_span, layout.1, "{case}\n{}", d.report.summary());
        assert!(d.report.left_out_m.is_empty() && l.odd_spans_m.is_empty(), "{case}\n{}", d.report.summary());
        // The spectrum level runs stretch by stretch (a CUE through a gap's unmeasured points read NaN, and the
        // corrected model carried no PSD).
        assert!(
            d.report.spectrum.before.is_finite() && d.report.spectrum.after.is_finite(),
            "{case}: {:?}",
            d.report.spectrum
        );
        assert!(d.model.psd.is_some(), "{case}: the corrected model has no PSD");
        let unexplained: Vec<_> = d.report.unexplained.iter().map(|u| (&u.shape, &u.locations_m)).collect();
        assert!(unexplained.is_empty(), "{case}: {unexplained:?}\n{}", d.report.summary());
        if seed == 0 {
            let f = only(&d, Kind::ConcentratedMass, &case);
            let (m, ..) = param(&f, "mass");
            assert!((f.locations_m[0] - 611.3).abs() < 0.5 && (m - 14.0).abs() < 0.35 * 14.0, "{case}: {m} kg");
        } else {
            assert!(d.report.effects.is_empty(), "{case}\n{}", d.report.summary());
        }
    }
}

/// What `d` reports unexplained at `at` (a stretch of the geometry's residual within a metre of it), asserting
/// that nothing was claimed within 10 m of it.
fn unexplained_not_claimed<'a>(d: &'a Diagnosis, at: f64, case: &str) -> &'a cwi_lab::diagnose::structure::Unexplained {
    assert!(
        d.report.effects.iter().all(|f| f.locations_m.iter().all(|x| (x - at).abs() > 10.0)),
        "{case}: forced into an effect\n{}",
        d.report.summary()
    );
    let u = d
        .report
        .unexplained
        .iter()
        .find(|u| u.level == Level::Geometry && u.locations_m[0] <= at + 1.0 && u.locations_m[1] >= at - 1.0);
    u.unwrap_or_else(|| panic!("{case}: not reported\n{}", d.report.summary()))
}

#[test]
fn an_effect_outside_the_catalogue_is_reported_as_unexplained_where_it_is() {
    for (seed, layout) in [LAYOUTS[0], LAYOUTS[1]].into_iter().enumerate() {
        let at = [520.0, 1480.0][seed];
        let (d, _) = run(&spec(
            800 + seed as u64,
            layout,
            vec![Effect::BentWire { x_m: at, amplitude_m: 0.006, length_m: 3.0 }],
        ));
        let case = format!("bent wire at {at} m on {layout:?}");
        let u = unexplained_not_claimed(&d, at, &case);
        assert_eq!(u.shape, "bump", "{case}: {u:?}");
        assert!((u.peak_at_m - at).abs() < 1.5 && u.peak_mm > 3.0, "{case}: {u:?}");
    }
}

/// Smaller and narrower than the bent wire above, under 1.5 mm of noise: a wire kinked 4-6 mm over 1-2.4 m. The
/// residual's mean square over four metres (`structure::anomalies`) does not stand out for these (nor did it for
/// 6 mm over +-0.8 m and 3 mm over +-1.5 m on `line_record.py` records); the residual's local mean does
/// (`structure::local_departures`), and each is reported with its sign, nothing claimed. These are near the
/// smallest that can be told at all: a filter matched to the bump sees each at 6.5-7.7 times the noise
/// (`A sqrt(0.375 length / dx) / noise`), against a bar of about 5 that a clean 2 km record sets. Of 36 such
/// kinks tried (4 and 6 mm, up and down, 1-2.4 m, on the three layouts, seeds 901-936) the mean square found 7,
/// the local mean 5 more (these three among them); at 0.5 m sampling none is seen (3-5 times the noise).
#[test]
fn a_kink_of_a_few_millimetres_over_a_metre_or_two_is_reported_where_it_is() {
    for (seed, layout, at, amplitude, length) in [
        (902, LAYOUTS[0], 733.3, -0.004, 1.6),
        (907, LAYOUTS[0], 733.3, -0.006, 1.0),
        (921, LAYOUTS[1], 1244.4, -0.006, 2.4),
    ] {
        let s = RecordSpec {
            noise_m: 1.5e-3,
            ..spec(seed, layout, vec![Effect::BentWire { x_m: at, amplitude_m: amplitude, length_m: length }])
        };
        let (d, _) = run(&s);
        let case = format!("a {} mm kink over {length} m at {at} m on {layout:?}", amplitude * 1e3);
        let u = unexplained_not_claimed(&d, at, &case);
        assert_eq!(u.shape, if amplitude > 0.0 { "bump" } else { "dip" }, "{case}: {u:?}");
        assert!((u.peak_at_m - at).abs() < 1.0, "{case}: {u:?}");
    }
}

/// Neither a mass nor a missing dropper claimed, and a stretch at the geometry level reported unexplained within
/// `reach_m` of `at` (a step made there).
fn step_left_unexplained(d: &Diagnosis, at: f64, reach_m: f64, case: &str) {
    let local: Vec<_> =
        d.report.effects.iter().filter(|f| matches!(f.kind, Kind::ConcentratedMass | Kind::MissingDropper)).collect();
    assert!(local.is_empty(), "{case}: read as {local:?}\n{}", d.report.summary());
    let reported = d.report.unexplained.iter().any(|u| {
        u.level == Level::Geometry
            && u.locations_m.len() == 2
            && u.locations_m[0] <= at + reach_m
            && u.locations_m[1] >= at - reach_m
    });
    assert!(reported, "{case}: not reported\n{}", d.report.summary());
}

/// Also out of the catalogue: the measurement jumps (a sensor re-zeroed). No wire jumps, so nothing in the
/// catalogue fits it; a mass or a missing dropper half fits it and was claimed, with the stretch beside it left
/// unexplained (8 mm: a 17.5 kg mass; 15 mm: a 43 kg mass and a missing dropper, on `line_record.py` records).
#[test]
fn a_step_in_the_measurement_is_reported_unexplained_not_read_as_a_mass() {
    for (seed, (layout, (at, step))) in
        LAYOUTS.into_iter().zip([(611.3, 0.008), (1111.1, 0.015), (1555.5, -0.010)]).enumerate()
    {
        let (d, _) = run(&spec(820 + seed as u64, layout, vec![Effect::MeasurementStep { x_m: at, height_m: step }]));
        let case = format!("a {} mm step at {at} m on {layout:?}", step * 1e3);
        step_left_unexplained(&d, at, 1.0, &case);
    }
}

/// A smaller step beside a dropper, under 1.5 mm of noise: the mass that half fits it left nothing standing out
/// about it once fitted, and was claimed (on `line_record.py` records, a 6 mm step 0.1 m from a dropper as a
/// 23 kg mass, a 4 mm step as a 5.1 kg mass 1.3 m away). A mass must now fit better than a step of the heights
/// within 2 m of it does.
#[test]
fn a_step_of_a_few_millimetres_beside_a_dropper_is_not_read_as_a_mass() {
    for (seed, layout, dropper, (beside, step)) in [
        (830, LAYOUTS[0], 12, (0.1, 0.006)),
        (831, LAYOUTS[1], 30, (-0.6, -0.005)),
        (832, LAYOUTS[0], 25, (1.3, 0.004)),
        (833, LAYOUTS[2], 20, (0.3, -0.006)),
    ] {
        let clean = RecordSpec { noise_m: 1.5e-3, ..spec(seed, layout, Vec::new()) };
        let at = synth_record(&clean).unwrap().truth.droppers_m[dropper] + beside;
        let (d, _) =
            run(&RecordSpec { effects: vec![Effect::MeasurementStep { x_m: at, height_m: step }], ..clean.clone() });
        let case = format!("a {} mm step at {at:.1} m, {beside} m from a dropper, on {layout:?}", step * 1e3);
        step_left_unexplained(&d, at, 2.0, &case);
    }
}

#[test]
fn an_oscillation_whose_amplitude_drifts_is_claimed_as_steady_and_its_sideband_reported() {
    // Out of the catalogue too: the platform's oscillation modulated by 60 % over 700 m. The steady part is
    // claimed; what it leaves (a sideband 1/700 1/m away) is named as a line, not forced into anything.
    let effect = Effect::PlatformOscillation { wavelength_m: 13.3, amplitude_m: 0.0012, phase: 0.3, modulation: 0.6 };
    let (d, _) = run(&RecordSpec { seed: 91, length_m: 3000.0, effects: vec![effect], ..Default::default() });
    assert!(d.report.effects.iter().any(|f| f.kind == Kind::PlatformOscillation), "{}", d.report.summary());
    let line = d.report.unexplained.iter().find(|u| u.shape == "spectral_line" && u.level == Level::Geometry);
    let line = line.unwrap_or_else(|| panic!("no line reported\n{}", d.report.summary()));
    assert!((line.wavelength_m.unwrap() - 13.3).abs() < 0.6, "{line:?}");
}

#[test]
fn two_effects_at_once_are_both_found() {
    let (d, t) = run(&spec(
        900,
        LAYOUTS[1],
        vec![Effect::Tension { factor: 0.9, section: None }, Effect::MissingDropper { x_m: 700.0 }],
    ));
    let kinds: Vec<Kind> = d.report.effects.iter().map(|f| f.kind).collect();
    assert!(kinds.contains(&Kind::Tension) && kinds.contains(&Kind::MissingDropper), "{}", d.report.summary());
    let m = d.report.effects.iter().find(|f| f.kind == Kind::MissingDropper).unwrap();
    assert!((m.locations_m[0] - t.missing_droppers_m[0]).abs() < 0.5);
    let osc = Effect::PlatformOscillation { wavelength_m: 17.1, amplitude_m: 0.001, phase: 0.0, modulation: 0.0 };
    let (d, _) = run(&spec(901, LAYOUTS[2], vec![osc, Effect::SpanPeriodicPresag { mid_span_m: 0.015 }]));
    let kinds: Vec<Kind> = d.report.effects.iter().map(|f| f.kind).collect();
    assert!(
        kinds.contains(&Kind::PlatformOscillation) && kinds.contains(&Kind::SpanPeriodicPresag),
        "{}",
        d.report.summary()
    );
}

#[test]
fn bad_input_gets_a_clear_error_and_no_claim() {
    let design = declared(&RecordSpec::default());
    let settings = DiagnoseSettings { contact_force: false, ..Default::default() };
    // Too short for one span.
    let short: String = "chainage_m,height_mm\n".to_owned()
        + &(0..200).map(|i| format!("{},{}\n", i as f64 * 0.25, 5300.0)).collect::<String>();
    let record = import_text("short.csv", &short, &ImportSettings::default()).unwrap();
    let e = diagnose(&record, &design, &settings).unwrap_err();
    assert!(matches!(e, DiagnoseError::TooShort { .. }), "{e}");
    assert!(e.to_string().contains("49.8 m long"), "{e}");
    // A kilometre of smooth waves and 1 mm of white noise, with no held points in it.
    let mut state = 7u64;
    let mut noise = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let u = ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let v = ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    };
    let smooth: String = "chainage_m,height_mm\n".to_owned()
        + &(0..4000)
            .map(|i| {
                let x = i as f64 * 0.25;
                format!("{x},{:.2}\n", 5300.0 + 20.0 * (x / 90.0).sin() + noise())
            })
            .collect::<String>();
    let record = import_text("smooth.csv", &smooth, &ImportSettings::default()).unwrap();
    let e = diagnose(&record, &design, &settings).unwrap_err();
    assert!(matches!(e, DiagnoseError::NoPattern { .. }), "{e}");
    // A design that does not fit: its contact wire three times as taut as the line's.
    let made = synth_record(&spec(950, LAYOUTS[1], Vec::new())).unwrap();
    let record = import_text("line.csv", &made.text, &ImportSettings::default()).unwrap();
    let mut taut = design.clone();
    taut.contact_wire.tension *= 3.0;
    let e = diagnose(&record, &taut, &settings).unwrap_err();
    assert!(matches!(e, DiagnoseError::Design { .. }) && e.to_string().contains("times the declared"), "{e}");
}
