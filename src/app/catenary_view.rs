//! The Catenary view: a preset shape-found by TCUD in a worker, ideal or holding a random irregularity from the
//! fitted PSD (or the paper's Table 1) at its droppers and registrations; both wires drawn, every dropper's
//! lengths and force in a table.

use leptos::prelude::*;

use super::irregularity::{chosen, Source, SourceSelect};
use super::presets::{design_of, CatenarySelect};
use super::seed::NewSeedButton;
use super::zoom::{ChainageZoom, RangeInputs, ZoomCanvas};
use super::{export, plot, Shared};

use crate::jobs::{Job, JobOutput};
use crate::view_state::fields;
use crate::view_state::kept::ShapeRequest;

/// Shape-finds `request` in a worker; the session keeps the last shape until the new one arrives.
pub fn find_shape(shared: Shared, request: ShapeRequest) {
    let session = shared.session;
    let job = Job::Shape { design: Box::new(request.design.clone()), psd: request.psd.clone(), seed: request.seed };
    session.update(|s| s.begin_shape(request));
    let pick = |o| match o {
        JobOutput::Shape { profile } => Ok(*profile),
        other => Err(other),
    };
    super::run_job(shared, job, "a shape-finding job", pick, move |r| session.update(|s| s.finish_shape(r)));
}

