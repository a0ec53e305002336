//! The EEMD view: the record's decomposition with its trials split over every worker (one job per fixed block,
//! added in block order, so the IMFs are the CLI's bit for bit), a progress bar with ETA and Cancel, the IMFs
//! as small multiples with their mean wavelength and energy, and the choice of IMFs to keep.

use std::time::Duration;

use leptos::prelude::*;

use super::zoom::{ChainageZoom, RangeInputs, ZoomCanvas};
use super::{export, plot, Shared};
use crate::io::Record;
use crate::signal::clean::{spliced_to_record, CleanSettings, Cleaned};
use crate::signal::eemd::BLOCK;
use crate::signal::emd::SiftStop;

#[component]
pub fn EemdView() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let session = shared.session;
    // Kept for the session and across reloads (`form_values`), like every view's inputs.
    let forms = shared.forms;
    let (trials, seed, noise, stop) = (forms.eemd_trials, forms.eemd_seed, forms.eemd_noise, forms.eemd_stop);
    let (status, set_status) = signal(None::<String>);
    let runs = shared.eemd;

    let start = move |_| {
        if session.with_untracked(|s| s.record.is_none()) {
            return;
        }
        let parse = |what: &str, text: String| -> Result<u64, String> {
            text.trim().parse::<u64>().map_err(|_| format!("{what}: '{text}' is not a whole number"))
        };
        let (n_trials, n_seed) = match (parse("trials", trials.get_untracked()), parse("seed", seed.get_untracked())) {
            (Ok(t), Ok(s)) if (1..=5000).contains(&t) => (t as usize, s),
            (Ok(t), Ok(_)) => return set_status.set(Some(format!("trials: {t} is outside 1 to 5000"))),
            (Err(e), _) | (_, Err(e)) => return set_status.set(Some(e)),
        };
        let noise_std = match noise.get_untracked().trim().parse::<f64>() {
            Ok(v) if v.is_finite() && (0.0..=2.0).contains(&v) => v,
            _ => return set_status.set(Some(format!("noise: '{}' is not a ratio from 0 to 2", noise.get_untracked()))),
        };
        let mut settings = CleanSettings::default();
        settings.eemd.trials = n_trials;
        settings.eemd.seed = n_seed;
        settings.eemd.noise = noise_std;
        if stop.get_untracked() == "snumber" {
            settings.eemd.emd.stop = SiftStop::SNumber { s: 4, max: 50 };
        }
        if let Some(w) = session.with_untracked(|s| s.envelope_window_m) {
            settings.envelope.window_m = w;
        }
        set_status.set(None);
        runs.start(shared, settings);
    };
    let cancel = move |_| {
        if let Some(done) = runs.cancel(shared) {
            set_status.set(Some(format!("Cancelled after {done}; the previous result is kept.")));
        }
    };
    let running = move || runs.running();

    view! {
        <section class="view" data-testid="view-eemd">
            <h2>"EEMD"</h2>
            <Show
                when=move || session.with(|s| s.record.is_some())
                fallback=|| view! { <p class="status" data-testid="eemd-no-record">"Load a record in the Data view first."</p> }
            >
                <div class="controls">
                    <label>"trials " <input type="text" size="5" data-testid="eemd-trials" prop:value=trials on:change=move |ev| trials.set(event_target_value(&ev)) /></label>
                    <label>"noise (x std) " <input type="text" size="4" data-testid="eemd-noise" prop:value=noise on:change=move |ev| noise.set(event_target_value(&ev)) /></label>
                    <label>"seed " <input type="text" size="5" data-testid="eemd-seed" prop:value=seed on:change=move |ev| seed.set(event_target_value(&ev)) /></label>
                    <label>
                        "sifting stop "
                        <select data-testid="eemd-stop" prop:value=move || stop.get() on:change=move |ev| stop.set(event_target_value(&ev))>
                            <option value="fixed" selected=move || stop.get() == "fixed">"10 siftings (Wu and Huang)"</option>
                            <option value="snumber" selected=move || stop.get() == "snumber">"S-number 4, at most 50"</option>
                        </select>
                    </label>
                    <button data-testid="eemd-run" on:click=start disabled=running>"Run EEMD on all workers"</button>
                    <button data-testid="eemd-cancel" on:click=cancel disabled=move || !running()>"Cancel"</button>
                </div>
                <p class="hint">{format!("Spikes replaced first; trials in blocks of {BLOCK} over the workers: the same IMFs as cwi envelope with the same settings, bit for bit.")}</p>
                // The same elements for the whole run, their attributes and text updated in place (rebuilding
                // them for every block cost the main thread about a millisecond each time).
                <Show when=move || runs.progress.with(Option::is_some)>
                    <div class="progress">
                        <progress
                            data-testid="eemd-progress"
                            max=move || runs.progress.get().map_or(1, |p| p.total)
                            value=move || runs.progress.get().map_or(0, |p| p.done)
                        ></progress>
                        <span
                            data-testid="eemd-progress-text"
                            data-elapsed-ms=move || runs.progress.get().map(|p| format!("{:.1}", p.now_ms - p.started_ms))
                        >
                            {move || runs.progress.get().map(|p| p.describe())}
                        </span>
                    </div>
                </Show>
                {move || status.get().map(|s| view! { <p class="status" data-testid="eemd-status">{s}</p> })}
                {move || session.with(|s| s.clean_error.clone()).map(|e| view! { <p class="error" role="alert" data-testid="eemd-error">{e}</p> })}
                {move || {
                    shared.cleaned_revision.get();
                    session.with_untracked(|s| s.cleaned.as_ref().map(|c| imf_list(shared, c)))
                }}
                <Show when=move || session.with(|s| s.cleaned.is_some())>
                    <Reconstruction />
                </Show>
            </Show>
        </section>
    }
}

