//! The auto-tune as a job: `biped tune`'s search (the core's [`Search`]) driven from the
//! tuner's main thread — ask for a generation, evaluate every scenario of every candidate off
//! the main thread ([`super::Slot`]: the page's Web Workers, the desktop's threads), put the
//! rows back into evaluations as `biped tune` combines them, tell, ask again — so a tune in the
//! page gives `biped tune`'s evaluations bit for bit. The window and its charts are
//! `ui::views::tune`.

use super::Slot;
use crate::app::error::{AppError, AppResult};
use biped_core::jobs::{tune_evaluations, JobKind, JobSpec};
use biped_core::preset::{fragment, Preset};
use biped_core::tune::{
    Candidate, Evaluation, FreeDef, Problem, ScenarioResult, Search, Spec, TuneResult,
};

/// The defaults the window starts from.
pub const DEFAULT_BUDGET: usize = 40;
/// Length of a walk of the window's default objective, s (short walks: a search in the page
/// should show progress within minutes).
pub const DEFAULT_DURATION_S: f64 = 6.0;

/// The auto-tune's state.
pub struct AutoTune {
    /// The window is shown.
    pub open: bool,
    /// The settings of the next search.
    pub settings: Settings,
    search: Option<Search>,
    problem: Option<Problem>,
    /// The generation being evaluated.
    candidates: Vec<Candidate>,
    slot: Slot<ScenarioResult>,
    /// Every evaluation told so far, in index order (what `evaluations.jsonl` holds).
    evaluations: Vec<Evaluation>,
    /// A stopped search can go on.
    paused: bool,
    /// Problems: a refused spec, failed scenarios or workers.
    refused: Vec<String>,
    started_s: f64,
    finished_s: Option<f64>,
    /// When it was stopped (its clock stands while it is).
    stopped_s: Option<f64>,
    /// Seconds spent stopped before the last Resume.
    stopped_total_s: f64,
    /// Show the current best as run A's ghost.
    pub show_best: bool,
    /// The best last pinned as A.
    shown_best: Option<String>,
    /// The scatter's axes (x, y) among the window's choices.
    pub scatter: (usize, usize),
    /// Where the convergence chart was drawn last frame: x0, y0, x1, y1 (points).
    pub drawn: Option<[f32; 4]>,
}

/// What the window edits: the free parameters with their bounds, the objective, the budget,
/// the seed, the walks' length.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The free parameters (registry keys; bounds empty for the registry's range).
    pub free: Vec<FreeDef>,
    /// An objective name, or `map=…`.
    pub objective: String,
    /// Evaluations.
    pub budget: usize,
    /// The optimiser's seed.
    pub seed: u64,
    /// Walk length, s (`None`: the objective's own).
    pub duration: Option<f64>,
    /// Candidates per generation (`None`: CMA-ES's default for the dimension).
    pub popsize: Option<usize>,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            free: vec![
                FreeDef::parse("kv").expect("a key"),
                FreeDef::parse("h1").expect("a key"),
            ],
            objective: "rough".into(),
            budget: DEFAULT_BUDGET,
            seed: 1,
            duration: Some(DEFAULT_DURATION_S),
            popsize: None,
        }
    }
}

impl Settings {
    /// The spec of these settings from `preset` (its events dropped: a tune is of the run's
    /// own parameters).
    pub fn spec(&self, preset: &Preset) -> Spec {
        let mut s = Spec::new(self.free.clone(), &self.objective, self.budget);
        s.preset = fragment(&preset.without_events());
        s.seed = self.seed;
        s.duration = self.duration;
        s.popsize = self.popsize;
        s
    }

    /// The settings a spec holds.
    pub fn of(spec: &Spec) -> Self {
        Self {
            free: spec.free.clone(),
            objective: spec.objective.clone(),
            budget: spec.budget,
            seed: spec.seed,
            duration: spec.duration,
            popsize: spec.popsize,
        }
    }
}

impl Default for AutoTune {
    fn default() -> Self {
        Self {
            open: false,
            settings: Settings::default(),
            search: None,
            problem: None,
            candidates: Vec::new(),
            slot: Slot::new(JobKind::Tune),
            evaluations: Vec::new(),
            paused: false,
            refused: Vec::new(),
            started_s: 0.0,
            finished_s: None,
            stopped_s: None,
            stopped_total_s: 0.0,
            show_best: false,
            shown_best: None,
            scatter: (2, 0),
            drawn: None,
        }
    }
}

impl AutoTune {
    /// Starts a search of `spec` (checked first; a refusal is the window's notice and the
    /// error), replacing the one before.
    pub fn start(&mut self, spec: &Spec, now: f64) -> AppResult<()> {
        let fail = |s: &mut Self, e: biped_core::Error| {
            let e = AppError::job(JobKind::Tune, e);
            s.refused = vec![e.to_string()];
            e
        };
        let search = Search::new(spec).map_err(|e| fail(self, e))?;
        let problem = search.problem().map_err(|e| fail(self, e))?;
        self.slot.clear();
        self.refused.clear();
        self.settings = Settings::of(spec);
        self.search = Some(search);
        self.problem = Some(problem);
        self.evaluations.clear();
        self.candidates.clear();
        self.paused = false;
        self.started_s = now;
        self.finished_s = None;
        self.stopped_s = None;
        self.stopped_total_s = 0.0;
        self.shown_best = None;
        self.open = true;
        self.next(now);
        Ok(())
    }

