//! The Residual view (the residual loop, `cwi diagnose`): the loaded record (or one dropped here) against the
//! line's declared design, diagnosed in a worker, then the contact force of the ideal catenary compared speed
//! by speed on the other workers. It shows the residual at its three levels, the effects found with their
//! bounds and places, what stays unexplained, the errors before and after; one button takes the corrected
//! model into Samples, Catenary, Dynamics and Campaign.

use leptos::prelude::*;
use wasm_bindgen::JsCast;
use wasm_bindgen_futures::{spawn_local, JsFuture};
use web_sys::{File, HtmlInputElement};

use super::data_view::ColumnPicker;
use super::drop_zone::DropZone;
use super::irregularity::Source;
use super::presets::{PresetSelect, MODEL_CHOICE};
use super::zoom::{ChainageZoom, RangeInputs, ZoomCanvas};
use super::{export, residual_plots, Shared};
use crate::catenary::{CatenaryDesign, PRESET_NAMES};
use crate::diagnose::effects::Found;
use crate::diagnose::layout::SupportEvidence;
use crate::diagnose::report::{Report, ResidualTrace};
use crate::diagnose::{DiagnoseSettings, Diagnosis};
use crate::dynamics::{Pantograph, PANTOGRAPH_PRESETS};
use crate::jobs::{Job, JobOutput};
use crate::view_state::fields;

/// The declared-design choice that stands for the design file read in this view.
pub const DESIGN_FILE: &str = "design-file";

/// The declared design chosen: a preset, or the design file read.
fn declared(shared: Shared, choice: &str) -> Result<CatenaryDesign, String> {
    if choice == DESIGN_FILE {
        return shared
            .session
            .with_untracked(|s| s.design_file.clone())
            .ok_or_else(|| "no design file read: choose one, or a preset".to_owned());
    }
    CatenaryDesign::preset(choice).map_err(|e| e.to_string())
}

/// Starts a diagnosis of the loaded record: the record in one worker, then each speed's comparison in a
/// worker of its own once the corrected model is known.
fn start(shared: Shared, design: CatenaryDesign, pantograph: Pantograph, speeds: Vec<f64>) -> Result<(), String> {
    let session = shared.session;
    let record =
        session.with_untracked(|s| s.record.clone()).ok_or("no record loaded: drop one here or in the Data view")?;
    let settings = DiagnoseSettings {
        pantograph: pantograph.clone(),
        speeds_kmh: speeds.clone(),
        contact_force: false,
        ..DiagnoseSettings::default()
    };
    settings.check().map_err(|e| e.to_string())?;
    let id = session.try_update(|s| s.begin_diagnosis(speeds.len())).unwrap_or_default();
    let job = Job::DiagnoseRecord {
        record: Box::new(record),
        design: Box::new(design.clone()),
        settings: Box::new(settings),
    };
    let pick = |o| match o {
        JobOutput::Diagnose { report, model, trace } => Ok(Diagnosis { report: *report, model: *model, trace: *trace }),
        other => Err(other),
    };
    super::run_job(shared, job, "a diagnosis", pick, move |result| {
        let corrected = result.as_ref().ok().map(|d| d.model.design.clone());
        session.update(|s| s.finish_diagnosis(id, result));
        let Some(corrected) = corrected else { return };
        for speed_kmh in speeds {
            let job = Job::DiagnoseForce {
                base: Box::new(design.clone()),
                corrected: Box::new(corrected.clone()),
                pantograph: Box::new(pantograph.clone()),
                speed_kmh,
            };
            let pick = |o| match o {
                JobOutput::DiagnoseForce { comparison } => Ok(comparison),
                other => Err(other),
            };
            super::run_job(shared, job, "a contact-force comparison", pick, move |r| {
                session.update(|s| s.add_force_comparison(id, speed_kmh, r))
            });
        }
    });
    Ok(())
}

/// Reads a design file (the presets' JSON) and makes it the declared design; a file that does not parse
/// keeps the previous choice and says why.
fn read_design(shared: Shared, file: File, choice: RwSignal<String>, error: WriteSignal<Option<String>>) {
    let name = file.name();
    spawn_local(async move {
        let text = JsFuture::from(file.text()).await.map(|t| t.as_string().unwrap_or_default());
        let design = text
            .map_err(|e| format!("{name}: the browser could not read the file: {e:?}"))
            .and_then(|text| CatenaryDesign::from_json(&name, &text).map_err(|e| format!("{name}: {e}")));
        match design {
            Ok(d) => {
                shared.session.update(|s| s.design_file = Some(d));
                choice.set(DESIGN_FILE.to_owned());
                error.set(None);
            }
            Err(e) => error.set(Some(e)),
        }
    });
}

