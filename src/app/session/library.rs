//! The run library: runs the user keeps to compare the current one with while tuning, each a
//! name and a share link (with the stop time it ran to), kept in the browser's storage (a file
//! natively) so they survive a reload. Any of them can be shown — a ghost walker in the scene,
//! its curves in every plot, a column in the library's table — and each shown one is simulated
//! from its link in bounded chunks, like run A.

use super::pinned::Pinned;
use crate::app::error::{AppError, AppResult};
use biped_core::metrics::Summary;
use biped_core::preset::{fragment, parse_link, Preset};
use serde::{Deserialize, Serialize};

/// Runs shown at once (each a ghost and a set of curves).
pub const MAX_SHOWN: usize = 4;
/// Runs kept.
pub const MAX_RUNS: usize = 40;
/// Longest name, characters.
pub const MAX_NAME: usize = 60;
/// The storage key (browser) and file name (desktop).
pub const STORE_KEY: &str = "biped.library.v1";

/// A kept run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// Its name.
    pub name: String,
    /// Its link fragment (with its stop time).
    pub link: String,
}

/// Where the library is kept.
pub trait Store {
    /// The stored text, if any.
    fn load(&self) -> Option<String>;
    /// Stores `text`; the error says why not.
    fn save(&mut self, text: &str) -> AppResult<()>;
}

/// A store in memory (the tests, and a desktop without a home folder).
#[derive(Default)]
pub struct Memory(pub Option<String>);

impl Store for Memory {
    fn load(&self) -> Option<String> {
        self.0.clone()
    }
    fn save(&mut self, text: &str) -> AppResult<()> {
        self.0 = Some(text.to_string());
        Ok(())
    }
}

/// The browser's `localStorage`, under a key.
#[cfg(target_arch = "wasm32")]
pub struct Browser {
    /// The storage key.
    pub key: &'static str,
    /// What is kept there, for messages ("the run library").
    pub what: &'static str,
}

#[cfg(target_arch = "wasm32")]
impl Store for Browser {
    fn load(&self) -> Option<String> {
        let s = web_sys::window()?.local_storage().ok()??;
        s.get_item(self.key).ok()?
    }
    fn save(&mut self, text: &str) -> AppResult<()> {
        let err = |m: String| AppError::Save {
            name: self.what.into(),
            message: m,
        };
        let s = web_sys::window()
            .and_then(|w| w.local_storage().ok().flatten())
            .ok_or_else(|| err("this browser gives the page no storage".into()))?;
        s.set_item(self.key, text)
            .map_err(|e| err(format!("the browser refused ({e:?}): is its storage full?")))
    }
}

/// A JSON file in the user's data folder (`$XDG_DATA_HOME/biped`, else `~/.local/share/biped`).
#[cfg(not(target_arch = "wasm32"))]
pub struct File(pub std::path::PathBuf);

#[cfg(not(target_arch = "wasm32"))]
impl File {
    /// The desktop's library file, if there is a home folder.
    pub fn default_path() -> Option<std::path::PathBuf> {
        Self::path_for(STORE_KEY)
    }