#[component]
pub fn CatenaryView() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let session = shared.session;
    let canvas = NodeRef::<leptos::html::Canvas>::new();
    let zoom = ChainageZoom::new();
    // The inputs belong to the session: they stay when the view is left, and across reloads.
    let forms = shared.forms;
    let (preset, source) = (forms.catenary_preset, forms.catenary_source);
    let (seed, set_seed) = forms.catenary_seed.split();
    let (form_error, set_form_error) = signal(None::<String>);

    zoom.draw_with(shared.layout, canvas, move |c, w| {
        session.with(|s| s.shape.as_ref().map(|p| plot::draw_profile(c, p, w)))
    });
    let readout = move || {
        let x = zoom.hover.get()?;
        session.with(|s| {
            let p = s.shape.as_ref()?;
            let k = crate::view_state::plot_data::index_at(&p.x_m, x)?;
            let d = p.droppers.iter().min_by(|a, b| (a.x_m - x).abs().total_cmp(&(b.x_m - x).abs()))?;
            Some(format!(
                "x = {:.2} m: contact wire {:+.1} mm, messenger {:.3} m; nearest dropper (span {}, {}) at {:.2} m: {:.1} mm long unloaded, {:.1} N",
                p.x_m[k],
                (p.contact_z_m[k] - p.contact_wire_height_m) * 1e3,
                p.messenger_z_m[k],
                d.span,
                d.index,
                d.x_m,
                d.unstrained_length_m * 1e3,
                d.force_n
            ))
        })
    };

    let run = move |_| {
        let request = (|| -> Result<ShapeRequest, String> {
            let psd = chosen(shared, source, Source::Table1).psd(shared)?;
            let seed = fields::whole("seed", &seed.get_untracked()).map_err(|e| e.to_string())?;
            let design = design_of(shared, &preset.get_untracked())?;
            Ok(ShapeRequest { design, psd, seed })
        })();
        match request {
            Ok(request) => {
                set_form_error.set(None);
                find_shape(shared, request);
            }
            Err(e) => set_form_error.set(Some(e)),
        }
    };
    let csv = move |_| {
        session.with_untracked(|s| {
            if let Some(p) = s.shape.as_ref() {
                if let Err(e) =
                    export::download_text(&format!("{}-droppers.csv", p.catenary), "text/csv", &p.droppers_csv())
                {
                    web_sys::console::error_1(&e.into());
                }
            }
        })
    };
    let first_span = move |_| {
        session.with_untracked(|s| {
            if let Some(p) = s.shape.as_ref() {
                if let (Some(&a), Some(&b)) = (p.supports_m.first(), p.supports_m.get(2)) {
                    zoom.set(Some((a, b)));
                }
            }
        })
    };

    view! {
        <section class="view" data-testid="view-catenary">
            <h2>"Catenary"</h2>
            <div class="controls">
                <label>
                    "design "
                    <CatenarySelect testid="catenary-preset" value=preset />
                </label>
                <SourceSelect testid="catenary-source" value=source fallback=Source::Table1 />
                <label>"sample (seed) " <input type="text" size="10" data-testid="catenary-seed" prop:value=seed on:change=move |ev| set_seed.set(event_target_value(&ev)) /></label>
                <NewSeedButton testid="catenary-new-seed" value=forms.catenary_seed error=set_form_error />
                <button data-testid="catenary-run" on:click=run disabled=move || session.with(|s| s.shaping)>"Shape-find in a worker"</button>
            </div>
            <p class="hint">"TCUD: cable and truss elements, the contact wire held at nominal height minus pre-sag plus the irregularity at every dropper and registration; the same shape as "<code>"cwi shape --catenary NAME --psd song2020 --seed S"</code>"."</p>
            {move || form_error.get().or_else(|| session.with(|s| s.shape_error.clone())).map(|e| view! {
                <p class="error" role="alert" data-testid="catenary-error">{e}</p>
            })}
            {move || session.with(|s| s.shaping).then(|| view! { <p class="status" data-testid="catenary-status">"Shape-finding in a worker…"</p> })}
            {move || session.with(|s| s.shape.as_ref().map(|p| {
                let spans = p.supports_m.len().saturating_sub(1);
                view! {
                    <p data-testid="catenary-summary">
                        {format!(
                            "{}: {spans} spans, {:.0} m, {} droppers; converged in {} iterations (largest force residual {:.1e} N); anchor tensions: contact wire {:.0} N, messenger {:.0} N; {}.",
                            p.catenary, p.x_m.last().copied().unwrap_or(0.0), p.droppers.len(), p.iterations, p.residual_n,
                            p.contact_anchor_tension_n, p.messenger_anchor_tension_n,
                            p.sample_seed.map_or("the ideal catenary".to_owned(), |s| format!("irregularity: sample (seed) {s}"))
                        )}
                    </p>
                }
            }))}
            <div class="controls" class:hidden=move || session.with(|s| s.shape.is_none())>
                <RangeInputs zoom=zoom testid="catenary" />
                <button data-testid="catenary-whole" on:click=move |_| zoom.set(None)>"Whole section"</button>
                <button data-testid="catenary-spans" on:click=first_span>"First two spans"</button>
                <button data-testid="catenary-png" on:click=move |_| export::save_plot(canvas, "catenary.png")>"Plot as PNG"</button>
                <button data-testid="catenary-csv" on:click=csv>"Droppers as CSV"</button>
            </div>
            <p class="readout" data-testid="catenary-readout">{move || readout().unwrap_or_default()}</p>
            <ZoomCanvas
                zoom=zoom
                canvas=canvas
                testid="catenary-plot"
                width=1100
                height=420
                hidden=Signal::derive(move || session.with(|s| s.shape.is_none()))
            />
            {move || session.with(|s| s.shape.as_ref().map(|p| {
                let rows = p.droppers.iter().map(|d| view! {
                    <tr>
                        <td>{d.span}</td><td>{d.index}</td><td>{format!("{:.3}", d.x_m)}</td>
                        <td>{format!("{:+.1}", d.irregularity_m * 1e3)}</td>
                        <td>{format!("{:.1}", d.unstrained_length_m * 1e3)}</td>
                        <td>{format!("{:.1}", d.loaded_length_m * 1e3)}</td>
                        <td>{format!("{:.1}", d.force_n)}</td>
                    </tr>
                }).collect_view();
                view! {
                    <details class="droppers">
                        <summary>{format!("All {} droppers", p.droppers.len())}</summary>
                        <table data-testid="catenary-droppers">
                            <tr><th>"span"</th><th>"dropper"</th><th>"x (m)"</th><th>"irregularity (mm)"</th><th>"unstrained (mm)"</th><th>"loaded (mm)"</th><th>"force (N)"</th></tr>
                            {rows}
                        </table>
                    </details>
                }
            }))}
        </section>
    }
}