#[component]
pub fn ResidualView() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let session = shared.session;
    let forms = shared.forms;
    let (catenary, pantograph, force) = (forms.residual_catenary, forms.residual_pantograph, forms.residual_force);
    let (speeds, set_speeds) = forms.residual_speeds.split();
    let (form_error, set_form_error) = signal(None::<String>);
    let (taken, set_taken) = signal(false);
    let zoom = ChainageZoom::new();
    let residual_canvas = NodeRef::<leptos::html::Canvas>::new();
    let folded_canvas = NodeRef::<leptos::html::Canvas>::new();
    let spectrum_canvas = NodeRef::<leptos::html::Canvas>::new();
    // Read with `get` (not only tracked), so that the memo is computed and has a source to be notified by.
    let revision = Memo::new(move |_| session.with(|s| s.diagnosis_revision));

    zoom.draw_with(shared.layout, residual_canvas, move |c, w| {
        let _ = revision.get();
        session
            .with_untracked(|s| s.diagnosis.as_ref().map(|d| residual_plots::draw_residual(c, &d.trace, &d.report, w)))
    });
    Effect::new(move |_| {
        shared.layout.track();
        let _ = revision.get();
        let (Some(f), Some(p)) = (folded_canvas.get(), spectrum_canvas.get()) else { return };
        session.with_untracked(|s| {
            let Some(d) = s.diagnosis.as_ref() else { return };
            for drawn in
                [residual_plots::draw_folded(&f, &d.report), residual_plots::draw_spectrum_error(&p, &d.report)]
            {
                if let Err(e) = drawn {
                    web_sys::console::error_1(&format!("plot: {e}").into());
                }
            }
        })
    });
    let readout = move || {
        let x = zoom.hover.get()?;
        session.with(|s| {
            let d = s.diagnosis.as_ref()?;
            let t = &d.trace;
            let i = crate::view_state::plot_data::nearest_sample(t.x0_m, t.dx_m, t.after_m.len(), x)?;
            let mm = |v: f64| if v.is_finite() { format!("{:+.2} mm", v * 1e3) } else { "none (not used)".to_owned() };
            let at = t.x0_m + i as f64 * t.dx_m;
            let effect = d
                .report
                .effects
                .iter()
                .find(|f| covers(&f.locations_m, at, 2.0))
                .map(|f| format!("; {}", f.kind.name()));
            Some(format!(
                "x = {at:.2} m: residual {} before, {} after{}",
                mm(t.before_m[i]),
                mm(t.after_m[i]),
                effect.unwrap_or_default()
            ))
        })
    };

    let run = move |_| {
        let plan = (|| -> Result<(CatenaryDesign, Pantograph, Vec<f64>), String> {
            let design = declared(shared, &catenary.get_untracked())?;
            let pantograph = Pantograph::preset(&pantograph.get_untracked()).map_err(|e| e.to_string())?;
            let speeds = if force.get_untracked() {
                fields::numbers("speeds", &speeds.get_untracked(), "a speed in km/h").map_err(|e| e.to_string())?
            } else {
                Vec::new()
            };
            Ok((design, pantograph, speeds))
        })();
        let started = plan.and_then(|(design, pantograph, speeds)| start(shared, design, pantograph, speeds));
        set_form_error.set(started.err());
        set_taken.set(false);
    };
    let take = move |_| {
        let has_psd = session.with_untracked(|s| s.diagnosis.as_ref().is_some_and(|d| d.model.psd.is_some()));
        if !session.try_update(|s| s.take_model()).unwrap_or(false) {
            return;
        }
        for choice in [forms.catenary_preset, forms.dynamics_catenary, forms.campaign_catenary] {
            choice.set(MODEL_CHOICE.to_owned());
        }
        if has_psd {
            for source in [forms.samples_source, forms.catenary_source, forms.dynamics_source, forms.campaign_source] {
                source.set(Some(Source::Model));
            }
        }
        set_taken.set(true);
    };
    let download = move |which: &'static str| {
        session.with_untracked(|s| {
            let Some(d) = s.diagnosis.as_ref() else { return };
            let (name, text) = match which {
                "model" => ("corrected-model.json", d.model.to_json()),
                _ => ("diagnosis.json", serde_json::to_string_pretty(&d.report).unwrap_or_default()),
            };
            if let Err(e) = export::download_text(name, "application/json", &text) {
                web_sys::console::error_1(&e.into());
            }
        })
    };
    let on_pick_design = move |ev: leptos::ev::Event| {
        let input: HtmlInputElement = ev.target().expect("change has a target").unchecked_into();
        if let Some(file) = input.files().and_then(|f| f.get(0)) {
            read_design(shared, file, catenary, set_form_error);
        }
        input.set_value("");
    };
    let design_label = move || session.with(|s| s.design_file.as_ref().map(|d| format!("design file: {}", d.name)));
    let running = move || session.with(|s| s.diagnosing.is_some());

    view! {
        <section class="view" data-testid="view-residual">
            <h2>"Residual loop"</h2>
            <DropZone
                testid="residual-dropzone"
                input_testid="residual-file-input"
                label="Drop zone for a record to diagnose (Enter opens the file picker)"
                picker="or choose a record "
                compact=true
            >
                <p data-testid="residual-record">
                    {move || session.with(|s| match s.record.as_ref() {
                        Some(r) => format!("Record: {} ({:.0} m every {} m). Drop another here to diagnose it instead.", r.report.file, r.length_m(), r.dx_m),
                        None => "No record loaded: drop a contact-wire height file here (or load one in the Data view).".to_owned(),
                    })}
                </p>
            </DropZone>
            {move || session.with(|s| s.loading.clone()).map(|f| view! { <p class="status">{format!("Reading {f} in a worker…")}</p> })}
            {move || session.with(|s| s.error.clone()).map(|e| view! { <p class="error" role="alert" data-testid="residual-import-error">{e}</p> })}
            {move || session.with(|s| s.question.clone()).map(|q| view! { <ColumnPicker question=q /> })}
            <div class="controls">
                <label>
                    "declared design "
                    <select data-testid="residual-catenary" on:change=move |ev| catenary.set(event_target_value(&ev)) prop:value=move || catenary.get()>
                        {PRESET_NAMES.iter().map(|&n| view! { <option value=n selected=move || catenary.get() == n>{n}</option> }).collect_view()}
                        {move || design_label().map(|label| view! { <option value=DESIGN_FILE selected=move || catenary.get() == DESIGN_FILE>{label}</option> })}
                    </select>
                </label>
                <label class="picker">"or a design file (JSON, the presets' format) " <input type="file" accept=".json,application/json" data-testid="residual-design-input" on:change=on_pick_design /></label>
            </div>
            <div class="controls">
                <label>
                    <input type="checkbox" data-testid="residual-force" prop:checked=move || force.get() on:change=move |ev| force.set(event_target_checked(&ev)) />
                    " compare the ideal catenary's contact force, declared against corrected"
                </label>
                <label>" with " <PresetSelect testid="residual-pantograph" names=&PANTOGRAPH_PRESETS value=pantograph /></label>
                <label>" at (km/h) " <input type="text" size="10" data-testid="residual-speeds" prop:value=speeds on:change=move |ev| set_speeds.set(event_target_value(&ev)) /></label>
                <button data-testid="residual-run" on:click=run disabled=running>"Diagnose in a worker"</button>
            </div>
            <p class="hint">"The layout (span, dropper pattern, supports) is found in the record; the declared design gives the wires. Effects are claimed only on evidence (t statistics, predicting spans not fitted on); what no effect in the catalogue explains is named unexplained, with its signature. The same engine as "<code>"cwi diagnose"</code>"."</p>
            {move || form_error.get().or_else(|| session.with(|s| s.diagnosis_error.clone())).map(|e| view! {
                <p class="error" role="alert" data-testid="residual-error">{e}</p>
            })}
            {move || session.with(|s| s.diagnosing).map(|p| {
                let text = if !p.record_done {
                    "Diagnosing the record in a worker: layout, effects, dropper points, spectrum…".to_owned()
                } else {
                    format!("Record diagnosed; contact force compared at {} of {} speeds…", p.speeds_done, p.speeds)
                };
                let (value, max) = (if p.record_done { 1 + p.speeds_done } else { 0 }, 1 + p.speeds);
                view! {
                    <div class="progress">
                        <progress data-testid="residual-progress" max=max value=value></progress>
                        <span data-testid="residual-status">{text}</span>
                    </div>
                }
            })}
            {move || {
                let _ = revision.get();
                session.with_untracked(|s| s.diagnosis.as_ref().map(|d| report_view(&d.report, &d.trace)))
            }}
            {move || session.with(|s| s.diagnosis.as_ref().map(|d| force_table(&d.report)))}
            <div class="controls" class:hidden=move || session.with(|s| s.diagnosis.is_none())>
                <button data-testid="residual-take" on:click=take>"Use the corrected model in Samples, Catenary, Dynamics and Campaign"</button>
                <button data-testid="residual-model-json" on:click=move |_| download("model")>"Corrected model as JSON"</button>
                <button data-testid="residual-report-json" on:click=move |_| download("report")>"Report as JSON"</button>
            </div>
            {move || taken.get().then(|| view! {
                <p class="status" data-testid="residual-taken">{move || super::presets::model_label(shared).map(|l| format!(
                    "Taken: the {l} is now the catenary of the Catenary, Dynamics and Campaign views and, with its PSD, the irregularity of those and the Samples view."
                ))}</p>
            })}
            <div class="controls" class:hidden=move || session.with(|s| s.diagnosis.is_none())>
                <RangeInputs zoom=zoom testid="residual" />
                <button data-testid="residual-whole" on:click=move |_| zoom.set(None)>"Whole record"</button>
                <button data-testid="residual-png" on:click=move |_| export::save_plot(residual_canvas, "residual.png")>"Plot as PNG"</button>
                <span class="readout" data-testid="residual-readout">{move || readout().unwrap_or_default()}</span>
            </div>
            <ZoomCanvas
                zoom=zoom
                canvas=residual_canvas
                testid="residual-plot"
                width=1100
                height=340
                hidden=Signal::derive(move || session.with(|s| s.diagnosis.is_none()))
            />
            <canvas node_ref=folded_canvas width="1100" height="300" data-testid="residual-folded" class:hidden=move || session.with(|s| s.diagnosis.is_none())></canvas>
            <canvas node_ref=spectrum_canvas width="1100" height="300" data-testid="residual-spectrum" class:hidden=move || session.with(|s| s.diagnosis.is_none())></canvas>
        </section>
    }
}

