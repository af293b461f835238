//! Robustness sweeps: one walk for every point of a grid of parameters (and every seed of a
//! random terrain), each an ordinary preset with its own share link, and per grid cell the
//! aggregate over its seeds.
//!
//! # Definition
//! A sweep is a base preset (a built-in or any share link), one to [`MAX_AXES`] axes over
//! registry keys, optional seeds, a duration and a success tolerance ([`SweepDef`]).
//!
//! - An axis is `KEY=LO:HI:N` (N values from LO to HI, both included; spacing `lin`, or `log`
//!   for keys whose registry scale is [`Scale::Log`](crate::preset::Scale) — gains, contact
//!   constants — when both ends are positive; `:lin`/`:log` overrides) or `KEY=V1,V2,…` (a list;
//!   names for choice parameters). Whole-number keys round a range's values. Every value must be
//!   in the key's registry range; a value that breaks a constraint *between* parameters (an
//!   axis of `fmin` above the base's `fmax`) is not an input error: that run is recorded as
//!   invalid, with the constraint's message. A range's inner values are rounded to 12
//!   significant digits, so its links read `vdes=0.6`, not `vdes=0.6000000000000001`.
//! - Seeds (`N` = seeds 1..N, or a list) apply to runs whose terrain is random steps
//!   (`terrain=steps`, key `seed`); the seed replaces the base's. On every other terrain the
//!   seed changes nothing, so such a cell has exactly one run (its `seed` is null). Without
//!   seeds, every cell has one run with the base's seed.
//! - Ties (`kt=kn`) make a parameter follow another in every run, so an axis over the ground's
//!   normal stiffness can carry the tangential one with it. The tied key must not be an axis,
//!   both keys must be numbers in the same unit, and every value the tied key takes must be in
//!   its range (checked when the sweep is built). A run's link writes the tied value, so it
//!   replays without the sweep.
//! - The duration is the one given, else the base link's `until`, else 20 s. Every run's link
//!   carries it as `until`, so `biped run --preset LINK` (and the browser) replays the run and
//!   stops where the sweep did, with the same trace hash.
//!
//! # Order
//! Cells are numbered in row-major order over the axes as given: the *last* axis varies
//! fastest (cell index `c = Σ_k i_k · Π_{j>k} n_j`). Runs are numbered cell by cell, and within
//! a cell seed by seed in the order given. This order is the order of `results.jsonl`, whatever
//! the number of threads or shards.
//!
//! # Success
//! A run succeeds when it is valid, walked the whole duration without falling, and its mean
//! MSM hip speed (from the sixth MSM on, as `biped run` reports it) is within ±tolerance
//! (default 0.05 m/s) of its own desired speed `vdes`. A cell's success rate is its successes
//! over its valid runs.
//!
//! # Sharding
//! Shard `i` of `N` holds the runs whose index `r` has `r mod N = i` (neighbouring cells, which
//! cost about the same, go to different shards). Every shard of one sweep has the same
//! [`Sweep::fingerprint`], a hash of the expanded definition, so a merge can refuse shards of
//! another sweep.
//!
//! No I/O, no threads, no clocks: a run is a pure function of the definition and its index,
//! bit for bit the same on every platform.

mod cells;
mod spec;

pub use cells::{ramp, CellStats, Cells, Metric, FALL_KINDS, METRICS};
pub use spec::{
    AxisDef, AxisValue, SeedsDef, SweepDef, TieDef, DEFAULT_TOLERANCE, MAX_AXES, MAX_AXIS_VALUES,
    MAX_RUNS, MAX_SEEDS,
};

use crate::batch;
use crate::error::Error;
use crate::metrics::Summary;
use crate::preset::{fragment, param, Kind, Param, Preset, Scale};
use crate::run;
use crate::terrain::TerrainKind;
use crate::walk::Walker;
use serde::{Deserialize, Serialize};
use spec::short;

/// Version of the sweep definition's hash and of the row format; bumped when either changes
/// meaning, so shards of an older build are refused rather than mixed.
pub const SWEEP_FORMAT: u32 = 1;

/// Keys a sweep may not vary: `until` is the sweep's own duration.
const NOT_AN_AXIS: &[&str] = &["until"];

fn sweep_err(part: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Sweep {
        part: part.into(),
        message: message.into(),
    }
}

/// One axis, expanded: a registry parameter and its values in order.
#[derive(Clone, Debug)]
pub struct Axis {
    /// The parameter.
    pub param: &'static Param,
    /// Its values (registry units; choices as their index).
    pub values: Vec<f64>,
    /// The spacing of a range (`None` for a list).
    pub scale: Option<Scale>,
}

