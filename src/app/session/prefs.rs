//! The user's display preferences, kept across reloads in the browser's storage (a file
//! natively) beside the run library: today the theme ([`ThemeChoice`]). They are the reader's,
//! not the walk's, so they never enter the share link.

use super::library::Store;
use super::view::ThemeChoice;
use crate::app::error::{AppError, AppResult};
use serde::{Deserialize, Serialize};

/// The storage key (browser) and file name (desktop).
pub const STORE_KEY: &str = "biped.prefs.v1";

/// The preferences as stored: `{"theme": "dark"}`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Stored {
    /// A [`ThemeChoice`]'s name.
    #[serde(default)]
    theme: Option<String>,
}

/// The preferences and where they are kept.
pub struct Prefs {
    theme: ThemeChoice,
    store: Box<dyn Store>,
    /// Why the stored preferences could not be read (shown once; the defaults apply).
    pub load_error: Option<String>,
}

impl Default for Prefs {
    /// The defaults, kept in memory.
    fn default() -> Self {
        Self::new(Box::<super::library::Memory>::default())
    }
}

impl Prefs {
    /// The preferences kept in `store` (the defaults when there are none; unreadable ones are
    /// reported and replaced at the next change).
    pub fn new(store: Box<dyn Store>) -> Self {
        let (theme, load_error) = match store.load() {
            None => (ThemeChoice::default(), None),
            Some(text) => match serde_json::from_str::<Stored>(&text) {
                Ok(s) => match s.theme.as_deref().map(ThemeChoice::by_name) {
                    None => (ThemeChoice::default(), None),
                    Some(Some(t)) => (t, None),
                    Some(None) => (
                        ThemeChoice::default(),
                        Some(format!(
                            "the stored theme {:?} is not light, dark or system: following the system",
                            s.theme.unwrap_or_default()
                        )),
                    ),
                },
                Err(e) => (
                    ThemeChoice::default(),
                    Some(format!(
                        "the stored preferences do not read ({e}): following the system's theme"
                    )),
                ),
            },
        };
        Self {
            theme,
            store,
            load_error,
        }
    }

    /// The theme chosen.
    pub fn theme(&self) -> ThemeChoice {
        self.theme
    }

    /// Chooses the theme and keeps the choice; the error says why it could not be kept (the
    /// choice applies all the same).
    pub fn set_theme(&mut self, choice: ThemeChoice) -> AppResult<()> {
        self.theme = choice;
        let text = serde_json::to_string(&Stored {
            theme: Some(choice.name().to_string()),
        })
        .map_err(|e| AppError::Save {
            name: "the preferences".into(),
            message: e.to_string(),
        })?;
        self.store.save(&text)
    }

    /// Chooses the theme by its name (the JS API).
    pub fn set_theme_named(&mut self, name: &str) -> AppResult<()> {
        let choice = ThemeChoice::by_name(name).ok_or_else(|| AppError::Theme(name.into()))?;
        self.set_theme(choice)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::session::library::Memory;

    #[test]
    fn the_theme_is_kept_and_read_back() {
        let mut p = Prefs::default();
        assert_eq!(p.theme(), ThemeChoice::System);
        p.set_theme_named("dark").unwrap();
        assert_eq!(p.theme(), ThemeChoice::Dark);
        let kept = p.store.load().unwrap();
        assert_eq!(kept, r#"{"theme":"dark"}"#);
        let again = Prefs::new(Box::new(Memory(Some(kept))));
        assert_eq!((again.theme(), again.load_error), (ThemeChoice::Dark, None));
        let e = p.set_theme_named("sepia").unwrap_err().to_string();
        assert_eq!(e, "theme: 'sepia' is not light, dark or system");
        assert_eq!(
            p.theme(),
            ThemeChoice::Dark,
            "a refused name changes nothing"
        );
    }

    #[test]
    fn unreadable_preferences_fall_back_to_the_system_with_a_reason() {
        for text in ["{not json", r#"{"theme":"sepia"}"#] {
            let p = Prefs::new(Box::new(Memory(Some(text.into()))));
            assert_eq!(p.theme(), ThemeChoice::System);
            assert!(p.load_error.is_some(), "{text}");
        }
        let p = Prefs::new(Box::new(Memory(Some("{}".into()))));
        assert_eq!((p.theme(), p.load_error), (ThemeChoice::System, None));
    }
}