/// Whether `locations` (a point, or the ends of stretches) take in `x` (m), a point counting `width` either
/// side.
fn covers(locations: &[f64], x: f64, width: f64) -> bool {
    match locations {
        [] => false,
        [p] => (x - p).abs() <= width,
        many => many.chunks(2).any(|c| x >= c[0] && x <= *c.last().expect("not empty")),
    }
}

fn places(locations: &[f64]) -> String {
    match locations {
        [] => "the whole record".to_owned(),
        [x] => format!("{x:.1} m"),
        many => many.chunks(2).map(|c| format!("{:.1}-{:.1} m", c[0], c[c.len() - 1])).collect::<Vec<_>>().join(", "),
    }
}

fn number(v: f64) -> String {
    if !v.is_finite() {
        "-".to_owned()
    } else if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    }
}

fn effect_row(f: &Found) -> impl IntoView {
    // As `cwi diagnose` prints them: the place and the holding force are in the other columns and the report.
    let params = f
        .params
        .iter()
        .filter(|p| p.name != "chainage" && p.name != "holding_force")
        .map(|p| format!("{} {} [{}, {}] {}", p.name, number(p.value), number(p.lo), number(p.hi), p.unit))
        .collect::<Vec<_>>()
        .join("; ");
    view! {
        <tr data-testid="residual-effect">
            <td>{f.kind.name()}</td>
            <td>{format!("{:?}", f.level)}</td>
            <td>{params}</td>
            <td>{places(&f.locations_m)}</td>
            <td>{format!("{:.2} → {:.2}", f.local_error_before_mm, f.local_error_after_mm)}</td>
            <td class="evidence">{f.evidence.clone()}</td>
        </tr>
    }
}

