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
use crate::tune::{self, Candidate, Problem, ScenarioResult, Spec, Split};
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
    /// A generation of an auto-tune: one run per scenario of every candidate.
    Tune,
    /// A robustness map: one run per sweep run.
    Map,
}

impl JobKind {
    /// Every kind, in the order an idle worker takes them.
    pub const ALL: [JobKind; 4] = [JobKind::Fixed, JobKind::Push, JobKind::Tune, JobKind::Map];

    /// The kind's name on the wire (`"fixed"`, `"push"`, `"map"`).
    pub fn name(self) -> &'static str {
        match self {
            JobKind::Fixed => "fixed",
            JobKind::Push => "push",
            JobKind::Tune => "tune",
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
    /// Every scenario of every candidate of one generation of an auto-tune (the order of
    /// [`tune_tasks`]).
    Tune {
        /// The tune.
        spec: Spec,
        /// The generation's candidates, as the search asked for them.
        candidates: Vec<Candidate>,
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
            JobSpec::Tune { .. } => JobKind::Tune,
            JobSpec::Map { .. } => JobKind::Map,
        }
    }
}

/// One run of a tune's generation: which candidate (its place in the list), which split, which
/// scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TuneTask {
    /// Index into the generation's candidates.
    pub candidate: usize,
    /// The split.
    pub split: Split,
    /// The scenario of that split.
    pub scenario: usize,
}

/// The runs of a tune's generation in their order: for each candidate, its training scenarios,
/// then (when it asks for them) its held-out ones. Whoever assembles the rows back into
/// evaluations ([`tune_evaluations`]) reads them in this order.
pub fn tune_tasks(problem: &Problem, candidates: &[Candidate]) -> Vec<TuneTask> {
    tune::scenario_tasks(problem, candidates)
        .into_iter()
        .map(|(candidate, split, scenario)| TuneTask {
            candidate,
            split,
            scenario,
        })
        .collect()
}

/// The generation's evaluations from its rows, in [`tune_tasks`] order: each candidate's
/// scenario results combined as `biped tune` combines them (the same bits).
pub fn tune_evaluations(
    problem: &Problem,
    candidates: &[Candidate],
    rows: &[ScenarioResult],
) -> Vec<tune::Evaluation> {
    let tasks = tune::scenario_tasks(problem, candidates);
    tune::combine_tasks(problem, candidates, &tasks, rows.to_vec())
}

/// One run's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum JobRow {
    /// The fixed point (or why there is none).
    Fixed(QuickFixedPoint),
    /// One push search.
    Push(Search),
    /// One scenario of a tune's candidate.
    Tune(Box<ScenarioResult>),
    /// One sweep run: its `results.jsonl` line.
    Map(Box<RunRow>),
}

/// A tune generation's runs.
#[derive(Debug)]
pub struct TuneRunner {
    problem: Problem,
    candidates: Vec<Candidate>,
    tasks: Vec<TuneTask>,
}

/// A job's runs, built once from its spec (the expensive preparation — the walk to the settled
/// step of a push test, a sweep's expansion, a tune's objective — is shared by every run).
#[derive(Debug)]
pub enum Runner {
    /// The fixed point of a preset.
    Fixed(Box<Preset>),
    /// Push recovery, prepared.
    Push(Box<Prepared>),
    /// A tune generation.
    Tune(Box<TuneRunner>),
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
            JobSpec::Tune { spec, candidates } => {
                let problem = Problem::new(spec)?;
                let tasks = tune_tasks(&problem, candidates);
                Runner::Tune(Box::new(TuneRunner {
                    problem,
                    candidates: candidates.clone(),
                    tasks,
                }))
            }
            JobSpec::Map { sweep } => Runner::Map(Box::new(Sweep::new(sweep)?)),
        })
    }

    /// Its kind.
    pub fn kind(&self) -> JobKind {
        match self {
            Runner::Fixed(_) => JobKind::Fixed,
            Runner::Push(_) => JobKind::Push,
            Runner::Tune(_) => JobKind::Tune,
            Runner::Map(_) => JobKind::Map,
        }
    }

    /// Number of runs.
    pub fn runs(&self) -> usize {
        match self {
            Runner::Fixed(_) => 1,
            Runner::Push(p) => 2 * p.options().phases,
            Runner::Tune(t) => t.tasks.len(),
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
            Runner::Push(p) => JobRow::Push(push::search(p, index / 2, push_direction(index))?),
            Runner::Tune(t) => {
                let task = t.tasks[index];
                JobRow::Tune(Box::new(tune::evaluate_scenario(
                    &t.problem,
                    &t.candidates[task.candidate],
                    task.split,
                    task.scenario,
                )))
            }
            Runner::Map(s) => JobRow::Map(Box::new(s.run(index))),
        })
    }

    /// [`Runner::run`] of each index, in their order, the walks taken together in batches
    /// ([`crate::batch`]: a map's runs, a push test's searches, a tune's scenarios): the same
    /// rows, bit for bit. A thread (or Web Worker) hands it a share of the indices at a time.
    pub fn run_many(&self, indices: &[usize]) -> Vec<Result<JobRow, Error>> {
        let mut out: Vec<Option<Result<JobRow, Error>>> = indices.iter().map(|_| None).collect();
        let mut ids = Vec::with_capacity(indices.len());
        for (k, &index) in indices.iter().enumerate() {
            if index >= self.runs() {
                out[k] = Some(self.run(index));
            } else {
                ids.push(k);
            }
        }
        let valid: Vec<usize> = ids.iter().map(|&k| indices[k]).collect();
        let rows: Vec<Result<JobRow, Error>> = match self {
            Runner::Fixed(_) => valid.iter().map(|&i| self.run(i)).collect(),
            Runner::Push(p) => {
                let jobs: Vec<(usize, Direction)> =
                    valid.iter().map(|&i| (i / 2, push_direction(i))).collect();
                match push::search_many(p, &jobs) {
                    Ok(searches) => searches.into_iter().map(|s| Ok(JobRow::Push(s))).collect(),
                    // The searches of one batch fail together (a preparation's error): each
                    // run on its own says which.
                    Err(_) => valid.iter().map(|&i| self.run(i)).collect(),
                }
            }
            Runner::Tune(t) => {
                let tasks: Vec<(usize, Split, usize)> = valid
                    .iter()
                    .map(|&i| {
                        let task = t.tasks[i];
                        (task.candidate, task.split, task.scenario)
                    })
                    .collect();
                tune::evaluate_scenarios(&t.problem, &t.candidates, &tasks)
                    .into_iter()
                    .map(|r| Ok(JobRow::Tune(Box::new(r))))
                    .collect()
            }
            Runner::Map(s) => s
                .run_many(&valid)
                .into_iter()
                .map(|r| Ok(JobRow::Map(Box::new(r))))
                .collect(),
        };
        for (k, row) in ids.into_iter().zip(rows) {
            out[k] = Some(row);
        }
        out.into_iter()
            .map(|r| r.expect("every index has its row"))
            .collect()
    }
}

