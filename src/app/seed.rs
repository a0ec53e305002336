//! A seed field's "new seed" button: a seed drawn from the browser's randomness (getrandom, which asks
//! `crypto.getRandomValues`), written into the field, so the run it starts is seeded like any other, shown and
//! kept with the view's inputs, and can be repeated.

use leptos::prelude::*;

/// Largest seed drawn: small enough to read and type back (every seed field takes any 64-bit integer).
const MAX_DRAWN: u64 = 999_999_999;

/// A fresh seed, or why the browser gave none.
pub fn fresh_seed() -> Result<u64, String> {
    let mut bytes = [0u8; 8];
    getrandom::fill(&mut bytes).map_err(|e| format!("the browser's randomness is not available: {e}"))?;
    Ok(u64::from_le_bytes(bytes) % (MAX_DRAWN + 1))
}

/// The button beside a seed field `value`; `error` gets the reason when the browser has no randomness.
#[component]
pub fn NewSeedButton(
    #[prop(into)] testid: String,
    value: RwSignal<String>,
    error: WriteSignal<Option<String>>,
) -> impl IntoView {
    let draw = move |_| match fresh_seed() {
        Ok(seed) => value.set(seed.to_string()),
        Err(e) => error.set(Some(e)),
    };
    view! {
        <button type="button" class="small" data-testid=testid title="draw a new seed from the browser's randomness" on:click=draw>"new seed"</button>
    }
}
