//! Inside a web worker: answer each job message with `jobs::handle_message`.

use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{DedicatedWorkerGlobalScope, MessageEvent};

use crate::jobs;

/// The message a worker posts once it can take jobs (messages sent before that would be lost).
pub const READY: &str = "ready";

pub fn start() {
    console_error_panic_hook::set_once();
    let scope: DedicatedWorkerGlobalScope = js_sys::global().unchecked_into();
    let reply_scope = scope.clone();
    let on_message = Closure::<dyn Fn(MessageEvent)>::new(move |event: MessageEvent| {
        let data = event.data();
        // A request is its JSON text, or [text, Float64Array] when large numbers travel beside it.
        let (request, numbers) = match data.as_string() {
            Some(text) => (text, None),
            None if js_sys::Array::is_array(&data) => {
                let parts: js_sys::Array = data.unchecked_into();
                let text = parts.get(0).as_string().unwrap_or_else(|| "not a job".to_owned());
                (text, Some(js_sys::Float64Array::new(&parts.get(1)).to_vec()))
            }
            None => ("not a job".to_owned(), None),
        };
        let clock = js_sys::Reflect::get(&js_sys::global(), &"performance".into())
            .ok()
            .and_then(|p| p.dyn_into::<web_sys::Performance>().ok());
        let (reply, payload) = jobs::handle_message_parts(&request, numbers, || clock.as_ref().map(|p| p.now()));
        // A failed post means the page is gone; there is nobody left to tell.
        match payload {
            None => {
                let _ = reply_scope.post_message(&JsValue::from_str(&reply));
            }
            Some(numbers) => {
                // [json, Float64Array], the array's buffer transferred rather than copied.
                let array = js_sys::Float64Array::from(numbers.as_slice());
                let message = js_sys::Array::of2(&JsValue::from_str(&reply), &array);
                let transfer = js_sys::Array::of1(&array.buffer());
                let _ = reply_scope.post_message_with_transfer(&message, &transfer);
            }
        }
    });
    scope.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    on_message.forget();
    let _ = scope.post_message(&JsValue::from_str(READY));
}
