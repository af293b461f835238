//! Push recovery: the largest forward and backward horizontal impulse at the torso's centre of
//! mass that the walker survives, at `phases` phases of a settled step.
//!
//! # Definition
//! - **The step**: the walk from the preset's initial state, step `settle_steps` (from its
//!   touchdown to the next). Phase i of N is the first control sample at or after
//!   `t_td + (i/N)·T_step` (0 = the touchdown).
//! - **The push**: an [`events::Push`](crate::events::Push) of impulse `(±I, 0)` N·s over
//!   `duration_s` (whole control periods), added to the preset's own events, so the run is
//!   exactly the share link with `e=T:push=±I,0,DUR` and replays anywhere with its trace hash.
//! - **Survived**: the walker does not fall until `walk_after_s` after the push ends, and every
//!   MSM speed in the last `settled_window_s` of that time is within ±`tolerance_mps` of the
//!   reference: the mean MSM speed of the same walk without the push over the same time (the
//!   walker's own speed on that ground, which on rough terrain is not exactly `vdes`). The walk
//!   without the push must itself pass, else the phase is refused with the reason.
//! - **Steps to recover**: MSMs after the push, counted from the first, that lie outside the band
//!   before the speed stays inside it.
//! - **Search**: [`bisect::largest_passing`] from 8 N·s, doubling up to [`MAX_PUSH_IMPULSE`],
//!   then bisecting to `resolution_ns`. It assumes one threshold per phase and direction.
//!
//! Each phase and direction is an independent search ([`search`]), so front ends run them in
//! parallel: the CLI on every core, the browser in the robustness view's Web Workers.

use super::bisect;
use crate::batch;
use crate::error::Error;
use crate::events::{sample_index, sample_time, Action, Event, Push, Schedule, MAX_PUSH_IMPULSE};
use crate::metrics::StepRecord;
use crate::preset::{fragment, Preset};
use crate::run::Run;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

fn err(part: &str, message: impl Into<String>) -> Error {
    Error::Analysis {
        part: part.into(),
        message: message.into(),
    }
}

/// Settings of a push-recovery test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PushOptions {
    /// Phases of the step tested.
    pub phases: usize,
    /// How long each push lasts, s.
    pub duration_s: f64,
    /// Band around the reference MSM speed, m/s.
    pub tolerance_mps: f64,
    /// The step pushed is this one (touchdowns from the start).
    pub settle_steps: usize,
    /// How long the walker must walk on after the push, s.
    pub walk_after_s: f64,
    /// The last part of that during which every MSM speed must be in the band, s.
    pub settled_window_s: f64,
    /// Width of the bisection's last bracket, N·s.
    pub resolution_ns: f64,
}

impl Default for PushOptions {
    /// 8 phases, 0.1-s pushes, ±0.05 m/s (section 4's band), the 10th step (4 s in, the gait
    /// settled), 10 s of walking after the push with the last 5 s in the band, 0.5 N·s.
    fn default() -> Self {
        Self {
            phases: 8,
            duration_s: 0.1,
            tolerance_mps: 0.05,
            settle_steps: 10,
            walk_after_s: 10.0,
            settled_window_s: 5.0,
            resolution_ns: 0.5,
        }
    }
}

impl PushOptions {
    /// Checks the settings; the error names the one at fault.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |what: &str, m: String| Err(err(what, m));
        if !(1..=64).contains(&self.phases) {
            return bad("phases", format!("{} is not in 1..64", self.phases));
        }
        if !(1..=1000).contains(&self.settle_steps) {
            return bad(
                "settle_steps",
                format!("{} is not in 1..1000", self.settle_steps),
            );
        }
        for (what, v, lo, hi) in [
            ("duration", self.duration_s, 1e-4, 5.0),
            ("tolerance", self.tolerance_mps, 1e-4, 1.0),
            ("walk_after", self.walk_after_s, 1.0, 600.0),
            ("settled_window", self.settled_window_s, 0.5, 600.0),
            ("resolution", self.resolution_ns, 0.01, 100.0),
        ] {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return bad(what, format!("{v} is not in {lo}..{hi}"));
            }
        }
        if self.settled_window_s > self.walk_after_s {
            return bad(
                "settled_window",
                format!(
                    "{} s is longer than the walk after the push ({} s)",
                    self.settled_window_s, self.walk_after_s
                ),
            );
        }
        Ok(())
    }
}

