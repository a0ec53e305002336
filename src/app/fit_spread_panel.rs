//! The Campaign view's fit uncertainty: the shown campaign's samples, run on the PSD view's fit, run again with
//! their seeds on draws from the fit's 95 % bounds, and per speed each quantity's mean with its interval from the
//! phases alone and with the fit's uncertainty, and the split of its spread ([`crate::campaign::fit_spread`], as
//! `cwi campaign --fit-uncertainty` with a fit JSON that holds no bootstrap).

use leptos::prelude::*;

use super::tracked::TrackedRun;
use super::Shared;
use crate::campaign::fit_spread::{FitSpread, FitUncertainty, ShareSpread, SAMPLES_PER_PSD};
use crate::campaign::{CampaignPlan, Collected, Quantity, RunKey, RunStats};
use crate::signal::fit_uncertainty::draws_from_bounds;
use crate::view_state::kept::KeptSpread;

/// PSDs drawn from the fit's bounds, and their seed.
const DRAWS: usize = 200;
const DRAW_SEED: u64 = 1;

/// The fit's uncertainty under way or done: the plan (with the fit's sample), the campaign's own results and
/// the drawn runs' so far.
#[derive(Debug, Clone, PartialEq)]
pub struct SpreadState {
    pub plan: CampaignPlan,
    pub fitted: Collected,
    pub drawn: Collected,
    pub done: usize,
    pub total: usize,
    pub error: Option<String>,
}

impl SpreadState {
    pub fn spread(&self) -> Option<FitSpread> {
        let fit = self.plan.fit_uncertainty.as_ref()?;
        Some(FitSpread::of(fit, &self.fitted, &self.drawn)).filter(|s| !s.speeds.is_empty())
    }
}

#[derive(Clone, Copy)]
pub struct SpreadRuns {
    pub state: RwSignal<Option<SpreadState>>,
    run: TrackedRun,
}

impl SpreadRuns {
    pub fn new() -> Self {
        SpreadRuns { state: RwSignal::new(None), run: TrackedRun::new() }
    }

    pub fn running(&self) -> bool {
        self.state.with(|s| s.as_ref().is_some_and(|s| s.done < s.total && s.error.is_none()))
    }

    /// Runs `plan`'s samples (whose own results are `fitted`) again on `fit`'s PSDs.
    pub fn start(&self, shared: Shared, plan: CampaignPlan, fitted: Collected, fit: FitUncertainty) {
        let plan = CampaignPlan { fit_uncertainty: Some(fit), ..plan };
        let drawn = Collected { speeds: plan.empty_results(), failures: Vec::new() };
        let requests = match plan.drawn_runs() {
            Ok(r) => r,
            Err(e) => {
                let error = Some(e.to_string());
                return self.state.set(Some(SpreadState { plan, fitted, drawn, done: 0, total: 0, error }));
            }
        };
        self.run.cancel(shared);
        let current = self.run.begin();
        let state = self.state;
        state.set(Some(SpreadState { plan, fitted, drawn, done: 0, total: requests.len(), error: None }));
        let take = move |results: Vec<(RunKey, Result<RunStats, String>)>| {
            state.update(|s| {
                let Some(s) = s.as_mut() else { return };
                s.done += results.len();
                for (key, stats) in results {
                    s.drawn.add(&s.plan, key, stats);
                }
            });
        };
        if let Err(e) = self.run.start_batches(shared, current, requests, |key| key.speed, take) {
            state.update(|s| s.iter_mut().for_each(|s| s.error = Some(e.clone())));
        }
    }

    /// A finished run, as a project keeps it.
    pub fn kept(&self) -> Option<KeptSpread> {
        self.state.with_untracked(|s| {
            let s = s.as_ref().filter(|s| s.total > 0 && s.done >= s.total && s.error.is_none())?;
            Some(KeptSpread { plan: s.plan.clone(), drawn: s.drawn.clone(), runs: s.total })
        })
    }

    /// Changes when what [`SpreadRuns::kept`] gives would.
    pub fn kept_key(&self) -> Option<(usize, usize)> {
        self.state.with(|s| s.as_ref().filter(|s| s.done >= s.total && s.error.is_none()).map(|s| (s.done, s.total)))
    }

    /// Shows a kept run again beside its campaign's results (`fitted`).
    pub fn restore(&self, kept: KeptSpread, fitted: Collected) {
        self.run.stop();
        let KeptSpread { plan, drawn, runs } = kept;
        self.state.set(Some(SpreadState { plan, fitted, drawn, done: runs, total: runs, error: None }));
    }

    /// The campaign plan this run's plan extends (the same without the fit's sample).
    pub fn of_campaign(plan: &CampaignPlan) -> CampaignPlan {
        CampaignPlan { fit_uncertainty: None, ..plan.clone() }
    }

    pub fn cancel(&self, shared: Shared) {
        self.run.cancel(shared);
        self.state.update(|s| {
            if let Some(s) = s.as_mut().filter(|s| s.done < s.total) {
                s.error = Some(format!(
                    "cancelled after {} of {} runs; the table is of the samples run both ways",
                    s.done, s.total
                ));
            }
        });
    }
}

