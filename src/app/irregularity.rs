//! The choice of contact-wire irregularity shared by the Samples, Catenary, Dynamics and Campaign views: none
//! (the ideal catenary), a sample of the PSD view's fit, of the corrected model's PSD, or of the paper's
//! Table 1.

use leptos::prelude::*;

use super::Shared;
use crate::signal::powerlaw::PowerLawPsd;

/// Where the irregularity comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Source {
    Ideal,
    Fit,
    Table1,
    /// The PSD of what the corrected model leaves stochastic (the Residual view).
    Model,
}

impl Source {
    pub fn value(self) -> &'static str {
        match self {
            Source::Ideal => "none",
            Source::Fit => "fit",
            Source::Table1 => "song2020",
            Source::Model => "model",
        }
    }

    /// The PSD to sample (`None`: the ideal catenary), or why there is none.
    pub fn psd(self, shared: Shared) -> Result<Option<PowerLawPsd>, String> {
        match self {
            Source::Ideal => Ok(None),
            Source::Table1 => Ok(Some(PowerLawPsd::song2020())),
            Source::Fit => shared
                .session
                .with_untracked(|s| s.fit.as_ref().map(|f| f.power_law()))
                .map(Some)
                .ok_or_else(|| "no fitted PSD yet: fit one in the PSD view, or choose Table 1".to_owned()),
            Source::Model => match shared.session.with_untracked(|s| s.model.as_ref().map(|m| m.psd.clone())) {
                Some(Some(psd)) => Ok(Some(psd)),
                Some(None) => Err("the corrected model has no PSD (its record was too short for a spectrum): \
                                   choose the fit or Table 1"
                    .to_owned()),
                None => {
                    Err("no corrected model: take one from the Residual view, or choose the fit or Table 1".to_owned())
                }
            },
        }
    }
}

/// The irregularity a view runs with: the user's choice, or by default the corrected model's PSD once one is
/// taken, else the PSD view's fit once there is one, else `fallback`.
pub fn chosen(shared: Shared, value: RwSignal<Option<Source>>, fallback: Source) -> Source {
    value.get_untracked().unwrap_or_else(|| shared.session.with_untracked(|s| default_source(s, fallback)))
}

fn default_source(s: &crate::view_state::session::Session, fallback: Source) -> Source {
    if s.model.as_ref().is_some_and(|m| m.psd.is_some()) {
        Source::Model
    } else if s.fit.is_some() {
        Source::Fit
    } else {
        fallback
    }
}

/// A labelled select of the three sources showing `value` (its default as [`chosen`] gives it), writing the
/// choice to `value`.
#[component]
pub fn SourceSelect(
    #[prop(into)] testid: String,
    value: RwSignal<Option<Source>>,
    fallback: Source,
    /// Whether "none" (the ideal catenary) is a choice: not where a PSD is sampled for its own sake.
    #[prop(default = true)]
    ideal: bool,
    #[prop(default = "irregularity ")] label: &'static str,
) -> impl IntoView {
    let session = expect_context::<Shared>().session;
    let has_fit = move || session.with(|s| s.fit.is_some());
    let has_model = move || session.with(|s| s.model.as_ref().is_some_and(|m| m.psd.is_some()));
    let current = move || value.get().unwrap_or_else(|| session.with(|s| default_source(s, fallback)));
    let choices = [
        (Source::Ideal, "none (the ideal catenary)"),
        (Source::Fit, "a sample of the PSD view's fit"),
        (Source::Model, "a sample of the corrected model's PSD"),
        (Source::Table1, "a sample of the paper's Table 1"),
    ];
    let on_change = move |ev| {
        let v = event_target_value(&ev);
        if let Some(&(s, _)) = choices.iter().find(|(s, _)| s.value() == v) {
            value.set(Some(s));
        }
    };
    view! {
        <label>
            {label}
            <select data-testid=testid on:change=on_change prop:value=move || current().value()>
                {choices
                    .into_iter()
                    .filter(move |(s, _)| ideal || *s != Source::Ideal)
                    .map(|(s, label)| {
                        let disabled = move || (s == Source::Fit && !has_fit()) || (s == Source::Model && !has_model());
                        view! { <option value=s.value() selected=move || s == current() disabled=disabled>{label}</option> }
                    })
                    .collect_view()}
            </select>
        </label>
    }
}
