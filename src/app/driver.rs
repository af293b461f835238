//! Runs the walk inside the app: the current preset, the walker, the frame budget and the
//! recorded trace. No UI here.

use super::history::History;
use super::recording::Recording;
use biped_core::preset::Preset;
use biped_core::sample::Sample;
use biped_core::walk::Walker;
use web_time::Instant;

/// Samples kept for "Download CSV" (120 s at the default 1 kHz control rate; ~70 MB at most).
pub const RECORD_CAP: usize = 120_000;
/// Slowest and fastest simulation speed, × real time.
pub const SPEED_RANGE: (f64, f64) = (0.1, 10.0);

/// The walk shown by the app.
pub struct Driver {
    /// What the panel edits; the walk was started from it (plus live edits).
    pub preset: Preset,
    /// The running walk.
    pub walker: Walker,
    /// Plot buffers.
    pub history: History,
    /// Samples since the reset, for the CSV export (bounded by [`RECORD_CAP`]).
    pub recording: Recording,
    /// Running or paused.
    pub playing: bool,
    /// Requested speed, × real time.
    pub speed: f64,
    /// Simulated seconds per wall second over the last frames.
    pub achieved: f64,
    /// The requested speed could not be held in the frame budget.
    pub lagging: bool,
    /// A live parameter changed after the start: the link no longer reproduces this exact run.
    pub edited: bool,
    /// A parameter that applies at reset changed since the last reset.
    pub pending_reset: bool,
    /// The walk paused at the link's stop time.
    pub at_until: bool,
    /// Why the last reset was refused, if it was.
    pub error: Option<String>,
    debt: f64,
}

impl Driver {
    /// Starts a walk from `preset`.
    pub fn new(preset: Preset) -> Result<Self, biped_core::Error> {
        preset.validate()?;
        let walker = Walker::new(&preset.setup())?;
        Ok(Self {
            preset,
            walker,
            history: History::new(),
            recording: Recording::new(RECORD_CAP),
            playing: true,
            speed: 1.0,
            achieved: 0.0,
            lagging: false,
            edited: false,
            pending_reset: false,
            at_until: false,
            error: None,
            debt: 0.0,
        })
    }

    /// Restarts from the current preset (terrain and initial state included). A paused walk stays
    /// paused (to look at the start); one stopped by a fall or by the link's stop time plays. If
    /// the preset is invalid the running walk is kept and the reason is stored in `error`.
    pub fn reset(&mut self) {
        let play = self.playing || self.at_until || self.walker.fallen();
        match self
            .preset
            .validate()
            .and_then(|()| Walker::new(&self.preset.setup()))
        {
            Ok(w) => {
                self.walker = w;
                self.history.clear();
                self.recording.clear();
                self.edited = false;
                self.pending_reset = false;
                self.at_until = false;
                self.error = None;
                self.debt = 0.0;
                self.playing = play;
            }
            Err(e) => self.error = Some(e.to_string()),
        }
    }

    /// Replaces the preset and starts it.
    pub fn load(&mut self, preset: Preset) {
        let old = std::mem::replace(&mut self.preset, preset);
        self.playing = true;
        self.reset();
        if self.error.is_some() {
            self.preset = old;
        }
    }

    /// Pushes every live parameter of the preset into the running walk.
    pub fn apply_live(&mut self) {
        let setup = self.preset.setup();
        let w = &mut self.walker;
        if w.ctrl.params != setup.control
            || w.sim.contact != setup.contact
            || w.setup.fall != setup.fall
        {
            self.edited = w.time() > 0.0 || self.edited;
        }
        w.ctrl.params = setup.control;
        w.sim.contact = setup.contact;
        w.sim.params.torque_limit = setup.sim.torque_limit;
        w.setup.fall = setup.fall;
    }

    fn stop_samples(&self) -> Option<u64> {
        self.preset
            .until
            .map(|t| libm::round(t / self.walker.setup.control.control_dt) as u64)
    }

    /// One control sample (the "single step" button).
    pub fn step_once(&mut self) {
        if self
            .stop_samples()
            .is_some_and(|n| self.walker.metrics.samples >= n)
        {
            self.at_until = true;
            return;
        }
        if let Some(s) = self.walker.advance() {
            self.record(&s);
        }
    }

    fn record(&mut self, s: &Sample) {
        self.history.push(s, &self.walker);
        self.recording.push(*s);
    }

    /// Advances by `wall_dt` of real time at the requested speed, within `budget` seconds of
    /// computation. When the budget runs out the walk falls behind (it runs slower) rather than
    /// the page freezing; `lagging` says so.
    pub fn advance_frame(&mut self, wall_dt: f64, budget: f64) {
        if !self.playing || self.walker.fallen() || self.at_until {
            self.achieved = 0.0;
            self.lagging = false;
            self.debt = 0.0;
            return;
        }
        let wall_dt = wall_dt.clamp(0.0, 0.25);
        let tc = self.walker.setup.control.control_dt;
        self.debt += wall_dt * self.speed.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
        let start = Instant::now();
        let mut done = 0u64;
        let stop = self.stop_samples();
        let mut out_of_time = false;
        while self.debt >= tc {
            if stop.is_some_and(|n| self.walker.metrics.samples >= n) {
                self.at_until = true;
                self.playing = false;
                break;
            }
            match self.walker.advance() {
                Some(s) => self.record(&s),
                None => break,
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
}
