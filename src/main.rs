//! The tuner as a desktop window: `cargo run --release`.
#![forbid(unsafe_code)]

#[cfg(not(target_arch = "wasm32"))]
fn main() -> eframe::Result {
    env_logger::init();
    let options = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_title("Compliant biped — tuner")
            .with_inner_size([1400.0, 900.0]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "biped-tuner",
        options,
        Box::new(|cc| {
            let why = "the desktop build draws with wgpu".to_string();
            Ok(Box::new(biped::app::TunerApp::new(cc, why)))
        }),
    )
}

#[cfg(target_arch = "wasm32")]
fn main() {
    // The browser build is a library (src/web.rs), started from index.html.
}