fn report_view(r: &Report, trace: &ResidualTrace) -> impl IntoView {
    let l = &r.layout;
    let evidence = match l.support_evidence {
        SupportEvidence::Marks => "from the support marks",
        SupportEvidence::Pattern => "from the dropper pattern",
        SupportEvidence::Ambiguous => "ambiguous: every gap alike",
    };
    let summary = format!(
        "{}: {:.0} m against {}; noise {:.2} mm, {} spike(s), {} overlap(s). Layout: span {:.2} m, {} droppers a span ({:.2} m apart), {} supports ({evidence}){}; {} points held.",
        r.file,
        r.length_m,
        r.catenary,
        r.noise_mm,
        r.spikes,
        r.overlaps_m.len(),
        l.span_m,
        l.droppers_per_span,
        l.dropper_interval_m,
        l.supports,
        if l.points_not_held_m.is_empty() {
            String::new()
        } else {
            format!("; not held at {}", l.points_not_held_m.iter().map(|x| format!("{x:.1} m")).collect::<Vec<_>>().join(", "))
        } + &l.odd_spans_note(),
        trace.held_m.len()
    ) + &r.unmeasured_note().map_or(String::new(), |note| format!(" Gaps: {note}."))
        + &r.left_out_note().map_or(String::new(), |note| format!(" Left out: {note}."));
    let levels = [("geometry", &r.geometry), ("dropper points", &r.dropper_points), ("spectrum", &r.spectrum)];
    let level_rows = levels
        .into_iter()
        .map(|(name, e)| {
            view! {
                <tr data-testid="residual-level">
                    <td>{name}</td>
                    <td>{e.measure.clone()}</td>
                    <td>{number(e.before)}</td>
                    <td>{number(e.after)}</td>
                    <td>{e.unit.clone()}</td>
                </tr>
            }
        })
        .collect_view();
    let effects = if r.effects.is_empty() {
        view! { <p data-testid="residual-no-effects">"No effect claimed: the declared design explains the record within its noise, or nothing in the catalogue does (see below)."</p> }.into_any()
    } else {
        view! {
            <table class="criteria" data-testid="residual-effects">
                <tr><th>"effect"</th><th>"level"</th><th>"parameters [95 % bounds]"</th><th>"where"</th><th>"local error (mm)"</th><th>"evidence"</th></tr>
                {r.effects.iter().map(effect_row).collect_view()}
            </table>
        }
        .into_any()
    };
    let unexplained = if r.unexplained.is_empty() {
        view! { <p data-testid="residual-unexplained-none">"Nothing left unexplained above the noise."</p> }.into_any()
    } else {
        view! {
            <ul class="notes" data-testid="residual-unexplained">
                {r.unexplained.iter().map(|u| view! {
                    <li>{format!(
                        "{:?}, {}: {}{}{} {}",
                        u.level,
                        places(&u.locations_m),
                        u.shape,
                        if u.peak_mm.is_finite() { format!(", peak {:+.2} mm", u.peak_mm) } else { String::new() },
                        u.wavelength_m.map_or(String::new(), |w| format!(", wavelength {w:.2} m")),
                        u.note
                    )}</li>
                }).collect_view()}
            </ul>
        }
        .into_any()
    };
    view! {
        <p data-testid="residual-summary">{summary}</p>
        <table class="criteria" data-testid="residual-errors">
            <tr><th>"level"</th><th>"error"</th><th>"before"</th><th>"after"</th><th>""</th></tr>
            {level_rows}
        </table>
        <p data-testid="residual-primary">{format!(
            "Primary level {:?}: {} mm before, {} mm after.",
            r.primary_level, number(r.rms_before_mm), number(r.rms_after_mm)
        )}</p>
        <h3>"Effects found"</h3>
        {effects}
        <h3>"Unexplained"</h3>
        {unexplained}
    }
}

