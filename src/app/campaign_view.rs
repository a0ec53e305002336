//! The Campaign view: at several speeds, the ideal catenary and many irregular ones (samples of the fitted PSD
//! or of Table 1) run on every worker, one job a run; the contact-force standard deviation per speed as
//! boxplots and PDFs beside the ideal catenary's value and the EN 50367 limit (the paper's Figs. 13-15).

use leptos::prelude::*;

use super::irregularity::{Source, SourceSelect};
use super::presets::PresetSelect;
use super::{export, plot, Shared};
use crate::campaign::{runs_csv, CampaignPlan, SpeedResult};
use crate::catenary::PRESET_NAMES;
use crate::dynamics::PANTOGRAPH_PRESETS;
use crate::jobs::{Job, JobOutput};

/// A campaign's results so far: per speed, and runs done of all.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CampaignState {
    pub plan: Option<CampaignPlan>,
    pub speeds: Vec<SpeedResult>,
    pub done: usize,
    pub total: usize,
    pub failures: Vec<String>,
}

/// The page's campaign: one at a time; a newer one or a cancel makes older replies stale.
#[derive(Clone, Copy)]
pub struct CampaignRuns {
    pub state: RwSignal<CampaignState>,
    token: StoredValue<u64>,
    jobs: StoredValue<Vec<u64>>,
}

impl CampaignRuns {
    pub fn new() -> Self {
        CampaignRuns {
            state: RwSignal::new(CampaignState::default()),
            token: StoredValue::new(0),
            jobs: StoredValue::new(Vec::new()),
        }
    }

    pub fn running(&self) -> bool {
        self.state.with(|s| s.done < s.total)
    }

    fn start(&self, shared: Shared, plan: CampaignPlan) {
        self.token.update_value(|t| *t += 1);
        let (runs, my_token) = (*self, self.token.get_value());
        let requests = plan.runs();
        let speeds = plan.speeds_kmh.iter().map(|&v| SpeedResult { speed_kmh: v, ..SpeedResult::default() }).collect();
        self.state.set(CampaignState {
            plan: Some(plan),
            speeds,
            done: 0,
            total: requests.len(),
            failures: Vec::new(),
        });
        let ids = shared.pool.with_value(|pool| {
            let Ok(pool) = pool else {
                runs.state.update(|s| {
                    s.failures.push("no workers to run on".into());
                    s.total = 0;
                });
                return Vec::new();
            };
            requests
                .into_iter()
                .map(|(key, request)| {
                    pool.run_tracked(Job::SimulateStats { request: Box::new(request) }, move |result| {
                        if runs.token.get_value() != my_token {
                            return;
                        }
                        runs.state.update(|s| {
                            s.done += 1;
                            match result {
                                Ok(JobOutput::SimulateStats { stats }) => match key.sample {
                                    None => s.speeds[key.speed].ideal = Some(stats),
                                    Some(_) => s.speeds[key.speed].samples.push(stats),
                                },
                                Ok(other) => {
                                    s.failures.push(format!("a worker answered a campaign run with {other:?}"))
                                }
                                Err(e) => s.failures.push(e),
                            }
                        });
                    })
                })
                .collect()
        });
        self.jobs.set_value(ids);
    }

    fn cancel(&self, shared: Shared) {
        self.token.update_value(|t| *t += 1);
        let jobs = std::mem::take(&mut *self.jobs.write_value());
        shared.pool.with_value(|pool| {
            if let Ok(pool) = pool {
                pool.cancel(&jobs);
            }
        });
        self.state.update(|s| s.total = s.done);
    }
}

