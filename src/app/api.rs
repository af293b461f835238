//! The answers of the page's JS API (`window.biped`), as typed structs: the Rust side builds
//! them, serde writes them, and `web/biped.d.ts` — generated from these same types (see the
//! test below) — is what the page's scripts and the browser tests are checked against, so the
//! three share one schema. A field is never renamed or dropped: an old name stays beside a new
//! one.

use super::command::Command;
use super::jobs::map::Robustness;
use super::jobs::push_test::PushTest;
use super::jobs::return_map::{pairs, Fixed, ReturnMap};
use super::jobs::tune::AutoTune;
use super::tuner::{share_fragment, Tuner};
use biped_core::compare::Comparison;
use biped_core::events::Action;
use biped_core::metrics::StepRecord;
use biped_core::preset::{event_text, fragment};
use biped_core::sweep::METRICS;
use biped_core::walk::Status;
use serde::Serialize;
use std::collections::BTreeMap;

/// A command of the tuner (`window.biped.commands()`).
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct CommandInfo {
    /// Its name for `window.biped.command(name)`.
    pub name: String,
    /// The button's text now.
    pub label: String,
    /// Its keys as printed, if any.
    pub keys: Option<String>,
    /// What it does.
    pub description: String,
    /// Whether it can be done now.
    pub enabled: bool,
}

/// Every command, as the JS API lists them.
pub fn commands(t: &Tuner) -> Vec<CommandInfo> {
    Command::ALL
        .iter()
        .map(|c| CommandInfo {
            name: c.name().into(),
            label: c.label(t).into(),
            keys: c.keys_text(),
            description: c.description().into(),
            enabled: c.enabled(t),
        })
        .collect()
}

/// A problem with the link opened.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct NoticeInfo {
    /// The part of the link concerned ("" for the link as a whole).
    pub key: String,
    /// What was wrong, in one line.
    pub message: String,
}

/// A status-line message.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct MessageInfo {
    /// Its text.
    pub text: String,
    /// `"info"` or `"warn"`.
    pub level: String,
    /// Seconds since it came.
    pub age_s: f64,
}

/// An event of the run.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[cfg_attr(test, derive(ts_rs::TS))]
pub enum EventInfo {
    /// A live parameter change.
    Set {
        /// When, s.
        time: f64,
        /// The registry key.
        key: String,
        /// The new value.
        value: f64,
        /// The event as the link writes it.
        text: String,
    },
    /// A push on the torso.
    Push {
        /// When, s.
        time: f64,
        /// Impulse, N·s.
        impulse: [f64; 2],
        /// Over, s.
        duration: f64,
        /// The event as the link writes it.
        text: String,
    },
}

