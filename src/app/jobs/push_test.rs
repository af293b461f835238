//! The push test as a job: `biped push-recovery` for the preset being tuned, its searches (one
//! per phase and direction) computed off the main thread ([`super::Slot`]) and collected as
//! they come in. The window and its bars are `ui::views::push_test`.

use super::Slot;
use crate::app::error::{AppError, AppResult};
use biped_core::analysis::push::{PushOptions, Search};
use biped_core::jobs::{JobKind, JobSpec};
use biped_core::preset::{fragment, Preset};

/// The push test's state.
pub struct PushTest {
    /// The window is shown.
    pub open: bool,
    /// The settings of the next test (phases, push duration, tolerance; the rest as the CLI's
    /// defaults).
    pub opts: PushOptions,
    job: Option<Job>,
    slot: Slot<Search>,
    /// Problems with the settings (a refused preset or options).
    refused: Vec<String>,
    /// A run the user asked to open (the app opens its link).
    pub open_request: Option<String>,
    /// The chart's rectangle on the screen last frame, `[x0, y0, x1, y1]` points.
    pub drawn: Option<[f32; 4]>,
}

/// The test shown.
pub struct Job {
    /// The link tested.
    pub link: String,
    /// The walker's mass, kg (an impulse over it is the speed change).
    pub mass_kg: f64,
    /// The test's settings.
    pub opts: PushOptions,
}

impl Default for PushTest {
    fn default() -> Self {
        Self {
            open: false,
            opts: PushOptions::default(),
            job: None,
            slot: Slot::new(JobKind::Push),
            refused: Vec::new(),
            open_request: None,
            drawn: None,
        }
    }
}

impl PushTest {
    /// Starts a test of `preset` (its stop time and events dropped: the test pushes the
    /// walk itself) with `opts`. A refusal stops the test shown (its timer with it).
    pub fn start(&mut self, preset: &Preset, opts: PushOptions, now: f64) -> AppResult<()> {
        let checked = opts
            .validate()
            .map_err(AppError::from)
            .and_then(|()| {
                let mut p = preset.without_events();
                p.until = None;
                p.validate()?;
                Ok(p)
            })
            .map_err(|e| AppError::job(JobKind::Push, e));
        let p = match checked {
            Ok(p) => p,
            Err(e) => {
                self.slot.stop();
                self.slot.notices.clear();
                self.refused = vec![e.to_string()];
                return Err(e);
            }
        };
        self.refused.clear();
        let link = fragment(&p);
        let runs = 2 * opts.phases;
        self.slot.start(
            JobSpec::Push {
                link: link.clone(),
                options: opts.clone(),
            },
            runs,
            now,
        );
        self.job = Some(Job {
            link,
            mass_kg: p.body.total_mass(),
            opts: opts.clone(),
        });
        self.opts = opts;
        self.open = true;
        Ok(())
    }

    /// Drops the running test's work.
    pub fn stop(&mut self) {
        self.slot.stop();
    }

    /// The test shown, if any.
    pub fn job(&self) -> Option<&Job> {
        self.job.as_ref()
    }

    /// Its slot (searches by run index `2·phase + (0 forward, 1 backward)`, timing).
    pub fn slot(&self) -> &Slot<Search> {
        &self.slot
    }

    /// The search at phase `phase` in one direction, once it is in.
    pub fn search(&self, phase: usize, backward: bool) -> Option<&Search> {
        self.slot
            .row(2 * phase + usize::from(backward))
            .map(|r| &r.value)
    }

    /// The link of the largest push survived at phase `phase` in one direction, once it is in.
    pub fn survived_link(&self, phase: usize, backward: bool) -> Option<String> {
        self.search(phase, backward)
            .map(|s| s.link_survived.clone())
    }

    /// Whether searches are still running.
    pub fn running(&self) -> bool {
        self.job.is_some() && self.slot.running()
    }

    /// Problems: a refused preset, failed searches or workers.
    pub fn notices(&self) -> Vec<String> {
        self.refused
            .iter()
            .chain(&self.slot.notices)
            .cloned()
            .collect()
    }

    /// The slot's next instruction for the page's pool, once.
    pub fn take_request(&mut self) -> Option<super::Request> {
        self.slot.take_request()
    }

    /// A search's row (run `index`) for test `generation` (rows of other tests are dropped).
    pub fn add_row(&mut self, generation: u64, index: usize, line: &str, now: f64) {
        self.slot.add_row(generation, index, line, now);
    }

    /// A search of test `generation` could not run (a walk that falls before the step pushed,
    /// a walk that misses the criterion even without a push): a notice, and the test stops.
    pub fn failed(&mut self, generation: u64, message: &str) {
        if self.slot.failed(generation, message) {
            self.slot.stop();
        }
    }

    /// Once a frame: rows from the desktop's threads.
    pub fn tick(&mut self, now: f64) {
        for p in self.slot.poll(now) {
            if let super::Polled::Failed(_) = p {
                self.slot.stop();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::preset::builtin;

    #[test]
    fn rows_fill_the_phases_and_old_tests_are_dropped() {
        let mut t = PushTest::default();
        t.slot.threads = false;
        let opts = PushOptions {
            phases: 1,
            ..PushOptions::default()
        };
        t.start(&builtin("flat").unwrap(), opts, 0.0).unwrap();
        let req = t.take_request().unwrap();
        assert_eq!(req.kind, JobKind::Push);
        assert_eq!(req.runs, 2);
        let g = req.generation;
        let row = |dir: &str, max: f64| {
            format!(
                "{{\"phase_index\":0,\"phase\":0.0,\"time_s\":4.0,\"direction\":\"{dir}\",\"max_ns\":{max},\"failed_ns\":null,\"steps_to_recover\":2,\"link_survived\":\"v=1\",\"failed_why\":null,\"link_failed\":null,\"reference_msm_mps\":0.7,\"trials\":9}}"
            )
        };
        t.add_row(g + 7, 0, &row("forward", 30.0), 1.0);
        assert!(t.running());
        t.add_row(g, 0, &row("forward", 30.0), 1.0);
        t.add_row(g, 1, &row("backward", 20.0), 2.0);
        assert!(!t.running());
        let v = serde_json::to_value(crate::app::api::PushState::of(&t)).unwrap();
        assert_eq!(v["phases"][0]["max_backward_ns"], 20.0);
        assert_eq!(v["done"], 2);
        t.start(&builtin("flat").unwrap(), t.opts.clone(), 3.0)
            .unwrap();
        let g = t.take_request().unwrap().generation;
        t.add_row(g, 0, "garbage", 3.0);
        assert_eq!(t.notices().len(), 1);
        assert!(t
            .start(
                &builtin("flat").unwrap(),
                PushOptions {
                    phases: 0,
                    ..PushOptions::default()
                },
                0.0
            )
            .is_err());
        assert!(
            !t.running(),
            "a refusal stops the test shown (its timer too)"
        );
        assert_eq!(t.notices().len(), 1, "the refusal is the notice");
    }
}
