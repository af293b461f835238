//! Runs the walk inside the app: the current preset with its events, the run and its timeline
//! (keyframes, so any past sample can be shown again), the time being viewed, the mouse pull,
//! the pinned comparison run, the frame budget and the recorded trace. No UI here.
//!
//! An edit of a live parameter is, by default, the run's own value: written in the link as
//! `key=value` (from t = 0, kept on Reset) and applied to the walk at once, so the effect shows
//! while tuning; the walk on screen then differs from its link until the next Reset, and the
//! status line says so. A timed event (`e=T:key=value`, replayed exactly by the link) is made only
//! when asked for: the "record edits as events" switch, Alt held while dragging, or Fork chosen
//! at a past time. Pushes are always events. Viewing a past sample replays the recorded run; an
//! event there forks it: the events after that sample are dropped (the old run is kept as the
//! comparison run when none is pinned) and the event goes in at that sample.

use super::pinned::Pinned;
use super::plot_buffers::PlotBuffers;
use super::pull::Pull;
use super::recording::Recording;
use crate::app::error::{AppError, AppResult};
use biped_core::compare::Comparison;
use biped_core::events::{sample_index, sample_time, Action, Event, Push, Schedule};
use biped_core::preset::{Preset, PARAMS};
use biped_core::run::Run;
use biped_core::timeline::Timeline;
use biped_core::walk::Walker;
use std::sync::Arc;
use web_time::Instant;

/// Samples kept for "Download CSV" (120 s at the default 1 kHz control rate; ~70 MB at most).
pub const RECORD_CAP: usize = 120_000;
/// Slowest and fastest simulation speed, × real time.
pub const SPEED_RANGE: (f64, f64) = (0.1, 10.0);
/// Impulses the tuner records are rounded to 1 / this, N·s (to 0.01 N·s: the link stays short;
/// the run uses the rounded value, so it is what the link replays).
const IMPULSE_PER_N_S: f64 = 100.0;

/// How an edit of a live parameter is kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EditMode {
    /// The run's own value (`key=value` in the link, from t = 0), applied to the walk now.
    RunValue,
    /// A timed event at the sample being viewed (forking the run there when it is a past one).
    Event,
}

/// The walk shown by the app. Its state changes only through its methods, so the invariants
/// between the run, its timeline, the view and the recording hold.
pub struct Driver {
    /// The run's definition: the parameters at t = 0 and the events (what the link writes).
    preset: Preset,
    run: Run,
    timeline: Timeline,
    /// The run at the sample being viewed, when that is not the newest one.
    view: Option<Run>,
    /// Plot buffers of the whole run.
    plots: PlotBuffers,
    /// Samples since the reset, for the CSV export (bounded by [`RECORD_CAP`]).
    recording: Recording,
    /// Running or paused.
    playing: bool,
    /// Requested speed, × real time.
    speed: f64,
    /// Simulated seconds per wall second over the last frames.
    achieved: f64,
    /// The requested speed could not be held in the frame budget.
    lagging: bool,
    /// A parameter that applies at reset changed since the last reset.
    pending_reset: bool,
    /// The walk paused at the link's stop time.
    at_until: bool,
    /// The mouse pulling the walker, while it does.
    pull: Option<Pull>,
    /// Run A of a comparison.
    pinned: Option<Pinned>,
    /// Time the last seek took, ms.
    seek_ms: f64,
    /// Set when an edit forked the run (the time, s), for the status line.
    forked_at: Option<f64>,
    /// Live edits are recorded as timed events (the experiment section's switch).
    record_events: bool,
    /// Fork was chosen at the sample being viewed: the next edit there is an event.
    fork_armed: bool,
    /// The walk on screen took a live edit since its start: its link (the run's own values from
    /// t = 0) gives another walk until the next reset.
    live_edited: bool,
    /// A slider drag in event mode paused the walk; it plays again when the drag ends.
    drag_resume: Option<bool>,
    /// Re-simulating from the start to this sample (an edit at a past time changed the run's
    /// own value: the walk there is shown again with it).
    replay_to: Option<u64>,
    /// The A/B table of the last window (A's preset, the window's sample, B's trace hash then).
    table_cache: Option<((u64, Preset, u64), Comparison)>,
    debt: f64,
}

impl Driver {
    /// Starts a walk from `preset`.
    pub fn new(preset: Preset) -> Result<Self, biped_core::Error> {
        let run = Run::new(&preset)?;
        let timeline = Timeline::new(&run);
        Ok(Self {
            preset,
            run,
            timeline,
            view: None,
            plots: PlotBuffers::new(),
            recording: Recording::new(RECORD_CAP),
            playing: true,
            speed: 1.0,
            achieved: 0.0,
            lagging: false,
            pending_reset: false,
            at_until: false,
            pull: None,
            pinned: None,
            seek_ms: 0.0,
            forked_at: None,
            record_events: false,
            fork_armed: false,
            live_edited: false,
            drag_resume: None,
            replay_to: None,
            table_cache: None,
            debt: 0.0,
        })
    }

    /// The run at the sample being viewed.
    pub fn shown_run(&self) -> &Run {
        self.view.as_ref().unwrap_or(&self.run)
    }

    /// The walker at the sample being viewed.
    pub fn walker(&self) -> &Walker {
        self.shown_run().walker()
    }

    /// The newest state of the run.
    pub fn head(&self) -> &Run {
        &self.run
    }

    /// A past sample is being viewed.
    pub fn scrubbed(&self) -> bool {
        self.view.is_some()
    }

