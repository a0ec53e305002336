//! The Envelope view: clean the record in a worker (despike, EEMD, IMF selection, overlaps) and show the upper
//! envelope (CUE) with the dropper points it finds, over the whole record or a chainage window.

use leptos::prelude::*;

use super::zoom::{ChainageZoom, RangeInputs, ZoomCanvas};
use super::{export, plot, Shared};
use crate::signal::clean::record_to_spliced;

/// Cleans the session's record with the paper's settings (and the user's envelope window) on every worker.
pub fn run_clean(shared: Shared) {
    shared.eemd.start(shared, shared.session.with_untracked(|s| s.clean_settings()));
}

#[component]
pub fn EnvelopeView() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let session = shared.session;
    let canvas = NodeRef::<leptos::html::Canvas>::new();
    let zoom = ChainageZoom::new();

    zoom.draw_with(shared.layout, canvas, move |c, w| {
        shared.cleaned_revision.get();
        session.with_untracked(|s| Some(plot::draw_cleaned(c, s.record.as_ref()?, s.cleaned.as_ref()?, w)))
    });
    let readout = move || {
        let x = zoom.hover.get()?;
        session.with(|s| {
            let (r, c) = (s.record.as_ref()?, s.cleaned.as_ref()?);
            let i = crate::view_state::plot_data::nearest_sample(r.x0_m, r.dx_m, c.cleaned_m.len(), x)?;
            let cue = match record_to_spliced(&c.segments, i) {
                Some(p) => format!("CUE = {:.1} mm", c.envelope.cue_m[p] * 1e3),
                None => "in an overlap (cut out)".to_owned(),
            };
            let nearest = c.peaks_m.iter().copied().min_by(|a, b| (a - x).abs().total_cmp(&(b - x).abs()));
            let dropper = nearest.map_or(String::new(), |p| format!(", nearest dropper point {p:.2} m"));
            Some(format!("x = {:.2} m, cleaned = {:.1} mm, {cue}{dropper}", r.x_m(i), c.cleaned_m[i] * 1e3))
        })
    };

    let run = move |_| run_clean(shared);
    let local = move |_| {
        // A local view like the paper's Fig. 3 b: 70 m from the first dropper point past 10 % of the record.
        session.with_untracked(|s| {
            if let (Some(r), Some(c)) = (s.record.as_ref(), s.cleaned.as_ref()) {
                let start = r.x0_m + 0.1 * r.length_m();
                let first = c.peaks_m.iter().copied().find(|&x| x >= start).unwrap_or(start);
                zoom.set(Some((first - 2.0, first + 68.0)));
            }
        })
    };
    let png = move |_| export::save_plot(canvas, "envelope.png");

    view! {
        <section class="view" data-testid="view-envelope">
            <h2>"Envelope"</h2>
            <Show
                when=move || session.with(|s| s.record.is_some())
                fallback=|| view! { <p class="status" data-testid="envelope-no-record">"Load a record in the Data view first."</p> }
            >
                <div class="controls">
                    <button data-testid="clean-run" on:click=run disabled=move || session.with(|s| s.cleaning)>
                        "Clean the record"
                    </button>
                    <span class="hint">
                        "Spikes replaced, EEMD with 100 trials (noise 0.2 std, 10 siftings, seed 0), IMFs of mean wavelength >= 4 m kept, overlaps cut, upper envelope with a 7 m window: the paper's procedure, as "
                        <code>"cwi envelope"</code> " does it."
                    </span>
                </div>
                {move || shared.eemd.progress.get().filter(|_| session.with(|s| s.cleaning)).map(|p| view! {
                    <p class="status" data-testid="clean-status">{format!("Cleaning on the workers: {}", p.describe())}</p>
                })}
                {move || session.with(|s| s.clean_error.clone()).map(|e| view! {
                    <p class="error" role="alert" data-testid="clean-error">{e}</p>
                })}
                {move || session.with(|s| s.cleaned.as_ref().map(|c| {
                    let kept = c.kept.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(", ");
                    let wavelengths = c
                        .stats
                        .iter()
                        .map(|st| format!("{}: {:.1} m", st.index, st.mean_wavelength_m))
                        .collect::<Vec<_>>()
                        .join(", ");
                    let overlaps = if c.overlaps.is_empty() {
                        "none".to_owned()
                    } else {
                        let all: Vec<String> = c.overlaps.iter().map(|o| format!("{:.0}-{:.0} m", o.start_m, o.end_m)).collect();
                        crate::view_state::listing::first_of(&all, 8)
                    };
                    let span = c.envelope.span_m.map_or("not found".to_owned(), |v| format!("{v:.2} m"));
                    view! {
                        <div class="report" data-testid="envelope-report">
                            <table>
                                <tr><th>"Spikes replaced"</th><td data-testid="envelope-spikes">{c.spikes.len()}</td></tr>
                                <tr><th>"IMFs kept"</th><td data-testid="envelope-kept">{kept}</td></tr>
                                <tr><th>"Overlaps cut"</th><td data-testid="envelope-overlaps">{overlaps}</td></tr>
                                <tr><th>"Dropper points"</th><td data-testid="envelope-peaks">{c.peaks_m.len()}</td></tr>
                                <tr><th>"Dropper interval"</th><td data-testid="envelope-interval">{format!("{:.2} m", c.envelope.dropper_interval_m)}</td></tr>
                                <tr><th>"Span"</th><td data-testid="envelope-span">{span}</td></tr>
                            </table>
                            <details>
                                <summary>"IMF mean wavelengths"</summary>
                                <p>{wavelengths}</p>
                            </details>
                        </div>
                    }
                }))}
                <div class="controls" class:hidden=move || session.with(|s| s.cleaned.is_none())>
                    <label>
                        "peak window "
                        <input
                            type="range"
                            min="3"
                            max="15"
                            step="0.5"
                            data-testid="envelope-window"
                            prop:value=move || session.with(|s| s.envelope_window_m.unwrap_or(7.0)).to_string()
                            on:change=move |ev| {
                                if let Ok(w) = event_target_value(&ev).parse::<f64>() {
                                    shared.session.update(|s| s.reselect(None, Some(w)));
                                }
                            }
                        />
                        <span data-testid="envelope-window-value">{move || format!(" {:.1} m", session.with(|s| s.envelope_window_m.unwrap_or(7.0)))}</span>
                    </label>
                    <RangeInputs zoom=zoom testid="envelope" />
                    <button data-testid="envelope-whole" on:click=move |_| zoom.set(None)>"Whole record"</button>
                    <button data-testid="envelope-local" on:click=local>"Local view (70 m)"</button>
                    <button data-testid="envelope-png" on:click=png>"Plot as PNG"</button>
                    <span class="readout" data-testid="envelope-readout">{move || readout().unwrap_or_default()}</span>
                </div>
                <ZoomCanvas
                    zoom=zoom
                    canvas=canvas
                    testid="envelope-plot"
                    width=1100
                    height=360
                    hidden=Signal::derive(move || session.with(|s| s.cleaned.is_none()))
                />
            </Show>
        </section>
    }
}
