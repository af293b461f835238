//! The studies of the CLI from Python: `sweep` (the rows of `results.jsonl` and the CLI's
//! summary line), `push_recovery` and `stability` (the JSON their commands print). Each runs
//! without the GIL; sweeps and push searches on a rayon pool.

use crate::run::preset_of;
use crate::{json_text, value_error};
use biped_core::analysis::push::{self, Direction, PushOptions};
use biped_core::analysis::stability::{self, StabilityOptions};
use biped_core::preset::fragment;
use biped_core::sweep::{Sweep, SweepDef};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::time::Instant;

/// A rayon pool of `jobs` threads (default: every core).
pub(crate) fn pool(jobs: Option<usize>) -> PyResult<rayon::ThreadPool> {
    let jobs = match jobs {
        Some(0) => return Err(value_error("jobs = 0: give at least one thread")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| value_error(format!("cannot start {jobs} threads: {e}")))
}

/// A robustness sweep from its definition as JSON (the `SweepDef` the CLI, the browser and the
/// `map=` link share: `{"preset": …, "axes": [{"key": "kv", "lo": 0, "hi": 2, "n": 5}], "seeds":
/// 3, "duration": 10, …}`), with `sets` applied to the base preset as `--set` does. Returns
/// `{runs, cells, valid, successes, success_fraction, fingerprint, jobs, wall_s, rows}` with the
/// rows of `results.jsonl` in run order.
#[pyfunction]
#[pyo3(signature = (spec, sets=Vec::new(), jobs=None))]
pub fn sweep(
    py: Python<'_>,
    spec: &str,
    sets: Vec<String>,
    jobs: Option<usize>,
) -> PyResult<String> {
    let t0 = Instant::now();
    let mut def: SweepDef =
        serde_json::from_str(spec).map_err(|e| value_error(format!("sweep definition: {e}")))?;
    let base = preset_of(def.preset.as_deref().unwrap_or("paper"), &sets)?;
    def.preset = Some(fragment(&base));
    def.duration = def.duration.or(base.until);
    let sweep = Sweep::new(&def).map_err(value_error)?;
    let pool = pool(jobs)?;
    let threads = pool.current_num_threads();
    let rows = py.detach(|| {
        pool.install(|| {
            (0..sweep.runs())
                .into_par_iter()
                .map(|r| sweep.run(r))
                .collect::<Vec<_>>()
        })
    });
    let valid = rows.iter().filter(|r| r.outcome.valid).count();
    let successes = rows.iter().filter(|r| r.outcome.success).count();
    let json = serde_json::json!({
        "runs": sweep.runs(),
        "cells": sweep.cells(),
        "valid": valid,
        "successes": successes,
        "success_fraction": (valid > 0).then(|| successes as f64 / valid as f64),
        "wall_s": t0.elapsed().as_secs_f64(),
        "jobs": threads,
        "fingerprint": sweep.fingerprint(),
        "definition": sweep.definition(),
        "rows": rows.iter().map(row_line).collect::<PyResult<Vec<_>>>()?,
    });
    Ok(json_text(&json))
}

/// A row as its line of `results.jsonl` has it (with the checksum the CLI writes).
fn row_line(r: &biped_core::sweep::RunRow) -> PyResult<serde_json::Value> {
    let body = serde_json::to_string(r).map_err(value_error)?;
    serde_json::from_str(&biped_core::sweep::with_checksum(&body)).map_err(value_error)
}

/// Push recovery (`biped push-recovery`): `options` is `PushOptions` as JSON (`phases`,
/// `duration_s`, `tolerance_mps`, `settle_steps`, `walk_after_s`, `settled_window_s`,
/// `resolution_ns`; each defaults). Returns the report as JSON, with `wall_s`.
#[pyfunction]
#[pyo3(signature = (link="paper", sets=Vec::new(), options="{}", jobs=None))]
pub fn push_recovery(
    py: Python<'_>,
    link: &str,
    sets: Vec<String>,
    options: &str,
    jobs: Option<usize>,
) -> PyResult<String> {
    let t0 = Instant::now();
    let p = preset_of(link, &sets)?;
    let opts: PushOptions =
        serde_json::from_str(options).map_err(|e| value_error(format!("push options: {e}")))?;
    opts.validate().map_err(value_error)?;
    let pool = pool(jobs)?;
    let report = py.detach(|| {
        let prep = push::prepare(&p, &opts)?;
        let jobs: Vec<(usize, Direction)> = (0..opts.phases)
            .flat_map(|i| [(i, Direction::Forward), (i, Direction::Backward)])
            .collect();
        let searches = pool.install(|| {
            jobs.par_iter()
                .map(|&(i, d)| push::search(&prep, i, d))
                .collect::<Result<Vec<_>, _>>()
        })?;
        push::report(&prep, &searches)
    });
    let report = report.map_err(value_error)?;
    with_wall(serde_json::to_value(&report).map_err(value_error)?, t0)
}

/// Step-to-step stability (`biped stability`) with the CLI's settings by their core names.
/// Returns the report as JSON, with `wall_s`.
#[pyfunction]
#[pyo3(name = "stability", signature = (link="flat", sets=Vec::new(), settle_steps=None, basin_steps=None, basin_tol_mps=None, spread_duration_s=None))]
pub fn stability_report(
    py: Python<'_>,
    link: &str,
    sets: Vec<String>,
    settle_steps: Option<usize>,
    basin_steps: Option<usize>,
    basin_tol_mps: Option<f64>,
    spread_duration_s: Option<f64>,
) -> PyResult<String> {
    let t0 = Instant::now();
    let p = preset_of(link, &sets)?;
    let d = StabilityOptions::default();
    let opts = StabilityOptions {
        settle_steps: settle_steps.unwrap_or(d.settle_steps),
        basin_steps: basin_steps.unwrap_or(d.basin_steps),
        basin_tol_mps: basin_tol_mps.unwrap_or(d.basin_tol_mps),
        spread_duration_s: spread_duration_s.unwrap_or(d.spread_duration_s),
        ..d
    };
    let report = py
        .detach(|| stability::analyse(&p, &opts))
        .map_err(value_error)?;
    with_wall(serde_json::to_value(&report).map_err(value_error)?, t0)
}

fn with_wall(mut json: serde_json::Value, t0: Instant) -> PyResult<String> {
    if let Some(o) = json.as_object_mut() {
        o.insert("wall_s".into(), t0.elapsed().as_secs_f64().into());
    }
    Ok(json_text(&json))
}
