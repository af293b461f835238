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
use crate::walk::FallReason;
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
        let w = r.walker();
        let fall = match &w.status {
            crate::walk::Status::Fallen { time, reason } => Some((*time, reason)),
            crate::walk::Status::Walking => None,
        };
        let band = Band {
            v_ref,
            tolerance: self.opts.tolerance_mps,
            window_start: p.until.unwrap_or(0.0) - self.opts.settled_window_s,
            window_s: self.opts.settled_window_s,
        };
        let verdict = band.verdict(fall, &msms_after(&w.metrics.steps, t_push));
        Trial {
            impulse_ns: impulse,
            survived: verdict.is_ok(),
            steps_to_recover: verdict.as_ref().ok().copied(),
            why: verdict.err().map(|e| e.to_string()),
            link: fragment(p),
        }
    }
}

/// Why a push was not survived (a [`Trial`]'s `why`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
enum Unsurvived {
    /// The walker fell.
    #[error("fell at {time:.3} s: {reason}")]
    Fell {
        /// When, s.
        time: f64,
        /// The walk's fall reason.
        reason: FallReason,
    },
    /// The trial's last part had no MSM to judge.
    #[error("no MSM in the last {window_s} s")]
    NoMsm {
        /// The window's length, s.
        window_s: f64,
    },
    /// An MSM of the last part outside the band.
    #[error("MSM speed {speed:.3} m/s at {time:.2} s, outside {v_ref:.3} ± {tolerance} m/s")]
    OutOfBand {
        /// Its speed, m/s.
        speed: f64,
        /// Its time, s.
        time: f64,
        /// The reference, m/s.
        v_ref: f64,
        /// The band's half width, m/s.
        tolerance: f64,
    },
}

/// The survival rule of the module docs on a walk's record: the speed band around the
/// reference and the window at the end of the trial in which every MSM must lie in it.
#[derive(Clone, Copy, Debug)]
struct Band {
    /// The reference MSM speed, m/s.
    v_ref: f64,
    /// Half the band's width, m/s.
    tolerance: f64,
    /// Where the settled window starts, s (the trial's end less its length).
    window_start: f64,
    /// Its length, s (for the message).
    window_s: f64,
}

impl Band {
    fn out(&self, v: f64) -> bool {
        // NaN is out: a speed that is not a number is not in any band.
        let off = (v - self.v_ref).abs();
        off.is_nan() || off > self.tolerance
    }

