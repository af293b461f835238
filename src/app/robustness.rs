//! The Robustness view: the walker's outcome over a grid of up to two (three) parameters around
//! the preset being tuned, computed off the UI thread and drawn as a heatmap that fills in cell
//! by cell. In the browser the runs go to Web Workers (`web/map-workers.js`, one per core, each
//! with its own instance of the same WASM module); natively to background threads. Each worker
//! runs one run index of the same [`Sweep`] and hands back its `results.jsonl` row, so the map,
//! its links and "Download results" are exactly what `biped sweep` gives for that sweep.
//!
//! Edits to the preset restart the map after [`DEBOUNCE_S`] without further edits; the work of
//! the old map is dropped at once (queued runs are cancelled, a run in progress is discarded).

use biped_core::preset::{builtin, fragment, param, Preset, PARAMS};
use biped_core::sweep::{
    ramp, AxisDef, CellStats, Cells, Metric, RunRow, SeedsDef, Sweep, SweepDef, FALL_KINDS, METRICS,
};
use biped_core::terrain::TerrainKind;
use eframe::egui::{self, Color32, RichText};

/// Quiet time after the last edit before the map restarts, s.
pub const DEBOUNCE_S: f64 = 0.4;
/// Most runs the browser computes in one map (a bigger campaign is a job for `biped sweep`).
pub const MAX_RUNS: usize = 20_000;
/// Default grid: 8 × 8.
const DEFAULT_N: u64 = 8;
/// Default duration of a map's runs, s (shorter than the CLI's 20 s so a map is seconds away
/// while tuning; the settled-MSM statistics start at the sixth step, about 2.5 s in).
pub const DEFAULT_DURATION_S: f64 = 10.0;
/// Default seeds on random steps.
const DEFAULT_SEEDS: u64 = 2;

/// A map being computed (or done).
struct Job {
    generation: u64,
    sweep: Sweep,
    cells: Cells,
    lines: Vec<Option<String>>,
    spec: String,
    started_s: f64,
    finished_s: Option<f64>,
}

/// What the page's worker pool should do next (polled by `web/map-workers.js`).
#[derive(Clone, Debug, PartialEq)]
pub enum PoolRequest {
    /// Run every index of `spec` (a [`SweepDef`] as JSON) for map `generation`.
    Start {
        /// The map's number; rows of other maps are dropped.
        generation: u64,
        /// The sweep, self-contained.
        spec: String,
        /// Its number of runs.
        runs: usize,
    },
    /// Drop all work.
    Stop {
        /// The map's number.
        generation: u64,
    },
}

/// The view's state.
pub struct Robustness {
    /// The view is shown (and computing).
    pub open: bool,
    def: SweepDef,
    /// The axes follow the terrain kind until the user picks their own.
    auto: bool,
    metric: &'static Metric,
    job: Option<Job>,
    generation: u64,
    /// The base + settings the job (or the last refused attempt) was made from.
    key: String,
    /// The key seen last frame, and since when.
    pending: (String, f64),
    start_now: bool,
    /// Problems: a refused definition, failed workers.
    pub notices: Vec<String>,
    request: Option<PoolRequest>,
    /// Where the cells were drawn last frame: the grid's rectangle and its size.
    drawn: Option<(egui::Rect, usize, usize)>,
    slice: usize,
    /// A cell the user clicked: the app opens its link.
    pub open_request: Option<usize>,
    /// Workers the page runs (reported by the pool), for the status line.
    pub workers: usize,
    #[cfg(not(target_arch = "wasm32"))]
    native: Option<native::Pool>,
}

impl Default for Robustness {
    fn default() -> Self {
        Self {
            open: false,
            def: SweepDef::default(),
            auto: true,
            metric: &METRICS[0],
            job: None,
            generation: 0,
            key: String::new(),
            pending: (String::new(), 0.0),
            start_now: false,
            notices: Vec::new(),
            request: None,
            drawn: None,
            slice: 0,
            open_request: None,
            workers: 0,
            #[cfg(not(target_arch = "wasm32"))]
            native: None,
        }
    }
}

fn range(key: &str, lo: f64, hi: f64) -> AxisDef {
    AxisDef {
        key: key.into(),
        lo: Some(lo),
        hi: Some(hi),
        n: Some(DEFAULT_N),
        ..AxisDef::default()
    }
}

