//! The search as an ask/tell state machine ([`Search`]) and the evaluation of one candidate
//! ([`evaluate`], or scenario by scenario with [`evaluate_scenario`] and [`combine`]).
//! Everything here is plain data (serde), so a search can stop, resume, or be driven from state
//! files by a cluster engine.

use super::cmaes::{default_population, CmaEs};
use super::objective::Split;
use super::score::ScenarioResult;
use super::spec::{tune_err, Spec};
use super::{reflect, Problem, DEFAULT_SIGMA};
use crate::error::Error;
use crate::preset::{fragment, Preset};
use crate::run;
use serde::{Deserialize, Serialize};

/// What a candidate is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CandidateKind {
    /// The start preset (generation 0; both splits).
    Start,
    /// A point the optimiser drew.
    Search,
    /// The final check of the best on both splits.
    Best,
}

/// Free parameters' values by key, in the order of the free list (a JSON object that keeps
/// that order).
#[derive(Clone, Debug, PartialEq)]
pub struct FreeValues(pub Vec<(String, f64)>);

impl Serialize for FreeValues {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for FreeValues {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = FreeValues;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object of parameter values")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut a: A,
            ) -> Result<FreeValues, A::Error> {
                let mut v = Vec::new();
                while let Some(e) = a.next_entry::<String, f64>()? {
                    v.push(e);
                }
                Ok(FreeValues(v))
            }
        }
        d.deserialize_map(V)
    }
}

/// One point to evaluate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Its index: evaluations are told back in this order.
    pub index: usize,
    /// Its generation (0 = the start).
    pub generation: usize,
    /// What it is.
    pub kind: CandidateKind,
    /// Its position in the unit box, one coordinate per free parameter.
    pub unit: Vec<f64>,
    /// The free parameters' values.
    pub values: FreeValues,
    /// Its share-link fragment: the run evaluated.
    pub link: String,
    /// Whether the held-out split is evaluated too.
    pub heldout: bool,
}

/// What one candidate came to: one line of `evaluations.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// The candidate's index.
    pub index: usize,
    /// Its generation.
    pub generation: usize,
    /// What it is.
    pub kind: CandidateKind,
    /// The free parameters' values.
    pub values: FreeValues,
    /// The training split's score in [0, 1].
    pub score: f64,
    /// The held-out split's score, where it was computed.
    pub heldout_score: Option<f64>,
    /// The share-link fragment of the run.
    pub link: String,
    /// The unit-box position.
    pub unit: Vec<f64>,
    /// Per training scenario: grade, fall, speed error, peak F_y, torso, cost of transport.
    pub scenarios: Vec<ScenarioResult>,
    /// Per held-out scenario, where computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heldout_scenarios: Option<Vec<ScenarioResult>>,
}

/// The candidate's preset, read from its link as `biped score` reads it.
fn candidate_preset(c: &Candidate) -> Result<Preset, Error> {
    run::resolve(&c.link)
}

/// Walks scenario `i` of `split` for `candidate` (one unit of work for a web worker).
pub fn evaluate_scenario(
    problem: &Problem,
    candidate: &Candidate,
    split: Split,
    i: usize,
) -> ScenarioResult {
    match candidate_preset(candidate) {
        Ok(p) => problem.objective.scenario(&p, split, i),
        Err(e) => {
            let name = problem
                .objective
                .cases(split)
                .get(i)
                .map_or("?", |c| c.name.as_str());
            ScenarioResult::invalid(name, e.to_string())
        }
    }
}

/// The evaluation of `candidate` from its scenarios' results in order (`heldout` present
/// exactly when the candidate asks for the held-out split).
pub fn combine(
    problem: &Problem,
    candidate: &Candidate,
    train: Vec<ScenarioResult>,
    heldout: Option<Vec<ScenarioResult>>,
) -> Evaluation {
    let o = &problem.objective;
    Evaluation {
        index: candidate.index,
        generation: candidate.generation,
        kind: candidate.kind,
        values: candidate.values.clone(),
        score: o.combine(Split::Train, &train).unwrap_or(0.0),
        heldout_score: heldout.as_ref().and_then(|h| o.combine(Split::Heldout, h)),
        link: candidate.link.clone(),
        unit: candidate.unit.clone(),
        scenarios: train,
        heldout_scenarios: heldout,
    }
}