    /// Control period, s.
    pub fn control_dt(&self) -> f64 {
        self.run.walker().setup.control.control_dt
    }

    /// Bytes the timeline's keyframes and the plot buffers hold (the recording apart).
    pub fn history_bytes(&self) -> usize {
        self.timeline.memory_bytes() + self.plots.bytes()
    }

    /// Keyframes kept.
    pub fn keyframes(&self) -> usize {
        self.timeline.len()
    }

    /// The run's definition: the parameters at t = 0 and the events (what the link writes).
    pub fn preset(&self) -> &Preset {
        &self.preset
    }

    /// Sets a parameter that applies at the next reset (a body, terrain or initial-state value:
    /// the run goes on with the old one until then).
    pub fn set_on_reset(&mut self, param: &biped_core::preset::Param, v: f64) -> AppResult<()> {
        self.preset.set(param, v)?;
        self.pending_reset = true;
        Ok(())
    }

    /// Plot buffers of the run so far.
    pub fn plots(&self) -> &PlotBuffers {
        &self.plots
    }

    /// The samples recorded since the reset.
    pub fn recording(&self) -> &Recording {
        &self.recording
    }

    /// Running (or paused).
    pub fn playing(&self) -> bool {
        self.playing
    }

    /// Plays or pauses.
    pub fn set_playing(&mut self, on: bool) {
        self.playing = on;
    }

    /// The requested speed, × real time.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Sets the speed, clamped to [`SPEED_RANGE`] (a non-finite one is ignored).
    pub fn set_speed(&mut self, x: f64) {
        if x.is_finite() {
            self.speed = x.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
        }
    }

    /// Simulated seconds per wall second over the last frames.
    pub fn achieved(&self) -> f64 {
        self.achieved
    }

    /// The requested speed could not be held in the frame budget.
    pub fn lagging(&self) -> bool {
        self.lagging
    }

    /// A parameter that applies at reset changed since the last reset.
    pub fn pending_reset(&self) -> bool {
        self.pending_reset
    }

    /// The walk stopped at the link's stop time.
    pub fn at_until(&self) -> bool {
        self.at_until
    }

    /// Time the last seek took, ms.
    pub fn seek_ms(&self) -> f64 {
        self.seek_ms
    }

    /// When an edit forked the run, s (for the status line).
    pub fn forked_at(&self) -> Option<f64> {
        self.forked_at
    }

    /// The mouse pull, while it pulls.
    pub fn pull(&self) -> Option<&Pull> {
        self.pull.as_ref()
    }

    /// Moves the pull's target (the mouse), world coordinates.
    pub fn pull_to(&mut self, target: [f64; 2]) {
        if let Some(p) = self.pull.as_mut() {
            p.target = target;
        }
    }

    /// Lets go of the walker.
    pub fn end_pull(&mut self) {
        self.pull = None;
    }

    /// Run A of a comparison, when one is pinned.
    pub fn pinned(&self) -> Option<&Pinned> {
        self.pinned.as_ref()
    }

    /// Run A, to simulate it on or move its ghost.
    pub fn pinned_mut(&mut self) -> Option<&mut Pinned> {
        self.pinned.as_mut()
    }

    /// The A/B table over the two runs' common time: both at sample `min(A's, B's newest)`, so
    /// every row compares the same stretch of walking; with that window's end, s. Cached: it is
    /// computed again only when the window grows or a run changes.
    pub fn ab_table(&mut self) -> Option<(Comparison, f64)> {
        let a = self.pinned.as_ref()?;
        let k = a.samples().min(self.run.samples());
        let key = (k, a.preset.clone(), self.run.walker().trace_hash());
        if let Some((ck, cached)) = &self.table_cache {
            if *ck == key {
                return Some((cached.clone(), sample_time(k, self.control_dt())));
            }
        }
        let sa = a.summary_at(k);
        let sb = if k >= self.run.samples() {
            self.run.walker().summary()
        } else {
            self.timeline
                .seek_from(None, k, &self.run)
                .walker()
                .summary()
        };
        let table = biped_core::compare::compare(&sa, &sb);
        self.table_cache = Some((key, table.clone()));
        Some((table, sample_time(k, self.control_dt())))
    }

    /// The current run's summary at sample `k` (at most its newest).
    pub fn summary_at(&self, k: u64) -> biped_core::metrics::Summary {
        if k >= self.run.samples() {
            return self.run.walker().summary();
        }
        self.timeline
            .seek_from(None, k, &self.run)
            .walker()
            .summary()
    }

    /// The A/B table as last computed by [`Driver::ab_table`] (the frame's logic does, every
    /// frame), with its window's end, s.
    pub fn cached_ab_table(&self) -> Option<(&Comparison, f64)> {
        let a = self.pinned.as_ref()?;
        let ((k, preset, _), table) = self.table_cache.as_ref()?;
        (*preset == a.preset).then(|| (table, sample_time(*k, self.control_dt())))
    }

    /// Drops run A (and the fork's note: the comparison is over).
    pub fn unpin(&mut self) {
        self.pinned = None;
        self.forked_at = None;
    }

    /// Whether live edits are recorded as timed events.
    pub fn record_events(&self) -> bool {
        self.record_events
    }

    /// Records live edits as timed events (on), or makes them the run's own values (off, the
    /// default).
    pub fn set_record_events(&mut self, on: bool) {
        self.record_events = on;
    }

    /// Whether Fork was chosen at the sample being viewed.
    pub fn fork_armed(&self) -> bool {
        self.fork_armed && self.scrubbed()
    }

