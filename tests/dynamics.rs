//! Dynamics validation: the EN 50318:2002 reference case against its ranges, closed forms (a moving force on a
//! taut string, a single-DOF oscillator's decay, the energy balance of the undamped catenary) and convergence in
//! time step and element size.

use cwi_lab::catenary::{self, CatenaryDesign, Irregularity, Layout, Rayleigh, TcudSettings};
use cwi_lab::dynamics::newmark::{DenseNewmark, Newmark};
use cwi_lab::dynamics::{
    self, model, validation, CatenaryModel, DynamicsSettings, Load, MassKind, ModelParts, Pantograph, Stepper, WireLine,
};

fn en50318() -> (CatenaryDesign, Pantograph) {
    (CatenaryDesign::preset("en50318").unwrap(), Pantograph::preset("en50318").unwrap())
}

fn run(speed_kmh: f64, settings: &DynamicsSettings) -> dynamics::SimulationResult {
    let (design, pantograph) = en50318();
    dynamics::simulate_design(&design, None, &pantograph, speed_kmh / 3.6, settings).unwrap()
}

#[test]
fn the_en50318_reference_case_lands_in_all_eight_ranges_at_250_and_300_kmh() {
    let settings = DynamicsSettings::default();
    let results = validation::en50318(&settings).unwrap();
    let mut failures = Vec::new();
    for (kmh, _, checks) in &results {
        for c in checks {
            println!("{kmh} km/h {:>16} {:9.2} {} in [{}, {}]", c.name, c.value, c.unit, c.min, c.max);
            if !c.ok() {
                failures.push(format!("{kmh} km/h {}: {:.2} not in [{}, {}]", c.name, c.value, c.min, c.max));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Relative change of sigma when one setting is refined, at both speeds.
fn sigma_change(coarse: &DynamicsSettings, fine: &DynamicsSettings) -> Vec<f64> {
    [250.0, 300.0]
        .iter()
        .map(|&kmh| {
            let (a, b) = (run(kmh, coarse).stats.std, run(kmh, fine).stats.std);
            println!("{kmh} km/h: sigma {a:.3} -> {b:.3} N");
            ((a - b) / b).abs()
        })
        .collect()
}

#[test]
fn halving_the_default_time_step_changes_sigma_by_under_one_percent() {
    let d = DynamicsSettings::default();
    let changes = sigma_change(&d, &DynamicsSettings { dt: d.dt / 2.0, ..d });
    assert!(changes.iter().all(|&c| c < 0.01), "{changes:?}");
}

#[test]
fn halving_the_default_element_length_changes_sigma_by_under_one_percent() {
    let d = DynamicsSettings::default();
    let h = d.element_length.unwrap();
    let changes = sigma_change(&d, &DynamicsSettings { element_length: Some(h / 2.0), ..d });
    assert!(changes.iter().all(|&c| c < 0.01), "{changes:?}");
}

/// A single span of taut string (no bending, no messenger) in the model's own terms.
fn string_model(length: f64, h: f64, tension: f64, mass_per_length: f64) -> CatenaryModel {
    let elements = (length / h).round() as usize;
    let x: Vec<f64> = (0..=elements).map(|i| length * i as f64 / elements as f64).collect();
    let stations = x.len();
    let line = |t: f64, m: f64| WireLine { ei: 0.0, tension: vec![t; elements], mass: vec![m * h; elements] };
    let mut fixed = vec![model::cw_w(0), model::cw_w(stations - 1)];
    for k in 0..stations {
        fixed.extend([model::mw_w(k), model::mw_w(k) + 1]);
    }
    CatenaryModel::from_parts(ModelParts {
        x,
        contact: line(tension, mass_per_length),
        messenger: line(0.0, 0.0),
        droppers: vec![],
        masses: vec![],
        springs: vec![],
        fixed,
        damping: Rayleigh { alpha: 0.0, beta: 0.0 },
        contact_z: vec![0.0; stations],
        contact_sag: vec![0.0; elements],
        supports: vec![0, stations - 1],
        mass_kind: MassKind::Consistent,
    })
    .unwrap()
}

/// Modal solution of a force F moving at v over a string fixed at both ends, from rest:
/// `w = sum_n 2F / (m L) / (w_n^2 - W_n^2) (sin W_n t - W_n / w_n sin w_n t) sin(n pi x / L)`.
struct TautString {
    length: f64,
    tension: f64,
    m: f64,
}

fn string_analytic(s: &TautString, x: f64, t: f64, force: f64, v: f64, modes: usize) -> f64 {
    let TautString { length, tension, m } = *s;
    let c = (tension / m).sqrt();
    let pi = std::f64::consts::PI;
    (1..=modes)
        .map(|n| {
            let kn = n as f64 * pi / length;
            let (w, big_w) = (kn * c, kn * v);
            2.0 * force / (m * length) / (w * w - big_w * big_w)
                * ((big_w * t).sin() - big_w / w * (w * t).sin())
                * (kn * x).sin()
        })
        .sum()
}

#[test]
fn a_moving_constant_force_on_a_taut_string_follows_the_modal_solution() {
    let (length, tension, m, force): (f64, f64, f64, f64) = (60.0, 20_000.0, 1.35, 100.0);
    let c = (tension / m).sqrt();
    let v = 0.5 * c;
    let h = 0.25;
    let model = string_model(length, h, tension, m);
    let string = TautString { length, tension, m };
    let dt = 2e-4;
    let mut stepper = Stepper::new(&model, Load::ConstantForce(force), v, 0.0, dt).unwrap();
    let mid = (model.x.len() - 1) / 2;
    let peak_static = force * length / (4.0 * tension);
    let mut worst: f64 = 0.0;
    while stepper.position() + v * dt < length {
        stepper.step().unwrap();
        let exact = string_analytic(&string, model.x[mid], stepper.time(), force, v, 4000);
        worst = worst.max((stepper.displacement()[model::cw_w(mid)] - exact).abs());
    }
    // Error budget: the mesh cannot carry modes above n ~ L / h = 240, whose static share at midspan is about
    // 2 F L / (pi^2 T) sum_{n > N} 1 / n^2 ~ 8 / (pi^2 N) = 0.34 % of F L / (4 T); the truncated analytic series
    // (4000 modes) is 50 times closer; Newmark's phase error (w dt)^2 / 12 is below 1e-4 for the modes that
    // carry the response. Allow 1 % of the static midspan deflection.
    println!("string: worst midspan error {:.3e} m of {peak_static:.3e} m", worst);
    assert!(worst < 0.01 * peak_static, "{worst:e} vs {peak_static:e}");
}

#[test]
fn a_single_dof_oscillator_decays_as_the_trapezoidal_map_and_the_analytic_solution_say() {
    let (m, k, c) = (7.2, 4200.0, 10.0);
    let dt = 1e-3;
    let mut s = DenseNewmark::new(vec![m], vec![c], &[k], 1, Newmark::average_acceleration(dt)).unwrap();
    let y0 = 0.01;
    s.y[0] = y0;
    s.a[0] = -k * y0 / m;
    let w = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = w * (1.0 - zeta * zeta).sqrt();
    // Eigenvalues s = -zeta w +- i wd; the average-acceleration rule maps each to z = (1 + s dt/2) / (1 - s dt/2).
    let (sr, si) = (-zeta * w, wd);
    let (nr, ni) = (1.0 + sr * dt / 2.0, si * dt / 2.0);
    let (dr, di) = (1.0 - sr * dt / 2.0, -si * dt / 2.0);
    let den = dr * dr + di * di;
    let (zr, zi) = ((nr * dr + ni * di) / den, (ni * dr - nr * di) / den);
    let (modulus, angle) = ((zr * zr + zi * zi).sqrt(), zi.atan2(zr));
    // y_n = Re(C z^n) with C fixed by y0 and v0 = 0: C = y0 (1 + i sr / si).
    let (cr, ci) = (y0, y0 * sr / si);
    let mut worst_discrete: f64 = 0.0;
    let mut worst_analytic: f64 = 0.0;
    let steps = 3000;
    for n in 1..=steps {
        let _ = s.predict();
        s.finish(&[0.0]);
        let t = n as f64 * dt;
        let (r, a) = (modulus.powi(n), angle * n as f64);
        let discrete = r * (cr * a.cos() - ci * a.sin());
        let analytic = y0 * (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
        worst_discrete = worst_discrete.max((s.y[0] - discrete).abs());
        worst_analytic = worst_analytic.max((s.y[0] - analytic).abs());
    }
    // The rule is exactly the trapezoidal map: rounding only.
    assert!(worst_discrete < 1e-12, "{worst_discrete:e}");
    // Against the analytic decay the only error is the rule's period elongation: the numerical frequency is
    // (2 / dt) atan(w dt / 2), a phase lag growing to (w - that) t_end; amplitude is kept exactly.
    let lag = (w - 2.0 / dt * (w * dt / 2.0).atan()) * steps as f64 * dt;
    println!("sdof: worst {worst_analytic:.3e} m, phase bound {:.3e} m", y0 * lag);
    assert!(worst_analytic <= 1.05 * y0 * lag + 1e-12, "{worst_analytic:e} vs {:e}", y0 * lag);
}

#[test]
fn the_undamped_catenary_gains_exactly_the_work_of_the_contact_and_dropper_forces() {
    let (mut design, _) = en50318();
    design.damping = Rayleigh { alpha: 0.0, beta: 0.0 };
    design.element_length = 1.0;
    let shape = catenary::solve(&design, &Irregularity::none(&Layout::new(&design)), &TcudSettings::default()).unwrap();
    let model = CatenaryModel::new(&design, &shape, MassKind::Consistent).unwrap();
    // 150 N up: more than the droppers' preload near it, so droppers go slack and come back.
    let mut stepper = Stepper::new(&model, Load::ConstantForce(150.0), 300.0 / 3.6, 100.0, 1e-3).unwrap();
    let applied = |s: &Stepper| -> Vec<(usize, f64)> {
        let mut f: Vec<(usize, f64)> =
            s.point().dofs().iter().zip(&s.point().shape).map(|(&i, n)| (i, n * s.contact_force())).collect();
        for &(d, r) in s.corrections() {
            let k = model.droppers[d].station;
            f.push((model::cw_w(k), r));
            f.push((model::mw_w(k), -r));
        }
        f
    };
    let mut previous_force: Vec<(usize, f64)> = Vec::new();
    let mut previous_u = stepper.displacement().to_vec();
    let mut work = 0.0;
    let mut slack_seen = 0;
    let mut scale: f64 = 0.0;
    for _ in 0..1500 {
        stepper.step().unwrap();
        let force = applied(&stepper);
        let u = stepper.displacement();
        // Trapezoidal work of the step: (u' - u) . (f + f') / 2.
        for &(i, f) in previous_force.iter().chain(&force) {
            work += 0.5 * f * (u[i] - previous_u[i]);
            scale += 0.5 * (f * (u[i] - previous_u[i])).abs();
        }
        slack_seen = slack_seen.max(stepper.slack_count());
        previous_u.copy_from_slice(u);
        previous_force = force;
    }
    let energy = stepper.energy();
    println!("energy {energy:.6e} J, work {work:.6e} J, up to {slack_seen} slack droppers");
    assert!(slack_seen >= 1, "the check should include slack droppers");
    // Average acceleration conserves `v'Mv/2 + u'Ku/2 - work` exactly for a linear system: rounding only.
    assert!((energy - work).abs() <= 1e-9 * scale, "{energy:e} vs {work:e}");
}

#[test]
fn a_slack_dropper_neither_pulls_nor_damps() {
    // With Rayleigh damping `beta K` a dropper's element force is its spring and its damper,
    // `preload + k delta + beta k delta'`; on a slack dropper the correction must cancel both, at the end of
    // every step (to rounding), or a slack dropper would still damp the wires.
    let (mut design, _) = en50318();
    design.element_length = 1.0;
    let shape = catenary::solve(&design, &Irregularity::none(&Layout::new(&design)), &TcudSettings::default()).unwrap();
    let model = CatenaryModel::new(&design, &shape, MassKind::Consistent).unwrap();
    let Rayleigh { beta, .. } = model.damping;
    assert!(beta > 0.0);
    let mut stepper = Stepper::new(&model, Load::ConstantForce(150.0), 300.0 / 3.6, 100.0, 1e-3).unwrap();
    let (mut checked, mut damper_share) = (0, 0.0_f64);
    for _ in 0..1500 {
        stepper.step().unwrap();
        let (u, v) = (stepper.displacement(), stepper.velocity());
        for &(d, r) in stepper.corrections() {
            let link = model.droppers[d];
            let (m, c) = (model::mw_w(link.station), model::cw_w(link.station));
            let spring = link.preload + link.stiffness * (u[m] - u[c]);
            let damper = beta * link.stiffness * (v[m] - v[c]);
            let residual = spring + damper + r;
            assert!(residual.abs() <= 1e-6 * (link.preload.abs() + r.abs()), "dropper {d}: {residual:e} N left");
            damper_share = damper_share.max(damper.abs());
            checked += 1;
        }
    }
    println!("{checked} slack-dropper steps, damper share up to {damper_share:.3} N");
    assert!(checked > 10, "the check should include slack droppers");
    // The damper's share is not negligible: leaving it in would be a visible force.
    assert!(damper_share > 0.1, "{damper_share}");
}

#[test]
fn cwi_validate_en50318_json_gives_value_min_max_for_every_quantity_at_each_speed() {
    let out =
        std::process::Command::new(env!("CARGO_BIN_EXE_cwi")).args(["validate", "en50318", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["pass"], true);
    for speed in ["250", "300"] {
        let q = v["speeds"][speed].as_object().unwrap();
        assert_eq!(q.len(), 8, "{speed}: {q:?}");
        for (name, c) in q {
            let (value, min, max) =
                (c["value"].as_f64().unwrap(), c["min"].as_f64().unwrap(), c["max"].as_f64().unwrap());
            assert!(value >= min && value <= max, "{speed} {name}: {value} not in [{min}, {max}]");
        }
    }
}

#[test]
fn the_local_contact_column_equals_the_full_solve_on_the_real_effective_matrix() {
    let (mut design, _) = en50318();
    design.element_length = 1.0;
    let shape = catenary::solve(&design, &Irregularity::none(&Layout::new(&design)), &TcudSettings::default()).unwrap();
    let model = CatenaryModel::new(&design, &shape, MassKind::Consistent).unwrap();
    for dt in [1e-3, 5e-3] {
        let nm = Newmark::average_acceleration(dt);
        let Rayleigh { alpha, beta } = model.damping;
        let keff = model
            .stiffness
            .scaled_plus_diagonal(1.0 + nm.a1 * beta, &vec![0.0; model.unknowns()])
            .plus_scaled(nm.a0 + nm.a1 * alpha, &model.mass);
        let factor = keff.factor().unwrap();
        let point = model.contact_point(301.3);
        let (first, run) = point.load_run();
        let mut scratch = Vec::new();
        let local = factor.solve_local(first, &run, 1e-17, &mut scratch);
        let mut rhs = vec![0.0; model.unknowns()];
        rhs[first..first + run.len()].copy_from_slice(&run);
        let full = factor.solve(&rhs);
        let peak = full.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = full.iter().enumerate().map(|(i, v)| (local.at(i) - v).abs()).fold(0.0, f64::max);
        println!(
            "dt {dt}: local column {} of {} entries, worst {:.1e} of peak {peak:.1e}",
            local.values.len(),
            full.len(),
            worst
        );
        // Truncated below 1e-17 of the peak: what is left is rounding.
        assert!(worst <= 1e-13 * peak, "{worst:e}");
        // The point of the local solve: it touches a small part of the line (about 55 of 641 stations at 1 ms).
        assert!(local.values.len() < full.len() / 4);
    }
}

#[test]
fn without_slack_droppers_the_reference_case_leaves_its_sigma_range_at_300_kmh() {
    // The nonlinearity the paper names: as two-sided springs the droppers hold the contact wire down where it
    // should rise, and sigma leaves the 32-40 N range (the throw-away prototype: 42-57 N).
    let linear = run(300.0, &DynamicsSettings { slack_droppers: false, ..DynamicsSettings::default() });
    let slack = run(300.0, &DynamicsSettings::default());
    println!(
        "300 km/h: sigma {:.2} N with slack droppers ({} slack at most), {:.2} N with linear ones",
        slack.stats.std, slack.info.max_slack_droppers, linear.stats.std
    );
    assert!(slack.info.max_slack_droppers >= 3, "{}", slack.info.max_slack_droppers);
    assert_eq!(linear.info.max_slack_droppers, 0);
    assert!(linear.stats.std > 40.0, "{}", linear.stats.std);
}

#[test]
fn a_stitched_catenary_is_refused_rather_than_simulated_without_its_stitch_wires() {
    let mut design = cwi_lab::catenary::CatenaryDesign::preset("en50318").unwrap();
    design.stitch = Some(cwi_lab::catenary::Stitch {
        length: 18.0,
        wire: cwi_lab::catenary::Wire { mass_per_length: 0.31, ea: 3.9e6, ei: 0.0, tension: 2800.0 },
    });
    let layout = cwi_lab::catenary::Layout::new(&design);
    let shape = cwi_lab::catenary::solve(
        &design,
        &cwi_lab::catenary::Irregularity::none(&layout),
        &cwi_lab::catenary::TcudSettings::default(),
    )
    .unwrap();
    let e =
        cwi_lab::dynamics::model::CatenaryModel::new(&design, &shape, cwi_lab::dynamics::model::MassKind::Consistent)
            .map(|_| ())
            .unwrap_err();
    assert!(e.to_string().contains("stitch wires"), "{e}");
}

#[test]
fn the_fitted_china350_song2020_preset_gives_the_papers_ideal_sigma_at_300_and_370_kmh() {
    // The preset's tensions were fitted (scripts/sensitivity.py --fit) to two anchors of the paper on the ideal
    // catenary with DSA380 and the EN 50367 target force over the campaign window: sigma 31.13 N at 300 km/h,
    // and at 370 km/h (350 - Fm) / 3 = 49.1 N, where half the samples' Fsmax pass 350 N (the paper: 51 %). The
    // fit reached 3 % on both; 5 % keeps the preset honest without pinning rounding.
    let design = CatenaryDesign::preset("china350-song2020").unwrap();
    let pantograph = Pantograph::preset("dsa380").unwrap();
    let settings = DynamicsSettings {
        uplift: dynamics::Uplift::En50367Target,
        analysis: cwi_lab::campaign::CAMPAIGN_ANALYSIS,
        ..DynamicsSettings::default()
    };
    for (speed_kmh, paper) in [(300.0, 31.13), (370.0, (350.0 - (0.00097 * 370.0 * 370.0 + 70.0)) / 3.0)] {
        let r = dynamics::simulate_design(&design, None, &pantograph, speed_kmh / 3.6, &settings).unwrap();
        println!("{speed_kmh} km/h: sigma {:.2} N against the paper's {paper:.2} N", r.stats.std);
        assert!((r.stats.std - paper).abs() < 0.05 * paper, "{speed_kmh} km/h: {} N against {paper} N", r.stats.std);
    }
}

/// An irregular sample runs about its own static state with its ideal catenary's matrices
/// (`CatenaryModel::with_dynamics_of`), so that one factorisation serves a campaign's samples. Against each
/// sample's own matrices: on benchmark2015, whose droppers' stiffness (EA / l) and mass follow their lengths, the
/// statistics move by under 0.05 % of sigma, far inside the samples' spread (about 10 % of sigma).
#[test]
fn the_ideal_catenarys_matrices_give_a_samples_statistics_to_within_rounding_of_the_model() {
    let design = CatenaryDesign::preset("benchmark2015").unwrap();
    let pantograph = Pantograph::preset("benchmark2015").unwrap();
    let settings = DynamicsSettings { uplift: dynamics::Uplift::En50367Target, ..DynamicsSettings::default() };
    let meshed = dynamics::meshed(&design, &settings);
    let ideal = dynamics::ideal_model(&meshed, &settings).unwrap();
    let psd = cwi_lab::signal::powerlaw::PowerLawPsd::song2020();
    let v = 300.0 / 3.6;
    for seed in 0..3 {
        let heights = Irregularity::sampled(&Layout::new(&design), design.length(), &psd, seed).unwrap();
        let shape = catenary::solve(&meshed, &heights, &TcudSettings::default()).unwrap();
        let own = CatenaryModel::new(&meshed, &shape, settings.mass).unwrap();
        let shared = own.clone().with_dynamics_of(&ideal).unwrap();
        assert!(shared.same_dynamics(&ideal) && !own.same_dynamics(&ideal));
        let a = dynamics::simulate(&meshed, &own, &pantograph, v, &settings).unwrap().stats;
        let b = dynamics::simulate(&meshed, &shared, &pantograph, v, &settings).unwrap().stats;
        let through = dynamics::simulate_design(&design, Some(&heights), &pantograph, v, &settings).unwrap().stats;
        assert_eq!(through, b, "simulate_design runs a sample with the ideal catenary's matrices");
        println!("seed {seed}: sigma {:.5} / {:.5} N, max {:.4} / {:.4} N", a.std, b.std, a.max, b.max);
        assert!((a.std - b.std).abs() < 5e-4 * a.std, "seed {seed}: sigma {} against {}", b.std, a.std);
        assert!((a.max - b.max).abs() < 1e-3 * a.max && (a.mean - b.mean).abs() < 1e-4 * a.mean);
    }
}

/// Ahead of the waves the line is at rest: the passes stop at the front, which moves at the wires' wave speed
/// (not the implicit scheme's infinite one), and nothing beyond it moves.
#[test]
fn the_line_ahead_of_the_wave_front_stays_at_rest_and_the_front_moves_at_the_wave_speed() {
    let (design, pantograph) = en50318();
    let mut meshed = design.clone();
    meshed.element_length = 1.0;
    let shape = catenary::solve(&meshed, &Irregularity::none(&Layout::new(&meshed)), &TcudSettings::default()).unwrap();
    let model = CatenaryModel::new(&meshed, &shape, MassKind::Consistent).unwrap();
    let load = Load::Pantograph { pantograph: &pantograph, uplift: 120.0, contact_stiffness: 50_000.0 };
    let v = 300.0 / 3.6;
    let mut lanes = dynamics::Lanes::new([&model], load, v, model.x[0], 1e-3).unwrap();
    let c = design.wave_speed();
    let mut seen = Vec::new();
    for step in 1..=2500 {
        lanes.step();
        let front = lanes.fronts()[0];
        let reached = model.x[(front / model::DOFS_PER_STATION).min(model.x.len() - 1)];
        if step % 250 == 0 && front < model.unknowns() {
            let t = lanes.time();
            println!("t {t:.2} s: front at {reached:.1} m, c t = {:.1} m", c * t);
            seen.push((t, reached));
            assert!((front..model.unknowns()).all(|i| lanes.displacement(0, i) == 0.0));
        }
    }
    // The start's impulse sends sub-element bending precursors ahead (at a rounding-level amplitude, but above
    // the cut); after them the front keeps the tension waves' pace.
    assert!(seen.len() >= 6, "{seen:?}");
    let (a, b) = (seen[3], seen[seen.len() - 1]);
    let pace = (b.1 - a.1) / (b.0 - a.0);
    assert!(pace > 0.7 * c && pace < 1.3 * c, "front pace {pace:.0} m/s, c = {c:.0} m/s: {seen:?}");
    assert!(seen.iter().all(|&(t, x)| x > c * t && x < c * t + 120.0), "{seen:?}");
}
