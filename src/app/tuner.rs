//! The tuner without its drawing: the session (the walk, its links and undo, messages, exports,
//! what the window shows) and the background jobs, and the logic of a frame that is not
//! drawing — follow the address bar, advance the walk within its budget, advance the exports and
//! the jobs, publish the link. The UI (`ui`) draws a [`Tuner`] and changes it through its
//! methods and [`crate::app::command::Command`]s; the JS API (`crate::web`) does the same.

use super::error::{AppError, AppResult};
use super::jobs::{
    map::Robustness, push_test::PushTest, return_map::ReturnMap, tune::AutoTune, Request,
};
use super::session::download;
use super::session::driver::Driver;
use super::session::export::CsvExport;
use super::session::library::{Library, Store};
use super::session::link_history::{self, UrlSync};
use super::session::messages::Messages;
use super::session::prefs::Prefs;
use super::session::recording;
use super::session::video::Video;
use super::session::view::{ThemeChoice, View};
use biped_core::jobs::JobKind;
use biped_core::preset::{
    builtin, comparison_fragment, fragment, map_part, parse_link, tune_part, Notice, Preset,
    MAP_KEY, TUNE_KEY,
};
use std::collections::BTreeMap;
use web_time::Instant;

/// Share of a frame the simulation may take (the rest is drawing and layout).
const SIM_SHARE: f64 = 0.4;
/// Least and most simulation time per frame, s.
const SIM_BUDGET_S: (f64, f64) = (0.006, 0.04);
/// Time per frame a CSV export may take, s.
const EXPORT_BUDGET_S: f64 = 0.008;

/// Frame-time statistics for the status line and `window.biped.state()`.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameStats {
    /// Mean time between frames, ms (exponential average).
    pub frame_ms: f64,
    /// Time spent in the app's own update (simulation, geometry, UI layout), ms.
    pub update_ms: f64,
    /// The same, of the last frame alone, ms.
    pub update_ms_last: f64,
    /// Frames drawn.
    pub frames: u64,
}

/// The tuner's state.
pub struct Tuner {
    /// The walk.
    pub driver: Driver,
    /// Problems with the last link opened, shown until dismissed.
    pub notices: Vec<Notice>,
    /// The link as the user gave it, when parts of it were refused (shown with the notices).
    pub pasted: Option<String>,
    /// Rendering backend ("webgpu", "webgl2", "vulkan", …).
    pub backend: String,
    /// Why that backend (the page's choice, a query parameter, the adapter).
    pub backend_reason: String,
    /// The first frame has been drawn.
    pub ready: bool,
    /// Frame statistics.
    pub stats: FrameStats,
    /// Messages for the status line (copied link, saved file, clamped value …).
    pub messages: Messages,
    /// What the window shows: plots, drawer, overlays.
    pub view: View,
    /// The display preferences kept across reloads (the theme).
    pub prefs: Prefs,
    /// The robustness map (its own window).
    pub map: Robustness,
    /// The push test (its own window).
    pub push: PushTest,
    /// The live return map's fixed point.
    pub return_map: ReturnMap,
    /// The auto-tune (its own window).
    pub tune: AutoTune,
    /// The runs kept to compare with.
    pub library: Library,
    /// Text to put on the clipboard (the UI does, next frame).
    pub clipboard: Option<String>,
    /// Record: the wish for a video of the window and the page recorder's report.
    pub video: Video,
    started: Instant,
    url: UrlSync,
    force_entry: bool,
    last_frame: Option<Instant>,
    wall_dt: f64,
    export: Option<CsvExport>,
    csv_reads: BTreeMap<u32, recording::Snapshot>,
    next_read: u32,
}