    /// Fork at the sample being viewed: the next edit there becomes an event of a new run B
    /// that goes on from there (the old run kept as A when none is pinned).
    pub fn arm_fork(&mut self, on: bool) {
        self.fork_armed = on && self.scrubbed();
    }

    /// The walk on screen took a live edit since its start (its link gives another walk until
    /// the next reset).
    pub fn live_edited(&self) -> bool {
        self.live_edited
    }

    /// Re-simulating to a past time after an edit there.
    pub fn replaying(&self) -> bool {
        self.replay_to.is_some()
    }

    /// A slider drag starts (`true`) or ends. In event mode the walk holds still while it lasts,
    /// so the drag is one event at one sample (its final value) and the link replays exactly
    /// what was shown.
    pub fn set_dragging(&mut self, dragging: bool) {
        match (dragging, self.drag_resume) {
            (true, None) if self.record_events || self.fork_armed() => {
                self.drag_resume = Some(self.playing);
                self.playing = false;
            }
            (false, Some(play)) => {
                self.drag_resume = None;
                self.playing = play;
            }
            _ => {}
        }
    }

    /// Turns on every status-line indicator (slower, reset pending, forked at `forked`), for
    /// the layout tests.
    #[cfg(test)]
    pub(crate) fn show_indicators_for_tests(&mut self, forked: Option<f64>) {
        self.lagging = true;
        self.pending_reset = true;
        self.forked_at = forked;
    }

    /// Restarts from the current preset (terrain, initial state and events included). A paused
    /// walk stays paused (to look at the start); one stopped by a fall or by the link's stop time
    /// plays. If the preset cannot start the running walk is kept and the error says why.
    pub fn reset(&mut self) -> AppResult<()> {
        let play = self.playing || self.at_until || self.run.walker().fallen();
        let r = Run::new(&self.preset)?;
        self.restart_with(r);
        self.pending_reset = false;
        self.playing = play;
        Ok(())
    }

    fn restart_with(&mut self, run: Run) {
        self.timeline = Timeline::new(&run);
        self.run = run;
        self.view = None;
        self.plots.clear();
        self.recording.clear();
        self.at_until = false;
        self.pull = None;
        self.debt = 0.0;
        self.forked_at = None;
        self.fork_armed = false;
        self.live_edited = false;
        self.replay_to = None;
    }

    /// Replaces the preset and starts it (a pinned run stays: the new run is its B). A preset
    /// that cannot start leaves everything as it was.
    pub fn load(&mut self, preset: Preset) -> AppResult<()> {
        let r = Run::new(&preset)?;
        self.preset = preset;
        self.restart_with(r);
        self.pending_reset = false;
        self.playing = true;
        Ok(())
    }

    fn stop_samples(&self) -> Option<u64> {
        self.preset
            .until
            .map(|t| libm::round(t / self.control_dt()) as u64)
    }

    // --- Viewing the past -----------------------------------------------------------------

    /// Shows control sample `k` (the newest when `k` is at or past it). Returns the time it
    /// took, ms.
    pub fn seek_samples(&mut self, k: u64) -> f64 {
        let t0 = Instant::now();
        if k >= self.run.samples() {
            self.view = None;
        } else {
            let from = self.view.take();
            self.view = Some(self.timeline.seek_from(from, k, &self.run));
        }
        self.debt = 0.0;
        self.seek_ms = t0.elapsed().as_secs_f64() * 1e3;
        self.seek_ms
    }

    /// Shows the run at time `t`, s (clamped to the run so far).
    pub fn seek(&mut self, t: f64) -> f64 {
        let t = if t.is_finite() { t.max(0.0) } else { 0.0 };
        let k = libm::round(t / self.control_dt()) as u64;
        self.seek_samples(k)
    }

    /// One control sample back (paused).
    pub fn step_back(&mut self) {
        self.playing = false;
        let k = self.shown_run().samples();
        if k > 0 {
            self.seek_samples(k - 1);
        }
    }

    /// Back to the start (paused).
    pub fn home(&mut self) {
        self.playing = false;
        self.seek_samples(0);
    }

    /// One control sample forward (the "single step" button): through the recorded run when a
    /// past sample is viewed, else a new sample.
    pub fn step_once(&mut self) {
        if self.scrubbed() {
            let k = self.shown_run().samples() + 1;
            self.seek_samples(k);
            return;
        }
        if self.stop_samples().is_some_and(|n| self.run.samples() >= n) {
            self.at_until = true;
            return;
        }
        self.sample();
    }

    // --- Advancing -----------------------------------------------------------------------

    /// Takes one new sample of the run (the mouse pull's push first, if one is due).
    fn sample(&mut self) -> bool {
        self.pull_push();
        match self.run.advance() {
            Some(s) => {
                self.timeline.observe(&self.run);
                self.plots.push(&s, self.run.walker());
                self.recording.push(s);
                true
            }
            None => false,
        }
    }