    /// The steps to recover if the walk survived, else why not. `fall` is the fall's time and
    /// reason, `msms` the (time, speed) of every MSM after the push started, in order.
    fn verdict(
        &self,
        fall: Option<(f64, &FallReason)>,
        msms: &[(f64, f64)],
    ) -> Result<usize, Unsurvived> {
        if let Some((time, reason)) = fall {
            return Err(Unsurvived::Fell {
                time,
                reason: reason.clone(),
            });
        }
        let mut window = msms.iter().filter(|x| x.0 >= self.window_start).peekable();
        if window.peek().is_none() {
            return Err(Unsurvived::NoMsm {
                window_s: self.window_s,
            });
        }
        if let Some(&(time, speed)) = window.find(|x| self.out(x.1)) {
            return Err(Unsurvived::OutOfBand {
                speed,
                time,
                v_ref: self.v_ref,
                tolerance: self.tolerance,
            });
        }
        Ok(msms
            .iter()
            .rposition(|x| self.out(x.1))
            .map_or(0, |k| k + 1))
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
    check_phase(prep, i)?;
    let (v_ref, reference) = prep.reference(i)?;
    let f = threshold(reference, prep.opts.resolution_ns, |x| {
        prep.trial(i, dir.sign() * x, v_ref)
    })?;
    Ok(search_of(prep, i, dir, v_ref, f))
}

/// Phase `i` is one of the prepared ones.
fn check_phase(prep: &Prepared, i: usize) -> Result<(), Error> {
    if i >= prep.phases.len() {
        return Err(err(
            "phase",
            format!("{i} is not in 0..{}", prep.phases.len()),
        ));
    }
    Ok(())
}

/// The search's answer at phase `i` in direction `dir` from what its bisection found.
fn search_of(prep: &Prepared, i: usize, dir: Direction, v_ref: f64, f: Found) -> Search {
    let cdt = prep.preset.control.control_dt;
    Search {
        phase_index: i,
        phase: prep.phases[i].0,
        time_s: sample_time(prep.phases[i].1, cdt),
        direction: dir,
        max_ns: f.passed,
        failed_ns: f.failed,
        steps_to_recover: f.best.steps_to_recover.unwrap_or(0),
        link_survived: f.best.link,
        failed_why: f.worst.as_ref().and_then(|w| w.why.clone()),
        link_failed: f.worst.map(|w| w.link),
        reference_msm_mps: v_ref,
        trials: f.trials + 1,
    }
}

/// What the bisection over pushes found: the threshold, the largest push survived and the
/// smallest failing one above it.
#[derive(Debug)]
struct Found {
    /// The largest magnitude known to pass, N·s.
    passed: f64,
    /// The smallest known to fail above it (None when the largest allowed passed).
    failed: Option<f64>,
    /// The trial of the largest survived push (the reference when none did).
    best: Trial,
    /// The trial of the smallest failing push above `passed`.
    worst: Option<Trial>,
    /// Trials made (the reference not counted).
    trials: usize,
}

/// The trials a search keeps while it bisects: the largest survived push (the reference walk
/// until one is) and the smallest failing one. One bookkeeping for [`threshold`] and the
/// batched searches.
#[derive(Debug)]
struct Bounds {
    best: Trial,
    worst: Option<Trial>,
}

impl Bounds {
    /// Keeps `t` if it bounds the answer better; returns whether it survived.
    fn record(&mut self, t: Trial) -> bool {
        let ok = t.survived;
        if ok {
            if t.impulse_ns.abs() >= self.best.impulse_ns.abs() {
                self.best = t;
            }
        } else if self
            .worst
            .as_ref()
            .is_none_or(|w| t.impulse_ns.abs() < w.impulse_ns.abs())
        {
            self.worst = Some(t);
        }
        ok
    }