impl Axis {
    fn new(def: &AxisDef) -> Result<Self, Error> {
        let part = format!("axis {}", short(&def.key));
        let p = param(def.key.trim()).ok_or_else(|| Error::UnknownKey {
            key: short(&def.key),
            allowed: crate::preset::PARAMS
                .iter()
                .map(|p| p.key)
                .filter(|k| !NOT_AN_AXIS.contains(k))
                .collect::<Vec<_>>()
                .join(", "),
        })?;
        if NOT_AN_AXIS.contains(&p.key) {
            return Err(sweep_err(
                part,
                "the stop time is the sweep's duration (use --duration), not an axis",
            ));
        }
        let (values, scale) = match (&def.values, def.lo, def.hi, def.n) {
            (Some(list), None, None, None) => {
                if list.is_empty() {
                    return Err(sweep_err(part, "empty list of values"));
                }
                let v = list
                    .iter()
                    .map(|v| match v {
                        AxisValue::Num(x) => p.check(*x).map(|_| *x),
                        AxisValue::Text(t) => p.parse(t),
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                (v, None)
            }
            (None, Some(lo), Some(hi), Some(n)) => {
                if matches!(p.kind, Kind::Choice(_) | Kind::Bool) {
                    return Err(sweep_err(
                        part,
                        format!(
                            "{} is a choice: list its values (e.g. {}=…,…)",
                            p.key, p.key
                        ),
                    ));
                }
                let scale = match def.scale.as_deref().map(str::trim) {
                    None | Some("") => {
                        if p.scale == Scale::Log && lo > 0.0 && hi > 0.0 {
                            Scale::Log
                        } else {
                            Scale::Linear
                        }
                    }
                    Some("lin") | Some("linear") => Scale::Linear,
                    Some("log") => Scale::Log,
                    Some(other) => {
                        return Err(sweep_err(
                            part,
                            format!("unknown spacing '{}' (allowed: lin, log)", short(other)),
                        ))
                    }
                };
                (linspace(&part, p, lo, hi, n, scale)?, Some(scale))
            }
            _ => {
                return Err(sweep_err(
                    part,
                    "give either lo, hi and n, or a list of values",
                ))
            }
        };
        if values.len() > MAX_AXIS_VALUES {
            return Err(sweep_err(
                part,
                format!("{} values, more than {MAX_AXIS_VALUES}", values.len()),
            ));
        }
        for (i, a) in values.iter().enumerate() {
            if values[..i].iter().any(|b| b.to_bits() == a.to_bits()) {
                return Err(sweep_err(
                    part,
                    format!("the value {} appears twice", p.format(*a)),
                ));
            }
        }
        Ok(Self {
            param: p,
            values,
            scale,
        })
    }

    /// The value at position `i`, as a row writes it: a number, or the name of a choice.
    pub fn value(&self, i: usize) -> AxisValue {
        let v = self.values[i];
        match self.param.kind {
            Kind::Choice(_) | Kind::Bool => AxisValue::Text(self.param.format(v)),
            _ => AxisValue::Num(v),
        }
    }

    /// The value at position `i` as text (axis labels, `cells.csv`).
    pub fn label(&self, i: usize) -> String {
        self.param.format(self.values[i])
    }
}

/// `n` values from `lo` to `hi`, both ends exact; each checked against the key's range.
fn linspace(
    part: &str,
    p: &Param,
    lo: f64,
    hi: f64,
    n: u64,
    scale: Scale,
) -> Result<Vec<f64>, Error> {
    if n == 0 {
        return Err(sweep_err(part, "N = 0: an axis needs at least one value"));
    }
    if n as usize > MAX_AXIS_VALUES {
        return Err(sweep_err(
            part,
            format!("N = {n}, more than {MAX_AXIS_VALUES}"),
        ));
    }
    if hi < lo {
        return Err(sweep_err(
            part,
            format!(
                "empty range: LO {} is above HI {}",
                p.format(lo),
                p.format(hi)
            ),
        ));
    }
    if n == 1 && hi != lo {
        return Err(sweep_err(
            part,
            "N = 1 with LO ≠ HI: give N ≥ 2, or a single value (KEY=V)",
        ));
    }
    if n > 1 && hi == lo {
        return Err(sweep_err(
            part,
            format!("empty range: LO = HI = {} with N = {n}", p.format(lo)),
        ));
    }
    if scale == Scale::Log && lo <= 0.0 {
        return Err(sweep_err(
            part,
            "log spacing needs LO > 0 (use :lin, or a positive LO)",
        ));
    }
    p.check(lo)?;
    p.check(hi)?;
    let last = (n - 1) as f64;
    let mut out = Vec::with_capacity(n as usize);
    for i in 0..n {
        let f = i as f64 / last.max(1.0);
        let v = if i == 0 {
            lo
        } else if i == n - 1 {
            hi
        } else {
            match scale {
                Scale::Linear => lo + (hi - lo) * f,
                // lo·(hi/lo)^f: decades land on round numbers (1e3..1e5 gives 1e4 exactly).
                Scale::Log => lo * libm::pow(hi / lo, f),
            }
        };
        let v = match p.kind {
            Kind::Real if i > 0 && i < n - 1 => decimal(v),
            Kind::Real => v,
            _ => libm::round(v),
        };
        p.check(v)?;
        out.push(v);
    }
    Ok(out)
}

/// Significant digits kept of a range's inner values.
const AXIS_DIGITS: usize = 12;

/// `v` rounded to [`AXIS_DIGITS`] significant digits (through Rust's exact, platform-independent
/// decimal formatting and parsing), so a range's values read as typed: 0.6, not
/// 0.6000000000000001.
fn decimal(v: f64) -> f64 {
    format!("{:.*e}", AXIS_DIGITS - 1, v).parse().unwrap_or(v)
}

/// One run of the expansion: its cell and seed.
#[derive(Clone, Copy, Debug, PartialEq)]
struct RunSlot {
    cell: usize,
    seed: Option<u64>,
}

/// A sweep, checked and expanded.
#[derive(Clone, Debug)]
pub struct Sweep {
    base: Preset,
    axes: Vec<Axis>,
    seeds: Option<Vec<u64>>,
    duration: f64,
    tolerance: f64,
    ties: Vec<(&'static Param, &'static Param)>,
    def: SweepDef,
    slots: Vec<RunSlot>,
    /// First run of each cell, and one past the last run at the end (cells' runs are
    /// contiguous).
    cell_start: Vec<usize>,
    fingerprint: u64,
}

impl Sweep {
    /// Checks a definition and expands it. Errors name the axis or option at fault; constraint
    /// failures of single runs are not errors (those runs are recorded as invalid).
    pub fn new(def: &SweepDef) -> Result<Self, Error> {
        let mut base = run::resolve(def.preset.as_deref().unwrap_or("paper"))?;
        let duration = run::duration(&base, def.duration)?;
        base.until = None;
        if def.axes.is_empty() {
            return Err(sweep_err("axes", "a sweep needs at least one axis"));
        }
        if def.axes.len() > MAX_AXES {
            return Err(sweep_err(
                "axes",
                format!("{} axes, more than {MAX_AXES}", def.axes.len()),
            ));
        }
        let axes = def
            .axes
            .iter()
            .map(Axis::new)
            .collect::<Result<Vec<_>, _>>()?;
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.param.key == a.param.key) {
                return Err(sweep_err(format!("axis {}", a.param.key), "given twice"));
            }
        }
        let seeds = match &def.seeds {
            None => None,
            Some(SeedsDef::Count(0)) => {
                return Err(sweep_err("seeds", "N = 0: give at least one seed"))
            }
            Some(SeedsDef::Count(n)) if *n as usize > MAX_SEEDS => {
                return Err(sweep_err(
                    "seeds",
                    format!("{n} seeds, more than {MAX_SEEDS}"),
                ))
            }
            Some(SeedsDef::Count(n)) => Some((1..=*n).collect::<Vec<u64>>()),
            Some(SeedsDef::List(v)) => {
                if v.is_empty() {
                    return Err(sweep_err("seeds", "empty list of seeds"));
                }
                if v.len() > MAX_SEEDS {
                    return Err(sweep_err(
                        "seeds",
                        format!("{} seeds, more than {MAX_SEEDS}", v.len()),
                    ));
                }
                let seed = param("seed").expect("the registry has seed");
                for (i, s) in v.iter().enumerate() {
                    seed.check(*s as f64)?;
                    if v[..i].contains(s) {
                        return Err(sweep_err("seeds", format!("seed {s} appears twice")));
                    }
                }
                Some(v.clone())
            }
        };
        if seeds.is_some() && axes.iter().any(|a| a.param.key == "seed") {
            return Err(sweep_err(
                "seeds",
                "the seed is already an axis: give seeds or a seed axis, not both",
            ));
        }
        let ties = Self::ties(&def.ties, &axes, &base)?;
        let tolerance = def.tolerance.unwrap_or(DEFAULT_TOLERANCE);
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(sweep_err(
                "tolerance",
                format!("{tolerance} is not a speed ≥ 0 m/s"),
            ));
        }
        let n_cells = axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
            .filter(|n| *n <= MAX_RUNS)
            .ok_or_else(|| sweep_err("axes", format!("more than {MAX_RUNS} cells")))?;
        let canonical_def = SweepDef {
            preset: Some(fragment(&base)),
            duration: Some(duration),
            tolerance: Some(tolerance),
            metric: None,
            ..def.clone()
        };
        let mut sweep = Self {
            def: canonical_def,
            base,
            axes,
            seeds,
            duration,
            tolerance,
            ties,
            slots: Vec::new(),
            cell_start: Vec::with_capacity(n_cells + 1),
            fingerprint: 0,
        };
        for cell in 0..n_cells {
            sweep.cell_start.push(sweep.slots.len());
            let seeded = sweep.cell_preset(cell).terrain.kind == TerrainKind::Steps;
            match (&sweep.seeds, seeded) {
                (Some(seeds), true) => {
                    for s in seeds {
                        sweep.slots.push(RunSlot {
                            cell,
                            seed: Some(*s),
                        });
                    }
                }
                _ => sweep.slots.push(RunSlot { cell, seed: None }),
            }
            if sweep.slots.len() > MAX_RUNS {
                return Err(sweep_err("axes", format!("more than {MAX_RUNS} runs")));
            }
        }
        sweep.cell_start.push(sweep.slots.len());
        sweep.fingerprint = fnv1a(sweep.canonical().as_bytes());
        Ok(sweep)
    }

    /// The expanded definition as one line of text: what the fingerprint hashes. Two
    /// definitions that expand to the same runs (a default spacing written out, a seed count
    /// written as a list) have the same canonical text.
    pub fn canonical(&self) -> String {
        let axes: Vec<String> = self
            .axes
            .iter()
            .map(|a| {
                let v: Vec<String> = a.values.iter().map(|v| format!("{v:?}")).collect();
                format!("{}={}", a.param.key, v.join(","))
            })
            .collect();
        let seeds = match &self.seeds {
            Some(s) => s
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(","),
            None => "base".into(),
        };
        let mut text = format!(
            "biped-sweep-{SWEEP_FORMAT}|{}|{}|seeds={seeds}|duration={:?}|tolerance={:?}",
            fragment(&self.base),
            axes.join("|"),
            self.duration,
            self.tolerance
        );
        // Written only when there are ties, so sweeps without them keep their fingerprints.
        if !self.ties.is_empty() {
            let t: Vec<String> = self
                .ties
                .iter()
                .map(|(k, o)| format!("{}={}", k.key, o.key))
                .collect();
            text.push_str(&format!("|ties={}", t.join(",")));
        }
        text
    }

    /// Checks the ties against the axes and the base (see the module docs).
    fn ties(
        defs: &[TieDef],
        axes: &[Axis],
        base: &Preset,
    ) -> Result<Vec<(&'static Param, &'static Param)>, Error> {
        let mut out: Vec<(&'static Param, &'static Param)> = Vec::new();
        for t in defs {
            let part = format!("tie {}", short(&t.to_text()));
            let look = |k: &str| {
                param(k.trim())
                    .filter(|p| !NOT_AN_AXIS.contains(&p.key))
                    .ok_or_else(|| sweep_err(&part, format!("unknown key '{}'", short(k))))
            };
            let (key, to) = (look(&t.key)?, look(&t.to)?);
            if key.key == to.key {
                return Err(sweep_err(&part, "a key cannot follow itself"));
            }
            let numeric = |p: &Param| matches!(p.kind, Kind::Real | Kind::Int);
            if !numeric(key) || !numeric(to) || key.unit != to.unit {
                return Err(sweep_err(
                    &part,
                    format!(
                        "{} ({}) cannot follow {} ({}): ties join numbers in the same unit",
                        key.key, key.unit, to.key, to.unit
                    ),
                ));
            }
            if axes.iter().any(|a| a.param.key == key.key) {
                return Err(sweep_err(
                    &part,
                    format!("{} is an axis: it cannot also follow {}", key.key, to.key),
                ));
            }
            if out.iter().any(|(k, _)| k.key == key.key) {
                return Err(sweep_err(&part, format!("{} is tied twice", key.key)));
            }
            if out.iter().any(|(k, _)| k.key == to.key) {
                return Err(sweep_err(
                    &part,
                    format!("{} follows another key itself: tie to the axis", to.key),
                ));
            }
            let values: Vec<f64> = match axes.iter().find(|a| a.param.key == to.key) {
                Some(a) => a.values.clone(),
                None => vec![base.get(to)],
            };
            for v in values {
                key.check(v).map_err(|e| sweep_err(&part, e.to_string()))?;
            }
            out.push((key, to));
        }
        Ok(out)
    }

    /// The definition it was built from, made self-contained: the base as its link fragment,
    /// the duration and tolerance written out, no metric. [`Sweep::new`] of it gives this sweep
    /// again (a merge rebuilds the sweep from the copy in `sweep.json`).
    pub fn definition(&self) -> &SweepDef {
        &self.def
    }

    /// Hash of [`Sweep::canonical`] (FNV-1a, 64 bit), as 16 hex digits in files.
    pub fn fingerprint(&self) -> String {
        format!("{:016x}", self.fingerprint)
    }

    /// The axes.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// Number of runs.
    pub fn runs(&self) -> usize {
        self.slots.len()
    }

    /// Number of cells (the product of the axes' lengths).
    pub fn cells(&self) -> usize {
        self.cell_start.len() - 1
    }

    /// Duration of every run, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Success tolerance on the mean MSM speed, m/s.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The seeds given (None: the base's seed).
    pub fn seeds(&self) -> Option<&[u64]> {
        self.seeds.as_deref()
    }

    /// The base preset (without a stop time).
    pub fn base(&self) -> &Preset {
        &self.base
    }

    /// The runs of cell `c` (a range of run indices).
    pub fn cell_runs(&self, c: usize) -> std::ops::Range<usize> {
        self.cell_start[c]..self.cell_start[c + 1]
    }

    /// The cell a run belongs to.
    pub fn cell_of(&self, run: usize) -> usize {
        self.slots[run].cell
    }

    /// Position of cell `c` on each axis.
    pub fn cell_index(&self, c: usize) -> Vec<usize> {
        let mut idx = vec![0; self.axes.len()];
        let mut rest = c;
        for (k, a) in self.axes.iter().enumerate().rev() {
            idx[k] = rest % a.values.len();
            rest /= a.values.len();
        }
        idx
    }

    /// The cell at these axis positions.
    pub fn cell_at(&self, index: &[usize]) -> usize {
        self.axes
            .iter()
            .zip(index)
            .fold(0, |c, (a, i)| c * a.values.len() + i)
    }

    /// The base with cell `c`'s axis values (not validated).
    fn cell_preset(&self, c: usize) -> Preset {
        let mut p = self.base.clone();
        for (a, i) in self.axes.iter().zip(self.cell_index(c)) {
            // Values were range-checked when the axis was built.
            let _ = p.assign(a.param, a.values[i]);
        }
        for (key, to) in &self.ties {
            // Checked against the key's range when the sweep was built.
            let v = p.get(to);
            let _ = p.assign(key, v);
        }
        p
    }

    /// The preset of run `r`, with the sweep's duration as its stop time (not validated).
    pub fn preset(&self, r: usize) -> Preset {
        let slot = self.slots[r];
        let mut p = self.cell_preset(slot.cell);
        if let Some(s) = slot.seed {
            p.terrain.seed = s;
        }
        p.until = Some(self.duration);
        p
    }

    /// The runs of shard `index` of `count` (see the module docs), or an error for an index
    /// out of range.
    pub fn shard(&self, index: usize, count: usize) -> Result<Vec<usize>, Error> {
        if count == 0 {
            return Err(sweep_err("shard", "the shard count must be at least 1"));
        }
        if index >= count {
            return Err(sweep_err(
                "shard",
                format!(
                    "index {index} is out of range 0..{} (shards are numbered from 0)",
                    count - 1
                ),
            ));
        }
        Ok((index..self.runs()).step_by(count).collect())
    }

    /// Walks run `r` and returns its row (a constraint failure gives an invalid row).
    pub fn run(&self, r: usize) -> RunRow {
        let p = self.preset(r);
        let result = p
            .validate()
            .and_then(|_| run::walk(&p, self.duration, |_| {}));
        self.row(r, &p, result)
    }

    /// The rows of `runs`, in that order: what [`Sweep::run`] gives for each, the walks taken
    /// together in batches ([`crate::batch`]).
    pub fn run_many(&self, runs: &[usize]) -> Vec<RunRow> {
        let mut rows: Vec<Option<RunRow>> = runs.iter().map(|_| None).collect();
        let mut next = runs.iter().copied().enumerate();
        self.run_stream(|| next.next(), |i, row| rows[i] = Some(row));
        rows.into_iter()
            .map(|r| r.expect("every run comes back from the batch"))
            .collect()
    }

    /// [`Sweep::run_many`] as a stream: `next()` gives `(id, run index)` until there are no
    /// more (a thread's share of a queue it pulls from), `row(id, row)` receives each row as
    /// its walk ends (not in order). The walks are taken together in batches; each row is what
    /// [`Sweep::run`] gives.
    pub fn run_stream(
        &self,
        mut next: impl FnMut() -> Option<(usize, usize)>,
        mut row: impl FnMut(usize, RunRow),
    ) {
        // (id, run) of the walks under way: the stream hands back ids only.
        let walking = std::cell::RefCell::new(Vec::new());
        let mut refused = Vec::new();
        batch::walk_stream(
            || loop {
                let (id, r) = next()?;
                let p = self.preset(r);
                match p.validate() {
                    Ok(()) => {
                        walking.borrow_mut().push((id, r));
                        return Some((id, p, self.duration));
                    }
                    Err(e) => refused.push((id, self.row(r, &p, Err(e)))),
                }
            },
            |_, _| {},
            |id, result| {
                let mut w = walking.borrow_mut();
                let k = w.iter().position(|j| j.0 == id).expect("a walk under way");
                let (_, r) = w.swap_remove(k);
                drop(w);
                row(id, self.row(r, &self.preset(r), result));
            },
        );
        for (id, rw) in refused {
            row(id, rw);
        }
    }

    /// The row of run `r` of preset `p` from its walk (or why it could not be walked).
    fn row(&self, r: usize, p: &Preset, result: Result<Walker, Error>) -> RunRow {
        let slot = self.slots[r];
        let (outcome, summary) = match result {
            Ok(w) => {
                let s = w.summary();
                (Outcome::of(&s, p.control.v_des, self.tolerance), Some(s))
            }
            Err(e) => (
                Outcome {
                    valid: false,
                    error: Some(e.to_string()),
                    success: false,
                    v_des_mps: p.control.v_des,
                    msm_error_mps: None,
                    fall_kind: None,
                },
                None,
            ),
        };
        let index = self.cell_index(slot.cell);
        RunRow {
            run: r,
            cell: slot.cell,
            axes: AxisPoint(
                self.axes
                    .iter()
                    .zip(&index)
                    .map(|(a, i)| (a.param.key.to_string(), a.value(*i)))
                    .collect(),
            ),
            cell_index: index,
            seed: slot.seed,
            link: fragment(p),
            duration_s: self.duration,
            outcome,
            summary,
        }
    }

    /// What `sweep.json` records: the expanded definition and the fingerprint.
    pub fn info(&self) -> SweepInfo {
        SweepInfo {
            format: SWEEP_FORMAT,
            fingerprint: self.fingerprint(),
            definition: self.def.clone(),
            preset: fragment(&self.base),
            axes: self
                .axes
                .iter()
                .map(|a| AxisInfo {
                    key: a.param.key,
                    unit: a.param.unit,
                    scale: a.scale.map(|s| match s {
                        Scale::Linear => "lin",
                        Scale::Log => "log",
                    }),
                    values: (0..a.values.len()).map(|i| a.value(i)).collect(),
                })
                .collect(),
            seeds: self.seeds.clone(),
            duration_s: self.duration,
            tolerance_mps: self.tolerance,
            runs: self.runs(),
            cells: self.cells(),
        }
    }
}

