//! The objectives: named sets of scenarios (walks on top of the candidate), each with a
//! training split that the search climbs and a held-out split of the same family (other
//! seeds, plateau widths, frequencies, speeds or push phases) that is reported, never
//! optimised, so a user sees whether the gains overfit.
//!
//! The scenario lists are drawn from [`crate::scenarios`] (the reach targets) and
//! [`crate::sweep`] (a robustness map's own grid), not copied.
//!
//! | objective | training split | held-out split |
//! |---|---|---|
//! | `reach` | the hardest cases of each reach target: 4 roughness, 5 random-step, 6 slope, 6 speed, 3 friction cases (the set the `robust` preset was searched on) | 24 other cases of the same grids (other ω, seeds, slopes, speeds, μ) |
//! | `rough` | eq. 25 at A ≥ 1.5 cm, every other ω; 4-cm random steps, seeds 1–2, every width | the other ω; seeds 3–4 |
//! | `speed-range` | desired speeds 0.3, 0.5, … 1.3 m/s on flat ground and the paper's terrain | 0.4, 0.6, … 1.2 m/s |
//! | `push` | flat ground at 0.7 m/s: 0.1-s pushes of 0.4, 0.8, 1.2 N·s/kg forward and backward at 4 times 0.12 s apart (about a step) | the paper's terrain, at times offset by 0.06 s |
//! | `efficiency` | flat ground at 0.7 m/s, graded by the cost of transport | the paper's terrain and 1-cm random steps at 0.7 m/s |
//! | `map=…` | the map's runs on the candidate | the cells between the map's values (midpoints of its ranges) and other seeds |

use super::score::{efficiency_grade, push_value, ScenarioResult};
use super::spec::{short, tune_err, MAP_PREFIX};
use crate::batch;
use crate::error::Error;
use crate::events::{self, Action, Event, Push};
use crate::metrics::Summary;
use crate::preset::{apply_set, param_or_err, Kind, Preset, Scale};
use crate::run::DEFAULT_DURATION_S;
use crate::scenarios::{reach, REACH_MSM_TOLERANCE};
use crate::sweep::{AxisDef, AxisValue, SeedsDef, Sweep, SweepDef};
use crate::terrain::TerrainKind;
use serde::{Deserialize, Serialize};

/// The named objectives and what each asks.
pub const OBJECTIVES: &[(&str, &str)] = &[
    (
        "reach",
        "the README's reach targets: roughness, random steps, slopes, speeds, friction",
    ),
    (
        "rough",
        "rough ground: eq. 25 up to 4 cm peak-to-peak and 4-cm random steps",
    ),
    (
        "speed-range",
        "the desired MSM speed held from 0.3 to 1.3 m/s, flat and rough",
    ),
    (
        "push",
        "the smallest push survived over the phases of a step, up to 1.2 N·s/kg",
    ),
    (
        "efficiency",
        "mechanical cost of transport at 0.7 m/s, walking required",
    ),
];

/// Which part of an objective.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    /// What the search optimises.
    Train,
    /// Reported beside it, never optimised.
    Heldout,
}

/// How an objective grades and combines its scenarios.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Grading {
    /// The mean of the walks' grades.
    Walks,
    /// The mean of the walks' efficiency grades.
    Efficiency,
    /// The smallest over the push groups of [`push_value`].
    Push,
}

/// A push in a scenario: when, how hard per kilogram of the walker, and which group (time and
/// direction) it belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PushCase {
    /// Start of the push, s.
    pub time: f64,
    /// Horizontal impulse per kilogram, N·s/kg (negative: backward).
    pub per_kg: f64,
    /// The group (one time and direction) whose levels it is one of.
    pub group: usize,
}

/// One scenario: overrides on top of the candidate, the ties of a map, a push.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// Name (unique within its split).
    pub name: String,
    /// `KEY=VALUE` overrides applied to the candidate's preset.
    pub sets: Vec<String>,
    /// Keys that follow another key (a map's ties: key, the key it follows), applied after the
    /// sets.
    pub ties: Vec<(&'static str, &'static str)>,
    /// A push, for the `push` objective.
    pub push: Option<PushCase>,
}

impl Case {
    fn new(name: impl Into<String>, sets: &[String]) -> Self {
        Self {
            name: name.into(),
            sets: sets.to_vec(),
            ties: Vec::new(),
            push: None,
        }
    }

