//! The Campaign view's comparison with the added-displacement shortcut: the shown TCUD campaign's samples run
//! again in the shortcut and the two hybrids (as `cwi campaign --compare-modes`), and per speed and quantity the
//! shortcut's error against TCUD, the samples whose EN 50367 verdict it changes, and its parts from the wire's
//! geometry and the droppers' static forces ([`crate::campaign::modes`]).

use leptos::prelude::*;

use super::tracked::TrackedRun;
use super::Shared;
use crate::campaign::modes::{ModeComparison, Part};
use crate::campaign::{CampaignPlan, Collected, RunKey, RunStats};
use crate::dynamics::run::RunRequest;
use crate::dynamics::IrregularityMode;
use crate::view_state::kept::KeptModes;

/// The modes run beside a TCUD campaign.
const OTHER_MODES: [IrregularityMode; 3] =
    [IrregularityMode::Displacement, IrregularityMode::TcudGeometry, IrregularityMode::TcudForces];

/// A comparison under way or done: the TCUD campaign's plan and results it compares with, and each other
/// mode's results so far.
#[derive(Debug, Clone, PartialEq)]
pub struct ModesState {
    pub plan: CampaignPlan,
    pub tcud: Collected,
    pub others: Vec<(IrregularityMode, Collected)>,
    pub done: usize,
    pub total: usize,
    pub error: Option<String>,
}

impl ModesState {
    /// The comparison over the samples that have run in TCUD and the shortcut so far.
    pub fn comparison(&self) -> Option<ModeComparison> {
        let runs: Vec<(IrregularityMode, &Collected)> = std::iter::once((IrregularityMode::Tcud, &self.tcud))
            .chain(self.others.iter().map(|(m, c)| (*m, c)))
            .collect();
        ModeComparison::of(&runs)
    }
}

#[derive(Clone, Copy)]
pub struct ModesRuns {
    pub state: RwSignal<Option<ModesState>>,
    run: TrackedRun,
}

impl ModesRuns {
    pub fn new() -> Self {
        ModesRuns { state: RwSignal::new(None), run: TrackedRun::new() }
    }

    pub fn running(&self) -> bool {
        self.state.with(|s| s.as_ref().is_some_and(|s| s.done < s.total && s.error.is_none()))
    }

    /// Runs `plan`'s samples (a TCUD campaign whose results are `tcud`) in the other three modes.
    pub fn start(&self, shared: Shared, plan: CampaignPlan, tcud: Collected) {
        let mut requests: Vec<(IrregularityMode, RunKey, RunRequest)> = Vec::new();
        for mode in OTHER_MODES {
            match (CampaignPlan { irregularity_mode: mode, ..plan.clone() }).runs() {
                Ok(runs) => {
                    requests.extend(runs.into_iter().filter(|(k, _)| k.sample.is_some()).map(|(k, r)| (mode, k, r)))
                }
                Err(e) => {
                    let error = Some(e.to_string());
                    let others = Vec::new();
                    return self.state.set(Some(ModesState { plan, tcud, others, done: 0, total: 0, error }));
                }
            }
        }
        // Each sample's three modes side by side, speed by speed: they step together in a job.
        requests.sort_by_key(|(m, k, _)| (k.speed, k.sample, OTHER_MODES.iter().position(|o| o == m)));
        self.run.cancel(shared);
        let current = self.run.begin();
        let state = self.state;
        let others = OTHER_MODES
            .iter()
            .map(|&m| (m, Collected { speeds: plan.empty_results(), failures: Vec::new() }))
            .collect();
        let total = requests.len();
        state.set(Some(ModesState { plan, tcud, others, done: 0, total, error: None }));
        let take = move |results: Vec<((IrregularityMode, RunKey), Result<RunStats, String>)>| {
            state.update(|s| {
                let Some(s) = s.as_mut() else { return };
                s.done += results.len();
                for ((mode, key), stats) in results {
                    if let Some((_, c)) = s.others.iter_mut().find(|(m, _)| *m == mode) {
                        c.add(&s.plan, key, stats);
                    }
                }
            });
        };
        let requests = requests.into_iter().map(|(m, k, r)| ((m, k), r)).collect();
        if let Err(e) = self.run.start_batches(shared, current, requests, |(_, key)| key.speed, take) {
            state.update(|s| s.iter_mut().for_each(|s| s.error = Some(e.clone())));
        }
    }

    /// A finished comparison, as a project keeps it.
    pub fn kept(&self) -> Option<KeptModes> {
        self.state.with_untracked(|s| {
            let s = s.as_ref().filter(|s| s.total > 0 && s.done >= s.total && s.error.is_none())?;
            Some(KeptModes { plan: s.plan.clone(), others: s.others.clone(), runs: s.total })
        })
    }

    /// Changes when what [`ModesRuns::kept`] gives would.
    pub fn kept_key(&self) -> Option<(usize, usize)> {
        self.state.with(|s| s.as_ref().filter(|s| s.done >= s.total && s.error.is_none()).map(|s| (s.done, s.total)))
    }

