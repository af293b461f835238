//! The tuner's background work, one job system for every kind: the robustness map
//! ([`map`]), the push test ([`push_test`]), the live return map's fixed point
//! ([`return_map`]), the auto-tune ([`tune`]). No UI here (the windows are `ui::views`), no simulation of its own: a job is a core
//! [`JobSpec`] whose runs the core's [`biped_core::jobs::Runner`] computes — in the page's Web
//! Workers (a core-only WebAssembly module, `web/job-workers.js`) or on the desktop's threads
//! ([`pool`]) — and each kind keeps its job in a [`Slot`]: the generation that tells a current
//! row from a stale one, the rows by run index, the notices, the request the page's pool polls,
//! cancellation.
//!
//! The page's protocol is the same for every kind: `job_request()` answers the next
//! [`Request`] as JSON (`{"kind", "generation", "spec", "runs"}` or `{"kind", "generation",
//! "stop": true}`), the pool answers with `job_row(kind, generation, index, row)` and
//! `job_failed(kind, generation, message)`.

pub mod map;
#[cfg(not(target_arch = "wasm32"))]
pub mod pool;
pub mod push_test;
pub mod return_map;
pub mod tune;

use crate::app::error::AppError;
use biped_core::jobs::{JobKind, JobSpec};
use serde::de::DeserializeOwned;

/// What the page's worker pool should do for one kind.
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// Which kind.
    pub kind: JobKind,
    /// The job's number; rows of other numbers are stale.
    pub generation: u64,
    /// The job (`None`: drop the kind's work).
    pub spec: Option<JobSpec>,
    /// Its number of runs.
    pub runs: usize,
}

impl Request {
    /// The request as the page's pool reads it.
    pub fn json(&self) -> String {
        match &self.spec {
            Some(spec) => serde_json::json!({
                "kind": self.kind.name(), "generation": self.generation, "spec": spec,
                "runs": self.runs,
            })
            .to_string(),
            None => serde_json::json!({
                "kind": self.kind.name(), "generation": self.generation, "stop": true
            })
            .to_string(),
        }
    }
}

/// A row as it came (the exact text, e.g. a `results.jsonl` line) and as read.
#[derive(Clone, Debug)]
pub struct Row<R> {
    /// The JSON text.
    pub text: String,
    /// Its content.
    pub value: R,
}

/// What [`Slot::poll`] took from the desktop's threads.
#[derive(Clone, Debug, PartialEq)]
pub enum Polled {
    /// The row of this run came in.
    Row(usize),
    /// A run or the spec failed: why.
    Failed(String),
}

/// One kind's job: at most one at a time; a new one replaces the old, whose rows are dropped
/// from then on (queued runs are cancelled, a run in progress is discarded).
pub struct Slot<R> {
    kind: JobKind,
    generation: u64,
    /// The job being computed (or done) has this generation; 0 when stopped before it finished.
    current: u64,
    rows: Vec<Option<Row<R>>>,
    done: usize,
    request: Option<Request>,
    started_s: f64,
    /// When the last row came (or the job started).
    last_s: f64,
    finished_s: Option<f64>,
    /// Problems with the job: a refused spec, failed runs or workers.
    pub notices: Vec<String>,
    /// Compute on the desktop's threads (off in unit tests, which feed rows by hand; the
    /// browser's workers ignore it).
    pub threads: bool,
    #[cfg(not(target_arch = "wasm32"))]
    pool: Option<pool::Pool>,
}

impl<R: DeserializeOwned> Slot<R> {
    /// An empty slot of `kind`.
    pub fn new(kind: JobKind) -> Self {
        Self {
            kind,
            generation: 0,
            current: 0,
            rows: Vec::new(),
            done: 0,
            request: None,
            started_s: 0.0,
            last_s: 0.0,
            finished_s: None,
            notices: Vec::new(),
            threads: true,
            #[cfg(not(target_arch = "wasm32"))]
            pool: None,
        }
    }

    /// Starts `spec` with `runs` runs at time `now` (s), replacing the job before it.
    pub fn start(&mut self, spec: JobSpec, runs: usize, now: f64) {
        self.stop();
        self.notices.clear();
        self.current = self.generation;
        self.rows = (0..runs).map(|_| None).collect();
        self.done = 0;
        self.started_s = now;
        self.last_s = now;
        self.finished_s = (runs == 0).then_some(now);
        #[cfg(not(target_arch = "wasm32"))]
        if self.threads && runs > 0 {
            self.pool = Some(pool::Pool::start(spec.clone(), runs, pool::threads()));
        }
        self.request = Some(Request {
            kind: self.kind,
            generation: self.generation,
            spec: Some(spec),
            runs,
        });
    }

