//! The tuner's commands: every action the keyboard, the toolbar, the help sheet and the JS API
//! share, each with its label, tooltip, shortcut and effect in one place, so a button, its
//! shortcut and the sheet that lists it cannot disagree.

use super::session::view::ThemeChoice;
use super::tuner::Tuner;
use eframe::egui::{Key, Modifiers};

/// An action of the tuner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Command {
    /// Play or pause.
    PlayPause,
    /// One control sample forward (pauses).
    Step,
    /// One control sample back (pauses).
    StepBack,
    /// The run's start (pauses).
    Home,
    /// Restart with the current parameters.
    Reset,
    /// Undo the last edit (the browser's Back).
    Undo,
    /// Redo (the browser's Forward).
    Redo,
    /// Copy the share link.
    CopyLink,
    /// Save the recorded trace as CSV.
    DownloadCsv,
    /// Show or hide the live plots.
    TogglePlots,
    /// Show or hide the parameters (the drawer on narrow screens).
    ToggleParams,
    /// Show or hide the help overlay.
    ToggleHelp,
    /// Show or hide the shortcut sheet.
    ToggleShortcuts,
    /// Close the help, the sheet and the drawer.
    CloseOverlays,
    /// Open or close the robustness map.
    ToggleMap,
    /// Open or close the push test.
    TogglePushTest,
    /// Open or close the auto-tune.
    ToggleTune,
    /// Start or stop a video recording of the window (WebM, in the browser).
    ToggleRecord,
    /// The next theme: the system's, light, dark (kept across reloads).
    CycleTheme,
}

/// A key that triggers a command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shortcut {
    /// A key with exactly these modifiers (`Modifiers::NONE`: no Ctrl, Cmd or Alt; Shift is
    /// free for plain keys).
    Key(Modifiers, Key),
    /// A typed character (`?` depends on the keyboard layout, so it is read as text).
    Text(&'static str),
}

/// When a command's key is taken while something else has the keyboard.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// Always (unless a text field is being edited, which keeps every key).
    Global,
    /// Not while another widget has keyboard focus (Tab navigation keeps Space).
    NoFocus,
    /// Not while a widget or a parameter slider has focus (a slider keeps the arrows).
    NoSlider,
}

/// The shortcut sheet's groups of commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// Transport and edits.
    Walk,
    /// Views and windows.
    Window,
}

