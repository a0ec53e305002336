//! A select of named presets (catenaries, pantographs), starting at the EN 50318 reference one.

use leptos::prelude::*;

#[component]
pub fn PresetSelect(
    #[prop(into)] testid: String,
    names: &'static [&'static str],
    set: WriteSignal<String>,
) -> impl IntoView {
    view! {
        <select data-testid=testid on:change=move |ev| set.set(event_target_value(&ev))>
            {names.iter().map(|&n| view! { <option value=n selected=n == "en50318">{n}</option> }).collect_view()}
        </select>
    }
}