    /// The search's text for a share link's `tune=` part, while the window is open on one
    /// and `shown` (the run without its events) is the run it started from.
    pub fn link_part(&self, shown: &Preset) -> Option<String> {
        let s = self.search.as_ref()?;
        let same = self.problem.as_ref().is_some_and(|p| p.start == *shown);
        (self.open && same).then(|| s.spec().to_text())
    }

    /// Asks for the next generation and hands it to the workers (or finishes the search).
    fn next(&mut self, now: f64) {
        let Some(search) = self.search.as_mut() else {
            return;
        };
        match search.ask() {
            Ok(c) if c.is_empty() => {
                self.finished_s = Some(now);
            }
            Ok(c) => {
                let runs = match &self.problem {
                    Some(p) => biped_core::jobs::tune_tasks(p, &c).len(),
                    None => 0,
                };
                self.candidates = c;
                self.slot.start(
                    JobSpec::Tune {
                        spec: search.spec().clone(),
                        candidates: self.candidates.clone(),
                    },
                    runs,
                    now,
                );
            }
            Err(e) => {
                self.refused
                    .push(AppError::job(JobKind::Tune, e).to_string());
                self.finished_s = Some(now);
            }
        }
    }

    /// Once a frame: the desktop threads' rows; a generation whose every scenario is in is
    /// told and the next one asked for.
    pub fn tick(&mut self, now: f64) {
        for p in self.slot.poll(now) {
            if let super::Polled::Failed(_) = p {
                self.stop(now);
            }
        }
        self.tell_if_complete(now);
    }

    fn tell_if_complete(&mut self, now: f64) {
        if self.paused
            || self.candidates.is_empty()
            || self.slot.total() == 0
            || self.slot.done() < self.slot.total()
        {
            return;
        }
        let (Some(search), Some(problem)) = (self.search.as_mut(), self.problem.as_ref()) else {
            return;
        };
        let rows: Vec<ScenarioResult> = self
            .slot
            .rows()
            .iter()
            .flatten()
            .map(|r| r.value.clone())
            .collect();
        let evals = tune_evaluations(problem, &self.candidates, &rows);
        if let Err(e) = search.tell(&evals) {
            self.refused
                .push(AppError::job(JobKind::Tune, e).to_string());
            self.finished_s = Some(now);
            return;
        }
        self.evaluations.extend(evals);
        self.candidates.clear();
        self.slot.clear();
        self.next(now);
    }

    /// Stops the search at `now` (Resume goes on from the generation it stopped in).
    pub fn stop(&mut self, now: f64) {
        if self.running() {
            self.slot.stop();
            self.paused = true;
            self.stopped_s = Some(now);
        }
    }

    /// Goes on after Stop: the generation it stopped in is evaluated again from scratch (the
    /// search asks for the same candidates until they are told, so nothing changes).
    pub fn resume(&mut self, now: f64) {
        if !self.paused {
            return;
        }
        self.paused = false;
        if let Some(at) = self.stopped_s.take() {
            self.stopped_total_s += (now - at).max(0.0);
        }
        self.candidates.clear();
        self.slot.clear();
        self.next(now);
    }

    /// Whether the search is going on (not stopped, not done).
    pub fn running(&self) -> bool {
        self.search.is_some() && !self.paused && self.finished_s.is_none()
    }

    /// Whether a stopped search can resume.
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// The search, once started.
    pub fn search(&self) -> Option<&Search> {
        self.search.as_ref()
    }

    /// Its result so far.
    pub fn result(&self) -> Option<TuneResult> {
        self.search.as_ref().map(Search::result)
    }

    /// Every evaluation told so far, in index order.
    pub fn evaluations(&self) -> &[Evaluation] {
        &self.evaluations
    }

    /// The evaluations as `biped tune --out` writes `evaluations.jsonl`: one JSON line each.
    pub fn evaluations_jsonl(&self) -> String {
        let mut s = String::new();
        for e in &self.evaluations {
            s.push_str(&serde_json::to_string(e).unwrap_or_default());
            s.push('\n');
        }
        s
    }

    /// Scenario runs of the generation being evaluated: done, total.
    pub fn progress(&self) -> (usize, usize) {
        (self.slot.done(), self.slot.total())
    }

    /// Seconds the search has taken: its clock stands while it is stopped and once it is done.
    pub fn took_s(&self, now: f64) -> f64 {
        let end = self.finished_s.or(self.stopped_s).unwrap_or(now);
        (end - self.started_s - self.stopped_total_s).max(0.0)
    }

    /// Problems: a refused spec, failed scenarios or workers.
    pub fn notices(&self) -> Vec<String> {
        self.refused
            .iter()
            .chain(&self.slot.notices)
            .cloned()
            .collect()
    }

