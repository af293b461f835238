//! The browser entry and the small JS API (`window.biped` is built on it in web/main.js).
//!
//! [`WebHandle`] runs the app in a canvas (needs `window`) and answers the page's JS API; its
//! answers are the typed structs of [`crate::app::api`], as JSON. The Web Workers run the
//! background jobs in a module of their own, the core alone (`worker/`), which also carries the
//! `core_*` functions the Node.js check calls.

use crate::app::api;
use crate::app::command::Command;
use crate::app::error::AppError;
use crate::app::TunerApp;
use biped_core::jobs::JobKind;
use biped_core::sweep::SweepDef;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::prelude::*;

/// The running app, as JavaScript sees it.
#[wasm_bindgen]
pub struct WebHandle {
    runner: eframe::WebRunner,
    /// The app's egui context (set when the app is created): calls from JavaScript that change
    /// the app request a repaint with it, or a paused app would not notice them.
    ctx: Rc<RefCell<Option<eframe::egui::Context>>>,
}

#[wasm_bindgen]
impl WebHandle {
    /// Installs the logger and eframe's panic handler.
    #[wasm_bindgen(constructor)]
    #[allow(clippy::new_without_default)]
    pub fn new() -> Self {
        let _ = eframe::WebLogger::init(log::LevelFilter::Info);
        Self {
            runner: eframe::WebRunner::new(),
            ctx: Rc::default(),
        }
    }

    /// Starts the app in `canvas`, on WebGPU when the page found an adapter (`webgpu`), else on
    /// WebGL2 through eframe's glow renderer (in software rendering wgpu's WebGL2 path costs
    /// several times more per frame; see [`crate::render`]). Rejects with a readable message when
    /// neither can be had.
    /// `reason` says why the page chose that renderer (`state().backend_reason`).
    pub async fn start(
        &self,
        canvas: web_sys::HtmlCanvasElement,
        webgpu: bool,
        reason: String,
    ) -> Result<(), JsValue> {
        let ctx = self.ctx.clone();
        let mut options = eframe::WebOptions::default();
        if webgpu {
            options.renderer = eframe::Renderer::Wgpu;
            if let eframe::egui_wgpu::WgpuSetup::CreateNew(c) = &mut options.wgpu_options.wgpu_setup
            {
                c.instance_descriptor.backends = eframe::wgpu::Backends::BROWSER_WEBGPU;
            }
        } else {
            options.renderer = eframe::Renderer::Glow;
            options.webgl_context_option = eframe::WebGlContextOption::WebGl2;
        }
        self.runner
            .start(
                canvas,
                options,
                Box::new(move |cc| {
                    *ctx.borrow_mut() = Some(cc.egui_ctx.clone());
                    Ok(Box::new(TunerApp::new(cc, reason)))
                }),
            )
            .await
    }

    fn with<R>(&self, f: impl FnOnce(&mut TunerApp) -> R) -> Option<R> {
        self.runner.app_mut::<TunerApp>().map(|mut a| f(&mut a))
    }

    /// [`Self::change`] for a call that answers "" or why it was refused.
    fn answer(&self, f: impl FnOnce(&mut TunerApp) -> Result<(), AppError>) -> String {
        self.change(|a| f(a).err().map(|e| e.to_string()).unwrap_or_default())
            .unwrap_or_else(|| "the app is busy".into())
    }

    /// As [`Self::with`], for changes: the next frame is requested, so a paused app shows them.
    fn change<R>(&self, f: impl FnOnce(&mut TunerApp) -> R) -> Option<R> {
        let r = self.with(f);
        if let Some(ctx) = self.ctx.borrow().as_ref() {
            ctx.request_repaint();
        }
        r
    }

    /// True once the first frame has been drawn.
    pub fn ready(&self) -> bool {
        self.with(|a| a.tuner.ready).unwrap_or(false)
    }

    /// The state as JSON ([`api::State`]).
    pub fn state(&self) -> String {
        self.with(|a| json(&a.state()))
            .unwrap_or_else(|| "{\"ready\":false}".into())
    }

    /// Sets a parameter by its key (the reference's table); returns "" or why it was refused.
    pub fn set(&self, key: &str, value: &str) -> String {
        self.answer(|a| a.tuner.set_param(key, value))
    }

    /// Opens a share link or fragment (notices appear in the page and in `state()`).
    pub fn open(&self, link: &str) {
        self.change(|a| a.tuner.open_link(link));
    }

    /// Simulation speed, × real time (clamped to the speed slider's range, 0.1 … 10).
    pub fn speed(&self, x: f64) {
        self.change(|a| a.tuner.driver.set_speed(x));
    }

    /// Play or pause.
    pub fn play(&self, on: bool) {
        self.change(|a| a.tuner.driver.set_playing(on));
    }

