//! The toolbar: preset, transport, speed, undo/redo, sharing and export, the windows, help. Its
//! buttons are [`Command`]s (label, tooltip with the shortcut, enabled state from the command).
//! One line in a wide window; in a narrow one it wraps, but only with the window's width (its
//! contents never change size with what the walk or a message says).

use super::super::Screen;
use crate::app::command::Command;
use crate::app::session::driver::SPEED_RANGE;
use crate::app::tuner::Tuner;
use biped_core::preset::{builtin_names, BUILTINS};
use eframe::egui;

/// Width of the preset menu's button, points: a long preset name is cut to it (the full name on
/// hover), so the toolbar's width never follows the name.
const PRESET_W: f32 = 150.0;
/// The same on a narrow screen, points.
const PRESET_NARROW_W: f32 = 104.0;

/// Least side of a tap target on a narrow (touch) screen, points.
pub const TAP_PX: f32 = 44.0;

/// A command's button; a click applies it.
fn button_ui(ui: &mut egui::Ui, t: &mut Tuner, c: Command, width: Option<f32>) {
    let mut b = egui::Button::new(c.label(t));
    if t.view.narrow {
        b = b.min_size(egui::vec2(TAP_PX, TAP_PX));
    }
    let r = match (c.is_on(t), width) {
        (Some(on), _) => ui.add_enabled(c.enabled(t), b.selected(on)),
        (None, Some(w)) => {
            ui.add_enabled_ui(c.enabled(t), |ui| ui.add_sized([w, 20.0], b))
                .inner
        }
        (None, None) => ui.add_enabled(c.enabled(t), b),
    };
    if r.on_hover_text(c.tooltip()).clicked() {
        c.apply(t);
    }
}

/// The theme's button in a full toolbar: its symbol alone (◐ ☀ ☾), the label on hover, so the
/// line keeps its width in every theme.
fn theme_button_ui(ui: &mut egui::Ui, t: &mut Tuner) {
    let c = Command::CycleTheme;
    let label = c.label(t);
    let symbol = label.split(' ').next().unwrap_or(label);
    let r = ui.add(egui::Button::new(symbol).min_size(egui::vec2(24.0, 20.0)));
    if r.on_hover_text(format!("{label}: {}", c.tooltip()))
        .clicked()
    {
        c.apply(t);
    }
}

/// Width from which every command has its own button, points.
const FULL_W: f32 = 1380.0;

/// Width from which the windows' toggles (plots, map, push test, auto-tune) have their own
/// buttons, points; below it they join the ⋯ menu.
const WINDOWS_W: f32 = 950.0;

/// The ⋯ menu of `commands` (a toggle that is on is ticked).
fn more_menu_ui(ui: &mut egui::Ui, t: &mut Tuner, commands: &[Command]) {
    let names: Vec<&str> = commands.iter().map(|c| c.label(t)).collect();
    let min_h = if t.view.narrow { TAP_PX } else { 20.0 };
    ui.menu_button(egui::RichText::new("⋯").size(18.0), |ui| {
        for c in commands {
            let text = match c.is_on(t) {
                Some(true) => format!("✔ {}", c.label(t)),
                _ => c.label(t).to_string(),
            };
            let b = egui::Button::new(text).min_size(egui::vec2(180.0, min_h));
            if ui
                .add_enabled(c.enabled(t), b)
                .on_hover_text(c.tooltip())
                .clicked()
            {
                c.apply(t);
                ui.close();
            }
        }
    })
    .response
    .on_hover_text(format!("More: {}", names.join(", ")));
}

