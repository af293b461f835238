//! "What am I looking at": an overlay that names every part of the window where it is (from
//! the frame's own [`super::report::Report`]) and the walker's parts where they are this
//! instant; and the keyboard shortcut sheet (`?`), printed from the commands
//! ([`super::keys::sheet`]).

use super::super::Screen;
use super::keys::sheet;
use crate::app::tuner::Tuner;
use crate::app::ui::theme;
use eframe::egui::{self, Align2, FontId, Pos2, Rect, RichText, Stroke};

/// Where a region's note goes.
#[derive(Clone, Copy)]
enum Place {
    /// Inside, top left.
    Inside,
    /// Inside, at the bottom (over the region's empty end).
    InsideBottom,
    /// Just below the region (a thin one: the toolbar).
    Below,
    /// Just above the region, at its right end (the status line).
    Above,
}

/// What each region is, for the overlay.
const REGIONS: &[(&str, Place, &str)] = &[
    ("toolbar", Place::Below, "Toolbar: built-in presets, play / pause (Space), one control sample (→), restart (R), simulation speed, undo / redo of edits (Ctrl+Z / Ctrl+Shift+Z), the share link, the trace as CSV, plots on / off (P), the robustness map and the push test (each its own window). Under it the timeline: drag to see any time of the run (walker, forces and plots follow); an edit or a push there forks the run."),
    ("params", Place::InsideBottom, "Parameters of the run, grouped by the paper's sections. Drag a slider (Shift: ten times finer), or click it and use ← →; ▲ under a slider marks the paper preset's value, ↺ returns to this preset's default. A typed value outside the valid range is clamped and the status line says so."),
    ("phase", Place::Inside, "Phase plane of the hip's horizontal motion relative to the support foot (Fig. 5): position against speed over the last 3 s, newest darkest; the red dot is now."),
    ("return map", Place::Inside, "Return map: the hip speed at the middle support moment of step n against step n+1, a point per step (older lighter), the diagonal, and in red the fixed point of the step-to-step map where the terrain allows one (biped stability), with its largest |multiplier|."),
    ("status", Place::Above, "Status line: simulated time, steps, the hip speed at the last middle support moment (MSM), speed against real time, frame time and renderer. Indicators: slower (cannot keep up), reset pending, forked (an edit or push at a past time). Messages on the right; hover for the recent ones."),
];

/// What each plot shows.
const PLOTS: &[(&str, &str)] = &[
    ("torso", "Torso angle θtor; the sliding-mode law of eq. 20 keeps it at θtor^des."),
    ("hip", "Hip height above the support foot and its set point y_hip^des (thin red: the target of eq. 23)."),
    ("fy", "Vertical force on the support foot, the desired force of eq. 23 and its clip (dashed)."),
    ("fx", "Horizontal force on the support foot and the friction bounds ±μF_y: outside them the foot slips."),
    ("tau", "Joint torques of both legs and the actuator limit ±τ_max (dashed)."),
];

