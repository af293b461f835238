//! Auto-tune: a black-box search for the parameters that make the walker reach an objective.
//!
//! # Definition
//! A tune ([`Spec`]) is a start preset, free parameters, an objective, a budget and a seed.
//! - **Free parameters** are registry keys, each with bounds (default: the registry's range)
//!   and a spacing (default: the registry's, logarithmic for gains where the lower bound is
//!   positive). Whole numbers and on/off switches are rounded from the unit box (a switch is on
//!   in its upper half). A start value outside the bounds starts the search at the nearest
//!   bound (the start itself is still evaluated as it is). A key is refused
//!   ([`Error::NotTunable`]) where a search cannot honestly vary it: choices (unordered: set
//!   them in the preset), the stop time, the terrain, the
//!   ground, the initial state, the simulation and fall settings (the world and the judge, not
//!   the walker), the desired speed, and any key the objective's scenarios set.
//! - **The objective** ([`Objective`], [`OBJECTIVES`]) is a named set of scenarios with a
//!   score in [0, 1] ([`score`]): 1 means every scenario walked its whole duration with its
//!   MSM speed within tolerance (and within the paper's force bound, torso upright); falls,
//!   speed errors, force peaks and torso excursions grade everything below. Each objective has
//!   a held-out split of the same family, scored for the start and for the best, never
//!   optimised.
//! - **The search** maps the free parameters to the unit box (linearly or by their logarithm)
//!   and runs CMA-ES ([`cmaes`]) on ℝⁿ, folded into the box by reflection at its faces, so
//!   every candidate is inside its bounds and no value is clipped to a face more often than
//!   another. Whole-number keys are rounded.
//!
//! # Order and determinism
//! A [`Search`] hands out candidates with increasing indices: the start (generation 0, both
//! splits), then the generations of the optimiser until the budget is spent (the last one cut
//! to the budget), then a final check of the best on both splits (unless the start stayed
//! best). Each candidate carries its share link; [`evaluate`] of a candidate is a pure
//! function of the problem and that link, so the evaluations are the same bits whoever
//! computes them, in whatever order (threads, web workers, a cluster), as long as they are told
//! back in index order. `biped score` of the best's link gives the best's score exactly.
//!
//! No I/O, no threads, no clocks. Every walk goes through [`walk_scenario`], the one place a
//! batched stepper would replace.

pub mod cmaes;
mod objective;
pub mod rng;
pub mod score;
mod search;
mod spec;

pub use objective::{
    Case, Objective, PushCase, Split, OBJECTIVES, PUSH_DURATION_S, PUSH_LEVELS, PUSH_WALK_S,
};
pub use score::{ScenarioResult, COT_TARGET, TORSO_BOUND_RAD};
pub use search::{
    combine, combine_tasks, evaluate, evaluate_many, evaluate_scenario, evaluate_scenarios,
    scenario_tasks, Candidate, CandidateKind, Evaluation, FreeValues, GenerationStat, Search,
    TuneResult,
};
pub use spec::{FreeDef, Method, Spec, MAP_PREFIX, MAX_BUDGET, MAX_FREE};

use crate::error::Error;
use crate::metrics::Summary;
use crate::preset::{fragment, param, Kind, Param, Preset, Scale, PARAMS, TUNE_KEY};
use crate::run;
use spec::{short, tune_err};

/// Initial step size of the search in the unit box (a fifth of every range: a local search
/// around the start, which is usually a gait that walks).
pub const DEFAULT_SIGMA: f64 = 0.2;
/// Largest population.
pub const MAX_POPSIZE: usize = 1000;

/// Walks `p` for `duration` s and summarises it: every walk of a tune comes through here.
pub fn walk_scenario(p: &Preset, duration: f64) -> Result<Summary, Error> {
    run::walk(p, duration, |_| {}).map(|w| w.summary())
}

/// A free parameter, checked: the registry entry, its bounds and spacing.
#[derive(Clone, Copy, Debug)]
pub struct Free {
    /// The parameter.
    pub param: &'static Param,
    /// Lower bound (registry units).
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// Spacing of the unit box.
    pub scale: Scale,
}

