//! TCUD shape-finding against closed forms and an independent classical dropper-length calculation.

use cwi_lab::catenary::design::GRAVITY;
use cwi_lab::catenary::{self, CatenaryDesign, Irregularity, Layout, Shape, TcudError, TcudSettings, PRESET_NAMES};
use cwi_lab::signal::powerlaw::PowerLawPsd;
use cwi_lab::signal::synth::{history, SynthSettings};

fn ideal(design: &CatenaryDesign) -> Shape {
    let layout = Layout::new(design);
    catenary::solve(design, &Irregularity::none(&layout), &TcudSettings::default()).unwrap()
}

/// A sample irregularity from the paper's Table 1 PSD, read off at the layout's points.
fn song2020_sample(design: &CatenaryDesign, seed: u64) -> Irregularity {
    let layout = Layout::new(design);
    let psd = PowerLawPsd::song2020();
    let settings = SynthSettings { length_m: design.length() + 100.0, seed, ..SynthSettings::default() };
    let h = history(|f| psd.at(f), &settings, 0).unwrap();
    Irregularity::from_history(&layout, &h, settings.dx_m, 50.0).unwrap()
}

/// The symmetric elastic catenary between level supports `span` apart with tension `t0` at the supports,
/// from its closed form (Irvine): `span = (2 H / w) asinh(V / H) + H l0 / EA` with `V = w l0 / 2`,
/// `H^2 + V^2 = t0^2`; midspan sag `(t0 - H) / w + w l0^2 / (8 EA)`. Returns (l0, H, V, sag).
fn elastic_catenary(span: f64, t0: f64, w: f64, ea: f64) -> (f64, f64, f64, f64) {
    let chord = |l0: f64| {
        let v = w * l0 / 2.0;
        let h = (t0 * t0 - v * v).sqrt();
        2.0 * h / w * (v / h).asinh() + h * l0 / ea - span
    };
    // Bisection: chord(l0) is increasing in l0 over the physical range and changes sign inside it.
    let (mut lo, mut hi) = (0.5 * span, 1.5 * span);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if chord(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let l0 = 0.5 * (lo + hi);
    let v = w * l0 / 2.0;
    let h = (t0 * t0 - v * v).sqrt();
    (l0, h, v, (t0 - h) / w + w * l0 * l0 / (8.0 * ea))
}

#[test]
fn a_single_cable_reproduces_the_analytic_elastic_catenary() {
    // One 50 m span without droppers: each wire hangs on its own between its anchors, meshed into 200
    // elements. Every element is exact, so the mesh must land on the closed form to rounding; 1e-9 relative
    // leaves room for the 1e-7 N force tolerance of the solve over a 20 kN tension.
    let mut d = CatenaryDesign::preset("china350").unwrap();
    d.spans = vec![50.0];
    d.droppers.clear();
    d.steady_arm.mass = 0.0;
    let s = ideal(&d);
    let mid = s.layout.x.iter().position(|&x| x == 25.0).unwrap();
    for (what, wire, z, elements, reaction_z, reaction_x) in [
        (
            "contact",
            d.contact_wire,
            &s.contact_z,
            &s.contact,
            s.reactions[0].contact_vertical,
            s.reactions[0].contact_horizontal,
        ),
        (
            "messenger",
            d.messenger,
            &s.messenger_z,
            &s.messenger,
            s.reactions[0].messenger_vertical,
            s.reactions[0].messenger_horizontal,
        ),
    ] {
        let (l0, h, v, sag) = elastic_catenary(50.0, wire.tension, wire.weight_per_length(), wire.ea);
        let close = |ours: f64, theirs: f64, q: &str| {
            assert!((ours - theirs).abs() <= 1e-9 * theirs.abs(), "{what} {q}: {ours} vs {theirs}");
        };
        close(z[0] - z[mid], sag, "midspan sag");
        close(elements.iter().map(|e| e.unstrained_length).sum(), l0, "unstrained length");
        close(reaction_z, v, "vertical reaction");
        close(-reaction_x, h, "horizontal reaction");
        close(elements[0].tension_left, wire.tension, "anchor tension");
    }
}

#[test]
fn the_ideal_contact_wire_lies_on_its_pre_sag_and_sags_by_its_own_weight_between_droppers() {
    for name in PRESET_NAMES {
        let d = CatenaryDesign::preset(name).unwrap();
        let s = ideal(&d);
        assert!(s.info.residual_n < 1e-6, "{name}: residual {}", s.info.residual_n);
        assert!(s.info.iterations <= 8, "{name}: {} iterations", s.info.iterations);
        for site in &s.layout.droppers {
            let z = s.contact_z[site.station];
            let target = d.contact_wire_height - d.presag_at(site.index);
            assert!((z - target).abs() < 1e-12, "{name}: dropper at {} m is at {z}, target {target}", site.x);
        }
        for &k in &s.layout.supports {
            assert!((s.contact_z[k] - d.contact_wire_height).abs() < 1e-12);
        }
        // Between two neighbouring fixed points the wire is a catenary under its own weight; its sag below the
        // chord is the parabola `w' (x - a)(b - x) / (2 H)` to within (w L / H)^2 of itself (< 1e-4 here), with
        // w' the weight per stretched length `w / (1 + H / EA)` (stretching by 0.1 % spreads the same weight
        // over more wire). 1e-7 m is then a sharp check: the parabola's own error is under 1e-4 of a 4 mm sag.
        let h = s.contact[0].horizontal();
        let w = d.contact_wire.weight_per_length() / (1.0 + h / d.contact_wire.ea);
        let mut fixed: Vec<usize> =
            s.layout.droppers.iter().map(|d| d.station).chain(s.layout.supports.clone()).collect();
        fixed.sort();
        for pair in fixed.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let (xa, xb) = (s.layout.x[a], s.layout.x[b]);
            for k in a + 1..b {
                let x = s.layout.x[k];
                let chord = s.contact_z[a] + (x - xa) / (xb - xa) * (s.contact_z[b] - s.contact_z[a]);
                let parabola = w * (x - xa) * (xb - x) / (2.0 * h);
                let sag = chord - s.contact_z[k];
                assert!((sag - parabola).abs() < 1e-7, "{name}: sag at {x} m is {sag}, parabola {parabola}");
            }
        }
    }
}

