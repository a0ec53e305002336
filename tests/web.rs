//! Browser tests (wasm-bindgen-test in headless Chromium): the app mounts and shows every pipeline stage,
//! and the import the worker runs behaves in wasm32 exactly as natively.
#![cfg(target_arch = "wasm32")]

use cwi_lab::io::{import_text, ImportSettings};
use cwi_lab::view_state::stages::Stage;
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
fn the_app_mounts_with_a_button_per_stage_and_the_data_view() {
    leptos::mount::mount_to_body(cwi_lab::app::App);
    let document = web_sys::window().unwrap().document().unwrap();
    for stage in Stage::ALL {
        let selector = format!("[data-testid=nav-{}]", stage.slug());
        let button = document.query_selector(&selector).unwrap().unwrap_or_else(|| panic!("no {selector}"));
        assert_eq!(button.text_content().unwrap(), stage.title());
    }
    assert!(document.query_selector("[data-testid=dropzone]").unwrap().is_some());
    let input = document.query_selector("[data-testid=file-input]").unwrap().unwrap();
    assert_eq!(input.unchecked_into::<web_sys::HtmlInputElement>().type_(), "file");
}

#[wasm_bindgen_test]
fn import_in_wasm_matches_the_native_numbers() {
    let text = "chainage_km\theight_m\n0.00000\t5.30010\n0.00025\t5.30120\n0.00050\t5.29980\n0.00075\t5.30000\n";
    let r = import_text("w.tsv", text, &ImportSettings::default()).unwrap();
    assert_eq!(r.report.samples, 4);
    assert!((r.dx_m - 0.25).abs() < 1e-12);
    assert!((r.nominal_height_m - 5.30005).abs() < 1e-12);
}

#[wasm_bindgen_test]
fn noise_is_bit_identical_to_native() {
    // The same golden bits as the native test in src/signal/noise.rs.
    let mut a = vec![0.0; 1001];
    cwi_lab::signal::noise::standard_normal_into(1, 3, &mut a);
    assert_eq!([a[0].to_bits(), a[1000].to_bits()], [13825834534175403803, 4607174251438192575]);
}