/// The IMFs as small multiples, each with its statistics and a keep box; changing a box reruns the selection,
/// overlap removal and envelope (cheap) on the same decomposition.
fn imf_list(shared: Shared, c: &Cleaned) -> impl IntoView {
    let dx = shared.session.with_untracked(|s| s.record.as_ref().map_or(1.0, |r| r.dx_m));
    // The IMF and the distance along the record (m) under the mouse.
    let (hover, set_hover) = signal(None::<(usize, f64)>);
    let session = shared.session;
    let readout = move |row: usize| {
        let (index, x) = hover.get().filter(|h| h.0 == row)?;
        session.with_untracked(|s| {
            let v = s.cleaned.as_ref()?.decomposition.imfs.get(index - 1)?;
            let i = ((x / dx).round().max(0.0) as usize).min(v.len().checked_sub(1)?);
            Some(format!("IMF {index} at {:.2} m along the record: {:.2} mm", i as f64 * dx, v[i] * 1e3))
        })
    };
    // Cleaned in sections, each section keeps its own IMFs by their wavelength: a box here would pick IMFs by
    // number in every section, which the record's first section cannot stand for.
    let sectioned = !c.sections.is_empty();
    let rows = c
        .stats
        .iter()
        .map(|st| {
            let index = st.index;
            let kept = c.kept.contains(&index);
            let canvas = NodeRef::<leptos::html::Canvas>::new();
            let axis = RwSignal::new(None::<plot::LinearAxis>);
            Effect::new(move |_| {
                shared.layout.track();
                if let Some(el) = canvas.get() {
                    // Each small plot in its own task, staggered, so that a finished run never holds the page
                    // for all of them at once.
                    set_timeout(
                        move || {
                            let drawn = session.with_untracked(|s| {
                                let imf = s.cleaned.as_ref()?.decomposition.imfs.get(index - 1)?;
                                Some(plot::draw_small_series(&el, imf, dx))
                            });
                            match drawn {
                                Some(Ok(a)) => axis.set(Some(a)),
                                Some(Err(e)) => web_sys::console::error_1(&e.to_string().into()),
                                None => {}
                            }
                        },
                        Duration::from_millis(4 * index as u64),
                    );
                }
            });
            let moved = move |ev: leptos::ev::MouseEvent| {
                let (Some(c), Some(a)) = (canvas.get_untracked(), axis.get_untracked()) else { return };
                let x_px = ev.offset_x() as f64 * c.width() as f64 / c.client_width().max(1) as f64;
                set_hover.set(a.chainage(x_px).map(|x| (index, x)));
            };
            let toggle = move |ev: leptos::ev::Event| {
                let on = event_target_checked(&ev);
                reselect(shared, index, on);
            };
            view! {
                <div class="imf" data-testid=format!("imf-{index}") data-mean-square=format!("{:e}", st.mean_square_m2)>
                    <label>
                        <input type="checkbox" data-testid=format!("imf-keep-{index}") prop:checked=kept on:change=toggle disabled=sectioned />
                        {format!(" IMF {index}: mean wavelength {:.2} m, energy {:.2} % (chainage in m)", st.mean_wavelength_m, 100.0 * st.energy_fraction)}
                    </label>
                    <span class="readout" data-testid=format!("imf-readout-{index}")>{move || readout(index).unwrap_or_default()}</span>
                    <canvas
                        node_ref=canvas
                        width="1000"
                        height="110"
                        data-testid=format!("imf-plot-{index}")
                        on:mousemove=moved
                        on:mouseleave=move |_| set_hover.set(None)
                    ></canvas>
                </div>
            }
        })
        .collect_view();
    let list = |kept: &[usize]| kept.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(", ");
    let sections = sectioned.then(|| sections_note(shared, c));
    view! {
        {sections}
        <p data-testid="eemd-kept">{format!("Kept: IMFs {} and the residue{}", list(&c.kept), if sectioned { " (section 1)" } else { "" })}</p>
        <div class="imfs" data-testid="imf-list">{rows}</div>
    }
}