/// [`evaluate_scenario`] of each task `(candidate, split, i)`, in their order, the walks taken
/// together in batches ([`crate::batch`]): the same results, bit for bit.
pub fn evaluate_scenarios(
    problem: &Problem,
    candidates: &[Candidate],
    tasks: &[(usize, Split, usize)],
) -> Vec<ScenarioResult> {
    let presets: Vec<Result<Preset, Error>> = candidates.iter().map(candidate_preset).collect();
    let mut out: Vec<Option<ScenarioResult>> = tasks.iter().map(|_| None).collect();
    let mut jobs = Vec::with_capacity(tasks.len());
    let mut ids = Vec::with_capacity(tasks.len());
    for (k, &(c, split, i)) in tasks.iter().enumerate() {
        match &presets[c] {
            Ok(p) => {
                jobs.push((p, split, i));
                ids.push(k);
            }
            Err(_) => out[k] = Some(evaluate_scenario(problem, &candidates[c], split, i)),
        }
    }
    for (k, r) in ids.into_iter().zip(problem.objective.scenarios_many(&jobs)) {
        out[k] = Some(r);
    }
    out.into_iter()
        .map(|r| r.expect("every task is evaluated"))
        .collect()
}

/// Every scenario of every candidate, as tasks `(candidate, split, i)`: by candidate, its
/// training split first, then (when it asks for it) its held-out one.
pub fn scenario_tasks(problem: &Problem, candidates: &[Candidate]) -> Vec<(usize, Split, usize)> {
    let mut tasks = Vec::new();
    for (k, c) in candidates.iter().enumerate() {
        let splits: &[Split] = if c.heldout {
            &[Split::Train, Split::Heldout]
        } else {
            &[Split::Train]
        };
        for &s in splits {
            tasks.extend((0..problem.objective.cases(s).len()).map(|i| (k, s, i)));
        }
    }
    tasks
}

/// The candidates' evaluations from the results of their [`scenario_tasks`] (in that order).
pub fn combine_tasks(
    problem: &Problem,
    candidates: &[Candidate],
    tasks: &[(usize, Split, usize)],
    results: Vec<ScenarioResult>,
) -> Vec<Evaluation> {
    let mut trains: Vec<Vec<ScenarioResult>> = vec![Vec::new(); candidates.len()];
    let mut helds: Vec<Vec<ScenarioResult>> = vec![Vec::new(); candidates.len()];
    for (&(k, s, _), r) in tasks.iter().zip(results) {
        match s {
            Split::Train => trains[k].push(r),
            Split::Heldout => helds[k].push(r),
        }
    }
    candidates
        .iter()
        .zip(trains.into_iter().zip(helds))
        .map(|(c, (train, held))| combine(problem, c, train, c.heldout.then_some(held)))
        .collect()
}

/// Evaluates candidates on one thread, their walks taken together in batches: every scenario
/// of each, then [`combine`] (the same evaluations as [`evaluate`] of each, bit for bit).
pub fn evaluate_many(problem: &Problem, candidates: &[Candidate]) -> Vec<Evaluation> {
    let tasks = scenario_tasks(problem, candidates);
    let results = evaluate_scenarios(problem, candidates, &tasks);
    combine_tasks(problem, candidates, &tasks, results)
}

/// Evaluates a candidate on one thread: every scenario in order, then [`combine`].
pub fn evaluate(problem: &Problem, candidate: &Candidate) -> Evaluation {
    let run = |split: Split| -> Vec<ScenarioResult> {
        (0..problem.objective.cases(split).len())
            .map(|i| evaluate_scenario(problem, candidate, split, i))
            .collect()
    };
    let train = run(Split::Train);
    let heldout = candidate.heldout.then(|| run(Split::Heldout));
    combine(problem, candidate, train, heldout)
}

/// Where a search is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum Phase {
    Start,
    Search,
    Final,
    Done,
}