impl Free {
    /// The position of `v` in the unit box (outside [0, 1] for a value outside the bounds).
    pub fn to_unit(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.lo) / (self.hi - self.lo),
            Scale::Log => {
                (libm::log(v) - libm::log(self.lo)) / (libm::log(self.hi) - libm::log(self.lo))
            }
        }
    }

    /// The value at `u` of the unit box (clamped into it; the ends are the bounds exactly;
    /// whole-number keys rounded).
    pub fn from_unit(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let v = if u == 0.0 {
            self.lo
        } else if u == 1.0 {
            self.hi
        } else {
            match self.scale {
                Scale::Linear => self.lo + u * (self.hi - self.lo),
                Scale::Log => self.lo * libm::pow(self.hi / self.lo, u),
            }
        };
        let v = match self.param.kind {
            Kind::Real => v,
            _ => libm::round(v),
        };
        v.clamp(self.lo, self.hi)
    }
}

/// Folds ℝ into [0, 1] by reflection at 0 and 1 (a triangle wave of period 2): the search's
/// bound handling.
pub fn reflect(y: f64) -> f64 {
    if !y.is_finite() {
        return 0.5;
    }
    let t = y - 2.0 * libm::floor(y / 2.0);
    if t <= 1.0 {
        t
    } else {
        2.0 - t
    }
}

/// The registry's parameters that can be free (those [`Problem::new`] takes for an objective
/// that sets none of them): the list the tuner's window picks from.
pub fn tunable_params() -> impl Iterator<Item = &'static Param> {
    PARAMS.iter().filter(|p| not_tunable(p, &[]).is_none())
}

/// Why a key cannot be free, if it cannot (module docs).
fn not_tunable(p: &'static Param, objective_keys: &[String]) -> Option<String> {
    let why = match (p.key, p.group, p.kind) {
        ("until", _, _) => "the stop time: the objective sets every walk's duration",
        ("vdes", _, _) => "the desired speed is the objective's: its scenarios set or judge it",
        ("mu", _, _) => "the ground's friction is the world's, not the walker's",
        (_, _, Kind::Choice(_)) => "a choice: set it in the preset (the search varies numbers)",
        (_, "terrain", _) => "part of the terrain the objective walks on (applies on reset)",
        (_, "contact", _) => "part of the ground the objective walks on",
        (_, "initial", _) => {
            "the initial state (applies on reset): every walk starts where the preset's does"
        }
        (_, "sim", _) | (_, "run", _) => {
            "a setting of the simulation or of the fall test, not of the walker"
        }
        _ if objective_keys.iter().any(|k| k == p.key) => {
            return Some("the objective's scenarios set it".into())
        }
        _ => return None,
    };
    Some(why.into())
}

/// A tune, checked and expanded: the start preset, the free parameters, the objective.
#[derive(Clone, Debug)]
pub struct Problem {
    /// The spec it was built from.
    pub spec: Spec,
    /// The start preset.
    pub start: Preset,
    /// The free parameters in order.
    pub free: Vec<Free>,
    /// The objective.
    pub objective: Objective,
}