/// Everything that hangs on the supports, N.
fn total_weight(d: &CatenaryDesign, s: &Shape) -> f64 {
    let cables: f64 = s.contact.iter().map(|e| e.unstrained_length).sum::<f64>() * d.contact_wire.weight_per_length()
        + s.messenger.iter().map(|e| e.unstrained_length).sum::<f64>() * d.messenger.weight_per_length();
    let droppers: f64 =
        s.droppers.iter().map(|x| x.unstrained_length * d.dropper.mass_per_length * GRAVITY).sum::<f64>()
            + s.droppers.len() as f64 * (d.dropper.clamp_mass_contact + d.dropper.clamp_mass_messenger) * GRAVITY;
    cables + droppers + s.layout.supports.len() as f64 * d.steady_arm.mass * GRAVITY
}

#[test]
fn vertical_reactions_carry_the_whole_weight() {
    for name in PRESET_NAMES {
        let d = CatenaryDesign::preset(name).unwrap();
        for s in [ideal(&d), catenary::solve(&d, &song2020_sample(&d, 3), &TcudSettings::default()).unwrap()] {
            let reactions: f64 = s.reactions.iter().map(|r| r.messenger_vertical + r.contact_vertical).sum();
            // Each of the ~10 000 free force balances is within 1e-7 N; their sum is within 1e-3 N.
            let weight = total_weight(&d, &s);
            assert!((reactions - weight).abs() < 1e-3, "{name}: reactions {reactions} N, weight {weight} N");
            for r in &s.reactions[1..s.reactions.len() - 1] {
                assert!(r.messenger_horizontal.abs() < 1e-6 && r.contact_horizontal.abs() < 1e-6);
            }
        }
    }
}

/// The classical dropper-length calculation, independent of the finite elements: the contact wire between its
/// target points as parabolic segments at horizontal tension `T_cw` gives each dropper's force by vertical
/// balance; the messenger of each span is a string at `T_mw` under its own weight and those point loads,
/// `z = z_support - M(x) / T_mw` with `M` the simply supported moment. Horizontal and anchor tension differ by
/// `V^2 / 2T` (a few N of 20 kN), which moves the messenger by a few tenths of a millimetre. Half of each
/// dropper's weight hangs on each wire; its length comes from a first pass without it.
fn classical_dropper_lengths(d: &CatenaryDesign, layout: &Layout, irr: &Irregularity) -> Vec<f64> {
    let first = classical_pass(d, layout, irr, &vec![0.0; layout.droppers.len()]);
    classical_pass(d, layout, irr, &first)
}

