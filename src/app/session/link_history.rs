//! The page URL: reading the fragment, writing it without flooding the browser history, undo and
//! redo through that same history, and the app's own address for share links. All
//! `window`/`location`/`history` access is in [`Browser`]; native builds (and the tests) use
//! [`Memory`], a history of their own with the same behaviour.
//!
//! Undo is the browser's Back, redo its Forward: every settled edit is one history entry (a
//! slider drag is one entry, not one per frame), so Ctrl+Z, the Back button and a shared link's
//! history all agree. Entries the app pushed carry their position in `history.state`, which
//! tells how far back undo can go (not past the page's first entry) and whether there is
//! anything to redo.

/// The app's address without the fragment (the base of share links).
pub fn base_url() -> String {
    #[cfg(target_arch = "wasm32")]
    {
        if let Some(href) = web_sys::window().and_then(|w| w.location().href().ok()) {
            return href.split('#').next().unwrap_or(&href).to_string();
        }
    }
    crate::DEFAULT_BASE_URL.to_string()
}

/// Where the fragment lives: the browser's address bar and history, or a stand-in.
pub trait AddressBar {
    /// The fragment shown, without '#'.
    fn fragment(&self) -> Option<String>;
    /// The position stored with the current entry, if the app wrote it.
    fn position(&self) -> Option<u32>;
    /// Writes `fragment` as a new entry (`push`) or over the current one, with `position`.
    fn write(&mut self, fragment: &str, push: bool, position: u32);
    /// Moves `delta` entries through the history (the fragment changes now or soon after).
    fn go(&mut self, delta: i32);
}

/// The browser's location and history.
#[derive(Default)]
pub struct Browser;

impl AddressBar for Browser {
    fn fragment(&self) -> Option<String> {
        #[cfg(target_arch = "wasm32")]
        {
            let hash = web_sys::window()?.location().hash().ok()?;
            let h = hash.strip_prefix('#').unwrap_or(&hash);
            return Some(h.to_string());
        }
        #[allow(unreachable_code)]
        None
    }

    fn position(&self) -> Option<u32> {
        #[cfg(target_arch = "wasm32")]
        {
            let state = web_sys::window()?.history().ok()?.state().ok()?;
            return state.as_f64().map(|v| v as u32);
        }
        #[allow(unreachable_code)]
        None
    }

    fn write(&mut self, fragment: &str, push: bool, position: u32) {
        #[cfg(target_arch = "wasm32")]
        {
            let Some(w) = web_sys::window() else { return };
            let Ok(h) = w.history() else { return };
            let url = format!("#{fragment}");
            let state = wasm_bindgen::JsValue::from_f64(position as f64);
            let r = if push {
                h.push_state_with_url(&state, "", Some(&url))
            } else {
                h.replace_state_with_url(&state, "", Some(&url))
            };
            if r.is_err() {
                log::warn!("could not update the page URL");
            }
        }
        #[cfg(not(target_arch = "wasm32"))]
        let _ = (fragment, push, position);
    }

    fn go(&mut self, delta: i32) {
        #[cfg(target_arch = "wasm32")]
        if let Some(h) = web_sys::window().and_then(|w| w.history().ok()) {
            let _ = h.go_with_delta(delta);
        }
        #[cfg(not(target_arch = "wasm32"))]
        let _ = delta;
    }
}

/// A history kept in memory (native builds, tests): entries and the current index.
#[derive(Default)]
pub struct Memory {
    entries: Vec<(String, Option<u32>)>,
    index: usize,
}

impl Memory {
    /// A history whose only entry shows `fragment`.
    pub fn new(fragment: &str) -> Self {
        Self {
            entries: vec![(fragment.to_string(), None)],
            index: 0,
        }
    }

    /// Someone types a new fragment into the address bar (a new entry the app did not write).
    pub fn navigate(&mut self, fragment: &str) {
        self.entries.truncate(self.index + 1);
        self.entries.push((fragment.to_string(), None));
        self.index += 1;
    }
}

