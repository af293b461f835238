//! Run A of a comparison, pinned ("Pin as A", a fork, or a link's `a=`): simulated to its stop
//! time in bounded chunks beside the current run B, with its keyframes (for the ghost at the time
//! being viewed) and plot buffers (its curves in every plot). No UI here: the ghost and the table
//! are drawn by `ui::views::compare`.

use super::plot_buffers::PlotBuffers;
use crate::app::error::AppResult;
use biped_core::compare::{compare, Comparison};
use biped_core::events::sample_index;
use biped_core::preset::Preset;
use biped_core::run::Run;
use biped_core::timeline::Timeline;
use biped_core::walk::Walker;
use web_time::Instant;

/// Run A of a comparison.
pub struct Pinned {
    /// Its definition, with the stop time it runs to.
    pub preset: Preset,
    run: Run,
    timeline: Timeline,
    /// Its plot buffers.
    pub plots: PlotBuffers,
    end: u64,
    ghost: Option<Run>,
}

impl Pinned {
    /// Run A from `preset`, simulated from its start to its stop time (without one, to
    /// `biped run`'s default duration, as the CLI runs it).
    pub fn new(mut preset: Preset) -> AppResult<Self> {
        preset
            .until
            .get_or_insert(biped_core::run::DEFAULT_DURATION_S);
        let run = Run::new(&preset)?;
        let timeline = Timeline::new(&run);
        Ok(Self::from_parts(preset, run, timeline, PlotBuffers::new()))
    }

    /// Run A as far as it has been simulated: `run` is its newest state, `timeline` and
    /// `plots` its past.
    pub fn from_parts(preset: Preset, run: Run, timeline: Timeline, plots: PlotBuffers) -> Self {
        let cdt = run.walker().setup.control.control_dt;
        let end = preset
            .until
            .map_or(run.samples(), |u| libm::round(u / cdt) as u64);
        Self {
            preset,
            run,
            timeline,
            plots,
            end,
            ghost: None,
        }
    }

    /// Simulated to its stop time (or fallen).
    pub fn done(&self) -> bool {
        self.run.samples() >= self.end || self.run.walker().fallen()
    }

    /// Simulates on towards the stop time for at most `budget` seconds of computation.
    pub fn catch_up(&mut self, budget: f64) {
        let start = Instant::now();
        let mut n = 0u32;
        while !self.done() {
            match self.run.advance() {
                Some(s) => {
                    self.timeline.observe(&self.run);
                    self.plots.push(&s, self.run.walker());
                }
                None => break,
            }
            n += 1;
            if n % 32 == 0 && start.elapsed().as_secs_f64() > budget {
                break;
            }
        }
    }

    /// Moves the ghost to time `t` (s) of run A, as far as A has been simulated.
    pub fn follow(&mut self, t: f64) {
        let cdt = self.run.walker().setup.control.control_dt;
        let k = sample_index(t - 0.5 * cdt, cdt).min(self.run.samples());
        if self.ghost.as_ref().is_some_and(|g| g.samples() == k) {
            return;
        }
        let from = self.ghost.take();
        self.ghost = Some(self.timeline.seek_from(from, k, &self.run));
    }

    /// A's walker at the time last followed.
    pub fn ghost(&self) -> Option<&Walker> {
        self.ghost.as_ref().map(|g| g.walker())
    }

    /// A's summary as far as it has been simulated (at its stop time once [`Pinned::done`]).
    pub fn summary(&self) -> biped_core::metrics::Summary {
        self.run.walker().summary()
    }

    /// The A/B table against run B's walker, each run as it is now.
    pub fn table(&self, b: &Walker) -> Comparison {
        compare(&self.summary(), &b.summary())
    }

    /// Control samples simulated so far.
    pub fn samples(&self) -> u64 {
        self.run.samples()
    }

    /// A's summary at sample `k` (at most as far as it has been simulated): its walk re-run from
    /// the keyframe before `k`.
    pub fn summary_at(&self, k: u64) -> biped_core::metrics::Summary {
        if k >= self.run.samples() {
            return self.summary();
        }
        self.timeline
            .seek_from(None, k, &self.run)
            .walker()
            .summary()
    }

    /// Bytes A's keyframes and plots hold.
    pub fn bytes(&self) -> usize {
        self.timeline.memory_bytes() + self.plots.bytes()
    }
}
