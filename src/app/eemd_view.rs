//! The EEMD view: the record's decomposition with its trials split over every worker (one job per fixed block,
//! added in block order, so the IMFs are the CLI's bit for bit), a progress bar with ETA and Cancel, the IMFs
//! as small multiples with their mean wavelength and energy, and the choice of IMFs to keep.

use std::cell::RefCell;
use std::rc::Rc;

use leptos::prelude::*;

use super::{plot, Shared};
use crate::jobs::ensemble::EnsembleAssembly;
use crate::jobs::JobOutput;
use crate::signal::clean::{from_decomposition, prepare, CleanSettings, Cleaned};
use crate::signal::emd::SiftStop;

/// A run in flight: its token (a newer run or a cancel makes older replies stale), job ids, progress.
struct Run {
    token: u64,
    jobs: Vec<u64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Progress {
    done: usize,
    total: usize,
    started_ms: f64,
    now_ms: f64,
}

fn now_ms() -> f64 {
    web_sys::window().and_then(|w| w.performance()).map_or(0.0, |p| p.now())
}

#[component]
pub fn EemdView() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let session = shared.session;
    let (trials, set_trials) = signal("100".to_owned());
    let (seed, set_seed) = signal("0".to_owned());
    let (noise, set_noise) = signal("0.2".to_owned());
    let (stop, set_stop) = signal("fixed".to_owned());
    let (progress, set_progress) = signal(None::<Progress>);
    let (status, set_status) = signal(None::<String>);
    let run: StoredValue<Rc<RefCell<Option<Run>>>, LocalStorage> = StoredValue::new_local(Rc::new(RefCell::new(None)));
    let token = StoredValue::new(0u64);

    let start = move |_| {
        let Some(record) = session.with_untracked(|s| s.record.clone()) else { return };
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
        let (signal, spikes) = prepare(&record, &settings);
        let assembly = Rc::new(RefCell::new(EnsembleAssembly::new(&settings.eemd, signal.len())));
        token.update_value(|t| *t += 1);
        let my_token = token.get_value();
        set_status.set(None);
        set_progress.set(Some(Progress { done: 0, total: n_trials, started_ms: now_ms(), now_ms: now_ms() }));
        session.update(|s| s.begin_clean());
        let blocks: Vec<usize> = assembly.borrow().blocks().collect();
        // The signal travels beside every block's request as one typed array (copied to each worker, never parsed).
        let numbers = js_sys::Float64Array::from(signal.as_slice());
        let mut ids = Vec::with_capacity(blocks.len());
        shared.pool.with_value(|pool| {
            let Ok(pool) = pool else {
                session.update(|s| s.finish_clean(Err("no workers".into())));
                return;
            };
            for block in blocks {
                let assembly = assembly.clone();
                let (record, spikes, settings) = (record.clone(), spikes.clone(), settings.clone());
                let eemd = settings.eemd;
                let encode = |id| crate::jobs::eemd_block_request(id, &eemd, block);
                ids.push(pool.run_encoded(encode, Some(numbers.clone()), move |result| {
                    if token.get_value() != my_token {
                        return; // cancelled or replaced
                    }
                    let added = result.and_then(|output| match output {
                        JobOutput::EemdBlock { block, sum } => assembly.borrow_mut().add(block, sum),
                        other => Err(format!("the worker answered an EEMD block with {other:?}")),
                    });
                    if let Err(e) = added {
                        token.update_value(|t| *t += 1);
                        set_progress.set(None);
                        return session.update(|s| s.finish_clean(Err(e)));
                    }
                    let (done, total) = assembly.borrow().progress();
                    set_progress.update(|p| {
                        if let Some(p) = p {
                            p.done = done;
                            p.total = total;
                            p.now_ms = now_ms();
                        }
                    });
                    let finished = assembly.borrow_mut().finish();
                    if let Some(decomposition) = finished {
                        let cleaned =
                            from_decomposition(&record, spikes, decomposition, &settings).map_err(|e| e.to_string());
                        session.update(|s| s.finish_clean(cleaned));
                    }
                }));
            }
        });
        run.with_value(|r| *r.borrow_mut() = Some(Run { token: my_token, jobs: ids }));
    };
    let cancel = move |_| {
        let Some(current) = run.with_value(|r| r.borrow_mut().take()) else { return };
        if current.token != token.get_value() {
            return;
        }
        token.update_value(|t| *t += 1);
        shared.pool.with_value(|pool| {
            if let Ok(pool) = pool {
                pool.cancel(&current.jobs);
            }
        });
        let done = progress.get_untracked().map_or(0, |p| p.done);
        set_progress.set(None);
        set_status.set(Some(format!("Cancelled after {done} trials; the previous result is kept.")));
        session.update(|s| s.finish_clean(Err("EEMD cancelled".into())));
        session.update(|s| s.clean_error = None);
    };
    let running = move || session.with(|s| s.cleaning) && progress.get().is_some_and(|p| p.done < p.total);

