//! A drop zone for a measurement file: a file dropped on it, or chosen with its picker, is imported into the
//! session ([`super::data_view::load`]); it takes the keyboard's focus, and Enter or Space opens the picker.
//! The Data and Residual views both have one.

use leptos::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{DragEvent, HtmlInputElement};

use super::data_view::load;
use super::Shared;

#[component]
pub fn DropZone(
    #[prop(into)] testid: String,
    #[prop(into)] input_testid: String,
    /// What the zone is for, as a screen reader announces it.
    label: &'static str,
    /// The picker's label.
    picker: &'static str,
    /// A one-line zone (the Residual view's) rather than the Data view's large one.
    #[prop(optional)]
    compact: bool,
    /// What stands above the picker, and below it.
    children: Children,
    #[prop(optional)] below: Option<Children>,
) -> impl IntoView {
    let shared = expect_context::<Shared>();
    let (hover, set_hover) = signal(false);
    let input = NodeRef::<leptos::html::Input>::new();
    let on_drop = move |ev: DragEvent| {
        ev.prevent_default();
        set_hover.set(false);
        if let Some(file) = ev.data_transfer().and_then(|dt| dt.files()).and_then(|f| f.get(0)) {
            load(shared, file);
        }
    };
    let on_pick = move |ev: leptos::ev::Event| {
        let element: HtmlInputElement = ev.target().expect("change has a target").unchecked_into();
        if let Some(file) = element.files().and_then(|f| f.get(0)) {
            load(shared, file);
        }
        element.set_value("");
    };
    // Keys typed in the zone's own controls (its file input, its buttons) are theirs.
    let on_key = move |ev: leptos::ev::KeyboardEvent| {
        let on_zone = ev.target().zip(ev.current_target()).is_some_and(|(t, c)| t == c);
        if on_zone && (ev.key() == "Enter" || ev.key() == " ") {
            ev.prevent_default();
            if let Some(i) = input.get_untracked() {
                i.click();
            }
        }
    };
    view! {
        <div
            class="dropzone"
            class:compact=compact
            class:hover=hover
            data-testid=testid
            on:dragover=move |ev: DragEvent| {
                ev.prevent_default();
                set_hover.set(true);
            }
            on:dragleave=move |_| set_hover.set(false)
            on:drop=on_drop
            tabindex="0"
            role="group"
            aria-label=label
            on:keydown=on_key
        >
            {children()}
            <label class="picker">
                {picker}
                <input type="file" accept=".csv,.tsv,.txt,.dat,text/plain" data-testid=input_testid node_ref=input on:change=on_pick />
            </label>
            {below.map(|b| b())}
        </div>
    }
}