/// `window.biped.state()`.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct State {
    /// Simulated time of the newest sample, s.
    pub time_s: f64,
    /// Touchdowns so far.
    pub steps: u32,
    /// The walker fell.
    pub fell: bool,
    /// Why, if it fell.
    pub fall_reason: Option<String>,
    /// The renderer (`webgpu`, `webgl2`, `vulkan`, …).
    pub backend: String,
    /// Why that renderer.
    pub backend_reason: String,
    /// Trace hash of the newest sample, hex.
    pub trace_hash: String,
    /// Stopped at the link's stop time.
    pub at_until: bool,
    /// Playing.
    pub playing: bool,
    /// Requested speed, × real time.
    pub speed: f64,
    /// Achieved speed, × real time.
    pub achieved_speed: f64,
    /// The requested speed cannot be held.
    pub lagging: bool,
    /// A reset-only parameter changed.
    pub pending_reset: bool,
    /// MSM speed of the last step, m/s.
    pub msm_speed_last: Option<f64>,
    /// The run's fragment (with `a=` when a run is pinned).
    pub preset: String,
    /// The address bar's fragment.
    pub address_bar: String,
    /// There is an edit to undo.
    pub can_undo: bool,
    /// There is an edit to redo.
    pub can_redo: bool,
    /// The open link's notices.
    pub notices: Vec<NoticeInfo>,
    /// The newest status-line messages (oldest first).
    pub messages: Vec<MessageInfo>,
    /// A CSV export's progress, 0 … 1.
    pub exporting: Option<f64>,
    /// A video recording is wanted (Record, `record(true)`).
    pub video_recording: bool,
    /// The page's recorder is recording: the video's bytes so far.
    pub video_bytes: Option<f64>,
    /// The size of the last video saved, bytes.
    pub video_saved_bytes: Option<f64>,
    /// Mean time between frames, ms.
    pub frame_ms: f64,
    /// Mean time of the app's own work per frame, ms.
    pub update_ms: f64,
    /// The same, of the last frame, ms.
    pub update_ms_last: f64,
    /// Frames drawn.
    pub frames: u64,
    /// The first frame was drawn.
    pub ready: bool,
    /// Samples recorded for the CSV.
    pub recorded_samples: usize,
    /// Time of the sample shown, s.
    pub view_time_s: f64,
    /// Trace hash of the sample shown, hex.
    pub view_trace_hash: String,
    /// A past sample is shown.
    pub scrubbed: bool,
    /// The run's events.
    pub events: Vec<EventInfo>,
    /// The A/B table over the runs' common time, when a run is pinned.
    #[cfg_attr(test, ts(type = "CompareInfo | null"))]
    pub compare: Option<CompareInfo>,
    /// Run A's fragment.
    pub pinned: Option<String>,
    /// Run A reached its stop time.
    pub pinned_done: Option<bool>,
    /// The mouse pulls the walker.
    pub pulling: bool,
    /// When an edit forked the run, s.
    pub forked_at_s: Option<f64>,
    /// Live edits are recorded as timed events (else they are the run's own values).
    pub record_events: bool,
    /// Fork was chosen at the time shown: the next edit there is an event of a new run B.
    pub fork_armed: bool,
    /// The walk shown took a live edit: its link starts with the new value (Reset replays it).
    pub live_edited: bool,
    /// The walk is being re-simulated to a past time after an edit there.
    pub replaying: bool,
    /// Time of the last seek, ms.
    pub seek_ms: f64,
    /// Keyframes of the timeline.
    pub keyframes: usize,
    /// Bytes of keyframes and plot buffers.
    pub history_bytes: usize,
    /// Bytes of the recording.
    pub recording_bytes: usize,
    /// Where the torso's COM was drawn, CSS px.
    pub torso_px: Option<[f32; 2]>,
    /// The theme the last frame was drawn in: `light` or `dark`.
    pub theme: String,
    /// The theme chosen (`biped.theme()`, the toolbar's Theme): `system`, `light` or `dark`.
    pub theme_choice: String,
    /// The system's theme as the last frame saw it (`prefers-color-scheme` in the browser),
    /// `light` or `dark`; null where the system does not say (X11).
    pub system_theme: Option<String>,
}

impl State {
    /// The state of `t`; `torso_px` is where the screen drew the torso's centre of mass.
    pub fn of(t: &Tuner, torso_px: Option<[f32; 2]>) -> Self {
        let d = &t.driver;
        let w = d.head().walker();
        let (fell, fall_reason) = match &w.status {
            Status::Fallen { reason, .. } => (true, Some(reason.to_string())),
            Status::Walking => (false, None),
        };
        let (can_undo, can_redo) = t.can_undo_redo();
        let view = d.walker();
        Self {
            time_s: w.time(),
            steps: w.metrics.touchdowns,
            fell,
            fall_reason,
            backend: t.backend.clone(),
            backend_reason: t.backend_reason.clone(),
            trace_hash: format!("{:016x}", w.trace_hash()),
            at_until: d.at_until(),
            playing: d.playing(),
            speed: d.speed(),
            achieved_speed: d.achieved(),
            lagging: d.lagging(),
            pending_reset: d.pending_reset(),
            msm_speed_last: w.metrics.last_msm_speed(),
            preset: share_fragment(d),
            address_bar: t.address_bar().to_string(),
            can_undo,
            can_redo,
            notices: t
                .notices
                .iter()
                .map(|n| NoticeInfo {
                    key: n.key.clone(),
                    message: n.message.clone(),
                })
                .collect(),
            messages: t
                .messages
                .recent(10)
                .map(|(m, age_s)| MessageInfo {
                    text: m.text.clone(),
                    level: m.level.name().into(),
                    age_s,
                })
                .collect(),
            exporting: t.exporting(),
            video_recording: t.video.wanted,
            video_bytes: t.video.active.then_some(t.video.bytes),
            video_saved_bytes: t.video.saved_bytes,
            frame_ms: t.stats.frame_ms,
            update_ms: t.stats.update_ms,
            update_ms_last: t.stats.update_ms_last,
            frames: t.stats.frames,
            ready: t.ready,
            recorded_samples: d.recording().len(),
            view_time_s: view.time(),
            view_trace_hash: format!("{:016x}", view.trace_hash()),
            scrubbed: d.scrubbed(),
            events: events(t),
            compare: compare(t),
            pinned: d.pinned().map(|p| fragment(&p.preset)),
            pinned_done: d.pinned().map(|p| p.done()),
            pulling: d.pull().is_some(),
            forked_at_s: d.forked_at(),
            record_events: d.record_events(),
            fork_armed: d.fork_armed(),
            live_edited: d.live_edited(),
            replaying: d.replaying(),
            seek_ms: d.seek_ms(),
            keyframes: d.keyframes(),
            history_bytes: d.history_bytes(),
            recording_bytes: d.recording().bytes(),
            torso_px,
            theme: t.view.shade.name().to_string(),
            theme_choice: t.prefs.theme().name().to_string(),
            system_theme: t.view.system_shade.map(|s| s.name().to_string()),
        }
    }
}

