//! Running a preset: the one sequence every front end uses — resolve a built-in name or a share
//! link, check it, walk it for a duration with its events, summarise. The CLI, the WASM API, the
//! tuner, the sweeps and the examples all call these, so they run the same walk for the same
//! input.

use crate::error::Error;
use crate::events::{self, Event, Schedule};
use crate::metrics::{StepRecord, Summary};
use crate::preset::registry::MAX_DURATION_S;
use crate::preset::{apply_set, builtin_or_err, param, parse_link, Preset};
use crate::sample::Sample;
use crate::walk::{Actuation, Walker};
use std::sync::Arc;

/// The length of a run when neither the caller nor the link's stop time gives one, s (the
/// paper's section 4 walks 20 s).
pub const DEFAULT_DURATION_S: f64 = 20.0;

/// A built-in preset by name, or a share link / its fragment, applied strictly: any part of the
/// link that cannot be applied is an error ([`Error::Link`]), since a run must be exactly what
/// was asked.
///
/// A comparison link's other run (`a=`) is not part of the preset: [`resolve_pair`] reads both.
pub fn resolve(text: &str) -> Result<Preset, Error> {
    resolve_pair(text).map(|(p, _)| p)
}

/// [`resolve`], with the run a comparison link compares against (`a=`), if it names one.
pub fn resolve_pair(text: &str) -> Result<(Preset, Option<Preset>), Error> {
    let t = text.trim();
    if t.contains('=') || t.contains('#') {
        parse_link(t).strict_pair()
    } else {
        builtin_or_err(t).map(|p| (p, None))
    }
}

/// A built-in preset with `KEY=VALUE` overrides, checked as a whole (the CLI's `--set`, the
/// examples' arguments).
pub fn preset_with(base: &str, sets: &[String]) -> Result<Preset, Error> {
    preset_pair_with(base, sets).map(|(p, _)| p)
}

/// [`preset_with`], with the run a comparison link compares against (`a=`), if it names one;
/// the overrides apply to the main run.
pub fn preset_pair_with(base: &str, sets: &[String]) -> Result<(Preset, Option<Preset>), Error> {
    let (mut p, other) = resolve_pair(base)?;
    for s in sets {
        apply_set(&mut p, s)?;
    }
    p.validate()?;
    Ok((p, other))
}

/// The duration of a run: the one given, else the preset's stop time, else
/// [`DEFAULT_DURATION_S`]; a positive number of seconds up to a day.
pub fn duration(p: &Preset, explicit: Option<f64>) -> Result<f64, Error> {
    let d = explicit.or(p.until).unwrap_or(DEFAULT_DURATION_S);
    if d.is_finite() && d > 0.0 && d <= MAX_DURATION_S {
        Ok(d)
    } else {
        Err(Error::Duration {
            value: d,
            max: MAX_DURATION_S,
        })
    }
}

/// Checks `p` (its events included, and that each falls within `duration`), then walks it for
/// `duration` seconds (or until it falls) with its events, handing every control sample to
/// `sink`. The walker comes back with its metrics, trace hash and summary.
pub fn walk(p: &Preset, duration: f64, sink: impl FnMut(&Sample)) -> Result<Walker, Error> {
    events_within(p, duration)?;
    let mut r = Run::new(p)?;
    r.run_until(duration, sink);
    Ok(r.walker)
}

/// Every event of `p` applies within a run of `duration` seconds (an event at or after the end
/// would silently do nothing).
pub fn events_within(p: &Preset, duration: f64) -> Result<(), Error> {
    let cdt = p.control.control_dt;
    let n_end = libm::round(duration / cdt) as u64;
    match p
        .events
        .iter()
        .find(|e| events::sample_index(e.time, cdt) >= n_end)
    {
        Some(e) => Err(Error::Event {
            event: crate::preset::event_text(e),
            message: format!(
                "time {} s is not before the end of the run ({duration} s): give a longer duration or until",
                e.time
            ),
        }),
        None => Ok(()),
    }
}

