//! Keyboard shortcuts: one table, read by the handler and printed by the shortcut sheet (`?`).

use super::TunerApp;
use eframe::egui::{self, Key, KeyboardShortcut, Modifiers};

/// A shortcut: the keys as shown, and what it does.
pub struct Shortcut {
    /// Keys, as printed on the sheet.
    pub keys: &'static str,
    /// What they do.
    pub action: &'static str,
}

/// Every shortcut, as the sheet lists them (the handler below implements the global ones; the
/// slider ones are in [`super::slider`], the plot ones are egui_plot's).
pub const SHORTCUTS: &[(&str, &[Shortcut])] = &[
    (
        "Walk",
        &[
            Shortcut { keys: "Space", action: "play / pause" },
            Shortcut { keys: "R", action: "restart with the current parameters (a paused walk stays paused)" },
            Shortcut { keys: "→", action: "one control sample forward (pauses; through the recorded run when a past time is shown)" },
            Shortcut { keys: "←", action: "one control sample back (pauses)" },
            Shortcut { keys: "Home", action: "the run's start (pauses)" },
            Shortcut { keys: "drag the walker", action: "pull it with a spring (recorded as pushes that the link replays)" },
            Shortcut { keys: "Ctrl+Z", action: "undo the last edit (the browser's Back)" },
            Shortcut { keys: "Ctrl+Shift+Z, Ctrl+Y", action: "redo (the browser's Forward)" },
        ],
    ),
    (
        "Window",
        &[
            Shortcut { keys: "P", action: "show / hide the live plots" },
            Shortcut { keys: "M", action: "show / hide the parameters (drawer on narrow screens)" },
            Shortcut { keys: "H, F1", action: "help: what am I looking at" },
            Shortcut { keys: "?", action: "this sheet" },
            Shortcut { keys: "Esc", action: "close help, sheet or drawer; leave a field" },
        ],
    ),
    (
        "A parameter slider (click it first)",
        &[
            Shortcut { keys: "drag", action: "set the value" },
            Shortcut { keys: "Shift+drag", action: "fine: a tenth of the speed" },
            Shortcut { keys: "← →", action: "step by 1 % of the slider's span (log sliders: of its decades)" },
            Shortcut { keys: "Shift+← →", action: "step by 0.1 %" },
            Shortcut { keys: "Page Up / Down", action: "step by 10 %" },
            Shortcut { keys: "Home / End", action: "the slider's ends" },
            Shortcut { keys: "double-click, ↺", action: "back to the preset's default" },
            Shortcut { keys: "type in the field", action: "any value in the valid range (beyond the slider's span too); outside it the value is clamped and the status line says so" },
        ],
    ),
    (
        "Plots",
        &[
            Shortcut { keys: "drag", action: "pan (the time axes move together)" },
            Shortcut { keys: "Ctrl+wheel", action: "zoom" },
            Shortcut { keys: "double-click", action: "back to following the data" },
            Shortcut { keys: "hover", action: "read the values at that time" },
        ],
    ),
];

const UNDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
const REDO: KeyboardShortcut =
    KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::Z);
const REDO_Y: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Y);

impl TunerApp {
    /// The global shortcuts. A text field keeps every key to itself; a focused slider keeps the
    /// arrows; another focused widget (Tab navigation) keeps Space.
    pub(super) fn keyboard(&mut self, ui: &egui::Ui) {
        let ctx = ui.ctx().clone();
        if ctx.text_edit_focused() {
            return;
        }
        let other_focus = ctx.egui_wants_keyboard_input() && !self.slider_focused;
        // Longest shortcut first: Ctrl+Shift+Z before Ctrl+Z.
        let (redo, undo) = ctx.input_mut(|i| {
            let redo = i.consume_shortcut(&REDO) || i.consume_shortcut(&REDO_Y);
            (redo, i.consume_shortcut(&UNDO))
        });
        if redo {
            self.redo();
        } else if undo {
            self.undo();
        }
        let (space, r, right, left, home, p, m, help, sheet, esc) = ctx.input(|i| {
            let plain = !i.modifiers.ctrl && !i.modifiers.command && !i.modifiers.alt;
            let key = |k| plain && i.key_pressed(k);
            let question = i
                .events
                .iter()
                .any(|e| matches!(e, egui::Event::Text(t) if t == "?"));
            (
                key(Key::Space),
                key(Key::R),
                key(Key::ArrowRight),
                key(Key::ArrowLeft),
                key(Key::Home),
                key(Key::P),
                key(Key::M),
                key(Key::H) || i.key_pressed(Key::F1),
                question,
                i.key_pressed(Key::Escape),
            )
        });
        if esc {
            self.view.close_overlays();
        }
        if sheet {
            self.view.shortcuts = !self.view.shortcuts;
        }
        if help {
            self.view.help = !self.view.help;
        }
        if p {
            self.view.show_plots = !self.view.show_plots;
        }
        if m {
            self.view.toggle_params();
        }
        if r {
            self.driver.reset();
        }
        if other_focus {
            return;
        }
        if space {
            self.driver.playing = !self.driver.playing;
        }
        if self.slider_focused {
            return;
        }
        if right {
            self.driver.playing = false;
            self.driver.step_once();
        }
        if left {
            self.driver.step_back();
        }
        if home {
            self.driver.home();
        }
    }
}