    /// The link of evaluation `index` (the best's without one), to adopt.
    pub fn adopt_link(&self, index: Option<usize>) -> AppResult<String> {
        let r = self
            .result()
            .ok_or_else(|| AppError::job(JobKind::Tune, "no search yet"))?;
        match index {
            None => r
                .best_link
                .ok_or_else(|| AppError::job(JobKind::Tune, "no evaluation yet")),
            Some(i) => self
                .evaluations
                .iter()
                .find(|e| e.index == i)
                .map(|e| e.link.clone())
                .ok_or_else(|| AppError::job(JobKind::Tune, format!("no evaluation {i}"))),
        }
    }

    /// The best's link when it is to be shown as run A and is not yet (once per new best).
    pub fn best_to_show(&mut self) -> Option<String> {
        if !self.show_best {
            self.shown_best = None;
            return None;
        }
        let best = self.result()?.best_link?;
        if self.shown_best.as_ref() == Some(&best) {
            return None;
        }
        self.shown_best = Some(best.clone());
        Some(best)
    }

    /// The slot's next instruction for the page's pool, once.
    pub fn take_request(&mut self) -> Option<super::Request> {
        self.slot.take_request()
    }

    /// A worker's row (a scenario's result) for run `index` of generation job `generation`.
    pub fn add_row(&mut self, generation: u64, index: usize, line: &str, now: f64) {
        if self.slot.add_row(generation, index, line, now) {
            self.tell_if_complete(now);
        }
    }

    /// A worker failed on the tune's job at `now`: a notice, and the search stops (Resume
    /// retries).
    pub fn failed(&mut self, generation: u64, message: &str, now: f64) {
        if self.slot.failed(generation, message) {
            self.stop(now);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds the job's runs by hand (as the page's workers would, here on this thread) until
    /// the search is done.
    fn drive(t: &mut AutoTune) {
        let mut now = 0.0;
        while t.running() {
            let r = t.take_request().expect("a request while running");
            let spec = r.spec.expect("a job");
            let runner = biped_core::jobs::Runner::new(&spec).unwrap();
            for i in (0..r.runs).rev() {
                let row = serde_json::to_string(&runner.run(i).unwrap()).unwrap();
                now += 0.1;
                t.add_row(r.generation, i, &row, now);
            }
        }
    }

    #[test]
    fn the_page_search_gives_the_clis_evaluations() {
        let spec = Spec::parse(
            "free=kv:0.3:2;duration=2;budget=4;popsize=2;seed=3;objective=map=vdes=0.5,0.9",
            "paper",
        )
        .unwrap();
        let mut t = AutoTune::default();
        t.slot.threads = false;
        t.start(&spec, 0.0).unwrap();
        drive(&mut t);
        let mut cli = Search::new(&spec).unwrap();
        let mut all = Vec::new();
        cli.run(|e| all.push(e.clone())).unwrap();
        assert_eq!(
            t.evaluations(),
            &all[..],
            "the same evaluations, bit for bit"
        );
        assert_eq!(t.result(), Some(cli.result()));
        assert_eq!(Some(t.adopt_link(None).unwrap()), cli.result().best_link);
        let last = all.last().unwrap();
        assert_eq!(t.adopt_link(Some(last.index)).unwrap(), last.link);
        let lines: Vec<String> = all
            .iter()
            .map(|e| serde_json::to_string(e).unwrap())
            .collect();
        assert_eq!(t.evaluations_jsonl(), lines.join("\n") + "\n");
        assert!(t.adopt_link(Some(999)).is_err());
    }

    #[test]
    fn stop_and_resume_give_the_same_search() {
        let spec = Spec::parse(
            "free=kv:0.3:2;duration=2;budget=4;popsize=2;seed=3;objective=map=vdes=0.5,0.9",
            "paper",
        )
        .unwrap();
        let mut t = AutoTune::default();
        t.slot.threads = false;
        t.start(&spec, 0.0).unwrap();
        // Half a generation, then Stop: its rows are dropped; Resume evaluates it again.
        let r = t.take_request().unwrap();
        let runner = biped_core::jobs::Runner::new(r.spec.as_ref().unwrap()).unwrap();
        let row = serde_json::to_string(&runner.run(0).unwrap()).unwrap();
        t.add_row(r.generation, 0, &row, 0.1);
        t.stop(0.15);
        assert!(!t.running() && t.paused());
        assert_eq!(t.took_s(9.0), 0.15, "the clock stands while stopped");
        t.resume(0.2);
        assert!(
            (t.took_s(0.3) - 0.25).abs() < 1e-12,
            "and goes on from where it stood"
        );
        drive(&mut t);
        let mut cli = Search::new(&spec).unwrap();
        assert_eq!(t.result(), Some(cli.run(|_| {}).unwrap()));
        let bad = Spec::parse("free=zz;objective=rough;budget=3", "paper").unwrap();
        assert!(t.start(&bad, 1.0).is_err());
        assert_eq!(t.notices().len(), 1, "{:?}", t.notices());
    }
}