/// The run's events, in the order they apply.
pub fn events(t: &Tuner) -> Vec<EventInfo> {
    t.driver
        .events()
        .iter()
        .map(|e| {
            let text = event_text(e);
            match e.action {
                Action::Set { key, value } => EventInfo::Set {
                    time: e.time,
                    key: key.to_string(),
                    value,
                    text,
                },
                Action::Push(p) => EventInfo::Push {
                    time: e.time,
                    impulse: p.impulse,
                    duration: p.duration,
                    text,
                },
            }
        })
        .collect()
}

/// The A/B table over the two runs' common time, when a run is pinned.
#[derive(Clone, Debug, Serialize)]
pub struct CompareInfo {
    /// The rows and the two runs' trace hashes at the window's end.
    #[serde(flatten)]
    pub table: Comparison,
    /// The window compared: both runs from t = 0 to this time, s.
    pub window_s: f64,
}

/// The A/B table (`compare()`), as the frame's logic last computed it.
pub fn compare(t: &Tuner) -> Option<CompareInfo> {
    t.driver
        .cached_ab_table()
        .map(|(table, window_s)| CompareInfo {
            table: table.clone(),
            window_s,
        })
}

/// A run of the library.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct LibraryRun {
    /// Its index (for `library_show`, `library_open`, `library_remove`).
    pub index: usize,
    /// Its name.
    pub name: String,
    /// Its link fragment.
    pub link: String,
    /// Shown: a ghost, curves and a column.
    pub shown: bool,
    /// Simulated to its stop time (when shown).
    pub done: Option<bool>,
}

/// A row of the library's table: one quantity of the current run and of every shown run.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct LibraryRow {
    /// The summary field.
    pub key: String,
    /// What it is.
    pub label: String,
    /// Its unit.
    pub unit: String,
    /// The current run's value, then each shown run's (in `columns` order).
    #[cfg_attr(test, ts(type = "Array<number | boolean | null>"))]
    pub values: Vec<Option<biped_core::compare::Cell>>,
}

/// `window.biped.library()`: the kept runs and the table of the shown ones.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct LibraryState {
    /// Every kept run.
    pub runs: Vec<LibraryRun>,
    /// The table's columns: "this run", then the shown runs' names.
    pub columns: Vec<String>,
    /// The window every column covers: from t = 0 to this time, s (null with nothing shown).
    pub window_s: Option<f64>,
    /// The rows.
    pub rows: Vec<LibraryRow>,
}

impl LibraryState {
    /// The library of `t`, its table over the common time of the shown runs and the current one.
    pub fn of(t: &Tuner) -> Self {
        let lib = &t.library;
        let runs = lib
            .entries()
            .iter()
            .enumerate()
            .map(|(i, e)| LibraryRun {
                index: i,
                name: e.name.clone(),
                link: e.link.clone(),
                shown: lib.is_shown(i),
                done: lib.shown().find(|(j, _)| *j == i).map(|(_, p)| p.done()),
            })
            .collect();
        let mut columns = vec!["this run".to_string()];
        let mut rows = Vec::new();
        let mut window_s = None;
        if lib.shown().next().is_some() {
            let (sums, k) = lib.summaries_over(t.driver.head().samples());
            let current = t.driver.summary_at(k);
            window_s = Some(biped_core::events::sample_time(k, t.driver.control_dt()));
            for (n, (i, s)) in sums.iter().enumerate() {
                columns.push(lib.entries()[*i].name.clone());
                let table = biped_core::compare::compare(s, &current);
                if n == 0 {
                    rows = table
                        .rows
                        .iter()
                        .map(|r| LibraryRow {
                            key: r.key.into(),
                            label: r.label.into(),
                            unit: r.unit.into(),
                            values: vec![r.b],
                        })
                        .collect();
                }
                for (row, r) in rows.iter_mut().zip(&table.rows) {
                    row.values.push(r.a);
                }
            }
        }
        Self {
            runs,
            columns,
            window_s,
            rows,
        }
    }
}

