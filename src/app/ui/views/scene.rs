//! The scene: a legend strip (wrapped to the scene's width, never over the walker), the walker
//! on its terrain drawn by our renderer, the fall banner over the ground (not over the falling
//! walker), the stop-time line, and the phase plane of the hip's horizontal motion (Fig. 5):
//! right of the scene in a wide window, an inset in its corner in a narrow one.

use super::super::Screen;
use super::{compare, perturbation as perturb, return_map};
use crate::app::tuner::Tuner;
use crate::app::ui::theme;
use crate::render::{self, geometry, Layer};
use eframe::egui::{self, Color32, FontId, Pos2, Rect, RichText};
use std::sync::Arc;

/// Length of a contact-force arrow per newton, m (0.3 m per kN).
pub const FORCE_SCALE_M_PER_N: f64 = 0.3 / 1000.0;
/// Height of the world the scene shows, m.
const VIEW_H_M: f64 = 1.8;
/// World height at the middle of the scene, m (ground a third from the bottom).
const VIEW_MID_M: f64 = 0.62;

/// Smallest side of the phase plane and the return map stacked above each other, points (lower
/// areas put them side by side).
const MIN_SIDE: f32 = 150.0;

/// Where the scene's named elements are on screen this frame (for the help overlay).
#[derive(Clone, Debug, Default)]
pub struct ScenePoints {
    /// Element name and its position, points.
    pub points: Vec<(&'static str, Pos2)>,
}

impl Screen {
    /// The central area: legend, scene, the phase plane and the live return map. In a wide
    /// window the phase plane is at the top right with the return map under it (beside it, to
    /// its left, when the area is too low for two); in a narrow one both are insets in the
    /// scene's corner, the return map only where there is room for it.
    pub fn scene_area_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner, full: Rect, narrow: bool) {
        let (scene_col, phase, map) = if narrow {
            (full, None, None)
        } else {
            let phase_w = (full.width() * 0.3).clamp(170.0, 360.0).min(full.height());
            let stacked = full.height() >= 2.0 * MIN_SIDE + 6.0;
            let side = if stacked {
                phase_w.min((full.height() - 6.0) * 0.5)
            } else {
                phase_w.min(full.height())
            };
            let right = if stacked {
                phase_w
            } else {
                2.0 * phase_w + 6.0
            };
            let scene =
                Rect::from_min_max(full.min, Pos2::new(full.max.x - right - 6.0, full.max.y));
            let phase = Rect::from_min_size(
                Pos2::new(full.max.x - phase_w, full.min.y),
                egui::vec2(phase_w, side),
            );
            let map = if stacked {
                Rect::from_min_size(
                    Pos2::new(phase.min.x, phase.max.y + 6.0),
                    egui::vec2(phase_w, side),
                )
            } else {
                Rect::from_min_size(
                    Pos2::new(full.max.x - 2.0 * phase_w - 6.0, full.min.y),
                    egui::vec2(phase_w, side),
                )
            };
            (scene, Some(phase), Some(map))
        };
        let legend_h = self.scene_legend_ui(ui, scene_col);
        let scene = Rect::from_min_max(
            Pos2::new(scene_col.min.x, scene_col.min.y + legend_h),
            scene_col.max,
        );
        self.report.region(
            "legend",
            Rect::from_min_size(scene_col.min, egui::vec2(scene_col.width(), legend_h)),
        );
        self.report.region("scene", scene);
        self.scene_ui(ui, t, scene);
        let phase = phase.unwrap_or_else(|| {
            let s = (scene.width() * 0.4).min(scene.height() * 0.5).max(90.0);
            Rect::from_min_size(Pos2::new(scene.max.x - s, scene.min.y), egui::vec2(s, s))
        });
        self.report.region("phase", phase);
        self.phase_plot_ui(ui, t, phase);
        let map = map.or_else(|| {
            let s = phase.width();
            (scene.height() >= 2.0 * s + 6.0).then(|| {
                Rect::from_min_size(Pos2::new(phase.min.x, phase.max.y + 6.0), egui::vec2(s, s))
            })
        });
        if let Some(map) = map {
            self.report.region("return map", map);
            let steps = &t.driver.walker().metrics.steps;
            return_map::return_map_ui(ui, &mut t.return_map, map, steps);
        }
    }

