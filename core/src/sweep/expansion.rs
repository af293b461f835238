//! A sweep's definition checked and expanded: the axes' values, the runs in their order (cell by
//! cell, seed by seed), each run's preset, the shards and the fingerprint, and what
//! `sweep.json` records of it. See the parent module for the rules.

use super::spec::{short, AxisDef, AxisValue, SeedsDef, SweepDef, TieDef};
use super::spec::{DEFAULT_TOLERANCE, MAX_AXES, MAX_AXIS_VALUES, MAX_RUNS, MAX_SEEDS};
use super::{fnv1a, sweep_err, SWEEP_FORMAT, SWEEP_SCHEMA};
use crate::error::Error;
use crate::preset::{fragment, param, Kind, Param, Preset, Scale};
use crate::run;
use crate::terrain::TerrainKind;
use serde::Serialize;

/// Keys a sweep may not vary: `until` is the sweep's own duration.
const NOT_AN_AXIS: &[&str] = &["until"];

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
pub(super) struct RunSlot {
    pub(super) cell: usize,
    pub(super) seed: Option<u64>,
}

/// A sweep, checked and expanded.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub(super) base: Preset,
    pub(super) axes: Vec<Axis>,
    pub(super) seeds: Option<Vec<u64>>,
    pub(super) duration: f64,
    pub(super) tolerance: f64,
    pub(super) ties: Vec<(&'static Param, &'static Param)>,
    pub(super) def: SweepDef,
    pub(super) slots: Vec<RunSlot>,
    /// First run of each cell, and one past the last run at the end (cells' runs are
    /// contiguous).
    pub(super) cell_start: Vec<usize>,
    pub(super) fingerprint: u64,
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
        let seeds = Self::seed_list(def.seeds.as_ref())?;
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
        sweep.expand(n_cells)?;
        sweep.fingerprint = fnv1a(sweep.canonical().as_bytes());
        Ok(sweep)
    }

    /// The seeds of a definition: a count N is seeds 1..N; each seed in the registry's range,
    /// none twice.
    fn seed_list(seeds: Option<&SeedsDef>) -> Result<Option<Vec<u64>>, Error> {
        Ok(match seeds {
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
        })
    }

    /// The runs of every cell, cell by cell, and where each cell's runs start.
    fn expand(&mut self, n_cells: usize) -> Result<(), Error> {
        for cell in 0..n_cells {
            self.cell_start.push(self.slots.len());
            let seeded = self.cell_preset(cell).terrain.kind == TerrainKind::Steps;
            match (&self.seeds, seeded) {
                (Some(seeds), true) => {
                    for s in seeds {
                        self.slots.push(RunSlot {
                            cell,
                            seed: Some(*s),
                        });
                    }
                }
                _ => self.slots.push(RunSlot { cell, seed: None }),
            }
            if self.slots.len() > MAX_RUNS {
                return Err(sweep_err("axes", format!("more than {MAX_RUNS} runs")));
            }
        }
        self.cell_start.push(self.slots.len());
        Ok(())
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
    /// What `sweep.json` records: the expanded definition and the fingerprint.
    pub fn info(&self) -> SweepInfo {
        SweepInfo {
            schema: SWEEP_SCHEMA,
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
/// The expanded definition, as `sweep.json` writes it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepInfo {
    /// [`SWEEP_SCHEMA`]: the version of this file's keys.
    pub schema: u32,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::ContactParams;
    use crate::sweep::SeedsDef;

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
    fn gains_get_log_axes_unless_told_and_end_exactly() {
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
}