#[component]
pub fn CampaignView() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let runs = shared.campaign;
    let box_canvas = NodeRef::<leptos::html::Canvas>::new();
    let pdf_canvas = NodeRef::<leptos::html::Canvas>::new();
    let (catenary, set_catenary) = signal("en50318".to_owned());
    let (pantograph, set_pantograph) = signal("en50318".to_owned());
    let (speeds, set_speeds) = signal("250, 300".to_owned());
    let (samples, set_samples) = signal("20".to_owned());
    let (seed, set_seed) = signal("0".to_owned());
    let (source, set_source) = signal(Source::Table1);
    let (form_error, set_form_error) = signal(None::<String>);

    Effect::new(move |_| {
        shared.layout.track();
        runs.state.with(|s| {
            let drawn = match (box_canvas.get(), pdf_canvas.get()) {
                (Some(b), Some(p)) if s.done > 0 => {
                    plot::draw_std_boxplots(&b, &s.speeds).and_then(|_| plot::draw_std_pdfs(&p, &s.speeds))
                }
                _ => Ok(()),
            };
            if let Err(e) = drawn {
                web_sys::console::error_1(&format!("plot: {e}").into());
            }
        })
    });

    let start = move |_| {
        let plan = (|| -> Result<CampaignPlan, String> {
            let speeds_kmh = speeds
                .get_untracked()
                .split(',')
                .map(|t| {
                    let t = t.trim();
                    t.parse::<f64>()
                        .ok()
                        .filter(|v| *v > 0.0 && *v <= 500.0)
                        .ok_or(format!("speeds: '{t}' is not a speed from 0 to 500 km/h"))
                })
                .collect::<Result<Vec<_>, _>>()?;
            let samples_text = samples.get_untracked();
            let samples = samples_text
                .trim()
                .parse::<usize>()
                .ok()
                .filter(|n| (1..=2000).contains(n))
                .ok_or(format!("samples: '{}' is not a whole number from 1 to 2000", samples_text.trim()))?;
            let seed_text = seed.get_untracked();
            let first_seed = seed_text
                .trim()
                .parse::<u64>()
                .map_err(|_| format!("first seed: '{}' is not a whole number", seed_text.trim()))?;
            let psd = source.get_untracked().psd(shared)?.ok_or("choose a PSD to sample: the fit or Table 1")?;
            Ok(CampaignPlan {
                catenary: catenary.get_untracked(),
                design: None,
                pantograph: pantograph.get_untracked(),
                speeds_kmh,
                samples,
                psd,
                first_seed,
                target_force: true,
            })
        })();
        match plan {
            Ok(plan) => {
                set_form_error.set(None);
                runs.start(shared, plan);
            }
            Err(e) => set_form_error.set(Some(e)),
        }
    };
    let csv = move |_| {
        runs.state.with_untracked(|s| {
            let text = runs_csv(&s.speeds);
            if let Err(e) = export::download_text("campaign.csv", "text/csv", &text) {
                web_sys::console::error_1(&e.into());
            }
        })
    };

    view! {
        <section class="view" data-testid="view-campaign">
            <h2>"Campaign"</h2>
            <div class="controls">
                <label>"catenary " <PresetSelect testid="campaign-catenary" names=&PRESET_NAMES set=set_catenary /></label>
                <label>"pantograph " <PresetSelect testid="campaign-pantograph" names=&PANTOGRAPH_PRESETS set=set_pantograph /></label>
                <label>"speeds (km/h) " <input type="text" size="14" data-testid="campaign-speeds" prop:value=speeds on:change=move |ev| set_speeds.set(event_target_value(&ev)) /></label>
                <label>"samples per speed " <input type="text" size="5" data-testid="campaign-samples" prop:value=samples on:change=move |ev| set_samples.set(event_target_value(&ev)) /></label>
                <SourceSelect testid="campaign-source" initial=Source::Table1 set=set_source />
                <label>"first seed " <input type="text" size="5" data-testid="campaign-seed" prop:value=seed on:change=move |ev| set_seed.set(event_target_value(&ev)) /></label>
                <button data-testid="campaign-run" on:click=start disabled=move || runs.running()>"Run on all workers"</button>
                <button data-testid="campaign-cancel" on:click=move |_| runs.cancel(shared) disabled=move || !runs.running()>"Cancel"</button>
            </div>
            <p class="hint">"Each speed runs the ideal catenary and the samples (seed, seed + 1, ...) with the EN 50367 target mean force as uplift (the paper's Eq. 13), one job a run, spread over the workers."</p>
            {move || form_error.get().map(|e| view! { <p class="error" role="alert" data-testid="campaign-error">{e}</p> })}
            <Show when=move || runs.state.with(|s| s.total > 0)>
                <div class="progress">
                    <progress
                        data-testid="campaign-progress"
                        max=move || runs.state.with(|s| s.total)
                        value=move || runs.state.with(|s| s.done)
                    ></progress>
                    <span data-testid="campaign-progress-text">{move || runs.state.with(|s| format!("{} of {} runs", s.done, s.total))}</span>
                </div>
            </Show>
            {move || runs.state.with(|s| (!s.failures.is_empty()).then(|| view! {
                <p class="error" role="alert" data-testid="campaign-failures">{format!("{} runs failed; the first: {}", s.failures.len(), s.failures[0])}</p>
            }))}
            {move || runs.state.with(|s| (s.done > 0).then(|| {
                let rows = s.speeds.iter().map(|r| {
                    let b = r.std_boxplot();
                    let ideal = r.ideal.map_or("-".to_owned(), |i| format!("{:.1}", i.std_n));
                    let limit = r.ideal.map_or("-".to_owned(), |i| format!("{:.1}", 0.3 * i.mean_n));
                    view! {
                        <tr>
                            <td>{r.speed_kmh}</td>
                            <td>{r.samples.len()}</td>
                            <td>{ideal}</td>
                            <td>{b.as_ref().map_or("-".to_owned(), |b| format!("{:.1}", b.median))}</td>
                            <td>{b.as_ref().map_or("-".to_owned(), |b| format!("{:.1}-{:.1}", b.q1, b.q3))}</td>
                            <td>{limit}</td>
                            <td>{format!("{:.0} %", 100.0 * r.share_meeting_en50367())}</td>
                        </tr>
                    }
                }).collect_view();
                view! {
                    <table class="criteria" data-testid="campaign-table">
                        <tr><th>"speed (km/h)"</th><th>"samples"</th><th>"ideal std (N)"</th><th>"median std (N)"</th><th>"IQR (N)"</th><th>"0.3 Fm (N)"</th><th>"meeting EN 50367"</th></tr>
                        {rows}
                    </table>
                    <div class="controls">
                        <button data-testid="campaign-csv" on:click=csv>"Runs as CSV"</button>
                        <button data-testid="campaign-png" on:click=move |_| export::save_plot(box_canvas, "campaign-boxplots.png")>"Boxplots as PNG"</button>
                    </div>
                }
            }))}
            <canvas node_ref=box_canvas width="1100" height="380" data-testid="campaign-boxplots" class:hidden=move || runs.state.with(|s| s.done == 0)></canvas>
            <canvas node_ref=pdf_canvas width="1100" height="340" data-testid="campaign-pdfs" class:hidden=move || runs.state.with(|s| s.done == 0)></canvas>
        </section>
    }
}