/// The fit's sample the panel draws: [`DRAWS`] draws from the PSD view's fit's bounds, or why there is none.
fn fit_sample(shared: Shared, plan: &CampaignPlan) -> Result<FitUncertainty, String> {
    shared.session.with_untracked(|s| {
        let fit = s.fit.as_ref().ok_or("no fitted PSD: fit one in the PSD view and run the campaign on it")?;
        if fit.power_law() != plan.psd {
            return Err(
                "this campaign's samples are not of the PSD view's fit (Table 1, the corrected model's PSD, or \
                        a fit edited since): run it on the fit to carry the fit's uncertainty"
                    .to_owned(),
            );
        }
        let members = draws_from_bounds(&fit.fits, &fit.settings.bounds, fit.settings.scale, DRAWS, DRAW_SEED)
            .map_err(|e| e.to_string())?;
        Ok(FitUncertainty {
            members,
            samples_per_psd: SAMPLES_PER_PSD,
            source: format!("{DRAWS} draws from the PSD view's fit's 95 % bounds (seed {DRAW_SEED})"),
        })
    })
}

/// Per speed, for sigma, Fmax, Fsmax and Fsmin: the mean with both intervals, the split of a sample's spread,
/// and the share worse than ideal with both intervals.
fn spread_table(spread: &FitSpread) -> impl IntoView {
    let interval = |(lo, hi): (f64, f64)| format!("{lo:.2} to {hi:.2}");
    let share = |w: Option<ShareSpread>| {
        w.map_or(("-".to_owned(), "-".to_owned()), |w| {
            let pct = |v: f64| format!("{:.0}", 100.0 * v);
            (
                format!("{} % ({} to {} %)", pct(w.phase.share), pct(w.phase.lo), pct(w.phase.hi)),
                format!("{} to {} %", pct(w.fit_lo), pct(w.fit_hi)),
            )
        })
    };
    let rows = spread
        .speeds
        .iter()
        .flat_map(|s| {
            [Quantity::Sigma, Quantity::Fmax, Quantity::Fsmax, Quantity::Fsmin].into_iter().filter_map(move |q| {
                let x = s.quantity(q)?;
                let (phase_share, fit_share) = share(x.worse_than_ideal);
                Some(view! {
                    <tr>
                        <td>{s.speed_kmh}</td>
                        <td>{q.title()}</td>
                        <td>{format!("{:.2}", x.mean)}</td>
                        <td>{interval(x.phase_interval)}</td>
                        <td>{interval(x.fit_interval)}</td>
                        <td>{format!("{:.2} / {:.2}", x.std_fit, x.std_phase)}</td>
                        <td>{format!("{:.1} %", 100.0 * x.fit_share)}</td>
                        <td>{phase_share}</td>
                        <td>{fit_share}</td>
                    </tr>
                })
            })
        })
        .collect_view();
    view! {
        <table class="criteria" data-testid="fit-spread-table">
            <tr>
                <th>"speed (km/h)"</th><th>"quantity (N)"</th><th>"mean"</th><th>"95 %: phases alone"</th>
                <th>"95 %: with the fit"</th><th>"sd: fit / phases"</th><th>"fit's share of the variance"</th>
                <th>"worse than ideal (phases alone)"</th><th>"worse than ideal: with the fit"</th>
            </tr>
            {rows}
        </table>
    }
}

/// The panel under the campaign's results: the button, the progress and the table.
#[component]
pub fn FitSpreadPanel() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let spread = shared.fit_spread;
    let campaign = shared.campaign;
    // The shown campaign, when it is finished: what the fit's uncertainty starts from.
    let finished = move || {
        campaign.state.with(|s| {
            let s = s.shown()?;
            let plan = s.plan.as_ref()?;
            (s.done >= s.total && s.cancelled.is_none()).then(|| (plan.clone(), s.results.clone()))
        })
    };
    let (note, set_note) = signal(None::<String>);
    let start = move |_| {
        let Some((plan, fitted)) = finished() else { return };
        match fit_sample(shared, &plan) {
            Ok(fit) => {
                set_note.set(None);
                spread.start(shared, plan, fitted, fit);
            }
            Err(e) => set_note.set(Some(e)),
        }
    };
    // That of another campaign than the one shown is not shown.
    let current = move || {
        spread.state.with(|m| {
            let m = m.as_ref()?;
            let shown = campaign.state.with(|s| s.shown().and_then(|s| s.plan.clone()));
            (shown.as_ref() == Some(&SpreadRuns::of_campaign(&m.plan))).then(|| m.clone())
        })
    };
    view! {
        <div class="controls">
            <button data-testid="fit-spread-run" on:click=start disabled=move || finished().is_none() || spread.running()>
                "Carry the fit's uncertainty"
            </button>
            <button data-testid="fit-spread-cancel" on:click=move |_| spread.cancel(shared) disabled=move || !spread.running()>"Cancel"</button>
        </div>
        <p class="hint">{format!("Runs this campaign's samples again, each with its own seed, on PSDs drawn from the fit's 95 % bounds ({DRAWS} draws, a and b correlated within a band; {SAMPLES_PER_PSD} consecutive samples a draw): the phases cancel in each pair's difference, so the spread the fit's uncertainty adds is measured even where it is small beside the phases'. Twice the campaign's sample runs; the command line's cwi psd --bootstrap resamples the record's spans instead.")}</p>
        {move || note.get().map(|n| view! { <p class="error" data-testid="fit-spread-note">{n}</p> })}
        {move || current().map(|m| {
            let status = match &m.error {
                Some(e) => e.clone(),
                None if m.done < m.total => format!("{} of {} runs", m.done, m.total),
                None => format!("{} runs done", m.total),
            };
            let failed = m.drawn.failures.len();
            view! {
                <p class="hint" data-testid="fit-spread-progress">{status}{(failed > 0).then(|| format!("; {failed} runs failed, kept out"))}</p>
                {m.spread().map(|s| spread_table(&s))}
            }
        })}
    }
}