/// A walk in progress with its events: the walker, the parameters as the events so far have left
/// them, and the schedule. This is what `biped run`, the WebAssembly core and the tuner step, so
/// an experiment gives the same trace hash in each. Cloning it is cheap (the schedule is shared);
/// the tuner's timeline keeps [`Snapshot`]s instead, which leave out the step log.
#[derive(Clone, Debug)]
pub struct Run {
    walker: Walker,
    live: Preset,
    schedule: Arc<Schedule>,
    cursor: usize,
}

/// A run's state at one control sample without its step log (records that later samples never
/// change are shared with the run that goes on): what a timeline keeps as a keyframe.
#[derive(Clone, Debug)]
pub struct Snapshot {
    walker: Walker,
    live: Preset,
    steps_len: usize,
    last_step: Option<StepRecord>,
}

impl Snapshot {
    /// Control samples taken at the snapshot.
    pub fn samples(&self) -> u64 {
        self.walker.samples()
    }

    /// Approximate heap and inline size, bytes (for the memory figures of the timeline).
    pub fn size_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + self.walker.metrics.heap_bytes()
    }
}

impl Run {
    /// Starts a run of `p` (checked first, its events included).
    pub fn new(p: &Preset) -> Result<Self, Error> {
        p.validate()?;
        let walker = Walker::new(&p.setup())?;
        let schedule = Arc::new(Schedule::new(&p.events, p.control.control_dt));
        Ok(Self {
            walker,
            live: p.without_events(),
            schedule,
            cursor: 0,
        })
    }

    /// The walk.
    pub fn walker(&self) -> &Walker {
        &self.walker
    }

    /// The parameters as they are now: the preset with the events so far applied (its own list
    /// of events is empty).
    pub fn live(&self) -> &Preset {
        &self.live
    }

    /// The events, shared.
    pub fn schedule(&self) -> &Arc<Schedule> {
        &self.schedule
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.walker.time()
    }

    /// Control samples taken: the index of the next one.
    pub fn samples(&self) -> u64 {
        self.walker.samples()
    }

    /// Replaces the schedule (the tuner adds events at the current sample and drops the future of
    /// a fork); the cursor is found again in the new one.
    pub fn set_schedule(&mut self, schedule: Arc<Schedule>) {
        self.cursor = schedule.cursor(self.walker.samples());
        self.schedule = schedule;
    }

    /// Changes a live parameter now, outside the schedule (the tuner's edits before the first
    /// sample and in runs it does not record; a recorded edit is an event instead).
    pub fn set_live(&mut self, p: &Preset) {
        self.live = p.without_events();
        self.live.apply_live(&mut self.walker);
    }

    /// One control period: the events due at this sample, then the walker's period. Returns the
    /// sample of its start, or `None` once fallen.
    pub fn advance(&mut self) -> Option<Sample> {
        self.advance_actuated(Actuation::Controller)
    }

    /// [`Run::advance`] with the period's torques set by `act` ([`Walker::advance_actuated`]):
    /// the events still apply, so a zero residual gives the run's own trace hash.
    pub fn advance_actuated(&mut self, act: Actuation) -> Option<Sample> {
        if self.walker.fallen() {
            return None;
        }
        self.apply_due_events();
        self.walker.advance_actuated(act)
    }

    /// The events due at the next sample, applied (the part of a period before the walker's).
    pub(crate) fn apply_due_events(&mut self) {
        let live = &mut self.live;
        let changed =
            self.schedule
                .begin_sample(&mut self.cursor, &mut self.walker, |key, value| {
                    if let Some(p) = param(key) {
                        live.apply_event(&Event {
                            time: 0.0,
                            action: events::Action::Set { key: p.key, value },
                        });
                    }
                });
        if changed {
            self.live.apply_live(&mut self.walker);
        }
    }

    /// The walk, without its events.
    pub fn into_walker(self) -> Walker {
        self.walker
    }

