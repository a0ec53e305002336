//! The Samples view: random-phase histories from the fitted PSD (or the paper's Table 1), generated in a worker,
//! the first one drawn, and their mean Welch PSD against the target (the paper's Fig. 9).

use leptos::prelude::*;

use super::irregularity::{chosen, Source, SourceSelect};
use super::seed::NewSeedButton;
use super::zoom::{ChainageZoom, RangeInputs, ZoomCanvas};
use super::{export, plot, Shared};
use crate::jobs::{Job, JobOutput};
use crate::signal::synth::SynthSettings;
use crate::view_state::fields;
use crate::view_state::samples::SampleRequest;

/// Generates `request`'s sample set in a worker; the session keeps the last set until the new one arrives.
pub fn generate(shared: Shared, request: SampleRequest) {
    let session = shared.session;
    session.update(|s| s.begin_samples());
    let pick = |o| match o {
        JobOutput::Samples { set } => Ok(*set),
        other => Err(other),
    };
    let job = Job::Samples { request: Box::new(request) };
    super::run_job(shared, job, "a sample job", pick, move |r| session.update(|s| s.finish_samples(r)));
}

#[component]
pub fn SamplesView() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let session = shared.session;
    let history_canvas = NodeRef::<leptos::html::Canvas>::new();
    let psd_canvas = NodeRef::<leptos::html::Canvas>::new();
    // The inputs belong to the session: they stay when the view is left, and across reloads.
    let forms = shared.forms;
    let source = forms.samples_source;
    let (count, set_count) = forms.samples_count.split();
    let (length, set_length) = forms.samples_length.split();
    let (seed, set_seed) = forms.samples_seed.split();
    let (form_error, set_form_error) = signal(None::<String>);

    let zoom = ChainageZoom::new();
    let (psd_axis, set_psd_axis) = signal(None::<plot::LogAxis>);
    let (psd_hover, set_psd_hover) = signal(None::<f64>);

    zoom.draw_with(shared.layout, history_canvas, move |c, w| {
        session.with(|s| s.samples.as_ref().map(|set| plot::draw_history(c, &set.first, set.request.settings.dx_m, w)))
    });
    Effect::new(move |_| {
        shared.layout.track();
        session.with(|s| {
            if let (Some(set), Some(p)) = (s.samples.as_ref(), psd_canvas.get()) {
                match plot::draw_sample_psd(&p, set) {
                    Ok(a) => set_psd_axis.set(Some(a)),
                    Err(e) => web_sys::console::error_1(&format!("plot: {e}").into()),
                }
            }
        })
    });
    let history_readout = move || {
        let x = zoom.hover.get()?;
        session.with(|s| {
            let set = s.samples.as_ref()?;
            let dx = set.request.settings.dx_m;
            let i = crate::view_state::plot_data::nearest_sample(0.0, dx, set.first.len(), x)?;
            Some(format!("x = {:.2} m, CWI = {:.2} mm", i as f64 * dx, set.first[i] * 1e3))
        })
    };
    let psd_readout = move || {
        let f = psd_hover.get()?;
        session.with(|s| {
            let set = s.samples.as_ref()?;
            let k = crate::view_state::plot_data::index_at(&set.mean_welch.f, f)?;
            let fk = set.mean_welch.f[k];
            Some(format!(
                "f = {fk:.4} 1/m (wavelength {:.2} m): mean of the samples {:.3e}, target {:.3e} m^2/(1/m)",
                1.0 / fk,
                set.mean_welch.psd[k],
                set.target[k]
            ))
        })
    };
    let psd_move = move |ev: leptos::ev::MouseEvent| {
        let (Some(c), Some(a)) = (psd_canvas.get_untracked(), psd_axis.get_untracked()) else { return };
        let x_px = ev.offset_x() as f64 * c.width() as f64 / c.client_width().max(1) as f64;
        let inside = (a.px.0 as f64..=a.px.1 as f64).contains(&x_px);
        set_psd_hover.set(inside.then(|| a.frequency(x_px)));
    };

    let generate = move |_| {
        let request = (|| -> Result<SampleRequest, String> {
            let psd = chosen(shared, source, Source::Table1)
                .psd(shared)?
                .ok_or("choose a PSD to sample: the fit, the corrected model or Table 1")?;
            let count = fields::count("samples", &count.get_untracked()).map_err(|e| e.to_string())?;
            let seed = fields::whole("seed", &seed.get_untracked()).map_err(|e| e.to_string())?;
            let length_m =
                fields::number("length", &length.get_untracked(), "a length in m").map_err(|e| e.to_string())?;
            let settings = SynthSettings { length_m, seed, ..SynthSettings::default() };
            let request = SampleRequest { psd, settings, count };
            request.check().map_err(|e| e.to_string())?;
            Ok(request)
        })();
        let request = match request {
            Ok(r) => r,
            Err(e) => return set_form_error.set(Some(e)),
        };
        set_form_error.set(None);
        generate(shared, request);
    };
    let csv = move |_| {
        session.with_untracked(|s| {
            if let Some(set) = s.samples.as_ref() {
                if let Err(e) = export::download_text("sample_0.csv", "text/csv", &set.first_csv()) {
                    web_sys::console::error_1(&e.into());
                }
            }
        })
    };

    view! {
        <section class="view" data-testid="view-samples">
            <h2>"Samples"</h2>
            <div class="controls">
                <SourceSelect testid="samples-source" value=source fallback=Source::Table1 ideal=false label="PSD " />
                <label>"samples " <input type="text" size="5" data-testid="samples-count" prop:value=count on:change=move |ev| set_count.set(event_target_value(&ev)) /></label>
                <label>"length (m) " <input type="text" size="6" data-testid="samples-length" prop:value=length on:change=move |ev| set_length.set(event_target_value(&ev)) /></label>
                <label>"seed " <input type="text" size="10" data-testid="samples-seed" prop:value=seed on:change=move |ev| set_seed.set(event_target_value(&ev)) /></label>
                <NewSeedButton testid="samples-new-seed" value=forms.samples_seed error=set_form_error />
                <button data-testid="samples-run" on:click=generate disabled=move || session.with(|s| s.sampling)>"Generate in a worker"</button>
                <button data-testid="samples-export" on:click=csv disabled=move || session.with(|s| s.samples.is_none())>"Sample 0 as CSV"</button>
                <button data-testid="samples-png" disabled=move || session.with(|s| s.samples.is_none()) on:click=move |_| export::save_plot(psd_canvas, "samples-psd.png")>"PSD plot as PNG"</button>
            </div>
            <p class="hint">"Sample i of seed s is the same history here, in cwi generate and on every worker; 0.25 m sampling, wavelengths 0.5 m to 2 km."</p>
            {move || form_error.get().or_else(|| session.with(|s| s.samples_error.clone())).map(|e| view! {
                <p class="error" role="alert" data-testid="samples-error">{e}</p>
            })}
            {move || session.with(|s| s.sampling).then(|| view! { <p class="status" data-testid="samples-status">"Generating in a worker…"</p> })}
            {move || session.with(|s| s.samples.as_ref().map(|set| {
                let mean = set.rms_m.iter().sum::<f64>() / set.rms_m.len() as f64;
                view! {
                    <p data-testid="samples-summary">
                        {format!(
                            "{} histories of {} m (seed {}): RMS {:.2} mm each on average; the PSD gives {:.2} mm.",
                            set.rms_m.len(), set.request.settings.length_m, set.request.settings.seed, mean * 1e3, set.expected_rms_m * 1e3
                        )}
                    </p>
                }
            }))}
            <div class="controls" class:hidden=move || session.with(|s| s.samples.is_none())>
                <RangeInputs zoom=zoom testid="samples" />
                <button data-testid="samples-whole" on:click=move |_| zoom.set(None)>"Whole history"</button>
                <span class="readout" data-testid="samples-history-readout">{move || history_readout().unwrap_or_default()}</span>
            </div>
            <ZoomCanvas
                zoom=zoom
                canvas=history_canvas
                testid="samples-history"
                width=1100
                height=300
                hidden=Signal::derive(move || session.with(|s| s.samples.is_none()))
            />
            <p class="readout" data-testid="samples-psd-readout">{move || psd_readout().unwrap_or_default()}</p>
            <canvas
                node_ref=psd_canvas
                width="1100"
                height="420"
                data-testid="samples-psd"
                class:hidden=move || session.with(|s| s.samples.is_none())
                on:mousemove=psd_move
                on:mouseleave=move |_| set_psd_hover.set(None)
            ></canvas>
        </section>
    }
}