fn classical_pass(d: &CatenaryDesign, layout: &Layout, irr: &Irregularity, dropper_lengths: &[f64]) -> Vec<f64> {
    let wc = d.contact_wire.weight_per_length();
    let wm = d.messenger.weight_per_length();
    let (hc, hm) = (d.contact_wire.tension, d.messenger.tension);
    let mut lengths = Vec::new();
    let per_span = d.droppers.len();
    let mut start = 0.0;
    for (span, &l) in d.spans.iter().enumerate() {
        // Points of this span: support, droppers, support, with contact-wire target heights.
        let mut xs = vec![0.0];
        let mut zs = vec![d.contact_wire_height + irr.supports[span]];
        for j in 0..per_span {
            let site = layout.droppers[span * per_span + j];
            xs.push(site.x - start);
            zs.push(d.contact_wire_height - d.presag_at(j) + irr.droppers[span * per_span + j]);
        }
        xs.push(l);
        zs.push(d.contact_wire_height + irr.supports[span + 1]);
        let half_dropper =
            |i: usize| 0.5 * d.dropper.mass_per_length * GRAVITY * dropper_lengths[span * per_span + i - 1];
        let forces: Vec<f64> = (1..=per_span)
            .map(|i| {
                let left = (zs[i] - zs[i - 1]) / (xs[i] - xs[i - 1]);
                let right = (zs[i + 1] - zs[i]) / (xs[i + 1] - xs[i]);
                wc * (xs[i + 1] - xs[i - 1]) / 2.0
                    + hc * (left - right)
                    + d.dropper.clamp_mass_contact * GRAVITY
                    + half_dropper(i)
            })
            .collect();
        // Point loads on the messenger: the dropper force, the dropper's other half and the messenger clamp.
        let loads: Vec<f64> = forces
            .iter()
            .enumerate()
            .map(|(i, f)| f + half_dropper(i + 1) + d.dropper.clamp_mass_messenger * GRAVITY)
            .collect();
        let moment = |x: f64| {
            let own = wm * x * (l - x) / 2.0;
            let points: f64 = loads
                .iter()
                .zip(&xs[1..=per_span])
                .map(|(p, &a)| if x <= a { p * x * (l - a) / l } else { p * a * (l - x) / l })
                .sum();
            own + points
        };
        let top = d.contact_wire_height + d.encumbrance;
        for i in 1..=per_span {
            lengths.push(top - moment(xs[i]) / hm - zs[i]);
        }
        start += l;
    }
    lengths
}

#[test]
fn dropper_lengths_agree_with_the_classical_calculation_within_a_millimetre() {
    for name in PRESET_NAMES {
        let d = CatenaryDesign::preset(name).unwrap();
        let layout = Layout::new(&d);
        for irr in [Irregularity::none(&layout), song2020_sample(&d, 11)] {
            let s = catenary::solve(&d, &irr, &TcudSettings::default()).unwrap();
            let classical = classical_dropper_lengths(&d, &layout, &irr);
            let worst = s
                .droppers
                .iter()
                .zip(&classical)
                .map(|(ours, theirs)| (ours.loaded_length - theirs).abs())
                .fold(0.0, f64::max);
            eprintln!("{name}: largest dropper-length difference {:.3} mm", worst * 1e3);
            assert!(worst < 1e-3, "{name}: {worst} m");
        }
    }
}

#[test]
fn an_irregular_catenary_holds_every_target_and_converges_quickly() {
    let d = CatenaryDesign::preset("china350").unwrap();
    for seed in 0..5 {
        let irr = song2020_sample(&d, seed);
        let s = catenary::solve(&d, &irr, &TcudSettings::default()).unwrap();
        assert!(s.info.residual_n < 1e-6 && s.info.iterations <= 8, "seed {seed}: {:?}", s.info);
        for (site, &cwi) in s.layout.droppers.iter().zip(&irr.droppers) {
            assert!((s.contact_z[site.station] - d.contact_wire_height - cwi).abs() < 1e-5 * 1e-3);
        }
        assert!(s.droppers.iter().all(|x| x.force > 0.0));
    }
}