/// The default map for a preset: its terrain's roughness (eq. 25 amplitude, step height; the
/// slope angle; friction on flat ground) × desired speed, 8 × 8, 2 seeds on random steps.
pub fn default_def(p: &Preset) -> SweepDef {
    let rough = match p.terrain.kind {
        TerrainKind::Eq25 => range("amp", 0.0, 0.03),
        TerrainKind::Steps => range("steph", 0.0, 0.05),
        TerrainKind::Slope => range("slope", -0.1, 0.1),
        TerrainKind::Flat => range("mu", 0.2, 1.0),
    };
    SweepDef {
        axes: vec![rough, range("vdes", 0.4, 1.1)],
        seeds: (p.terrain.kind == TerrainKind::Steps).then_some(SeedsDef::Count(DEFAULT_SEEDS)),
        duration: Some(DEFAULT_DURATION_S),
        ..SweepDef::default()
    }
}

/// The base a map of `def` is made from: the preset with the map's own keys (its axes, the seed
/// when it gives seeds, the stop time) back at the built-in's values, so opening one of its
/// cells in the main view leaves the map as it is.
pub fn map_base(p: &Preset, def: &SweepDef) -> Preset {
    let builtin = builtin(p.base).unwrap_or_else(|| p.clone());
    let mut b = p.clone();
    let mut reset = |key: &str| {
        if let Some(par) = param(key) {
            let _ = b.assign(par, par.get(&builtin));
        }
    };
    for a in &def.axes {
        reset(a.key.trim());
    }
    if def.seeds.is_some() {
        reset("seed");
    }
    b.until = None;
    b
}

impl Robustness {
    /// Reads the map settings of a share link (`map=…`): opens the view with them.
    pub fn from_link(&mut self, text: &str) -> Result<(), String> {
        let def = SweepDef::from_map_text(text).map_err(|e| format!("map: {e}"))?;
        self.set_def(def)
    }

    /// Opens the view with the settings of `def` (its `preset` is ignored: the base is the
    /// app's preset); the next frame starts it without waiting.
    pub fn set_def(&mut self, mut def: SweepDef) -> Result<(), String> {
        def.preset = None;
        let metric = match def.metric.as_deref() {
            Some(m) => Metric::by_name(m).map_err(|e| e.to_string())?,
            None => self.metric,
        };
        if def.axes.is_empty() {
            return Err("map: give at least one axis".into());
        }
        def.metric = None;
        self.def = def;
        self.metric = metric;
        self.auto = false;
        self.open = true;
        self.start_now = true;
        Ok(())
    }

    /// [`Robustness::set_def`] after checking that the map can be built on `preset` (the JS
    /// API's `map(spec)` reports a bad spec at once).
    pub fn set_def_checked(&mut self, def: SweepDef, preset: &Preset) -> Result<(), String> {
        let base = map_base(preset, &def);
        Sweep::new(&SweepDef {
            preset: Some(fragment(&base)),
            metric: None,
            ..def.clone()
        })
        .map_err(|e| format!("map: {e}"))?;
        self.set_def(def)
    }

    /// The fingerprint of the map shown, if any.
    pub fn fingerprint(&self) -> Option<String> {
        self.job.as_ref().map(|j| j.sweep.fingerprint())
    }

    /// Whether runs are still coming in.
    pub fn running(&self) -> bool {
        self.job
            .as_ref()
            .is_some_and(|j| j.finished_s.is_none() && j.generation != 0)
    }

    /// The settings as the share link writes them (`map=` value), when the view is open.
    pub fn link_part(&self) -> Option<String> {
        self.open.then(|| {
            let mut d = self.def.clone();
            d.metric = Some(self.metric.name.to_string());
            d.to_map_text()
        })
    }

    fn key_of(base: &Preset, def: &SweepDef) -> String {
        format!("{}|{}", fragment(base), def.to_map_text())
    }

    /// Once a frame: follows the preset (debounced), starts and stops the work.
    pub fn tick(&mut self, now: f64, preset: &Preset) {
        if !self.open {
            if self.job.as_ref().is_some_and(|j| j.finished_s.is_none()) {
                self.stop();
            }
            self.key.clear();
            return;
        }
        if self.auto {
            self.def = default_def(preset);
        }
        let base = map_base(preset, &self.def);
        let key = Self::key_of(&base, &self.def);
        if key != self.pending.0 {
            self.pending = (key.clone(), now);
            if key != self.key && self.job.as_ref().is_some_and(|j| j.finished_s.is_none()) {
                // The running map is stale: drop its work now, restart after the debounce.
                self.stop();
            }
        }
        if key != self.key && (self.start_now || now - self.pending.1 >= DEBOUNCE_S) {
            self.start_now = false;
            self.key = key;
            self.start(now, &base);
        }
        #[cfg(not(target_arch = "wasm32"))]
        self.poll_native(now);
    }