/// FNV-1a, 64 bit.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The expanded definition, as `sweep.json` writes it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepInfo {
    /// [`SWEEP_FORMAT`].
    pub format: u32,
    /// [`Sweep::fingerprint`].
    pub fingerprint: String,
    /// [`Sweep::definition`].
    pub definition: SweepDef,
    /// The base preset's link fragment (without a stop time).
    pub preset: String,
    /// The axes with their values.
    pub axes: Vec<AxisInfo>,
    /// The seeds (null: the base's).
    pub seeds: Option<Vec<u64>>,
    /// Duration of every run, s.
    pub duration_s: f64,
    /// Success tolerance, m/s.
    pub tolerance_mps: f64,
    /// Number of runs.
    pub runs: usize,
    /// Number of cells.
    pub cells: usize,
}

/// One axis in [`SweepInfo`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AxisInfo {
    /// Registry key.
    pub key: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// `lin`/`log` for a range, null for a list.
    pub scale: Option<&'static str>,
    /// The values.
    pub values: Vec<AxisValue>,
}

/// What a run came to, besides its summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The run's preset passed every constraint between parameters.
    pub valid: bool,
    /// Why not, if it did not.
    pub error: Option<String>,
    /// See the module docs.
    pub success: bool,
    /// The run's desired MSM speed, m/s.
    pub v_des_mps: f64,
    /// Mean settled MSM speed minus `v_des_mps`, m/s (null without a settled MSM).
    pub msm_error_mps: Option<f64>,
    /// The kind of fall ([`FALL_KINDS`]), if it fell.
    pub fall_kind: Option<String>,
}