#[test]
fn a_target_no_dropper_can_hold_is_refused_and_named() {
    let d = CatenaryDesign::preset("china350").unwrap();
    let layout = Layout::new(&d);
    // Lift the third dropper of span 5 by 0.1 m: the contact wire then rises 0.1 m over 8.25 m on both sides,
    // and its neighbours would have to push it down with about T 0.1 / 8.25 = 360 N, far beyond the 110 N of
    // weight they carry.
    let mut irr = Irregularity::none(&layout);
    irr.droppers[4 * 6 + 2] = 0.1;
    match catenary::solve(&d, &irr, &TcudSettings::default()) {
        Err(TcudError::DropperInCompression { span, index, force, .. }) => {
            assert_eq!(span, 4);
            assert!(index == 1 || index == 3, "a neighbour of the lifted dropper: {index}");
            assert!(force < 0.0);
        }
        other => panic!("expected a dropper in compression, got {other:?}"),
    }
    // The contact wire lifted above its messenger everywhere.
    let mut irr = Irregularity::none(&layout);
    irr.droppers.iter_mut().for_each(|z| *z = 2.0);
    irr.supports.iter_mut().for_each(|z| *z = 2.0);
    let e = catenary::solve(&d, &irr, &TcudSettings::default()).unwrap_err();
    assert!(matches!(e, TcudError::DropperTooShort { .. }), "{e}");
    assert!(e.to_string().contains("dropper 0 of span 0"), "{e}");
    // Wrong counts and values are named too.
    let mut irr = Irregularity::none(&layout);
    irr.droppers.pop();
    assert!(matches!(catenary::solve(&d, &irr, &TcudSettings::default()), Err(TcudError::IrregularityCount { .. })));
    let mut irr = Irregularity::none(&layout);
    irr.supports[2] = f64::NAN;
    assert!(catenary::solve(&d, &irr, &TcudSettings::default()).unwrap_err().to_string().contains("support 2"));
}

/// The EN 50318 catenary with an 18 m stitch wire at every intermediate support (Re 250-like values: 2.8 kN,
/// 35 mm^2 bronze at 0.31 kg/m); its first and last dropper of each span (5 m from the support) hang from it.
fn stitched() -> CatenaryDesign {
    let mut d = CatenaryDesign::preset("en50318").unwrap();
    d.stitch = Some(catenary::Stitch {
        length: 18.0,
        wire: catenary::Wire { mass_per_length: 0.31, ea: 3.9e6, ei: 0.0, tension: 2800.0 },
    });
    d
}