/// Which way a push goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// +x, the walking direction.
    Forward,
    /// −x.
    Backward,
}

impl Direction {
    fn sign(self) -> f64 {
        match self {
            Direction::Forward => 1.0,
            Direction::Backward => -1.0,
        }
    }
}

/// The settled step and the run at each phase, ready for the searches.
#[derive(Clone, Debug)]
pub struct Prepared {
    preset: Preset,
    opts: PushOptions,
    /// Touchdowns that start and end the step pushed, s.
    pub step: [f64; 2],
    /// For each phase: its fraction, its control sample and the run about to take it.
    phases: Vec<(f64, u64, Run)>,
}

impl Prepared {
    /// The phases' nominal fractions of the step (0 = touchdown).
    pub fn phase_fractions(&self) -> Vec<f64> {
        self.phases.iter().map(|p| p.0).collect()
    }

    /// The time each phase's push starts, s.
    pub fn phase_times(&self) -> Vec<f64> {
        let cdt = self.preset.control.control_dt;
        self.phases.iter().map(|p| sample_time(p.1, cdt)).collect()
    }

    /// The options.
    pub fn options(&self) -> &PushOptions {
        &self.opts
    }
}

/// Walks `p` to its settled step and keeps the run at each phase (see the module docs).
pub fn prepare(p: &Preset, opts: &PushOptions) -> Result<Prepared, Error> {
    opts.validate()?;
    p.validate()?;
    let cdt = p.control.control_dt;
    let mut run = Run::new(p)?;
    let k = opts.settle_steps;
    // Walk until the step after the one pushed has started (its touchdown ends ours).
    let limit = 600.0;
    while run.walker().metrics.touchdowns as usize <= k && run.time() < limit {
        if run.advance().is_none() {
            let reason = match &run.walker().status {
                crate::walk::Status::Fallen { reason, .. } => reason.to_string(),
                crate::walk::Status::Walking => String::new(),
            };
            return Err(err(
                "preset",
                format!(
                    "the walk falls before step {k} is done ({} touchdowns): {reason}",
                    run.walker().metrics.touchdowns
                ),
            ));
        }
    }
    let steps = &run.walker().metrics.steps;
    if steps.len() <= k + 1 {
        return Err(err(
            "preset",
            format!("the walk takes fewer than {} steps in {limit} s", k + 1),
        ));
    }
    let (t0, t1) = (steps[k].start, steps[k + 1].start);
    let mut phases = Vec::with_capacity(opts.phases);
    let mut r = Run::new(p)?;
    for i in 0..opts.phases {
        let frac = i as f64 / opts.phases as f64;
        let s = sample_index(t0 + frac * (t1 - t0), cdt);
        r.run_until(s as f64 * cdt, |_| {});
        if r.walker().fallen() || r.samples() != s {
            return Err(err("preset", "the walk falls before the step pushed"));
        }
        phases.push((frac, s, r.clone()));
    }
    Ok(Prepared {
        preset: p.clone(),
        opts: opts.clone(),
        step: [t0, t1],
        phases,
    })
}

/// One push tried.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trial {
    /// Impulse, N·s (signed: negative is backward).
    pub impulse_ns: f64,
    /// Whether the walker survived it (see the module docs).
    pub survived: bool,
    /// Why not, if it did not: the fall, or the MSM speed out of the band.
    pub why: Option<String>,
    /// Steps to recover, if it survived.
    pub steps_to_recover: Option<usize>,
    /// The run as a share link (with its stop time).
    pub link: String,
}

/// The MSMs of a step log after time `t`: (time, speed).
fn msms_after(steps: &[StepRecord], t: f64) -> Vec<(f64, f64)> {
    steps
        .iter()
        .filter(|r| !r.msm_time.is_nan() && r.msm_time > t)
        .map(|r| (r.msm_time, r.msm_speed))
        .collect()
}