    /// What was found, once the bisection ended at `th`.
    fn found(self, th: bisect::Threshold) -> Found {
        // Only failures above the largest survived push bound the answer.
        let worst = self.worst.filter(|w| w.impulse_ns.abs() > th.passed);
        Found {
            passed: th.passed,
            failed: th.failed,
            best: self.best,
            worst,
            trials: th.trials,
        }
    }
}

/// [`bisect::largest_passing`] over `trial` (a push of the magnitude given, in the search's
/// direction), from `16 · resolution` up to [`MAX_PUSH_IMPULSE`], keeping the trials that bound
/// the answer. `reference` is the walk without a push, the answer when no push is survived.
fn threshold(
    reference: Trial,
    resolution: f64,
    mut trial: impl FnMut(f64) -> Trial,
) -> Result<Found, Error> {
    let mut bounds = Bounds {
        best: reference,
        worst: None,
    };
    let th = bisect::largest_passing(
        |x| Ok(bounds.record(trial(x))),
        resolution * 16.0,
        MAX_PUSH_IMPULSE,
        resolution,
    )?;
    Ok(bounds.found(th))
}

/// The searches `jobs` (phase, direction), in that order, their walks taken together in a batch
/// ([`crate::batch`]): every search tries the impulses [`search`] alone tries, in the same
/// order, and each walk gives the bits of its single walk, so the results are the same; a
/// phase's reference walk is shared by its two directions. The first error in `jobs`' order,
/// if any, is the answer.
pub fn search_many(prep: &Prepared, jobs: &[(usize, Direction)]) -> Result<Vec<Search>, Error> {
    for &(i, _) in jobs {
        check_phase(prep, i)?;
    }
    let res = prep.opts.resolution_ns;
    let mut searches = Vec::with_capacity(jobs.len());
    for &(i, dir) in jobs {
        searches.push(Searching {
            phase: i,
            dir,
            bisection: bisect::Bisection::new(res * 16.0, MAX_PUSH_IMPULSE, res)?,
            reference: None,
            bounds: None,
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
    d.searches.into_iter().map(|s| s.result(prep)).collect()
}

/// One search of [`search_many`] under way.
struct Searching {
    phase: usize,
    dir: Direction,
    bisection: bisect::Bisection,
    /// The phase's reference (its MSM speed), once walked, or why it failed.
    reference: Option<Result<f64, Error>>,
    /// The trials kept, from the reference on.
    bounds: Option<Bounds>,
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

    /// A trial's outcome, as [`threshold`] keeps it.
    fn record(&mut self, t: Trial) {
        self.busy = false;
        if let Some(b) = &mut self.bounds {
            let ok = b.record(t);
            self.bisection.record(ok);
        }
    }

    fn result(self, prep: &Prepared) -> Result<Search, Error> {
        let v_ref = match self.reference {
            Some(Ok(v)) => v,
            Some(Err(e)) => return Err(e),
            None => return Err(err("search", "the reference walk did not end")),
        };
        let bisect::Next::Done(th) = self.bisection.next() else {
            return Err(err("search", "the search did not end"));
        };
        let bounds = self.bounds.expect("the reference passed");
        Ok(search_of(
            prep,
            self.phase,
            self.dir,
            v_ref,
            bounds.found(th),
        ))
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
                    s.bounds = r.as_ref().ok().map(|x| Bounds {
                        best: x.1.clone(),
                        worst: None,
                    });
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

/// A figure for each direction of push.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PerDirection {
    /// Forward (+x).
    pub forward: f64,
    /// Backward (−x), a magnitude.
    pub backward: f64,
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
    /// The same two per kilogram of the walker, N·s/kg: the speed change, m/s, of the largest
    /// push it survives at its weakest phase, the figure that compares walkers of different
    /// masses (ATRIAS: 1.0 N·s/kg).
    pub min_ns_per_kg: PerDirection,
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
    let mass = prep.preset.body.total_mass();
    let (fwd, bwd) = (min(|p| p.max_forward_ns), min(|p| p.max_backward_ns));
    Ok(PushReport {
        preset: fragment(&prep.preset),
        mass_kg: mass,
        options: prep.opts.clone(),
        step_s: prep.step,
        min_forward_ns: fwd,
        min_backward_ns: bwd,
        min_ns_per_kg: PerDirection {
            forward: fwd / mass,
            backward: bwd / mass,
        },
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A band of ±0.25 m/s around 0.5 m/s (both exact in binary, so the edges are exact) whose
    /// window starts at 10 s.
    const BAND: Band = Band {
        v_ref: 0.5,
        tolerance: 0.25,
        window_start: 10.0,
        window_s: 5.0,
    };

    #[test]
    fn the_survival_rule_on_scripted_walks() {
        // Out of the band after the push (MSMs 2, 3 and 5), back in it from MSM 6 on, and every
        // MSM from 10 s on inside it: survived, 5 steps to recover.
        let msms = [
            (5.0, 0.6),
            (5.5, 0.8),
            (6.0, 0.1),
            (6.5, 0.5),
            (7.0, 0.76),
            (7.5, 0.74),
            (10.0, 0.75),
            (12.0, 0.25),
            (14.0, 0.5),
        ];
        assert_eq!(BAND.verdict(None, &msms), Ok(5));
        // The band's edges are inside it; just beyond is out, and NaN is out.
        assert_eq!(BAND.verdict(None, &[(11.0, 0.75), (12.0, 0.25)]), Ok(0));
        let beyond = BAND.verdict(None, &[(11.0, 0.5), (12.0, 0.7500001)]);
        assert_eq!(
            beyond,
            Err(Unsurvived::OutOfBand {
                speed: 0.7500001,
                time: 12.0,
                v_ref: 0.5,
                tolerance: 0.25
            })
        );
        assert_eq!(
            beyond.unwrap_err().to_string(),
            "MSM speed 0.750 m/s at 12.00 s, outside 0.500 ± 0.25 m/s"
        );
        assert!(BAND.verdict(None, &[(11.0, f64::NAN)]).is_err());
        // Out of the band before the window only: survived, the steps counted.
        assert_eq!(BAND.verdict(None, &[(9.9, 0.0), (10.0, 0.5)]), Ok(1));
        // A fall fails whatever the speeds; so does a window without an MSM.
        let hip = FallReason::HipLow {
            clearance_m: 0.25,
            limit_m: 0.3,
        };
        let fell = BAND.verdict(Some((7.25, &hip)), &msms);
        assert_eq!(
            fell.unwrap_err().to_string(),
            format!("fell at 7.250 s: {hip}")
        );
        let none = BAND.verdict(None, &[(5.0, 0.5), (9.99, 0.5)]);
        assert_eq!(none, Err(Unsurvived::NoMsm { window_s: 5.0 }));
        assert_eq!(
            BAND.verdict(None, &[]),
            Err(Unsurvived::NoMsm { window_s: 5.0 })
        );
    }

    /// A scripted walker that survives pushes up to `limit` N·s (magnitude), recovering in one
    /// step per 4 N·s, with the push written into its link as the real trials do.
    fn scripted(limit: f64, sign: f64) -> impl FnMut(f64) -> Trial {
        move |x: f64| {
            let ok = x <= limit;
            Trial {
                impulse_ns: sign * x,
                survived: ok,
                why: (!ok).then(|| format!("{x} > {limit}")),
                steps_to_recover: ok.then(|| (x / 4.0) as usize),
                link: format!("push={}", sign * x),
            }
        }
    }

    fn reference() -> Trial {
        Trial {
            impulse_ns: 0.0,
            survived: true,
            why: None,
            steps_to_recover: Some(0),
            link: "push=0".into(),
        }
    }

    #[test]
    fn the_search_finds_a_known_threshold_and_keeps_its_bounding_trials() {
        for sign in [1.0, -1.0] {
            let f = threshold(reference(), 0.5, scripted(23.3, sign)).unwrap();
            // 8, 16 pass, 32 fails; 24 fails, 20, 22, 23 pass, 23.5 fails.
            assert_eq!((f.passed, f.failed), (23.0, Some(23.5)), "{sign}");
            assert_eq!(f.trials, 8);
            assert_eq!(f.best.impulse_ns, sign * 23.0);
            assert_eq!(f.best.link, format!("push={}", sign * 23.0));
            assert_eq!(f.best.steps_to_recover, Some(5));
            let w = f.worst.unwrap();
            assert_eq!(w.link, format!("push={}", sign * 23.5));
            assert_eq!(w.why.as_deref(), Some("23.5 > 23.3"));
        }
    }

    #[test]
    fn the_search_at_its_ends() {
        // Nothing survived: the reference is the best, the smallest failure bounds it.
        let f = threshold(reference(), 0.5, scripted(-1.0, 1.0)).unwrap();
        assert_eq!((f.passed, f.failed), (0.0, Some(0.5)));
        assert_eq!(f.best.link, "push=0");
        assert_eq!(f.worst.unwrap().link, "push=0.5");
        // Everything up to the largest push allowed survived: nothing failed.
        let f = threshold(reference(), 0.5, scripted(MAX_PUSH_IMPULSE, 1.0)).unwrap();
        assert_eq!((f.passed, f.failed), (MAX_PUSH_IMPULSE, None));
        assert_eq!(f.best.impulse_ns, MAX_PUSH_IMPULSE);
        assert!(f.worst.is_none());
    }

    #[test]
    fn a_walker_that_is_not_monotone_gets_one_of_its_thresholds() {
        // 8 fails, yet 4 to 7.5 survive, and so would 30 (never tried): the answer is the
        // threshold between 7.5 and 8, and both runs that bound it are kept.
        let t = |x: f64| {
            let ok = !(7.6..30.0).contains(&x);
            Trial {
                impulse_ns: x,
                survived: ok,
                why: (!ok).then(|| "fell".to_string()),
                steps_to_recover: ok.then_some(1),
                link: format!("push={x}"),
            }
        };
        let f = threshold(reference(), 0.5, t).unwrap();
        assert_eq!((f.passed, f.failed), (7.5, Some(8.0)));
        assert_eq!(f.best.link, "push=7.5");
        assert_eq!(f.worst.unwrap().link, "push=8");
    }
}
