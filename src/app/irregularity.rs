//! The choice of contact-wire irregularity shared by the Catenary and Dynamics views: none (the ideal
//! catenary), a sample of the PSD view's fit, or a sample of the paper's Table 1.

use leptos::prelude::*;

use super::Shared;
use crate::signal::powerlaw::PowerLawPsd;

/// Where the irregularity comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Source {
    Ideal,
    Fit,
    Table1,
}

impl Source {
    pub fn value(self) -> &'static str {
        match self {
            Source::Ideal => "none",
            Source::Fit => "fit",
            Source::Table1 => "song2020",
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
        }
    }
}

/// The irregularity a view runs with: the user's choice, or by default the PSD view's fit once there is one,
/// else `fallback`.
pub fn chosen(shared: Shared, value: RwSignal<Option<Source>>, fallback: Source) -> Source {
    let has_fit = shared.session.with_untracked(|s| s.fit.is_some());
    value.get_untracked().unwrap_or(if has_fit { Source::Fit } else { fallback })
}

/// A labelled select of the three sources showing `value` (its default as [`chosen`] gives it), writing the
/// choice to `value`.
#[component]
pub fn SourceSelect(#[prop(into)] testid: String, value: RwSignal<Option<Source>>, fallback: Source) -> impl IntoView {
    let session = expect_context::<Shared>().session;
    let has_fit = move || session.with(|s| s.fit.is_some());
    let current = move || value.get().unwrap_or(if has_fit() { Source::Fit } else { fallback });
    let choices = [
        (Source::Ideal, "none (the ideal catenary)"),
        (Source::Fit, "a sample of the PSD view's fit"),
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
            "irregularity "
            <select data-testid=testid on:change=on_change prop:value=move || current().value()>
                {choices
                    .into_iter()
                    .map(|(s, label)| {
                        let disabled = move || s == Source::Fit && !has_fit();
                        view! { <option value=s.value() selected=move || s == current() disabled=disabled>{label}</option> }
                    })
                    .collect_view()}
            </select>
        </label>
    }
}
