//! The tuner as a desktop window: `cargo run --release`.
//!
//! `BIPED_SMOKE=DIR` makes it the desktop smoke test's subject (scripts/desktop-smoke.sh): after
//! [`SMOKE_AFTER_S`] seconds it writes DIR/desktop.png (its own screenshot), DIR/layout.json
//! (what `window.biped.layout()` answers in the browser) and DIR/state.json, then closes.
#![forbid(unsafe_code)]

#[cfg(not(target_arch = "wasm32"))]
fn main() -> eframe::Result {
    quiet_x11_vulkan();
    env_logger::init();
    let options = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_title("Compliant biped — tuner")
            .with_inner_size([1400.0, 900.0]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    let smoke = std::env::var_os("BIPED_SMOKE").map(std::path::PathBuf::from);
    eframe::run_native(
        "biped-tuner",
        options,
        Box::new(|cc| {
            let why = "the desktop build draws with wgpu".to_string();
            let app = biped::app::TunerApp::new(cc, why);
            Ok(match smoke {
                Some(dir) => Box::new(smoke::Smoke::new(app, dir)),
                None => Box::new(app),
            })
        }),
    )
}

/// Mesa's Vulkan device-selection layer opens a Wayland connection to order the GPUs, and
/// libwayland prints "XDG_RUNTIME_DIR is invalid or not set" for each try when there is no
/// runtime folder (an X11 session over ssh, Xvfb). Without Wayland the layer has nothing to
/// order by, so it is switched off there (`NODEVICE_SELECT`, Mesa's own switch); wgpu still
/// picks the adapter.
#[cfg(not(target_arch = "wasm32"))]
fn quiet_x11_vulkan() {
    let var = |k: &str| std::env::var_os(k).is_some_and(|v| !v.is_empty());
    if !var("XDG_RUNTIME_DIR") && !var("WAYLAND_DISPLAY") && !var("NODEVICE_SELECT") {
        // Before any thread is started: nothing else reads the environment yet.
        std::env::set_var("NODEVICE_SELECT", "1");
    }
}

/// How long the smoke test lets the tuner run before its screenshot, s.
#[cfg(not(target_arch = "wasm32"))]
const SMOKE_AFTER_S: f64 = 5.0;

#[cfg(not(target_arch = "wasm32"))]
mod smoke {
    use super::SMOKE_AFTER_S;
    use biped::app::TunerApp;
    use eframe::egui::{self, ColorImage, ViewportCommand};
    use eframe::App;
    use std::path::PathBuf;
    use std::sync::mpsc::{channel, Receiver};
    use std::sync::Arc;

    /// The tuner, which after [`SMOKE_AFTER_S`] takes its screenshot, writes its reports and
    /// closes.
    pub struct Smoke {
        app: TunerApp,
        dir: PathBuf,
        /// The screenshot, once asked for.
        shot: Option<Receiver<Arc<ColorImage>>>,
    }

    impl Smoke {
        pub fn new(app: TunerApp, dir: PathBuf) -> Self {
            Self {
                app,
                dir,
                shot: None,
            }
        }

        /// Writes the screenshot and the reports; the first failure is the error.
        fn write(&mut self, image: &ColorImage) -> Result<(), SmokeError> {
            let dir = self.dir.clone();
            let err = |file: &'static str| {
                let dir = dir.clone();
                move |e: Box<dyn std::error::Error + Send + Sync>| SmokeError {
                    dir,
                    file,
                    message: e.to_string(),
                }
            };
            std::fs::create_dir_all(&self.dir).map_err(|e| err("(the folder)")(e.into()))?;
            let layout = serde_json::to_string_pretty(&self.app.screen.report.info())
                .map_err(|e| err("layout.json")(e.into()))?;
            let state = serde_json::to_string_pretty(&self.app.state())
                .map_err(|e| err("state.json")(e.into()))?;
            std::fs::write(self.dir.join("layout.json"), layout)
                .map_err(|e| err("layout.json")(e.into()))?;
            std::fs::write(self.dir.join("state.json"), state)
                .map_err(|e| err("state.json")(e.into()))?;
            let file = std::fs::File::create(self.dir.join("desktop.png"))
                .map_err(|e| err("desktop.png")(e.into()))?;
            let [w, h] = image.size;
            let mut png = png::Encoder::new(std::io::BufWriter::new(file), w as u32, h as u32);
            png.set_color(png::ColorType::Rgba);
            png.set_depth(png::BitDepth::Eight);
            png.write_header()
                .and_then(|mut out| out.write_image_data(image.as_raw()))
                .map_err(|e| err("desktop.png")(e.into()))
        }
    }

    /// A smoke report that could not be written.
    #[derive(Debug, thiserror::Error)]
    #[error("smoke: {}: {file}: {message}", dir.display())]
    pub struct SmokeError {
        dir: PathBuf,
        file: &'static str,
        message: String,
    }

    impl App for Smoke {
        fn logic(&mut self, ctx: &egui::Context, frame: &mut eframe::Frame) {
            self.app.logic(ctx, frame);
        }

        fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
            self.app.ui(ui, frame);
            let ctx = ui.ctx().clone();
            match &self.shot {
                None if ctx.input(|i| i.time) >= SMOKE_AFTER_S => {
                    let (tx, rx) = channel();
                    ctx.request_screenshot(move |image| {
                        let _ = tx.send(image);
                    });
                    self.shot = Some(rx);
                }
                Some(rx) => {
                    if let Ok(image) = rx.try_recv() {
                        if let Err(e) = self.write(&image) {
                            eprintln!("{e}");
                        }
                        ctx.send_viewport_cmd(ViewportCommand::Close);
                    }
                }
                None => {}
            }
            ctx.request_repaint();
        }

        fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
            self.app.clear_color(visuals)
        }
    }
}

#[cfg(target_arch = "wasm32")]
fn main() {
    // The browser build is a library (src/web.rs), started from index.html.
}
