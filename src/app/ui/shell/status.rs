//! The status line: one line of fixed height at the bottom of the window, whatever it says.
//! Left the walk's figures (fixed-width numbers), then small indicators for lasting conditions
//! (cannot keep up, changes waiting for a reset, forked at a past time), then the latest message
//! (copied link, saved file, a clamped value …), cut to the room left, with the full text and the
//! recent messages on hover. Nothing here can move the rest of the window.

use super::super::Screen;
use crate::app::session::messages::Level;
use crate::app::session::video::megabytes;
use crate::app::tuner::Tuner;
use crate::app::ui::theme;
use eframe::egui::{self, Color32, RichText};

/// Height of the status line, points.
pub const HEIGHT: f32 = 22.0;

impl Screen {
    /// The status line's contents (inside its fixed-height panel).
    pub fn status_line_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner) {
        let w = t.driver.walker();
        let last_msm = w
            .metrics
            .last_msm_speed()
            .map(|v| format!("{v:.3} m/s"))
            .unwrap_or_else(|| "  —      ".into());
        let rate = if t.driver.playing() {
            format!("{:5.2}×", t.driver.achieved())
        } else {
            "paused".into()
        };
        let compact = ui.available_width() < 900.0;
        ui.set_max_width(ui.available_width());
        ui.horizontal_centered(|ui| {
            ui.spacing_mut().item_spacing.x = 6.0;
            let figures = if compact {
                format!("t {:7.2} s · {:3} steps · {rate}", w.time(), w.metrics.touchdowns)
            } else {
                format!(
                    "t {:8.3} s · {:4} steps · MSM {last_msm} · {rate} · {:5.1} ms · {}",
                    w.time(),
                    w.metrics.touchdowns,
                    t.stats.frame_ms,
                    t.backend
                )
            };
            ui.add(egui::Label::new(RichText::new(figures).monospace()).truncate())
                .on_hover_text(format!(
                    "Simulated time, steps, the hip speed at the last middle support moment, the speed achieved against real time, the mean time between frames ({:.1} ms, of which the app's own update {:.1} ms) and the renderer ({}).",
                    t.stats.frame_ms, t.stats.update_ms, t.backend
                ));
            let pal = theme::of(ui.ctx());
            if t.driver.lagging() {
                chip(ui, "slower", pal.warn, &format!(
                    "Cannot keep up with {:.1}× on this machine: the walk runs slower than asked (the frame budget is spent).",
                    t.driver.speed()
                ));
            }
            if t.driver.live_edited() {
                chip(ui, "live edit", pal.info,
                    "A parameter changed during the walk: the walk went on with it, and the link now starts with it. Reset (R) replays the link from t = 0.");
            }
            if t.driver.pending_reset() {
                chip(ui, "reset pending", pal.info,
                    "Terrain, body or initial-state changes apply on reset (R).");
            }
            if let Some(at) = t.driver.forked_at() {
                chip(ui, &format!("forked at {at:.3} s"), pal.weak_ink,
                    "An edit or a push at a past time: the run went on from there with it; the old future is run A when nothing else was pinned.");
            }
            if t.video.active {
                chip(ui, &format!("REC {}", megabytes(t.video.bytes)), pal.warn,
                    "Recording a WebM video of the window: Stop rec. (toolbar) saves the file.");
            }
            if let Some(p) = t.exporting() {
                chip(ui, &format!("CSV {:3.0} %", 100.0 * p), pal.info,
                    "Formatting the CSV export over the next frames (the page stays responsive).");
            }
            ui.separator();
            let (text, color) = match t.messages.current() {
                Some(m) => (
                    m.text.clone(),
                    if m.level == Level::Warn {
                        pal.warn
                    } else {
                        ui.visuals().text_color()
                    },
                ),
                None => (String::new(), ui.visuals().weak_text_color()),
            };
            let r = ui
                .add_sized(
                    [(ui.available_width() - 2.0).max(0.0), HEIGHT - 4.0],
                    egui::Label::new(RichText::new(text).color(color)).truncate(),
                )
                .on_hover_text(t.messages.hover_list());
            self.report.region("message", r.rect);
        });
    }
}

/// A short coloured indicator with an explanation on hover.
fn chip(ui: &mut egui::Ui, text: &str, color: Color32, why: &str) {
    ui.label(RichText::new(format!("● {text}")).color(color).small())
        .on_hover_text(why);
}