impl Outcome {
    fn of(s: &Summary, v_des: f64, tolerance: f64) -> Self {
        let err = s.msm_speed_mean_mps.map(|m| m - v_des);
        Self {
            valid: true,
            error: None,
            success: !s.fell && err.is_some_and(|e| e.abs() <= tolerance),
            v_des_mps: v_des,
            msm_error_mps: err,
            fall_kind: s.fall_reason.as_deref().map(|r| fall_kind(r).to_string()),
        }
    }
}

/// The kind of a fall, from the walk's reason (see `walk.rs`'s fall criteria).
pub fn fall_kind(reason: &str) -> &'static str {
    if reason.starts_with("hip too low") {
        "hip_low"
    } else if reason.starts_with("torso beyond") {
        "torso"
    } else if reason.starts_with("stopped walking") {
        "stopped"
    } else if reason.contains("touched the ground") {
        "ground_contact"
    } else if reason.starts_with("numerical divergence") {
        "diverged"
    } else {
        "other"
    }
}

/// The axis values of a run, in axis order (a JSON object whose keys keep that order).
#[derive(Clone, Debug, PartialEq)]
pub struct AxisPoint(pub Vec<(String, AxisValue)>);

impl Serialize for AxisPoint {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for AxisPoint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = AxisPoint;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object of axis values")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut a: A,
            ) -> Result<AxisPoint, A::Error> {
                let mut v = Vec::new();
                while let Some(e) = a.next_entry::<String, AxisValue>()? {
                    v.push(e);
                }
                Ok(AxisPoint(v))
            }
        }
        d.deserialize_map(V)
    }
}