    /// The legend strip over the scene, one line: as many entries as fit, the rest on hover.
    /// Returns its height.
    fn scene_legend_ui(&mut self, ui: &mut egui::Ui, col: Rect) -> f32 {
        let sp = &theme::of(ui.ctx()).scene;
        let items: [(Color32, &str, bool); 7] = [
            (sp.support, "support leg", false),
            (sp.swing, "swing leg", false),
            (sp.torso, "torso (dot: COM)", false),
            (sp.force, "contact force (sticking)", false),
            (sp.slip, "slipping", false),
            (sp.cone, "friction cone", false),
            (sp.path, "swing path, eqs. 14–15", true),
        ];
        let scale = format!(
            "arrows {} m per kN · ticks every 0.5 m",
            FORCE_SCALE_M_PER_N * 1000.0
        );
        let full_text = items
            .iter()
            .map(|(_, t, _)| *t)
            .chain([scale.as_str()])
            .collect::<Vec<_>>()
            .join(" · ");
        let h = 16.0;
        let strip = Rect::from_min_size(
            col.min + egui::vec2(4.0, 2.0),
            egui::vec2(col.width() - 8.0, h),
        );
        let painter = ui.painter_at(strip);
        let font = FontId::proportional(11.5);
        let ink = ui.visuals().text_color();
        let more_w = 46.0;
        let mut x = strip.left();
        let y = strip.center().y;
        let mut all = true;
        let entries = items
            .iter()
            .map(|(c, t, d)| (Some((*c, *d)), t.to_string()))
            .chain([(None, scale.clone())]);
        for (swatch, text) in entries {
            let g = painter.layout_no_wrap(
                text,
                font.clone(),
                if swatch.is_some() {
                    ink
                } else {
                    ui.visuals().weak_text_color()
                },
            );
            let w = g.size().x + if swatch.is_some() { 18.0 } else { 0.0 } + 10.0;
            if x + w > strip.right() - more_w {
                all = false;
                break;
            }
            if let Some((color, dashed)) = swatch {
                let stroke = egui::Stroke::new(3.0, color);
                if dashed {
                    painter.line_segment([Pos2::new(x, y), Pos2::new(x + 5.0, y)], stroke);
                    painter.line_segment([Pos2::new(x + 8.0, y), Pos2::new(x + 14.0, y)], stroke);
                } else {
                    painter.line_segment([Pos2::new(x, y), Pos2::new(x + 14.0, y)], stroke);
                }
                x += 18.0;
            }
            let gw = g.size().x;
            painter.galley(Pos2::new(x, y - 0.5 * g.size().y), g, ink);
            x += gw + 10.0;
        }
        let r = ui.interact(
            strip,
            ui.scope_id().with("scene legend"),
            egui::Sense::hover(),
        );
        if !all {
            painter.text(
                Pos2::new(x, y),
                egui::Align2::LEFT_CENTER,
                "… more",
                font,
                ui.visuals().hyperlink_color,
            );
        }
        r.on_hover_text(format!(
            "Scene: {full_text}. Help (H) names the parts where they are."
        ));
        h + 4.0
    }