impl Problem {
    /// Checks a spec and expands it; the error names the part at fault (the key, the bound,
    /// the objective, the budget).
    pub fn new(spec: &Spec) -> Result<Self, Error> {
        let start = run::resolve(&strip_tune(&spec.preset))?;
        let objective = Objective::new(&spec.objective, &start, spec.duration)?;
        run::events_within(&start, objective.duration())?;
        if spec.free.is_empty() {
            return Err(tune_err(
                "free",
                "no free parameters: give at least one key",
            ));
        }
        if spec.free.len() > MAX_FREE {
            return Err(tune_err(
                "free",
                format!("{} keys, more than {MAX_FREE}", spec.free.len()),
            ));
        }
        if spec.budget == 0 || spec.budget > MAX_BUDGET {
            return Err(tune_err(
                "budget",
                format!("{} evaluations: give 1 to {MAX_BUDGET}", spec.budget),
            ));
        }
        if let Some(s) = spec.sigma {
            if !(s.is_finite() && s > 0.0 && s <= 1.0) {
                return Err(tune_err(
                    "sigma",
                    format!("{s} is not a step in (0, 1] of the unit box"),
                ));
            }
        }
        if let Some(p) = spec.popsize {
            if !(2..=MAX_POPSIZE).contains(&p) {
                return Err(tune_err(
                    "popsize",
                    format!("{p} is not in 2..{MAX_POPSIZE}"),
                ));
            }
        }
        let keys = objective.keys();
        let mut free: Vec<Free> = Vec::with_capacity(spec.free.len());
        for d in &spec.free {
            let f = Self::free(d, &keys)?;
            if free.iter().any(|g| g.param.key == f.param.key) {
                return Err(tune_err(format!("free {}", f.param.key), "given twice"));
            }
            free.push(f);
        }
        Ok(Self {
            spec: spec.clone(),
            start,
            free,
            objective,
        })
    }

    /// One free parameter, checked against the registry and the objective.
    fn free(d: &FreeDef, objective_keys: &[String]) -> Result<Free, Error> {
        let key = d.key.trim();
        let p = param(key).ok_or_else(|| Error::UnknownKey {
            key: short(key),
            allowed: PARAMS
                .iter()
                .filter(|p| not_tunable(p, &[]).is_none())
                .map(|p| p.key)
                .collect::<Vec<_>>()
                .join(", "),
        })?;
        if let Some(reason) = not_tunable(p, objective_keys) {
            return Err(Error::NotTunable { key: p.key, reason });
        }
        let part = || format!("free {}", p.key);
        let (lo, hi) = match (d.lo, d.hi) {
            (None, None) => (p.min, p.max),
            (Some(lo), Some(hi)) => (lo, hi),
            _ => return Err(tune_err(part(), "give both bounds LO:HI or neither")),
        };
        p.check(lo)?;
        p.check(hi)?;
        if lo >= hi {
            return Err(tune_err(
                part(),
                format!(
                    "empty range: LO {} is not below HI {}",
                    p.format(lo),
                    p.format(hi)
                ),
            ));
        }
        let scale = match d.scale.as_deref().map(str::trim) {
            None | Some("") => {
                if p.scale == Scale::Log && lo > 0.0 {
                    Scale::Log
                } else {
                    Scale::Linear
                }
            }
            Some("lin") | Some("linear") => Scale::Linear,
            Some("log") if lo > 0.0 => Scale::Log,
            Some("log") => {
                return Err(tune_err(
                    part(),
                    "log spacing needs LO > 0 (use :lin, or a positive LO)",
                ))
            }
            Some(other) => {
                return Err(tune_err(
                    part(),
                    format!("unknown spacing '{}' (allowed: lin, log)", short(other)),
                ))
            }
        };
        Ok(Free {
            param: p,
            lo,
            hi,
            scale,
        })
    }

    /// The start's values of the free parameters.
    pub fn start_values(&self) -> Vec<f64> {
        self.free.iter().map(|f| self.start.get(f.param)).collect()
    }

    /// The candidate preset: the start with these values of the free parameters (range
    /// checked; constraints between parameters are checked when it is walked).
    pub fn preset(&self, values: &[f64]) -> Result<Preset, Error> {
        let mut p = self.start.clone();
        for (f, v) in self.free.iter().zip(values) {
            p.assign(f.param, *v)?;
        }
        Ok(p)
    }

    /// The share-link fragment that reproduces this search: the start's own fragment with
    /// `tune=` and the spec's text.
    pub fn link(&self) -> String {
        format!(
            "{}&{TUNE_KEY}={}",
            fragment(&self.start),
            self.spec.to_text()
        )
    }
}

