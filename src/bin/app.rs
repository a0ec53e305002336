//! The dashboard's WebAssembly entry: it only mounts the app (see `cwi_lab::app`).

#[cfg(target_arch = "wasm32")]
fn main() {
    cwi_lab::app::start();
}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    eprintln!("the dashboard runs in the browser: `make serve`");
}