    /// Shows a kept comparison again beside its campaign's results (`tcud`).
    pub fn restore(&self, kept: KeptModes, tcud: Collected) {
        self.run.stop();
        let KeptModes { plan, others, runs } = kept;
        self.state.set(Some(ModesState { plan, tcud, others, done: runs, total: runs, error: None }));
    }

    pub fn cancel(&self, shared: Shared) {
        self.run.cancel(shared);
        self.state.update(|s| {
            if let Some(s) = s.as_mut().filter(|s| s.done < s.total) {
                s.error = Some(format!(
                    "cancelled after {} of {} runs; the table is of the samples run in every mode",
                    s.done, s.total
                ));
            }
        });
    }
}

/// The comparison's table: per speed and quantity, both modes' means, the shortcut's error and its parts.
fn comparison_table(c: &ModeComparison) -> impl IntoView {
    let part = Part::show_or_dash;
    let pct = |s: Option<f64>| s.map_or("-".to_owned(), |s| format!("{:.0} %", 100.0 * s));
    let rows = c
        .speeds
        .iter()
        .flat_map(|s| {
            s.quantities.iter().map(move |q| {
                view! {
                    <tr>
                        <td>{s.speed_kmh}</td>
                        <td>{q.quantity.title()}</td>
                        <td>{format!("{:.2}", q.tcud_mean)}</td>
                        <td>{format!("{:.2}", q.shortcut_mean)}</td>
                        <td>{format!("{:+.2} ± {:.2}", q.error_mean, q.error_std)}</td>
                        <td>{format!("{:+.2} ({})", q.worst_error, q.worst_sample)}</td>
                        <td>{format!("{:.2} %", q.mean_relative_error_percent)}</td>
                        <td>{format!("{} / {}", pct(q.tcud_worse_than_ideal), pct(q.shortcut_worse_than_ideal))}</td>
                        <td>{part(q.geometry)}</td>
                        <td>{part(q.forces)}</td>
                    </tr>
                }
            })
        })
        .collect_view();
    let verdicts = c.speeds.iter().map(|s| s.verdicts()).collect::<Vec<_>>().join(". ");
    view! {
        <table class="criteria" data-testid="modes-table">
            <tr>
                <th>"speed (km/h)"</th><th>"quantity (N)"</th><th>"TCUD mean"</th><th>"shortcut mean"</th>
                <th>"error, mean ± std"</th><th>"worst (sample)"</th><th>"mean |error| / TCUD"</th>
                <th>"worse than ideal: TCUD / shortcut"</th><th>"from the wire's geometry: mean (RMS)"</th><th>"from the dropper forces: mean (RMS)"</th>
            </tr>
            {rows}
        </table>
        <p class="hint" data-testid="modes-verdicts">{verdicts}"."</p>
    }
}

/// The panel under the campaign's results: the button, the progress and the table.
#[component]
pub fn ModesPanel() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let modes = shared.modes;
    let campaign = shared.campaign;
    // The shown campaign, when it is finished and a TCUD one: what a comparison starts from.
    let comparable = move || {
        campaign.state.with(|s| {
            let s = s.shown()?;
            let plan = s.plan.as_ref()?;
            (s.done >= s.total && s.cancelled.is_none() && plan.irregularity_mode == IrregularityMode::Tcud)
                .then(|| (plan.clone(), s.results.clone()))
        })
    };
    let start = move |_| {
        if let Some((plan, tcud)) = comparable() {
            modes.start(shared, plan, tcud);
        }
    };
    // A comparison of another campaign than the one shown is not shown.
    let current = move || {
        modes.state.with(|m| {
            let m = m.as_ref()?;
            let shown = campaign.state.with(|s| s.shown().and_then(|s| s.plan.clone()));
            (shown.as_ref() == Some(&m.plan)).then(|| m.clone())
        })
    };
    view! {
        <div class="controls">
            <button data-testid="modes-run" on:click=start disabled=move || comparable().is_none() || modes.running()>
                "Compare with the added-displacement shortcut"
            </button>
            <button data-testid="modes-cancel" on:click=move |_| modes.cancel(shared) disabled=move || !modes.running()>"Cancel the comparison"</button>
        </div>
        <p class="hint">"Runs this campaign's samples again with the irregularity added to the ideal catenary's static shape as a displacement, the ideal's dropper forces kept (the shortcut of earlier studies), and in the two hybrids that take the wire's geometry from one and the dropper forces from the other, so that the shortcut's error (shortcut minus TCUD) splits into its two parts: three times the campaign's sample runs (as cwi campaign --compare-modes)."</p>
        {move || current().map(|m| {
            let status = match &m.error {
                Some(e) => e.clone(),
                None if m.done < m.total => format!("{} of {} runs", m.done, m.total),
                None => format!("{} runs done", m.total),
            };
            let failed: usize = m.others.iter().map(|(_, c)| c.failures.len()).sum();
            view! {
                <p class="hint" data-testid="modes-progress">{status}{(failed > 0).then(|| format!("; {failed} runs failed, kept out"))}</p>
                {m.comparison().map(|c| comparison_table(&c))}
            }
        })}
    }
}