    view! {
        <section class="view" data-testid="view-eemd">
            <h2>"EEMD"</h2>
            <Show
                when=move || session.with(|s| s.record.is_some())
                fallback=|| view! { <p class="status" data-testid="eemd-no-record">"Load a record in the Data view first."</p> }
            >
                <div class="controls">
                    <label>"trials " <input type="text" size="5" data-testid="eemd-trials" prop:value=trials on:change=move |ev| set_trials.set(event_target_value(&ev)) /></label>
                    <label>"noise (x std) " <input type="text" size="4" data-testid="eemd-noise" prop:value=noise on:change=move |ev| set_noise.set(event_target_value(&ev)) /></label>
                    <label>"seed " <input type="text" size="5" data-testid="eemd-seed" prop:value=seed on:change=move |ev| set_seed.set(event_target_value(&ev)) /></label>
                    <label>
                        "sifting stop "
                        <select data-testid="eemd-stop" on:change=move |ev| set_stop.set(event_target_value(&ev))>
                            <option value="fixed" selected>"10 siftings (Wu and Huang)"</option>
                            <option value="snumber">"S-number 4, at most 50"</option>
                        </select>
                    </label>
                    <button data-testid="eemd-run" on:click=start disabled=running>"Run EEMD on all workers"</button>
                    <button data-testid="eemd-cancel" on:click=cancel disabled=move || !running()>"Cancel"</button>
                </div>
                <p class="hint">"Spikes replaced first; trials in blocks of 4 over the workers: the same IMFs as cwi envelope with the same settings, bit for bit."</p>
                {move || progress.get().map(|p| {
                    let elapsed = (p.now_ms - p.started_ms) / 1e3;
                    let eta = if p.done > 0 && p.done < p.total { format!(", about {:.0} s left", elapsed * (p.total - p.done) as f64 / p.done as f64) } else { String::new() };
                    view! {
                        <div class="progress">
                            <progress data-testid="eemd-progress" max=p.total value=p.done></progress>
                            <span data-testid="eemd-progress-text">{format!("{} of {} trials in {elapsed:.1} s{eta}", p.done, p.total)}</span>
                        </div>
                    }
                })}
                {move || status.get().map(|s| view! { <p class="status" data-testid="eemd-status">{s}</p> })}
                {move || session.with(|s| s.clean_error.clone()).map(|e| view! { <p class="error" role="alert" data-testid="eemd-error">{e}</p> })}
                {move || session.with(|s| s.cleaned.as_ref().map(|c| imf_list(shared, c)))}
            </Show>
        </section>
    }
}

/// The IMFs as small multiples, each with its statistics and a keep box; changing a box reruns the selection,
/// overlap removal and envelope (cheap) on the same decomposition.
fn imf_list(shared: Shared, c: &Cleaned) -> impl IntoView {
    let dx = shared.session.with_untracked(|s| s.record.as_ref().map_or(1.0, |r| r.dx_m));
    let rows = c
        .stats
        .iter()
        .map(|st| {
            let index = st.index;
            let kept = c.kept.contains(&index);
            let canvas = NodeRef::<leptos::html::Canvas>::new();
            let data = c.decomposition.imfs[index - 1].clone();
            let data = std::rc::Rc::new(data);
            Effect::new(move |_| {
                if let Some(el) = canvas.get() {
                    // Each small plot in its own task, staggered, so that a finished run never holds the page
                    // for all of them at once.
                    let data = data.clone();
                    set_timeout(
                        move || {
                            if let Err(e) = plot::draw_small_series(&el, &data, dx) {
                                web_sys::console::error_1(&e.into());
                            }
                        },
                        std::time::Duration::from_millis(4 * index as u64),
                    );
                }
            });
            let toggle = move |ev: leptos::ev::Event| {
                let on = event_target_checked(&ev);
                reselect(shared, index, on);
            };
            view! {
                <div class="imf" data-testid=format!("imf-{index}") data-mean-square=format!("{:e}", st.mean_square_m2)>
                    <label>
                        <input type="checkbox" data-testid=format!("imf-keep-{index}") prop:checked=kept on:change=toggle />
                        {format!(" IMF {index}: mean wavelength {:.2} m, energy {:.2} % (chainage in m)", st.mean_wavelength_m, 100.0 * st.energy_fraction)}
                    </label>
                    <canvas node_ref=canvas width="1000" height="110" data-testid=format!("imf-plot-{index}")></canvas>
                </div>
            }
        })
        .collect_view();
    view! {
        <p data-testid="eemd-kept">{format!("Kept: IMFs {} and the residue", c.kept.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(", "))}</p>
        <div class="imfs" data-testid="imf-list">{rows}</div>
    }
}

fn reselect(shared: Shared, index: usize, keep: bool) {
    let Some(mut kept) = shared.session.with_untracked(|s| s.cleaned.as_ref().map(|c| c.kept.clone())) else { return };
    kept.retain(|&k| k != index);
    if keep {
        kept.push(index);
        kept.sort_unstable();
    }
    super::envelope_view::rerun_after_decomposition(shared, Some(kept), None);
}