/// How a long record was cleaned: its sections, each one's IMFs kept, and that the IMFs drawn are the first
/// section's.
fn sections_note(shared: Shared, c: &Cleaned) -> impl IntoView {
    let (x, samples) = shared.session.with_untracked(|s| s.record.as_ref().map_or((0.0, 1.0), |r| (r.x0_m, r.dx_m)));
    let km = |i: usize| (x + i as f64 * samples) / 1e3;
    let first = &c.sections[0].section;
    let same = c.sections.iter().all(|s| s.kept.len() == c.sections[0].kept.len() && s.imfs == c.sections[0].imfs);
    let rows = c
        .sections
        .iter()
        .map(|s| {
            let kept = s.kept.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(", ");
            view! {
                <tr>
                    <td>{s.section.index + 1}</td>
                    <td>{format!("{:.3}-{:.3}", km(s.section.core.0), km(s.section.core.1 - 1))}</td>
                    <td>{format!("{:.3}-{:.3}", km(s.section.decomposed.0), km(s.section.decomposed.1 - 1))}</td>
                    <td>{format!("{kept} of {}", s.imfs)}</td>
                </tr>
            }
        })
        .collect_view();
    view! {
        <p class="note" data-testid="eemd-sections">
            {format!(
                "The record is longer than the {} samples the browser decomposes whole: it was cleaned in {} sections, \
                 each decomposed with {} m beyond its ends, each keeping its IMFs of {} m and longer; {}. \
                 The IMFs below are section 1's ({:.3}-{:.3} km); choosing IMFs by hand takes a record of at most \
                 a million samples (or `cwi envelope --keep`). The same cleaning: `cwi envelope --section-samples {}`.",
                crate::limits::MAX_BROWSER_DECOMPOSED,
                c.sections.len(),
                (first.decomposed.1 - first.core.1) as f64 * samples,
                crate::signal::imf::DEFAULT_MIN_WAVELENGTH_M,
                if same { "every section kept the same IMFs" } else { "the sections kept different IMFs (see the table)" },
                km(first.decomposed.0),
                km(first.decomposed.1 - 1),
                crate::signal::sections::DEFAULT_SECTION_SAMPLES,
            )}
        </p>
        <details>
            <summary>"The sections"</summary>
            <table data-testid="eemd-sections-table">
                <tr><th>"section"</th><th>"kept, km"</th><th>"decomposed, km"</th><th>"IMFs kept"</th></tr>
                {rows}
            </table>
        </details>
    }
}

