//! The push test: `biped push-recovery` for the preset being tuned, its searches (one per phase
//! and direction) run in the robustness view's Web Workers in the browser and on background
//! threads on the desktop, drawn as bars (forward up, backward down) as they come in. Clicking a
//! bar opens the run of the largest push survived there.

use super::jobs::{Request, KIND_PUSH};
use biped_core::analysis::push::{Direction, PushOptions, Search};
use biped_core::preset::{fragment, Preset};
use eframe::egui::{self, Color32, RichText};
use egui_plot::{Bar, BarChart, Legend, Plot};

/// The push test's state.
pub struct PushTest {
    /// The window is shown.
    pub open: bool,
    /// The settings of the next test (phases, push duration; the rest as the CLI's defaults).
    pub opts: PushOptions,
    generation: u64,
    job: Option<Job>,
    request: Option<Request>,
    /// Problems: a refused preset, failed workers.
    pub notices: Vec<String>,
    /// A run the user asked to open (the app opens its link).
    pub open_request: Option<String>,
    /// The chart's rectangle on the screen, last frame.
    drawn: Option<egui::Rect>,
    #[cfg(not(target_arch = "wasm32"))]
    native: Option<super::jobs::native::Pool>,
    /// Run the searches on the desktop's threads (off in unit tests, which feed rows by hand;
    /// the browser's workers ignore it).
    pub threads: bool,
}

struct Job {
    generation: u64,
    link: String,
    mass_kg: f64,
    opts: PushOptions,
    results: Vec<Option<Search>>,
    started_s: f64,
    finished_s: Option<f64>,
}

impl Default for PushTest {
    fn default() -> Self {
        Self {
            open: false,
            opts: PushOptions::default(),
            generation: 0,
            job: None,
            request: None,
            notices: Vec::new(),
            open_request: None,
            drawn: None,
            #[cfg(not(target_arch = "wasm32"))]
            native: None,
            threads: true,
        }
    }
}

impl PushTest {
    /// Starts a test of `preset` (its stop time dropped) with `opts`; "" or why not.
    pub fn start(&mut self, preset: &Preset, opts: PushOptions, now: f64) -> Result<(), String> {
        opts.validate().map_err(|e| format!("push test: {e}"))?;
        let mut p = preset.clone();
        p.until = None;
        p.validate().map_err(|e| format!("push test: {e}"))?;
        self.stop();
        self.notices.clear();
        let link = fragment(&p);
        let spec = serde_json::json!({ "link": link, "options": opts }).to_string();
        let runs = 2 * opts.phases;
        self.request = Some(Request {
            kind: KIND_PUSH,
            generation: self.generation,
            spec: Some(spec.clone()),
            runs,
        });
        #[cfg(not(target_arch = "wasm32"))]
        if self.threads {
            self.native = Some(super::jobs::native::Pool::start(
                KIND_PUSH,
                spec,
                super::jobs::native::threads(),
            ));
        }
        self.job = Some(Job {
            generation: self.generation,
            link,
            mass_kg: p.body.total_mass(),
            opts: opts.clone(),
            results: vec![None; runs],
            started_s: now,
            finished_s: None,
        });
        self.opts = opts;
        self.open = true;
        Ok(())
    }

