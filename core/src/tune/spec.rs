//! How a tune is written down: [`Spec`], plain data that the CLI's flags, the page and the share
//! link's `tune=` part all produce, with its text form ([`Spec::parse`], [`Spec::to_text`]).
//!
//! The text is `;`-separated `name=value` parts:
//! `free=kv,h1:0.05:0.2,skph:100:5000:log;budget=200;seed=1;sigma=0.2;popsize=10;duration=20;
//! method=cmaes;objective=reach`. `free` lists registry keys, each optionally with its bounds
//! `KEY:LO:HI` and spacing `:lin`/`:log`. The objective comes last: a name, or `map=` followed by
//! a robustness map's own text (which has `;` of its own, so everything after `objective=map=`
//! is the map). The start preset is not part of the text: a link carries it, as it carries a
//! map's base.

use crate::error::Error;
use serde::{Deserialize, Serialize};

/// Most free parameters of one search.
pub const MAX_FREE: usize = 64;
/// Largest budget, evaluations (a million 20-s scenario sets is years on one core).
pub const MAX_BUDGET: usize = 1_000_000;

/// A free parameter as written: a registry key, optional bounds (registry units) and spacing.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeDef {
    /// Registry key.
    pub key: String,
    /// Lower bound (default: the registry's minimum).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lo: Option<f64>,
    /// Upper bound (default: the registry's maximum).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hi: Option<f64>,
    /// `lin` or `log` (default: the registry's scale where the lower bound is positive).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<String>,
}

/// The optimiser.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// CMA-ES ([`super::cmaes`]).
    #[default]
    Cmaes,
}

impl Method {
    /// The name the text form writes.
    pub fn name(self) -> &'static str {
        match self {
            Method::Cmaes => "cmaes",
        }
    }

    fn parse(t: &str) -> Result<Self, Error> {
        match t.trim() {
            "cmaes" | "cma-es" => Ok(Method::Cmaes),
            other => Err(tune_err(
                "method",
                format!("unknown method '{}' (allowed: cmaes)", short(other)),
            )),
        }
    }
}

/// A tune: where it starts, what is free, what it optimises, for how many evaluations, from
/// which seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// The start: a built-in preset or a share link / its fragment (its `tune=` part, if any,
    /// is ignored here).
    #[serde(default = "default_preset")]
    pub preset: String,
    /// The free parameters, in the order of the search's coordinates.
    pub free: Vec<FreeDef>,
    /// An objective name ([`super::OBJECTIVES`]) or `map=<map text>`.
    pub objective: String,
    /// Evaluations of candidates (the start and the final check of the best come on top).
    pub budget: usize,
    /// Seed of the optimiser's generator.
    #[serde(default)]
    pub seed: u64,
    /// The optimiser.
    #[serde(default)]
    pub method: Method,
    /// Initial step size in the unit box (default [`super::DEFAULT_SIGMA`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// Candidates per generation (default 4 + ⌊3 ln n⌋).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub popsize: Option<usize>,
    /// Length of every walk, s (default: the objective's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
}

fn default_preset() -> String {
    "paper".into()
}

pub(super) fn tune_err(part: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Tune {
        part: part.into(),
        message: message.into(),
    }
}

/// Text shortened to one readable line for a message.
pub(super) fn short(t: &str) -> String {
    let clean: String = t
        .chars()
        .map(|c| if c.is_control() { '\u{FFFD}' } else { c })
        .collect();
    if clean.chars().count() > 32 {
        format!("{}…", clean.chars().take(32).collect::<String>())
    } else {
        clean
    }
}

impl FreeDef {
    /// Reads `KEY`, `KEY:LO:HI` or `KEY:LO:HI:lin|log`.
    pub fn parse(text: &str) -> Result<Self, Error> {
        let t = text.trim();
        let f: Vec<&str> = t.split(':').map(str::trim).collect();
        let part = || format!("free {}", short(f[0]));
        if f[0].is_empty() {
            return Err(tune_err("free", "an empty key in the free list"));
        }
        let num = |s: &str, what: &str| -> Result<f64, Error> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| tune_err(part(), format!("{what} '{}' is not a number", short(s))))
        };
        match f.len() {
            1 => Ok(Self {
                key: f[0].to_string(),
                ..Self::default()
            }),
            3 | 4 => Ok(Self {
                key: f[0].to_string(),
                lo: Some(num(f[1], "LO")?),
                hi: Some(num(f[2], "HI")?),
                scale: f.get(3).map(|s| s.to_string()),
            }),
            _ => Err(tune_err(
                part(),
                format!("'{}' is not KEY, KEY:LO:HI or KEY:LO:HI:log", short(t)),
            )),
        }
    }

    /// The text [`FreeDef::parse`] reads.
    pub fn to_text(&self) -> String {
        let mut s = self.key.clone();
        if let (Some(lo), Some(hi)) = (self.lo, self.hi) {
            s.push_str(&format!(":{lo}:{hi}"));
            if let Some(sc) = &self.scale {
                s.push(':');
                s.push_str(sc);
            }
        }
        s
    }
}

/// Part names of the text form.
const FREE: &str = "free";
const OBJECTIVE: &str = "objective";
const BUDGET: &str = "budget";
const SEED: &str = "seed";
const METHOD: &str = "method";
const SIGMA: &str = "sigma";
const POPSIZE: &str = "popsize";
const DURATION: &str = "duration";

/// The prefix of an objective that is a robustness map's text.
pub const MAP_PREFIX: &str = "map=";

