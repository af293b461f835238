//! The browser entry and the small JS API (`window.biped` is built on it in web/main.js).
//!
//! Three kinds of exports: [`WebHandle`] runs the app in a canvas (needs `window`); the `core_*`
//! functions run the simulation core alone, so the same WebAssembly module can be checked under
//! Node.js against the native build (same preset, same trace hash); [`SweepRunner`] runs a
//! robustness map's runs in a Web Worker.

use crate::app::driver::SPEED_RANGE;
use crate::app::robustness::PoolRequest;
use crate::app::TunerApp;
use biped_core::preset::Preset;
use biped_core::run;
use biped_core::sweep::{Sweep, SweepDef};
use biped_core::trace::{csv_header, csv_row};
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
    pub async fn start(
        &self,
        canvas: web_sys::HtmlCanvasElement,
        webgpu: bool,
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
                    Ok(Box::new(TunerApp::new(cc)))
                }),
            )
            .await
    }

    fn with<R>(&self, f: impl FnOnce(&mut TunerApp) -> R) -> Option<R> {
        self.runner.app_mut::<TunerApp>().map(|mut a| f(&mut a))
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
        self.with(|a| a.ready).unwrap_or(false)
    }

    /// The state as JSON: `time_s`, `steps`, `fell`, `fall_reason`, `backend`, `trace_hash`, …
    pub fn state(&self) -> String {
        self.with(|a| a.state_json())
            .unwrap_or_else(|| "{\"ready\":false}".into())
    }

    /// Sets a parameter by its key (README table); returns "" or the reason it was refused.
    pub fn set(&self, key: &str, value: &str) -> String {
        self.change(|a| a.set_param(key, value).err().unwrap_or_default())
            .unwrap_or_else(|| "the app is busy".into())
    }

    /// Opens a share link or fragment (notices appear in the page and in `state()`).
    pub fn open(&self, link: &str) {
        self.change(|a| a.open_link(link));
    }

    /// Simulation speed, × real time (clamped to the speed slider's range, 0.1 … 10).
    pub fn speed(&self, x: f64) {
        self.change(|a| {
            if x.is_finite() {
                a.driver.speed = x.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
            }
        });
    }

    /// Play or pause.
    pub fn play(&self, on: bool) {
        self.change(|a| a.driver.playing = on);
    }

    /// Restart with the current parameters.
    pub fn reset(&self) {
        self.change(|a| a.driver.reset());
    }

    /// The share link of what is loaded.
    pub fn link(&self) -> String {
        self.with(|a| a.link()).unwrap_or_default()
    }

    /// Freezes the recorded trace for reading in chunks: `[handle, rows]` (see `csv_chunk`).
    pub fn csv_open(&self) -> Vec<f64> {
        self.with(|a| {
            let (id, n) = a.csv_open();
            vec![id as f64, n as f64]
        })
        .unwrap_or_default()
    }

    /// Rows `start .. start + n` of a frozen trace in `trace.csv` columns (row 0 brings the
    /// header); `None` for an unknown handle.
    pub fn csv_chunk(&self, id: u32, start: usize, n: usize) -> Option<String> {
        self.with(|a| a.csv_chunk(id, start, n)).flatten()
    }

    /// Releases a frozen trace.
    pub fn csv_close(&self, id: u32) {
        self.with(|a| a.csv_close(id));
    }

    /// Starts "Download CSV" (the file is formatted over the next frames).
    pub fn download_csv(&self) {
        self.change(|a| a.start_export());
    }

    /// Shows the run at time `t` (s, clamped to the run so far; past the newest sample, the
    /// newest); returns the time the seek took, ms.
    pub fn seek(&self, t: f64) -> f64 {
        self.change(|a| a.driver.seek(t)).unwrap_or(0.0)
    }

    /// The events of the run as JSON: `[{time, kind: "set", key, value, text} | {time, kind:
    /// "push", impulse, duration, text}]`.
    pub fn events(&self) -> String {
        self.with(|a| a.events_json().to_string())
            .unwrap_or_else(|| "[]".into())
    }

    /// A push of `ix`, `iy` N·s over `dur` s at the time being viewed; "" or why it was refused.
    pub fn push(&self, ix: f64, iy: f64, dur: f64) -> String {
        self.change(|a| a.driver.push([ix, iy], dur).err().unwrap_or_default())
            .unwrap_or_else(|| "the app is busy".into())
    }

    /// "Pin as A"; "" or why not.
    pub fn pin(&self) -> String {
        self.change(|a| a.driver.pin().err().unwrap_or_default())
            .unwrap_or_else(|| "the app is busy".into())
    }

    /// Drops run A.
    pub fn unpin(&self) {
        self.change(|a| a.driver.pinned = None);
    }

    /// The A/B table as JSON (`{rows: [{key, label, unit, a, b, diff}], a_trace_hash,
    /// b_trace_hash}`), or `null` when nothing is pinned.
    pub fn compare(&self) -> String {
        self.with(|a| a.compare_json().to_string())
            .unwrap_or_else(|| "null".into())
    }

    /// Show or hide the live plots.
    pub fn plots(&self, on: bool) {
        self.change(|a| a.view.show_plots = on);
    }

    /// What the last frame drew, as JSON: regions, parameter controls, plots and their ticks.
    pub fn layout(&self) -> String {
        self.with(|a| a.report.json().to_string())
            .unwrap_or_else(|| "{}".into())
    }

    /// Undo the last edit (the browser's Back); false when there is nothing to undo.
    pub fn undo(&self) -> bool {
        self.change(|a| a.undo()).unwrap_or(false)
    }

    /// Redo an undone edit; false when there is nothing to redo.
    pub fn redo(&self) -> bool {
        self.change(|a| a.redo()).unwrap_or(false)
    }

    /// Show or hide the help overlay.
    pub fn help(&self, on: bool) {
        self.change(|a| a.view.help = on);
    }

    /// Show or hide the keyboard shortcut sheet.
    pub fn shortcuts(&self, on: bool) {
        self.change(|a| a.view.shortcuts = on);
    }

    /// Open or close the parameter drawer (narrow layout) or panel (wide).
    pub fn params(&self, on: bool) {
        self.change(|a| {
            if a.view.narrow {
                a.view.drawer_open = on;
            } else {
                a.view.params_wide = on;
            }
        });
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
            Err(e) => return format!("map: not a sweep definition: {e}"),
        };
        self.change(|a| {
            if let Some(base) = def.preset.clone() {
                a.open_link(&base);
            }
            a.map
                .set_def_checked(def, &a.driver.preset)
                .err()
                .unwrap_or_default()
        })
        .unwrap_or_else(|| "the app is busy".into())
    }

    /// The map as JSON: `done`, `total`, `cells` (axis values, `success`, `metrics`, `link`,
    /// `trace_hash` of the first run, `rect` on the page), `notices`, `running` …
    pub fn map_state(&self) -> String {
        self.with(|a| a.map.state_json())
            .unwrap_or_else(|| "{}".into())
    }

    /// Opens cell `index` of the map in the main view; "" or why not.
    pub fn map_open(&self, index: usize) -> String {
        self.change(|a| a.open_map_cell(index).err().unwrap_or_default())
            .unwrap_or_else(|| "the app is busy".into())
    }

    /// The map's `results.jsonl` so far.
    pub fn map_results(&self) -> String {
        self.with(|a| a.map.results()).unwrap_or_default()
    }

    /// For web/map-workers.js: the pool's next instruction as JSON (`{"generation", "spec",
    /// "runs"}` or `{"generation", "stop": true}`), or "".
    pub fn map_request(&self) -> String {
        self.with(|a| match a.map.take_request() {
            Some(PoolRequest::Start {
                generation,
                spec,
                runs,
            }) => serde_json::json!({"generation": generation, "spec": spec, "runs": runs})
                .to_string(),
            Some(PoolRequest::Stop { generation }) => {
                serde_json::json!({"generation": generation, "stop": true}).to_string()
            }
            None => String::new(),
        })
        .unwrap_or_default()
    }

    /// For web/map-workers.js: a worker's row of map `generation`.
    pub fn map_row(&self, generation: u32, row: &str) {
        self.change(|a| {
            let now = a.now_s();
            a.map.add_row(generation.into(), row, now)
        });
    }

    /// For web/map-workers.js: a worker failed (shown as a notice; the others go on).
    pub fn map_failed(&self, generation: u32, message: &str) {
        self.change(|a| a.map.worker_failed(generation.into(), message));
    }

    /// For web/map-workers.js: how many workers are running.
    pub fn map_workers(&self, n: usize) {
        self.change(|a| a.map.workers = n);
    }

    /// Starts the push test on the preset shown, with options as JSON (`{"phases": 8,
    /// "duration_s": 0.1, …}`, any of `biped push-recovery`'s; "{}" for the defaults); "" or
    /// why not.
    pub fn push_test(&self, options: &str) -> String {
        let opts: biped_core::analysis::push::PushOptions = match serde_json::from_str(options) {
            Ok(o) => o,
            Err(e) => return format!("push test: not push options: {e}"),
        };
        self.change(|a| {
            let now = a.now_s();
            let preset = a.driver.preset.clone();
            a.push.start(&preset, opts, now).err().unwrap_or_default()
        })
        .unwrap_or_else(|| "the app is busy".into())
    }

    /// The push test as JSON: `done`, `total`, `running`, `mass_kg`, `phases` (as `biped
    /// push-recovery` writes them), `notices`, `rect` of the chart.
    pub fn push_state(&self) -> String {
        self.with(|a| a.push.state_json())
            .unwrap_or_else(|| "{}".into())
    }

    /// Opens the run of the largest push survived at phase `phase` (forward, or backward), as a
    /// click on its bar does; "" or why not.
    pub fn push_open(&self, phase: usize, backward: bool) -> String {
        self.change(|a| match a.push.survived_link(phase, backward) {
            Some(link) => {
                a.open_link(&link);
                String::new()
            }
            None => format!("push test: no result for phase {phase} yet"),
        })
        .unwrap_or_else(|| "the app is busy".into())
    }

    /// The live return map as JSON: `pairs`, `fixed_point`, `status`, `note`, `preset`, `rect`.
    pub fn return_map_state(&self) -> String {
        self.with(|a| a.return_map.state_json(&a.driver.walker().metrics.steps))
            .unwrap_or_else(|| "{}".into())
    }

    /// For web/map-workers.js: the next analysis job instruction as JSON (`{"kind", "generation",
    /// "spec", "runs"}` or `{"kind", "generation", "stop": true}`), or "". Push tests first.
    pub fn job_request(&self) -> String {
        self.with(|a| {
            a.push
                .take_request()
                .or_else(|| a.return_map.take_request())
                .map(|r| r.json())
        })
        .flatten()
        .unwrap_or_default()
    }

    /// For web/map-workers.js: a worker's row of analysis job `kind`, `generation`.
    pub fn job_row(&self, kind: &str, generation: u32, row: &str) {
        self.change(|a| {
            let now = a.now_s();
            match kind {
                crate::app::jobs::KIND_PUSH => a.push.add_row(generation.into(), row, now),
                crate::app::jobs::KIND_FIXED => a.return_map.add_row(generation.into(), row),
                _ => {}
            }
        });
    }

    /// For web/map-workers.js: a worker failed on analysis job `kind`, `generation`.
    pub fn job_failed(&self, kind: &str, generation: u32, message: &str) {
        self.change(|a| match kind {
            crate::app::jobs::KIND_PUSH => a.push.failed(generation.into(), message),
            crate::app::jobs::KIND_FIXED => a.return_map.failed(generation.into(), message),
            _ => {}
        });
    }
}