impl AddressBar for Memory {
    fn fragment(&self) -> Option<String> {
        self.entries.get(self.index).map(|e| e.0.clone())
    }

    fn position(&self) -> Option<u32> {
        self.entries.get(self.index).and_then(|e| e.1)
    }

    fn write(&mut self, fragment: &str, push: bool, position: u32) {
        if push || self.entries.is_empty() {
            self.entries.truncate(self.index + 1);
            self.entries.push((fragment.to_string(), Some(position)));
            self.index = self.entries.len() - 1;
        } else {
            self.entries[self.index] = (fragment.to_string(), Some(position));
        }
    }

    fn go(&mut self, delta: i32) {
        let i = self.index as i64 + delta as i64;
        if i >= 0 && (i as usize) < self.entries.len() {
            self.index = i as usize;
        }
    }
}

/// The address bar the app uses on this platform.
#[cfg(target_arch = "wasm32")]
pub type Platform = Browser;
/// The address bar the app uses on this platform.
#[cfg(not(target_arch = "wasm32"))]
pub type Platform = Memory;

/// Keeps the URL in step with the preset: the first change after a pause opens a history entry,
/// the changes that follow within [`SETTLE`] seconds (a slider drag) replace it; a fragment that
/// changes under us (back/forward, undo/redo, an edited or pasted URL) is reported to be loaded.
pub struct UrlSync<B: AddressBar = Platform> {
    bar: B,
    /// The fragment in the address bar as last seen or written (a pasted link stays as pasted).
    shown: String,
    /// The preset's fragment as last published.
    published: String,
    last_change: f64,
    open: bool,
    /// This entry's position among the entries the app wrote (0: the page's first).
    position: u32,
    /// The highest position written since the last new branch (what redo can reach).
    top: u32,
}

/// Seconds without change after which the next change opens a new history entry.
pub const SETTLE: f64 = 1.0;

impl<B: AddressBar> UrlSync<B> {
    /// Starts from the address bar's current fragment.
    pub fn new(mut bar: B) -> Self {
        let shown = bar.fragment().unwrap_or_default();
        let position = bar.position().unwrap_or(0);
        if bar.position().is_none() && !shown.is_empty() {
            // Mark the page's first entry as ours (undo stops there), keeping its text.
            bar.write(&shown, false, position);
        }
        Self {
            bar,
            published: shown.clone(),
            shown,
            last_change: f64::NEG_INFINITY,
            open: false,
            position,
            top: position,
        }
    }

    /// The address bar (tests drive the [`Memory`] one through it).
    pub fn bar_mut(&mut self) -> &mut B {
        &mut self.bar
    }

    /// A fragment that someone else put in the URL since the last call, if any.
    pub fn navigated(&mut self) -> Option<String> {
        let now = self.bar.fragment()?;
        if now == self.shown {
            return None;
        }
        self.shown = now.clone();
        self.published = now.clone();
        self.open = false;
        match self.bar.position() {
            Some(p) => self.position = p,
            None => {
                // A fragment typed or pasted into the address bar: a new entry after ours.
                self.position += 1;
                self.top = self.position;
                self.bar.write(&now, false, self.position);
            }
        }
        Some(now)
    }

    /// Publishes the preset's fragment at time `now` (s); `new_entry` forces a history entry
    /// (loading a preset), `dragging` keeps the entry open.
    pub fn publish(&mut self, frag: &str, now: f64, new_entry: bool, dragging: bool) {
        if dragging {
            self.last_change = now;
        }
        if now - self.last_change > SETTLE {
            self.open = false;
        }
        if frag == self.published {
            return;
        }
        let push = new_entry || !self.open;
        if push {
            self.position += 1;
            self.top = self.position;
        }
        self.bar.write(frag, push, self.position);
        self.shown = frag.to_string();
        self.published = frag.to_string();
        self.last_change = now;
        self.open = !new_entry;
    }