impl Spec {
    /// A spec with the defaults: from `paper`, seed 0, CMA-ES.
    pub fn new(free: Vec<FreeDef>, objective: &str, budget: usize) -> Self {
        Self {
            preset: default_preset(),
            free,
            objective: objective.to_string(),
            budget,
            seed: 0,
            method: Method::Cmaes,
            sigma: None,
            popsize: None,
            duration: None,
        }
    }

    /// Reads the text form (see the module docs) with `preset` as the start.
    pub fn parse(text: &str, preset: &str) -> Result<Self, Error> {
        let mut spec = Spec::new(Vec::new(), "", 0);
        spec.preset = preset.to_string();
        let mut objective = None;
        let mut budget = None;
        let mut rest = text.trim();
        while !rest.is_empty() {
            let (part, tail) = match rest.split_once(';') {
                Some((p, t)) => (p.trim(), t.trim()),
                None => (rest, ""),
            };
            rest = tail;
            if part.is_empty() {
                continue;
            }
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| tune_err("tune", format!("'{}' is not NAME=VALUE", short(part))))?;
            let (k, v) = (k.trim(), v.trim());
            let int = |what: &str| {
                v.parse::<u64>()
                    .map_err(|_| tune_err(what, format!("'{}' is not a whole number", short(v))))
            };
            let num = |what: &str| {
                v.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| tune_err(what, format!("'{}' is not a number", short(v))))
            };
            match k {
                FREE => {
                    spec.free = v
                        .split(',')
                        .filter(|s| !s.trim().is_empty())
                        .map(FreeDef::parse)
                        .collect::<Result<_, _>>()?
                }
                OBJECTIVE if v.starts_with(MAP_PREFIX) => {
                    // The map's own text runs to the end.
                    let map = if tail.is_empty() {
                        v.to_string()
                    } else {
                        format!("{v};{tail}")
                    };
                    objective = Some(map);
                    rest = "";
                }
                OBJECTIVE => objective = Some(v.to_string()),
                BUDGET => budget = Some(int(BUDGET)? as usize),
                SEED => spec.seed = int(SEED)?,
                METHOD => spec.method = Method::parse(v)?,
                SIGMA => spec.sigma = Some(num(SIGMA)?),
                POPSIZE => spec.popsize = Some(int(POPSIZE)? as usize),
                DURATION => spec.duration = Some(num(DURATION)?),
                other => {
                    return Err(tune_err(
                        "tune",
                        format!(
                            "unknown part '{}' (allowed: free, objective, budget, seed, method, sigma, popsize, duration)",
                            short(other)
                        ),
                    ))
                }
            }
        }
        spec.objective =
            objective.ok_or_else(|| tune_err(OBJECTIVE, "no objective (objective=NAME)"))?;
        spec.budget = budget.ok_or_else(|| tune_err(BUDGET, "no budget (budget=N)"))?;
        Ok(spec)
    }

    /// The text form, read back by [`Spec::parse`] (the start preset left out: the link
    /// carries it). Defaults are written only where given, the objective last.
    pub fn to_text(&self) -> String {
        let free: Vec<String> = self.free.iter().map(FreeDef::to_text).collect();
        let mut parts = vec![
            format!("{FREE}={}", free.join(",")),
            format!("{BUDGET}={}", self.budget),
            format!("{SEED}={}", self.seed),
        ];
        if self.method != Method::Cmaes {
            parts.push(format!("{METHOD}={}", self.method.name()));
        }
        if let Some(s) = self.sigma {
            parts.push(format!("{SIGMA}={s}"));
        }
        if let Some(p) = self.popsize {
            parts.push(format!("{POPSIZE}={p}"));
        }
        if let Some(d) = self.duration {
            parts.push(format!("{DURATION}={d}"));
        }
        parts.push(format!("{OBJECTIVE}={}", self.objective));
        parts.join(";")
    }

    /// Checks the spec as a whole (keys, bounds, objective, budget): [`super::Problem::new`]
    /// without keeping the result.
    pub fn validate(&self) -> Result<(), Error> {
        super::Problem::new(self).map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_text_round_trips_with_a_map_objective_last() {
        for t in [
            "free=kv,h1:0.05:0.2,skph:100:5000:log;budget=200;seed=1;objective=reach",
            "free=kv;budget=8;seed=3;sigma=0.25;popsize=6;duration=2;objective=map=amp=0:0.03:4;vdes=0.5,0.7;seeds=2",
        ] {
            let s = Spec::parse(t, "paper").unwrap();
            assert_eq!(s.to_text(), t);
        }
        let s = Spec::parse(
            "budget=4;objective=map=amp=0:0.02:3;duration=5;free=kv",
            "paper",
        )
        .unwrap();
        // Everything after objective=map= is the map's.
        assert_eq!(s.objective, "map=amp=0:0.02:3;duration=5;free=kv");
        assert!(s.free.is_empty());
        for (bad, needle) in [
            ("free=kv;objective=reach", "no budget"),
            ("free=kv;budget=3", "no objective"),
            ("free=kv:1;budget=3;objective=reach", "not KEY"),
            ("free=kv:a:2;budget=3;objective=reach", "not a number"),
            ("free=kv;budget=-1;objective=reach", "whole number"),
            ("free=kv;budget=1;objective=reach;zz=1", "unknown part"),
            (
                "free=kv;budget=1;method=bo;objective=reach",
                "unknown method",
            ),
        ] {
            let e = Spec::parse(bad, "paper").unwrap_err().to_string();
            assert!(e.contains(needle), "{bad}: {e}");
        }
    }
}