impl Prepared {
    /// The preset of a push of `impulse` (signed, N·s) at phase `i`, with its stop time.
    fn pushed(&self, i: usize, impulse: f64) -> (Preset, f64, f64) {
        let cdt = self.preset.control.control_dt;
        let t_push = sample_time(self.phases[i].1, cdt);
        let push = Push {
            impulse: [impulse, 0.0],
            duration: self.opts.duration_s,
        };
        let t_after = t_push + push.periods(cdt) as f64 * cdt;
        let t_end = t_after + self.opts.walk_after_s;
        let mut p = self.preset.clone();
        if impulse != 0.0 {
            p.events.push(Event {
                time: t_push,
                action: Action::Push(push),
            });
            crate::events::sort(&mut p.events);
        }
        p.until = Some(sample_time(libm::ceil(t_end / cdt - 1e-9) as u64, cdt));
        (p, t_push, t_after)
    }

    /// The reference MSM speed at phase `i`: the mean over the walk without a push, from the
    /// push's start to the end of the trial; and that walk's own trial (it must pass).
    pub fn reference(&self, i: usize) -> Result<(f64, Trial), Error> {
        let (mut r, until) = self.reference_walk(i);
        r.run_until(until, |_| {});
        self.reference_of(i, &r)
    }

    /// The walk of phase `i`'s reference: the run at the phase, and when it ends.
    fn reference_walk(&self, i: usize) -> (Run, f64) {
        let (p, _, _) = self.pushed(i, 0.0);
        (self.phases[i].2.clone(), p.until.unwrap_or(0.0))
    }

    /// [`Prepared::reference`] from its walk, walked.
    fn reference_of(&self, i: usize, r: &Run) -> Result<(f64, Trial), Error> {
        let (p, t_push, _) = self.pushed(i, 0.0);
        let m = msms_after(&r.walker().metrics.steps, t_push);
        if m.is_empty() {
            return Err(err("preset", "no MSM in the walk after the push time"));
        }
        let v_ref = m.iter().map(|x| x.1).sum::<f64>() / m.len() as f64;
        let t = self.judge(&p, r, t_push, v_ref, 0.0);
        if !t.survived {
            return Err(err(
                "preset",
                format!(
                    "without a push the walk does not meet the recovery criterion at phase {}: {} (a larger --tolerance may fit this terrain)",
                    self.phases[i].0,
                    t.why.clone().unwrap_or_default()
                ),
            ));
        }
        Ok((v_ref, t))
    }

    /// A push of `impulse` (signed, N·s) at phase `i`, judged against `v_ref`.
    pub fn trial(&self, i: usize, impulse: f64, v_ref: f64) -> Trial {
        let (mut r, p, t_push) = self.trial_walk(i, impulse);
        r.run_until(p.until.unwrap_or(0.0), |_| {});
        self.judge(&p, &r, t_push, v_ref, impulse)
    }

    /// The walk of a trial: the run at phase `i` with the push in its schedule, its preset (with
    /// the stop time) and the push's start.
    fn trial_walk(&self, i: usize, impulse: f64) -> (Run, Preset, f64) {
        let (p, t_push, _) = self.pushed(i, impulse);
        let mut r = self.phases[i].2.clone();
        r.set_schedule(Arc::new(Schedule::new(&p.events, p.control.control_dt)));
        (r, p, t_push)
    }

    fn judge(&self, p: &Preset, r: &Run, t_push: f64, v_ref: f64, impulse: f64) -> Trial {
        let link = fragment(p);
        let w = r.walker();
        let fail = |why: String| Trial {
            impulse_ns: impulse,
            survived: false,
            why: Some(why),
            steps_to_recover: None,
            link: link.clone(),
        };
        if let crate::walk::Status::Fallen { time, reason } = &w.status {
            return fail(format!("fell at {time:.3} s: {reason}"));
        }
        let t_end = p.until.unwrap_or(0.0);
        let tol = self.opts.tolerance_mps;
        let m = msms_after(&w.metrics.steps, t_push);
        let out = |v: f64| (v - v_ref).abs() > tol;
        let window: Vec<&(f64, f64)> = m
            .iter()
            .filter(|x| x.0 >= t_end - self.opts.settled_window_s)
            .collect();
        if window.is_empty() {
            return fail(format!(
                "no MSM in the last {} s",
                self.opts.settled_window_s
            ));
        }
        if let Some(x) = window.iter().find(|x| out(x.1)) {
            return fail(format!(
                "MSM speed {:.3} m/s at {:.2} s, outside {:.3} ± {tol} m/s",
                x.1, x.0, v_ref
            ));
        }
        let steps = m.iter().rposition(|x| out(x.1)).map_or(0, |k| k + 1);
        Trial {
            impulse_ns: impulse,
            survived: true,
            why: None,
            steps_to_recover: Some(steps),
            link,
        }
    }
}