    /// The preset this scenario walks: `candidate` without its stop time, with the overrides,
    /// ties and push, checked as a whole.
    pub fn preset(&self, candidate: &Preset) -> Result<Preset, Error> {
        let mut p = candidate.clone();
        p.until = None;
        for s in &self.sets {
            apply_set(&mut p, s)?;
        }
        for (key, to) in &self.ties {
            let v = p.get(param_or_err(to)?);
            p.assign(param_or_err(key)?, v)?;
        }
        if let Some(push) = self.push {
            p.events.push(Event {
                time: push.time,
                action: Action::Push(Push {
                    impulse: [push.per_kg * p.body.total_mass(), 0.0],
                    duration: PUSH_DURATION_S,
                }),
            });
            events::sort(&mut p.events);
        }
        p.validate()?;
        Ok(p)
    }

    /// The registry keys this scenario sets (a free parameter may not be one of them).
    fn keys(&self) -> Vec<String> {
        let mut k: Vec<String> = self
            .sets
            .iter()
            .filter_map(|s| s.split_once('=').map(|(k, _)| k.trim().to_string()))
            .collect();
        k.extend(self.ties.iter().map(|(t, _)| t.to_string()));
        k
    }
}

/// Length of the `push` objective's pushes, s (the push-recovery test's default).
pub const PUSH_DURATION_S: f64 = 0.1;
/// The impulses of the `push` objective, N·s per kg of the walker (the largest is the
/// target of the issue "robustness records", beyond ATRIAS's 1.0).
pub const PUSH_LEVELS: [f64; 3] = [0.4, 0.8, 1.2];
/// Length of a `push` walk, s (the pushes come at about 4 s).
pub const PUSH_WALK_S: f64 = 12.0;

/// An objective, expanded: its scenarios, how long each walks, and how they are graded.
#[derive(Clone, Debug)]
pub struct Objective {
    name: String,
    grading: Grading,
    duration: f64,
    tolerance: f64,
    train: Vec<Case>,
    heldout: Vec<Case>,
}

impl Objective {
    /// The objective called `text` (a name of [`OBJECTIVES`] or `map=<map text>`) for walks
    /// from `start` (a map's grid is built on it), each `duration` s (default: the
    /// objective's).
    pub fn new(text: &str, start: &Preset, duration: Option<f64>) -> Result<Self, Error> {
        let text = text.trim();
        let (grading, d, tolerance, train, heldout) =
            if let Some(map) = text.strip_prefix(MAP_PREFIX) {
                map_cases(map, start)?
            } else {
                let (g, d, tr, ho) = match text {
                    "reach" => (
                        Grading::Walks,
                        DEFAULT_DURATION_S,
                        reach_cases(REACH_TRAIN)?,
                        reach_cases(REACH_HELDOUT)?,
                    ),
                    "rough" => {
                        let (tr, ho) = rough_cases();
                        (Grading::Walks, DEFAULT_DURATION_S, tr, ho)
                    }
                    "speed-range" => {
                        let (tr, ho) = speed_cases();
                        (Grading::Walks, DEFAULT_DURATION_S, tr, ho)
                    }
                    "push" => (
                        Grading::Push,
                        PUSH_WALK_S,
                        push_cases("flat", 4.0),
                        push_cases("eq25", 4.06),
                    ),
                    "efficiency" => (
                        Grading::Efficiency,
                        DEFAULT_DURATION_S,
                        vec![Case::new(
                            "flat v=0.7",
                            &sets(&["terrain=flat", "vdes=0.7"]),
                        )],
                        vec![
                            Case::new("paper terrain v=0.7", &sets(&["terrain=eq25", "vdes=0.7"])),
                            Case::new(
                                "steps 1 cm seed=1 v=0.7",
                                &sets(&["terrain=steps", "steph=0.01", "seed=1", "vdes=0.7"]),
                            ),
                        ],
                    ),
                    other => {
                        let names: Vec<&str> = OBJECTIVES.iter().map(|(n, _)| *n).collect();
                        return Err(tune_err(
                            "objective",
                            format!(
                                "unknown objective '{}' (allowed: {}, map=<map text>)",
                                short(other),
                                names.join(", ")
                            ),
                        ));
                    }
                };
                (g, d, REACH_MSM_TOLERANCE, tr, ho)
            };
        let duration = duration.unwrap_or(d);
        crate::run::duration(start, Some(duration))?;
        if grading == Grading::Push && duration <= 4.5 {
            return Err(tune_err(
                "duration",
                format!(
                    "{duration} s: the push objective's pushes come at 4 s; give more than 4.5 s"
                ),
            ));
        }
        Ok(Self {
            name: text.to_string(),
            grading,
            duration,
            tolerance,
            train,
            heldout,
        })
    }

