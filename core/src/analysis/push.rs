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
        let (p, t_push, _) = self.pushed(i, 0.0);
        let mut r = self.phases[i].2.clone();
        r.run_until(p.until.unwrap_or(0.0), |_| {});
        let m = msms_after(&r.walker().metrics.steps, t_push);
        if m.is_empty() {
            return Err(err("preset", "no MSM in the walk after the push time"));
        }
        let v_ref = m.iter().map(|x| x.1).sum::<f64>() / m.len() as f64;
        let t = self.judge(&p, &r, t_push, v_ref, 0.0);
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
        let (p, t_push, _) = self.pushed(i, impulse);
        let mut r = self.phases[i].2.clone();
        r.set_schedule(Arc::new(Schedule::new(&p.events, p.control.control_dt)));
        r.run_until(p.until.unwrap_or(0.0), |_| {});
        self.judge(&p, &r, t_push, v_ref, impulse)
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
    if i >= prep.phases.len() {
        return Err(err(
            "phase",
            format!("{i} is not in 0..{}", prep.phases.len()),
        ));
    }
    let (v_ref, reference) = prep.reference(i)?;
    let mut best = reference;
    let mut worst: Option<Trial> = None;
    let res = prep.opts.resolution_ns;
    let th = bisect::largest_passing(
        |x| {
            let t = prep.trial(i, dir.sign() * x, v_ref);
            let ok = t.survived;
            if ok {
                if t.impulse_ns.abs() >= best.impulse_ns.abs() {
                    best = t;
                }
            } else if worst
                .as_ref()
                .is_none_or(|w| t.impulse_ns.abs() < w.impulse_ns.abs())
            {
                worst = Some(t);
            }
            Ok(ok)
        },
        res * 16.0,
        MAX_PUSH_IMPULSE,
        res,
    )?;
    // Only failures above the largest survived push bound the answer.
    let worst = worst.filter(|w| w.impulse_ns.abs() > th.passed);
    let cdt = prep.preset.control.control_dt;
    Ok(Search {
        phase_index: i,
        phase: prep.phases[i].0,
        time_s: sample_time(prep.phases[i].1, cdt),
        direction: dir,
        max_ns: th.passed,
        failed_ns: th.failed,
        steps_to_recover: best.steps_to_recover.unwrap_or(0),
        link_survived: best.link,
        failed_why: worst.as_ref().and_then(|w| w.why.clone()),
        link_failed: worst.map(|w| w.link),
        reference_msm_mps: v_ref,
        trials: th.trials + 1,
    })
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

/// Every search in order, one after the other (front ends with threads run [`search`] in
/// parallel instead).
pub fn run_all(p: &Preset, opts: &PushOptions) -> Result<PushReport, Error> {
    let prep = prepare(p, opts)?;
    let mut s = Vec::with_capacity(2 * opts.phases);
    for i in 0..opts.phases {
        for d in [Direction::Forward, Direction::Backward] {
            s.push(search(&prep, i, d)?);
        }
    }
    report(&prep, &s)
}
