//! The PSD & fit view: the CUE's spectrum (Burg, Welch beside it) on log-log axes with the fitted power law per
//! band and the paper's Table 1; band edges dragged on the plot or typed, refitting at once; both fitting
//! scales; the coefficient table; exports.

use leptos::prelude::*;

use super::plot::LogAxis;
use super::{export, plot, Shared};
use crate::signal::fit::{BandFit, FitScale};
use crate::signal::powerlaw::PowerLawPsd;

/// How close (canvas pixels) a press must be to an edge line to grab it.
const GRAB_PX: f64 = 8.0;

#[component]
pub fn PsdView() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let session = shared.session;
    let canvas = NodeRef::<leptos::html::Canvas>::new();
    let (axis, set_axis) = signal(None::<LogAxis>);
    let (dragging, set_dragging) = signal(None::<usize>);
    let (readout, set_readout) = signal(None::<String>);
    let table1 = StoredValue::new(PowerLawPsd::song2020());

    let t1 = table1.get_value();
    Effect::new(move |_| {
        shared.layout.track();
        session.with(|s| {
            if let (Some(spectra), Some(fit), Some(canvas)) = (s.spectra.as_ref(), s.fit.as_ref(), canvas.get()) {
                match plot::draw_psd(&canvas, spectra, &fit.fits, &fit.settings.edges, &t1) {
                    Ok(a) => {
                        // Where each edge line is drawn (canvas pixels), for tests that drag them as a person does.
                        for (i, &e) in fit.settings.edges.iter().enumerate() {
                            canvas.set_attribute(&format!("data-edge{}px", i + 1), &format!("{:.1}", a.pixel(e))).ok();
                        }
                        set_axis.set(Some(a));
                    }
                    Err(e) => web_sys::console::error_1(&format!("plot: {e}").into()),
                }
            }
        })
    });

    // Mouse position in the canvas's own pixels (it is drawn at its width attribute and scaled by CSS).
    let canvas_x = move |ev: &leptos::ev::MouseEvent| {
        canvas.get_untracked().map(|c| ev.offset_x() as f64 * c.width() as f64 / c.client_width().max(1) as f64)
    };
    let on_down = move |ev: leptos::ev::MouseEvent| {
        let (Some(x), Some(a)) = (canvas_x(&ev), axis.get_untracked()) else { return };
        let edges = session.with_untracked(|s| s.fit.as_ref().map(|f| f.settings.edges.clone()).unwrap_or_default());
        let nearest =
            edges.iter().enumerate().map(|(i, &e)| (i, (a.pixel(e) - x).abs())).min_by(|p, q| p.1.total_cmp(&q.1));
        if let Some((i, d)) = nearest {
            if d <= GRAB_PX {
                ev.prevent_default();
                set_dragging.set(Some(i));
            }
        }
    };
    let on_move = move |ev: leptos::ev::MouseEvent| {
        // The read-out: frequency under the mouse, the estimate and the fit there.
        if let (Some(x), Some(a)) = (canvas_x(&ev), axis.get_untracked()) {
            let f = a.frequency(x);
            let text = (f >= a.f.0 && f <= a.f.1).then(|| {
                session.with_untracked(|s| {
                    let estimate = s.spectra.as_ref().and_then(|sp| {
                        let k = crate::view_state::plot_data::index_at(&sp.ar.f, f)?;
                        sp.ar.psd.get(k).copied()
                    });
                    let fit = s
                        .fit
                        .as_ref()
                        .and_then(|fs| fs.fits.iter().find(|b| f >= b.f_lo && f <= b.f_hi))
                        .map(|b| b.a * f.powf(-b.b));
                    format!(
                        "f = {f:.4} 1/m (wavelength {:.1} m), PSD {}, fit {}",
                        1.0 / f,
                        estimate.map_or("-".into(), |v| format!("{v:.3e}")),
                        fit.map_or("-".into(), |v| format!("{v:.3e}"))
                    )
                })
            });
            set_readout.set(text);
        }
        let (Some(i), Some(x), Some(a)) = (dragging.get_untracked(), canvas_x(&ev), axis.get_untracked()) else {
            return;
        };
        let f = a.frequency(x);
        session.update(|s| {
            if let (Some(spectra), Some(fit)) = (s.spectra.as_ref(), s.fit.as_mut()) {
                fit.move_edge(&spectra.ar, i, f);
            }
        });
    };
    let stop = move |_| set_dragging.set(None);

    let edit = move |ev: leptos::ev::Event| {
        let text = event_target_value(&ev);
        session.update(|s| {
            if let (Some(spectra), Some(fit)) = (s.spectra.as_ref(), s.fit.as_mut()) {
                fit.set_edges_text(&spectra.ar, &text);
            }
        });
    };
    let scale = move |ev: leptos::ev::Event| {
        let scale = if event_target_value(&ev) == "linear" { FitScale::Linear } else { FitScale::LogLog };
        session.update(|s| {
            if let (Some(spectra), Some(fit)) = (s.spectra.as_ref(), s.fit.as_mut()) {
                fit.set_scale(&spectra.ar, scale);
            }
        });
    };
    let continuous = move |ev: leptos::ev::Event| {
        let on = event_target_checked(&ev);
        session.update(|s| {
            if let (Some(spectra), Some(fit)) = (s.spectra.as_ref(), s.fit.as_mut()) {
                fit.set_continuous(&spectra.ar, on);
            }
        });
    };
    let report = |r: Result<(), String>| {
        if let Err(e) = r {
            web_sys::console::error_1(&e.into());
        }
    };
    let json = move |_| {
        session.with_untracked(|s| {
            if let Some(fit) = s.fit.as_ref() {
                let text = serde_json::to_string_pretty(&fit.power_law()).unwrap_or_default();
                report(export::download_text("cue-psd-fit.json", "application/json", &text));
            }
        })
    };
    let csv = move |_| {
        session.with_untracked(|s| {
            if let Some(fit) = s.fit.as_ref() {
                report(export::download_text("cue-psd-fit.csv", "text/csv", &fit.table_csv()));
            }
        })
    };
    let png = move |_| export::save_plot(canvas, "cue-psd.png");

    view! {
        <section class="view" data-testid="view-psd">
            <h2>"PSD & fit"</h2>
            <Show
                when=move || session.with(|s| s.fit.is_some())
                fallback=|| view! { <p class="status" data-testid="psd-no-cue">"Clean a record in the Envelope view first: the PSD is that of its upper envelope (CUE)."</p> }
            >
                <div class="controls">
                    <label>
                        "Band edges (1/m) "
                        <input
                            type="text"
                            data-testid="psd-edges"
                            prop:value=move || session.with(|s| s.fit.as_ref().map(|f| f.settings.edges.iter().map(|e| format!("{e:.4}")).collect::<Vec<_>>().join(", ")).unwrap_or_default())
                            on:change=edit
                        />
                    </label>
                    <label>
                        "Fitting scale "
                        <select data-testid="psd-scale" on:change=scale>
                            <option value="loglog" selected>"log-log (least squares on ln S)"</option>
                            <option value="linear">"linear (the paper's nonlinear least squares)"</option>
                        </select>
                    </label>
                    <label>
                        <input type="checkbox" data-testid="psd-continuous" on:change=continuous />
                        " bands meet at their edges"
                    </label>
                    <button data-testid="psd-export-json" on:click=json>"Fit as JSON (for cwi generate)"</button>
                    <button data-testid="psd-export-csv" on:click=csv>"Table as CSV"</button>
                    <button data-testid="psd-export-png" on:click=png>"Plot as PNG"</button>
                </div>
                {move || session.with(|s| s.fit.as_ref().and_then(|f| f.error.clone())).map(|e| view! {
                    <p class="error" role="alert" data-testid="psd-error">{e}" (the previous fit is kept)"</p>
                })}
                <canvas
                    node_ref=canvas
                    width="1100"
                    height="480"
                    data-testid="psd-plot"
                    class:grabbing=move || dragging.get().is_some()
                    on:mousedown=on_down
                    on:mousemove=on_move
                    on:mouseup=stop
                    on:mouseleave=move |ev| {
                        stop(ev);
                        set_readout.set(None);
                    }
                ></canvas>
                <p class="hint">
                    "Drag a black edge line to move a band edge; the fit follows. "
                    <span data-testid="psd-fit-from">{move || session.with(|s| s.fit.as_ref().and_then(|f| f.settings.f_range).map(|(lo, _)| format!("Fitted from {lo:.5} 1/m (wavelength {:.0} m: the record holds ten cycles of it; below, the AR spectrum is extrapolation). ", 1.0 / lo)).unwrap_or_default())}</span>
                    <span class="readout" data-testid="psd-readout">{move || readout.get().unwrap_or_default()}</span>
                </p>
                {move || session.with(|s| s.fit.as_ref().map(|f| table1.with_value(|t| fit_table(&f.fits, t))))}
            </Show>
        </section>
    }
}