    /// The objective as written.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Length of every walk, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Tolerance on the mean settled MSM speed, m/s.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The scenarios of a split.
    pub fn cases(&self, split: Split) -> &[Case] {
        match split {
            Split::Train => &self.train,
            Split::Heldout => &self.heldout,
        }
    }

    /// Every registry key some scenario sets.
    pub fn keys(&self) -> Vec<String> {
        let mut k: Vec<String> = self
            .train
            .iter()
            .chain(&self.heldout)
            .flat_map(Case::keys)
            .collect();
        k.sort();
        k.dedup();
        k
    }

    /// Walks scenario `i` of `split` on `candidate` and grades it (a scenario the candidate
    /// cannot walk, e.g. for a broken constraint, scores 0 with the reason).
    pub fn scenario(&self, candidate: &Preset, split: Split, i: usize) -> ScenarioResult {
        match self.scenario_preset(candidate, split, i) {
            Ok((case, p)) => self.grade(case, &p, super::walk_scenario(&p, self.duration)),
            Err(invalid) => *invalid,
        }
    }

    /// [`Objective::scenario`] of each `(candidate, split, i)`, in their order, the walks taken
    /// together in batches ([`crate::batch`]): the same results, bit for bit.
    pub fn scenarios_many(&self, jobs: &[(&Preset, Split, usize)]) -> Vec<ScenarioResult> {
        let mut out: Vec<Option<ScenarioResult>> = jobs.iter().map(|_| None).collect();
        let mut walks = Vec::with_capacity(jobs.len());
        let mut walked = Vec::with_capacity(jobs.len());
        for (k, &(candidate, split, i)) in jobs.iter().enumerate() {
            match self.scenario_preset(candidate, split, i) {
                Ok((case, p)) => {
                    walks.push((p, self.duration));
                    walked.push((k, case));
                }
                Err(invalid) => out[k] = Some(*invalid),
            }
        }
        let results = batch::walk_many(&walks, |_, _| {});
        for (((k, case), (p, _)), w) in walked.into_iter().zip(&walks).zip(results) {
            out[k] = Some(self.grade(case, p, w.map(|w| w.summary())));
        }
        out.into_iter()
            .map(|r| r.expect("every scenario is graded"))
            .collect()
    }

    /// The case and preset scenario `i` of `split` walks for `candidate`, or the result of a
    /// scenario that cannot be walked.
    fn scenario_preset(
        &self,
        candidate: &Preset,
        split: Split,
        i: usize,
    ) -> Result<(&Case, Preset), Box<ScenarioResult>> {
        let Some(case) = self.cases(split).get(i) else {
            return Err(Box::new(ScenarioResult::invalid(
                "?",
                format!("no scenario {i} in this split"),
            )));
        };
        case.preset(candidate)
            .map(|p| (case, p))
            .map_err(|e| Box::new(ScenarioResult::invalid(&case.name, e.to_string())))
    }

    /// The grade of `case`'s walk of `p` (its summary, or why it could not be walked).
    fn grade(&self, case: &Case, p: &Preset, walk: Result<Summary, Error>) -> ScenarioResult {
        match walk {
            Ok(s) => {
                let mut r = ScenarioResult::of(
                    &case.name,
                    &s,
                    self.duration,
                    p.control.v_des,
                    self.tolerance,
                );
                match (self.grading, case.push) {
                    (Grading::Efficiency, _) => r.score = efficiency_grade(r.score, r.cot_mech),
                    (Grading::Push, Some(push)) => {
                        // Survival after the push, as a fraction of the time left.
                        let left = (self.duration - push.time).max(f64::MIN_POSITIVE);
                        r.score = ((s.t_end_s - push.time) / left).clamp(0.0, 1.0);
                        if !s.fell {
                            r.score = 1.0;
                        }
                    }
                    _ => {}
                }
                r
            }
            Err(e) => ScenarioResult::invalid(&case.name, e.to_string()),
        }
    }