/// A link without its `tune=` part (the start of a search read from its own link).
fn strip_tune(text: &str) -> String {
    let t = text.trim();
    if !t.contains(&format!("{TUNE_KEY}=")) {
        return t.to_string();
    }
    let (head, frag) = match t.find('#') {
        Some(i) => (&t[..=i], &t[i + 1..]),
        None => ("", t),
    };
    let kept: Vec<&str> = frag
        .split('&')
        .filter(|p| p.split_once('=').map(|(k, _)| k) != Some(TUNE_KEY))
        .collect();
    format!("{head}{}", kept.join("&"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(free: &str, objective: &str) -> Spec {
        Spec::parse(
            &format!("free={free};budget=4;objective={objective}"),
            "paper",
        )
        .unwrap()
    }

    #[test]
    fn reflection_folds_into_the_unit_box_and_bounds_map_both_ways() {
        for (y, u) in [
            (0.25, 0.25),
            (1.25, 0.75),
            (-0.25, 0.25),
            (2.5, 0.5),
            (-1.5, 0.5),
            (1.0, 1.0),
        ] {
            assert!((reflect(y) - u).abs() < 1e-15, "{y}");
        }
        let p = Problem::new(&spec("kp:1000:100000,kv:0:2,slopen:0:8,hblend", "reach")).unwrap();
        let [kp, kv, n, blend] = [p.free[0], p.free[1], p.free[2], p.free[3]];
        assert_eq!((blend.from_unit(0.4), blend.from_unit(0.6)), (0.0, 1.0));
        assert_eq!(kp.scale, Scale::Log);
        assert_eq!(kp.from_unit(0.5), 10000.0);
        assert_eq!(kp.from_unit(1.0), 100000.0);
        assert!((kp.to_unit(10000.0) - 0.5).abs() < 1e-15);
        assert_eq!(kv.scale, Scale::Linear);
        assert_eq!(kv.from_unit(0.25), 0.5);
        assert_eq!(n.from_unit(0.3), 2.0);
        assert_eq!(n.from_unit(-3.0), 0.0);
    }

    #[test]
    fn keys_that_cannot_be_tuned_are_refused_with_the_reason() {
        for (free, objective, needle) in [
            ("zz", "reach", "unknown key 'zz'"),
            ("vdes", "reach", "vdes cannot be tuned"),
            ("amp", "reach", "terrain"),
            ("swing", "reach", "choice"),
            ("until", "reach", "stop time"),
            ("q0", "reach", "initial state"),
            ("fallt", "reach", "fall test"),
            ("kp", "map=kp=1000:5000:2;duration=1", "scenarios set it"),
            ("kv:0:20", "reach", "out of range"),
            ("kv:2:1", "reach", "empty range"),
            ("kv:0:1:log", "reach", "LO > 0"),
            ("kv,kv", "reach", "given twice"),
        ] {
            let e = Problem::new(&spec(free, objective))
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle), "{free}: '{needle}' not in '{e}'");
            assert!(!e.contains('\n'));
        }
        let mut s = spec("kv", "reach");
        s.budget = 0;
        assert!(Problem::new(&s).unwrap_err().to_string().contains("budget"));
        s.budget = 3;
        s.free.clear();
        assert!(Problem::new(&s)
            .unwrap_err()
            .to_string()
            .contains("no free"));
        assert!(Problem::new(&spec("kv", "nope")).is_err());
    }

    #[test]
    fn the_search_link_reads_back_to_the_same_spec() {
        let mut s = spec("kv,h1:0.05:0.2", "map=amp=0:0.02:3;duration=2");
        s.preset = "v=1&preset=paper&kp=9000".into();
        let p = Problem::new(&s).unwrap();
        let link = p.link();
        let part = crate::preset::tune_part(&link).unwrap();
        let mut back = Spec::parse(&part, &link).unwrap();
        assert_eq!(Problem::new(&back).unwrap().start, p.start);
        back.preset = s.preset.clone();
        assert_eq!(back, s);
        // The tune part changes nothing of the preset.
        assert!(crate::preset::parse_link(&link).notices.is_empty());
    }
}