/// The direction of a push test's run `index` (`2·phase + (0 forward, 1 backward)`).
fn push_direction(index: usize) -> Direction {
    if index % 2 == 0 {
        Direction::Forward
    } else {
        Direction::Backward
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
    fn a_generation_in_scenario_runs_evaluates_as_the_cli_does() {
        let spec = Spec::parse(
            "free=kv:0.3:2;duration=2;budget=3;popsize=2;seed=3;objective=map=vdes=0.5,0.9",
            "paper",
        )
        .unwrap();
        let mut search = tune::Search::new(&spec).unwrap();
        let mut gen = 0;
        while !search.done() {
            let candidates = search.ask().unwrap();
            if candidates.is_empty() {
                break;
            }
            let job = JobSpec::Tune {
                spec: spec.clone(),
                candidates: candidates.clone(),
            };
            let r = Runner::new(&job).unwrap();
            // The runs as a worker would do them, in any order, put back in theirs.
            let mut rows: Vec<Option<ScenarioResult>> = vec![None; r.runs()];
            for i in (0..r.runs()).rev() {
                let JobRow::Tune(s) = r.run(i).unwrap() else {
                    panic!("not a tune row")
                };
                rows[i] = Some(*s);
            }
            let rows: Vec<ScenarioResult> = rows.into_iter().map(Option::unwrap).collect();
            let problem = Problem::new(&spec).unwrap();
            let evals = tune_evaluations(&problem, &candidates, &rows);
            let direct: Vec<tune::Evaluation> = candidates
                .iter()
                .map(|c| tune::evaluate(&problem, c))
                .collect();
            assert_eq!(evals, direct, "generation {gen}");
            // The same runs batched, and the candidates evaluated in one batch.
            let all: Vec<usize> = (0..r.runs()).collect();
            let batched: Vec<ScenarioResult> = r
                .run_many(&all)
                .into_iter()
                .map(|row| match row.unwrap() {
                    JobRow::Tune(s) => *s,
                    other => panic!("not a tune row: {other:?}"),
                })
                .collect();
            assert_eq!(batched, rows, "generation {gen}");
            assert_eq!(tune::evaluate_many(&problem, &candidates), direct);
            search.tell(&evals).unwrap();
            gen += 1;
        }
        assert!(gen >= 3, "start, a generation, the best's check: {gen}");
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

    /// A share of a job's runs taken together gives each run's own row, in the order asked,
    /// an index out of range its error in its place.
    #[test]
    fn runs_taken_together_are_the_runs_alone() {
        let def = SweepDef::from_map_text("amp=0,0.02,0.04;kv=1,3;duration=2").unwrap();
        let map = Runner::new(&JobSpec::Map {
            sweep: SweepDef {
                preset: Some("v=1&preset=paper".into()),
                ..def
            },
        })
        .unwrap();
        let push = Runner::new(&JobSpec::Push {
            link: "v=1&preset=flat".into(),
            options: PushOptions {
                phases: 2,
                settle_steps: 3,
                walk_after_s: 1.5,
                settled_window_s: 1.0,
                resolution_ns: 8.0,
                ..PushOptions::default()
            },
        })
        .unwrap();
        for r in [&map, &push] {
            let mut indices: Vec<usize> = (0..r.runs()).rev().collect();
            indices.insert(1, r.runs() + 3);
            let together = r.run_many(&indices);
            assert_eq!(together.len(), indices.len());
            for (&i, row) in indices.iter().zip(&together) {
                match (r.run(i), row) {
                    (Ok(a), Ok(b)) => assert_eq!(&a, b, "{:?} run {i}", r.kind()),
                    (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                    (a, b) => panic!("{:?} run {i}: alone {a:?}, together {b:?}", r.kind()),
                }
            }
            assert!(together[1].is_err());
        }
    }
}