    /// Restart with the current parameters.
    pub fn reset(&self) {
        self.command(Command::Reset);
    }

    /// Runs a command by its name (`step`, `step_back`, `home`, `undo`, … as
    /// `commands()` lists them); false for an unknown name.
    pub fn command_named(&self, name: &str) -> bool {
        match Command::by_name(name) {
            Some(c) => {
                self.command(c);
                true
            }
            None => false,
        }
    }

    /// The commands as JSON: `[{name, label, keys, description}]`.
    pub fn commands(&self) -> String {
        self.with(|a| json(&api::commands(&a.tuner)))
            .unwrap_or_else(|| "[]".into())
    }

    fn command(&self, c: Command) {
        self.change(|a| c.apply(&mut a.tuner));
    }

    /// The share link of what is loaded.
    pub fn link(&self) -> String {
        self.with(|a| a.tuner.link()).unwrap_or_default()
    }

    /// Freezes the recorded trace for reading in chunks: `[handle, rows]` (see `csv_chunk`).
    pub fn csv_open(&self) -> Vec<f64> {
        self.with(|a| {
            let (id, n) = a.tuner.csv_open();
            vec![id as f64, n as f64]
        })
        .unwrap_or_default()
    }

    /// Rows `start .. start + n` of a frozen trace in `trace.csv` columns (row 0 brings the
    /// header); `None` for an unknown handle.
    pub fn csv_chunk(&self, id: u32, start: usize, n: usize) -> Option<String> {
        self.with(|a| a.tuner.csv_chunk(id, start, n)).flatten()
    }

    /// Releases a frozen trace.
    pub fn csv_close(&self, id: u32) {
        self.with(|a| a.tuner.csv_close(id));
    }

    /// Starts "Download CSV" (the file is formatted over the next frames).
    pub fn download_csv(&self) {
        self.command(Command::DownloadCsv);
    }

    /// Shows the run at time `t` (s, clamped to the run so far; past the newest sample, the
    /// newest); returns the time the seek took, ms.
    pub fn seek(&self, t: f64) -> f64 {
        self.change(|a| a.tuner.driver.seek(t)).unwrap_or(0.0)
    }

    /// The events of the run as JSON ([`api::EventInfo`] list).
    pub fn events(&self) -> String {
        self.with(|a| json(&api::events(&a.tuner)))
            .unwrap_or_else(|| "[]".into())
    }

    /// A push of `ix`, `iy` N·s over `dur` s at the time being viewed; "" or why it was refused.
    pub fn push(&self, ix: f64, iy: f64, dur: f64) -> String {
        self.answer(|a| a.tuner.driver.push([ix, iy], dur))
    }

    /// Records live edits as timed events (on) or makes them the run's own values (off, the
    /// default).
    pub fn record_events(&self, on: bool) {
        self.change(|a| a.tuner.driver.set_record_events(on));
    }

    /// Fork at the time shown (on): the next edit there is an event of a new run B. Off: no.
    pub fn fork(&self, on: bool) {
        self.change(|a| a.tuner.driver.arm_fork(on));
    }

    /// The run library as JSON ([`api::LibraryState`]: the kept runs, the table of the shown
    /// ones over their common time).
    pub fn library(&self) -> String {
        self.with(|a| json(&api::LibraryState::of(&a.tuner)))
            .unwrap_or_else(|| "{}".into())
    }

    /// Keeps the current run in the library as `name`; "" or why not.
    pub fn library_add(&self, name: &str) -> String {
        self.answer(|a| a.tuner.library_add(name).map(|_| ()))
    }

    /// Forgets run `index` of the library; "" or why not.
    pub fn library_remove(&self, index: usize) -> String {
        self.answer(|a| a.tuner.library.remove(index))
    }

    /// Shows run `index` of the library beside the current one (or hides it); "" or why not.
    pub fn library_show(&self, index: usize, on: bool) -> String {
        self.answer(|a| a.tuner.library.show(index, on))
    }

    /// Opens run `index` of the library as the current run; "" or why not.
    pub fn library_open(&self, index: usize) -> String {
        self.answer(|a| a.tuner.library_open(index))
    }

    /// "Pin as A"; "" or why not.
    pub fn pin(&self) -> String {
        self.answer(|a| a.tuner.driver.pin())
    }

    /// Drops run A.
    pub fn unpin(&self) {
        self.change(|a| a.tuner.driver.unpin());
    }

    /// The A/B table as JSON (`{rows: [{key, label, unit, a, b, diff}], a_trace_hash,
    /// b_trace_hash, window_s}`: both runs over their common time), or `null` when nothing is
    /// pinned.
    pub fn compare(&self) -> String {
        self.with(|a| {
            a.tuner.driver.ab_table();
            json(&api::compare(&a.tuner))
        })
        .unwrap_or_else(|| "null".into())
    }