    fn stop(&mut self) {
        self.generation += 1;
        self.request = Some(PoolRequest::Stop {
            generation: self.generation,
        });
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.native = None;
        }
        if let Some(j) = &mut self.job {
            // Rows of the stopped map that still arrive are dropped (other generation).
            j.generation = 0;
        }
    }

    fn start(&mut self, now: f64, base: &Preset) {
        self.stop();
        self.notices.clear();
        let def = SweepDef {
            preset: Some(fragment(base)),
            ..self.def.clone()
        };
        let sweep = match Sweep::new(&def) {
            Ok(s) => s,
            Err(e) => {
                self.notices.push(format!("map: {e}"));
                self.job = None;
                return;
            }
        };
        if sweep.runs() > MAX_RUNS {
            self.notices.push(format!(
                "map: {} runs, more than the {MAX_RUNS} the browser computes (use biped sweep)",
                sweep.runs()
            ));
            self.job = None;
            return;
        }
        let spec = serde_json::to_string(sweep.definition()).unwrap_or_default();
        let runs = sweep.runs();
        self.request = Some(PoolRequest::Start {
            generation: self.generation,
            spec: spec.clone(),
            runs,
        });
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.native = Some(native::Pool::start(sweep.clone()));
            self.workers = self.native.as_ref().map_or(0, |p| p.threads);
        }
        self.slice = 0;
        self.job = Some(Job {
            generation: self.generation,
            cells: Cells::new(&sweep),
            lines: vec![None; runs],
            sweep,
            spec,
            started_s: now,
            finished_s: None,
        });
    }

    /// The pool's next instruction, once (the page's pool polls this).
    pub fn take_request(&mut self) -> Option<PoolRequest> {
        self.request.take()
    }

    /// A row from a worker for map `generation`. Rows of another map, and rows that do not
    /// read as rows of this sweep, are dropped (the latter with a notice).
    pub fn add_row(&mut self, generation: u64, line: &str, now: f64) {
        let Some(job) = self.job.as_mut().filter(|j| j.generation == generation) else {
            return;
        };
        let row: RunRow = match serde_json::from_str(line) {
            Ok(r) => r,
            Err(e) => {
                self.notices
                    .push(format!("map: a worker sent an unreadable row: {e}"));
                return;
            }
        };
        let r = row.run;
        if r >= job.lines.len() || job.lines[r].is_some() {
            return;
        }
        job.lines[r] = Some(line.to_string());
        job.cells.add(&job.sweep, row);
        if job.cells.done() == job.sweep.runs() {
            job.finished_s = Some(now);
        }
    }

    /// A worker failed (the message says how); the others finish the map.
    pub fn worker_failed(&mut self, generation: u64, message: &str) {
        if self
            .job
            .as_ref()
            .is_some_and(|j| j.generation == generation)
            || generation == 0
        {
            self.notices.push(format!("map: {message}"));
        }
    }

    /// `results.jsonl` of the map as far as it is: the rows in run order.
    pub fn results(&self) -> String {
        let mut s = String::new();
        if let Some(j) = &self.job {
            for l in j.lines.iter().flatten() {
                s.push_str(l);
                s.push('\n');
            }
        }
        s
    }

    /// The link of cell `c`'s first run.
    pub fn cell_link(&self, c: usize) -> Option<String> {
        let j = self.job.as_ref()?;
        (c < j.sweep.cells()).then(|| fragment(&j.sweep.preset(j.sweep.cell_runs(c).start)))
    }

    /// `window.biped.map_state()`.
    pub fn state_json(&self) -> String {
        let Some(j) = &self.job else {
            return serde_json::json!({
                "open": self.open, "done": 0, "total": 0, "cells": [], "running": false,
                "notices": self.notices, "metric": self.metric.name, "workers": self.workers,
                "link": self.link_part(),
            })
            .to_string();
        };
        let s = &j.sweep;
        let cells: Vec<serde_json::Value> = (0..s.cells())
            .map(|c| {
                let idx = s.cell_index(c);
                let axes: serde_json::Map<String, serde_json::Value> = s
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
                let metrics: serde_json::Map<String, serde_json::Value> = METRICS
                    .iter()
                    .map(|m| (m.name.to_string(), st.and_then(|st| m.value(st)).into()))
                    .collect();
                serde_json::json!({
                    "index": c,
                    "cell_index": idx,
                    "axes": axes,
                    "complete": st.is_some(),
                    "runs": s.cell_runs(c).len(),
                    "success": st.and_then(|st| st.success_rate),
                    "metrics": metrics,
                    "falls": st.map(|st| st.falls),
                    "link": self.cell_link(c),
                    "trace_hash": st.and_then(|st| st.trace_hash.clone()),
                    "rect": self.cell_rect(c).map(|r| [r.min.x, r.min.y, r.width(), r.height()]),
                })
            })
            .collect();
        serde_json::json!({
            "open": self.open,
            "done": j.cells.done(),
            "total": s.runs(),
            "cells": cells,
            "running": j.finished_s.is_none() && j.generation != 0,
            "elapsed_s": j.finished_s.map(|f| f - j.started_s),
            "fingerprint": s.fingerprint(),
            "spec": serde_json::from_str::<serde_json::Value>(&j.spec).unwrap_or_default(),
            "metric": self.metric.name,
            "notices": self.notices,
            "workers": self.workers,
            "link": self.link_part(),
        })
        .to_string()
    }

    /// Where cell `c` was drawn, in points (its slice must be the one shown).
    fn cell_rect(&self, c: usize) -> Option<egui::Rect> {
        let j = self.job.as_ref()?;
        let (rect, nx, ny) = self.drawn?;
        let idx = j.sweep.cell_index(c);
        if idx.len() == 3 && idx[2] != self.slice {
            return None;
        }
        let (i, k) = (idx[0], idx.get(1).copied().unwrap_or(0));
        let w = rect.width() / nx as f32;
        let h = rect.height() / ny as f32;
        Some(egui::Rect::from_min_size(
            egui::pos2(rect.min.x + i as f32 * w, rect.max.y - (k + 1) as f32 * h),
            egui::vec2(w, h),
        ))
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn poll_native(&mut self, now: f64) {
        let rows: Vec<String> = match &self.native {
            Some(p) => p.rx.try_iter().collect(),
            None => return,
        };
        let generation = self.job.as_ref().map_or(0, |j| j.generation);
        for l in rows {
            self.add_row(generation, &l, now);
        }
    }

    /// The view, as a window over the scene.
    pub fn window(&mut self, ctx: &egui::Context, preset: &Preset) -> Option<String> {
        if !self.open {
            return None;
        }
        let mut open = true;
        let mut download = None;
        egui::Window::new("Robustness map")
            .open(&mut open)
            .default_pos(egui::pos2(ctx.content_rect().right() - 500.0, 90.0))
            .default_width(460.0)
            .resizable(true)
            .show(ctx, |ui| {
                self.settings(ui, preset);
                self.status(ui, &mut download);
                self.map(ui);
            });
        if !open {
            self.open = false;
        }
        download
    }

    fn settings(&mut self, ui: &mut egui::Ui, preset: &Preset) {
        let mut def = self.def.clone();
        let mut changed = false;
        let numeric: Vec<&str> = PARAMS
            .iter()
            .filter(|p| {
                matches!(
                    p.kind,
                    biped_core::preset::Kind::Real | biped_core::preset::Kind::Int
                ) && p.key != "until"
                    && (p.shown)(preset)
            })
            .map(|p| p.key)
            .collect();
        egui::Grid::new("map-axes")
            .num_columns(5)
            .spacing([6.0, 3.0])
            .show(ui, |ui| {
                for (k, name) in ["x", "y"].iter().enumerate() {
                    ui.label(*name);
                    let current = def.axes.get(k).map(|a| a.key.clone());
                    let mut pick = current.clone();
                    egui::ComboBox::from_id_salt(("map-axis", k))
                        .selected_text(current.clone().unwrap_or_else(|| "none".into()))
                        .show_ui(ui, |ui| {
                            if k == 1 {
                                ui.selectable_value(&mut pick, None, "none");
                            }
                            for key in &numeric {
                                let label = param(key)
                                    .map(|p| format!("{key} ({})", p.label))
                                    .unwrap_or_default();
                                ui.selectable_value(&mut pick, Some(key.to_string()), label);
                            }
                        });
                    if pick != current {
                        changed = true;
                        match pick {
                            None => def.axes.truncate(1),
                            Some(key) => {
                                let p = param(&key).expect("a registry key");
                                let (lo, hi) = p.slider_range();
                                let a = range(&key, lo.max(p.min), hi.min(p.max));
                                if k < def.axes.len() {
                                    def.axes[k] = a;
                                } else {
                                    def.axes.push(a);
                                }
                            }
                        }
                    }
                    if let Some(a) = def.axes.get_mut(k) {
                        if a.values.is_none() {
                            let mut lo = a.lo.unwrap_or(0.0);
                            let mut hi = a.hi.unwrap_or(1.0);
                            let mut n = a.n.unwrap_or(DEFAULT_N);
                            let speed = ((hi - lo).abs() / 200.0).max(1e-6);
                            changed |= ui
                                .add(egui::DragValue::new(&mut lo).speed(speed).prefix("from "))
                                .changed();
                            changed |= ui
                                .add(egui::DragValue::new(&mut hi).speed(speed).prefix("to "))
                                .changed();
                            changed |= ui
                                .add(egui::DragValue::new(&mut n).range(1..=64).prefix("n "))
                                .changed();
                            (a.lo, a.hi, a.n) = (Some(lo), Some(hi), Some(n));
                        } else {
                            ui.label(a.to_text());
                            ui.label("");
                            ui.label("");
                        }
                    } else {
                        ui.label("");
                        ui.label("");
                        ui.label("");
                    }
                    ui.end_row();
                }
            });
        ui.horizontal(|ui| {
            let mut seeds = match &def.seeds {
                Some(SeedsDef::Count(n)) => *n,
                Some(SeedsDef::List(v)) => v.len() as u64,
                None => 0,
            };
            if ui
                .add(egui::DragValue::new(&mut seeds).range(0..=20).prefix("seeds "))
                .on_hover_text("Random-step terrain: seeds 1..N per cell (0: the preset's seed). Other terrains: one run per cell.")
                .changed()
            {
                def.seeds = (seeds > 0).then_some(SeedsDef::Count(seeds));
                changed = true;
            }
            let mut d = def.duration.unwrap_or(DEFAULT_DURATION_S);
            if ui
                .add(egui::DragValue::new(&mut d).range(0.5..=120.0).speed(0.1).suffix(" s"))
                .on_hover_text("Length of every run of the map.")
                .changed()
            {
                def.duration = Some(d);
                changed = true;
            }
            egui::ComboBox::from_id_salt("map-metric")
                .selected_text(self.metric.name)
                .show_ui(ui, |ui| {
                    for m in METRICS {
                        if ui.selectable_label(self.metric.name == m.name, m.name).on_hover_text(m.label).clicked() {
                            self.metric = m;
                        }
                    }
                });
            if !self.auto && ui.button("Default axes").on_hover_text("Roughness × desired speed on this terrain").clicked() {
                self.auto = true;
            }
        });
        if changed {
            self.def = def;
            self.auto = false;
        }
    }

    fn status(&mut self, ui: &mut egui::Ui, download: &mut Option<String>) {
        ui.horizontal_wrapped(|ui| {
            match &self.job {
                Some(j) => {
                    let state = match j.finished_s {
                        Some(f) => format!("done in {:.1} s", f - j.started_s),
                        None if j.generation == 0 => "stopped".into(),
                        None => format!("{} workers", self.workers),
                    };
                    ui.monospace(format!(
                        "{}/{} runs · {state}",
                        j.cells.done(),
                        j.sweep.runs()
                    ));
                    if ui
                        .button("Download results")
                        .on_hover_text("results.jsonl: the rows biped sweep writes for this sweep")
                        .clicked()
                    {
                        *download = Some(self.results());
                    }
                }
                None => {
                    ui.monospace("no map");
                }
            }
            if ui.button("Recompute").clicked() {
                self.key.clear();
                self.start_now = true;
            }
        });
        for n in &self.notices {
            ui.label(RichText::new(n).color(Color32::from_rgb(160, 60, 0)));
        }
    }

    fn map(&mut self, ui: &mut egui::Ui) {
        let Some(j) = &self.job else {
            self.drawn = None;
            return;
        };
        let s = &j.sweep;
        let axes = s.axes();
        if axes.len() == 3 {
            let n3 = axes[2].values.len();
            let mut k = self.slice.min(n3 - 1);
            let label = format!("{} = {}", axes[2].param.key, axes[2].label(k));
            ui.add(egui::Slider::new(&mut k, 0..=n3 - 1).text(label));
            self.slice = k;
        }
        let (nx, ny) = (
            axes[0].values.len(),
            axes.get(1).map_or(1, |a| a.values.len()),
        );
        let complete: Vec<&CellStats> = j.cells.all().iter().flatten().collect();
        let (lo, hi) = self.metric.extent(complete.iter().copied());
        let avail = ui.available_width().max(240.0);
        let (resp, painter) = ui.allocate_painter(
            egui::vec2(avail, (avail * 0.7).clamp(160.0, 420.0)),
            egui::Sense::click(),
        );
        let full = resp.rect;
        let grid = egui::Rect::from_min_max(
            full.min + egui::vec2(52.0, 4.0),
            full.max - egui::vec2(44.0, 30.0),
        );
        self.drawn = Some((grid, nx, ny));
        let cell_of = |i: usize, k: usize| {
            let mut idx = vec![i];
            if axes.len() > 1 {
                idx.push(k);
            }
            if axes.len() > 2 {
                idx.push(self.slice);
            }
            s.cell_at(&idx)
        };
        let w = grid.width() / nx as f32;
        let h = grid.height() / ny as f32;
        let rect_of = |i: usize, k: usize| {
            egui::Rect::from_min_size(
                egui::pos2(grid.min.x + i as f32 * w, grid.max.y - (k + 1) as f32 * h),
                egui::vec2(w, h),
            )
        };
        let inside = |i: usize, k: usize| {
            j.cells
                .stats(cell_of(i, k))
                .and_then(|st| st.success_rate)
                .is_some_and(|r| r >= 0.5)
        };
        for i in 0..nx {
            for k in 0..ny {
                let r = rect_of(i, k);
                let colour = match j.cells.stats(cell_of(i, k)) {
                    Some(st) => match self.metric.value(st) {
                        Some(v) => {
                            let c = ramp(self.metric.position(v, lo, hi));
                            Color32::from_rgb(c[0], c[1], c[2])
                        }
                        None => Color32::from_gray(190),
                    },
                    None => Color32::from_gray(242),
                };
                painter.rect_filled(r.shrink(0.5), 0.0, colour);
            }
        }
        let edge = egui::Stroke::new(2.5, Color32::BLACK);
        for i in 0..nx {
            for k in 0..ny {
                if !inside(i, k) {
                    continue;
                }
                let r = rect_of(i, k);
                if i + 1 == nx || !inside(i + 1, k) {
                    painter.line_segment([r.right_top(), r.right_bottom()], edge);
                }
                if i == 0 || !inside(i - 1, k) {
                    painter.line_segment([r.left_top(), r.left_bottom()], edge);
                }
                if k + 1 == ny || !inside(i, k + 1) {
                    painter.line_segment([r.left_top(), r.right_top()], edge);
                }
                if k == 0 || !inside(i, k - 1) {
                    painter.line_segment([r.left_bottom(), r.right_bottom()], edge);
                }
            }
        }
        let font = egui::FontId::proportional(11.0);
        let grey = Color32::from_gray(50);
        let step_x = nx.div_ceil(8).max(1);
        for i in (0..nx).step_by(step_x) {
            painter.text(
                rect_of(i, 0).center_bottom() + egui::vec2(0.0, 2.0),
                egui::Align2::CENTER_TOP,
                short_label(&axes[0].label(i)),
                font.clone(),
                grey,
            );
        }
        painter.text(
            grid.center_bottom() + egui::vec2(0.0, 15.0),
            egui::Align2::CENTER_TOP,
            axes[0].param.key,
            font.clone(),
            grey,
        );
        if let Some(a) = axes.get(1) {
            let step_y = ny.div_ceil(8).max(1);
            for k in (0..ny).step_by(step_y) {
                painter.text(
                    rect_of(0, k).left_center() - egui::vec2(3.0, 0.0),
                    egui::Align2::RIGHT_CENTER,
                    short_label(&a.label(k)),
                    font.clone(),
                    grey,
                );
            }
            painter.text(
                full.left_top() + egui::vec2(0.0, 0.0),
                egui::Align2::LEFT_TOP,
                a.param.key,
                font.clone(),
                grey,
            );
        }
        // Legend: the ramp from the range's low to its high end.
        let bar = egui::Rect::from_min_max(
            egui::pos2(grid.max.x + 10.0, grid.min.y),
            egui::pos2(grid.max.x + 22.0, grid.max.y),
        );
        let steps = 24;
        for t in 0..steps {
            let v = hi - (hi - lo) * (t as f64 + 0.5) / steps as f64;
            let c = ramp(self.metric.position(v, lo, hi));
            let y0 = bar.min.y + bar.height() * t as f32 / steps as f32;
            painter.rect_filled(
                egui::Rect::from_min_max(
                    egui::pos2(bar.min.x, y0),
                    egui::pos2(bar.max.x, y0 + bar.height() / steps as f32 + 0.5),
                ),
                0.0,
                Color32::from_rgb(c[0], c[1], c[2]),
            );
        }
        painter.text(
            bar.right_top() + egui::vec2(2.0, 0.0),
            egui::Align2::LEFT_TOP,
            short_label(&format!("{hi}")),
            font.clone(),
            grey,
        );
        painter.text(
            bar.right_bottom() + egui::vec2(2.0, 0.0),
            egui::Align2::LEFT_BOTTOM,
            short_label(&format!("{lo}")),
            font.clone(),
            grey,
        );
        ui.label(RichText::new(format!("{} · thick line: success rate ≥ 0.5 · grey: no value · click a cell to open its run", self.metric.label)).small());
        let hovered = resp.hover_pos().and_then(|p| {
            grid.contains(p).then(|| {
                let i = (((p.x - grid.min.x) / w) as usize).min(nx - 1);
                let k = (((grid.max.y - p.y) / h) as usize).min(ny - 1);
                cell_of(i, k)
            })
        });
        if let Some(c) = hovered {
            let text = cell_text(s, c, j.cells.stats(c));
            resp.clone().on_hover_text_at_pointer(text);
            if resp.clicked() {
                self.open_request = Some(c);
            }
        }
    }
}