/// One generation in the history: the best so far, the generation's own best and mean.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationStat {
    /// The generation (0 = the start).
    pub generation: usize,
    /// Evaluations of search candidates so far.
    pub evaluations: usize,
    /// Best training score so far.
    pub best_score: f64,
    /// This generation's best.
    pub generation_best: f64,
    /// This generation's mean.
    pub generation_mean: f64,
}

/// A short record of an evaluation (the start and the best).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Brief {
    /// The candidate's index.
    pub index: usize,
    /// Its generation.
    pub generation: usize,
    /// Training score.
    pub score: f64,
    /// Held-out score, once known.
    pub heldout_score: Option<f64>,
    /// The free values.
    pub values: FreeValues,
    /// The unit-box position.
    pub unit: Vec<f64>,
    /// The run's link.
    pub link: String,
}

impl Brief {
    fn of(e: &Evaluation) -> Self {
        Self {
            index: e.index,
            generation: e.generation,
            score: e.score,
            heldout_score: e.heldout_score,
            values: e.values.clone(),
            unit: e.unit.clone(),
            link: e.link.clone(),
        }
    }
}

/// What a search has found (the CLI's JSON line, `best.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TuneResult {
    /// The search is over.
    pub done: bool,
    /// The start's training score.
    pub start_score: Option<f64>,
    /// The best training score.
    pub best_score: Option<f64>,
    /// The start's held-out score.
    pub heldout_start_score: Option<f64>,
    /// The best's held-out score (after the final check).
    pub heldout_best_score: Option<f64>,
    /// Evaluations of search candidates (the budget spent; the start and the final check
    /// come on top).
    pub evaluations: usize,
    /// All evaluations told, start and final check included.
    pub evaluations_total: usize,
    /// Generations of the optimiser told.
    pub generations: usize,
    /// The best's index.
    pub best_index: Option<usize>,
    /// The best's free values.
    pub best_values: Option<FreeValues>,
    /// The best's link.
    pub best_link: Option<String>,
    /// The link that reproduces the search (start and `tune=`).
    pub tune_link: String,
}

/// The search: ask for candidates, evaluate them anywhere, tell the evaluations in index
/// order, until [`Search::done`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Search {
    spec: Spec,
    cma: CmaEs,
    phase: Phase,
    next_index: usize,
    generation: usize,
    evaluated: usize,
    told: usize,
    pending: Vec<Candidate>,
    start: Option<Brief>,
    best: Option<Brief>,
    history: Vec<GenerationStat>,
    tune_link: String,
}

impl Search {
    /// A new search (the spec checked first).
    pub fn new(spec: &Spec) -> Result<Self, Error> {
        let problem = Problem::new(spec)?;
        let n = problem.free.len();
        let mean: Vec<f64> = problem
            .free
            .iter()
            .zip(problem.start_values())
            .map(|(f, v)| f.to_unit(v).clamp(0.0, 1.0))
            .collect();
        let lambda = spec.popsize.unwrap_or_else(|| default_population(n));
        let sigma = spec.sigma.unwrap_or(DEFAULT_SIGMA);
        Ok(Self {
            spec: spec.clone(),
            cma: CmaEs::new(mean, sigma, lambda, spec.seed),
            phase: Phase::Start,
            next_index: 0,
            generation: 0,
            evaluated: 0,
            told: 0,
            pending: Vec::new(),
            start: None,
            best: None,
            history: Vec::new(),
            tune_link: problem.link(),
        })
    }

    /// The spec.
    pub fn spec(&self) -> &Spec {
        &self.spec
    }

    /// The problem it searches (checked again from the spec).
    pub fn problem(&self) -> Result<Problem, Error> {
        Problem::new(&self.spec)
    }

    /// Whether the search is over.
    pub fn done(&self) -> bool {
        self.phase == Phase::Done
    }

    /// Per generation: best so far, the generation's best and mean.
    pub fn history(&self) -> &[GenerationStat] {
        &self.history
    }