/// The reconstruction from the kept IMFs with its overlaps shaded, and without them, segments joined (the
/// paper's Fig. 6 a and b); each zooms and pans and reads out the value under the mouse.
#[component]
fn Reconstruction() -> impl IntoView {
    let Shared { session, layout, cleaned_revision, .. } = expect_context::<Shared>();
    let (with_canvas, without_canvas) =
        (NodeRef::<leptos::html::Canvas>::new(), NodeRef::<leptos::html::Canvas>::new());
    let (with_zoom, without_zoom) = (ChainageZoom::new(), ChainageZoom::new());
    // Drawn in tasks of their own: a finished EEMD run already fills the task that brings its result.
    type Draw = fn(
        &web_sys::HtmlCanvasElement,
        &Record,
        &Cleaned,
        Option<(f64, f64)>,
    ) -> Result<plot::LinearAxis, plot::PlotError>;
    let draw_later = move |zoom: ChainageZoom, canvas: NodeRef<leptos::html::Canvas>, draw: Draw| {
        Effect::new(move |_| {
            layout.track();
            cleaned_revision.get();
            let w = zoom.window.get();
            let Some(c) = canvas.get() else { return };
            super::next_task(move || {
                zoom.drawn(session.with_untracked(|s| Some(draw(&c, s.record.as_ref()?, s.cleaned.as_ref()?, w))))
            });
        });
    };
    draw_later(with_zoom, with_canvas, plot::draw_reconstruction);
    draw_later(without_zoom, without_canvas, plot::draw_without_overlaps);
    let with_readout = move || {
        let x = with_zoom.hover.get()?;
        session.with(|s| {
            let (r, c) = (s.record.as_ref()?, s.cleaned.as_ref()?);
            let i = crate::view_state::plot_data::nearest_sample(r.x0_m, r.dx_m, c.cleaned_m.len(), x)?;
            let overlap = c.overlaps.iter().find(|o| (o.start_m..=o.end_m).contains(&r.x_m(i)));
            let note = overlap.map_or(String::new(), |o| format!(" (overlap {:.0}-{:.0} m)", o.start_m, o.end_m));
            Some(format!(
                "x = {:.2} m: reconstruction {:.1} mm, measured {:.1} mm{note}",
                r.x_m(i),
                c.cleaned_m[i] * 1e3,
                r.cwi_m[i] * 1e3
            ))
        })
    };
    let without_readout = move || {
        let d = without_zoom.hover.get()?;
        session.with(|s| {
            let (r, c) = (s.record.as_ref()?, s.cleaned.as_ref()?);
            let p = ((d / r.dx_m).round().max(0.0) as usize).min(c.without_overlaps_m.len().checked_sub(1)?);
            Some(format!(
                "{:.2} m along the joined record (chainage {:.2} m): {:.1} mm",
                p as f64 * r.dx_m,
                r.x_m(spliced_to_record(&c.segments, p)),
                c.without_overlaps_m[p] * 1e3
            ))
        })
    };
    view! {
        <h3>"Reconstruction"</h3>
        <div class="controls">
            <RangeInputs zoom=with_zoom testid="reconstruction" />
            <button data-testid="reconstruction-png" on:click=move |_| export::save_plot(with_canvas, "reconstruction.png")>"Plot as PNG"</button>
            <span class="readout" data-testid="reconstruction-readout">{move || with_readout().unwrap_or_default()}</span>
        </div>
        <ZoomCanvas zoom=with_zoom canvas=with_canvas testid="reconstruction-plot" width=1100 height=320 hidden=Signal::derive(|| false) />
        <div class="controls">
            <RangeInputs zoom=without_zoom testid="joined" />
            <button data-testid="joined-png" on:click=move |_| export::save_plot(without_canvas, "without-overlaps.png")>"Plot as PNG"</button>
            <span class="readout" data-testid="joined-readout">{move || without_readout().unwrap_or_default()}</span>
        </div>
        <ZoomCanvas zoom=without_zoom canvas=without_canvas testid="joined-plot" width=1100 height=320 hidden=Signal::derive(|| false) />
    }
}

fn reselect(shared: Shared, index: usize, keep: bool) {
    let Some(mut kept) = shared.session.with_untracked(|s| s.cleaned.as_ref().map(|c| c.kept.clone())) else { return };
    kept.retain(|&k| k != index);
    if keep {
        kept.push(index);
        kept.sort_unstable();
    }
    shared.session.update(|s| s.reselect(Some(kept), None));
}
