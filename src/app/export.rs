//! Downloads: text (CSV, JSON) and canvas images, through an object URL and a temporary link.

use wasm_bindgen::JsCast;
use web_sys::{Blob, BlobPropertyBag, HtmlAnchorElement, HtmlCanvasElement, Url};

fn click_link(href: &str, file_name: &str) -> Result<(), String> {
    let document = web_sys::window().and_then(|w| w.document()).ok_or("no document")?;
    let a: HtmlAnchorElement =
        document.create_element("a").map_err(|e| format!("{e:?}"))?.dyn_into().map_err(|_| "not an anchor")?;
    a.set_href(href);
    a.set_download(file_name);
    a.click();
    Ok(())
}

/// Offers `text` as a file download.
pub fn download_text(file_name: &str, mime: &str, text: &str) -> Result<(), String> {
    let parts = js_sys::Array::of1(&text.into());
    let options = BlobPropertyBag::new();
    options.set_type(mime);
    let blob = Blob::new_with_str_sequence_and_options(&parts, &options).map_err(|e| format!("{e:?}"))?;
    let url = Url::create_object_url_with_blob(&blob).map_err(|e| format!("{e:?}"))?;
    let result = click_link(&url, file_name);
    Url::revoke_object_url(&url).ok();
    result
}

/// The "as PNG" action of a view's plot: offers the canvas (if drawn) as `file_name`, errors to the console.
pub fn save_plot(canvas: leptos::prelude::NodeRef<leptos::html::Canvas>, file_name: &str) {
    use leptos::prelude::GetUntracked;
    if let Some(c) = canvas.get_untracked() {
        if let Err(e) = download_png(file_name, &c) {
            web_sys::console::error_1(&e.into());
        }
    }
}

/// Offers a canvas as a PNG download.
pub fn download_png(file_name: &str, canvas: &HtmlCanvasElement) -> Result<(), String> {
    let url = canvas.to_data_url_with_type("image/png").map_err(|e| format!("{e:?}"))?;
    click_link(&url, file_name)
}
