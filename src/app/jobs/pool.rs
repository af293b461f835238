//! The desktop tuner's threads for one job, the native twin of the page's Web Workers: the
//! runner is built once, the threads pull run indices from a counter and send each row back as
//! the same JSON text a worker would. Dropping the pool stops it after the runs in progress.

use biped_core::jobs::{JobSpec, Runner};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};

/// What a thread sends back.
#[derive(Debug)]
pub enum Outcome {
    /// Run `index`'s row, as JSON.
    Row {
        /// The run.
        index: usize,
        /// Its row.
        text: String,
    },
    /// The job's spec or run `index` (`None`: the spec) was refused.
    Failed {
        /// The run, if one.
        index: Option<usize>,
        /// Why.
        message: String,
    },
}

/// Runs a thread takes at a time: one batch of the core's lanes.
const CHUNK: usize = biped_core::batch::LANES;

/// Threads working on one job.
pub struct Pool {
    stop: Arc<AtomicBool>,
    rx: mpsc::Receiver<Outcome>,
    /// How many threads work on it.
    pub threads: usize,
}

impl Pool {
    /// Builds the runner of `spec` on the first thread, then runs indices `0..runs` on up to
    /// `threads` threads.
    pub fn start(spec: JobSpec, runs: usize, threads: usize) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let (tx, rx) = mpsc::channel();
        let threads = threads.clamp(1, runs.max(1));
        let st = stop.clone();
        std::thread::spawn(move || {
            let runner = match Runner::new(&spec) {
                Ok(r) => Arc::new(r),
                Err(e) => {
                    let _ = tx.send(Outcome::Failed {
                        index: None,
                        message: e.to_string(),
                    });
                    return;
                }
            };
            let next = Arc::new(AtomicUsize::new(0));
            let handles: Vec<_> = (0..threads)
                .map(|_| {
                    let (stop, next, runner, tx) =
                        (st.clone(), next.clone(), runner.clone(), tx.clone());
                    std::thread::spawn(move || loop {
                        // A batch's worth of runs at a time (their walks stepped together in
                        // the core's lanes, the same rows as one by one).
                        let start = next.fetch_add(CHUNK, Ordering::Relaxed);
                        let end = (start + CHUNK).min(runs.min(runner.runs()));
                        if start >= end || stop.load(Ordering::Relaxed) {
                            break;
                        }
                        let indices: Vec<usize> = (start..end).collect();
                        for (index, row) in indices.iter().copied().zip(runner.run_many(&indices)) {
                            let out = match row.map(|r| serde_json::to_string(&r)) {
                                Ok(Ok(text)) => Outcome::Row { index, text },
                                Ok(Err(e)) => Outcome::Failed {
                                    index: Some(index),
                                    message: e.to_string(),
                                },
                                Err(e) => Outcome::Failed {
                                    index: Some(index),
                                    message: e.to_string(),
                                },
                            };
                            if stop.load(Ordering::Relaxed) || tx.send(out).is_err() {
                                return;
                            }
                        }
                    })
                })
                .collect();
            for h in handles {
                let _ = h.join();
            }
        });
        Self { stop, rx, threads }
    }

    /// What has come back since the last call.
    pub fn outcomes(&self) -> Vec<Outcome> {
        self.rx.try_iter().collect()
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