    /// Advances by `wall_dt` of real time at the requested speed, within `budget` seconds of
    /// computation. When the budget runs out the walk falls behind (it runs slower) rather than
    /// the page freezing; `lagging` says so. A past sample being viewed plays on through the
    /// recorded run (the same walk) until it reaches the newest one.
    pub fn advance_frame(&mut self, wall_dt: f64, budget: f64) {
        if let Some(target) = self.replay_to {
            self.replay(target, budget);
            return;
        }
        if !self.playing || self.walker().fallen() || (self.at_until && !self.scrubbed()) {
            self.achieved = 0.0;
            self.lagging = false;
            self.debt = 0.0;
            return;
        }
        let wall_dt = wall_dt.clamp(0.0, 0.25);
        let tc = self.control_dt();
        self.debt += wall_dt * self.speed.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
        let start = Instant::now();
        let mut done = 0u64;
        let stop = self.stop_samples();
        let mut out_of_time = false;
        while self.debt >= tc {
            if let Some(v) = self.view.as_mut() {
                if v.advance().is_none() {
                    break;
                }
                if v.samples() >= self.run.samples() {
                    self.view = None;
                }
            } else {
                if stop.is_some_and(|n| self.run.samples() >= n) {
                    self.at_until = true;
                    self.playing = false;
                    break;
                }
                if !self.sample() {
                    break;
                }
            }
            self.debt -= tc;
            done += 1;
            if done % 16 == 0 && start.elapsed().as_secs_f64() > budget {
                out_of_time = true;
                break;
            }
        }
        // Whatever could not be simulated this frame is dropped, not carried: the walk runs
        // slower instead of piling up work.
        self.lagging = out_of_time && self.debt > 2.0 * tc;
        if out_of_time {
            self.debt = 0.0;
        }
        let sim = done as f64 * tc;
        let inst = if wall_dt > 0.0 { sim / wall_dt } else { 0.0 };
        self.achieved = 0.9 * self.achieved + 0.1 * inst;
    }

    /// Walks the run on towards sample `target` for at most `budget` seconds (an edit at a past
    /// time: the walk to that time is shown again with the new value), then stops there.
    fn replay(&mut self, target: u64, budget: f64) {
        let start = Instant::now();
        let mut n = 0u32;
        while self.run.samples() < target {
            if !self.sample() {
                break;
            }
            n += 1;
            if n % 64 == 0 && start.elapsed().as_secs_f64() > budget {
                return;
            }
        }
        self.replay_to = None;
        self.achieved = 0.0;
        self.debt = 0.0;
    }

    /// Runs a pending replay to its end at once (the tests and the JS API, which want the state
    /// after an edit without waiting for frames).
    pub fn finish_replay(&mut self) {
        if let Some(target) = self.replay_to {
            self.replay(target, f64::INFINITY);
        }
    }

    // --- Events ---------------------------------------------------------------------------

    /// The events, in the order they apply.
    pub fn events(&self) -> &[Event] {
        &self.preset.events
    }

    fn rebuild_schedule(&mut self) {
        let s = Schedule::new(&self.preset.events, self.control_dt());
        self.run.set_schedule(Arc::new(s));
    }

    /// Adds `action` as an event at the sample being viewed (forking the run there when it is a
    /// past one). A parameter change at a sample that already changes the same parameter
    /// replaces it (a slider dragged while paused). An event the link could not replay (at or
    /// after the stop time, or breaking a constraint with a later event) is refused, and the
    /// run is left as it was.
    pub fn add_event(&mut self, action: Action) -> AppResult<()> {
        let cdt = self.control_dt();
        let k = self.shown_run().samples();
        let time = sample_time(k, cdt);
        let event = Event { time, action };
        // Check on a copy first (after the fork it would be, without the later events).
        let mut trial = self.preset.clone();
        if self.scrubbed() {
            trial.events.retain(|e| sample_index(e.time, cdt) <= k);
        }
        let replaced = match action {
            Action::Set { key, .. } => trial.events.iter().position(|e| {
                sample_index(e.time, cdt) == k
                    && matches!(e.action, Action::Set { key: k2, .. } if k2 == key)
            }),
            Action::Push(_) => None,
        };
        match replaced {
            Some(i) => trial.events[i] = event,
            None => {
                let at = trial.events.partition_point(|e| e.time <= time);
                trial.events.insert(at, event);
            }
        }
        if let Some(u) = trial.until {
            if k >= libm::round(u / cdt) as u64 {
                return Err(AppError::AtStopTime { until: u });
            }
        }
        trial.validate()?;
        if self.scrubbed() {
            self.fork_at_view();
        }
        self.preset.events = trial.events;
        self.rebuild_schedule();
        Ok(())
    }

    /// Follows the browser's undo or redo of events: when `target` is the current preset with
    /// other events (the same parameters at t = 0), the run goes back to the first sample where
    /// the two lists differ and goes on from there with `target`'s events, instead of restarting:
    /// what came before is the same run. Returns false (and changes nothing) when `target`
    /// differs otherwise, or its events cannot be replayed.
    pub fn follow_events(&mut self, target: &Preset) -> bool {
        use biped_core::preset::fragment;
        if fragment(&target.without_events()) != fragment(&self.preset.without_events())
            || target.validate().is_err()
        {
            return false;
        }
        let (old, new) = (&self.preset.events, &target.events);
        let same = old.iter().zip(new).take_while(|(a, b)| a == b).count();
        let first = [old.get(same), new.get(same)]
            .into_iter()
            .flatten()
            .map(|e| e.time)
            .fold(f64::INFINITY, f64::min);
        if !first.is_finite() {
            return true; // the same events
        }
        let k = sample_index(first, self.control_dt());
        if k < self.run.samples() {
            self.seek_samples(k);
            let forked = self.forked_at;
            self.fork_view(false);
            self.forked_at = forked;
        } else {
            self.view = None;
        }
        self.preset.events = target.events.clone();
        self.rebuild_schedule();
        self.pull = None;
        true
    }