/// An analysis job in a Web Worker (web/map-worker.js): a push test's searches or the fixed
/// point of the return map, one run at a time ([`crate::app::jobs::Runner`], the desktop's too).
#[wasm_bindgen]
pub struct AnalysisRunner {
    runner: crate::app::jobs::Runner,
}

#[wasm_bindgen]
impl AnalysisRunner {
    /// Builds the job of `kind` ("push", "fixed") from its JSON spec; throws the reason.
    #[wasm_bindgen(constructor)]
    pub fn new(kind: &str, spec: &str) -> Result<AnalysisRunner, JsValue> {
        crate::app::jobs::Runner::new(kind, spec)
            .map(|runner| Self { runner })
            .map_err(|e| JsValue::from_str(&e))
    }

    /// Number of runs.
    pub fn runs(&self) -> usize {
        self.runner.runs()
    }

    /// Run `index`: its row as JSON.
    pub fn run(&self, index: usize) -> Result<String, JsValue> {
        self.runner.run(index).map_err(|e| JsValue::from_str(&e))
    }
}

/// One sweep in a Web Worker: built once from the definition, then one run at a time. The
/// worker's side of the robustness map (web/map-worker.js).
#[wasm_bindgen]
pub struct SweepRunner {
    sweep: Sweep,
}

