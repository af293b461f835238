//! The tuner: one window (a browser canvas or a desktop window) with the walker drawn by wgpu,
//! the phase plot, the live plots, the parameter panel and the transport controls.

pub mod download;
pub mod driver;
pub mod history;
pub mod panel;
pub mod plots;
pub mod url;

use crate::render::{self, geometry, Layer, Renderer};
use biped_core::preset::{builtin, builtin_names, fragment, link, parse_link, Notice, Preset};
use driver::{Driver, SPEED_RANGE};
use eframe::egui::{self, Color32, RichText};
use std::sync::Arc;
use web_time::Instant;

/// Colour behind the walker.
const SKY: Color32 = Color32::from_rgb(235, 242, 250);
/// Share of a frame the simulation may take (the rest is drawing and layout).
const SIM_SHARE: f64 = 0.4;
/// Least and most simulation time per frame, s.
const SIM_BUDGET_S: (f64, f64) = (0.006, 0.04);
/// How long a status message stays, s.
const TOAST_S: f64 = 6.0;
/// Length of a contact-force arrow per newton, m (0.3 m per kN).
const FORCE_SCALE_M_PER_N: f64 = 0.3 / 1000.0;

/// Frame-time statistics for the status line and `window.biped.state()`.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameStats {
    /// Mean time between frames, ms (exponential average).
    pub frame_ms: f64,
    /// Time spent in the app's own update (simulation, geometry, UI layout), ms.
    pub update_ms: f64,
    /// Frames drawn.
    pub frames: u64,
}

/// The application.
pub struct TunerApp {
    /// The walk.
    pub driver: Driver,
    /// Problems with the last link opened, shown until dismissed.
    pub notices: Vec<Notice>,
    /// Rendering backend ("webgpu", "webgl2", "vulkan", …).
    pub backend: String,
    /// The first frame has been drawn.
    pub ready: bool,
    /// Frame statistics.
    pub stats: FrameStats,
    /// Show the live plots.
    pub show_plots: bool,
    /// A message for the status line (copied link, saved file …) and when it was set.
    pub toast: Option<(String, f64)>,
    url: url::UrlSync,
    force_entry: bool,
    renderer: Option<Renderer>,
    last_frame: Option<Instant>,
    wall_dt: f64,
    camera_x: f64,
}

