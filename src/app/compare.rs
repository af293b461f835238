//! A/B comparison in the tuner: run A, pinned ("Pin as A", a fork, or a link's `a=`), is
//! simulated to its stop time in bounded chunks beside the current run B; it is drawn as a
//! translucent ghost at the time being viewed, its curves go into every plot, and a small table
//! compares the two summaries (the same table `biped run --compare` prints).

use super::history::History;
use crate::render::geometry::Mesh;
use biped_core::compare::{compare, Cell, Comparison};
use biped_core::events::sample_index;
use biped_core::preset::Preset;
use biped_core::run::Run;
use biped_core::timeline::Timeline;
use biped_core::walk::Walker;
use eframe::egui::{self, Color32, RichText};
use web_time::Instant;

/// Colour of the ghost walker (translucent grey).
const GHOST: Color32 = Color32::from_rgba_premultiplied(70, 70, 80, 110);

/// Run A of a comparison.
pub struct Pinned {
    /// Its definition, with the stop time it runs to.
    pub preset: Preset,
    run: Run,
    timeline: Timeline,
    /// Its plot buffers.
    pub history: History,
    end: u64,
    ghost: Option<Run>,
}

impl Pinned {
    /// Run A from `preset`, simulated from its start to its stop time (without one, to
    /// `biped run`'s default duration, as the CLI runs it).
    pub fn new(mut preset: Preset) -> Result<Self, String> {
        preset
            .until
            .get_or_insert(biped_core::run::DEFAULT_DURATION_S);
        let run = Run::new(&preset).map_err(|e| e.to_string())?;
        let timeline = Timeline::new(&run);
        Ok(Self::from_parts(preset, run, timeline, History::new()))
    }

    /// Run A as far as it has been simulated: `run` is its newest state, `timeline` and
    /// `history` its past.
    pub fn from_parts(preset: Preset, run: Run, timeline: Timeline, history: History) -> Self {
        let cdt = run.walker().setup.control.control_dt;
        let end = preset
            .until
            .map_or(run.samples(), |u| libm::round(u / cdt) as u64);
        Self {
            preset,
            run,
            timeline,
            history,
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
                    self.history.push(&s, self.run.walker());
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

    /// The A/B table against run B's walker.
    pub fn table(&self, b: &Walker) -> Comparison {
        compare(&self.summary(), &b.summary())
    }

    /// Bytes A's keyframes and plots hold.
    pub fn bytes(&self) -> usize {
        self.timeline.memory_bytes() + self.history.bytes()
    }
}

/// Draws A's walker translucent into the scene (links and joints only).
pub fn draw_ghost(mesh: &mut Mesh, w: &Walker) {
    let p = &w.sim.data.pose;
    let m = &w.sim.model;
    let (foot_st, knee_st, hip) = (p.base, p.point(&m.knee_st), p.point(&m.hip));
    let (top, knee_sw, foot_sw) = (
        p.point(&m.torso_top),
        p.point(&m.knee_sw),
        p.point(&m.foot_sw),
    );
    mesh.polyline(&[foot_sw, knee_sw, hip], 7.0, GHOST);
    mesh.line(hip, top, 11.0, GHOST);
    mesh.polyline(&[foot_st, knee_st, hip], 7.0, GHOST);
    mesh.disc(hip, 6.0, GHOST);
}

fn cell(c: &Option<Cell>, unit: &str) -> String {
    match c {
        None => "—".into(),
        Some(Cell::Flag(b)) => if *b { "yes" } else { "no" }.into(),
        Some(Cell::Num(v)) if unit.is_empty() => format!("{v}"),
        Some(Cell::Num(v)) => format!("{v:.3}"),
    }
}

/// The A/B table, for the experiment panel.
pub fn table_ui(ui: &mut egui::Ui, c: &Comparison, a_done: bool) {
    egui::Grid::new("ab table")
        .num_columns(4)
        .striped(true)
        .spacing([10.0, 2.0])
        .show(ui, |ui| {
            ui.strong("");
            ui.strong("A");
            ui.strong("B");
            ui.strong("B − A");
            ui.end_row();
            for r in &c.rows {
                let unit = if r.unit.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", r.unit)
                };
                ui.label(format!("{}{unit}", r.label));
                ui.monospace(cell(&r.a, r.unit));
                ui.monospace(cell(&r.b, r.unit));
                let d = match r.diff {
                    Some(d) if r.unit.is_empty() => format!("{d:+}"),
                    Some(d) => format!("{d:+.3}"),
                    None => "".into(),
                };
                ui.monospace(d);
                ui.end_row();
            }
        });
    if !a_done {
        ui.label(RichText::new("A is still being simulated …").italics());
    }
}