    /// The score of a split from its scenarios' results in order (module docs); None for an
    /// empty split.
    pub fn combine(&self, split: Split, results: &[ScenarioResult]) -> Option<f64> {
        if results.is_empty() {
            return None;
        }
        let s = match self.grading {
            Grading::Walks | Grading::Efficiency => {
                results.iter().map(|r| r.score).sum::<f64>() / results.len() as f64
            }
            Grading::Push => {
                let cases = self.cases(split);
                let groups = cases.iter().filter_map(|c| c.push).map(|p| p.group).max()?;
                (0..=groups)
                    .map(|g| {
                        let levels: Vec<f64> = cases
                            .iter()
                            .zip(results)
                            .filter(|(c, _)| c.push.is_some_and(|p| p.group == g))
                            .map(|(_, r)| r.score)
                            .collect();
                        push_value(&levels)
                    })
                    .fold(1.0, f64::min)
            }
        };
        Some(if s.is_finite() {
            s.clamp(0.0, 1.0)
        } else {
            0.0
        })
    }
}

fn sets(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// The reach objective's training cases, by target and name in [`reach`]'s grids.
const REACH_TRAIN: &[(&str, &[&str])] = &[
    (
        "rough",
        &[
            "eq25 A=0.02 w=5",
            "eq25 A=0.02 w=10",
            "eq25 A=0.02 w=15",
            "eq25 A=0.02 w=30",
        ],
    ),
    (
        "steps",
        &[
            "steps h=0.04 w=0.03 seed=2",
            "steps h=0.04 w=0.05 seed=1",
            "steps h=0.04 w=0.1 seed=5",
            "steps h=0.04 w=0.2 seed=4",
            "steps h=0.04 w=0.3 seed=1",
        ],
    ),
    (
        "slope",
        &[
            "slope -0.1",
            "slope 0.1",
            "slope -0.05",
            "incline -0.1 + eq25 A=0.02 w=10",
            "incline 0.1 + eq25 A=0.02 w=10",
            "incline -0.05 + eq25 A=0.01 w=15",
        ],
    ),
    (
        "speed",
        &[
            "flat v=0.3",
            "paper v=0.3",
            "flat v=1",
            "paper v=1.1",
            "flat v=1.3",
            "paper v=1.3",
        ],
    ),
    (
        "friction",
        &["flat mu=0.25", "paper mu=0.25", "paper mu=0.8"],
    ),
];

/// The reach objective's held-out cases: the same grids, other frequencies, seeds, slopes,
/// speeds and friction.
const REACH_HELDOUT: &[(&str, &[&str])] = &[
    (
        "rough",
        &[
            "eq25 A=0.02 w=7.5",
            "eq25 A=0.02 w=20",
            "eq25 A=0.015 w=12.5",
            "eq25 A=0.02 w=25",
        ],
    ),
    (
        "steps",
        &[
            "steps h=0.04 w=0.03 seed=5",
            "steps h=0.04 w=0.05 seed=3",
            "steps h=0.04 w=0.1 seed=2",
            "steps h=0.04 w=0.2 seed=6",
            "steps h=0.04 w=0.3 seed=3",
        ],
    ),
    (
        "slope",
        &[
            "slope -0.075",
            "slope 0.075",
            "slope 0.05",
            "incline -0.05 + eq25 A=0.02 w=10",
            "incline 0.05 + eq25 A=0.02 w=10",
            "incline 0.05 + eq25 A=0.01 w=15",
        ],
    ),
    (
        "speed",
        &[
            "flat v=0.4",
            "paper v=0.4",
            "flat v=0.9",
            "paper v=1",
            "flat v=1.2",
            "paper v=1.2",
        ],
    ),
    ("friction", &["flat mu=0.3", "paper mu=0.3", "paper mu=0.7"]),
];

fn reach_cases(pick: &[(&str, &[&str])]) -> Result<Vec<Case>, Error> {
    let targets = reach();
    let mut out = Vec::new();
    for (t, names) in pick {
        let target = targets
            .iter()
            .find(|x| x.name == *t)
            .ok_or_else(|| tune_err("objective", format!("reach has no target '{t}'")))?;
        for n in *names {
            let c = target.cases.iter().find(|c| c.name == *n).ok_or_else(|| {
                tune_err("objective", format!("reach target {t} has no case '{n}'"))
            })?;
            out.push(Case::new(format!("{t}: {}", c.name), &c.sets));
        }
    }
    Ok(out)
}

/// Rough ground from the reach grids: eq. 25 at the two largest amplitudes, alternate ω to
/// each split; 4-cm steps, seeds 1–2 to train and 3–4 held out.
fn rough_cases() -> (Vec<Case>, Vec<Case>) {
    let targets = reach();
    let (mut train, mut held) = (Vec::new(), Vec::new());
    let rough = targets.iter().find(|t| t.name == "rough").map(|t| &t.cases);
    let eq25 = rough
        .into_iter()
        .flatten()
        .filter(|c| !c.name.contains("A=0.01 "));
    for (i, c) in eq25.enumerate() {
        let case = Case::new(format!("rough: {}", c.name), &c.sets);
        if i % 2 == 0 {
            train.push(case)
        } else {
            held.push(case)
        }
    }
    let steps = targets.iter().find(|t| t.name == "steps").map(|t| &t.cases);
    for c in steps
        .into_iter()
        .flatten()
        .filter(|c| c.name.contains("h=0.04 "))
    {
        let case = Case::new(format!("steps: {}", c.name), &c.sets);
        if c.name.ends_with("seed=1") || c.name.ends_with("seed=2") {
            train.push(case);
        } else if c.name.ends_with("seed=3") || c.name.ends_with("seed=4") {
            held.push(case);
        }
    }
    (train, held)
}

/// The reach grid's speeds: 0.3, 0.5, … to train, 0.4, 0.6, … held out.
fn speed_cases() -> (Vec<Case>, Vec<Case>) {
    let (mut train, mut held) = (Vec::new(), Vec::new());
    for t in reach().into_iter().filter(|t| t.name == "speed") {
        for (i, c) in t.cases.iter().enumerate() {
            let case = Case::new(format!("speed: {}", c.name), &c.sets);
            // Two grounds per speed: cases 0-1 are 0.3 m/s, 2-3 are 0.4 m/s, …
            if (i / 2) % 2 == 0 {
                train.push(case)
            } else {
                held.push(case)
            }
        }
    }
    (train, held)
}

/// The push groups on `terrain` at 0.7 m/s: four times 0.12 s apart from `t0`, both
/// directions, each at every level of [`PUSH_LEVELS`].
fn push_cases(terrain: &str, t0: f64) -> Vec<Case> {
    let mut out = Vec::new();
    let mut group = 0;
    for k in 0..4 {
        let time = t0 + 0.12 * k as f64;
        // Times to the millisecond, as typed.
        let time = libm::round(time * 1000.0) / 1000.0;
        for (dir, sign) in [("forward", 1.0), ("backward", -1.0)] {
            for level in PUSH_LEVELS {
                let mut c = Case::new(
                    format!("{terrain} push {dir} {level} N·s/kg at {time} s"),
                    &[format!("terrain={terrain}"), "vdes=0.7".into()],
                );
                c.push = Some(PushCase {
                    time,
                    per_kg: sign * level,
                    group,
                });
                out.push(c);
            }
            group += 1;
        }
    }
    out
}

/// A map's runs on `start` (training) and the cells between them with other seeds (held
/// out), with the map's duration and tolerance.
#[allow(clippy::type_complexity)]
fn map_cases(
    text: &str,
    start: &Preset,
) -> Result<(Grading, f64, f64, Vec<Case>, Vec<Case>), Error> {
    let mut def = SweepDef::from_map_text(text)?;
    def.preset = Some(crate::preset::fragment(start));
    let sweep = Sweep::new(&def)?;
    let train = sweep_cases(&sweep, "map")?;
    let held_def = heldout_def(&sweep, &def);
    let heldout = if held_def == def {
        Vec::new()
    } else {
        sweep_cases(&Sweep::new(&held_def)?, "held-out")?
    };
    Ok((
        Grading::Walks,
        sweep.duration(),
        sweep.tolerance(),
        train,
        heldout,
    ))
}

/// The held-out grid of a map: each range axis at the midpoints of its values (geometric for
/// logarithmic spacing, rounded for whole numbers), lists as they are; seeds after the map's.
fn heldout_def(sweep: &Sweep, def: &SweepDef) -> SweepDef {
    let mut h = def.clone();
    for (a, d) in sweep.axes().iter().zip(h.axes.iter_mut()) {
        let Some(scale) = a.scale else { continue };
        if a.values.len() < 2 {
            continue;
        }
        let mut mids: Vec<f64> = a
            .values
            .windows(2)
            .map(|w| match scale {
                Scale::Log => libm::sqrt(w[0] * w[1]),
                Scale::Linear => 0.5 * (w[0] + w[1]),
            })
            .map(|v| match a.param.kind {
                Kind::Real => v,
                _ => libm::round(v),
            })
            .collect();
        mids.dedup_by(|x, y| x.to_bits() == y.to_bits());
        *d = AxisDef {
            key: d.key.clone(),
            values: Some(mids.into_iter().map(AxisValue::Num).collect()),
            ..AxisDef::default()
        };
    }
    let seeded = (0..sweep.runs()).any(|r| sweep.preset(r).terrain.kind == TerrainKind::Steps);
    if seeded {
        let given: Vec<u64> = match &def.seeds {
            Some(SeedsDef::Count(n)) => (1..=*n).collect(),
            Some(SeedsDef::List(v)) => v.clone(),
            None => vec![sweep.base().terrain.seed],
        };
        let top = given.iter().copied().max().unwrap_or(0);
        h.seeds = Some(SeedsDef::List(
            (1..=given.len() as u64)
                .map(|i| top.saturating_add(i))
                .collect(),
        ));
    }
    h
}

/// A sweep's runs as scenarios: the axis values (and seed) as overrides, the ties kept.
fn sweep_cases(sweep: &Sweep, label: &str) -> Result<Vec<Case>, Error> {
    let ties = sweep_ties(sweep)?;
    Ok((0..sweep.runs())
        .map(|r| {
            let index = sweep.cell_index(sweep.cell_of(r));
            let mut s: Vec<String> = sweep
                .axes()
                .iter()
                .zip(&index)
                .map(|(a, &i)| format!("{}={}", a.param.key, a.label(i)))
                .collect();
            let p = sweep.preset(r);
            if sweep.seeds().is_some() && p.terrain.kind == TerrainKind::Steps {
                s.push(format!("seed={}", p.terrain.seed));
            }
            let mut c = Case::new(format!("{label} {}: {}", r, s.join(" ")), &s);
            c.ties = ties.clone();
            c
        })
        .collect())
}

/// The ties of a sweep's definition, as registry pairs (checked when the sweep was built).
fn sweep_ties(sweep: &Sweep) -> Result<Vec<(&'static str, &'static str)>, Error> {
    sweep
        .definition()
        .ties
        .iter()
        .map(|t| {
            Ok((
                param_or_err(t.key.trim())?.key,
                param_or_err(t.to.trim())?.key,
            ))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::builtin;

    #[test]
    fn every_named_objective_expands_with_disjoint_splits() {
        let paper = builtin("paper").unwrap();
        for (name, _) in OBJECTIVES {
            let o = Objective::new(name, &paper, None).unwrap();
            let (tr, ho) = (o.cases(Split::Train), o.cases(Split::Heldout));
            assert!(!tr.is_empty() && !ho.is_empty(), "{name}");
            for c in tr {
                assert!(
                    ho.iter().all(|h| h.sets != c.sets || h.push != c.push),
                    "{name}: {} in both",
                    c.name
                );
                c.preset(&paper)
                    .unwrap_or_else(|e| panic!("{name}: {}: {e}", c.name));
            }
        }
        assert_eq!(
            Objective::new("reach", &paper, None)
                .unwrap()
                .cases(Split::Train)
                .len(),
            24
        );
        assert!(Objective::new("nope", &paper, None)
            .unwrap_err()
            .to_string()
            .contains("unknown objective"));
    }

    #[test]
    fn a_map_objective_holds_out_the_cells_between_and_other_seeds() {
        let paper = builtin("paper").unwrap();
        let o = Objective::new(
            "map=amp=0:0.02:3;terrain=eq25,steps;seeds=2;duration=1",
            &paper,
            None,
        )
        .unwrap();
        // 3 × (1 eq25 run + 2 seeded steps runs).
        assert_eq!(o.cases(Split::Train).len(), 9);
        let h = o.cases(Split::Heldout);
        assert_eq!(h.len(), 2 * 3);
        assert!(
            h[0].sets.contains(&"amp=0.005".to_string()),
            "{:?}",
            h[0].sets
        );
        assert!(h.iter().any(|c| c.sets.contains(&"seed=3".to_string())));
        assert_eq!(o.duration(), 1.0);
        assert!(o.keys().contains(&"amp".to_string()));
    }
}