    /// Drops the job's work (its rows so far stay readable).
    pub fn stop(&mut self) {
        self.generation += 1;
        self.request = Some(Request {
            kind: self.kind,
            generation: self.generation,
            spec: None,
            runs: 0,
        });
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.pool = None;
        }
        if self.finished_s.is_none() {
            self.current = 0;
        }
    }

    /// Forgets the job and its rows.
    pub fn clear(&mut self) {
        self.stop();
        self.rows.clear();
        self.done = 0;
        self.finished_s = None;
        self.notices.clear();
    }

    /// The page's next instruction for this kind, once.
    pub fn take_request(&mut self) -> Option<Request> {
        self.request.take()
    }

    /// Whether `generation` is the job being computed.
    pub fn is_current(&self, generation: u64) -> bool {
        generation != 0 && generation == self.current && generation == self.generation
    }

    /// The row of run `index` of job `generation`, as JSON. A row of another job is dropped;
    /// one that does not read is dropped with a notice. Returns whether it was taken.
    pub fn add_row(&mut self, generation: u64, index: usize, text: &str, now: f64) -> bool {
        if !self.is_current(generation) || index >= self.rows.len() || self.rows[index].is_some() {
            return false;
        }
        match serde_json::from_str::<R>(text) {
            Ok(value) => {
                self.rows[index] = Some(Row {
                    text: text.to_string(),
                    value,
                });
                self.done += 1;
                self.last_s = now;
                if self.done == self.rows.len() {
                    self.finished_s = Some(now);
                    #[cfg(not(target_arch = "wasm32"))]
                    {
                        self.pool = None;
                    }
                }
                true
            }
            Err(e) => {
                self.notices.push(
                    AppError::job(self.kind, format!("a worker sent an unreadable row: {e}"))
                        .to_string(),
                );
                false
            }
        }
    }

    /// Run(s) of job `generation` failed (`message` says how): a notice when it is the current
    /// job. Returns whether it was.
    pub fn failed(&mut self, generation: u64, message: &str) -> bool {
        if !self.is_current(generation) && generation != 0 {
            return false;
        }
        self.notices
            .push(AppError::job(self.kind, message).to_string());
        generation != 0
    }

    /// Once a frame: the desktop threads' rows and failures, taken as the page's would be.
    /// Returns what came of the current job (its owner decides whether it goes on after a
    /// failure).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn poll(&mut self, now: f64) -> Vec<Polled> {
        let mut out = Vec::new();
        let got: Vec<pool::Outcome> = match &self.pool {
            Some(p) => p.outcomes(),
            None => Vec::new(),
        };
        let g = self.generation;
        for o in got {
            match o {
                pool::Outcome::Row { index, text } => {
                    if self.add_row(g, index, &text, now) {
                        out.push(Polled::Row(index));
                    }
                }
                pool::Outcome::Failed { message, .. } => {
                    if self.failed(g, &message) {
                        out.push(Polled::Failed(message));
                    }
                }
            }
        }
        out
    }

    /// In the browser the rows come from the page's workers (job_row), never from a poll.
    #[cfg(target_arch = "wasm32")]
    pub fn poll(&mut self, _now: f64) -> Vec<Polled> {
        Vec::new()
    }

    /// The generation of the job being computed (0: none, or stopped before it finished).
    pub fn job_generation(&self) -> u64 {
        self.current
    }

    /// Runs are still coming in.
    pub fn running(&self) -> bool {
        self.current != 0 && self.current == self.generation && self.finished_s.is_none()
    }

    /// Runs of the job.
    pub fn total(&self) -> usize {
        self.rows.len()
    }

    /// Runs done.
    pub fn done(&self) -> usize {
        self.done
    }

    /// The row of run `i`, once in.
    pub fn row(&self, i: usize) -> Option<&Row<R>> {
        self.rows.get(i).and_then(Option::as_ref)
    }

    /// Every run's row so far, by index.
    pub fn rows(&self) -> &[Option<Row<R>>] {
        &self.rows
    }

    /// Seconds the job has taken: to now while it runs, to its last row once done or stopped
    /// (a stopped job's clock stops with it).
    pub fn took_s(&self, now: f64) -> f64 {
        if self.running() {
            now - self.started_s
        } else {
            self.finished_s.unwrap_or(self.last_s) - self.started_s
        }
    }

    /// Seconds from the start to the last row, once done.
    pub fn elapsed_s(&self) -> Option<f64> {
        self.finished_s.map(|f| f - self.started_s)
    }

    /// The threads the desktop computes on (0 in the browser, whose pool reports its own).
    pub fn threads(&self) -> usize {
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(p) = &self.pool {
            return p.threads;
        }
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_of_the_current_job_only_and_in_their_place() {
        let mut s: Slot<serde_json::Value> = Slot::new(JobKind::Fixed);
        s.threads = false;
        let spec = JobSpec::Fixed {
            link: "v=1&preset=flat".into(),
        };
        s.start(spec.clone(), 2, 1.0);
        let r = s.take_request().unwrap();
        assert_eq!(r.runs, 2);
        assert!(r.json().contains("\"kind\":\"fixed\""), "{}", r.json());
        let g = r.generation;
        assert!(s.running());
        assert!(!s.add_row(g + 1, 0, "{}", 1.1), "another job's row");
        assert!(!s.add_row(g, 5, "{}", 1.1), "out of range");
        assert!(!s.add_row(g, 0, "not json", 1.1));
        assert_eq!(s.notices.len(), 1, "{:?}", s.notices);
        assert!(s.add_row(g, 1, "{\"a\":1}", 1.2));
        assert!(!s.add_row(g, 1, "{\"a\":2}", 1.2), "a run counts once");
        assert!(s.add_row(g, 0, "{\"a\":0}", 1.5));
        assert!(!s.running());
        assert_eq!(s.elapsed_s(), Some(0.5));
        assert_eq!(s.row(1).unwrap().text, "{\"a\":1}");
        // A new job replaces it; the old one's rows are stale from then on.
        s.start(spec, 1, 2.0);
        let g2 = s.take_request().unwrap().generation;
        assert!(g2 > g);
        assert!(!s.add_row(g, 0, "{}", 2.1));
        s.stop();
        let stop = s.take_request().unwrap();
        assert!(stop.json().contains("\"stop\":true"));
        assert!(!s.running());
        assert!(!s.add_row(g2, 0, "{}", 2.2), "a stopped job takes no rows");
    }
}