fn short_label(t: &str) -> String {
    match t.parse::<f64>() {
        Ok(v) if v != 0.0 && (v.abs() >= 1e4 || v.abs() < 1e-3) => format!("{v:.1e}"),
        Ok(v) => {
            let s = format!("{v:.3}");
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        }
        Err(_) => t.to_string(),
    }
}

/// The hover text of a cell: its values and aggregates.
fn cell_text(s: &Sweep, c: usize, st: Option<&CellStats>) -> String {
    let idx = s.cell_index(c);
    let mut t: Vec<String> = s
        .axes()
        .iter()
        .zip(&idx)
        .map(|(a, i)| format!("{} = {} {}", a.param.key, a.label(*i), a.param.unit))
        .collect();
    let f = |v: Option<f64>, d: usize| v.map_or("—".to_string(), |v| format!("{v:.d$}"));
    match st {
        None => t.push("computing…".into()),
        Some(st) => {
            t.push(format!(
                "runs {} (valid {}), success {}/{}",
                st.runs, st.valid, st.successes, st.valid
            ));
            if let Some(e) = &st.error {
                t.push(format!("invalid: {e}"));
            }
            if st.falls > 0 {
                let kinds: Vec<String> = FALL_KINDS
                    .iter()
                    .zip(st.falls_by_kind)
                    .filter(|(_, n)| *n > 0)
                    .map(|(k, n)| format!("{k} {n}"))
                    .collect();
                t.push(format!("falls {} ({})", st.falls, kinds.join(", ")));
            }
            t.push(format!(
                "|MSM error| mean {} m/s, max {}",
                f(st.msm_error_mean, 3),
                f(st.msm_error_max, 3)
            ));
            t.push(format!(
                "peak F_y {} N · max |θtor| {} rad",
                f(st.fy_max, 0),
                f(st.torso_max, 4)
            ));
            t.push(format!(
                "rebounds {} · distance {} m · walked {} s · slip {} s",
                f(st.rebounds_mean, 1),
                f(st.distance_mean, 2),
                f(st.time_to_fall_mean, 2),
                f(st.slip_mean, 3)
            ));
            if let Some(h) = &st.trace_hash {
                t.push(format!("trace hash (first run) {h}"));
            }
        }
    }
    t.push("click: open this run".into());
    t.join("\n")
}