#[test]
fn a_stitched_catenary_hangs_its_end_droppers_from_a_stitch_wire_that_is_a_string_under_their_loads() {
    let d = stitched();
    let layout = Layout::new(&d);
    assert_eq!(layout.stitches.len(), d.spans.len() - 1);
    for irr in [Irregularity::none(&layout), song2020_sample(&d, 5)] {
        let s = catenary::solve(&d, &irr, &TcudSettings::default()).unwrap();
        assert!(s.info.residual_n < 1e-6 && s.info.iterations <= 8, "{:?}", s.info);
        for (site, &cwi) in s.layout.droppers.iter().zip(&irr.droppers) {
            assert!((s.contact_z[site.station] - d.contact_wire_height - cwi).abs() < 1e-9);
        }
        let on_stitch = s.droppers.iter().filter(|x| x.stitch.is_some()).count();
        assert_eq!(on_stitch, 2 * (d.spans.len() - 1), "the 5 m droppers either side of each inner support");
        let stitch_weight: f64 =
            s.stitches.iter().flat_map(|st| &st.elements).map(|e| e.unstrained_length).sum::<f64>() * 0.31 * GRAVITY;
        let reactions: f64 = s.reactions.iter().map(|r| r.messenger_vertical + r.contact_vertical).sum();
        let weight = total_weight(&d, &s) + stitch_weight;
        assert!((reactions - weight).abs() < 1e-3, "reactions {reactions} N, weight {weight} N");
        // Each stitch wire against string theory: between its clamps (heights from the solve) at horizontal
        // tension H (its first element's), under its own weight and the forces of the droppers it carries,
        // z(x) = chord(x) - M(x) / H with M the simply supported moment. Parabolic segments against catenaries
        // and stretched against unstrained weight differ by far less than 0.05 mm here.
        let mut worst: f64 = 0.0;
        for (i, st) in s.stitches.iter().enumerate() {
            let x = |k: usize| s.layout.x[st.first_station + k];
            let n = st.z.len() - 1;
            let (x0, span) = (x(0), x(n) - x(0));
            let h = st.elements[0].horizontal();
            let w = 0.31 * GRAVITY / (1.0 + h / 3.9e6);
            let loads: Vec<(f64, f64)> = s
                .droppers
                .iter()
                .filter(|dr| dr.stitch == Some(i))
                .map(|dr| (dr.site.x - x0, dr.force + 0.5 * d.dropper.mass_per_length * GRAVITY * dr.unstrained_length))
                .collect();
            for k in 0..=n {
                let u = x(k) - x0;
                let moment: f64 = w * u * (span - u) / 2.0
                    + loads
                        .iter()
                        .map(|&(a, p)| if u <= a { p * u * (span - a) / span } else { p * a * (span - u) / span })
                        .sum::<f64>();
                let string = st.z[0] + u / span * (st.z[n] - st.z[0]) - moment / h;
                worst = worst.max((st.z[k] - string).abs());
                assert!((st.z[k] - string).abs() < 5e-5, "stitch {i} at {} m: {} vs {string}", x(k), st.z[k]);
            }
        }
        eprintln!("stitch wires against string theory: largest difference {:.4} mm", worst * 1e3);
    }
}

/// The residual loop predicts the contact wire between its held points with the closed form of a string
/// (`diagnose::wire`): TCUD's elastic catenary must agree with it, with a missing dropper (the wire free across
/// two intervals) and a clamped mass (a point load) among an irregular catenary's points.
#[test]
fn between_its_held_points_the_contact_wire_is_the_string_of_the_residual_loop() {
    use cwi_lab::catenary::{DropperRef, PointMass};
    use cwi_lab::diagnose::wire::{heights, Held, Load};
    let mut d = CatenaryDesign::preset("china350").unwrap();
    d.missing_droppers = vec![DropperRef { span: 6, dropper: 3 }];
    d.point_masses = vec![PointMass { x: 325.3, mass: 8.0, what: "section insulator".into() }];
    d.validate().unwrap();
    let layout = Layout::new(&d);
    assert_eq!(layout.droppers.len(), 12 * 6 - 1, "the missing dropper is left out");
    let irr = song2020_sample(&d, 4);
    let shape = catenary::solve(&d, &irr, &TcudSettings::default()).unwrap();
    let mut held: Vec<Held> = layout.supports.iter().map(|&k| Held { x: layout.x[k], z: shape.contact_z[k] }).collect();
    held.extend(layout.droppers.iter().map(|s| Held { x: s.x, z: shape.contact_z[s.station] }));
    held.sort_by(|a, b| a.x.total_cmp(&b.x));
    let h = shape.contact.iter().map(|e| e.horizontal()).sum::<f64>() / shape.contact.len() as f64;
    let loads = [Load { x: 325.3, force: 8.0 * GRAVITY }];
    let closed = heights(&held, d.contact_wire.weight_per_length(), h, &loads, &layout.x);
    let worst = closed.iter().zip(&shape.contact_z).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!("TCUD against the string: {:.4} mm at most", worst * 1e3);
    assert!(worst < 2e-4, "TCUD and the string differ by {:.3} mm at most", worst * 1e3);
    // Across the missing dropper's two intervals the wire sags about four times one interval's sag.
    let k = layout.x.iter().position(|&x| (x - (250.0 + 20.875)).abs() < 1e-9).unwrap();
    let chord = 0.5 * (shape.contact_z[k - 33] + shape.contact_z[k + 33]);
    let sag = chord - shape.contact_z[k];
    let expected = d.contact_wire.weight_per_length() * 16.5f64.powi(2) / (8.0 * h);
    assert!((sag - expected).abs() < 0.002, "sag {:.1} mm, string {:.1} mm", sag * 1e3, expected * 1e3);
}