fn force_table(r: &Report) -> impl IntoView {
    (!r.contact_force.is_empty()).then(|| {
        let rows = r
            .contact_force
            .iter()
            .map(|c| {
                let cell = |f: fn(&crate::diagnose::report::ForceFigures) -> f64| match (&c.base, &c.corrected) {
                    (Some(b), Some(a)) => format!("{:.1} → {:.1}", f(b), f(a)),
                    _ => "-".to_owned(),
                };
                view! {
                    <tr data-testid="residual-force-row">
                        <td>{format!("{:.0}", c.speed_kmh)}</td>
                        <td>{cell(|f| f.sigma_n)}</td>
                        <td>{cell(|f| f.fmax_n)}</td>
                        <td>{cell(|f| f.fsmax_n)}</td>
                        <td>{cell(|f| f.fsmin_n)}</td>
                        <td>{c.note.clone().unwrap_or_default()}</td>
                    </tr>
                }
            })
            .collect_view();
        view! {
            <h3>"Contact force of the ideal catenary, declared design → corrected model"</h3>
            <table class="criteria" data-testid="residual-force">
                <tr><th>"speed (km/h)"</th><th>"sigma (N)"</th><th>"Fmax (N)"</th><th>"Fsmax (N)"</th><th>"Fsmin (N)"</th><th>""</th></tr>
                {rows}
            </table>
        }
    })
}