/// One cell of the robustness map.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct MapCell {
    /// Its index.
    pub index: usize,
    /// Its index along each axis.
    pub cell_index: Vec<usize>,
    /// The axes' values (a number, or a text for a list axis of words).
    #[cfg_attr(test, ts(type = "Record<string, number | string | boolean>"))]
    pub axes: BTreeMap<String, serde_json::Value>,
    /// Every run of the cell is in.
    pub complete: bool,
    /// Runs of the cell.
    pub runs: usize,
    /// Share of its runs that walked within tolerance.
    pub success: Option<f64>,
    /// Every map metric of the cell.
    pub metrics: BTreeMap<String, Option<f64>>,
    /// Falls among its runs.
    pub falls: Option<usize>,
    /// The link of its first run.
    pub link: Option<String>,
    /// Trace hash of its first run.
    pub trace_hash: Option<String>,
    /// Where it was drawn: x, y, width, height (points).
    pub rect: Option<[f32; 4]>,
}

/// `window.biped.map_state()`.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct MapState {
    /// The window is open.
    pub open: bool,
    /// Runs done.
    pub done: usize,
    /// Runs of the map.
    pub total: usize,
    /// The cells.
    pub cells: Vec<MapCell>,
    /// Runs are coming in.
    pub running: bool,
    /// Seconds the map took, once done.
    pub elapsed_s: Option<f64>,
    /// The sweep's fingerprint.
    pub fingerprint: Option<String>,
    /// The sweep's definition.
    #[cfg_attr(test, ts(type = "Record<string, unknown> | null"))]
    pub spec: Option<biped_core::sweep::SweepDef>,
    /// The metric coloured.
    pub metric: String,
    /// Problems.
    pub notices: Vec<String>,
    /// Workers computing.
    pub workers: usize,
    /// The `map=` part of the link.
    pub link: Option<String>,
    /// Where the preset being tuned is marked on the map (points), when it lies on it.
    pub marker: Option<[f32; 2]>,
}

impl MapState {
    /// The state of `m`.
    pub fn of(m: &Robustness) -> Self {
        let workers = m.workers.max(m.slot().threads());
        let Some(j) = m.job() else {
            return Self {
                open: m.open,
                done: 0,
                total: 0,
                cells: Vec::new(),
                running: false,
                elapsed_s: None,
                fingerprint: None,
                spec: None,
                metric: m.metric.name.into(),
                notices: m.notices(),
                workers,
                link: m.link_part(),
                marker: None,
            };
        };
        let s = &j.sweep;
        let cells = (0..s.cells())
            .map(|c| {
                let idx = s.cell_index(c);
                let axes = s
                    .axes()
                    .iter()
                    .zip(&idx)
                    .map(|(a, i)| {
                        (
                            a.param.key.to_string(),
                            serde_json::to_value(a.value(*i)).unwrap_or_default(),
                        )
                    })
                    .collect();
                let st = j.cells.stats(c);
                MapCell {
                    index: c,
                    cell_index: idx,
                    axes,
                    complete: st.is_some(),
                    runs: s.cell_runs(c).len(),
                    success: st.and_then(|st| st.success_rate),
                    metrics: METRICS
                        .iter()
                        .map(|x| (x.name.to_string(), st.and_then(|st| x.value(st))))
                        .collect(),
                    falls: st.map(|st| st.falls),
                    link: m.cell_link(c),
                    trace_hash: st.and_then(|st| st.trace_hash.clone()),
                    rect: m.cell_rect(c),
                }
            })
            .collect();
        Self {
            open: m.open,
            done: j.cells.done(),
            total: s.runs(),
            cells,
            running: m.running(),
            elapsed_s: m.slot().elapsed_s(),
            fingerprint: Some(s.fingerprint()),
            spec: Some(s.definition().clone()),
            metric: m.metric.name.into(),
            notices: m.notices(),
            workers,
            link: m.link_part(),
            marker: m.marker,
        }
    }
}