/// The result of one phase and direction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Search {
    /// The phase's index.
    pub phase_index: usize,
    /// Its fraction of the step.
    pub phase: f64,
    /// The push's start, s.
    pub time_s: f64,
    /// Which way.
    pub direction: Direction,
    /// The largest impulse survived, N·s (magnitude).
    pub max_ns: f64,
    /// The smallest that failed above it, N·s (null when even the largest allowed passed).
    pub failed_ns: Option<f64>,
    /// Steps to recover from the largest one survived.
    pub steps_to_recover: usize,
    /// The run of the largest one survived.
    pub link_survived: String,
    /// Why the smallest failing one failed.
    pub failed_why: Option<String>,
    /// The run of the smallest failing one.
    pub link_failed: Option<String>,
    /// The reference MSM speed, m/s.
    pub reference_msm_mps: f64,
    /// Walks tried (the reference included).
    pub trials: usize,
}

/// The largest push survived at phase `i` in direction `dir` (see the module docs).
pub fn search(prep: &Prepared, i: usize, dir: Direction) -> Result<Search, Error> {
    search_many(prep, &[(i, dir)]).map(|mut s| s.remove(0))
}

/// The searches `jobs` (phase, direction), in that order, their walks taken together in a batch
/// ([`crate::batch`]): every search tries the impulses [`search`] alone tries, in the same
/// order, and each walk gives the bits of its single walk, so the results are the same; a
/// phase's reference walk is shared by its two directions. The first error in `jobs`' order,
/// if any, is the answer.
pub fn search_many(prep: &Prepared, jobs: &[(usize, Direction)]) -> Result<Vec<Search>, Error> {
    if let Some(&(i, _)) = jobs.iter().find(|j| j.0 >= prep.phases.len()) {
        return Err(err(
            "phase",
            format!("{i} is not in 0..{}", prep.phases.len()),
        ));
    }
    let res = prep.opts.resolution_ns;
    let mut searches = Vec::with_capacity(jobs.len());
    for &(i, dir) in jobs {
        searches.push(Searching {
            phase: i,
            dir,
            bisection: bisect::Bisection::new(res * 16.0, MAX_PUSH_IMPULSE, res)?,
            reference: None,
            best: None,
            worst: None,
            busy: false,
        });
    }
    let mut d = Lockstep {
        prep,
        references: vec![Reference::Needed; prep.phases.len()],
        searches,
        walking: Vec::new(),
        next_id: 0,
    };
    batch::drive::<_, { batch::LANES }>(&mut d);
    d.searches.iter().map(|s| s.result(prep)).collect()
}

/// One search of [`search_many`] under way.
struct Searching {
    phase: usize,
    dir: Direction,
    bisection: bisect::Bisection,
    /// The phase's reference (its MSM speed), once walked, or why it failed.
    reference: Option<Result<f64, Error>>,
    best: Option<Trial>,
    worst: Option<Trial>,
    /// A trial of it is walking.
    busy: bool,
}

impl Searching {
    /// The impulse to try next, once the reference is known and no trial is walking.
    fn next_impulse(&self) -> Option<f64> {
        match (&self.reference, self.busy, self.bisection.next()) {
            (Some(Ok(_)), false, bisect::Next::Test(x)) => Some(self.dir.sign() * x),
            _ => None,
        }
    }