    /// A push at the sample being viewed.
    pub fn push(&mut self, impulse: [f64; 2], duration: f64) -> AppResult<()> {
        let p = Push { impulse, duration };
        p.check()?;
        self.add_event(Action::Push(p))
    }

    /// Drops every event (the parameters at t = 0 stay); restarts.
    pub fn clear_events(&mut self) -> AppResult<()> {
        self.preset.events.clear();
        self.reset()
    }

    /// The mouse pull's push for the next window of samples, when one is due: the spring force
    /// now, rounded to a recorded impulse over the window.
    fn pull_push(&mut self) {
        let k = self.run.samples();
        let cdt = self.control_dt();
        let Some(pull) = self.pull.as_mut() else {
            return;
        };
        if k < pull.next {
            return;
        }
        let f = pull.spring(self.run.walker());
        let n = pull.window;
        pull.next = k + n;
        let dur = sample_time(n, cdt);
        // Divided rather than multiplied by the step, so 0.41 is written 0.41.
        let round = |v: f64| libm::round(v * dur * IMPULSE_PER_N_S) / IMPULSE_PER_N_S;
        let impulse = [round(f[0]), round(f[1])];
        if impulse == [0.0, 0.0] {
            return;
        }
        let _ = self.push(impulse, dur);
    }

    /// Starts pulling the walker from world point `grab` (forking first when a past sample is
    /// viewed).
    pub fn start_pull(&mut self, grab: [f64; 2]) {
        if self.scrubbed() {
            self.fork_at_view();
        }
        let cdt = self.control_dt();
        self.pull = Some(Pull::start(
            self.run.walker(),
            grab,
            self.run.samples(),
            cdt,
        ));
    }

    /// Forks the run at the sample being viewed: the viewed state becomes the newest, the events
    /// after it, the keyframes, plot points and recorded samples of the old future are dropped;
    /// the old run is kept as run A when none is pinned.
    fn fork_at_view(&mut self) {
        self.fork_view(true);
    }

    /// [`Self::fork_at_view`], keeping the old run as run A only when `as_a`.
    fn fork_view(&mut self, as_a: bool) {
        let Some(view) = self.view.take() else {
            return;
        };
        let k = view.samples();
        let cdt = self.control_dt();
        if as_a && self.pinned.is_none() {
            if let Ok(a) = self.pinned_now(false) {
                self.pinned = Some(a);
            }
        }
        self.run = view;
        self.timeline.truncate_after(k);
        self.plots
            .truncate_after(sample_time(k, cdt) - 0.5 * cdt, k);
        self.recording.truncate(k as usize);
        self.preset
            .events
            .retain(|e| sample_index(e.time, cdt) <= k);
        self.rebuild_schedule();
        self.at_until = false;
        self.forked_at = Some(self.run.time());
    }

    // --- Comparison -----------------------------------------------------------------------

    /// The current run as run A: its preset with the stop time it will run to (its own, or the
    /// time reached), its state, keyframes and plots. With `same_length`, a preset without a stop
    /// time gets A's, so the next run is as long (Pin as A; a fork's B runs on past A instead).
    fn pinned_now(&mut self, same_length: bool) -> AppResult<Pinned> {
        let mut a = self.preset.clone();
        let end = match a.until {
            Some(u) => u,
            None => {
                let k = self.run.samples();
                if k == 0 {
                    return Err(AppError::NothingToPin);
                }
                sample_time(k, self.control_dt())
            }
        };
        a.until = Some(end);
        if same_length && self.preset.until.is_none() {
            self.preset.until = Some(end);
        }
        Ok(Pinned::from_parts(
            a,
            self.run.clone(),
            self.timeline.clone(),
            self.plots.clone(),
        ))
    }

    /// "Pin as A": keeps the current run for comparison; what runs next is B.
    pub fn pin(&mut self) -> AppResult<()> {
        let a = self.pinned_now(true)?;
        self.pinned = Some(a);
        if self.stop_samples().is_some_and(|n| self.run.samples() >= n) {
            self.at_until = true;
            self.playing = false;
        }
        Ok(())
    }

    /// Pins `preset` as run A (a comparison link's `a=`), simulated from its start.
    pub fn pin_preset(&mut self, preset: Preset) -> AppResult<()> {
        self.pinned = Some(Pinned::new(preset)?);
        Ok(())
    }

    // --- The panel ------------------------------------------------------------------------

    /// What the panel shows: the preset's parameters with the events up to the sample being
    /// viewed applied (the live values in effect there, with an edit made there).
    pub fn shown(&self) -> Preset {
        let cdt = self.control_dt();
        let k = self.shown_run().samples();
        let mut p = self.preset.without_events();
        for e in &self.preset.events {
            if sample_index(e.time, cdt) <= k {
                p.apply_event(e);
            }
        }
        p
    }