fn fit_table(fits: &[BandFit], table1: &PowerLawPsd) -> impl IntoView {
    let rows = fits
        .iter()
        .enumerate()
        .map(|(i, b)| {
            view! {
                <tr data-testid=format!("psd-row-{}", i + 1)>
                    <td>{format!("{:.4}-{:.4}", b.f_lo, b.f_hi)}</td>
                    <td>{format!("{:.4e}", b.a)}</td>
                    <td data-testid=format!("psd-b-{}", i + 1)>{format!("{:.3}", b.b)}</td>
                    <td>{format!("[{:.3}, {:.3}]", b.b_bounds.0, b.b_bounds.1)}</td>
                    <td>{format!("{:.3e}", b.sse)}</td>
                    <td>{format!("{:.4}", b.rsquare)}</td>
                    <td>{format!("{:.4}", b.adjrsquare)}</td>
                    <td>{format!("{:.3e}", b.rmse)}</td>
                    <td>{b.dfe}</td>
                    <td>{table1.bands.get(i).map(|t| format!("{:.3e} / {}", t.a, t.b)).unwrap_or_default()}</td>
                </tr>
            }
        })
        .collect_view();
    view! {
        <table class="fit" data-testid="psd-table">
            <thead>
                <tr>
                    <th>"band (1/m)"</th><th>"a"</th><th>"b"</th><th>"b 95 % bounds"</th><th>"SSE"</th>
                    <th>"R-square"</th><th>"adj. R-square"</th><th>"RMSE"</th><th>"dfe"</th><th>"Table 1: a / b"</th>
                </tr>
            </thead>
            <tbody>{rows}</tbody>
        </table>
    }
}