impl TunerApp {
    /// Creates the app from the page's fragment (or the paper preset).
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        let (renderer, backend) = match Renderer::install(cc) {
            Some((r, name)) => (Some(r), name),
            None => (None, "none".to_string()),
        };
        let frag = url::fragment().unwrap_or_default();
        let (preset, notices) = if frag.is_empty() {
            (builtin("paper").expect("built-in preset"), Vec::new())
        } else {
            let p = parse_link(&frag);
            (p.preset, p.notices)
        };
        Self::with(preset, notices, backend, renderer, &frag)
    }

    fn with(
        preset: Preset,
        mut notices: Vec<Notice>,
        backend: String,
        renderer: Option<Renderer>,
        frag: &str,
    ) -> Self {
        let driver = Driver::new(preset).unwrap_or_else(|e| {
            notices.push(Notice {
                key: String::new(),
                message: format!("the link's preset cannot start: {e}; opened paper instead"),
            });
            Driver::new(builtin("paper").expect("built-in preset")).expect("paper starts")
        });
        let mut url = url::UrlSync::new(frag);
        url.replace(&fragment(&driver.preset));
        let camera_x = driver
            .walker
            .sim
            .data
            .pose
            .point(&driver.walker.sim.model.hip)[0];
        Self {
            driver,
            notices,
            backend,
            ready: false,
            stats: FrameStats::default(),
            show_plots: true,
            toast: None,
            url,
            force_entry: false,
            renderer,
            last_frame: None,
            wall_dt: 0.0,
            camera_x,
        }
    }

    /// Opens a share link or fragment (from the JS API, or typed into the address bar): the valid
    /// part is applied and started, every rejected part becomes a notice, and a link that cannot
    /// start keeps the last good parameters. The previous preset stays in the browser history.
    pub fn open_link(&mut self, text: &str) {
        let parsed = parse_link(text);
        self.notices = parsed.notices;
        self.driver.load(parsed.preset);
        if let Some(e) = self.driver.error.take() {
            self.notices.push(Notice {
                key: String::new(),
                message: format!("the link's preset cannot start: {e}; kept the previous one"),
            });
        }
        self.url.replace(&fragment(&self.driver.preset));
    }

    /// Sets one parameter by key (the JS API); the error names the problem.
    pub fn set_param(&mut self, key: &str, value: &str) -> Result<(), String> {
        let p = biped_core::preset::param_or_err(key).map_err(|e| e.to_string())?;
        let v = p.parse(value).map_err(|e| e.to_string())?;
        self.driver.preset.set(p, v).map_err(|e| e.to_string())?;
        if p.live {
            self.driver.apply_live();
        } else {
            self.driver.pending_reset = true;
        }
        Ok(())
    }

    /// The share link of the current preset.
    pub fn link(&self) -> String {
        link(&url::base_url(), &self.driver.preset)
    }

    /// State for `window.biped.state()`, as JSON.
    pub fn state_json(&self) -> String {
        let w = &self.driver.walker;
        let (fell, reason) = match &w.status {
            biped_core::walk::Status::Fallen { reason, .. } => (true, Some(reason.clone())),
            biped_core::walk::Status::Walking => (false, None),
        };
        let last_msm = w.metrics.last_msm_speed();
        serde_json::json!({
            "time_s": w.time(),
            "steps": w.metrics.touchdowns,
            "fell": fell,
            "fall_reason": reason,
            "backend": self.backend,
            "trace_hash": format!("{:016x}", w.trace_hash()),
            "at_until": self.driver.at_until,
            "playing": self.driver.playing,
            "speed": self.driver.speed,
            "achieved_speed": self.driver.achieved,
            "lagging": self.driver.lagging,
            "edited": self.driver.edited,
            "msm_speed_last": last_msm,
            "preset": fragment(&self.driver.preset),
            "notices": self.notices.iter().map(|n| serde_json::json!({"key": n.key, "message": n.message})).collect::<Vec<_>>(),
            "frame_ms": self.stats.frame_ms,
            "update_ms": self.stats.update_ms,
            "frames": self.stats.frames,
            "ready": self.ready,
            "recorded_samples": self.driver.recording.len(),
        })
        .to_string()
    }

    fn toast(&mut self, ui: &egui::Ui, msg: impl Into<String>) {
        self.toast = Some((msg.into(), ui.input(|i| i.time)));
    }

    fn keyboard(&mut self, ui: &egui::Ui) {
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let (space, r, right) = ui.input(|i| {
            (
                i.key_pressed(egui::Key::Space),
                i.key_pressed(egui::Key::R),
                i.key_pressed(egui::Key::ArrowRight),
            )
        });
        if space {
            self.driver.playing = !self.driver.playing;
        }
        if r {
            self.driver.reset();
        }
        if right {
            self.driver.playing = false;
            self.driver.step_once();
        }
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.heading("Compliant biped");
            ui.separator();
            let current = self.driver.preset.base;
            egui::ComboBox::from_id_salt("preset")
                .selected_text(format!("preset: {current}"))
                .show_ui(ui, |ui| {
                    for name in builtin_names() {
                        let doc = biped_core::preset::BUILTINS
                            .iter()
                            .find(|b| b.name == name)
                            .map(|b| b.doc)
                            .unwrap_or("");
                        if ui
                            .selectable_label(current == name, name)
                            .on_hover_text(doc)
                            .clicked()
                        {
                            if let Some(p) = builtin(name) {
                                self.driver.load(p);
                                self.notices.clear();
                                self.force_entry = true;
                            }
                        }
                    }
                });
            ui.separator();
            let play = if self.driver.playing { "Pause" } else { "Play" };
            if ui.button(play).on_hover_text("Space").clicked() {
                self.driver.playing = !self.driver.playing;
            }
            if ui
                .button("Step")
                .on_hover_text("→ (one control sample)")
                .clicked()
            {
                self.driver.playing = false;
                self.driver.step_once();
            }
            if ui
                .button("Reset")
                .on_hover_text("R: restart with the current parameters")
                .clicked()
            {
                self.driver.reset();
            }
            if ui
                .button("Reset to preset")
                .on_hover_text("Discard every change and restart the built-in preset")
                .clicked()
            {
                if let Some(p) = builtin(self.driver.preset.base) {
                    self.driver.load(p);
                    self.force_entry = true;
                }
            }
            ui.separator();
            ui.label("speed");
            ui.add(
                egui::Slider::new(&mut self.driver.speed, SPEED_RANGE.0..=SPEED_RANGE.1)
                    .logarithmic(true)
                    .suffix("×")
                    .max_decimals(2),
            );
            ui.separator();
            if ui.button("Copy link").clicked() {
                let l = self.link();
                ui.ctx().copy_text(l.clone());
                self.toast(ui, format!("copied {l}"));
            }
            if ui.button("Download CSV").clicked() {
                let msg = download::save_csv(&self.driver);
                self.toast(ui, msg);
            }
            ui.checkbox(&mut self.show_plots, "plots");
        });
    }

    fn status_line(&mut self, ui: &mut egui::Ui) {
        let w = &self.driver.walker;
        let last_msm = w
            .metrics
            .last_msm_speed()
            .map(|v| format!("{v:.3} m/s"))
            .unwrap_or_else(|| "—".into());
        ui.horizontal_wrapped(|ui| {
            ui.monospace(format!("t = {:7.3} s", w.time()));
            ui.separator();
            ui.monospace(format!("steps {}", w.metrics.touchdowns));
            ui.separator();
            ui.monospace(format!("MSM speed (last step) {last_msm}"));
            ui.separator();
            let sp = if self.driver.playing {
                format!("{:.2}× real time", self.driver.achieved)
            } else {
                "paused".into()
            };
            ui.monospace(sp);
            if self.driver.lagging {
                ui.colored_label(
                    Color32::from_rgb(200, 120, 0),
                    format!(
                        "cannot keep up with {:.1}×: running slower",
                        self.driver.speed
                    ),
                );
            }
            ui.separator();
            ui.monospace(format!(
                "{:.1} ms/frame ({:.1} ms update) · {}",
                self.stats.frame_ms, self.stats.update_ms, self.backend
            ))
            .on_hover_text("Mean time between frames, and the part of it the app's own update takes (simulation, geometry, layout).");
            if self.driver.edited {
                ui.separator();
                ui.label(RichText::new("edited during the run").italics())
                    .on_hover_text("A gain changed while walking: the share link restarts from t = 0 with the current values.");
            }
            if self.driver.pending_reset {
                ui.separator();
                ui.colored_label(Color32::from_rgb(40, 110, 220), "terrain/body/initial changes apply on reset (R)");
            }
            if let Some((msg, _)) = &self.toast {
                ui.separator();
                ui.label(msg);
            }
        });
    }

    fn notices_box(&mut self, ui: &mut egui::Ui) {
        if self.notices.is_empty() && self.driver.error.is_none() {
            return;
        }
        egui::Frame::new()
            .fill(Color32::from_rgb(255, 243, 205))
            .inner_margin(6.0)
            .show(ui, |ui| {
                ui.strong("Parts of the link were not applied:");
                for n in &self.notices {
                    ui.label(format!("• {}", n.message));
                }
                if let Some(e) = &self.driver.error {
                    ui.label(format!("• {e}"));
                }
                if ui.button("Dismiss").clicked() {
                    self.notices.clear();
                    self.driver.error = None;
                }
            });
    }

    fn scene(&mut self, ui: &mut egui::Ui, rect: egui::Rect) {
        let w = &self.driver.walker;
        let sim = &w.sim;
        let pose = &sim.data.pose;
        let hip = pose.point(&sim.model.hip);
        // The camera follows the hip smoothly (time constant 0.15 s, whatever the frame rate).
        let dt = ui.input(|i| i.unstable_dt).clamp(0.0, 1.0) as f64;
        self.camera_x += (hip[0] - self.camera_x) * (1.0 - (-dt / 0.15).exp());
        if (hip[0] - self.camera_x).abs() > 2.0 {
            self.camera_x = hip[0];
        }
        let size = [rect.width(), rect.height()];
        let view_h = 1.6;
        let per_point = view_h / size[1].max(1.0) as f64;
        let center = [self.camera_x, 0.55];
        let mut mesh = geometry::Mesh::new(center, per_point);
        let d = &sim.data;
        let input = geometry::SceneInput {
            model: &sim.model,
            terrain: &sim.terrain,
            pose,
            forces: [d.contact_st.force, d.contact_sw.force],
            normals: [d.contact_st.normal, d.contact_sw.normal],
            normal_forces: [d.contact_st.normal_force, d.contact_sw.normal_force],
            slipping: [d.contact_st.slipping, d.contact_sw.slipping],
            mu: sim.contact.mu,
            plan: Some((w.ctrl.plan(), w.ctrl.params.y_des)),
            force_scale: FORCE_SCALE_M_PER_N,
        };
        let half_width = 0.5 * size[0] as f64 * per_point;
        geometry::scene(&mut mesh, &input, half_width);
        let uniforms = mesh.uniforms(size);
        // The sky is the central panel's own fill (software renderers pay per filled pixel).
        if let Some(r) = &self.renderer {
            r.paint(
                ui,
                rect,
                render::Callback {
                    layer: Layer::SCENE,
                    uniforms,
                    vertices: Arc::new(mesh.vertices),
                },
            );
        }
        let painter = ui.painter_at(rect);
        painter.text(
            rect.left_top() + egui::vec2(8.0, 6.0),
            egui::Align2::LEFT_TOP,
            format!(
                "support leg blue · swing leg orange · contact force {} m per kN (green sticking, red slipping) with its friction cone · dashed: swing path of eqs. 14–15",
                FORCE_SCALE_M_PER_N * 1000.0
            ),
            egui::FontId::proportional(12.0),
            Color32::from_gray(70),
        );
        let at_until = self.driver.at_until.then(|| (w.time(), w.trace_hash()));
        if let biped_core::walk::Status::Fallen { time, reason } = self.driver.walker.status.clone()
        {
            let banner = egui::Rect::from_center_size(
                rect.center_top() + egui::vec2(0.0, 60.0),
                egui::vec2(rect.width().min(560.0), 76.0),
            );
            ui.scope_builder(egui::UiBuilder::new().max_rect(banner), |ui| {
                egui::Frame::new()
                    .fill(Color32::from_rgb(255, 225, 225))
                    .stroke(egui::Stroke::new(1.0, Color32::from_rgb(200, 40, 40)))
                    .inner_margin(8.0)
                    .show(ui, |ui| {
                        ui.label(
                            RichText::new(format!("Fell at t = {time:.3} s: {reason}")).strong(),
                        );
                        if ui.button("Reset").clicked() {
                            self.driver.reset();
                        }
                    });
            });
        }
        if let Some((t, hash)) = at_until {
            painter.text(
                rect.center_bottom() - egui::vec2(0.0, 14.0),
                egui::Align2::CENTER_BOTTOM,
                format!("stopped at t = {t:.3} s (the link's stop time) · trace hash {hash:016x}"),
                egui::FontId::monospace(14.0),
                Color32::from_rgb(30, 30, 30),
            );
        }
    }

    fn phase_plot(&mut self, ui: &mut egui::Ui, rect: egui::Rect) {
        let trail = self.driver.history.trail.points();
        let mut x_lo: f64 = -0.3;
        let mut x_hi: f64 = 0.3;
        let mut v_lo: f64 = -0.2;
        let mut v_hi: f64 = 1.5;
        for p in trail {
            x_lo = x_lo.min(p[0]);
            x_hi = x_hi.max(p[0]);
            v_lo = v_lo.min(p[1]);
            v_hi = v_hi.max(p[1]);
        }
        let bounds = [x_lo, x_hi, v_lo, v_hi];
        let plot = rect.shrink2(egui::vec2(36.0, 22.0));
        let size = [plot.width(), plot.height()];
        let mut mesh = geometry::Mesh::new([0.5 * size[0] as f64, 0.5 * size[1] as f64], 1.0);
        geometry::phase(
            &mut mesh,
            trail,
            bounds,
            size,
            Color32::from_rgb(40, 90, 200),
        );
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, Color32::WHITE);
        painter.rect_stroke(
            plot,
            0.0,
            egui::Stroke::new(1.0, Color32::from_gray(160)),
            egui::StrokeKind::Inside,
        );
        if let Some(r) = &self.renderer {
            r.paint(
                ui,
                plot,
                render::Callback {
                    layer: Layer::PHASE,
                    uniforms: mesh.uniforms(size),
                    vertices: Arc::new(mesh.vertices),
                },
            );
        }
        let font = egui::FontId::proportional(11.0);
        let grey = Color32::from_gray(60);
        painter.text(
            rect.center_top() + egui::vec2(0.0, 3.0),
            egui::Align2::CENTER_TOP,
            "phase plane of the hip (Fig. 5), last 3 s",
            egui::FontId::proportional(12.0),
            grey,
        );
        let label = |pos: egui::Pos2, align: egui::Align2, text: String| {
            painter.text(pos, align, text, font.clone(), grey);
        };
        label(
            plot.left_bottom() + egui::vec2(0.0, 3.0),
            egui::Align2::LEFT_TOP,
            format!("{x_lo:.2}"),
        );
        label(
            plot.right_bottom() + egui::vec2(0.0, 3.0),
            egui::Align2::RIGHT_TOP,
            format!("{x_hi:.2}"),
        );
        label(
            plot.center_bottom() + egui::vec2(0.0, 3.0),
            egui::Align2::CENTER_TOP,
            "x_hip (m)".into(),
        );
        label(
            plot.left_top() - egui::vec2(3.0, 0.0),
            egui::Align2::RIGHT_TOP,
            format!("{v_hi:.1}"),
        );
        label(
            plot.left_bottom() - egui::vec2(3.0, 0.0),
            egui::Align2::RIGHT_BOTTOM,
            format!("{v_lo:.1}"),
        );
        label(
            plot.left_center() - egui::vec2(3.0, 0.0),
            egui::Align2::RIGHT_CENTER,
            "v_hip\n(m/s)".into(),
        );
    }
}

