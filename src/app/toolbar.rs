//! The toolbar: preset, transport, speed, undo/redo, sharing and export, help. One line in a
//! wide window; in a narrow one it wraps, but only with the window's width (its contents never
//! change size with what the walk or a message says).

use super::driver::SPEED_RANGE;
use super::TunerApp;
use biped_core::preset::{builtin, builtin_names};
use eframe::egui;

impl TunerApp {
    /// The toolbar's contents.
    pub(super) fn toolbar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            if self.view.narrow {
                let label = if self.view.drawer_open {
                    "✕ Parameters"
                } else {
                    "☰ Parameters"
                };
                // Fixed widths for labels that change: the toolbar wraps the same in every state.
                if ui
                    .add_sized([112.0, 20.0], egui::Button::new(label))
                    .on_hover_text("Show or hide the parameters (M)")
                    .clicked()
                {
                    self.view.drawer_open = !self.view.drawer_open;
                }
            } else {
                ui.heading("Compliant biped");
                if !self.view.params_wide
                    && ui
                        .button("☰ Parameters")
                        .on_hover_text("Show the parameters (M)")
                        .clicked()
                {
                    self.view.params_wide = true;
                }
            }
            self.preset_menu(ui);
            ui.separator();
            let play = if self.driver.playing {
                "Pause"
            } else {
                "▶ Play"
            };
            if ui
                .add_sized([64.0, 20.0], egui::Button::new(play))
                .on_hover_text("Space")
                .clicked()
            {
                self.driver.playing = !self.driver.playing;
            }
            if ui
                .button("Step")
                .on_hover_text("→: one control sample (← back, Home the start)")
                .clicked()
            {
                self.driver.playing = false;
                self.driver.step_once();
            }
            if ui
                .button("Reset")
                .on_hover_text(
                    "R: restart with the current parameters (a paused walk stays paused)",
                )
                .clicked()
            {
                self.driver.reset();
            }
            ui.label("speed");
            ui.add(
                egui::Slider::new(&mut self.driver.speed, SPEED_RANGE.0..=SPEED_RANGE.1)
                    .logarithmic(true)
                    .suffix("×")
                    .max_decimals(2),
            )
            .on_hover_text("Simulation speed against real time (does not change the walk)");
            ui.separator();
            let undo = ui
                .add_enabled(self.url.can_undo(), egui::Button::new("↶"))
                .on_hover_text("Undo the last edit: Ctrl+Z (the browser's Back)");
            if undo.clicked() {
                self.undo();
            }
            let redo = ui
                .add_enabled(self.url.can_redo(), egui::Button::new("↷"))
                .on_hover_text("Redo: Ctrl+Shift+Z (the browser's Forward)");
            if redo.clicked() {
                self.redo();
            }
            if ui
                .button("Copy link")
                .on_hover_text(
                    "The share link of these parameters: it replays this walk bit for bit",
                )
                .clicked()
            {
                let l = self.link();
                ui.ctx().copy_text(l.clone());
                self.messages.info(format!("copied {l}"));
            }
            if ui
                .add_enabled(self.export.is_none(), egui::Button::new("Download CSV"))
                .on_hover_text("The recorded trace in the columns of `biped run`'s trace.csv")
                .clicked()
            {
                self.start_export();
            }
            ui.checkbox(&mut self.view.show_plots, "plots")
                .on_hover_text("P");
            ui.toggle_value(&mut self.map.open, "Robustness map")
                .on_hover_text("The outcome over a grid of two parameters around this preset, computed in the background (its own window)");
            ui.toggle_value(&mut self.push.open, "Push test").on_hover_text(
                "The largest push at the torso survived at each phase of a step (biped push-recovery), computed in the background (its own window)",
            );
            if ui
                .button("?")
                .on_hover_text("Keyboard shortcuts (?)")
                .clicked()
            {
                self.view.shortcuts = !self.view.shortcuts;
            }
            if ui
                .button("Help")
                .on_hover_text("What am I looking at (H)")
                .clicked()
            {
                self.view.help = !self.view.help;
            }
        });
    }

    fn preset_menu(&mut self, ui: &mut egui::Ui) {
        let current = self.driver.preset.base;
        egui::ComboBox::from_id_salt("preset")
            .selected_text(format!("preset: {current}"))
            .show_ui(ui, |ui| {
                for name in builtin_names() {
                    let doc = biped_core::preset::BUILTINS
                        .iter()
                        .find(|b| b.name == name)
                        .map(|b| b.doc)
                        .unwrap_or("");
                    if ui
                        .selectable_label(current == name, name)
                        .on_hover_text(doc)
                        .clicked()
                    {
                        if let Some(p) = builtin(name) {
                            self.driver.load(p);
                            self.notices.clear();
                            self.pasted = None;
                            self.force_entry = true;
                        }
                    }
                }
                ui.separator();
                if ui
                    .button("Reset to preset")
                    .on_hover_text("Discard every change and restart the built-in preset")
                    .clicked()
                {
                    if let Some(p) = builtin(self.driver.preset.base) {
                        self.driver.load(p);
                        self.force_entry = true;
                    }
                }
            });
    }
}
