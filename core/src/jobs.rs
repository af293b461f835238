//! Background jobs, as the tuner runs them off its main thread: a job is a kind, a spec and a
//! number of independent runs, each giving one row. The tuner's desktop threads and the page's
//! Web Workers (a core-only WebAssembly module) both build a [`Runner`] from the same
//! [`JobSpec`] and call [`Runner::run`] for run indices, so every row is the same bits
//! wherever it was computed — and the same as the CLI's (`biped sweep`'s `results.jsonl` line,
//! `biped push-recovery`'s search, `biped stability`'s fixed point).
//!
//! Nothing here knows of threads or of the wire format: the specs and rows are serde types, the
//! edges encode them (as JSON in the tuner).

use crate::analysis::push::{self, Direction, Prepared, PushOptions, Search};
use crate::analysis::stability::{self, QuickFixedPoint, StabilityOptions};
use crate::error::Error;
use crate::preset::Preset;
use crate::run;
use crate::sweep::{RunRow, Sweep, SweepDef};
use serde::{Deserialize, Serialize};

/// The kinds of background job, in the order an idle worker takes them (the cheap, urgent ones
/// first: a fixed point is one run, a push test a few dozen, a map hundreds).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JobKind {
    /// The fixed point of the step-to-step map (the live return map): one run.
    Fixed,
    /// Push recovery: one run per phase and direction.
    Push,
    /// A robustness map: one run per sweep run.
    Map,
}

impl JobKind {
    /// Every kind, in the order an idle worker takes them.
    pub const ALL: [JobKind; 3] = [JobKind::Fixed, JobKind::Push, JobKind::Map];

    /// The kind's name on the wire (`"fixed"`, `"push"`, `"map"`).
    pub fn name(self) -> &'static str {
        match self {
            JobKind::Fixed => "fixed",
            JobKind::Push => "push",
            JobKind::Map => "map",
        }
    }

    /// The kind of a wire name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// What a job computes, self-contained (a worker needs nothing else).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum JobSpec {
    /// [`stability::fixed_point`] of a link.
    Fixed {
        /// The preset's link.
        link: String,
    },
    /// [`push::search`] at every phase of a link's settled step, both directions.
    Push {
        /// The preset's link.
        link: String,
        /// The test's settings.
        #[serde(default)]
        options: PushOptions,
    },
    /// Every run of a sweep.
    Map {
        /// The sweep, with its base preset.
        sweep: SweepDef,
    },
}

impl JobSpec {
    /// Its kind.
    pub fn kind(&self) -> JobKind {
        match self {
            JobSpec::Fixed { .. } => JobKind::Fixed,
            JobSpec::Push { .. } => JobKind::Push,
            JobSpec::Map { .. } => JobKind::Map,
        }
    }
}

/// One run's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum JobRow {
    /// The fixed point (or why there is none).
    Fixed(QuickFixedPoint),
    /// One push search.
    Push(Search),
    /// One sweep run: its `results.jsonl` line.
    Map(Box<RunRow>),
}

/// A job's runs, built once from its spec (the expensive preparation — the walk to the settled
/// step of a push test, a sweep's expansion — is shared by every run).
#[derive(Debug)]
pub enum Runner {
    /// The fixed point of a preset.
    Fixed(Box<Preset>),
    /// Push recovery, prepared.
    Push(Box<Prepared>),
    /// A sweep, expanded.
    Map(Box<Sweep>),
}

impl Runner {
    /// Builds the runner of `spec`; the error names what is wrong with it.
    pub fn new(spec: &JobSpec) -> Result<Self, Error> {
        Ok(match spec {
            JobSpec::Fixed { link } => Runner::Fixed(Box::new(run::resolve(link)?)),
            JobSpec::Push { link, options } => {
                let p = run::resolve(link)?;
                Runner::Push(Box::new(push::prepare(&p, options)?))
            }
            JobSpec::Map { sweep } => Runner::Map(Box::new(Sweep::new(sweep)?)),
        })
    }

    /// Its kind.
    pub fn kind(&self) -> JobKind {
        match self {
            Runner::Fixed(_) => JobKind::Fixed,
            Runner::Push(_) => JobKind::Push,
            Runner::Map(_) => JobKind::Map,
        }
    }

    /// Number of runs.
    pub fn runs(&self) -> usize {
        match self {
            Runner::Fixed(_) => 1,
            Runner::Push(p) => 2 * p.options().phases,
            Runner::Map(s) => s.runs(),
        }
    }

    /// Run `index` (a push test's run `2·phase + (0 forward, 1 backward)`).
    pub fn run(&self, index: usize) -> Result<JobRow, Error> {
        if index >= self.runs() {
            return Err(Error::Analysis {
                part: self.kind().name().into(),
                message: format!("run {index} is out of range 0..{}", self.runs()),
            });
        }
        Ok(match self {
            Runner::Fixed(p) => {
                JobRow::Fixed(stability::fixed_point(p, &StabilityOptions::default())?)
            }
            Runner::Push(p) => {
                let dir = if index % 2 == 0 {
                    Direction::Forward
                } else {
                    Direction::Backward
                };
                JobRow::Push(push::search(p, index / 2, dir)?)
            }
            Runner::Map(s) => JobRow::Map(Box::new(s.run(index))),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runners_refuse_bad_specs_and_run_in_range() {
        let bad = JobSpec::Push {
            link: "v=1&kv=abc".into(),
            options: PushOptions::default(),
        };
        assert!(Runner::new(&bad).unwrap_err().to_string().contains("kv"));
        let r = Runner::new(&JobSpec::Fixed {
            link: "v=1&preset=paper".into(),
        })
        .unwrap();
        assert_eq!((r.kind(), r.runs()), (JobKind::Fixed, 1));
        assert!(r.run(1).is_err());
        let JobRow::Fixed(q) = r.run(0).unwrap() else {
            panic!("not a fixed point row")
        };
        assert!(!q.periodic, "the paper's terrain differs under every step");
        for k in JobKind::ALL {
            assert_eq!(JobKind::from_name(k.name()), Some(k));
        }
    }

    #[test]
    fn a_map_row_is_the_sweeps_own() {
        let def = SweepDef::from_map_text("amp=0,0.01;duration=1").unwrap();
        let def = SweepDef {
            preset: Some("v=1&preset=paper".into()),
            ..def
        };
        let r = Runner::new(&JobSpec::Map { sweep: def.clone() }).unwrap();
        assert_eq!(r.runs(), 2);
        let s = Sweep::new(&def).unwrap();
        assert_eq!(r.run(1).unwrap(), JobRow::Map(Box::new(s.run(1))));
    }
}