impl TunerApp {
    /// Someone else changed the fragment (back/forward, an edited or pasted URL): open it.
    fn follow_url(&mut self) {
        if let Some(frag) = self.url.navigated() {
            self.open_link(&frag);
        }
    }

    /// Advances the walk by the wall time since the last frame, within a bounded share of the
    /// frame: 6 ms at 60 Hz, up to 40 % of a slower frame (software rendering), never more than
    /// 40 ms, so the page always stays responsive.
    fn simulate(&mut self) {
        let wall_dt = self
            .last_frame
            .map(|t| t.elapsed().as_secs_f64())
            .unwrap_or(0.0);
        self.last_frame = Some(Instant::now());
        self.wall_dt = wall_dt;
        let budget =
            (SIM_SHARE * self.stats.frame_ms / 1000.0).clamp(SIM_BUDGET_S.0, SIM_BUDGET_S.1);
        self.driver.advance_frame(wall_dt, budget);
    }

    /// The panels: top bar and status, parameters on the left, plots at the bottom, the scene
    /// and the phase plot in the middle. Panels are not filled: the clear colour is the panel
    /// colour (see `clear_color`), which saves a whole-window fill per frame, a large share of a
    /// frame in software rendering.
    fn layout(&mut self, ui: &mut egui::Ui) -> panel::Changes {
        let panel = egui::Frame::side_top_panel(ui.style()).fill(Color32::TRANSPARENT);
        egui::Panel::top("top").frame(panel).show(ui, |ui| {
            self.top_bar(ui);
            self.status_line(ui);
        });
        let mut changes = panel::Changes::default();
        egui::Panel::left("params")
            .frame(panel)
            .resizable(true)
            .default_size(340.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.notices_box(ui);
                    changes = panel::show(ui, &mut self.driver.preset);
                });
            });
        if self.show_plots {
            egui::Panel::bottom("plots")
                .frame(panel)
                .resizable(true)
                .default_size(420.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        let lim = plots::Limits {
                            f_clip: self.driver.walker.ctrl.params.height.f_clip,
                            torque_limit: self.driver.walker.sim.params.torque_limit,
                        };
                        plots::show(ui, &self.driver.history, &lim, 110.0);
                    });
                });
        }
        egui::CentralPanel::default()
            .frame(egui::Frame::central_panel(ui.style()).fill(SKY))
            .show(ui, |ui| {
                let full = ui.available_rect_before_wrap();
                let phase_w = (full.width() * 0.32).clamp(180.0, 380.0).min(full.height());
                let scene_rect = egui::Rect::from_min_max(
                    full.min,
                    egui::pos2(full.max.x - phase_w - 6.0, full.max.y),
                );
                let phase_rect = egui::Rect::from_min_size(
                    egui::pos2(full.max.x - phase_w, full.min.y),
                    egui::vec2(phase_w, phase_w.min(full.height())),
                );
                self.scene(ui, scene_rect);
                self.phase_plot(ui, phase_rect);
                ui.allocate_rect(full, egui::Sense::hover());
            });
        changes
    }

    /// Applies the panel's edits to the running walk, and says why one was refused.
    fn apply_changes(&mut self, ui: &egui::Ui, changes: &panel::Changes) {
        if changes.live {
            self.driver.apply_live();
        }
        if changes.on_reset {
            self.driver.pending_reset = true;
        }
        if let Some(why) = &changes.refused {
            self.toast(ui, format!("not applied: {why}"));
        }
    }

    /// Frame statistics: exponential averages of the frame interval and of the update's cost.
    fn update_stats(&mut self, update_ms: f64) {
        self.stats.frames += 1;
        let k = if self.stats.frames < 10 { 0.5 } else { 0.05 };
        self.stats.update_ms += k * (update_ms - self.stats.update_ms);
        if self.wall_dt > 0.0 {
            self.stats.frame_ms += k * (self.wall_dt * 1000.0 - self.stats.frame_ms);
        }
        self.ready = true;
    }
}

