//! The tuner: one window (a browser canvas or a desktop window) with the walker drawn by our
//! renderer, the phase plot, the live plots, the parameter panel and the transport controls.
//!
//! The frame ([`TunerApp::ui`]) follows the URL, reads the keyboard, advances the walk within
//! a budget, lays out the window ([`layout`]) and publishes the preset to the URL. Each part of
//! the window is its own module, with an `impl TunerApp` block of its own: [`toolbar`],
//! [`status`], [`panel`] (the parameters), [`scene`] (walker and phase plot), [`plots`], [`help`]
//! (help overlay and shortcut sheet), [`keys`] (the shortcuts), [`timeline`] (the scrub bar),
//! [`experiment`] (events, pushes, run A), [`perturb`] (the mouse pull), [`compare`] (run A's
//! ghost and table). [`report`] is what the page's JS API and the browser tests read back of
//! what was drawn.

pub mod compare;
pub mod download;
pub mod driver;
pub mod experiment;
pub mod export;
pub mod help;
pub mod history;
pub mod jobs;
pub mod keys;
pub mod layout;
pub mod panel;
pub mod perturb;
pub mod plots;
pub mod push_test;
pub mod recording;
pub mod report;
pub mod return_map;
pub mod robustness;
pub mod scene;
pub mod slider;
pub mod status;
pub mod ticks;
pub mod timeline;
pub mod toolbar;
pub mod url;

#[cfg(test)]
mod layout_tests;

use crate::render::Renderer;
use biped_core::preset::{
    builtin, comparison_fragment, fragment, map_part, parse_link, Notice, Preset, MAP_KEY,
};
use driver::Driver;
use eframe::egui::{self, Color32};
use std::collections::BTreeMap;
use web_time::Instant;

/// The window's background: the clear colour, under every panel and the scene's sky. Nothing
/// large is filled on top of it (in software rendering each filled pixel of egui's shader costs
/// far more than the clear; see [`crate::render`]).
pub const BACKGROUND: Color32 = Color32::from_rgb(240, 244, 249);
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

/// The application.
pub struct TunerApp {
    /// The walk.
    pub driver: Driver,
    /// Problems with the last link opened, shown until dismissed.
    pub notices: Vec<Notice>,
    /// The link as the user gave it, when parts of it were refused (shown with the notices).
    pub pasted: Option<String>,
    /// Rendering backend ("webgpu", "webgl2", "vulkan", …).
    pub backend: String,
    /// The first frame has been drawn.
    pub ready: bool,
    /// Frame statistics.
    pub stats: FrameStats,
    /// Messages for the status line (copied link, saved file, clamped value …).
    pub messages: status::Messages,
    /// What the window shows: plots, drawer, overlays.
    pub view: layout::View,
    /// What the last frame drew, for the JS API and the tests.
    pub report: report::Report,
    /// The Robustness view (its own window).
    pub map: robustness::Robustness,
    /// The push test (its own window; its searches run in the robustness view's workers).
    pub push: push_test::PushTest,
    /// The live return map beside the phase plane.
    pub return_map: return_map::ReturnMap,
    started: Instant,
    url: url::UrlSync,
    force_entry: bool,
    renderer: Option<Renderer>,
    last_frame: Option<Instant>,
    wall_dt: f64,
    camera_x: f64,
    export: Option<export::CsvExport>,
    csv_reads: BTreeMap<u32, recording::Snapshot>,
    next_read: u32,
    /// A parameter slider has keyboard focus (it takes the arrow keys).
    slider_focused: bool,
    /// The time under the pointer in a plot (last frame), s.
    hover_time: Option<f64>,
    /// Where the walker's parts are on screen (for the help overlay).
    scene_points: scene::ScenePoints,
    /// Where the scene was drawn last frame (for the mouse pull and the JS API).
    scene_map: Option<perturb::ScreenMap>,
}