/// A phase of the push test whose two searches are in.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct PushPhase {
    /// Phase of the step, 0 … 1.
    pub phase: f64,
    /// When the pushes start, s.
    pub time_s: f64,
    /// Largest forward push survived, N·s.
    pub max_forward_ns: f64,
    /// Largest backward push survived, N·s.
    pub max_backward_ns: f64,
    /// Steps to recover, the larger of the two.
    pub steps_to_recover: usize,
    /// Steps to recover after the forward push.
    pub steps_to_recover_forward: usize,
    /// Steps to recover after the backward push.
    pub steps_to_recover_backward: usize,
    /// The link of the forward push survived.
    pub link_forward: String,
    /// The link of the backward push survived.
    pub link_backward: String,
}

/// One generation of an auto-tune: the best so far, the generation's best and mean.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct TuneGeneration {
    /// The generation (0 = the start).
    pub generation: usize,
    /// Evaluations of search candidates so far.
    pub evaluations: usize,
    /// Best training score so far.
    pub best_score: f64,
    /// This generation's best.
    pub generation_best: f64,
    /// This generation's mean.
    pub generation_mean: f64,
}

/// `window.biped.tune_state()`.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct TuneState {
    /// The window is open.
    pub open: bool,
    /// A search is going on (not stopped, not done).
    pub running: bool,
    /// A stopped search can resume.
    pub paused: bool,
    /// The search is done (its budget spent and the best checked on both splits).
    pub done: bool,
    /// The optimiser's generations told so far.
    pub generation: usize,
    /// Evaluations of search candidates told.
    pub evaluations: usize,
    /// Every evaluation told (the start and the final check of the best included).
    pub evaluations_total: usize,
    /// The budget (search candidates).
    pub budget: usize,
    /// Walks of the generation being evaluated: done, total.
    pub walks_done: usize,
    /// Walks of the generation being evaluated.
    pub walks_total: usize,
    /// The start's training score.
    pub start_score: Option<f64>,
    /// The best training score.
    pub best_score: Option<f64>,
    /// The start's held-out score.
    pub heldout_start_score: Option<f64>,
    /// The best's held-out score (once the search is done).
    pub heldout_best_score: Option<f64>,
    /// The best evaluation's index.
    pub best_index: Option<usize>,
    /// The best's share-link fragment (what Adopt opens).
    pub best_link: Option<String>,
    /// The search's own link (`tune=`): it reproduces the search.
    pub tune_link: Option<String>,
    /// The search's text (the `tune=` part).
    pub spec: Option<String>,
    /// Best so far, generation's best and mean, per generation.
    pub history: Vec<TuneGeneration>,
    /// Seconds the search has taken (its clock stops with it).
    pub elapsed_s: f64,
    /// Problems: a refused spec, failed walks or workers.
    pub notices: Vec<String>,
    /// The convergence chart on the page: x0, y0, x1, y1 (points).
    pub rect: Option<[f32; 4]>,
}

impl TuneState {
    /// The state of `t`, its clock read at `now` (s, the tuner's).
    pub fn at(t: &AutoTune, now: f64) -> Self {
        let r = t.result();
        let (walks_done, walks_total) = t.progress();
        let history = t
            .search()
            .map(|s| {
                s.history()
                    .iter()
                    .map(|g| TuneGeneration {
                        generation: g.generation,
                        evaluations: g.evaluations,
                        best_score: g.best_score,
                        generation_best: g.generation_best,
                        generation_mean: g.generation_mean,
                    })
                    .collect()
            })
            .unwrap_or_default();
        Self {
            open: t.open,
            running: t.running(),
            paused: t.paused(),
            done: r.as_ref().is_some_and(|r| r.done),
            generation: r.as_ref().map_or(0, |r| r.generations),
            evaluations: r.as_ref().map_or(0, |r| r.evaluations),
            evaluations_total: t.evaluations().len(),
            budget: t.search().map_or(t.settings.budget, |s| s.spec().budget),
            walks_done,
            walks_total,
            start_score: r.as_ref().and_then(|r| r.start_score),
            best_score: r.as_ref().and_then(|r| r.best_score),
            heldout_start_score: r.as_ref().and_then(|r| r.heldout_start_score),
            heldout_best_score: r.as_ref().and_then(|r| r.heldout_best_score),
            best_index: r.as_ref().and_then(|r| r.best_index),
            best_link: r.as_ref().and_then(|r| r.best_link.clone()),
            tune_link: r.as_ref().map(|r| r.tune_link.clone()),
            spec: t.search().map(|s| s.spec().to_text()),
            history,
            elapsed_s: if t.search().is_some() {
                t.took_s(now)
            } else {
                0.0
            },
            notices: t.notices(),
            rect: t.drawn,
        }
    }
}