    /// Applies the panel's edits (`before` → `after`, both from [`Driver::shown`]). A reset-only
    /// parameter waits for the reset. A live one is kept in `mode` (`None`: as the switches say —
    /// [`EditMode::Event`] while recording or after Fork, else [`EditMode::RunValue`]):
    /// - the run's own value: the link's `key=value` from t = 0, applied to the walk at once at
    ///   the newest sample; at a past time the run is walked again from its start to that time
    ///   with it; at the start, a fresh start with it. It never pins a run A or sets a stop time;
    /// - an event at the sample viewed (forking a past run there); at the start, the run's own
    ///   value.
    ///
    /// At the stop time nothing follows: the run's own value, for the next reset. Returns why
    /// an edit was refused, if one was.
    pub fn edit(
        &mut self,
        before: &Preset,
        after: &Preset,
        mode: Option<EditMode>,
    ) -> AppResult<()> {
        let mode = mode.unwrap_or(if self.record_events || self.fork_armed() {
            EditMode::Event
        } else {
            EditMode::RunValue
        });
        let mut refused = Ok(());
        for param in PARAMS {
            let v = after.get(param);
            if v.to_bits() == before.get(param).to_bits() {
                continue;
            }
            if !param.live || param.key == "until" {
                let _ = self.preset.assign(param, v);
                if !param.live {
                    self.pending_reset = true;
                }
                continue;
            }
            let k = self.shown_run().samples();
            let r = if self.stop_samples().is_some_and(|n| k >= n) {
                self.preset
                    .assign(param, v)
                    .map_err(AppError::from)
                    .map(|()| {
                        self.pending_reset = true;
                    })
            } else if k == 0 || mode == EditMode::RunValue {
                self.set_run_value(param, v, k)
            } else {
                self.add_event(Action::Set {
                    key: param.key,
                    value: v,
                })
            };
            if let Err(e) = r {
                refused = Err(AppError::Edit {
                    key: param.key,
                    source: Box::new(e),
                });
            }
        }
        refused
    }

    /// The run's own value of live parameter `param`, edited while sample `k` is shown.
    fn set_run_value(
        &mut self,
        param: &biped_core::preset::Param,
        v: f64,
        k: u64,
    ) -> AppResult<()> {
        let mut trial = self.preset.clone();
        trial.assign(param, v)?;
        trial.validate()?;
        if k == 0 || self.scrubbed() {
            // From the start with the new value; at a past time, walked again to that time.
            let run = Run::new(&trial)?;
            self.preset = trial;
            self.restart_with(run);
            self.replay_to = (k > 0).then_some(k);
        } else {
            // The walk goes on with it now.
            let mut live = self.run.live().clone();
            live.assign(param, v)?;
            self.preset = trial;
            self.run.set_live(&live);
            self.timeline.keep(&self.run);
            self.live_edited = true;
        }
        Ok(())
    }

