//! Auto-tune from Python: `tune` (the search of `biped tune`, its printed JSON with every
//! evaluation as `rows`) and `score` (`biped score`'s JSON). The walks run without the GIL on a
//! rayon pool, one task per scenario of each candidate, in the core's task order
//! (`jobs::tune_tasks`), so the evaluations are the CLI's bit for bit for any number of threads.

use crate::run::preset_of;
use crate::studies::pool;
use crate::{json_text, value_error};
use biped_core::jobs::{tune_evaluations, tune_tasks};
use biped_core::preset::fragment;
use biped_core::tune::{
    evaluate_scenario, Evaluation, Objective, ScenarioResult, Search, Spec, Split,
};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::time::Instant;

/// The search `spec` (the text of a link's `tune=` part: `free=kv,h1:0.06:0.2;budget=40;
/// seed=1;objective=rough`, the objective last) from `link` with `sets`. Returns `biped tune`'s
/// JSON (`start_score`, `best_score`, `heldout_start_score`, `heldout_best_score`,
/// `evaluations`, `best_link`, `tune_link`, …, `seconds`) with `rows`: every evaluation as a line
/// of `evaluations.jsonl`.
#[pyfunction]
#[pyo3(signature = (spec, link="paper", sets=Vec::new(), jobs=None))]
pub fn tune(
    py: Python<'_>,
    spec: &str,
    link: &str,
    sets: Vec<String>,
    jobs: Option<usize>,
) -> PyResult<String> {
    let t0 = Instant::now();
    let start = fragment(&preset_of(link, &sets)?);
    let spec = Spec::parse(spec, &start).map_err(value_error)?;
    let mut search = Search::new(&spec).map_err(value_error)?;
    let problem = search.problem().map_err(value_error)?;
    let pool = pool(jobs)?;
    let rows = py.detach(|| -> Result<Vec<Evaluation>, biped_core::error::Error> {
        let mut all = Vec::new();
        loop {
            let cs = search.ask()?;
            if cs.is_empty() {
                return Ok(all);
            }
            let tasks = tune_tasks(&problem, &cs);
            let results: Vec<ScenarioResult> = pool.install(|| {
                tasks
                    .par_iter()
                    .map(|t| evaluate_scenario(&problem, &cs[t.candidate], t.split, t.scenario))
                    .collect()
            });
            let evals = tune_evaluations(&problem, &cs, &results);
            search.tell(&evals)?;
            all.extend(evals);
        }
    });
    let rows = rows.map_err(value_error)?;
    let mut json = serde_json::to_value(search.result()).map_err(value_error)?;
    if let Some(o) = json.as_object_mut() {
        o.insert("seconds".into(), t0.elapsed().as_secs_f64().into());
        o.insert(
            "rows".into(),
            serde_json::to_value(&rows).map_err(value_error)?,
        );
    }
    Ok(json_text(&json))
}

/// An objective's score of `link` with `sets` (`biped score`): `score`, `heldout_score`,
/// `objective`, `duration_s`, `preset`, `scenarios`, `heldout_scenarios`, `seconds`.
#[pyfunction]
#[pyo3(signature = (link, objective, sets=Vec::new(), duration=None, jobs=None))]
pub fn score(
    py: Python<'_>,
    link: &str,
    objective: &str,
    sets: Vec<String>,
    duration: Option<f64>,
    jobs: Option<usize>,
) -> PyResult<String> {
    let t0 = Instant::now();
    let preset = preset_of(link, &sets)?;
    let objective = Objective::new(objective.trim(), &preset, duration).map_err(value_error)?;
    let pool = pool(jobs)?;
    let (train, held) = py.detach(|| {
        let split = |s: Split| -> Vec<ScenarioResult> {
            pool.install(|| {
                (0..objective.cases(s).len())
                    .into_par_iter()
                    .map(|i| objective.scenario(&preset, s, i))
                    .collect()
            })
        };
        (split(Split::Train), split(Split::Heldout))
    });
    let json = serde_json::json!({
        "score": objective.combine(Split::Train, &train),
        "heldout_score": objective.combine(Split::Heldout, &held),
        "objective": objective.name(),
        "duration_s": objective.duration(),
        "preset": fragment(&preset),
        "scenarios": train,
        "heldout_scenarios": held,
        "seconds": t0.elapsed().as_secs_f64(),
    });
    Ok(json_text(&json))
}