impl Tuner {
    /// The tuner on the link in `url`'s address bar (or the paper preset), with the run library
    /// kept in `store`.
    pub fn new(
        url: UrlSync,
        store: Box<dyn Store>,
        backend: String,
        backend_reason: String,
    ) -> Self {
        let frag = url.shown().to_string();
        let (preset, mut notices, other) = if frag.is_empty() {
            (builtin("paper").expect("built-in preset"), Vec::new(), None)
        } else {
            let p = parse_link(&frag);
            (p.preset, p.notices, p.compare)
        };
        let mut driver = Driver::new(preset).unwrap_or_else(|e| {
            notices.push(Notice {
                key: String::new(),
                message: format!("the link's preset cannot start: {e}; opened paper instead"),
            });
            Driver::new(builtin("paper").expect("built-in preset")).expect("paper starts")
        });
        pin_from_link(&mut driver, other, &mut notices);
        let mut map = Robustness::default();
        if let Some(m) = map_part(&frag) {
            if let Err(e) = map.from_link(&m) {
                notices.push(Notice {
                    key: MAP_KEY.into(),
                    message: e.to_string(),
                });
            }
        }
        let pasted = (!notices.is_empty()).then(|| frag.clone());
        let library = Library::new(store);
        let mut messages = Messages::default();
        if let Some(e) = &library.load_error {
            messages.warn(e.clone());
        }
        let mut t = Self {
            driver,
            notices,
            pasted,
            backend,
            backend_reason,
            ready: false,
            stats: FrameStats::default(),
            messages,
            view: View::default(),
            prefs: Prefs::default(),
            map,
            push: PushTest::default(),
            return_map: ReturnMap::default(),
            tune: AutoTune::default(),
            library,
            clipboard: None,
            video: Video::default(),
            started: Instant::now(),
            url,
            force_entry: false,
            last_frame: None,
            wall_dt: 0.0,
            export: None,
            csv_reads: BTreeMap::new(),
            next_read: 1,
        };
        t.start_tune_from_link(&frag);
        if !t.notices.is_empty() && t.pasted.is_none() {
            t.pasted = Some(frag.clone());
        }
        let applied = t.full_fragment();
        if t.pasted.is_some() {
            t.url.applied(&applied);
        } else {
            t.url.replace(&applied);
        }
        t
    }

    /// Chooses the theme and keeps the choice across reloads (one that cannot be kept still
    /// applies, and the status line says why it was not kept).
    pub fn set_theme(&mut self, choice: ThemeChoice) {
        if let Err(e) = self.prefs.set_theme(choice) {
            self.messages.warn(format!("theme {}: {e}", choice.name()));
        }
    }

    /// [`Self::set_theme`] by the choice's name (`system`, `light`, `dark`: the JS API); a name
    /// that is none of them changes nothing.
    pub fn set_theme_named(&mut self, name: &str) -> AppResult<()> {
        let choice = ThemeChoice::by_name(name).ok_or_else(|| AppError::Theme(name.into()))?;
        self.set_theme(choice);
        Ok(())
    }

    // --- Links ----------------------------------------------------------------------------

    /// The fragment of what is shown: the run (with run A when one is pinned), the map's
    /// settings when it is open, and the auto-tune's search while its window is open on the run
    /// it started from (a link is one run: after Adopt the run is another one, whose link
    /// would start a different search).
    pub fn full_fragment(&self) -> String {
        let mut f = share_fragment(&self.driver);
        if let Some(m) = self.map.link_part() {
            f.push_str(&format!("&{MAP_KEY}={m}"));
        }
        if let Some(t) = self.tune.link_part(&self.driver.preset().without_events()) {
            f.push_str(&format!("&{TUNE_KEY}={t}"));
        }
        f
    }

    /// Starts the search a link's `tune=` part describes, from the link's run; a refused one
    /// is a notice.
    fn start_tune_from_link(&mut self, text: &str) {
        let Some(part) = tune_part(text) else {
            return;
        };
        let start = fragment(&self.driver.preset().without_events());
        let now = self.now_s();
        let r = biped_core::tune::Spec::parse(&part, &start)
            .map_err(|e| AppError::job(JobKind::Tune, e))
            .and_then(|spec| self.tune.start(&spec, now));
        if let Err(e) = r {
            self.notices.push(Notice {
                key: TUNE_KEY.into(),
                message: e.to_string(),
            });
        }
    }

    /// Starts an auto-tune of the window's settings from the current run (its events left
    /// out: a tune is of the run's parameters).
    pub fn start_tune(&mut self) -> AppResult<()> {
        let spec = self.tune.settings.spec(self.driver.preset());
        let now = self.now_s();
        self.tune.start(&spec, now)?;
        self.force_entry = true;
        Ok(())
    }