    /// Sets a live parameter as the panel would (the JS API's `set`).
    pub fn set_live(&mut self, param: &biped_core::preset::Param, v: f64) -> AppResult<()> {
        let before = self.shown();
        let mut after = before.clone();
        after.set(param, v)?;
        self.edit(&before, &after, None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::preset::{comparison_fragment, fragment, param, parse_link};
    use biped_core::run;

    fn driver(link: &str) -> Driver {
        let p = parse_link(link);
        assert!(p.notices.is_empty(), "{:?}", p.notices);
        Driver::new(p.preset).unwrap()
    }

    fn steps(d: &mut Driver, n: u64) {
        for _ in 0..n {
            d.step_once();
        }
    }

    fn replay(frag: &str, seconds: f64) -> u64 {
        let p = run::resolve(frag).unwrap();
        run::walk(&p, seconds, |_| {}).unwrap().trace_hash()
    }

    #[test]
    fn edits_during_the_run_become_events_and_the_link_replays_it() {
        let mut d = driver("v=1&preset=paper&until=3");
        d.set_record_events(true);
        steps(&mut d, 1000);
        d.set_live(param("kv").unwrap(), 1.2).unwrap();
        assert_eq!(d.shown().control.k_v, 1.2, "the panel shows the edit");
        // Dragged further while paused: the same event, a new value.
        d.set_live(param("kv").unwrap(), 1.3).unwrap();
        steps(&mut d, 500);
        d.push([10.0, 0.0], 0.1).unwrap();
        steps(&mut d, 1500);
        let f = fragment(&d.preset);
        assert_eq!(f, "v=1&preset=paper&until=3&e=1:kv=1.3&e=1.5:push=10,0,0.1");
        assert!(d.at_until || d.head().samples() == 3000);
        assert_eq!(d.head().walker().trace_hash(), replay(&f, 3.0));
        // The panel shows the value in effect at the time viewed.
        assert_eq!(d.shown().control.k_v, 1.3);
        d.seek(0.5);
        assert_eq!(d.shown().control.k_v, 0.75);
    }

    #[test]
    fn an_edit_at_the_start_is_the_runs_own_value() {
        let mut d = driver("v=1&preset=paper&until=1");
        d.set_live(param("kv").unwrap(), 1.1).unwrap();
        assert!(d.events().is_empty());
        steps(&mut d, 1000);
        assert_eq!(fragment(&d.preset), "v=1&preset=paper&kv=1.1&until=1");
        assert_eq!(
            d.head().walker().trace_hash(),
            replay(&fragment(&d.preset), 1.0)
        );
    }

    #[test]
    fn a_seek_shows_the_run_at_that_sample_and_playing_on_replays_it() {
        let mut d = driver("v=1&preset=paper&e=0.8:push=12,0,0.1");
        steps(&mut d, 2000);
        let head = d.head().walker().trace_hash();
        d.seek(1.234);
        assert!(d.scrubbed());
        assert_eq!(d.walker().samples(), 1234);
        // The run to that time, events included.
        let p = run::resolve("v=1&preset=paper&e=0.8:push=12,0,0.1").unwrap();
        let mut r = Run::new(&p).unwrap();
        r.run_until(1.234, |_| {});
        assert_eq!(d.walker().trace_hash(), r.walker().trace_hash());
        d.step_back();
        assert_eq!(d.walker().samples(), 1233);
        d.step_once();
        assert_eq!(d.walker().samples(), 1234);
        d.playing = true;
        for _ in 0..20 {
            d.advance_frame(0.1, 1.0);
        }
        assert!(!d.scrubbed(), "caught up with the newest sample");
        // It went on from there: the same walk as the link's, to as far as it got.
        let k = d.head().samples();
        assert!(k > 2000);
        let mut r = Run::new(&p).unwrap();
        while r.samples() < 2000 {
            r.advance();
        }
        assert_eq!(r.walker().trace_hash(), head, "the head before playing on");
        while r.samples() < k {
            r.advance();
        }
        assert_eq!(d.head().walker().trace_hash(), r.walker().trace_hash());
        d.home();
        assert_eq!(d.walker().samples(), 0);
    }

    #[test]
    fn a_push_at_a_past_time_forks_and_keeps_the_old_run_as_a() {
        let mut d = driver("v=1&preset=paper&e=1.5:kv=1.2");
        steps(&mut d, 2000);
        let old = fragment(&d.preset);
        d.seek(1.0);
        d.push([-15.0, 0.0], 0.1).unwrap();
        assert!(!d.scrubbed());
        assert_eq!(d.head().samples(), 1000);
        assert!(d.forked_at.is_some());
        // The old future's event is dropped; the old run is A, as long as it had run; B gets no
        // stop time (it runs on past A: the table compares their common time).
        assert_eq!(fragment(&d.preset), "v=1&preset=paper&e=1:push=-15,0,0.1");
        let a = d.pinned.as_ref().unwrap();
        assert_eq!(fragment(&a.preset), old.replace("&e=1.5", "&until=2&e=1.5"));
        assert!(a.done());
        steps(&mut d, 1000);
        assert!(!d.at_until);
        assert_eq!(d.head().samples(), 2000);
        let link = comparison_fragment(&d.preset, &d.pinned.as_ref().unwrap().preset);
        let (pb, pa) = run::resolve_pair(&link).unwrap();
        let sa = run::walk(&pa.unwrap(), 2.0, |_| {}).unwrap().summary();
        let sb = run::walk(&pb, 2.0, |_| {}).unwrap().summary();
        let table = d.pinned.as_ref().unwrap().table(d.head().walker());
        assert_eq!(table, biped_core::compare::compare(&sa, &sb));
    }

    #[test]
    fn the_mouse_pull_is_recorded_as_pushes_that_replay() {
        let mut d = driver("v=1&preset=paper&until=2");
        steps(&mut d, 800);
        let w = d.walker();
        let grab = w.sim.data.pose.point(&w.sim.model.torso_com);
        d.start_pull(grab);
        d.pull.as_mut().unwrap().target = [grab[0] + 0.1, grab[1]];
        steps(&mut d, 230);
        d.pull = None;
        steps(&mut d, 970);
        let pushes: Vec<_> = d.events().to_vec();
        assert_eq!(pushes.len(), 5, "{pushes:?}");
        for (i, e) in pushes.iter().enumerate() {
            assert!(
                (e.time - (0.8 + 0.05 * i as f64)).abs() < 1e-9,
                "{}",
                e.time
            );
            let Action::Push(p) = e.action else {
                panic!("{e:?}")
            };
            assert_eq!(p.duration, 0.05);
            for v in p.impulse {
                assert!(format!("{v}").len() <= 6, "{v} is written short");
            }
            // The mouse holds still while the walker walks on past it: forward, then back.
            if i == 0 {
                assert!(p.impulse[0] > 0.0, "{p:?}");
            }
        }
        let f = fragment(&d.preset);
        assert_eq!(d.head().walker().trace_hash(), replay(&f, 2.0));
    }

    #[test]
    fn an_event_the_link_could_not_replay_is_refused() {
        let mut d = driver("v=1&preset=paper&until=1&e=0.8:fmax=900");
        d.set_record_events(true);
        steps(&mut d, 500);
        // F_des min 1000 N now would break the clip when F_des max falls to 900 N at 0.8 s.
        let e = d
            .set_live(param("fmin").unwrap(), 1000.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("fmin") && e.contains("fmax"), "{e}");
        assert_eq!(d.events().len(), 1);
        steps(&mut d, 501);
        assert!(d.at_until);
        assert!(d
            .push([5.0, 0.0], 0.1)
            .unwrap_err()
            .to_string()
            .contains("stop time"));
        assert_eq!(
            d.head().walker().trace_hash(),
            replay(&fragment(&d.preset), 1.0)
        );
        // At the stop time a gain is the run's own value, for the next reset.
        d.set_live(param("kv").unwrap(), 0.9).unwrap();
        assert!(d.pending_reset);
        assert_eq!(d.shown().control.k_v, 0.9);
        assert_eq!(d.events().len(), 1);
        d.reset().unwrap();
        steps(&mut d, 1000);
        assert_eq!(
            fragment(&d.preset),
            "v=1&preset=paper&kv=0.9&until=1&e=0.8:fmax=900"
        );
        assert_eq!(
            d.head().walker().trace_hash(),
            replay(&fragment(&d.preset), 1.0)
        );
    }

    #[test]
    fn undoing_an_event_goes_back_to_it_and_replays_without_it() {
        let mut d = driver("#v=1&preset=paper");
        steps(&mut d, 500);
        let before = d.preset.clone();
        d.push([5.0, 0.0], 0.1).unwrap();
        steps(&mut d, 700);
        let with_push = d.preset.clone();
        assert!(d.follow_events(&before), "undo");
        assert_eq!(d.head().samples(), 500, "back at the push");
        assert!(d.pinned.is_none(), "an undo is not a comparison");
        steps(&mut d, 700);
        assert_eq!(
            d.head().walker().trace_hash(),
            replay(&fragment(&before), 1.2),
            "the same as the link without the push"
        );
        assert!(d.follow_events(&with_push), "redo");
        steps(&mut d, 700);
        assert_eq!(
            d.head().walker().trace_hash(),
            replay(&fragment(&with_push), 1.2)
        );
        let mut other = with_push.clone();
        other.set(param("vdes").unwrap(), 0.3).unwrap();
        assert!(!d.follow_events(&other), "other parameters restart");
    }

    #[test]
    fn a_live_edit_is_the_runs_own_value_and_applies_at_once() {
        let mut d = driver("v=1&preset=paper&until=3");
        steps(&mut d, 1000);
        d.set_live(param("kv").unwrap(), 1.4).unwrap();
        assert!(d.events().is_empty(), "no event: {:?}", d.events());
        assert_eq!(fragment(&d.preset), "v=1&preset=paper&kv=1.4&until=3");
        assert_eq!(d.walker().ctrl.params.k_v, 1.4, "the walk has it now");
        assert!(d.live_edited(), "the walk shown is not its link's");
        assert!(d.pinned.is_none() && d.preset.until == Some(3.0));
        steps(&mut d, 500);
        // A seek back past the edit shows what was walked (the timeline kept the edit).
        let head = d.head().walker().trace_hash();
        d.seek(1.2);
        d.seek_samples(u64::MAX);
        assert_eq!(d.walker().trace_hash(), head);
        d.seek(1.2);
        let mut r = d.shown_run().clone();
        while r.samples() < 1500 {
            r.advance();
        }
        assert_eq!(
            r.walker().trace_hash(),
            head,
            "re-simulated from the edit's keyframe"
        );
        // Reset: the value from t = 0, the link's walk.
        d.reset().unwrap();
        assert!(!d.live_edited());
        steps(&mut d, 3000);
        assert_eq!(
            d.head().walker().trace_hash(),
            replay("v=1&preset=paper&kv=1.4&until=3", 3.0)
        );
    }

    #[test]
    fn an_edit_at_the_start_or_a_past_time_neither_pins_nor_stops() {
        let mut d = driver("v=1&preset=paper");
        steps(&mut d, 1500);
        d.home();
        d.set_live(param("kv").unwrap(), 1.5).unwrap();
        assert!(d.pinned.is_none(), "no comparison");
        assert_eq!(d.preset.until, None, "no stop time");
        assert_eq!(fragment(&d.preset), "v=1&preset=paper&kv=1.5");
        assert_eq!(d.head().samples(), 0);
        steps(&mut d, 1200);
        // At a past time: the run's own value, walked again to the time viewed.
        d.seek(0.7);
        d.set_live(param("kv").unwrap(), 0.9).unwrap();
        assert!(d.replaying());
        d.finish_replay();
        assert!(
            !d.scrubbed() && d.head().samples() == 700,
            "{}",
            d.head().samples()
        );
        assert!(d.pinned.is_none() && d.preset.until.is_none());
        assert_eq!(
            d.head().walker().trace_hash(),
            replay("v=1&preset=paper&kv=0.9", 0.7)
        );
        assert!(!d.live_edited(), "the walk shown is its link's");
    }

    #[test]
    fn a_drag_in_event_mode_is_one_event_at_one_sample() {
        let mut d = driver("v=1&preset=paper&until=3");
        d.set_record_events(true);
        steps(&mut d, 800);
        d.playing = true;
        d.set_dragging(true);
        assert!(
            !d.playing,
            "the walk holds still while the slider is dragged"
        );
        for v in [0.8, 0.9, 1.0, 1.1, 1.2] {
            d.set_live(param("kv").unwrap(), v).unwrap();
            d.advance_frame(0.1, 1.0);
        }
        d.set_dragging(false);
        assert!(d.playing, "and plays on after");
        assert_eq!(d.events().len(), 1, "{:?}", d.events());
        assert_eq!(fragment(&d.preset), "v=1&preset=paper&until=3&e=0.8:kv=1.2");
    }

    #[test]
    fn fork_at_a_past_time_makes_the_edit_an_event_of_run_b() {
        let mut d = driver("v=1&preset=paper");
        steps(&mut d, 1500);
        d.seek(1.0);
        d.arm_fork(true);
        assert!(d.fork_armed());
        d.set_live(param("kv").unwrap(), 1.2).unwrap();
        assert!(!d.scrubbed() && d.head().samples() == 1000);
        assert_eq!(fragment(&d.preset), "v=1&preset=paper&e=1:kv=1.2");
        let a = d.pinned.as_ref().expect("the old run is A");
        assert_eq!(a.preset.until, Some(1.5));
        assert_eq!(d.preset.until, None, "B runs on past A");
        assert!(
            (d.forked_at.unwrap() - 1.0).abs() < 1e-9,
            "{:?}",
            d.forked_at
        );
        d.unpin();
        assert_eq!(d.forked_at, None, "Unpin ends the comparison and its note");
    }

    #[test]
    fn pinning_gives_the_next_run_the_same_length() {
        let mut d = driver("v=1&preset=flat");
        assert!(d.pin().is_err(), "nothing to pin at t = 0");
        steps(&mut d, 1500);
        d.pin().unwrap();
        assert_eq!(d.preset.until, Some(1.5));
        assert!(d.at_until);
        assert_eq!(d.pinned.as_ref().unwrap().preset.until, Some(1.5));
    }
}