impl Screen {
    /// The help overlay, when on.
    pub fn help_overlay_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner) {
        if !t.view.help {
            return;
        }
        let ctx = ui.ctx().clone();
        let screen = self.report.screen;
        egui::Area::new(egui::Id::unique("help overlay"))
            .order(egui::Order::Foreground)
            .fixed_pos(screen.min)
            .interactable(false)
            .show(&ctx, |ui| {
                let pal = theme::of(ui.ctx());
                let painter = ui.painter();
                for (name, place, text) in REGIONS {
                    if let Some(r) = self.report.regions.get(name) {
                        callout(painter, *r, text, screen, *place);
                    }
                }
                for p in &self.report.plots {
                    if let Some((_, text)) = PLOTS.iter().find(|(id, _)| *id == p.id) {
                        let r = Rect::from_min_max(
                            Pos2::new(p.frame.center().x - 0.1 * p.frame.width(), p.frame.top()),
                            p.frame.max,
                        );
                        callout(painter, r, text, screen, Place::Inside);
                    }
                }
                if let Some(scene) = self.report.regions.get("scene").copied() {
                    for (i, (name, pos)) in self.scene_points.points.iter().enumerate() {
                        if !scene.contains(*pos) {
                            continue;
                        }
                        // Labels fan out to the left and right of the walker.
                        let left = i % 2 == 0;
                        let dx = if left { -130.0 } else { 130.0 };
                        let at = Pos2::new(
                            (pos.x + dx).clamp(scene.left() + 60.0, scene.right() - 60.0),
                            (pos.y - 10.0 - 14.0 * (i / 2) as f32)
                                .clamp(scene.top() + 10.0, scene.bottom() - 10.0),
                        );
                        painter.line_segment([*pos, at], Stroke::new(1.0, pal.help_ink));
                        painter.circle_filled(*pos, 3.0, pal.help_ink);
                        let g = painter.layout_no_wrap(
                            name.to_string(),
                            FontId::proportional(12.0),
                            pal.help_ink,
                        );
                        let r = Rect::from_center_size(at, g.size() + egui::vec2(8.0, 4.0));
                        painter.rect_filled(r, 3.0, pal.help_sheet);
                        painter.rect_stroke(
                            r,
                            3.0,
                            Stroke::new(1.0, pal.help_ink),
                            egui::StrokeKind::Inside,
                        );
                        painter.galley(r.min + egui::vec2(4.0, 2.0), g, pal.help_ink);
                    }
                }
            });
        egui::Area::new(egui::Id::unique("help close"))
            .order(egui::Order::Tooltip)
            .anchor(Align2::LEFT_BOTTOM, egui::vec2(12.0, -110.0))
            .show(&ctx, |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.horizontal(|ui| {
                        ui.label(RichText::new("What am I looking at").strong());
                        if ui.button("Close (H or Esc)").clicked() {
                            t.view.help = false;
                        }
                        if ui.button("Shortcuts (?)").clicked() {
                            t.view.shortcuts = true;
                        }
                    });
                });
            });
    }

    /// The keyboard shortcut sheet, when on.
    pub fn shortcut_sheet_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner) {
        let mut open = t.view.shortcuts;
        egui::Window::new("Keyboard shortcuts")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .anchor(Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .show(ui.ctx(), |ui| {
                egui::ScrollArea::vertical()
                    .max_height(self.report.screen.height() * 0.7)
                    .show(ui, |ui| {
                        for (section, list) in sheet() {
                            ui.label(RichText::new(section).strong());
                            egui::Grid::new(section)
                                .num_columns(2)
                                .spacing([16.0, 2.0])
                                .show(ui, |ui| {
                                    for s in &list {
                                        ui.label(RichText::new(&s.keys).monospace());
                                        ui.add(egui::Label::new(s.action).wrap());
                                        ui.end_row();
                                    }
                                });
                            ui.add_space(6.0);
                        }
                    });
            });
        t.view.shortcuts = open;
    }
}

/// A box with `text` for region `r`, placed as `place` says, kept on screen.
fn callout(painter: &egui::Painter, r: Rect, text: &str, screen: Rect, place: Place) {
    let pal = theme::of(painter.ctx());
    let width = (r.width() - 16.0).clamp(140.0, 380.0);
    let g = painter.layout(
        text.to_string(),
        FontId::proportional(12.0),
        pal.help_ink,
        width,
    );
    let size = g.size() + egui::vec2(12.0, 8.0);
    let mut min = match place {
        Place::Inside => r.min + egui::vec2(8.0, 8.0),
        Place::InsideBottom => Pos2::new(r.left() + 8.0, r.bottom() - size.y - 8.0),
        Place::Below => Pos2::new(r.center().x - 0.5 * size.x, r.bottom() + 4.0),
        Place::Above => Pos2::new(r.right() - size.x - 8.0, r.top() - size.y - 4.0),
    };
    min.x = min
        .x
        .min(screen.right() - size.x - 4.0)
        .max(screen.left() + 4.0);
    min.y = min
        .y
        .min(screen.bottom() - size.y - 4.0)
        .max(screen.top() + 4.0);
    let b = Rect::from_min_size(min, size);
    painter.rect_stroke(
        r.shrink(1.0),
        4.0,
        Stroke::new(1.5, pal.help_ink),
        egui::StrokeKind::Inside,
    );
    painter.rect_filled(b, 4.0, pal.help_fill);
    painter.rect_stroke(
        b,
        4.0,
        Stroke::new(1.0, pal.help_ink),
        egui::StrokeKind::Inside,
    );
    painter.galley(b.min + egui::vec2(6.0, 4.0), g, pal.help_ink);
}