    /// Starts an auto-tune from a text (the JS API): the search's own text, from the current
    /// run (its events left out), or a share link with a `tune=` part, opened first so the
    /// search starts from its run.
    pub fn start_tune_text(&mut self, text: &str) -> AppResult<()> {
        if text.contains(&format!("{TUNE_KEY}=")) {
            self.open_link(text);
            return match self.notices.iter().find(|n| n.key == TUNE_KEY) {
                Some(n) => Err(AppError::job(JobKind::Tune, &n.message)),
                None if self.tune.search().is_none() => {
                    Err(AppError::job(JobKind::Tune, "the link has no search"))
                }
                None => Ok(()),
            };
        }
        let start = fragment(&self.driver.preset().without_events());
        let spec = biped_core::tune::Spec::parse(text, &start)
            .map_err(|e| AppError::job(JobKind::Tune, e))?;
        let now = self.now_s();
        self.tune.start(&spec, now)?;
        self.force_entry = true;
        Ok(())
    }

    /// Opens evaluation `index` of the auto-tune (the best without one) as the current run:
    /// one history entry, so Undo returns to the run before.
    pub fn adopt_tuned(&mut self, index: Option<usize>) -> AppResult<()> {
        let link = self.tune.adopt_link(index)?;
        self.open_link(&link);
        Ok(())
    }

    /// The share link of what is loaded (with run A when one is pinned, and the map's settings
    /// when it is open).
    pub fn link(&self) -> String {
        format!("{}#{}", link_history::base_url(), self.full_fragment())
    }

    /// The address bar, as last seen or written.
    pub fn address_bar(&self) -> &str {
        self.url.shown()
    }

    /// Whether there is an edit to undo / to redo.
    pub fn can_undo_redo(&self) -> (bool, bool) {
        (self.url.can_undo(), self.url.can_redo())
    }

    /// The address bar itself (tests navigate it).
    pub fn url_mut(&mut self) -> &mut UrlSync {
        &mut self.url
    }

    /// Opens a share link or fragment (the JS API): the valid part is applied and started,
    /// every rejected part becomes a notice, and a link that cannot start keeps the last good
    /// parameters. What is applied becomes a new history entry (undo returns to what was before).
    pub fn open_link(&mut self, text: &str) {
        self.load_link(text);
        self.force_entry = true;
    }

    /// Loads a built-in preset from the toolbar's menu (a new history entry).
    pub fn open_preset(&mut self, name: &str) {
        if let Some(p) = builtin(name) {
            match self.driver.load(p) {
                Ok(()) => {
                    self.notices.clear();
                    self.pasted = None;
                }
                Err(e) => self.messages.warn(e.to_string()),
            }
            self.force_entry = true;
        }
    }

    /// Parses and loads a link; the notices say what was refused.
    fn load_link(&mut self, text: &str) {
        let parsed = parse_link(text);
        self.notices = parsed.notices;
        if let Err(e) = self.driver.load(parsed.preset) {
            self.notices.push(Notice {
                key: String::new(),
                message: format!("the link's preset cannot start: {e}; kept the previous one"),
            });
        }
        self.driver.unpin();
        pin_from_link(&mut self.driver, parsed.compare, &mut self.notices);
        match map_part(text) {
            Some(m) => {
                if let Err(e) = self.map.from_link(&m) {
                    self.notices.push(Notice {
                        key: MAP_KEY.into(),
                        message: e.to_string(),
                    });
                }
            }
            None => self.map.open = false,
        }
        if tune_part(text).is_some() {
            self.start_tune_from_link(text);
        }
        self.pasted = (!self.notices.is_empty()).then(|| text.to_string());
    }

    /// Opens a fragment the address bar got from elsewhere (typed, pasted, back/forward). When
    /// parts of it were refused the address bar keeps it as given, so it can be corrected;
    /// otherwise it shows what was applied.
    fn open_navigated(&mut self, frag: &str) {
        self.load_link(frag);
        let applied = self.full_fragment();
        if self.notices.is_empty() {
            self.url.replace(&applied);
        } else {
            self.url.applied(&applied);
        }
    }