impl Command {
    /// Every command, in the order the shortcut sheet lists them.
    pub const ALL: &'static [Command] = &[
        Command::PlayPause,
        Command::Reset,
        Command::Step,
        Command::StepBack,
        Command::Home,
        Command::Undo,
        Command::Redo,
        Command::CopyLink,
        Command::DownloadCsv,
        Command::TogglePlots,
        Command::ToggleParams,
        Command::ToggleMap,
        Command::TogglePushTest,
        Command::ToggleTune,
        Command::ToggleRecord,
        Command::ToggleHelp,
        Command::ToggleShortcuts,
        Command::CycleTheme,
        Command::CloseOverlays,
    ];

    /// Its name in the JS API (`biped.command(name)`).
    pub fn name(self) -> &'static str {
        match self {
            Command::PlayPause => "play_pause",
            Command::Step => "step",
            Command::StepBack => "step_back",
            Command::Home => "home",
            Command::Reset => "reset",
            Command::Undo => "undo",
            Command::Redo => "redo",
            Command::CopyLink => "copy_link",
            Command::DownloadCsv => "download_csv",
            Command::TogglePlots => "toggle_plots",
            Command::ToggleParams => "toggle_params",
            Command::ToggleHelp => "toggle_help",
            Command::ToggleShortcuts => "toggle_shortcuts",
            Command::CloseOverlays => "close_overlays",
            Command::ToggleMap => "toggle_map",
            Command::TogglePushTest => "toggle_push_test",
            Command::ToggleTune => "toggle_tune",
            Command::ToggleRecord => "toggle_record",
            Command::CycleTheme => "cycle_theme",
        }
    }

    /// The command of a JS API name.
    pub fn by_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|c| c.name() == name)
    }

    /// The button's text (Play/Pause follows the state).
    pub fn label(self, t: &Tuner) -> &'static str {
        match self {
            Command::PlayPause if t.driver.playing() => "Pause",
            Command::PlayPause => "▶ Play",
            Command::Step => "Step",
            Command::StepBack => "Step back",
            Command::Home => "Home",
            Command::Reset => "Reset",
            Command::Undo => "↶",
            Command::Redo => "↷",
            Command::CopyLink => "Copy link",
            Command::DownloadCsv => "Download CSV",
            Command::TogglePlots => "plots",
            Command::ToggleParams => "☰ Parameters",
            Command::ToggleHelp => "Help",
            Command::ToggleShortcuts => "?",
            Command::CloseOverlays => "Close",
            Command::ToggleMap => "Robustness map",
            Command::TogglePushTest => "Push test",
            Command::ToggleTune => "Auto-tune",
            Command::ToggleRecord if t.video.wanted => "Stop rec.",
            Command::ToggleRecord => "Record",
            Command::CycleTheme => match t.prefs.theme() {
                ThemeChoice::System => "◐ Theme: system",
                ThemeChoice::Light => "☀ Theme: light",
                ThemeChoice::Dark => "☾ Theme: dark",
            },
        }
    }

    /// What it does, as the shortcut sheet and the tooltips say it.
    pub fn description(self) -> &'static str {
        match self {
            Command::PlayPause => "play / pause",
            Command::Step => "one control sample forward (pauses; through the recorded run when a past time is shown)",
            Command::StepBack => "one control sample back (pauses)",
            Command::Home => "the run's start (pauses)",
            Command::Reset => "restart with the current parameters (a paused walk stays paused)",
            Command::Undo => "undo the last edit (the browser's Back)",
            Command::Redo => "redo (the browser's Forward)",
            Command::CopyLink => "copy the share link of these parameters: it replays this walk bit for bit",
            Command::DownloadCsv => "save the recorded trace in the columns of `biped run`'s trace.csv",
            Command::TogglePlots => "show / hide the live plots",
            Command::ToggleParams => "show / hide the parameters (drawer on narrow screens)",
            Command::ToggleHelp => "help: what am I looking at",
            Command::ToggleShortcuts => "this sheet of keyboard shortcuts",
            Command::CloseOverlays => "close help, sheet or drawer; leave a field",
            Command::ToggleMap => "the outcome over a grid of two parameters around this preset, computed in the background (its own window)",
            Command::TogglePushTest => "the largest push at the torso survived at each phase of a step (biped push-recovery), computed in the background (its own window)",
            Command::ToggleTune => "search the gains for an objective with CMA-ES (biped tune), computed in the background; adopt the best as the run (its own window)",
            Command::ToggleRecord => "record a WebM video of the window as drawn (the walker, its forces and the plots); stop to save the file",
            Command::CycleTheme => "the theme: the system's, light or dark, in turn (kept in this browser, or the desktop's preferences file)",
        }
    }

    /// Its keys (the first is the one shown).
    pub fn shortcuts(self) -> &'static [Shortcut] {
        use Shortcut::{Key as K, Text};
        const NONE: Modifiers = Modifiers::NONE;
        const CMD: Modifiers = Modifiers::COMMAND;
        const CMD_SHIFT: Modifiers = Modifiers::COMMAND.plus(Modifiers::SHIFT);
        match self {
            Command::PlayPause => &[K(NONE, Key::Space)],
            Command::Step => &[K(NONE, Key::ArrowRight)],
            Command::StepBack => &[K(NONE, Key::ArrowLeft)],
            Command::Home => &[K(NONE, Key::Home)],
            Command::Reset => &[K(NONE, Key::R)],
            Command::Undo => &[K(CMD, Key::Z)],
            Command::Redo => &[K(CMD_SHIFT, Key::Z), K(CMD, Key::Y)],
            Command::TogglePlots => &[K(NONE, Key::P)],
            Command::ToggleParams => &[K(NONE, Key::M)],
            Command::ToggleHelp => &[K(NONE, Key::H), K(NONE, Key::F1)],
            Command::ToggleShortcuts => &[Text("?")],
            Command::CloseOverlays => &[K(NONE, Key::Escape)],
            Command::CopyLink
            | Command::DownloadCsv
            | Command::ToggleMap
            | Command::TogglePushTest
            | Command::ToggleTune
            | Command::ToggleRecord
            | Command::CycleTheme => &[],
        }
    }

    /// When its keys are taken (see [`Scope`]).
    pub fn scope(self) -> Scope {
        match self {
            Command::PlayPause => Scope::NoFocus,
            Command::Step | Command::StepBack | Command::Home => Scope::NoSlider,
            _ => Scope::Global,
        }
    }

    /// Its group on the shortcut sheet.
    pub fn group(self) -> Group {
        match self {
            Command::PlayPause
            | Command::Step
            | Command::StepBack
            | Command::Home
            | Command::Reset
            | Command::Undo
            | Command::Redo
            | Command::CopyLink
            | Command::DownloadCsv => Group::Walk,
            _ => Group::Window,
        }
    }

    /// The keys as printed ("Ctrl+Shift+Z, Ctrl+Y"), or `None` without a shortcut.
    pub fn keys_text(self) -> Option<String> {
        let s = self.shortcuts();
        (!s.is_empty()).then(|| s.iter().map(shortcut_text).collect::<Vec<_>>().join(", "))
    }

    /// The tooltip: the description, with the keys.
    pub fn tooltip(self) -> String {
        let d = self.description();
        let mut t = d[..1].to_uppercase() + &d[1..];
        if let Some(k) = self.keys_text() {
            t.push_str(&format!(" ({k})"));
        }
        t
    }

    /// Whether it can be done now (a disabled button).
    pub fn enabled(self, t: &Tuner) -> bool {
        match self {
            Command::Undo => t.can_undo_redo().0,
            Command::Redo => t.can_undo_redo().1,
            Command::DownloadCsv => t.exporting().is_none(),
            _ => true,
        }
    }

    /// Whether a toggle is on (a highlighted toolbar button).
    pub fn is_on(self, t: &Tuner) -> Option<bool> {
        match self {
            Command::TogglePlots => Some(t.view.show_plots),
            Command::ToggleMap => Some(t.map.open),
            Command::TogglePushTest => Some(t.push.open),
            Command::ToggleTune => Some(t.tune.open),
            Command::ToggleRecord => Some(t.video.wanted),
            Command::ToggleHelp => Some(t.view.help),
            Command::ToggleShortcuts => Some(t.view.shortcuts),
            _ => None,
        }
    }

    /// Does it.
    pub fn apply(self, t: &mut Tuner) {
        let d = &mut t.driver;
        match self {
            Command::PlayPause => d.set_playing(!d.playing()),
            Command::Step => {
                d.set_playing(false);
                d.step_once();
            }
            Command::StepBack => d.step_back(),
            Command::Home => d.home(),
            Command::Reset => t.reset(),
            Command::Undo => {
                t.undo();
            }
            Command::Redo => {
                t.redo();
            }
            Command::CopyLink => {
                let l = t.link();
                t.messages.info(format!("copied {l}"));
                t.clipboard = Some(l);
            }
            Command::DownloadCsv => t.start_export(),
            Command::TogglePlots => t.view.show_plots = !t.view.show_plots,
            Command::ToggleParams => t.view.toggle_params(),
            Command::ToggleHelp => t.view.help = !t.view.help,
            Command::ToggleShortcuts => t.view.shortcuts = !t.view.shortcuts,
            Command::CloseOverlays => t.view.close_overlays(),
            Command::ToggleMap => t.map.open = !t.map.open,
            Command::TogglePushTest => t.push.open = !t.push.open,
            Command::ToggleTune => t.tune.open = !t.tune.open,
            Command::ToggleRecord => t.video.toggle(&mut t.messages),
            Command::CycleTheme => {
                let next = t.prefs.theme().next();
                t.set_theme(next);
            }
        }
    }
}