    /// The desktop's file for storage key `key`, if there is a home folder.
    pub fn path_for(key: &str) -> Option<std::path::PathBuf> {
        let base = std::env::var_os("XDG_DATA_HOME")
            .map(std::path::PathBuf::from)
            .or_else(|| {
                std::env::var_os("HOME").map(|h| std::path::Path::new(&h).join(".local/share"))
            })?;
        Some(base.join("biped").join(format!("{key}.json")))
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl Store for File {
    fn load(&self) -> Option<String> {
        std::fs::read_to_string(&self.0).ok()
    }
    fn save(&mut self, text: &str) -> AppResult<()> {
        let err = |e: std::io::Error| AppError::Save {
            name: self.0.display().to_string(),
            message: e.to_string(),
        };
        if let Some(dir) = self.0.parent() {
            std::fs::create_dir_all(dir).map_err(err)?;
        }
        std::fs::write(&self.0, text).map_err(err)
    }
}

/// The library's store on this platform.
pub fn platform_store() -> Box<dyn Store> {
    platform_store_for(STORE_KEY, "the run library")
}

/// The store of this platform under storage key `key` (the browser's storage, a file natively)
/// for `what` is kept there (named in messages).
pub fn platform_store_for(key: &'static str, what: &'static str) -> Box<dyn Store> {
    #[cfg(target_arch = "wasm32")]
    {
        Box::new(Browser { key, what })
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = what; // a file's error names the file
        match File::path_for(key) {
            Some(p) => Box::new(File(p)),
            None => Box::new(Memory::default()),
        }
    }
}

/// The library.
pub struct Library {
    entries: Vec<Entry>,
    /// The shown runs, by entry index, as they are simulated.
    shown: Vec<(usize, Pinned)>,
    store: Box<dyn Store>,
    /// Why the stored library could not be read (shown once, the library starts empty).
    pub load_error: Option<String>,
}

impl Library {
    /// The library kept in `store` (empty when there is none; a store that does not read is
    /// kept aside and reported, never overwritten silently: the next save writes a new one).
    pub fn new(store: Box<dyn Store>) -> Self {
        let (entries, load_error) = match store.load() {
            None => (Vec::new(), None),
            Some(text) => match serde_json::from_str::<Vec<Entry>>(&text) {
                Ok(mut e) => {
                    e.truncate(MAX_RUNS);
                    (e, None)
                }
                Err(e) => (
                    Vec::new(),
                    Some(format!(
                        "the stored run library does not read ({e}); it starts empty"
                    )),
                ),
            },
        };
        Self {
            entries,
            shown: Vec::new(),
            store,
            load_error,
        }
    }

    /// The kept runs.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// Keeps `preset` (its stop time being how far it is to run) as `name`; a name in use is
    /// replaced. Returns its index.
    pub fn add(&mut self, name: &str, preset: &Preset) -> AppResult<usize> {
        let name: String = name.trim().chars().take(MAX_NAME).collect();
        if name.is_empty() {
            return Err(AppError::Library("give the run a name".into()));
        }
        preset.validate()?;
        let entry = Entry {
            name: name.clone(),
            link: fragment(preset),
        };
        let i = match self.entries.iter().position(|e| e.name == name) {
            Some(i) => {
                self.entries[i] = entry;
                self.shown.retain(|(j, _)| *j != i);
                i
            }
            None => {
                if self.entries.len() >= MAX_RUNS {
                    return Err(AppError::Library(format!(
                        "the library keeps {MAX_RUNS} runs: remove one first"
                    )));
                }
                self.entries.push(entry);
                self.entries.len() - 1
            }
        };
        self.save()?;
        Ok(i)
    }

    /// Forgets run `i`.
    pub fn remove(&mut self, i: usize) -> AppResult<()> {
        if i >= self.entries.len() {
            return Err(AppError::Library(format!("no run {i} in the library")));
        }
        self.entries.remove(i);
        self.shown.retain(|(j, _)| *j != i);
        for (j, _) in &mut self.shown {
            if *j > i {
                *j -= 1;
            }
        }
        self.save()
    }

    /// Shows run `i` (a ghost, curves, a column) or hides it.
    pub fn show(&mut self, i: usize, on: bool) -> AppResult<()> {
        let e = self
            .entries
            .get(i)
            .ok_or_else(|| AppError::Library(format!("no run {i} in the library")))?;
        let shown = self.shown.iter().any(|(j, _)| *j == i);
        if on && !shown {
            if self.shown.len() >= MAX_SHOWN {
                return Err(AppError::Library(format!(
                    "{MAX_SHOWN} runs are shown already: hide one first"
                )));
            }
            let p = parse_link(&e.link);
            if let Some(n) = p.notices.first() {
                return Err(AppError::Library(format!("'{}': {}", e.name, n.message)));
            }
            self.shown.push((i, Pinned::new(p.preset)?));
        } else if !on {
            self.shown.retain(|(j, _)| *j != i);
        }
        Ok(())
    }

    /// Whether run `i` is shown.
    pub fn is_shown(&self, i: usize) -> bool {
        self.shown.iter().any(|(j, _)| *j == i)
    }

    /// The shown runs: entry index and run.
    pub fn shown(&self) -> impl Iterator<Item = (usize, &Pinned)> {
        self.shown.iter().map(|(i, p)| (*i, p))
    }

    /// The shown runs, to simulate on or to move their ghosts.
    pub fn shown_mut(&mut self) -> impl Iterator<Item = &mut Pinned> {
        self.shown.iter_mut().map(|(_, p)| p)
    }

    /// Whether a shown run is still being simulated.
    pub fn catching_up(&self) -> bool {
        self.shown.iter().any(|(_, p)| !p.done())
    }

    /// The shown runs' summaries over the common time of them all and `head_samples` (the
    /// current run's newest sample): `(entry index, summary)`, and the window's end in samples.
    pub fn summaries_over(&self, head_samples: u64) -> (Vec<(usize, Summary)>, u64) {
        let k = self
            .shown
            .iter()
            .map(|(_, p)| p.samples())
            .fold(head_samples, u64::min);
        (
            self.shown
                .iter()
                .map(|(i, p)| (*i, p.summary_at(k)))
                .collect(),
            k,
        )
    }

    fn save(&mut self) -> AppResult<()> {
        let text = serde_json::to_string(&self.entries).unwrap_or_else(|_| "[]".into());
        self.store.save(&text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::preset::builtin;

    /// A store two libraries share, as two loads of a page share the browser's storage.
    #[derive(Clone, Default)]
    struct Shared(std::rc::Rc<std::cell::RefCell<Option<String>>>);

    impl Store for Shared {
        fn load(&self) -> Option<String> {
            self.0.borrow().clone()
        }
        fn save(&mut self, text: &str) -> AppResult<()> {
            *self.0.borrow_mut() = Some(text.to_string());
            Ok(())
        }
    }

    #[test]
    fn runs_survive_a_reload_and_shown_ones_compare_over_their_common_time() {
        let store = Shared::default();
        let mut lib = Library::new(Box::new(store.clone()));
        let mut a = builtin("paper").unwrap();
        a.until = Some(1.0);
        let mut b = builtin("flat").unwrap();
        b.until = Some(2.0);
        assert_eq!(lib.add("paper 1 s", &a).unwrap(), 0);
        assert_eq!(lib.add("flat 2 s", &b).unwrap(), 1);
        assert!(lib.add("  ", &a).is_err(), "a name is needed");
        // The same name replaces.
        assert_eq!(lib.add("paper 1 s", &a).unwrap(), 0);
        let again = Library::new(Box::new(store.clone()));
        assert_eq!(
            again.entries(),
            lib.entries(),
            "a reload reads the same runs"
        );
        assert_eq!(again.entries()[1].link, "v=1&preset=flat&until=2");
        lib.show(0, true).unwrap();
        lib.show(1, true).unwrap();
        while lib.catching_up() {
            for p in lib.shown_mut() {
                p.catch_up(1.0);
            }
        }
        let (sums, k) = lib.summaries_over(5000);
        assert_eq!(k, 1000, "the shortest run sets the window");
        assert_eq!(sums.len(), 2);
        let flat_1s = biped_core::run::walk(&builtin("flat").unwrap(), 1.0, |_| {})
            .unwrap()
            .summary();
        assert_eq!(
            sums[1].1.trace_hash, flat_1s.trace_hash,
            "flat over the common second"
        );
        lib.remove(0).unwrap();
        assert!(lib.is_shown(0), "flat moved to index 0 and is still shown");
        assert_eq!(Library::new(Box::new(store)).entries().len(), 1);
    }

    #[test]
    fn an_unreadable_store_starts_empty_and_says_so() {
        let lib = Library::new(Box::new(Memory(Some("not json".into()))));
        assert!(lib.entries().is_empty());
        assert!(lib.load_error.as_deref().unwrap().contains("does not read"));
    }
}
