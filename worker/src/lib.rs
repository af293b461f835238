//! The core alone, as the WebAssembly module the tuner's Web Workers load (`web/job-worker.js`)
//! and the Node.js check runs: no egui, no wgpu, no plotters, so a worker instantiates a fraction
//! of the app's module.
//!
//! - [`JobRunner`]: one background job ([`biped_core::jobs::JobSpec`] as JSON) and its runs, each
//!   row the JSON the desktop's threads send for the same run — the same bytes;
//! - [`core_run`], [`core_csv`], [`core_version`]: a run of a link, as `biped run` prints its
//!   summary and writes its `trace.csv` (the Node.js check compares them with the native CLI).
#![forbid(unsafe_code)]

use biped_core::jobs::{JobSpec, Runner};
use biped_core::preset::Preset;
use biped_core::run;
use biped_core::trace::{csv_header, csv_row};
use wasm_bindgen::prelude::*;

/// A job's runs, built once from its spec.
#[wasm_bindgen]
#[derive(Debug)]
pub struct JobRunner {
    runner: Runner,
}

#[wasm_bindgen]
impl JobRunner {
    /// Builds the job from its JSON spec (`{"kind": "map", "sweep": {…}}`, `{"kind": "push",
    /// "link": …, "options": {…}}`, `{"kind": "fixed", "link": …}`); throws the reason as a
    /// string.
    #[wasm_bindgen(constructor)]
    pub fn new(spec: &str) -> Result<JobRunner, JsValue> {
        Self::from_json(spec).map_err(|e| JsValue::from_str(&e))
    }

    /// Number of runs.
    pub fn runs(&self) -> usize {
        self.runner.runs()
    }

    /// Run `index`: its row as JSON; throws the reason as a string.
    pub fn run(&self, index: usize) -> Result<String, JsValue> {
        self.run_json(index).map_err(|e| JsValue::from_str(&e))
    }
}

impl JobRunner {
    /// [`JobRunner::new`] with the reason as text (the edge to JavaScript, whose errors are
    /// strings).
    pub fn from_json(spec: &str) -> Result<Self, String> {
        let spec: JobSpec =
            serde_json::from_str(spec).map_err(|e| format!("not a job spec: {e}"))?;
        Runner::new(&spec)
            .map(|runner| Self { runner })
            .map_err(|e| e.to_string())
    }

    /// [`JobRunner::run`] with the reason as text.
    pub fn run_json(&self, index: usize) -> Result<String, String> {
        let row = self.runner.run(index).map_err(|e| e.to_string())?;
        serde_json::to_string(&row).map_err(|e| e.to_string())
    }
}

/// Runs `link` for `duration` seconds in the core alone; returns the summary as JSON, or
/// `{"error": …}` naming every rejected part of the link. A comparison link (`a=…`) runs both
/// and returns `{"a": …, "b": …, "compare": …}`, as `biped run` prints it.
#[wasm_bindgen]
pub fn core_run(link: &str, duration: f64) -> String {
    let out = match run::resolve_pair(link) {
        Ok((b, Some(a))) => compare_runs(&a, &b, duration),
        Ok((p, None)) => walk(&p, duration, false).map(|(summary, _)| summary),
        Err(e) => Err(e.to_string()),
    };
    out.unwrap_or_else(|e| serde_json::json!({ "error": e }).to_string())
}

/// As [`core_run`], but returns the trace in `trace.csv` columns (or `error: …`).
#[wasm_bindgen]
pub fn core_csv(link: &str, duration: f64) -> String {
    let out = run::resolve(link)
        .map_err(|e| e.to_string())
        .and_then(|p| walk(&p, duration, true));
    match out {
        Ok((_, csv)) => csv,
        Err(e) => format!("error: {e}"),
    }
}

/// Version of the core.
#[wasm_bindgen]
pub fn core_version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// The duration of a run: `duration` when positive, else the link's stop time, else the
/// default.
fn duration_of(p: &Preset, duration: f64) -> Result<f64, String> {
    let explicit = (duration > 0.0).then_some(duration);
    run::duration(p, explicit).map_err(|e| e.to_string())
}

/// Both runs of a comparison and their A/B table, as JSON.
fn compare_runs(a: &Preset, b: &Preset, duration: f64) -> Result<String, String> {
    let one = |p: &Preset| {
        let d = duration_of(p, duration)?;
        run::walk(p, d, |_| {})
            .map(|w| w.summary())
            .map_err(|e| e.to_string())
    };
    let (sa, sb) = (one(a)?, one(b)?);
    Ok(serde_json::json!({
        "a": sa,
        "b": sb,
        "compare": biped_core::compare::compare(&sa, &sb),
    })
    .to_string())
}

/// The core's run of `p`: the summary as JSON and, if asked, the trace.
fn walk(p: &Preset, duration: f64, want_csv: bool) -> Result<(String, String), String> {
    let d = duration_of(p, duration)?;
    let mut csv = if want_csv {
        csv_header()
    } else {
        String::new()
    };
    let w = run::walk(p, d, |s| {
        if want_csv {
            csv_row(&mut csv, s);
        }
    })
    .map_err(|e| e.to_string())?;
    let summary = serde_json::to_string(&w.summary()).map_err(|e| e.to_string())?;
    Ok((summary, csv))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rows_json_is_the_cores_row_and_bad_specs_are_refused() {
        let spec = r#"{"kind":"fixed","link":"v=1&preset=paper"}"#;
        let r = JobRunner::from_json(spec).unwrap();
        assert_eq!(r.runs(), 1);
        let direct = Runner::new(&serde_json::from_str(spec).unwrap()).unwrap();
        assert_eq!(
            r.run_json(0).unwrap(),
            serde_json::to_string(&direct.run(0).unwrap()).unwrap()
        );
        assert!(r.run_json(1).unwrap_err().contains("out of range"));
        assert!(JobRunner::from_json("{}")
            .unwrap_err()
            .contains("not a job spec"));
        assert!(
            JobRunner::from_json(r#"{"kind":"fixed","link":"v=1&kv=x"}"#)
                .unwrap_err()
                .contains("kv")
        );
    }

    #[test]
    fn a_run_prints_the_summary_or_the_error() {
        let s: serde_json::Value = serde_json::from_str(&core_run("paper", 1.0)).unwrap();
        assert!(s["trace_hash"].is_string(), "{s}");
        let e: serde_json::Value = serde_json::from_str(&core_run("v=1&kv=x", 1.0)).unwrap();
        assert!(e["error"].as_str().unwrap().contains("kv"));
        assert!(core_csv("paper", 0.01).starts_with("time_s,"));
    }
}
