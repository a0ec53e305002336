//! A select of named presets (catenaries, pantographs), showing and writing a form's value.

use leptos::prelude::*;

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