/// A shortcut as printed.
pub fn shortcut_text(s: &Shortcut) -> String {
    match s {
        Shortcut::Text(t) => t.to_string(),
        Shortcut::Key(m, k) => {
            let mut out = String::new();
            if m.command || m.ctrl {
                out.push_str("Ctrl+");
            }
            if m.alt {
                out.push_str("Alt+");
            }
            if m.shift {
                out.push_str("Shift+");
            }
            out.push_str(match k {
                Key::ArrowRight => "→",
                Key::ArrowLeft => "←",
                Key::Escape => "Esc",
                other => other.name(),
            });
            out
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shortcut_belongs_to_one_command_and_prints() {
        let mut seen = Vec::new();
        for c in Command::ALL {
            for s in c.shortcuts() {
                assert!(!seen.contains(s), "{s:?} is bound twice");
                seen.push(*s);
            }
            assert!(!c.description().is_empty());
        }
        assert_eq!(Command::Redo.keys_text().unwrap(), "Ctrl+Shift+Z, Ctrl+Y");
        assert_eq!(Command::Step.keys_text().unwrap(), "→");
        assert!(
            Command::Reset.tooltip().ends_with("(R)"),
            "{}",
            Command::Reset.tooltip()
        );
        assert_eq!(Command::CopyLink.keys_text(), None);
        for c in Command::ALL {
            assert_eq!(Command::by_name(c.name()), Some(*c));
        }
    }
}