#[wasm_bindgen]
impl SweepRunner {
    /// Checks and expands a JSON sweep definition; throws the reason as a string.
    #[wasm_bindgen(constructor)]
    pub fn new(spec: &str) -> Result<SweepRunner, JsValue> {
        let def: SweepDef = serde_json::from_str(spec)
            .map_err(|e| JsValue::from_str(&format!("not a sweep definition: {e}")))?;
        let sweep = Sweep::new(&def).map_err(|e| JsValue::from_str(&e.to_string()))?;
        Ok(Self { sweep })
    }

    /// Number of runs.
    pub fn runs(&self) -> usize {
        self.sweep.runs()
    }

    /// The fingerprint of the sweep.
    pub fn fingerprint(&self) -> String {
        self.sweep.fingerprint()
    }

    /// Walks run `index`; its `results.jsonl` row (the line `biped sweep` writes).
    pub fn run(&self, index: usize) -> Result<String, JsValue> {
        if index >= self.sweep.runs() {
            return Err(JsValue::from_str(&format!(
                "run {index} is out of range 0..{}",
                self.sweep.runs()
            )));
        }
        serde_json::to_string(&self.sweep.run(index)).map_err(|e| JsValue::from_str(&e.to_string()))
    }
}

/// Runs `link` for `duration` seconds in the core alone; returns the summary as JSON, or
/// `{"error": …}` naming every rejected part of the link. A comparison link (`a=…`) runs both
/// and returns `{"a": …, "b": …, "compare": …}`, as `biped run` prints it.
#[wasm_bindgen]
pub fn core_run(link: &str, duration: f64) -> String {
    let pair = run::resolve_pair(link).map_err(|e| e.to_string());
    let out = match pair {
        Ok((b, Some(a))) => compare_runs(&a, &b, duration),
        Ok(_) => run(link, duration, false).map(|(summary, _)| summary),
        Err(e) => Err(e),
    };
    out.unwrap_or_else(|e| serde_json::json!({ "error": e }).to_string())
}

