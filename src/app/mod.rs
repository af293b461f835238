//! The tuner: one window (a browser canvas or a desktop window) with the walker drawn by our
//! renderer, the phase plot, the live plots, the parameter panel and the transport controls.
//!
//! Its rooms, lowest first (`tests/app_architecture.rs` checks that imports go one way):
//! - [`error`]: the one error type;
//! - [`session`] (the walk, its links and undo, messages, exports, what the window shows) and
//!   [`jobs`] (the background work: map, push test, fixed point) — no egui in either;
//! - [`tuner`] (the state of both and the logic of a frame that is not drawing), [`command`]
//!   (the actions keys, buttons and the JS API share), [`api`] (the JS API's typed answers);
//! - [`ui`]: the drawing;
//! - this module: the eframe app, which runs [`tuner::Tuner::logic`] in eframe's `logic()` and
//!   draws in `ui()`.

pub mod api;
pub mod command;
pub mod error;
pub mod jobs;
pub mod session;
pub mod tuner;
pub mod ui;

use crate::render::Renderer;
use eframe::egui;
use session::link_history::{Platform, UrlSync};
use tuner::Tuner;
use web_time::Instant;

/// The application: the tuner and its screen.
pub struct TunerApp {
    /// State and logic.
    pub tuner: Tuner,
    /// Drawing.
    pub screen: ui::Screen,
}

impl TunerApp {
    /// Creates the app from the page's fragment (or the paper preset).
    pub fn new(cc: &eframe::CreationContext<'_>, backend_reason: String) -> Self {
        let (renderer, backend) = match Renderer::install(cc) {
            Some((r, name)) => (Some(r), name),
            None => (None, "none".to_string()),
        };
        ui::install(&cc.egui_ctx);
        let mut app = Self::with(
            UrlSync::new(Platform::default()),
            session::library::platform_store(),
            backend,
            backend_reason,
            renderer,
        );
        let store =
            session::library::platform_store_for(session::prefs::STORE_KEY, "the preferences");
        app.tuner.prefs = session::prefs::Prefs::new(store);
        if let Some(e) = &app.tuner.prefs.load_error {
            app.tuner.messages.warn(e.clone());
        }
        ui::theme::follow(&cc.egui_ctx, app.tuner.prefs.theme());
        app
    }

    /// The app on an address bar and a library store of its own (the tests), drawing with
    /// `renderer`.
    pub fn with(
        url: UrlSync,
        store: Box<dyn session::library::Store>,
        backend: String,
        backend_reason: String,
        renderer: Option<Renderer>,
    ) -> Self {
        let tuner = Tuner::new(url, store, backend, backend_reason);
        let screen = ui::Screen::new(renderer, &tuner);
        Self { tuner, screen }
    }

    /// State for `window.biped.state()` (the A/B table brought up to date first).
    pub fn state(&mut self) -> api::State {
        self.tuner.driver.ab_table();
        api::State::of(&self.tuner, self.screen.torso_px(&self.tuner))
    }

    /// A whole frame as eframe runs it, `logic` then `ui` (the headless tests).
    #[cfg(test)]
    pub(crate) fn run_frame(&mut self, ui: &mut egui::Ui) {
        let now_s = ui.input(|i| i.time);
        self.tuner.logic(now_s);
        self.frame(ui);
    }

    /// One frame's drawing and what follows it.
    fn frame(&mut self, ui: &mut egui::Ui) {
        let t0 = Instant::now();
        let now_s = ui.input(|i| i.time);
        let dragging = self.screen.frame_ui(ui, &mut self.tuner);
        // A theme chosen in this frame is drawn from the next one on, whole.
        ui::theme::follow(ui.ctx(), self.tuner.prefs.theme());
        let t = &mut self.tuner;
        t.publish(now_s, dragging, t0.elapsed().as_secs_f64() * 1000.0);
        if t.wants_repaint(now_s) {
            ui.ctx().request_repaint();
        } else if t.jobs_running() {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(100));
        }
    }
}

impl eframe::App for TunerApp {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        let now_s = ctx.input(|i| i.time);
        self.tuner.logic(now_s);
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.frame(ui);
        let _ = &frame; // only the native statistics read it
        #[cfg(not(target_arch = "wasm32"))]
        if std::env::var_os("BIPED_STATS").is_some() && self.tuner.stats.frames % 20 == 0 {
            let t = &self.tuner;
            eprintln!(
                "frame {} frame_ms {:.1} update_ms {:.1} achieved {:.2} cpu {:?}",
                t.stats.frames,
                t.stats.frame_ms,
                t.stats.update_ms,
                t.driver.achieved(),
                frame.info().cpu_usage
            );
        }
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        let theme = if visuals.dark_mode {
            egui::Theme::Dark
        } else {
            egui::Theme::Light
        };
        ui::theme::for_theme(theme)
            .background
            .to_normalized_gamma_f32()
    }

    #[cfg(target_arch = "wasm32")]
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(&mut *self)
    }
}
