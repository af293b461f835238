//! The robustness map as a job: the walker's outcome over a grid of up to two (three)
//! parameters around the preset being tuned, its runs computed off the main thread (the page's
//! Web Workers, the desktop's threads: [`super::Slot`]) and aggregated cell by cell as rows come
//! in. Each run is one run index of the same [`Sweep`], and its row is the `results.jsonl` line
//! `biped sweep` writes, so the map, its links and "Download results" are exactly the CLI's.
//!
//! Edits to the preset restart the map after [`DEBOUNCE_S`] without further edits; the work of
//! the old map is dropped at once. The window and the heatmap are `ui::views::robustness`.

use super::Slot;
use crate::app::error::{AppError, AppResult};
use biped_core::jobs::{JobKind, JobSpec};
use biped_core::preset::{builtin, fragment, param, Preset};
use biped_core::sweep::{AxisDef, Cells, Metric, RunRow, SeedsDef, Sweep, SweepDef, METRICS};
use biped_core::terrain::TerrainKind;

/// Quiet time after the last edit before the map restarts, s.
pub const DEBOUNCE_S: f64 = 0.4;
/// Most runs the browser computes in one map (a bigger campaign is a job for `biped sweep`).
pub const MAX_RUNS: usize = 20_000;
/// Default grid: 8 × 8.
pub const DEFAULT_N: u64 = 8;
/// Default duration of a map's runs, s (shorter than the CLI's 20 s so a map is seconds away
/// while tuning; the settled-MSM statistics start at the sixth step, about 2.5 s in).
pub const DEFAULT_DURATION_S: f64 = 10.0;
/// Default seeds on random steps.
const DEFAULT_SEEDS: u64 = 2;

/// The sweep of the map shown and its cells so far.
pub struct MapJob {
    /// The sweep (its base preset included).
    pub sweep: Sweep,
    /// Per-cell aggregates of the rows in.
    pub cells: Cells,
}

/// The map's state.
pub struct Robustness {
    /// The view is shown (and computing).
    pub open: bool,
    /// The map's settings (axes, seeds, duration; its base is the app's preset).
    pub def: SweepDef,
    /// The axes follow the terrain kind until the user picks their own.
    pub auto: bool,
    /// The metric the heatmap colours.
    pub metric: &'static Metric,
    /// The third axis' value shown (a 3-axis map is drawn one slice at a time).
    pub slice: usize,
    job: Option<MapJob>,
    slot: Slot<RunRow>,
    /// The base + settings the job (or the last refused attempt) was made from.
    key: String,
    /// The key seen last frame, and since when.
    pending: (String, f64),
    start_now: bool,
    /// Problems with the settings (a refused definition).
    refused: Vec<String>,
    /// Where the cells were drawn last frame: the grid's rectangle (x, y, width, height in
    /// points) and its size in cells.
    pub drawn: Option<([f32; 4], usize, usize)>,
    /// Where the preset being tuned was marked on the map last frame (points), if on it.
    pub marker: Option<[f32; 2]>,
    /// A cell the user clicked: the app opens its link.
    pub open_request: Option<usize>,
    /// The cells table's sort: column and descending.
    pub table_sort: (usize, bool),
    /// Workers the page runs (reported by its pool), for the status line.
    pub workers: usize,
}

impl Default for Robustness {
    fn default() -> Self {
        Self {
            open: false,
            def: SweepDef::default(),
            auto: true,
            metric: &METRICS[0],
            slice: 0,
            job: None,
            slot: Slot::new(JobKind::Map),
            key: String::new(),
            pending: (String::new(), 0.0),
            start_now: false,
            refused: Vec::new(),
            drawn: None,
            marker: None,
            open_request: None,
            table_sort: (0, false),
            workers: 0,
        }
    }
}