#[cfg(not(target_arch = "wasm32"))]
mod native {
    //! The desktop tuner's pool: threads pulling run indices from a counter.
    use biped_core::sweep::Sweep;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::sync::{mpsc, Arc};

    pub struct Pool {
        stop: Arc<AtomicBool>,
        pub rx: mpsc::Receiver<String>,
        pub threads: usize,
    }

    impl Pool {
        /// One thread per core but one (the UI's).
        pub fn start(sweep: Sweep) -> Self {
            let threads = std::thread::available_parallelism()
                .map_or(1, |n| n.get().saturating_sub(1).max(1));
            let stop = Arc::new(AtomicBool::new(false));
            let next = Arc::new(AtomicUsize::new(0));
            let sweep = Arc::new(sweep);
            let (tx, rx) = mpsc::channel();
            for _ in 0..threads {
                let (stop, next, sweep, tx) =
                    (stop.clone(), next.clone(), sweep.clone(), tx.clone());
                std::thread::spawn(move || loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= sweep.runs() || stop.load(Ordering::Relaxed) {
                        break;
                    }
                    let row = serde_json::to_string(&sweep.run(i)).unwrap_or_default();
                    if stop.load(Ordering::Relaxed) || tx.send(row).is_err() {
                        break;
                    }
                });
            }
            Self { stop, rx, threads }
        }
    }

    impl Drop for Pool {
        fn drop(&mut self) {
            self.stop.store(true, Ordering::Relaxed);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::preset::parse_link;

    #[test]
    fn defaults_follow_the_terrain_kind() {
        let paper = builtin("paper").unwrap();
        let d = default_def(&paper);
        assert_eq!(d.axes[0].key, "amp");
        assert_eq!(d.axes[1].key, "vdes");
        assert_eq!(d.seeds, None);
        let steps = builtin("rough-steps").unwrap();
        let d = default_def(&steps);
        assert_eq!(d.axes[0].key, "steph");
        assert_eq!(d.seeds, Some(SeedsDef::Count(2)));
        let s = Sweep::new(&SweepDef {
            preset: Some(fragment(&steps)),
            ..d
        })
        .unwrap();
        assert_eq!(s.cells(), 64);
        assert_eq!(s.runs(), 128);
    }

    #[test]
    fn a_cell_opened_in_the_main_view_leaves_the_map_base_alone() {
        let def = SweepDef::from_map_text("amp=0:0.03:4;vdes=0.5:0.9:3;duration=2").unwrap();
        let base = parse_link("v=1&preset=paper&kv=0.8").preset;
        let sweep = Sweep::new(&SweepDef {
            preset: Some(fragment(&map_base(&base, &def))),
            ..def.clone()
        })
        .unwrap();
        let cell = parse_link(&fragment(&sweep.preset(5))).preset;
        assert_eq!(
            fragment(&map_base(&cell, &def)),
            fragment(&map_base(&base, &def))
        );
        assert_ne!(
            fragment(&map_base(&cell, &def)),
            fragment(&map_base(&builtin("paper").unwrap(), &def))
        );
    }

    #[test]
    fn rows_fill_the_map_and_stale_rows_are_dropped() {
        let mut m = Robustness::default();
        m.set_def(SweepDef::from_map_text("amp=0,0.01;duration=1;metric=peak_fy").unwrap())
            .unwrap();
        let p = builtin("paper").unwrap();
        m.tick(0.0, &p);
        let Some(PoolRequest::Start {
            generation,
            spec,
            runs,
        }) = m.take_request()
        else {
            panic!("no start request");
        };
        assert_eq!(runs, 2);
        let def: SweepDef = serde_json::from_str(&spec).unwrap();
        let s = Sweep::new(&def).unwrap();
        let rows: Vec<String> = (0..2)
            .map(|r| serde_json::to_string(&s.run(r)).unwrap())
            .collect();
        m.add_row(generation + 1, &rows[0], 0.1);
        assert_eq!(m.results(), "", "a row of another map is dropped");
        m.add_row(generation, &rows[1], 0.1);
        m.add_row(generation, &rows[0], 0.2);
        assert!(!m.running());
        assert_eq!(m.results(), format!("{}\n{}\n", rows[0], rows[1]));
        let st: serde_json::Value = serde_json::from_str(&m.state_json()).unwrap();
        assert_eq!(st["done"], 2);
        assert_eq!(st["metric"], "peak_fy");
        assert!(st["cells"][1]["metrics"]["peak_fy"].as_f64().unwrap() > 1000.0);
        assert_eq!(
            m.link_part().unwrap(),
            "amp=0,0.01;duration=1;metric=peak_fy"
        );
        // An edit restarts the map after the debounce …
        let mut edited = p.clone();
        edited.control.k_v = 0.9;
        m.tick(1.0, &edited);
        m.tick(1.0 + DEBOUNCE_S / 2.0, &edited);
        assert!(m.take_request().is_none());
        m.tick(1.0 + DEBOUNCE_S + 0.01, &edited);
        assert!(matches!(m.take_request(), Some(PoolRequest::Start { .. })));
        assert!(m.running());
        // … and an edit while a map runs drops its work at once.
        edited.control.k_v = 1.0;
        m.tick(2.0, &edited);
        assert!(matches!(m.take_request(), Some(PoolRequest::Stop { .. })));
        assert!(!m.running());
    }
}