impl eframe::App for TunerApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let t0 = Instant::now();
        let _ = &frame; // only the native statistics read it
        let now_s = ui.input(|i| i.time);
        if self
            .toast
            .as_ref()
            .is_some_and(|(_, t)| now_s - t > TOAST_S)
        {
            self.toast = None;
        }
        self.follow_url();
        self.keyboard(ui);
        self.simulate();
        let changes = self.layout(ui);
        self.apply_changes(ui, &changes);
        let frag = fragment(&self.driver.preset);
        self.url.publish(
            &frag,
            now_s,
            std::mem::take(&mut self.force_entry),
            changes.dragging,
        );
        self.update_stats(t0.elapsed().as_secs_f64() * 1000.0);
        #[cfg(not(target_arch = "wasm32"))]
        if std::env::var_os("BIPED_STATS").is_some() && self.stats.frames % 20 == 0 {
            eprintln!(
                "frame {} frame_ms {:.1} update_ms {:.1} achieved {:.2} cpu {:?}",
                self.stats.frames,
                self.stats.frame_ms,
                self.stats.update_ms,
                self.driver.achieved,
                frame.info().cpu_usage
            );
        }
        if self.driver.playing {
            ui.ctx().request_repaint();
        }
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    #[cfg(target_arch = "wasm32")]
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(&mut *self)
    }
}