impl Screen {
    /// The toolbar's contents: one line in a wide window (a long preset name is cut, never
    /// wrapping the line); on a narrow screen two rows of 44-point tap targets, the rarer
    /// commands in a menu.
    pub fn toolbar_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner) {
        if t.view.narrow {
            self.narrow_toolbar_ui(ui, t);
            return;
        }
        // Below this width the rarer commands go into the ⋯ menu: the toolbar never wraps.
        let full = ui.available_width() >= FULL_W;
        let windows = ui.available_width() >= WINDOWS_W;
        ui.horizontal(|ui| {
            if full {
                ui.strong("Compliant biped");
            }
            if !t.view.params_wide {
                button_ui(ui, t, Command::ToggleParams, None);
            }
            self.preset_menu_ui(ui, t);
            ui.separator();
            button_ui(ui, t, Command::PlayPause, Some(64.0));
            button_ui(ui, t, Command::Step, None);
            button_ui(ui, t, Command::Reset, None);
            let mut speed = t.driver.speed();
            ui.spacing_mut().slider_width = 90.0;
            ui.add(
                egui::Slider::new(&mut speed, SPEED_RANGE.0..=SPEED_RANGE.1)
                    .logarithmic(true)
                    .suffix("×")
                    .max_decimals(2),
            )
            .on_hover_text("Simulation speed against real time (does not change the walk)");
            t.driver.set_speed(speed);
            ui.separator();
            button_ui(ui, t, Command::Undo, None);
            button_ui(ui, t, Command::Redo, None);
            if full {
                button_ui(ui, t, Command::CopyLink, None);
                button_ui(ui, t, Command::DownloadCsv, None);
                button_ui(ui, t, Command::ToggleRecord, Some(72.0));
            }
            const WINDOWS: [Command; 4] = [
                Command::TogglePlots,
                Command::ToggleMap,
                Command::TogglePushTest,
                Command::ToggleTune,
            ];
            if windows {
                for c in WINDOWS {
                    button_ui(ui, t, c, None);
                }
            }
            if full {
                button_ui(ui, t, Command::ToggleShortcuts, None);
                button_ui(ui, t, Command::ToggleHelp, None);
                theme_button_ui(ui, t);
            } else {
                let mut more = vec![
                    Command::CopyLink,
                    Command::DownloadCsv,
                    Command::ToggleRecord,
                ];
                if !windows {
                    more.extend(WINDOWS);
                }
                more.extend([
                    Command::ToggleShortcuts,
                    Command::ToggleHelp,
                    Command::CycleTheme,
                ]);
                more_menu_ui(ui, t, &more);
            }
        });
    }

    /// The toolbar on a narrow screen: the parameters, the preset and the transport, then the
    /// speed, undo and redo and a menu of the rest.
    fn narrow_toolbar_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner) {
        ui.spacing_mut().interact_size.y = TAP_PX;
        ui.horizontal(|ui| {
            let label = if t.view.drawer_open {
                "✕ Params"
            } else {
                "☰ Params"
            };
            // Fixed widths for labels that change: the toolbar keeps its shape in every state.
            if ui
                .add(egui::Button::new(label).min_size(egui::vec2(96.0, TAP_PX)))
                .on_hover_text(Command::ToggleParams.tooltip())
                .clicked()
            {
                Command::ToggleParams.apply(t);
            }
            self.preset_menu_ui(ui, t);
            button_ui(ui, t, Command::PlayPause, Some(64.0));
            button_ui(ui, t, Command::Step, None);
        });
        ui.horizontal(|ui| {
            button_ui(ui, t, Command::Reset, None);
            button_ui(ui, t, Command::Undo, None);
            button_ui(ui, t, Command::Redo, None);
            let mut speed = t.driver.speed();
            ui.spacing_mut().slider_width = (ui.available_width() - 110.0).clamp(40.0, 140.0);
            ui.add(
                egui::Slider::new(&mut speed, SPEED_RANGE.0..=SPEED_RANGE.1)
                    .logarithmic(true)
                    .suffix("×")
                    .max_decimals(1),
            )
            .on_hover_text("Simulation speed against real time");
            t.driver.set_speed(speed);
            more_menu_ui(
                ui,
                t,
                &[
                    Command::CopyLink,
                    Command::DownloadCsv,
                    Command::ToggleRecord,
                    Command::TogglePlots,
                    Command::ToggleMap,
                    Command::TogglePushTest,
                    Command::ToggleTune,
                    Command::ToggleShortcuts,
                    Command::ToggleHelp,
                    Command::CycleTheme,
                ],
            );
        });
    }

    fn preset_menu_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner) {
        let current = t.driver.preset().base;
        let mut pick = None;
        let text = format!("preset: {current}");
        egui::ComboBox::from_id_salt("preset")
            .width(if t.view.narrow {
                PRESET_NARROW_W
            } else {
                PRESET_W
            })
            .truncate()
            .selected_text(text.clone())
            .show_ui(ui, |ui| {
                for name in builtin_names() {
                    let doc = BUILTINS
                        .iter()
                        .find(|b| b.name == name)
                        .map(|b| b.doc)
                        .unwrap_or("");
                    if ui
                        .selectable_label(current == name, name)
                        .on_hover_text(doc)
                        .clicked()
                    {
                        pick = Some(name);
                    }
                }
                ui.separator();
                if ui
                    .button("Reset to preset")
                    .on_hover_text("Discard every change and restart the built-in preset")
                    .clicked()
                {
                    pick = Some(current);
                }
            })
            .response
            .on_hover_text(text);
        if let Some(name) = pick {
            t.open_preset(name);
        }
    }
}
