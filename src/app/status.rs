//! The status line: one line of fixed height at the bottom of the window, whatever it says.
//! Left the walk's figures (fixed-width numbers), then small indicators for lasting conditions
//! (cannot keep up, changes waiting for a reset, forked at a past time), then the latest message
//! (copied link, saved file, a clamped value …), cut to the room left, with the full text and the
//! recent messages on hover. Nothing here can move the rest of the window.

use super::TunerApp;
use eframe::egui::{self, Color32, RichText};
use std::collections::VecDeque;

/// How long a message stays in the status line, s.
pub const MESSAGE_S: f64 = 8.0;
/// Messages kept for the hover list.
const KEEP: usize = 40;
/// Height of the status line, points.
pub const HEIGHT: f32 = 22.0;

/// How much a message matters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// Done as asked.
    Info,
    /// Done differently from what was asked, or not done.
    Warn,
}

/// One message.
#[derive(Clone, Debug)]
pub struct Message {
    /// The text.
    pub text: String,
    /// Its level.
    pub level: Level,
    /// When it came (egui time, s; NaN until the frame that shows it).
    pub time: f64,
}

/// Recent messages, newest last.
#[derive(Default)]
pub struct Messages {
    log: VecDeque<Message>,
    now: f64,
}

impl Messages {
    fn push(&mut self, text: String, level: Level) {
        if self.log.len() >= KEEP {
            self.log.pop_front();
        }
        self.log.push_back(Message {
            text,
            level,
            time: self.now,
        });
    }

    /// Adds a message.
    pub fn info(&mut self, text: impl Into<String>) {
        self.push(text.into(), Level::Info);
    }

    /// Adds a warning (something was not done as asked).
    pub fn warn(&mut self, text: impl Into<String>) {
        self.push(text.into(), Level::Warn);
    }

    /// The frame's time (s); messages are stamped with it.
    pub fn tick(&mut self, now: f64) {
        self.now = now;
    }

    /// The message to show now, if it is recent.
    pub fn current(&self) -> Option<&Message> {
        self.log.back().filter(|m| self.now - m.time <= MESSAGE_S)
    }

    /// A message is on show (the app repaints so it goes on time even when paused).
    pub fn active(&self, now: f64) -> bool {
        self.log.back().is_some_and(|m| now - m.time <= MESSAGE_S)
    }

    /// The newest `n` messages as JSON (oldest first).
    pub fn recent_json(&self, n: usize) -> Vec<serde_json::Value> {
        self.log
            .iter()
            .skip(self.log.len().saturating_sub(n))
            .map(|m| {
                serde_json::json!({
                    "text": m.text,
                    "level": if m.level == Level::Warn { "warn" } else { "info" },
                    "age_s": self.now - m.time,
                })
            })
            .collect()
    }

    fn hover_list(&self) -> String {
        if self.log.is_empty() {
            return "No messages yet.".into();
        }
        let mut s = String::from("Recent messages (newest first):");
        for m in self.log.iter().rev().take(12) {
            s.push_str(&format!(
                "\n• {:>5.0} s ago: {}",
                (self.now - m.time).max(0.0),
                m.text
            ));
        }
        s
    }
}

const AMBER: Color32 = Color32::from_rgb(190, 110, 0);
const BLUE: Color32 = Color32::from_rgb(40, 100, 210);

impl TunerApp {
    /// The status line's contents (inside its fixed-height panel).
    pub(super) fn status_line(&mut self, ui: &mut egui::Ui) {
        let w = self.driver.walker();
        let last_msm = w
            .metrics
            .last_msm_speed()
            .map(|v| format!("{v:.3} m/s"))
            .unwrap_or_else(|| "  —      ".into());
        let rate = if self.driver.playing {
            format!("{:5.2}×", self.driver.achieved)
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
                    self.stats.frame_ms,
                    self.backend
                )
            };
            ui.add(egui::Label::new(RichText::new(figures).monospace()).truncate())
                .on_hover_text(format!(
                    "Simulated time, steps, the hip speed at the last middle support moment, the speed achieved against real time, the mean time between frames ({:.1} ms, of which the app's own update {:.1} ms) and the renderer ({}).",
                    self.stats.frame_ms, self.stats.update_ms, self.backend
                ));
            if self.driver.lagging {
                chip(ui, "slower", AMBER, &format!(
                    "Cannot keep up with {:.1}× on this machine: the walk runs slower than asked (the frame budget is spent).",
                    self.driver.speed
                ));
            }
            if self.driver.pending_reset {
                chip(ui, "reset pending", BLUE,
                    "Terrain, body or initial-state changes apply on reset (R).");
            }
            if let Some(t) = self.driver.forked_at {
                chip(ui, &format!("forked at {t:.3} s"), Color32::from_gray(90),
                    "An edit or a push at a past time: the run went on from there with it; the old future is run A when nothing else was pinned.");
            }
            if let Some(job) = &self.export {
                chip(ui, &format!("CSV {:3.0} %", 100.0 * job.progress()), BLUE,
                    "Formatting the CSV export over the next frames (the page stays responsive).");
            }
            ui.separator();
            let (text, color) = match self.messages.current() {
                Some(m) => (
                    m.text.clone(),
                    if m.level == Level::Warn {
                        AMBER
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
                .on_hover_text(self.messages.hover_list());
            self.report.region("message", r.rect);
        });
    }
}

/// A short coloured indicator with an explanation on hover.
fn chip(ui: &mut egui::Ui, text: &str, color: Color32, why: &str) {
    ui.label(RichText::new(format!("● {text}")).color(color).small())
        .on_hover_text(why);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_expire_and_stay_bounded() {
        let mut m = Messages::default();
        m.tick(1.0);
        m.warn("K_v: 50 is above the range");
        assert_eq!(m.current().unwrap().text, "K_v: 50 is above the range");
        m.tick(1.0 + MESSAGE_S + 0.1);
        assert!(m.current().is_none());
        for i in 0..100 {
            m.info(format!("{i}"));
        }
        assert_eq!(m.recent_json(100).len(), KEEP);
        assert_eq!(m.current().unwrap().text, "99");
    }
}
