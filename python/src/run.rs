//! `run`: one walk with its summary (the JSON of `biped run`) and its trace as columns; the
//! parameter registry and the built-in presets.

use crate::{json_text, value_error};
use biped_core::preset::{self, builtin, builtin_names, Kind, Preset, PARAMS};
use biped_core::run;
use biped_core::trace::{Value, COLUMNS};
use pyo3::prelude::*;
use pyo3::types::PyByteArray;

/// The base of share links when none is given: the CLI's `--base-url` default (where
/// `scripts/serve.sh` serves the tuner).
pub const DEFAULT_BASE_URL: &str = "http://127.0.0.1:8080/";

/// Largest trace `run` collects in memory, bytes (beyond it, ask for `trace=False`).
const MAX_TRACE_BYTES: f64 = 4.0 * (1u64 << 30) as f64;

/// A built-in preset or link with `KEY=VALUE` overrides (and `e=…` events), checked as a whole.
pub(crate) fn preset_of(link: &str, sets: &[String]) -> PyResult<Preset> {
    run::preset_with(link, sets).map_err(value_error)
}

/// One column of the trace as it comes back: numbers as little-endian f64 bytes, flags as one
/// byte 0/1, the support leg as one byte (0 right, 1 left).
enum Column {
    Num(Vec<f64>),
    Flag(Vec<u8>),
    Side(Vec<u8>),
}

impl Column {
    fn for_value(v: Value, cap: usize) -> Self {
        match v {
            Value::Num(_) => Column::Num(Vec::with_capacity(cap)),
            Value::Flag(_) => Column::Flag(Vec::with_capacity(cap)),
            Value::Side(_) => Column::Side(Vec::with_capacity(cap)),
        }
    }

    fn push(&mut self, v: Value) {
        match (self, v) {
            (Column::Num(c), Value::Num(x)) => c.push(x),
            (Column::Flag(c), Value::Flag(b)) => c.push(b as u8),
            (Column::Side(c), Value::Side(s)) => c.push(s.index() as u8),
            // A column's kind is fixed by its definition in trace.rs.
            _ => {}
        }
    }

    fn kind(&self) -> &'static str {
        match self {
            Column::Num(_) => "f8",
            Column::Flag(_) => "bool",
            Column::Side(_) => "side",
        }
    }

    fn bytes(&self) -> Vec<u8> {
        match self {
            Column::Num(c) => c.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Column::Flag(c) | Column::Side(c) => c.clone(),
        }
    }
}

/// What the Python layer gets back from `run`: `biped run`'s JSON and the trace's columns as
/// `(name, kind, bytes)`.
type RunOutput<'py> = (
    String,
    Vec<(&'static str, &'static str, Bound<'py, PyByteArray>)>,
);

/// One walk of `link` (a built-in preset or a share link) with `sets` applied, for `duration`
/// seconds (default: the link's stop time, else 20). Returns the JSON `biped run` prints and,
/// with `trace`, every column of `trace.csv`.
#[pyfunction]
#[pyo3(name = "run", signature = (link="paper", duration=None, sets=Vec::new(), trace=true, base_url=DEFAULT_BASE_URL))]
pub fn run_walk<'py>(
    py: Python<'py>,
    link: &str,
    duration: Option<f64>,
    sets: Vec<String>,
    trace: bool,
    base_url: &str,
) -> PyResult<RunOutput<'py>> {
    let p = preset_of(link, &sets)?;
    let d = run::duration(&p, duration).map_err(value_error)?;
    let rows = (d / p.control.control_dt).round();
    if trace && rows * (COLUMNS.len() * 8) as f64 > MAX_TRACE_BYTES {
        return Err(value_error(format!(
            "a {d}-s trace has {rows} rows, over {} GiB in memory: pass trace=False for the summary alone",
            MAX_TRACE_BYTES / (1u64 << 30) as f64
        )));
    }
    let (json, columns) = py.detach(|| walk(&p, d, trace, rows as usize, base_url))?;
    let out = columns
        .iter()
        .zip(COLUMNS)
        .map(|(c, def)| (def.name, c.kind(), PyByteArray::new(py, &c.bytes())))
        .collect();
    Ok((json, out))
}

/// The walk itself, without the GIL.
fn walk(
    p: &Preset,
    d: f64,
    trace: bool,
    rows: usize,
    base_url: &str,
) -> PyResult<(String, Vec<Column>)> {
    let mut columns: Vec<Column> = Vec::new();
    let walker = run::walk(p, d, |s| {
        if !trace {
            return;
        }
        if columns.is_empty() {
            columns = COLUMNS
                .iter()
                .map(|c| Column::for_value((c.value)(s), rows))
                .collect();
        }
        for (col, def) in columns.iter_mut().zip(COLUMNS) {
            col.push((def.value)(s));
        }
    })
    .map_err(value_error)?;
    let json = biped_core::run::summary_json(&walker.summary(), d, p, base_url);
    Ok((json_text(&json), columns))
}

/// `(name, unit, meaning)` of every column of `trace.csv`, in order.
#[pyfunction]
pub fn trace_columns() -> Vec<(&'static str, &'static str, &'static str)> {
    COLUMNS
        .iter()
        .map(|c| (c.name, c.unit, c.meaning))
        .collect()
}

/// The parameter registry as JSON: key, group, symbol, unit, range (or choices), the `paper`
/// preset's default, live or reset, the paper's equation, meaning.
#[pyfunction]
pub fn params() -> String {
    let base = builtin("paper").unwrap_or_else(|| unreachable!("the paper preset is built in"));
    let rows: Vec<serde_json::Value> = PARAMS
        .iter()
        .map(|p| {
            let kind = match p.kind {
                Kind::Real => "real",
                Kind::Int => "int",
                Kind::Bool => "bool",
                Kind::Choice(_) => "choice",
            };
            let choices = match p.kind {
                Kind::Choice(names) => serde_json::json!(names),
                _ => serde_json::Value::Null,
            };
            let default = if p.key == "until" && base.until.is_none() {
                serde_json::Value::Null
            } else {
                serde_json::json!(p.format(base.get(p)))
            };
            serde_json::json!({
                "key": p.key,
                "group": p.group,
                "symbol": p.label,
                "unit": p.unit,
                "kind": kind,
                "min": p.min,
                "max": p.max,
                "choices": choices,
                "default": default,
                "applies": if p.live { "live" } else { "reset" },
                "eq": p.eq,
                "doc": p.doc,
            })
        })
        .collect();
    json_text(&serde_json::Value::Array(rows))
}

/// The value of parameter `key` in `link` with `sets` applied, as links write it ("steps" for
/// the terrain of `rough-steps`, "0.7" for `vdes` of `paper`).
#[pyfunction]
#[pyo3(signature = (link, key, sets=Vec::new()))]
pub fn value(link: &str, key: &str, sets: Vec<String>) -> PyResult<String> {
    let p = preset_of(link, &sets)?;
    let param = preset::param_or_err(key).map_err(value_error)?;
    Ok(param.format(p.get(param)))
}

/// Names of the built-in presets.
#[pyfunction]
pub fn presets() -> Vec<&'static str> {
    builtin_names()
}

/// The share link of `link` with `sets` applied (what `biped link` prints).
#[pyfunction]
#[pyo3(signature = (link="paper", sets=Vec::new(), base_url=DEFAULT_BASE_URL))]
pub fn link(link: &str, sets: Vec<String>, base_url: &str) -> PyResult<String> {
    let p = preset_of(link, &sets)?;
    Ok(preset::link(base_url, &p))
}