    /// The walker, its terrain, forces and swing path.
    fn scene_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner, rect: Rect) {
        let view_t = t.driver.walker().time();
        if let Some(p) = t.driver.pinned_mut() {
            p.follow(view_t);
        }
        for p in t.library.shown_mut() {
            p.follow(view_t);
        }
        let pal = theme::of(ui.ctx());
        let w = t.driver.walker();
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
        let per_point = VIEW_H_M / size[1].max(1.0) as f64;
        let center = [self.camera_x, VIEW_MID_M];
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
            palette: &pal.scene,
        };
        let half_width = 0.5 * size[0] as f64 * per_point;
        geometry::scene(&mut mesh, &input, half_width);
        if let Some(g) = t.driver.pinned().and_then(|p| p.ghost()) {
            compare::draw_ghost(&mut mesh, g, pal.ghost_walker);
        }
        for (n, (_, p)) in t.library.shown().enumerate() {
            if let Some(g) = p.ghost() {
                let c = pal.library[n % pal.library.len()];
                compare::draw_ghost(&mut mesh, g, c.gamma_multiply(0.45));
            }
        }
        perturb::draw(&mut mesh, &t.driver, pal);
        // Where the named elements are, for the help overlay.
        let to_screen = |p: [f64; 2]| {
            Pos2::new(
                rect.center().x + ((p[0] - center[0]) / per_point) as f32,
                rect.center().y - ((p[1] - center[1]) / per_point) as f32,
            )
        };
        let m = &sim.model;
        let mid = |a: [f64; 2], b: [f64; 2]| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        let knee_st = pose.point(&m.knee_st);
        let knee_sw = pose.point(&m.knee_sw);
        let top = pose.point(&m.torso_top);
        let foot_st = pose.base;
        let ground_x = (self.camera_x / 0.5).round() * 0.5 + 0.5;
        let ground = [ground_x, sim.terrain.height(ground_x)];
        self.scene_points.points = vec![
            ("torso", to_screen(mid(hip, top))),
            ("support leg", to_screen(mid(foot_st, knee_st))),
            ("swing leg", to_screen(mid(hip, knee_sw))),
            ("hip", to_screen(hip)),
            (
                "contact force and friction cone",
                to_screen([foot_st[0], foot_st[1] + 0.1]),
            ),
            (
                "ground: eq. 25 terrain, ticks every 0.5 m",
                to_screen(ground),
            ),
        ];
        if let Some(r) = &self.renderer {
            r.paint(
                ui,
                rect,
                render::Callback {
                    layer: Layer::SCENE,
                    uniforms: mesh.uniforms(size),
                    vertices: Arc::new(mesh.vertices),
                },
            );
        }
        let map = perturb::ScreenMap {
            rect,
            center,
            per_point,
        };
        self.scene_map = Some(map);
        perturb::interact_ui(ui, &map, &mut t.driver);
        perturb::label(&ui.painter_at(rect), &map, &t.driver);
        self.banners_ui(ui, t, rect);
    }

    /// The fall and stop-time banners at the bottom of the scene, over the ground and under the
    /// walker. They sit in the foreground, above every floating window (the map, the push test),
    /// and wrap within the scene's width, so neither is ever covered or cut.
    fn banners_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner, rect: Rect) {
        let pal = theme::of(ui.ctx());
        let head = t.driver.head().walker();
        let stop = (t.driver.at_until() && !t.driver.scrubbed()).then(|| {
            format!(
                "stopped at t = {:.3} s (the link's stop time) · trace hash {:016x}",
                head.time(),
                head.trace_hash()
            )
        });
        let fall = match &t.driver.walker().status {
            biped_core::walk::Status::Fallen { time, reason } => {
                Some(format!("Fell at t = {time:.3} s: {reason}"))
            }
            biped_core::walk::Status::Walking => None,
        };
        let width = (rect.width() - 16.0).clamp(60.0, 560.0);
        let mut bottom = rect.bottom() - 6.0;
        for (name, text, is_fall) in [("stop banner", stop, false), ("fall banner", fall, true)] {
            let Some(text) = text else { continue };
            let area = egui::Area::new(egui::Id::unique(("banner", name)))
                .order(egui::Order::Foreground)
                .pivot(egui::Align2::CENTER_BOTTOM)
                .fixed_pos(egui::pos2(rect.center().x, bottom))
                .show(ui.ctx(), |ui| {
                    ui.set_max_width(width);
                    egui::Frame::new()
                        .fill(if is_fall { pal.banner_fill } else { pal.window })
                        .stroke(egui::Stroke::new(
                            1.0,
                            if is_fall {
                                pal.banner_stroke
                            } else {
                                pal.outline
                            },
                        ))
                        .inner_margin(6.0)
                        .show(ui, |ui| {
                            ui.horizontal_wrapped(|ui| {
                                let label = RichText::new(&text).color(pal.ink);
                                if is_fall {
                                    ui.label(label.strong());
                                    if ui.button("Reset (R)").clicked() {
                                        t.reset();
                                    }
                                } else {
                                    ui.label(label.monospace());
                                }
                            });
                        });
                });
            let r = area.response.rect;
            self.report.region(name, r);
            bottom = r.top() - 4.0;
        }
    }

    /// The phase plane of the hip's horizontal motion (Fig. 5), the last 3 s up to the time
    /// viewed.
    fn phase_plot_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner, rect: Rect) {
        let pal = theme::of(ui.ctx());
        let trail = t.driver.plots().trail_until(t.driver.walker().time());
        let mut x_lo: f64 = -0.3;
        let mut x_hi: f64 = 0.3;
        let mut v_lo: f64 = -0.2;
        let mut v_hi: f64 = 1.5;
        for p in trail.iter().map(|t| t.p) {
            x_lo = x_lo.min(p[0]);
            x_hi = x_hi.max(p[0]);
            v_lo = v_lo.min(p[1]);
            v_hi = v_hi.max(p[1]);
        }
        let bounds = [x_lo, x_hi, v_lo, v_hi];
        let compact = rect.width() < 200.0;
        let plot = if compact {
            rect.shrink2(egui::vec2(4.0, 14.0))
        } else {
            rect.shrink2(egui::vec2(36.0, 22.0))
        };
        let size = [plot.width(), plot.height()];
        let mut mesh = geometry::Mesh::new([0.5 * size[0] as f64, 0.5 * size[1] as f64], 1.0);
        geometry::phase(
            &mut mesh,
            trail,
            |t| t.p,
            bounds,
            size,
            pal.info,
            &pal.scene,
        );
        let painter = ui.painter_at(rect);
        painter.rect_stroke(
            plot,
            0.0,
            egui::Stroke::new(1.0, pal.outline),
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
        let font = FontId::proportional(11.0);
        let grey = pal.label;
        painter.text(
            rect.center_top() + egui::vec2(0.0, 2.0),
            egui::Align2::CENTER_TOP,
            if compact {
                "phase plane (Fig. 5)"
            } else {
                "phase plane of the hip (Fig. 5), last 3 s"
            },
            FontId::proportional(11.5),
            grey,
        );
        let label = |pos: Pos2, align: egui::Align2, text: String| {
            painter.text(pos, align, text, font.clone(), grey);
        };
        if compact {
            // The inset: the ranges inside its corners (x along the bottom, v up the left).
            let small = FontId::proportional(9.5);
            let corner = |pos: Pos2, align: egui::Align2, text: String| {
                painter.text(pos, align, text, small.clone(), grey);
            };
            corner(
                plot.left_bottom() + egui::vec2(2.0, -1.0),
                egui::Align2::LEFT_BOTTOM,
                format!("x {x_lo:.2}…{x_hi:.2} m"),
            );
            corner(
                plot.left_top() + egui::vec2(2.0, 1.0),
                egui::Align2::LEFT_TOP,
                format!("v {v_lo:.1}…{v_hi:.1} m/s"),
            );
            return;
        }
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