impl TunerApp {
    /// Creates the app from the page's fragment (or the paper preset).
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        let (renderer, backend) = match Renderer::install(cc) {
            Some((r, name)) => (Some(r), name),
            None => (None, "none".to_string()),
        };
        layout::style(&cc.egui_ctx);
        Self::with(
            url::UrlSync::new(url::Platform::default()),
            backend,
            renderer,
        )
    }

    fn with(url: url::UrlSync, backend: String, renderer: Option<Renderer>) -> Self {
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
        let mut map = robustness::Robustness::default();
        if let Some(m) = map_part(&frag) {
            if let Err(e) = map.from_link(&m) {
                notices.push(Notice {
                    key: MAP_KEY.into(),
                    message: e,
                });
            }
        }
        let pasted = (!notices.is_empty()).then(|| frag.clone());
        let w = driver.walker();
        let camera_x = w.sim.data.pose.point(&w.sim.model.hip)[0];
        let mut app = Self {
            driver,
            notices,
            pasted,
            backend,
            ready: false,
            stats: FrameStats::default(),
            messages: status::Messages::default(),
            view: layout::View::default(),
            report: report::Report::default(),
            map,
            push: push_test::PushTest::default(),
            return_map: return_map::ReturnMap::default(),
            started: Instant::now(),
            url,
            force_entry: false,
            renderer,
            last_frame: None,
            wall_dt: 0.0,
            camera_x,
            export: None,
            csv_reads: BTreeMap::new(),
            next_read: 1,
            slider_focused: false,
            hover_time: None,
            scene_points: scene::ScenePoints::default(),
            scene_map: None,
        };
        let applied = app.full_fragment();
        if app.pasted.is_some() {
            app.url.applied(&applied);
        } else {
            app.url.replace(&applied);
        }
        app
    }

    /// The fragment of what is shown: the run (with run A when one is pinned), and the map's
    /// settings when it is open.
    pub fn full_fragment(&self) -> String {
        let mut f = share_fragment(&self.driver);
        if let Some(m) = self.map.link_part() {
            f.push_str(&format!("&{MAP_KEY}={m}"));
        }
        f
    }

    /// Opens cell `c` of the map in the main view: its first run's link (with the map's
    /// duration as stop time), the map staying as it is.
    pub fn open_map_cell(&mut self, c: usize) -> Result<(), String> {
        let link = self
            .map
            .cell_link(c)
            .ok_or_else(|| format!("map: no cell {c}"))?;
        let parsed = parse_link(&link);
        self.notices = parsed.notices;
        self.driver.load(parsed.preset);
        if let Some(e) = self.driver.error.take() {
            return Err(format!("map: cell {c} cannot start: {e}"));
        }
        self.driver.playing = true;
        self.force_entry = true;
        Ok(())
    }

    /// Seconds since the app started, for the map's bookkeeping.
    pub fn now_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Opens a share link or fragment (the JS API): the valid part is applied and started,
    /// every rejected part becomes a notice, and a link that cannot start keeps the last good
    /// parameters. What is applied becomes a new history entry (undo returns to what was before).
    pub fn open_link(&mut self, text: &str) {
        self.load_link(text);
        self.force_entry = true;
    }

    /// Parses and loads a link; the notices say what was refused.
    fn load_link(&mut self, text: &str) {
        let parsed = parse_link(text);
        self.notices = parsed.notices;
        self.driver.load(parsed.preset);
        if let Some(e) = self.driver.error.take() {
            self.notices.push(Notice {
                key: String::new(),
                message: format!("the link's preset cannot start: {e}; kept the previous one"),
            });
        }
        self.driver.pinned = None;
        pin_from_link(&mut self.driver, parsed.compare, &mut self.notices);
        match map_part(text) {
            Some(m) => {
                if let Err(e) = self.map.from_link(&m) {
                    self.notices.push(Notice {
                        key: MAP_KEY.into(),
                        message: e,
                    });
                }
            }
            None => self.map.open = false,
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
        let same_map = map_part(&frag) == self.map.link_part();
        let same_a = parsed.compare.as_ref().map(fragment)
            == self.driver.pinned.as_ref().map(|p| fragment(&p.preset));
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

    /// Sets one parameter by key (the JS API); the error names the problem.
    pub fn set_param(&mut self, key: &str, value: &str) -> Result<(), String> {
        let p = biped_core::preset::param_or_err(key).map_err(|e| e.to_string())?;
        let v = p.parse(value).map_err(|e| e.to_string())?;
        if p.live {
            // As the panel does: an event at the sample being viewed (at the start, the run's
            // own value).
            self.driver.set_live(p, v)
        } else {
            self.driver.preset.set(p, v).map_err(|e| e.to_string())?;
            self.driver.pending_reset = true;
            Ok(())
        }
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

    /// The share link of what is loaded (with run A when one is pinned, and the map's settings
    /// when it is open).
    pub fn link(&self) -> String {
        format!("{}#{}", url::base_url(), self.full_fragment())
    }

    /// Starts "Download CSV" (formatted over the next frames; the status line says when done).
    pub fn start_export(&mut self) {
        if self.export.is_some() {
            self.messages.info("a CSV export is already running");
            return;
        }
        match export::CsvExport::start(&self.driver) {
            Ok(job) => self.export = Some(job),
            Err(e) => self.messages.warn(format!("could not save the CSV: {e}")),
        }
    }

    /// Freezes the recording for `window.biped.csv()`: returns a handle and the number of rows.
    pub fn csv_open(&mut self) -> (u32, usize) {
        let id = self.next_read;
        self.next_read = self.next_read.wrapping_add(1).max(1);
        let snap = self.driver.recording.snapshot();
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
            .map(|s| export::csv_chunk(s, start, n))
    }

    /// Releases a frozen recording.
    pub fn csv_close(&mut self, id: u32) {
        self.csv_reads.remove(&id);
    }

    /// State for `window.biped.state()`, as JSON.
    pub fn state_json(&self) -> String {
        let w = self.driver.head().walker();
        let (fell, reason) = match &w.status {
            biped_core::walk::Status::Fallen { reason, .. } => (true, Some(reason.clone())),
            biped_core::walk::Status::Walking => (false, None),
        };
        let last_msm = w.metrics.last_msm_speed();
        serde_json::json!({
            "time_s": w.time(),
            "steps": w.metrics.touchdowns,
            "fell": fell,
            "fall_reason": reason,
            "backend": self.backend,
            "trace_hash": format!("{:016x}", w.trace_hash()),
            "at_until": self.driver.at_until,
            "playing": self.driver.playing,
            "speed": self.driver.speed,
            "achieved_speed": self.driver.achieved,
            "lagging": self.driver.lagging,
            "pending_reset": self.driver.pending_reset,
            "msm_speed_last": last_msm,
            "preset": share_fragment(&self.driver),
            "address_bar": self.url.shown(),
            "can_undo": self.url.can_undo(),
            "can_redo": self.url.can_redo(),
            "notices": self.notices.iter().map(|n| serde_json::json!({"key": n.key, "message": n.message})).collect::<Vec<_>>(),
            "messages": self.messages.recent_json(10),
            "exporting": self.export.as_ref().map(|e| e.progress()),
            "frame_ms": self.stats.frame_ms,
            "update_ms": self.stats.update_ms,
            "update_ms_last": self.stats.update_ms_last,
            "frames": self.stats.frames,
            "ready": self.ready,
            "recorded_samples": self.driver.recording.len(),
            "view_time_s": self.driver.walker().time(),
            "view_trace_hash": format!("{:016x}", self.driver.walker().trace_hash()),
            "scrubbed": self.driver.scrubbed(),
            "events": self.events_json(),
            "compare": self.compare_json(),
            "pinned": self.driver.pinned.as_ref().map(|p| fragment(&p.preset)),
            "pinned_done": self.driver.pinned.as_ref().map(|p| p.done()),
            "pulling": self.driver.pull.is_some(),
            "forked_at_s": self.driver.forked_at,
            "seek_ms": self.driver.seek_ms,
            "keyframes": self.driver.keyframes(),
            "history_bytes": self.driver.history_bytes(),
            "recording_bytes": self.driver.recording.bytes(),
            "torso_px": self.torso_px(),
        })
        .to_string()
    }

    /// The events as JSON: time, kind, and the key and value or the push, with the link text.
    pub fn events_json(&self) -> serde_json::Value {
        use biped_core::events::Action;
        let list: Vec<serde_json::Value> = self
            .driver
            .events()
            .iter()
            .map(|e| {
                let text = biped_core::preset::event_text(e);
                match e.action {
                    Action::Set { key, value } => serde_json::json!({
                        "time": e.time, "kind": "set", "key": key, "value": value, "text": text,
                    }),
                    Action::Push(p) => serde_json::json!({
                        "time": e.time, "kind": "push", "impulse": p.impulse,
                        "duration": p.duration, "text": text,
                    }),
                }
            })
            .collect();
        serde_json::Value::Array(list)
    }

    /// The A/B table (run A against the current run's newest state) as JSON, or null.
    pub fn compare_json(&self) -> serde_json::Value {
        match &self.driver.pinned {
            Some(p) => serde_json::to_value(p.table(self.driver.head().walker()))
                .unwrap_or(serde_json::Value::Null),
            None => serde_json::Value::Null,
        }
    }

    /// Where the torso's centre of mass was drawn, CSS pixels from the canvas's top left.
    fn torso_px(&self) -> Option<[f32; 2]> {
        let map = self.scene_map?;
        let w = self.driver.walker();
        let p = map.to_screen(w.sim.data.pose.point(&w.sim.model.torso_com));
        Some([p.x, p.y])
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
        if let Some(p) = self.driver.pinned.as_mut() {
            let left = (budget - t0.elapsed().as_secs_f64()).max(0.1 * budget);
            p.catch_up(left);
        }
    }

    /// Advances a running CSV export by one frame's share.
    fn export_step(&mut self, ctx: &egui::Context) {
        if let Some(job) = self.export.as_mut() {
            if let Some(msg) = job.step(EXPORT_BUDGET_S) {
                self.export = None;
                if msg.starts_with("saved") {
                    self.messages.info(msg);
                } else {
                    self.messages.warn(msg);
                }
            }
            ctx.request_repaint();
        }
    }

    /// Says why a panel edit was refused or changed (the driver applied the edits in the panel).
    fn apply_changes(&mut self, changes: &panel::Changes) {
        if let Some(why) = &changes.refused {
            self.messages.warn(format!("not applied: {why}"));
        }
        if let Some(what) = &changes.clamped {
            self.messages.warn(what.clone());
        }
    }

    /// The Robustness view's frame: follow the preset, draw its window, open a clicked cell.
    fn robustness(&mut self, ui: &egui::Ui, now_s: f64) {
        self.map.tick(now_s, &self.driver.preset);
        if let Some(results) = self.map.window(ui.ctx(), &self.driver.preset) {
            let fp = self.map.fingerprint().unwrap_or_default();
            let msg = download::save_results(&fp, &results);
            self.messages.info(msg);
        }
        if let Some(c) = self.map.open_request.take() {
            if let Err(e) = self.open_map_cell(c) {
                self.messages.warn(e);
            }
        }
        if self.map.running() {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(100));
        }
    }

    /// The push test's and the return map's frame: follow the preset, collect rows, draw the
    /// window, open a run the user clicked.
    fn analyses(&mut self, ui: &egui::Ui, now_s: f64) {
        self.return_map.tick(now_s, &self.driver.preset);
        self.push.tick(now_s);
        self.push.window(ui.ctx(), &self.driver.preset, now_s);
        if let Some(link) = self.push.open_request.take() {
            self.open_link(&link);
        }
        if self.push.running() || self.return_map.fixed == return_map::Fixed::Computing {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(100));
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

impl TunerApp {
    /// One frame, everything but the platform's part (the tests run it headless).
    fn frame(&mut self, ui: &mut egui::Ui) {
        let t0 = Instant::now();
        let now_s = ui.input(|i| i.time);
        self.messages.tick(now_s);
        self.follow_url();
        self.keyboard(ui);
        self.simulate();
        self.export_step(ui.ctx());
        let map_now = self.now_s();
        let changes = self.layout(ui);
        self.apply_changes(&changes);
        self.robustness(ui, map_now);
        self.analyses(ui, map_now);
        // While the mouse pulls, the fragment grows by 20 events a second: it is written once
        // the pull ends (browsers limit how often the URL may change).
        if self.driver.pull.is_none() {
            let frag = self.full_fragment();
            self.url.publish(
                &frag,
                now_s,
                std::mem::take(&mut self.force_entry),
                changes.dragging,
            );
        }
        self.update_stats(t0.elapsed().as_secs_f64() * 1000.0);
        if self.driver.playing
            || self.driver.pull.is_some()
            || self.driver.pinned.as_ref().is_some_and(|p| !p.done())
            || self.messages.active(now_s)
            || self.export.is_some()
        {
            ui.ctx().request_repaint();
        }
    }
}

/// The fragment the URL and Copy link carry: the run, and run A when one is pinned.
fn share_fragment(d: &Driver) -> String {
    match &d.pinned {
        Some(p) => comparison_fragment(&d.preset, &p.preset),
        None => fragment(&d.preset),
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

impl eframe::App for TunerApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.frame(ui);
        let _ = &frame; // only the native statistics read it
        #[cfg(not(target_arch = "wasm32"))]
        if std::env::var_os("BIPED_STATS").is_some() && self.stats.frames % 20 == 0 {
            eprintln!(
                "frame {} frame_ms {:.1} update_ms {:.1} achieved {:.2} cpu {:?}",
                self.stats.frames,
                self.stats.frame_ms,
                self.stats.update_ms,
                self.driver.achieved,
                frame.info().cpu_usage
            );
        }
    }

    fn clear_color(&self, _visuals: &egui::Visuals) -> [f32; 4] {
        BACKGROUND.to_normalized_gamma_f32()
    }

    #[cfg(target_arch = "wasm32")]
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(&mut *self)
    }
}