    /// The walk, to change (the batch's stepping).
    pub(crate) fn walker_mut(&mut self) -> &mut Walker {
        &mut self.walker
    }

    /// The control sample a run to `t_end` stops before (as [`Run::run_until`] counts).
    pub fn end_sample(&self, t_end: f64) -> u64 {
        libm::round(t_end / self.walker.setup.control.control_dt) as u64
    }

    /// Runs until `t_end` or a fall, handing each sample to `sink`.
    pub fn run_until(&mut self, t_end: f64, mut sink: impl FnMut(&Sample)) {
        let n_end = self.end_sample(t_end);
        while self.walker.samples() < n_end {
            match self.advance() {
                Some(s) => sink(&s),
                None => break,
            }
        }
    }

    /// The state now, without the step log.
    pub fn snapshot(&self) -> Snapshot {
        let mut walker = self.walker.clone();
        let steps = std::mem::take(&mut walker.metrics.steps);
        Snapshot {
            walker,
            live: self.live.clone(),
            steps_len: steps.len(),
            last_step: steps.last().copied(),
        }
    }

    /// The run at snapshot `s` under `schedule`; `log` is the step log of a run that went on from
    /// it (the current head of the timeline), whose records before the snapshot's last one are
    /// the snapshot's own.
    pub fn resume(s: &Snapshot, schedule: Arc<Schedule>, log: &[StepRecord]) -> Self {
        let mut walker = s.walker.clone();
        let keep = s.steps_len.saturating_sub(1).min(log.len());
        let mut steps = Vec::with_capacity(s.steps_len.max(1));
        steps.extend_from_slice(&log[..keep]);
        steps.extend(s.last_step);
        walker.metrics.steps = steps;
        let cursor = schedule.cursor(walker.samples());
        Self {
            walker,
            live: s.live.clone(),
            schedule,
            cursor,
        }
    }
}

/// Version of the summary's keys (`schema` in `biped run`'s JSON, in `summary.json` and in
/// Python's `RunResult.summary`). Keys are only ever added: a renamed key stays under its old
/// name too ([`LEGACY_KEYS`]).
pub const SUMMARY_SCHEMA: u32 = 1;

/// Keys of earlier releases, written beside the names that replaced them: (old, current).
/// Each is the same number: the window of `torso_max_abs_recent_rad` is 5 s and the bound of
/// `fy_over_bound_s` is 2000 N.
pub const LEGACY_KEYS: &[(&str, &str)] = &[
    ("torso_max_abs_last_5s_rad", "torso_max_abs_recent_rad"),
    ("fy_over_2000_s", "fy_over_bound_s"),
];

/// The summary as every front end reports it (the CLI, Python): the core's summary, the keys
/// of earlier releases beside their new names, the schema, the run's duration, preset and link
/// (on `base_url`).
pub fn summary_json(
    summary: &Summary,
    duration: f64,
    preset: &Preset,
    base_url: &str,
) -> serde_json::Value {
    let mut json = serde_json::to_value(summary).unwrap_or(serde_json::Value::Null);
    if let Some(obj) = json.as_object_mut() {
        for (old, new) in LEGACY_KEYS {
            if let Some(v) = obj.get(*new).cloned() {
                obj.insert((*old).into(), v);
            }
        }
        obj.insert("schema".into(), SUMMARY_SCHEMA.into());
        obj.insert("duration_s".into(), duration.into());
        obj.insert("preset".into(), crate::preset::fragment(preset).into());
        obj.insert("link".into(), crate::preset::link(base_url, preset).into());
    }
    json
}

/// [`resolve`], [`duration`] and [`walk`] in one: the summary of a link's run.
pub fn summary(link: &str, explicit_duration: Option<f64>) -> Result<Summary, Error> {
    let p = resolve(link)?;
    let d = duration(&p, explicit_duration)?;
    Ok(walk(&p, d, |_| {})?.summary())
}
