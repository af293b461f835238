//! The keyboard: the global shortcuts are the commands' own ([`Command::shortcuts`]); the sheet
//! (`?`) lists them with the keys that belong to one widget (a slider, a plot), which are kept
//! here as text.

use super::super::Screen;
use crate::app::command::{Command, Group, Scope, Shortcut};
use crate::app::tuner::Tuner;
use eframe::egui;

/// A row of the shortcut sheet: the keys as shown, and what they do.
pub struct SheetRow {
    /// Keys, as printed on the sheet.
    pub keys: String,
    /// What they do.
    pub action: &'static str,
}

/// Keys of one widget, for the sheet (the slider's are in `ui::panel::slider`, the plots' are
/// egui_plot's).
const WIDGET_KEYS: &[(&str, &[(&str, &str)])] = &[
    (
        "A parameter slider (click it first)",
        &[
            ("drag", "set the value"),
            ("Shift+drag", "fine: a tenth of the speed"),
            ("← →", "step by 1 % of the slider's span (log sliders: of its decades)"),
            ("Shift+← →", "step by 0.1 %"),
            ("Page Up / Down", "step by 10 %"),
            ("Home / End", "the slider's ends"),
            ("double-click, ↺", "back to the preset's default"),
            ("type in the field", "any value in the valid range (beyond the slider's span too); outside it the value is clamped and the status line says so"),
        ],
    ),
    (
        "Plots",
        &[
            ("drag", "pan (the time axes move together)"),
            ("Ctrl+wheel", "zoom"),
            ("double-click", "back to following the data"),
            ("hover", "read the values at that time"),
        ],
    ),
];

/// The sheet's sections: the commands by group (with the scene's drag), then the widgets' keys.
pub fn sheet() -> Vec<(&'static str, Vec<SheetRow>)> {
    let commands = |g: Group| -> Vec<SheetRow> {
        Command::ALL
            .iter()
            .filter(|c| c.group() == g)
            .filter_map(|c| {
                c.keys_text().map(|keys| SheetRow {
                    keys,
                    action: c.description(),
                })
            })
            .collect()
    };
    let mut walk = commands(Group::Walk);
    walk.push(SheetRow {
        keys: "drag the walker".into(),
        action: "pull it with a spring (recorded as pushes that the link replays)",
    });
    let mut out = vec![("Walk", walk), ("Window", commands(Group::Window))];
    for (title, rows) in WIDGET_KEYS {
        out.push((
            title,
            rows.iter()
                .map(|(k, a)| SheetRow {
                    keys: k.to_string(),
                    action: a,
                })
                .collect(),
        ));
    }
    out
}

impl Screen {
    /// The global shortcuts. A text field keeps every key to itself; a focused slider keeps the
    /// arrows; another focused widget (Tab navigation) keeps Space.
    pub fn keyboard(&mut self, ui: &egui::Ui, t: &mut Tuner) {
        let ctx = ui.ctx().clone();
        if ctx.text_edit_focused() {
            return;
        }
        let other_focus = ctx.egui_wants_keyboard_input() && !self.slider_focused;
        // Longest shortcut first: Ctrl+Shift+Z before Ctrl+Z.
        let mut bound: Vec<(Command, Shortcut)> = Command::ALL
            .iter()
            .flat_map(|c| c.shortcuts().iter().map(move |s| (*c, *s)))
            .collect();
        bound.sort_by_key(|(_, s)| match s {
            Shortcut::Key(m, _) => std::cmp::Reverse(m.shift as u8 + m.command as u8),
            Shortcut::Text(_) => std::cmp::Reverse(0),
        });
        let mut fired = Vec::new();
        ctx.input_mut(|i| {
            for (c, s) in &bound {
                let allowed = match c.scope() {
                    Scope::Global => true,
                    Scope::NoFocus => !other_focus,
                    Scope::NoSlider => !other_focus && !self.slider_focused,
                };
                let hit = match s {
                    Shortcut::Key(m, k) if m.command => {
                        i.consume_shortcut(&egui::KeyboardShortcut::new(*m, *k))
                    }
                    Shortcut::Key(_, k) => {
                        let plain = !i.modifiers.ctrl && !i.modifiers.command && !i.modifiers.alt;
                        plain && i.key_pressed(*k)
                    }
                    Shortcut::Text(txt) => i
                        .events
                        .iter()
                        .any(|e| matches!(e, egui::Event::Text(x) if x == txt)),
                };
                if hit && allowed && !fired.contains(c) {
                    fired.push(*c);
                }
            }
        });
        for c in fired {
            c.apply(t);
        }
    }
}