/// `window.biped.push_state()`.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct PushState {
    /// Searches done.
    pub done: usize,
    /// Searches of the test.
    pub total: usize,
    /// Searches are running.
    pub running: bool,
    /// Seconds the test has taken (it stops with the test).
    pub elapsed_s: f64,
    /// The link tested.
    pub link: Option<String>,
    /// The walker's mass, kg.
    pub mass_kg: Option<f64>,
    /// The test's settings.
    #[cfg_attr(test, ts(type = "Record<string, number> | null"))]
    pub options: Option<biped_core::analysis::push::PushOptions>,
    /// The phases whose two searches are in.
    pub phases: Vec<PushPhase>,
    /// Problems.
    pub notices: Vec<String>,
    /// The chart on the page: x0, y0, x1, y1 (points).
    pub rect: Option<[f32; 4]>,
}

impl PushState {
    /// The state of `p`.
    pub fn of(p: &PushTest) -> Self {
        Self::at(p, None)
    }

    /// The state of `p`, its clock read at `now` (s, the tuner's).
    pub fn at(p: &PushTest, now: Option<f64>) -> Self {
        let slot = p.slot();
        let n = p.job().map_or(0, |j| j.opts.phases);
        let phases = (0..n)
            .filter_map(|i| match (p.search(i, false), p.search(i, true)) {
                (Some(f), Some(b)) => Some(PushPhase {
                    phase: f.phase,
                    time_s: f.time_s,
                    max_forward_ns: f.max_ns,
                    max_backward_ns: b.max_ns,
                    steps_to_recover: f.steps_to_recover.max(b.steps_to_recover),
                    steps_to_recover_forward: f.steps_to_recover,
                    steps_to_recover_backward: b.steps_to_recover,
                    link_forward: f.link_survived.clone(),
                    link_backward: b.link_survived.clone(),
                }),
                _ => None,
            })
            .collect();
        Self {
            done: slot.done(),
            total: slot.total(),
            running: p.running(),
            elapsed_s: now.map_or_else(|| slot.elapsed_s().unwrap_or(0.0), |n| slot.took_s(n)),
            link: p.job().map(|j| j.link.clone()),
            mass_kg: p.job().map(|j| j.mass_kg),
            options: p.job().map(|j| j.opts.clone()),
            phases,
            notices: p.notices(),
            rect: p.drawn,
        }
    }
}

/// The fixed point marked on the return map.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct FixedPointInfo {
    /// Its MSM speed, m/s.
    pub msm_speed_mps: f64,
    /// The largest |multiplier|.
    pub spectral_radius: f64,
    /// Newton reached its tolerance.
    pub exact: bool,
}

/// `window.biped.return_map_state()`.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct ReturnMapState {
    /// `[v_n, v_{n+1}]`, newest last.
    pub pairs: Vec<[f64; 2]>,
    /// The fixed point, when found.
    pub fixed_point: Option<FixedPointInfo>,
    /// `computing`, `found`, `rough`, `none` or `unknown`.
    pub status: String,
    /// Why there is none.
    pub note: Option<String>,
    /// The link the fixed point is of.
    pub preset: String,
    /// The plot on the page: x0, y0, x1, y1 (points).
    pub rect: Option<[f32; 4]>,
}

