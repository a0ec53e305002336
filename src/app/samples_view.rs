//! The Samples view: random-phase histories from the fitted PSD (or the paper's Table 1), generated in a worker,
//! the first one drawn, and their mean Welch PSD against the target (the paper's Fig. 9).

use leptos::prelude::*;

use super::{export, plot, Shared};
use crate::jobs::{Job, JobOutput};
use crate::sampling::SampleRequest;
use crate::signal::powerlaw::PowerLawPsd;
use crate::signal::synth::SynthSettings;

#[component]
pub fn SamplesView() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let session = shared.session;
    let history_canvas = NodeRef::<leptos::html::Canvas>::new();
    let psd_canvas = NodeRef::<leptos::html::Canvas>::new();
    let has_fit = move || session.with(|s| s.fit.is_some());
    let (source, set_source) = signal(if has_fit() { "fit" } else { "song2020" }.to_owned());
    let (count, set_count) = signal("20".to_owned());
    let (length, set_length) = signal("2000".to_owned());
    let (seed, set_seed) = signal("0".to_owned());
    let (form_error, set_form_error) = signal(None::<String>);

    Effect::new(move |_| {
        session.with(|s| {
            if let (Some(set), Some(h), Some(p)) = (s.samples.as_ref(), history_canvas.get(), psd_canvas.get()) {
                let drawn = plot::draw_history(&h, &set.first, set.request.settings.dx_m)
                    .and_then(|_| plot::draw_sample_psd(&p, set));
                if let Err(e) = drawn {
                    web_sys::console::error_1(&format!("plot: {e}").into());
                }
            }
        })
    });

    let generate = move |_| {
        let number = |what: &str, text: String| -> Result<f64, String> {
            text.trim().parse::<f64>().map_err(|_| format!("{what}: '{text}' is not a number"))
        };
        let request = (|| -> Result<SampleRequest, String> {
            let psd = if source.get_untracked() == "fit" {
                session
                    .with_untracked(|s| s.fit.as_ref().map(|f| f.power_law()))
                    .ok_or("no fitted PSD yet: fit one in the PSD view, or choose Table 1")?
            } else {
                PowerLawPsd::song2020()
            };
            let count = number("samples", count.get_untracked())?;
            if count.fract() != 0.0 || !(1.0..=10_000.0).contains(&count) {
                return Err(format!("samples: {count} is not a whole number from 1 to 10 000"));
            }
            let seed = number("seed", seed.get_untracked())?;
            if seed.fract() != 0.0 || seed < 0.0 {
                return Err(format!("seed: {seed} is not a whole number of 0 or more"));
            }
            let settings = SynthSettings {
                length_m: number("length", length.get_untracked())?,
                seed: seed as u64,
                ..SynthSettings::default()
            };
            Ok(SampleRequest { psd, settings, count: count as usize })
        })();
        let request = match request {
            Ok(r) => r,
            Err(e) => return set_form_error.set(Some(e)),
        };
        set_form_error.set(None);
        session.update(|s| s.begin_samples());
        let pick = |o| match o {
            JobOutput::Samples { set } => Ok(*set),
            other => Err(other),
        };
        let job = Job::Samples { request: Box::new(request) };
        super::run_job(shared, job, "a sample job", pick, move |r| session.update(|s| s.finish_samples(r)));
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
                <label>
                    "PSD "
                    <select data-testid="samples-source" on:change=move |ev| set_source.set(event_target_value(&ev))>
                        <option value="fit" selected=has_fit disabled=move || !has_fit()>"the fit of the PSD view"</option>
                        <option value="song2020" selected=move || !has_fit()>"the paper's Table 1"</option>
                    </select>
                </label>
                <label>"samples " <input type="text" size="5" data-testid="samples-count" prop:value=count on:change=move |ev| set_count.set(event_target_value(&ev)) /></label>
                <label>"length (m) " <input type="text" size="6" data-testid="samples-length" prop:value=length on:change=move |ev| set_length.set(event_target_value(&ev)) /></label>
                <label>"seed " <input type="text" size="5" data-testid="samples-seed" prop:value=seed on:change=move |ev| set_seed.set(event_target_value(&ev)) /></label>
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
                            "{} histories of {} m: RMS {:.2} mm each on average; the PSD gives {:.2} mm.",
                            set.rms_m.len(), set.request.settings.length_m, mean * 1e3, set.expected_rms_m * 1e3
                        )}
                    </p>
                }
            }))}
            <canvas node_ref=history_canvas width="1100" height="300" data-testid="samples-history" class:hidden=move || session.with(|s| s.samples.is_none())></canvas>
            <canvas node_ref=psd_canvas width="1100" height="420" data-testid="samples-psd" class:hidden=move || session.with(|s| s.samples.is_none())></canvas>
        </section>
    }
}