    /// Drops the running test's work.
    pub fn stop(&mut self) {
        self.generation += 1;
        self.request = Some(Request {
            kind: KIND_PUSH,
            generation: self.generation,
            spec: None,
            runs: 0,
        });
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.native = None;
        }
        if let Some(j) = &mut self.job {
            if j.finished_s.is_none() {
                j.generation = 0;
            }
        }
    }

    /// The pool's next instruction for push jobs, once.
    pub fn take_request(&mut self) -> Option<Request> {
        self.request.take()
    }

    /// The link of the largest push survived at phase `phase` in one direction, once it is in.
    pub fn survived_link(&self, phase: usize, backward: bool) -> Option<String> {
        let j = self.job.as_ref()?;
        let r = j.results.get(2 * phase + usize::from(backward))?;
        r.as_ref().map(|s| s.link_survived.clone())
    }

    /// Whether searches are still running.
    pub fn running(&self) -> bool {
        self.job
            .as_ref()
            .is_some_and(|j| j.finished_s.is_none() && j.generation == self.generation)
    }

    /// A search's row for test `generation` (rows of other tests are dropped).
    pub fn add_row(&mut self, generation: u64, line: &str, now: f64) {
        let Some(job) = self.job.as_mut().filter(|j| j.generation == generation) else {
            return;
        };
        let s: Search = match serde_json::from_str(line) {
            Ok(s) => s,
            Err(e) => {
                self.notices
                    .push(format!("push test: a worker sent an unreadable row: {e}"));
                return;
            }
        };
        let i = 2 * s.phase_index + usize::from(s.direction == Direction::Backward);
        if i < job.results.len() && job.results[i].is_none() {
            job.results[i] = Some(s);
        }
        if job.results.iter().all(Option::is_some) {
            job.finished_s = Some(now);
        }
    }

    /// A search of test `generation` could not run (a walk that falls before the step pushed,
    /// a walk that misses the criterion even without a push): a notice, and the test stops.
    pub fn failed(&mut self, generation: u64, message: &str) {
        if self
            .job
            .as_ref()
            .is_some_and(|j| j.generation == generation)
        {
            let m = message.trim_start_matches("push test: ");
            self.notices.push(format!("push test: {m}"));
            self.stop();
        }
    }

    /// Once a frame: rows from the desktop's threads.
    pub fn tick(&mut self, now: f64) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let mut got = Vec::new();
            if let Some(pool) = &self.native {
                while let Ok(r) = pool.rx.try_recv() {
                    got.push(r);
                }
            }
            let g = self.generation;
            for (_, r) in got {
                match r {
                    Ok(line) => self.add_row(g, &line, now),
                    Err(e) => self.failed(g, &e),
                }
            }
        }
        let _ = now;
    }

    /// The test as JSON: `done`, `total`, `running`, `link`, `mass_kg`, `options`, `phases` (as
    /// `biped push-recovery` writes them, for the phases whose two searches are in), `notices`,
    /// `rect` of the chart on the page.
    pub fn state_json(&self) -> String {
        let Some(j) = &self.job else {
            return serde_json::json!({ "done": 0, "total": 0, "running": false, "notices": self.notices })
                .to_string();
        };
        let phases: Vec<serde_json::Value> = j
            .results
            .chunks(2)
            .filter_map(|c| match c {
                [Some(f), Some(b)] => Some(serde_json::json!({
                    "phase": f.phase,
                    "time_s": f.time_s,
                    "max_forward_ns": f.max_ns,
                    "max_backward_ns": b.max_ns,
                    "steps_to_recover": f.steps_to_recover.max(b.steps_to_recover),
                    "steps_to_recover_forward": f.steps_to_recover,
                    "steps_to_recover_backward": b.steps_to_recover,
                    "link_forward": f.link_survived,
                    "link_backward": b.link_survived,
                })),
                _ => None,
            })
            .collect();
        let rect = self
            .drawn
            .map(|r| serde_json::json!([r.min.x, r.min.y, r.max.x, r.max.y]));
        serde_json::json!({
            "done": j.results.iter().filter(|r| r.is_some()).count(),
            "total": j.results.len(),
            "running": self.running(),
            "link": j.link,
            "mass_kg": j.mass_kg,
            "options": j.opts,
            "phases": phases,
            "notices": self.notices,
            "rect": rect,
        })
        .to_string()
    }

    /// The window: settings, the start button, progress and the chart.
    pub fn window(&mut self, ctx: &egui::Context, preset: &Preset, now: f64) {
        if !self.open {
            self.drawn = None;
            return;
        }
        let mut open = self.open;
        let mut start = false;
        egui::Window::new("Push test")
            .open(&mut open)
            .default_width(560.0)
            .default_pos(egui::pos2(380.0, 120.0))
            .show(ctx, |ui| {
                ui.label(
                    "The largest forward and backward push at the torso's centre of mass the walker \
                     survives at each phase of a settled step (biped push-recovery): no fall for \
                     10 s after it and the MSM speed back within ±0.05 m/s.",
                );
                ui.horizontal(|ui| {
                    ui.label("phases");
                    ui.add(egui::DragValue::new(&mut self.opts.phases).range(1..=32));
                    ui.label("push duration");
                    ui.add(
                        egui::DragValue::new(&mut self.opts.duration_s)
                            .range(0.001..=1.0)
                            .speed(0.005)
                            .suffix(" s"),
                    );
                    if ui
                        .button(if self.running() { "Restart" } else { "Run push test" })
                        .on_hover_text("Runs in the background; the walker keeps walking")
                        .clicked()
                    {
                        start = true;
                    }
                    if self.running() && ui.button("Stop").clicked() {
                        self.stop();
                    }
                });
                for n in &self.notices {
                    ui.label(RichText::new(n).color(Color32::from_rgb(200, 60, 40)));
                }
                let Some(j) = &self.job else {
                    self.drawn = None;
                    return;
                };
                let done = j.results.iter().filter(|r| r.is_some()).count();
                let took = j.finished_s.unwrap_or(now) - j.started_s;
                ui.label(format!(
                    "{done} of {} searches · {took:.1} s · walker {:.1} kg (1 N·s = {:.3} m/s)",
                    j.results.len(),
                    j.mass_kg,
                    1.0 / j.mass_kg
                ));
                let n = j.opts.phases;
                let bar = |i: usize, s: &Search, sign: f64| {
                    Bar::new(i as f64, sign * s.max_ns)
                        .width(0.6)
                        .name(format!(
                            "phase {:.3} ({} s): {} N·s {}, {} steps to recover",
                            s.phase,
                            s.time_s,
                            s.max_ns,
                            if sign > 0.0 { "forward" } else { "backward" },
                            s.steps_to_recover
                        ))
                };
                let fwd: Vec<Bar> = (0..n)
                    .filter_map(|i| j.results[2 * i].as_ref().map(|s| bar(i, s, 1.0)))
                    .collect();
                let bwd: Vec<Bar> = (0..n)
                    .filter_map(|i| j.results[2 * i + 1].as_ref().map(|s| bar(i, s, -1.0)))
                    .collect();
                let resp = Plot::new("push test chart")
                    .height(260.0)
                    .legend(Legend::default().position(egui_plot::Corner::LeftTop))
                    .x_axis_label("phase of the step (0 = touchdown)")
                    .y_axis_label("impulse (N·s)")
                    .include_x(-0.6)
                    .include_x(n as f64 - 0.4)
                    .include_y(0.0)
                    .allow_scroll(false)
                    .x_axis_formatter(move |m, _| {
                        let i = m.value.round();
                        if (m.value - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < n {
                            format!("{:.3}", i / n as f64)
                        } else {
                            String::new()
                        }
                    })
                    .show(ui, |p| {
                        p.bar_chart(
                            BarChart::new("forward", fwd).color(Color32::from_rgb(31, 119, 180)),
                        );
                        p.bar_chart(
                            BarChart::new("backward", bwd).color(Color32::from_rgb(230, 120, 20)),
                        );
                        p.pointer_coordinate()
                    });
                self.drawn = Some(resp.response.rect);
                if resp.response.clicked() {
                    if let Some(c) = resp.inner {
                        let i = c.x.round();
                        if i >= 0.0 && (i as usize) < n {
                            let k = 2 * i as usize + usize::from(c.y < 0.0);
                            if let Some(s) = &j.results[k] {
                                self.open_request = Some(s.link_survived.clone());
                            }
                        }
                    }
                }
                ui.label(
                    RichText::new("click a bar to open the run of the largest push survived there")
                        .small(),
                );
            });
        self.open = open;
        if start {
            let opts = self.opts.clone();
            if let Err(e) = self.start(preset, opts, now) {
                self.notices.push(e);
            }
        }
        if !self.open && self.running() {
            self.stop();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::preset::builtin;

    #[test]
    fn rows_fill_the_phases_and_old_tests_are_dropped() {
        let mut t = PushTest {
            threads: false,
            ..PushTest::default()
        };
        let opts = PushOptions {
            phases: 1,
            ..PushOptions::default()
        };
        t.start(&builtin("flat").unwrap(), opts, 0.0).unwrap();
        let req = t.take_request().unwrap();
        assert_eq!(req.kind, KIND_PUSH);
        assert_eq!(req.runs, 2);
        let g = req.generation;
        let row = |dir: &str, max: f64| {
            format!(
                "{{\"phase_index\":0,\"phase\":0.0,\"time_s\":4.0,\"direction\":\"{dir}\",\"max_ns\":{max},\"failed_ns\":null,\"steps_to_recover\":2,\"link_survived\":\"v=1\",\"failed_why\":null,\"link_failed\":null,\"reference_msm_mps\":0.7,\"trials\":9}}"
            )
        };
        t.add_row(g + 7, &row("forward", 30.0), 1.0);
        assert!(t.running());
        t.add_row(g, &row("forward", 30.0), 1.0);
        t.add_row(g, &row("backward", 20.0), 2.0);
        assert!(!t.running());
        let v: serde_json::Value = serde_json::from_str(&t.state_json()).unwrap();
        assert_eq!(v["phases"][0]["max_backward_ns"], 20.0);
        assert_eq!(v["done"], 2);
        t.add_row(g, "garbage", 3.0);
        assert_eq!(t.notices.len(), 1);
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
    }
}