    /// Show or hide the live plots.
    pub fn plots(&self, on: bool) {
        self.change(|a| a.tuner.view.show_plots = on);
    }

    /// What the last frame drew, as JSON: regions, parameter controls, plots and their ticks.
    pub fn layout(&self) -> String {
        self.with(|a| json(&a.screen.report.info()))
            .unwrap_or_else(|| "{}".into())
    }

    /// Undo the last edit (the browser's Back); false when there is nothing to undo.
    pub fn undo(&self) -> bool {
        self.change(|a| a.tuner.undo()).unwrap_or(false)
    }

    /// Redo an undone edit; false when there is nothing to redo.
    pub fn redo(&self) -> bool {
        self.change(|a| a.tuner.redo()).unwrap_or(false)
    }

    /// Show or hide the help overlay.
    pub fn help(&self, on: bool) {
        self.change(|a| a.tuner.view.help = on);
    }

    /// Show or hide the keyboard shortcut sheet.
    pub fn shortcuts(&self, on: bool) {
        self.change(|a| a.tuner.view.shortcuts = on);
    }

    /// Chooses the theme, `system`, `light` or `dark` (kept in this browser's storage; the next
    /// frame is drawn in it whole); "" or why not.
    pub fn theme(&self, name: &str) -> String {
        self.answer(|a| a.tuner.set_theme_named(name))
    }

    /// Open or close the parameter drawer (narrow layout) or panel (wide).
    pub fn params(&self, on: bool) {
        self.change(|a| a.tuner.view.show_params(on));
    }

    /// Did the app panic?
    pub fn has_panicked(&self) -> bool {
        self.runner.has_panicked()
    }

    /// The panic message, if it did.
    pub fn panic_message(&self) -> Option<String> {
        self.runner.panic_summary().map(|s| s.message())
    }

    /// The panic call stack, if it did.
    pub fn panic_callstack(&self) -> Option<String> {
        self.runner.panic_summary().map(|s| s.callstack())
    }

    /// Stops the app.
    pub fn destroy(&self) {
        self.runner.destroy();
    }

    /// Starts a robustness map from a JSON sweep definition (`{"axes":[{"key":"amp","lo":0,
    /// "hi":0.02,"n":4}],"seeds":1,"duration":5}`; with `"preset"` the main view opens that
    /// base first). Returns "" or why it was refused.
    pub fn map(&self, spec: &str) -> String {
        let def: SweepDef = match serde_json::from_str(spec) {
            Ok(d) => d,
            Err(e) => return bad_json("map", "a sweep definition", e),
        };
        self.answer(|a| {
            if let Some(base) = def.preset.clone() {
                a.tuner.open_link(&base);
            }
            let preset = a.tuner.driver.preset().clone();
            a.tuner.map.set_def_checked(def, &preset)
        })
    }

    /// The map as JSON ([`api::MapState`]).
    pub fn map_state(&self) -> String {
        self.with(|a| json(&api::MapState::of(&a.tuner.map)))
            .unwrap_or_else(|| "{}".into())
    }

    /// Opens cell `index` of the map in the main view; "" or why not.
    pub fn map_open(&self, index: usize) -> String {
        self.answer(|a| a.tuner.open_map_cell(index))
    }

    /// The map's `results.jsonl` so far.
    pub fn map_results(&self) -> String {
        self.with(|a| a.tuner.map.results()).unwrap_or_default()
    }

    /// Starts the push test on the preset shown, with options as JSON (`{"phases": 8,
    /// "duration_s": 0.1, …}`, any of `biped push-recovery`'s; "{}" for the defaults); "" or
    /// why not.
    pub fn push_test(&self, options: &str) -> String {
        let opts: biped_core::analysis::push::PushOptions = match serde_json::from_str(options) {
            Ok(o) => o,
            Err(e) => return bad_json("push test", "push options", e),
        };
        self.answer(|a| {
            let now = a.tuner.now_s();
            let preset = a.tuner.driver.preset().clone();
            a.tuner.push.start(&preset, opts, now)
        })
    }

    /// The push test as JSON ([`api::PushState`]).
    pub fn push_state(&self) -> String {
        self.with(|a| json(&api::PushState::at(&a.tuner.push, Some(a.tuner.now_s()))))
            .unwrap_or_else(|| "{}".into())
    }

    /// Opens the run of the largest push survived at phase `phase` (forward, or backward), as a
    /// click on its bar does; "" or why not.
    pub fn push_open(&self, phase: usize, backward: bool) -> String {
        self.answer(|a| match a.tuner.push.survived_link(phase, backward) {
            Some(link) => {
                a.tuner.open_link(&link);
                Ok(())
            }
            None => Err(AppError::NoPhase(phase)),
        })
    }