    /// Someone else changed the fragment (back/forward, undo/redo, an edited or pasted URL). A
    /// change of the events only (an undone gain edit or push during the run) goes back to where
    /// the events differ and goes on from there, as the edit itself did; anything else opens the
    /// link and restarts.
    fn follow_url(&mut self) {
        let Some(frag) = self.url.navigated() else {
            return;
        };
        let parsed = parse_link(&frag);
        let same_map = map_part(&frag) == self.map.link_part()
            && tune_part(&frag) == self.tune.link_part(&parsed.preset.without_events());
        let same_a = parsed.compare.as_ref().map(fragment)
            == self.driver.pinned().map(|p| fragment(&p.preset));
        if same_map
            && same_a
            && parsed.notices.is_empty()
            && self.driver.follow_events(&parsed.preset)
        {
            self.notices.clear();
            self.pasted = None;
            return;
        }
        self.open_navigated(&frag);
    }

    /// Opens cell `c` of the map in the main view: its first run's link (with the map's
    /// duration as stop time), the map staying as it is.
    pub fn open_map_cell(&mut self, c: usize) -> AppResult<()> {
        let link = self.map.cell_link(c).ok_or(AppError::NoCell(c))?;
        let parsed = parse_link(&link);
        self.driver
            .load(parsed.preset)
            .map_err(|e| AppError::job(JobKind::Map, format!("cell {c} cannot start: {e}")))?;
        self.notices = parsed.notices;
        self.driver.set_playing(true);
        self.force_entry = true;
        Ok(())
    }

    /// Undoes the last settled edit (the browser's Back); false when there is none.
    pub fn undo(&mut self) -> bool {
        let ok = self.url.undo();
        if !ok {
            self.messages.info("nothing to undo");
        }
        ok
    }

    /// Redoes an undone edit (the browser's Forward); false when there is none.
    pub fn redo(&mut self) -> bool {
        let ok = self.url.redo();
        if !ok {
            self.messages.info("nothing to redo");
        }
        ok
    }

    // --- Parameters ----------------------------------------------------------------------

    /// Sets one parameter by key (the JS API); the error names the problem.
    pub fn set_param(&mut self, key: &str, value: &str) -> AppResult<()> {
        let p = biped_core::preset::param_or_err(key)?;
        let v = p.parse(value)?;
        if p.live {
            // As the panel does.
            self.driver.set_live(p, v)
        } else {
            self.driver.set_on_reset(p, v)
        }
    }

    /// Restarts with the current parameters; a preset that cannot start keeps the walk and says
    /// why in the status line.
    pub fn reset(&mut self) {
        if let Err(e) = self.driver.reset() {
            self.messages.warn(format!("not reset: {e}"));
        }
    }

    // --- The run library ------------------------------------------------------------------

    /// Keeps the current run in the library as `name`, with the stop time it runs to (its own,
    /// or the time reached), so it replays as far as it went. Returns its index.
    pub fn library_add(&mut self, name: &str) -> AppResult<usize> {
        let mut p = self.driver.preset().clone();
        if p.until.is_none() {
            let k = self.driver.head().samples();
            if k == 0 {
                return Err(AppError::Library(
                    "nothing to keep yet: let the walk run first".into(),
                ));
            }
            p.until = Some(biped_core::events::sample_time(k, self.driver.control_dt()));
        }
        let i = self.library.add(name, &p)?;
        self.messages
            .info(format!("kept '{}' in the run library", name.trim()));
        Ok(i)
    }

    /// Opens run `i` of the library as the current run (a new history entry).
    pub fn library_open(&mut self, i: usize) -> AppResult<()> {
        let link = self
            .library
            .entries()
            .get(i)
            .map(|e| e.link.clone())
            .ok_or_else(|| AppError::Library(format!("no run {i} in the library")))?;
        self.open_link(&link);
        Ok(())
    }

    // --- Exports --------------------------------------------------------------------------

    /// Starts "Download CSV" (formatted over the next frames; the status line says when done).
    pub fn start_export(&mut self) {
        if self.export.is_some() {
            self.messages.info("a CSV export is already running");
            return;
        }
        match CsvExport::start(&self.driver) {
            Ok(job) => self.export = Some(job),
            Err(e) => self.messages.warn(e.to_string()),
        }
    }

