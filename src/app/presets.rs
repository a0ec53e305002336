//! Selects of named presets (catenaries, pantographs), showing and writing a form's value; the catenary
//! select also offers the corrected model once one has been taken from the Residual view.

use leptos::prelude::*;

use super::Shared;
use crate::catenary::{CatenaryDesign, PRESET_NAMES};

/// The catenary choice that stands for the corrected model taken from the Residual view.
pub const MODEL_CHOICE: &str = "corrected-model";

/// The design a catenary choice names: a preset, or the corrected model's design.
pub fn design_of(shared: Shared, choice: &str) -> Result<CatenaryDesign, String> {
    if choice == MODEL_CHOICE {
        return shared.session.with_untracked(|s| s.model.as_ref().map(|m| m.design.clone())).ok_or_else(|| {
            "no corrected model: diagnose a record in the Residual view and take its model, or choose a preset"
                .to_owned()
        });
    }
    CatenaryDesign::preset(choice).map_err(|e| e.to_string())
}

/// How the corrected model is named in a select: the record it came from and the design it corrects.
pub fn model_label(shared: Shared) -> Option<String> {
    shared.session.with(|s| s.model.as_ref().map(|m| format!("corrected model ({} against {})", m.record, m.declared)))
}

#[component]
pub fn PresetSelect(
    #[prop(into)] testid: String,
    names: &'static [&'static str],
    value: RwSignal<String>,
) -> impl IntoView {
    view! {
        <select data-testid=testid on:change=move |ev| value.set(event_target_value(&ev)) prop:value=move || value.get()>
            {names.iter().map(|&n| view! { <option value=n selected=move || value.get() == n>{n}</option> }).collect_view()}
        </select>
    }
}

/// The catenary presets and, once one is taken, the corrected model.
#[component]
pub fn CatenarySelect(#[prop(into)] testid: String, value: RwSignal<String>) -> impl IntoView {
    let shared = expect_context::<Shared>();
    view! {
        <select data-testid=testid on:change=move |ev| value.set(event_target_value(&ev)) prop:value=move || value.get()>
            {PRESET_NAMES.iter().map(|&n| view! { <option value=n selected=move || value.get() == n>{n}</option> }).collect_view()}
            {move || model_label(shared).map(|label| view! {
                <option value=MODEL_CHOICE selected=move || value.get() == MODEL_CHOICE>{label}</option>
            })}
        </select>
    }
}
