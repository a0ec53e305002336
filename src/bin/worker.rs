//! The web worker's WebAssembly entry: every message is a job for `cwi_lab::jobs::handle_message`.

#[cfg(target_arch = "wasm32")]
fn main() {
    cwi_lab::app::worker::start();
}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    eprintln!("the worker runs in the browser, started by the dashboard");
}
