//! Background analyses for the tuner: a job is a kind ([`KIND_PUSH`], [`KIND_FIXED`]), a JSON
//! spec and a number of independent runs, each giving one JSON row. In the browser the
//! robustness view's Web Workers run them (`web/map-workers.js` hands out run indices of every
//! kind, the worker builds a [`Runner`] through the `AnalysisRunner` export); natively, threads
//! of a [`native::Pool`]. Either way a run is [`Runner::run`], so both give the same rows.

use biped_core::analysis::push::{self, Direction, Prepared, PushOptions};
use biped_core::analysis::stability::{self, StabilityOptions};
use biped_core::run;
use serde::Deserialize;

/// Push recovery: one run per phase and direction (index `2·phase + (0 forward, 1 backward)`),
/// each a [`push::Search`].
pub const KIND_PUSH: &str = "push";
/// The fixed point of the step-to-step map: one run, a
/// [`stability::QuickFixedPoint`].
pub const KIND_FIXED: &str = "fixed";

/// What the pool should do for one kind of job.
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// [`KIND_PUSH`] or [`KIND_FIXED`].
    pub kind: &'static str,
    /// The job's number; rows of other numbers are dropped.
    pub generation: u64,
    /// The spec (None: drop the kind's work).
    pub spec: Option<String>,
    /// Runs of the job.
    pub runs: usize,
}

impl Request {
    /// The request as the page's pool reads it.
    pub fn json(&self) -> String {
        match &self.spec {
            Some(spec) => serde_json::json!({
                "kind": self.kind, "generation": self.generation, "spec": spec, "runs": self.runs
            })
            .to_string(),
            None => serde_json::json!({
                "kind": self.kind, "generation": self.generation, "stop": true
            })
            .to_string(),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PushSpec {
    link: String,
    #[serde(default)]
    options: PushOptions,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FixedSpec {
    link: String,
}

/// One job's runs, built once from its spec.
pub enum Runner {
    /// Push recovery, prepared (the walk to the settled step and the run at each phase).
    Push(Box<Prepared>),
    /// The fixed point of a link.
    Fixed(Box<biped_core::preset::Preset>),
}

impl Runner {
    /// Builds the runner of `kind` from its JSON spec; the error says what is wrong.
    pub fn new(kind: &str, spec: &str) -> Result<Self, String> {
        match kind {
            KIND_PUSH => {
                let s: PushSpec =
                    serde_json::from_str(spec).map_err(|e| format!("push test: {e}"))?;
                let p = run::resolve(&s.link).map_err(|e| format!("push test: {e}"))?;
                let prep = push::prepare(&p, &s.options).map_err(|e| format!("push test: {e}"))?;
                Ok(Runner::Push(Box::new(prep)))
            }
            KIND_FIXED => {
                let s: FixedSpec =
                    serde_json::from_str(spec).map_err(|e| format!("fixed point: {e}"))?;
                let p = run::resolve(&s.link).map_err(|e| format!("fixed point: {e}"))?;
                Ok(Runner::Fixed(Box::new(p)))
            }
            other => Err(format!("unknown job kind '{other}'")),
        }
    }

    /// Number of runs.
    pub fn runs(&self) -> usize {
        match self {
            Runner::Push(p) => 2 * p.options().phases,
            Runner::Fixed(_) => 1,
        }
    }

    /// Run `index`: its row as JSON.
    pub fn run(&self, index: usize) -> Result<String, String> {
        if index >= self.runs() {
            return Err(format!("run {index} is out of range 0..{}", self.runs()));
        }
        match self {
            Runner::Push(p) => {
                let dir = if index % 2 == 0 {
                    Direction::Forward
                } else {
                    Direction::Backward
                };
                let s = push::search(p, index / 2, dir).map_err(|e| e.to_string())?;
                serde_json::to_string(&s).map_err(|e| e.to_string())
            }
            Runner::Fixed(p) => {
                let q = stability::fixed_point(p, &StabilityOptions::default())
                    .map_err(|e| e.to_string())?;
                serde_json::to_string(&q).map_err(|e| e.to_string())
            }
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
pub mod native {
    //! The desktop tuner's threads for a job: they pull run indices from a counter.
    use super::Runner;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::sync::{mpsc, Arc};

    /// Threads working on one job; dropping it stops them after their current run.
    pub struct Pool {
        stop: Arc<AtomicBool>,
        /// (run index, its row or why it failed).
        pub rx: mpsc::Receiver<(usize, Result<String, String>)>,
    }

    impl Pool {
        /// Builds the runner on the first thread and runs every index on up to `threads`.
        pub fn start(kind: &'static str, spec: String, threads: usize) -> Self {
            let stop = Arc::new(AtomicBool::new(false));
            let (tx, rx) = mpsc::channel();
            let st = stop.clone();
            std::thread::spawn(move || {
                let runner = match Runner::new(kind, &spec) {
                    Ok(r) => Arc::new(r),
                    Err(e) => {
                        let _ = tx.send((usize::MAX, Err(e)));
                        return;
                    }
                };
                let next = Arc::new(AtomicUsize::new(0));
                let mut handles = Vec::new();
                for _ in 0..threads.max(1) {
                    let (stop, next, runner, tx) =
                        (st.clone(), next.clone(), runner.clone(), tx.clone());
                    handles.push(std::thread::spawn(move || loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= runner.runs() || stop.load(Ordering::Relaxed) {
                            break;
                        }
                        let row = runner.run(i);
                        if stop.load(Ordering::Relaxed) || tx.send((i, row)).is_err() {
                            break;
                        }
                    }));
                }
                for h in handles {
                    let _ = h.join();
                }
            });
            Self { stop, rx }
        }
    }

    impl Drop for Pool {
        fn drop(&mut self) {
            self.stop.store(true, Ordering::Relaxed);
        }
    }

    /// Threads for background work: every core but one (the UI's).
    pub fn threads() -> usize {
        std::thread::available_parallelism().map_or(1, |n| n.get().saturating_sub(1).max(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runners_refuse_bad_specs_and_run_in_range() {
        assert!(Runner::new("nope", "{}").is_err());
        assert!(Runner::new(KIND_PUSH, "{\"link\":\"v=1&kv=abc\"}")
            .err()
            .unwrap()
            .contains("kv"));
        assert!(Runner::new(KIND_FIXED, "not json").is_err());
        let r = Runner::new(KIND_FIXED, "{\"link\":\"v=1&preset=paper\"}").unwrap();
        assert_eq!(r.runs(), 1);
        assert!(r.run(1).is_err());
        let row: serde_json::Value = serde_json::from_str(&r.run(0).unwrap()).unwrap();
        assert_eq!(row["periodic"], false);
        let q = Request {
            kind: KIND_PUSH,
            generation: 3,
            spec: None,
            runs: 0,
        };
        assert_eq!(
            q.json(),
            "{\"generation\":3,\"kind\":\"push\",\"stop\":true}"
        );
    }
}