    /// A trial's outcome, as [`search`]'s bisection keeps it.
    fn record(&mut self, t: Trial) {
        self.busy = false;
        let ok = t.survived;
        if ok {
            if self
                .best
                .as_ref()
                .is_none_or(|b| t.impulse_ns.abs() >= b.impulse_ns.abs())
            {
                self.best = Some(t);
            }
        } else if self
            .worst
            .as_ref()
            .is_none_or(|w| t.impulse_ns.abs() < w.impulse_ns.abs())
        {
            self.worst = Some(t);
        }
        self.bisection.record(ok);
    }

    fn result(&self, prep: &Prepared) -> Result<Search, Error> {
        let v_ref = match &self.reference {
            Some(Ok(v)) => *v,
            Some(Err(e)) => return Err(e.clone()),
            None => return Err(err("search", "the reference walk did not end")),
        };
        let bisect::Next::Done(th) = self.bisection.next() else {
            return Err(err("search", "the search did not end"));
        };
        let best = self.best.as_ref().expect("the reference passed");
        // Only failures above the largest survived push bound the answer.
        let worst = self
            .worst
            .as_ref()
            .filter(|w| w.impulse_ns.abs() > th.passed);
        let i = self.phase;
        let cdt = prep.preset.control.control_dt;
        Ok(Search {
            phase_index: i,
            phase: prep.phases[i].0,
            time_s: sample_time(prep.phases[i].1, cdt),
            direction: self.dir,
            max_ns: th.passed,
            failed_ns: th.failed,
            steps_to_recover: best.steps_to_recover.unwrap_or(0),
            link_survived: best.link.clone(),
            failed_why: worst.and_then(|w| w.why.clone()),
            link_failed: worst.map(|w| w.link.clone()),
            reference_msm_mps: v_ref,
            trials: th.trials + 1,
        })
    }
}

/// Where a phase's reference walk stands.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Reference {
    Needed,
    Walking,
    Done,
}

/// What a walk of [`search_many`] is: a phase's reference, or a trial of a search (its preset,
/// the push's start and its impulse).
enum Work {
    Reference(usize),
    Trial(usize, Box<Preset>, f64, f64),
}

/// The batch's driver for [`search_many`]: references first, then each search's next trial
/// as soon as its last one is judged.
struct Lockstep<'a> {
    prep: &'a Prepared,
    references: Vec<Reference>,
    searches: Vec<Searching>,
    /// (walk id, its end sample, what it is).
    walking: Vec<(usize, u64, Work)>,
    next_id: usize,
}

impl Lockstep<'_> {
    fn start(&mut self, run: Run, until: f64, work: Work) -> Option<(usize, Run)> {
        let id = self.next_id;
        self.next_id += 1;
        self.walking.push((id, run.end_sample(until), work));
        Some((id, run))
    }
}

impl batch::Driver for Lockstep<'_> {
    type Walk = Run;
    fn next(&mut self) -> Option<(usize, Run)> {
        let prep = self.prep;
        if let Some(i) = (0..self.references.len()).find(|&i| {
            self.references[i] == Reference::Needed && self.searches.iter().any(|s| s.phase == i)
        }) {
            self.references[i] = Reference::Walking;
            let (run, until) = prep.reference_walk(i);
            return self.start(run, until, Work::Reference(i));
        }
        let k = self
            .searches
            .iter()
            .position(|s| s.next_impulse().is_some())?;
        let s = &mut self.searches[k];
        let impulse = s.next_impulse()?;
        s.busy = true;
        let (run, p, t_push) = prep.trial_walk(s.phase, impulse);
        let until = p.until.unwrap_or(0.0);
        self.start(run, until, Work::Trial(k, Box::new(p), t_push, impulse))
    }
    fn proceed(&mut self, id: usize, w: &crate::walk::Walker) -> bool {
        self.walking
            .iter()
            .find(|x| x.0 == id)
            .is_some_and(|x| w.samples() < x.1)
    }
    fn done(&mut self, id: usize, run: Run) {
        let Some(k) = self.walking.iter().position(|x| x.0 == id) else {
            return;
        };
        let (_, _, work) = self.walking.swap_remove(k);
        match work {
            Work::Reference(i) => {
                self.references[i] = Reference::Done;
                let r = self.prep.reference_of(i, &run);
                for s in self.searches.iter_mut().filter(|s| s.phase == i) {
                    s.reference = Some(r.as_ref().map(|x| x.0).map_err(Clone::clone));
                    s.best = r.as_ref().ok().map(|x| x.1.clone());
                }
            }
            Work::Trial(k, p, t_push, impulse) => {
                let s = &self.searches[k];
                let v_ref = match &s.reference {
                    Some(Ok(v)) => *v,
                    _ => return,
                };
                let t = self.prep.judge(&p, &run, t_push, v_ref, impulse);
                self.searches[k].record(t);
            }
        }
    }
}