    /// The running CSV export's progress, 0 … 1, if one runs.
    pub fn exporting(&self) -> Option<f64> {
        self.export.as_ref().map(|e| e.progress())
    }

    /// Saves the map's `results.jsonl` (a download in the browser).
    pub fn save_map_results(&mut self) {
        let fp = self.map.fingerprint().unwrap_or_default();
        match download::save_results(&fp, &self.map.results()) {
            Ok(m) => self.messages.info(m),
            Err(e) => self.messages.warn(e.to_string()),
        }
    }

    /// Freezes the recording for `window.biped.csv()`: returns a handle and the number of rows.
    pub fn csv_open(&mut self) -> (u32, usize) {
        let id = self.next_read;
        self.next_read = self.next_read.wrapping_add(1).max(1);
        let snap = self.driver.recording().snapshot();
        let n = snap.len();
        // Keep at most a few readers: a page that never closes its reads cannot pile them up.
        while self.csv_reads.len() >= 4 {
            self.csv_reads.pop_first();
        }
        self.csv_reads.insert(id, snap);
        (id, n)
    }

    /// Rows `start .. start + n` of a frozen recording as CSV (the header comes with row 0).
    pub fn csv_chunk(&self, id: u32, start: usize, n: usize) -> Option<String> {
        self.csv_reads
            .get(&id)
            .map(|s| super::session::export::csv_chunk(s, start, n))
    }

    /// Releases a frozen recording.
    pub fn csv_close(&mut self, id: u32) {
        self.csv_reads.remove(&id);
    }

    // --- Background jobs ------------------------------------------------------------------

    /// Seconds since the tuner started (the jobs' clock).
    pub fn now_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// The next instruction for the page's worker pool, of any kind, as JSON ("" when none).
    pub fn job_request(&mut self) -> Option<Request> {
        self.return_map
            .take_request()
            .or_else(|| self.push.take_request())
            .or_else(|| self.tune.take_request())
            .or_else(|| self.map.take_request())
    }

    /// A worker's row for run `index` of job `kind` number `generation`.
    pub fn job_row(&mut self, kind: JobKind, generation: u64, index: usize, row: &str) {
        let now = self.now_s();
        match kind {
            JobKind::Map => self.map.add_row(generation, index, row, now),
            JobKind::Push => self.push.add_row(generation, index, row, now),
            JobKind::Fixed => self.return_map.add_row(generation, index, row, now),
            JobKind::Tune => self.tune.add_row(generation, index, row, now),
        }
    }

    /// A worker failed on job `kind` number `generation` (a refused spec or run, or a worker
    /// lost: `message` says which).
    pub fn job_failed(&mut self, kind: JobKind, generation: u64, message: &str) {
        match kind {
            JobKind::Map => self.map.worker_failed(generation, message),
            JobKind::Push => self.push.failed(generation, message),
            JobKind::Fixed => self.return_map.failed(generation, message),
            JobKind::Tune => {
                let now = self.now_s();
                self.tune.failed(generation, message, now)
            }
        }
    }

    /// Whether a job is computing (the frame repaints to take its rows).
    pub fn jobs_running(&self) -> bool {
        self.map.running()
            || self.push.running()
            || self.return_map.computing()
            || self.tune.running()
    }

    fn jobs_tick(&mut self) {
        let now = self.now_s();
        let preset = self.driver.preset().clone();
        self.map.tick(now, &preset);
        self.push.tick(now);
        self.return_map.tick(now, &preset);
        self.tune.tick(now);
        if let Some(best) = self.tune.best_to_show() {
            let parsed = parse_link(&best);
            if let Err(e) = self.driver.pin_preset(parsed.preset) {
                self.messages
                    .warn(format!("the best cannot be shown as A: {e}"));
            }
        }
        if let Some(c) = self.map.open_request.take() {
            if let Err(e) = self.open_map_cell(c) {
                self.messages.warn(e.to_string());
            }
        }
        if let Some(link) = self.push.open_request.take() {
            self.open_link(&link);
        }
    }

    // --- The frame ------------------------------------------------------------------------