    /// Starts an auto-tune from the run shown: `spec` is the search's text (`biped tune
    /// --spec`'s, e.g. `free=kv,h1;budget=40;seed=1;duration=6;objective=rough`) or a share link
    /// with a `tune=` part (opened first: the search starts from its run). "" or why not.
    pub fn tune(&self, spec: &str) -> String {
        self.answer(|a| a.tuner.start_tune_text(spec))
    }

    /// The auto-tune as JSON ([`api::TuneState`]).
    pub fn tune_state(&self) -> String {
        self.with(|a| json(&api::TuneState::at(&a.tuner.tune, a.tuner.now_s())))
            .unwrap_or_else(|| "{}".into())
    }

    /// Stops the auto-tune (Resume goes on).
    pub fn tune_stop(&self) {
        self.change(|a| {
            let now = a.tuner.now_s();
            a.tuner.tune.stop(now)
        });
    }

    /// Resumes a stopped auto-tune.
    pub fn tune_resume(&self) {
        self.change(|a| {
            let now = a.tuner.now_s();
            a.tuner.tune.resume(now)
        });
    }

    /// Makes evaluation `index` (negative: the best) the run's parameters in one undo step;
    /// "" or why not.
    pub fn tune_adopt(&self, index: i32) -> String {
        let i = usize::try_from(index).ok();
        self.answer(|a| a.tuner.adopt_tuned(i))
    }

    /// The auto-tune's evaluations so far, one JSON line each, as `biped tune --out` writes
    /// `evaluations.jsonl`.
    pub fn tune_evaluations(&self) -> String {
        self.with(|a| a.tuner.tune.evaluations_jsonl())
            .unwrap_or_default()
    }

    /// Wants a video recording of the window (`on`) or none: the page's recorder
    /// (`web/recorder.js`) follows the wish.
    pub fn record(&self, on: bool) {
        self.change(|a| a.tuner.video.set(on, &mut a.tuner.messages));
    }

    /// Whether a recording is wanted (Record in the toolbar, or `record(true)`).
    pub fn record_wanted(&self) -> bool {
        self.with(|a| a.tuner.video.wanted).unwrap_or(false)
    }

    /// The recording's file name: the preset and the walk's time at the start, so recordings
    /// of one session keep apart.
    pub fn record_name(&self) -> String {
        self.with(|a| {
            let d = &a.tuner.driver;
            format!(
                "biped-{}-t{:.0}s.webm",
                d.preset().base,
                d.head().walker().time()
            )
        })
        .unwrap_or_else(|| "biped.webm".into())
    }

    /// The page's recorder reports: recording or not, bytes so far, a problem ("" when none),
    /// the size of a file just saved (negative: none).
    pub fn record_report(&self, active: bool, bytes: f64, error: &str, saved: f64) {
        self.change(|a| {
            a.tuner
                .video
                .report(active, bytes, error, saved, &mut a.tuner.messages)
        });
    }

    /// The live return map as JSON ([`api::ReturnMapState`]).
    pub fn return_map_state(&self) -> String {
        self.with(|a| {
            let t = &a.tuner;
            json(&api::ReturnMapState::of(
                &t.return_map,
                &t.driver.walker().metrics.steps,
            ))
        })
        .unwrap_or_else(|| "{}".into())
    }

    /// For web/job-workers.js: the next job instruction of any kind as JSON (`{"kind",
    /// "generation", "spec", "runs"}` or `{"kind", "generation", "stop": true}`), or "".
    pub fn job_request(&self) -> String {
        self.with(|a| a.tuner.job_request().map(|r| r.json()))
            .flatten()
            .unwrap_or_default()
    }

    /// For web/job-workers.js: a worker's row for run `index` of job `kind`, `generation`.
    pub fn job_row(&self, kind: &str, generation: u32, index: usize, row: &str) {
        if let Some(k) = JobKind::from_name(kind) {
            self.change(|a| a.tuner.job_row(k, generation.into(), index, row));
        }
    }

    /// For web/job-workers.js: job `kind`, `generation` failed (a refused spec or run, a worker
    /// lost); the message says how.
    pub fn job_failed(&self, kind: &str, generation: u32, message: &str) {
        if let Some(k) = JobKind::from_name(kind) {
            self.change(|a| a.tuner.job_failed(k, generation.into(), message));
        }
    }

    /// For web/job-workers.js: how many workers are running.
    pub fn job_workers(&self, n: usize) {
        self.change(|a| a.tuner.map.workers = n);
    }
}

/// An answer as JSON.
fn json(v: &impl serde::Serialize) -> String {
    serde_json::to_string(v).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"))
}

/// The answer to a JSON argument that does not parse.
fn bad_json(what: &'static str, expected: &'static str, e: serde_json::Error) -> String {
    AppError::Json {
        what,
        expected,
        message: e.to_string(),
    }
    .to_string()
}