/// Both runs of a comparison and their A/B table, as JSON.
fn compare_runs(a: &Preset, b: &Preset, duration: f64) -> Result<String, String> {
    let one = |p: &Preset| {
        let explicit = (duration > 0.0).then_some(duration);
        let d = run::duration(p, explicit).map_err(|e| e.to_string())?;
        run::walk(p, d, |_| {})
            .map(|w| w.summary())
            .map_err(|e| e.to_string())
    };
    let (sa, sb) = (one(a)?, one(b)?);
    Ok(serde_json::json!({
        "a": sa,
        "b": sb,
        "compare": biped_core::compare::compare(&sa, &sb),
    })
    .to_string())
}

/// As [`core_run`], but returns the trace in `trace.csv` columns.
#[wasm_bindgen]
pub fn core_csv(link: &str, duration: f64) -> String {
    match run(link, duration, true) {
        Ok((_, csv)) => csv,
        Err(e) => format!("error: {e}"),
    }
}

/// Version of the core.
#[wasm_bindgen]
pub fn core_version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// The core's run of `link` for `duration` seconds (≤ 0: the link's stop time, else the
/// default): the summary as JSON and, if asked, the trace.
fn run(link: &str, duration: f64, want_csv: bool) -> Result<(String, String), String> {
    let preset = run::resolve(link).map_err(|e| e.to_string())?;
    let explicit = (duration > 0.0).then_some(duration);
    let duration = run::duration(&preset, explicit).map_err(|e| e.to_string())?;
    let mut csv = if want_csv {
        csv_header()
    } else {
        String::new()
    };
    let w = run::walk(&preset, duration, |s| {
        if want_csv {
            csv_row(&mut csv, s);
        }
    })
    .map_err(|e| e.to_string())?;
    let summary = serde_json::to_string(&w.summary()).map_err(|e| e.to_string())?;
    Ok((summary, csv))
}