/// One phase of the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhaseResult {
    /// Fraction of the step (0 = touchdown).
    pub phase: f64,
    /// When the push starts, s.
    pub time_s: f64,
    /// Largest forward impulse survived, N·s.
    pub max_forward_ns: f64,
    /// Largest backward impulse survived, N·s (a magnitude).
    pub max_backward_ns: f64,
    /// The larger of the two directions' steps to recover.
    pub steps_to_recover: usize,
    /// Steps to recover from the largest forward push.
    pub steps_to_recover_forward: usize,
    /// Steps to recover from the largest backward push.
    pub steps_to_recover_backward: usize,
    /// The forward search.
    pub forward: Search,
    /// The backward search.
    pub backward: Search,
}

/// The whole test (the JSON of `biped push-recovery`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PushReport {
    /// The preset's link fragment.
    pub preset: String,
    /// The walker's mass, kg (for scale: an impulse of m·v N·s changes its speed by v).
    pub mass_kg: f64,
    /// The settings.
    pub options: PushOptions,
    /// The step pushed: its touchdowns, s.
    pub step_s: [f64; 2],
    /// Per phase.
    pub phases: Vec<PhaseResult>,
    /// The smallest forward maximum over the phases, N·s.
    pub min_forward_ns: f64,
    /// The smallest backward maximum, N·s.
    pub min_backward_ns: f64,
    /// Walks tried in all.
    pub trials: usize,
}

/// Assembles the report from the searches (any order; two per phase).
pub fn report(prep: &Prepared, searches: &[Search]) -> Result<PushReport, Error> {
    let mut phases = Vec::with_capacity(prep.phases.len());
    for i in 0..prep.phases.len() {
        let find = |d: Direction| {
            searches
                .iter()
                .find(|s| s.phase_index == i && s.direction == d)
                .cloned()
                .ok_or_else(|| err("report", format!("phase {i} {d:?} is missing")))
        };
        let (f, b) = (find(Direction::Forward)?, find(Direction::Backward)?);
        phases.push(PhaseResult {
            phase: f.phase,
            time_s: f.time_s,
            max_forward_ns: f.max_ns,
            max_backward_ns: b.max_ns,
            steps_to_recover: f.steps_to_recover.max(b.steps_to_recover),
            steps_to_recover_forward: f.steps_to_recover,
            steps_to_recover_backward: b.steps_to_recover,
            forward: f,
            backward: b,
        });
    }
    let min = |g: fn(&PhaseResult) -> f64| phases.iter().map(g).fold(f64::INFINITY, f64::min);
    Ok(PushReport {
        preset: fragment(&prep.preset),
        mass_kg: prep.preset.body.total_mass(),
        options: prep.opts.clone(),
        step_s: prep.step,
        min_forward_ns: min(|p| p.max_forward_ns),
        min_backward_ns: min(|p| p.max_backward_ns),
        trials: searches.iter().map(|s| s.trials).sum(),
        phases,
    })
}

/// Every search, in one batch (front ends with threads run [`search_many`] on shares of the
/// searches in parallel instead).
pub fn run_all(p: &Preset, opts: &PushOptions) -> Result<PushReport, Error> {
    let prep = prepare(p, opts)?;
    let jobs: Vec<_> = (0..opts.phases)
        .flat_map(|i| [(i, Direction::Forward), (i, Direction::Backward)])
        .collect();
    report(&prep, &search_many(&prep, &jobs)?)
}