/// One line of `results.jsonl`: which run, where in the grid, its link, what it came to, and
/// (for a valid run) every field of `biped run`'s summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// Run index (see the module docs for the order).
    pub run: usize,
    /// Cell index.
    pub cell: usize,
    /// Position of the cell on each axis.
    pub cell_index: Vec<usize>,
    /// The axis values.
    pub axes: AxisPoint,
    /// The terrain seed the sweep set (null where it set none).
    pub seed: Option<u64>,
    /// The run's share-link fragment, with the duration as its stop time.
    pub link: String,
    /// Duration of the run, s.
    pub duration_s: f64,
    /// What it came to.
    #[serde(flatten)]
    pub outcome: Outcome,
    /// `biped run`'s summary (absent for an invalid run).
    #[serde(flatten)]
    pub summary: Option<Summary>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::ContactParams;

    fn def(axes: &[&str]) -> SweepDef {
        SweepDef {
            axes: axes.iter().map(|a| AxisDef::parse(a).unwrap()).collect(),
            duration: Some(1.0),
            ..SweepDef::default()
        }
    }

    #[test]
    fn a_tied_key_follows_its_axis_and_old_fingerprints_stay() {
        let plain = Sweep::new(&def(&["kn=1e5:1e7:3", "dn=1e3:1e5:3"])).unwrap();
        let mut d = def(&["kn=1e5:1e7:3", "dn=1e3:1e5:3"]);
        d.ties = vec![
            TieDef::parse("kt=kn").unwrap(),
            TieDef::parse("dtan=dn").unwrap(),
        ];
        let tied = Sweep::new(&d).unwrap();
        assert!(!plain.canonical().contains("ties"));
        assert_ne!(plain.fingerprint(), tied.fingerprint());
        for r in 0..tied.runs() {
            let p = tied.preset(r);
            assert_eq!(p.contact.kt, p.contact.kn);
            assert_eq!(p.contact.dt, p.contact.dn);
            assert_eq!(plain.preset(r).contact.kt, ContactParams::default().kt);
        }
        assert_eq!(tied.preset(4).contact.kt, 1e6);
        let bad = |t: &str, axes: &[&str]| {
            let mut d = def(axes);
            d.ties = vec![TieDef::parse(t).unwrap()];
            Sweep::new(&d).unwrap_err().to_string()
        };
        assert!(bad("kt=kt", &["kn=1e5:1e7:3"]).contains("itself"));
        assert!(bad("kt=vdes", &["kn=1e5:1e7:3"]).contains("same unit"));
        assert!(bad("kn=kt", &["kn=1e5:1e7:3"]).contains("is an axis"));
        assert!(bad("kt=nope", &["kn=1e5:1e7:3"]).contains("unknown key"));
        assert!(bad("dtan=kn", &["kn=1e5:1e7:3"]).contains("same unit"));
        // A value of the followed axis outside the tied key's range is refused up front.
        assert!(bad("ydes=h1", &["h1=0.1:0.3:2"]).contains("ydes"));
    }

    #[test]
    fn expansion_order_is_row_major_last_axis_fastest() {
        let s = Sweep::new(&def(&["amp=0:0.02:3", "vdes=0.5,0.7"])).unwrap();
        assert_eq!(s.cells(), 6);
        assert_eq!(s.runs(), 6);
        assert_eq!(s.cell_index(0), vec![0, 0]);
        assert_eq!(s.cell_index(1), vec![0, 1]);
        assert_eq!(s.cell_index(2), vec![1, 0]);
        assert_eq!(s.cell_index(5), vec![2, 1]);
        for c in 0..6 {
            assert_eq!(s.cell_at(&s.cell_index(c)), c);
        }
        let p = s.preset(3);
        assert_eq!(p.terrain.amplitude, 0.01);
        assert_eq!(p.control.v_des, 0.7);
        assert_eq!(p.until, Some(1.0));
        assert_eq!(s.axes()[0].values, vec![0.0, 0.01, 0.02]);
        let v = Sweep::new(&def(&["vdes=0.4:1.1:8", "amp=0:0.025:6"])).unwrap();
        assert_eq!(
            v.axes()[0].values,
            vec![0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1]
        );
        assert_eq!(
            v.axes()[1].values,
            vec![0.0, 0.005, 0.01, 0.015, 0.02, 0.025]
        );
    }

    #[test]
    fn log_axes_default_for_gains_and_end_exactly() {
        let s = Sweep::new(&def(&["kp=1000:100000:3"])).unwrap();
        let v = &s.axes()[0].values;
        assert_eq!(v[0], 1000.0);
        assert_eq!(v[2], 100000.0);
        assert_eq!(v[1], 10000.0);
        let lin = Sweep::new(&def(&["kp=1000:100000:3:lin"])).unwrap();
        assert_eq!(lin.axes()[0].values[1], 50500.0);
        // A gain range from 0 cannot be logarithmic: linear by default, an error if asked.
        assert!(Sweep::new(&def(&["kp=0:1000:3"])).is_ok());
        assert!(Sweep::new(&def(&["kp=0:1000:3:log"])).is_err());
    }

    #[test]
    fn seeds_multiply_only_seeded_terrain() {
        let mut d = def(&["terrain=flat,steps", "vdes=0.6,0.8"]);
        d.seeds = Some(SeedsDef::Count(3));
        let s = Sweep::new(&d).unwrap();
        assert_eq!(s.cells(), 4);
        // flat: one run per cell; steps: three.
        assert_eq!(s.runs(), 1 + 1 + 3 + 3);
        assert_eq!(s.cell_runs(2), 2..5);
        assert_eq!(s.preset(3).terrain.seed, 2);
        assert_eq!(s.cell_of(7), 3);
    }

    #[test]
    fn bad_definitions_are_refused_with_the_part_named() {
        for (axes, seeds, needle) in [
            (vec!["zz=0:1:3"], None, "unknown key 'zz'"),
            (vec!["amp=0.02:0.01:3"], None, "empty range"),
            (vec!["amp=0:0.02:0"], None, "N = 0"),
            (vec!["amp=0:5:3"], None, "out of range"),
            (vec!["amp=0:0.02:3", "amp=0,0.01"], None, "given twice"),
            (vec!["terrain=flat,moon"], None, "unknown value 'moon'"),
            (vec!["terrain=0:3:4"], None, "is a choice"),
            (vec!["until=1:2:2"], None, "stop time"),
            (vec!["amp=0:0.02:3"], Some(SeedsDef::Count(0)), "N = 0"),
            (
                vec!["seed=1,2"],
                Some(SeedsDef::Count(2)),
                "already an axis",
            ),
        ] {
            let mut d = def(&axes);
            d.seeds = seeds;
            let e = Sweep::new(&d).unwrap_err().to_string();
            assert!(e.contains(needle), "{axes:?}: '{needle}' not in '{e}'");
            assert!(!e.contains('\n'), "{e}");
        }
        assert!(Sweep::new(&SweepDef::default()).is_err());
    }

    #[test]
    fn the_definition_rebuilds_the_same_sweep() {
        let mut d = def(&["kp=1000:100000:3", "terrain=flat,steps"]);
        d.preset = Some("v=1&preset=paper&kv=0.8&until=3".into());
        d.duration = None;
        d.seeds = Some(SeedsDef::Count(2));
        let a = Sweep::new(&d).unwrap();
        assert_eq!(a.duration(), 3.0);
        let b = Sweep::new(a.definition()).unwrap();
        assert_eq!(a.info(), b.info());
        assert_eq!(a.canonical(), b.canonical());
    }

    #[test]
    fn shards_partition_the_runs() {
        let s = Sweep::new(&def(&["amp=0:0.02:3", "vdes=0.5,0.7"])).unwrap();
        let mut all: Vec<usize> = (0..3).flat_map(|i| s.shard(i, 3).unwrap()).collect();
        all.sort();
        assert_eq!(all, (0..6).collect::<Vec<_>>());
        assert_eq!(s.shard(1, 3).unwrap(), vec![1, 4]);
        assert!(s.shard(3, 3).is_err());
        assert!(s.shard(0, 0).is_err());
    }

    #[test]
    fn fingerprint_follows_the_expansion_not_the_spelling() {
        let a = Sweep::new(&def(&["kp=1000:100000:3"])).unwrap();
        let b = Sweep::new(&def(&["kp=1000:100000:3:log"])).unwrap();
        let c = Sweep::new(&def(&["kp=1000,10000,100000"])).unwrap();
        assert_eq!(a.fingerprint(), b.fingerprint());
        assert_eq!(a.axes()[0].values, c.axes()[0].values);
        assert_eq!(a.fingerprint(), c.fingerprint());
        let d = Sweep::new(&def(&["kp=1000:100000:4"])).unwrap();
        assert_ne!(a.fingerprint(), d.fingerprint());
    }

    #[test]
    fn an_axis_that_breaks_a_constraint_gives_an_invalid_row() {
        let s = Sweep::new(&def(&["fmin=100,2000"])).unwrap();
        let bad = s.run(1);
        assert!(!bad.outcome.valid);
        assert!(
            bad.outcome.error.as_deref().unwrap().contains("fmin"),
            "{bad:?}"
        );
        assert!(bad.summary.is_none());
        let ok = s.run(0);
        assert!(ok.outcome.valid, "{ok:?}");
        // A run's link replays it.
        let replay = run::summary(&ok.link, None).unwrap();
        assert_eq!(Some(replay), ok.summary);
    }

    #[test]
    fn fall_kinds_cover_the_walks_reasons() {
        assert_eq!(
            fall_kind("hip too low: 0.4 m above the ground (limit 0.5 m)"),
            "hip_low"
        );
        assert_eq!(
            fall_kind("torso beyond its bound: 0.7 rad (limit ±0.6 rad)"),
            "torso"
        );
        assert_eq!(
            fall_kind("stopped walking: no step for 3.1 s (limit 3 s)"),
            "stopped"
        );
        assert_eq!(
            fall_kind("swing knee touched the ground at x = 1 m"),
            "ground_contact"
        );
        assert_eq!(fall_kind("numerical divergence: q not finite"), "diverged");
        for k in [
            "hip_low",
            "torso",
            "stopped",
            "ground_contact",
            "diverged",
            "other",
        ] {
            assert!(FALL_KINDS.contains(&k));
        }
    }
}