pub fn range(key: &str, lo: f64, hi: f64) -> AxisDef {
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
    pub fn from_link(&mut self, text: &str) -> AppResult<()> {
        let def = SweepDef::from_map_text(text).map_err(|e| AppError::job(JobKind::Map, e))?;
        self.set_def(def)
    }

    /// Opens the view with the settings of `def` (its `preset` is ignored: the base is the
    /// app's preset); the next frame starts it without waiting.
    pub fn set_def(&mut self, mut def: SweepDef) -> AppResult<()> {
        def.preset = None;
        let metric = match def.metric.as_deref() {
            Some(m) => Metric::by_name(m).map_err(|e| AppError::job(JobKind::Map, e))?,
            None => self.metric,
        };
        if def.axes.is_empty() {
            return Err(AppError::job(JobKind::Map, "give at least one axis"));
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
    pub fn set_def_checked(&mut self, def: SweepDef, preset: &Preset) -> AppResult<()> {
        let base = map_base(&preset.without_events(), &def);
        Sweep::new(&SweepDef {
            preset: Some(fragment(&base)),
            metric: None,
            ..def.clone()
        })
        .map_err(|e| AppError::job(JobKind::Map, e))?;
        self.set_def(def)
    }

    /// The map shown, if any.
    pub fn job(&self) -> Option<&MapJob> {
        self.job.as_ref()
    }

    /// The job's slot (rows, notices, timing).
    pub fn slot(&self) -> &Slot<RunRow> {
        &self.slot
    }

    /// The fingerprint of the map shown, if any.
    pub fn fingerprint(&self) -> Option<String> {
        self.job.as_ref().map(|j| j.sweep.fingerprint())
    }

    /// Whether runs are still coming in.
    pub fn running(&self) -> bool {
        self.job.is_some() && self.slot.running()
    }

    /// Whether the map was stopped before it finished (by an edit, until it restarts).
    pub fn stopped(&self) -> bool {
        self.job.is_some() && self.slot.job_generation() == 0
    }

    /// Problems: a refused definition, failed workers.
    pub fn notices(&self) -> Vec<String> {
        self.refused
            .iter()
            .chain(&self.slot.notices)
            .cloned()
            .collect()
    }

    /// The settings as the share link writes them (`map=` value), when the view is open.
    pub fn link_part(&self) -> Option<String> {
        self.open.then(|| {
            let mut d = self.def.clone();
            d.metric = Some(self.metric.name.to_string());
            d.to_map_text()
        })
    }

    /// Computes the map again now (the window's Recompute).
    pub fn recompute(&mut self) {
        self.key.clear();
        self.start_now = true;
    }

    fn key_of(base: &Preset, def: &SweepDef) -> String {
        format!("{}|{}", fragment(base), def.to_map_text())
    }

    /// Once a frame: follows the preset (debounced), starts and stops the work, takes the
    /// desktop threads' rows. The map is of the run's own parameters: its events (a live change
    /// at some time, a push) are not part of it.
    pub fn tick(&mut self, now: f64, preset: &Preset) {
        let preset = &preset.without_events();
        if !self.open {
            if self.slot.running() {
                self.slot.stop();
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
            if key != self.key && self.slot.running() {
                // The running map is stale: drop its work now, restart after the debounce.
                self.slot.stop();
            }
        }
        if key != self.key && (self.start_now || now - self.pending.1 >= DEBOUNCE_S) {
            self.start_now = false;
            self.key = key;
            self.start(now, &base);
        }
        for p in self.slot.poll(now) {
            if let super::Polled::Row(i) = p {
                self.absorb(i);
            }
        }
    }

    fn start(&mut self, now: f64, base: &Preset) {
        self.refused.clear();
        let def = SweepDef {
            preset: Some(fragment(base)),
            ..self.def.clone()
        };
        let refuse = |s: &mut Self, e: AppError| {
            s.slot.clear();
            s.refused.push(e.to_string());
            s.job = None;
        };
        let sweep = match Sweep::new(&def) {
            Ok(s) => s,
            Err(e) => return refuse(self, AppError::job(JobKind::Map, e)),
        };
        if sweep.runs() > MAX_RUNS {
            let why = format!(
                "{} runs, more than the {MAX_RUNS} the browser computes (use biped sweep)",
                sweep.runs()
            );
            return refuse(self, AppError::job(JobKind::Map, why));
        }
        let runs = sweep.runs();
        self.slot.start(
            JobSpec::Map {
                sweep: sweep.definition().clone(),
            },
            runs,
            now,
        );
        self.slice = 0;
        self.job = Some(MapJob {
            cells: Cells::new(&sweep),
            sweep,
        });
    }

    /// Adds run `index`'s row, just taken by the slot, to the cells.
    fn absorb(&mut self, index: usize) {
        if let (Some(job), Some(r)) = (self.job.as_mut(), self.slot.row(index)) {
            job.cells.add(&job.sweep, r.value.clone());
        }
    }

    /// The slot's next instruction for the page's pool, once.
    pub fn take_request(&mut self) -> Option<super::Request> {
        self.slot.take_request()
    }

    /// A row from a worker for run `index` of map `generation` (rows of another map are
    /// dropped).
    pub fn add_row(&mut self, generation: u64, index: usize, line: &str, now: f64) {
        if self.slot.add_row(generation, index, line, now) {
            self.absorb(index);
        }
    }

    /// A worker failed (the message says how); the others finish the map.
    pub fn worker_failed(&mut self, generation: u64, message: &str) {
        self.slot.failed(generation, message);
    }

    /// `results.jsonl` of the map as far as it is: the rows in run order, each with its
    /// checksum, as `biped sweep` writes them.
    pub fn results(&self) -> String {
        let mut s = String::new();
        for r in self.slot.rows().iter().flatten() {
            s.push_str(&biped_core::sweep::with_checksum(&r.text));
            s.push('\n');
        }
        s
    }

    /// The link of cell `c`'s first run.
    pub fn cell_link(&self, c: usize) -> Option<String> {
        let j = self.job.as_ref()?;
        (c < j.sweep.cells()).then(|| fragment(&j.sweep.preset(j.sweep.cell_runs(c).start)))
    }

    /// Where cell `c` was drawn, in points `[x, y, width, height]` (its slice must be the one
    /// shown).
    pub fn cell_rect(&self, c: usize) -> Option<[f32; 4]> {
        let j = self.job.as_ref()?;
        let (rect, nx, ny) = self.drawn?;
        let idx = j.sweep.cell_index(c);
        if idx.len() == 3 && idx[2] != self.slice {
            return None;
        }
        let (i, k) = (idx[0], idx.get(1).copied().unwrap_or(0));
        let w = rect[2] / nx as f32;
        let h = rect[3] / ny as f32;
        Some([
            rect[0] + i as f32 * w,
            rect[1] + rect[3] - (k + 1) as f32 * h,
            w,
            h,
        ])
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
        m.slot.threads = false;
        m.set_def(SweepDef::from_map_text("amp=0,0.01;duration=1;metric=peak_fy").unwrap())
            .unwrap();
        let p = builtin("paper").unwrap();
        m.tick(0.0, &p);
        let r = m.take_request().expect("a start request");
        let (generation, runs) = (r.generation, r.runs);
        let Some(JobSpec::Map { sweep: def }) = r.spec else {
            panic!("not a map: {r:?}");
        };
        assert_eq!(runs, 2);
        let s = Sweep::new(&def).unwrap();
        let rows: Vec<String> = (0..2)
            .map(|r| serde_json::to_string(&s.run(r)).unwrap())
            .collect();
        m.add_row(generation + 1, 0, &rows[0], 0.1);
        assert_eq!(m.results(), "", "a row of another map is dropped");
        m.add_row(generation, 1, &rows[1], 0.1);
        m.add_row(generation, 0, &rows[0], 0.2);
        assert!(!m.running());
        let line = |r: &str| biped_core::sweep::with_checksum(r);
        assert_eq!(
            m.results(),
            format!("{}\n{}\n", line(&rows[0]), line(&rows[1]))
        );
        let st = serde_json::to_value(crate::app::api::MapState::of(&m)).unwrap();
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
        assert!(m.take_request().is_some_and(|r| r.spec.is_some()));
        assert!(m.running());
        // … and an edit while a map runs drops its work at once.
        edited.control.k_v = 1.0;
        m.tick(2.0, &edited);
        assert!(m.take_request().is_some_and(|r| r.spec.is_none()));
        assert!(!m.running());
    }
}