    /// The candidates to evaluate next, in index order (the same ones until they are told;
    /// none once the search is over).
    pub fn ask(&mut self) -> Result<Vec<Candidate>, Error> {
        if !self.pending.is_empty() || self.phase == Phase::Done {
            return Ok(self.pending.clone());
        }
        let problem = self.problem()?;
        if self.phase == Phase::Search && self.evaluated >= self.spec.budget {
            self.phase = Phase::Final;
        }
        self.pending = match self.phase {
            Phase::Start => {
                let values = problem.start_values();
                let u = self.cma.mean.clone();
                vec![self.candidate(&problem, 0, CandidateKind::Start, u, Some(values))?]
            }
            Phase::Search => {
                self.generation += 1;
                let left = self.spec.budget - self.evaluated;
                let ys = self.cma.ask();
                ys.into_iter()
                    .take(left)
                    .enumerate()
                    .map(|(k, y)| {
                        let u: Vec<f64> = y.iter().map(|&v| reflect(v)).collect();
                        self.candidate(&problem, k, CandidateKind::Search, u, None)
                    })
                    .collect::<Result<_, _>>()?
            }
            Phase::Final => match &self.best {
                Some(b) if b.generation > 0 => {
                    let (u, v) = (b.unit.clone(), b.values.0.iter().map(|(_, v)| *v).collect());
                    self.generation += 1;
                    vec![self.candidate(&problem, 0, CandidateKind::Best, u, Some(v))?]
                }
                _ => {
                    self.phase = Phase::Done;
                    Vec::new()
                }
            },
            Phase::Done => Vec::new(),
        };
        Ok(self.pending.clone())
    }

    /// The `k`-th candidate of the batch being asked, at unit-box point `u` (its values from
    /// `u`, or as given).
    fn candidate(
        &self,
        problem: &Problem,
        k: usize,
        kind: CandidateKind,
        u: Vec<f64>,
        values: Option<Vec<f64>>,
    ) -> Result<Candidate, Error> {
        let values = values.unwrap_or_else(|| {
            problem
                .free
                .iter()
                .zip(&u)
                .map(|(f, u)| f.from_unit(*u))
                .collect()
        });
        let link = fragment(&problem.preset(&values)?);
        let c = Candidate {
            index: self.next_index + k,
            generation: self.generation,
            kind,
            unit: u,
            values: FreeValues(
                problem
                    .free
                    .iter()
                    .zip(&values)
                    .map(|(f, v)| (f.param.key.to_string(), *v))
                    .collect(),
            ),
            link,
            heldout: kind != CandidateKind::Search,
        };
        Ok(c)
    }

    /// Takes the evaluations of the candidates asked, in index order.
    pub fn tell(&mut self, evals: &[Evaluation]) -> Result<(), Error> {
        let bad = |m: String| tune_err("tell", m);
        if self.pending.is_empty() {
            return Err(bad("no candidates are outstanding: ask first".into()));
        }
        if evals.len() != self.pending.len() {
            return Err(bad(format!(
                "{} evaluations for {} candidates",
                evals.len(),
                self.pending.len()
            )));
        }
        for (c, e) in self.pending.iter().zip(evals) {
            if c.index != e.index || c.link != e.link {
                return Err(bad(format!(
                    "evaluation {} does not belong to candidate {} (tell them in index order)",
                    e.index, c.index
                )));
            }
            if !e.score.is_finite() {
                return Err(bad(format!("evaluation {} has no finite score", e.index)));
            }
        }
        match self.phase {
            Phase::Start => {
                self.start = Some(Brief::of(&evals[0]));
                self.best = self.start.clone();
                self.phase = Phase::Search;
            }
            Phase::Search => {
                for e in evals {
                    if self.best.as_ref().is_none_or(|b| e.score > b.score) {
                        self.best = Some(Brief::of(e));
                    }
                }
                self.evaluated += evals.len();
                if evals.len() == self.cma.params.lambda {
                    let f: Vec<f64> = evals.iter().map(|e| 1.0 - e.score).collect();
                    self.cma.tell(&f);
                }
            }
            Phase::Final => {
                let e = &evals[0];
                let b = self
                    .best
                    .as_mut()
                    .ok_or_else(|| bad("no best to check".into()))?;
                if e.score.to_bits() != b.score.to_bits() {
                    return Err(bad(format!(
                        "the best's check scored {} where it had scored {}: the evaluations are not reproducible",
                        e.score, b.score
                    )));
                }
                b.heldout_score = e.heldout_score;
                self.phase = Phase::Done;
            }
            Phase::Done => {}
        }
        if matches!(self.phase, Phase::Search) || evals[0].kind == CandidateKind::Start {
            let mean = evals.iter().map(|e| e.score).sum::<f64>() / evals.len() as f64;
            let top = evals
                .iter()
                .map(|e| e.score)
                .fold(f64::NEG_INFINITY, f64::max);
            self.history.push(GenerationStat {
                generation: evals[0].generation,
                evaluations: self.evaluated,
                best_score: self.best.as_ref().map_or(top, |b| b.score),
                generation_best: top,
                generation_mean: mean,
            });
        }
        self.told += evals.len();
        self.next_index += evals.len();
        self.pending.clear();
        Ok(())
    }