    /// Everything of a frame before drawing: messages' clock, the address bar, the walk (within
    /// its budget), the CSV export, the jobs. `now_s` is the UI's clock.
    pub fn logic(&mut self, now_s: f64) {
        self.messages.tick(now_s);
        self.follow_url();
        self.simulate();
        self.driver.ab_table();
        self.export_step();
        self.jobs_tick();
    }

    /// After drawing: publishes the link to the address bar (once a mouse pull ends: while it
    /// pulls, the fragment grows by 20 events a second and browsers limit how often the URL may
    /// change) and records the frame's statistics.
    pub fn publish(&mut self, now_s: f64, dragging: bool, update_ms: f64) {
        if self.driver.pull().is_none() {
            let frag = self.full_fragment();
            self.url.publish(
                &frag,
                now_s,
                std::mem::take(&mut self.force_entry),
                dragging,
            );
        }
        self.update_stats(update_ms);
    }

    /// Whether the next frame should come at once (something moves or is computed).
    pub fn wants_repaint(&self, now_s: f64) -> bool {
        self.driver.playing()
            || self.driver.pull().is_some()
            || self.driver.pinned().is_some_and(|p| !p.done())
            || self.library.catching_up()
            || self.messages.active(now_s)
            || self.export.is_some()
    }

    /// Advances the walk by the wall time since the last frame, within a bounded share of the
    /// frame: 6 ms at 60 Hz, up to 40 % of a slower frame (software rendering), never more than
    /// 40 ms, so the page always stays responsive.
    fn simulate(&mut self) {
        let wall_dt = self
            .last_frame
            .map(|t| t.elapsed().as_secs_f64())
            .unwrap_or(0.0);
        self.last_frame = Some(Instant::now());
        self.wall_dt = wall_dt;
        let budget =
            (SIM_SHARE * self.stats.frame_ms / 1000.0).clamp(SIM_BUDGET_S.0, SIM_BUDGET_S.1);
        let t0 = Instant::now();
        self.driver.advance_frame(wall_dt, budget);
        // Run A of a comparison goes on to its stop time with what is left of the budget (at
        // least a tenth of it, so it gets there while B is paused too).
        if let Some(p) = self.driver.pinned_mut() {
            let left = (budget - t0.elapsed().as_secs_f64()).max(0.1 * budget);
            p.catch_up(left);
        }
        // So do the library's shown runs, sharing what is left.
        for p in self.library.shown_mut() {
            let left = (budget - t0.elapsed().as_secs_f64()).max(0.05 * budget);
            p.catch_up(left);
        }
    }

    /// Advances a running CSV export by one frame's share.
    fn export_step(&mut self) {
        if let Some(job) = self.export.as_mut() {
            if let Some(done) = job.step(EXPORT_BUDGET_S) {
                self.export = None;
                match done {
                    Ok(m) => self.messages.info(m),
                    Err(e) => self.messages.warn(e.to_string()),
                }
            }
        }
    }

    /// Frame statistics: exponential averages of the frame interval and of the update's cost.
    fn update_stats(&mut self, update_ms: f64) {
        self.stats.frames += 1;
        let k = if self.stats.frames < 10 { 0.5 } else { 0.05 };
        self.stats.update_ms += k * (update_ms - self.stats.update_ms);
        self.stats.update_ms_last = update_ms;
        if self.wall_dt > 0.0 {
            self.stats.frame_ms += k * (self.wall_dt * 1000.0 - self.stats.frame_ms);
        }
        self.ready = true;
    }
}

/// The fragment the URL and Copy link carry: the run, and run A when one is pinned.
pub fn share_fragment(d: &Driver) -> String {
    match d.pinned() {
        Some(p) => comparison_fragment(d.preset(), &p.preset),
        None => fragment(d.preset()),
    }
}

/// Pins a link's comparison run (`a=`), with a notice when it cannot run.
fn pin_from_link(d: &mut Driver, other: Option<Preset>, notices: &mut Vec<Notice>) {
    if let Some(a) = other {
        if let Err(e) = d.pin_preset(a) {
            notices.push(Notice {
                key: "a".into(),
                message: format!("a: the compared run cannot start: {e}; no comparison"),
            });
        }
    }
}