    /// Records `frag` as what is applied without touching the address bar (after opening a link
    /// with problems: the address bar keeps the link as the user gave it, the next edit replaces
    /// it with a new entry).
    pub fn applied(&mut self, frag: &str) {
        self.published = frag.to_string();
        self.open = false;
    }

    /// Rewrites the current entry with what is applied.
    pub fn replace(&mut self, frag: &str) {
        self.bar.write(frag, false, self.position);
        self.shown = frag.to_string();
        self.published = frag.to_string();
    }

    /// There is an earlier entry of this page to go back to.
    pub fn can_undo(&self) -> bool {
        self.position > 0
    }

    /// There is a later entry to go forward to.
    pub fn can_redo(&self) -> bool {
        self.position < self.top
    }

    /// Goes one entry back (the change arrives through [`Self::navigated`]); false if none.
    pub fn undo(&mut self) -> bool {
        if !self.can_undo() {
            return false;
        }
        self.open = false;
        self.bar.go(-1);
        true
    }

    /// Goes one entry forward; false if none.
    pub fn redo(&mut self) -> bool {
        if !self.can_redo() {
            return false;
        }
        self.open = false;
        self.bar.go(1);
        true
    }

    /// The fragment in the address bar.
    pub fn shown(&self) -> &str {
        &self.shown
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sync(start: &str) -> UrlSync<Memory> {
        UrlSync::new(Memory::new(start))
    }

    #[test]
    fn a_drag_is_one_entry_and_undo_redo_walk_the_entries() {
        let mut u = sync("v=1&preset=paper");
        assert!(!u.can_undo() && !u.can_redo());
        // A drag: many changes within SETTLE, one entry.
        for (i, t) in [0.0, 0.1, 0.2, 0.3].iter().enumerate() {
            u.publish(&format!("v=1&preset=paper&kv={i}"), 10.0 + t, false, true);
        }
        // Settled; a typed value 2 s later is a second entry.
        u.publish("v=1&preset=paper&kv=9", 12.5, false, false);
        assert!(u.can_undo() && !u.can_redo());
        assert!(u.undo());
        assert_eq!(u.navigated().as_deref(), Some("v=1&preset=paper&kv=3"));
        assert!(u.undo());
        assert_eq!(u.navigated().as_deref(), Some("v=1&preset=paper"));
        assert!(!u.can_undo(), "not past the page's first entry");
        assert!(!u.undo());
        assert!(u.can_redo());
        assert!(u.redo());
        assert_eq!(u.navigated().as_deref(), Some("v=1&preset=paper&kv=3"));
        // A new edit after an undo drops what could be redone (the browser does the same).
        u.publish("v=1&preset=paper&kv=5", 20.0, false, false);
        assert!(!u.can_redo());
        assert!(u.undo());
        assert_eq!(u.navigated().as_deref(), Some("v=1&preset=paper&kv=3"));
        assert_eq!(u.navigated(), None, "reported once");
    }

    #[test]
    fn a_pasted_link_stays_in_the_address_bar_until_the_next_edit() {
        let mut u = sync("v=1&preset=paper");
        u.bar_mut().navigate("v=1&kv=abc&zz=1");
        assert_eq!(u.navigated().as_deref(), Some("v=1&kv=abc&zz=1"));
        // The app applied a cleaned version: the address bar keeps the pasted text.
        u.applied("v=1&preset=paper");
        u.publish("v=1&preset=paper", 5.0, false, false);
        assert_eq!(u.shown(), "v=1&kv=abc&zz=1");
        assert_eq!(u.navigated(), None);
        // The next edit becomes a new entry; undo returns to the pasted link.
        u.publish("v=1&preset=paper&kv=2", 9.0, false, false);
        assert_eq!(u.shown(), "v=1&preset=paper&kv=2");
        assert!(u.undo());
        assert_eq!(u.navigated().as_deref(), Some("v=1&kv=abc&zz=1"));
    }
}