    /// What the search has found so far.
    pub fn result(&self) -> TuneResult {
        TuneResult {
            done: self.done(),
            start_score: self.start.as_ref().map(|s| s.score),
            best_score: self.best.as_ref().map(|b| b.score),
            heldout_start_score: self.start.as_ref().and_then(|s| s.heldout_score),
            heldout_best_score: self.best.as_ref().and_then(|b| b.heldout_score),
            evaluations: self.evaluated,
            evaluations_total: self.told,
            generations: self.cma.generation as usize,
            best_index: self.best.as_ref().map(|b| b.index),
            best_values: self.best.as_ref().map(|b| b.values.clone()),
            best_link: self.best.as_ref().map(|b| b.link.clone()),
            tune_link: self.tune_link.clone(),
        }
    }

    /// Runs the whole search on this thread, handing each evaluation to `sink` as it is told.
    pub fn run(&mut self, mut sink: impl FnMut(&Evaluation)) -> Result<TuneResult, Error> {
        let problem = self.problem()?;
        while !self.done() {
            let cs = self.ask()?;
            if cs.is_empty() {
                break;
            }
            let evals = evaluate_many(&problem, &cs);
            self.tell(&evals)?;
            evals.iter().for_each(&mut sink);
        }
        Ok(self.result())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_search_runs_resumes_and_replays_its_best() {
        let spec = Spec::parse(
            "free=kv:0.5:2,h1:0.05:0.2;budget=6;seed=3;popsize=4;objective=map=vdes=0.5:0.9:2;duration=4",
            "paper",
        )
        .unwrap();
        let mut a = Search::new(&spec).unwrap();
        let mut lines = Vec::new();
        let r = a.run(|e| lines.push(e.clone())).unwrap();
        assert!(r.done);
        // Start, a generation of 4, one cut to 2 by the budget, the best's check (unless the
        // start stayed best).
        assert_eq!(r.evaluations, 6);
        assert_eq!(lines[0].kind, CandidateKind::Start);
        assert!(lines[0].heldout_score.is_some());
        assert_eq!(lines[1].generation, 1);
        assert_eq!(lines[5].generation, 2);
        assert!(r.best_score.unwrap() >= r.start_score.unwrap());
        for (i, e) in lines.iter().enumerate() {
            assert_eq!(e.index, i);
        }
        // The same search through a serialised state, step by step, gives the same lines.
        let mut b = Search::new(&spec).unwrap();
        let problem = b.problem().unwrap();
        let mut again = Vec::new();
        while !b.done() {
            let state = serde_json::to_string(&b).unwrap();
            b = serde_json::from_str(&state).unwrap();
            let cs = b.ask().unwrap();
            if cs.is_empty() {
                break;
            }
            let ev: Vec<Evaluation> = cs.iter().map(|c| evaluate(&problem, c)).collect();
            b.tell(&ev).unwrap();
            again.extend(ev);
        }
        assert_eq!(again, lines);
        assert_eq!(b.result(), r);
        // Told out of order: refused.
        let mut c = Search::new(&spec).unwrap();
        c.ask().unwrap();
        assert!(c.tell(&[]).is_err());
    }
}