impl ReturnMapState {
    /// The state of `m` for the walk with step log `steps`.
    pub fn of(m: &ReturnMap, steps: &[StepRecord]) -> Self {
        let (status, fixed_point, note) = match &m.fixed {
            Fixed::Unknown => ("unknown", None, None),
            Fixed::Computing => ("computing", None, None),
            Fixed::Rough => (
                "rough",
                None,
                Some("the terrain differs under every step: no fixed point".to_string()),
            ),
            Fixed::Found {
                speed,
                radius,
                exact,
            } => (
                "found",
                Some(FixedPointInfo {
                    msm_speed_mps: *speed,
                    spectral_radius: *radius,
                    exact: *exact,
                }),
                None,
            ),
            Fixed::None(why) => ("none", None, Some(why.clone())),
        };
        Self {
            pairs: pairs(steps),
            fixed_point,
            status: status.into(),
            note,
            preset: m.key().to_string(),
            rect: m.drawn,
        }
    }
}

/// A rectangle on the page, points (CSS pixels at zoom 1).
#[derive(Clone, Copy, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct RectInfo {
    /// Left.
    pub x: f32,
    /// Top.
    pub y: f32,
    /// Width.
    pub w: f32,
    /// Height.
    pub h: f32,
}

/// A parameter's controls.
#[derive(Clone, Copy, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct ParamRects {
    /// Its slider.
    pub slider: RectInfo,
    /// Its value field.
    pub value: RectInfo,
}

/// One live plot as drawn.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct PlotInfo {
    /// `torso`, `hip`, `fy`, `fx`, `tau`.
    pub id: String,
    /// The value axis' name, with its unit.
    pub y_label: String,
    /// The data area.
    pub frame: RectInfo,
    /// The whole plot, axes included.
    pub rect: RectInfo,
    /// Shown time range, s.
    pub x_range: [f64; 2],
    /// Shown value range.
    pub y_range: [f64; 2],
    /// Labels on the value axis, bottom to top.
    pub y_ticks: Vec<String>,
    /// Labels on the time axis (the lowest plot only).
    pub x_ticks: Vec<String>,
    /// The value range follows the data.
    pub auto_y: bool,
}

/// `window.biped.layout()`: what the last frame drew.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct LayoutInfo {
    /// The window.
    pub screen: RectInfo,
    /// Physical pixels per point.
    pub pixels_per_point: f32,
    /// The narrow layout (parameters in a drawer).
    pub narrow: bool,
    /// The drawer is open.
    pub drawer_open: bool,
    /// The help overlay is shown.
    pub help: bool,
    /// The shortcut sheet is shown.
    pub shortcuts: bool,
    /// Named regions: `toolbar`, `timeline`, `status`, `params`, `scene`, `phase`, `plots`,
    /// `message`, `fall banner`, …
    pub regions: BTreeMap<String, RectInfo>,
    /// Every parameter's controls, by key.
    pub params: BTreeMap<String, ParamRects>,
    /// The plots, top to bottom.
    pub plots: Vec<PlotInfo>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use ts_rs::TS;

    /// The declaration of `window.biped`'s answers, as generated from the types above.
    fn declarations() -> String {
        let mut out = String::from(
            "// Generated from src/app/api.rs by `cargo test --lib dts` (BIPED_UPDATE_DTS=1 rewrites \
             it); do not edit.\n// The answers of window.biped; the functions are declared in \
             web/biped.d.ts.\n\nimport type { CompareInfo } from './biped';\n\n",
        );
        for decl in [
            CommandInfo::decl(),
            NoticeInfo::decl(),
            MessageInfo::decl(),
            EventInfo::decl(),
            State::decl(),
            MapCell::decl(),
            MapState::decl(),
            PushPhase::decl(),
            PushState::decl(),
            TuneGeneration::decl(),
            TuneState::decl(),
            FixedPointInfo::decl(),
            ReturnMapState::decl(),
            LibraryRun::decl(),
            LibraryRow::decl(),
            LibraryState::decl(),
            RectInfo::decl(),
            ParamRects::decl(),
            PlotInfo::decl(),
            LayoutInfo::decl(),
        ] {
            out.push_str("export ");
            out.push_str(&decl);
            out.push_str("\n\n");
        }
        out.trim_end().to_string() + "\n"
    }

    #[test]
    fn dts_is_up_to_date() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/web/biped-types.d.ts");
        let want = declarations();
        if std::env::var_os("BIPED_UPDATE_DTS").is_some() {
            std::fs::write(path, &want).unwrap();
        }
        let have = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            have == want,
            "web/biped-types.d.ts is stale: run BIPED_UPDATE_DTS=1 cargo test --release --lib dts"
        );
    }
}
