//! The window's layout. Wide (at least [`NARROW_PX`] points):
//!
//! ```text
//! ┌ toolbar (one line; wraps only with the window's width) ────────────────────┐
//! │ parameters │ scene                                          │ phase plane  │
//! │ (resizable │─────────────────────────────────────────────────────────────── │
//! │  side      │ plot area (resizable): view tabs and plot switches,            │
//! │  panel)    │ the five live plots sharing its height                         │
//! ├ status line (one line, fixed height) ──────────────────────────────────────┤
//! ```
//!
//! Narrow: the parameters become a drawer over the scene (toolbar button or M), the phase
//! plane an inset in the scene's corner. Sizes come from the window, never from what a label
//! says, so a message or an edited value moves nothing. The plot area's views ([`PlotView`])
//! and the overlays (help, shortcut sheet) are where further views and windows plug in.

use super::super::{panel, Screen};
use super::status;
use crate::app::tuner::Tuner;
use crate::app::ui::views;
use eframe::egui::{self, Color32, Frame, Rect};

/// Below this width (points) the parameters become a drawer.
pub const NARROW_PX: f32 = 700.0;
/// Least height left to the scene, points.
const SCENE_MIN: f32 = 150.0;
/// Least height of the plot area, points.
const PLOTS_MIN: f32 = 190.0;
/// Default width of the parameter panel, points.
pub const PARAMS_W: f32 = 360.0;

/// A panel frame without a fill (the clear colour shows through).
fn bare(ui: &egui::Ui) -> Frame {
    Frame::side_top_panel(ui.style()).fill(Color32::TRANSPARENT)
}

impl Screen {
    /// Lays out the window; returns what the parameter panel changed.
    pub fn layout_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner) -> panel::Changes {
        let screen = ui.max_rect();
        self.report.begin(screen, ui.ctx().pixels_per_point());
        let narrow = screen.width() < NARROW_PX;
        if narrow != t.view.narrow {
            t.view.drawer_open = false;
        }
        t.view.narrow = narrow;
        self.report.narrow = narrow;

        let frame = bare(ui);
        let tb = egui::Panel::top("toolbar")
            .frame(frame)
            .show(ui, |ui| self.toolbar_ui(ui, t));
        self.report.region("toolbar", tb.response.rect);
        let tl = egui::Panel::top("timeline")
            .frame(frame)
            .show(ui, |ui| views::timeline::bar_ui(ui, &mut t.driver));
        self.report.region("timeline", tl.response.rect);

        let st = egui::Panel::bottom("status")
            .exact_size(status::HEIGHT + 6.0)
            .frame(Frame::NONE.inner_margin(egui::Margin::symmetric(8, 3)))
            .show(ui, |ui| self.status_line_ui(ui, t));
        self.report.region("status", st.response.rect);

        let mut changes = panel::Changes::default();
        if !narrow && t.view.params_wide {
            let r = egui::Panel::left("params")
                .frame(frame)
                .resizable(true)
                .default_size(PARAMS_W)
                .size_range(280.0..=640.0)
                .show(ui, |ui| changes = self.params_ui(ui, t));
            self.report.region("params", r.response.rect);
        }

        let avail = ui.available_rect_before_wrap();
        let size = [screen.width(), screen.height()];
        if (size[0] - t.view.screen[0]).abs() + (size[1] - t.view.screen[1]).abs() > 0.5 {
            // A new window size (or the first frame): the plot area takes its share of it.
            t.view.screen = size;
            t.view.plots_gen = t.view.plots_gen.wrapping_add(1);
        }
        if t.view.show_plots {
            // In a very short window the plot area gives way first (its plots scroll), so the
            // scene keeps SCENE_MIN while the plot area keeps at least 45 % of the height.
            let least = PLOTS_MIN.min(0.45 * avail.height());
            let max = (avail.height() - SCENE_MIN).max(least);
            let default = (avail.height() * t.view.plots_share).clamp(least, max);
            let r = egui::Panel::bottom(("plots", t.view.plots_gen))
                .frame(frame)
                .resizable(true)
                .default_size(default)
                .size_range(least..=max)
                .show(ui, |ui| self.plot_area_ui(ui, t));
            let h = r.response.rect.height();
            if avail.height() > 0.0 && (h - default).abs() > 1.0 {
                // Dragged: remember the share for the next window size.
                t.view.plots_share = (h / avail.height()).clamp(0.2, 0.85);
            }
            self.report.region("plots", r.response.rect);
        }

        egui::CentralPanel::default()
            .frame(Frame::NONE.inner_margin(4))
            .show(ui, |ui| {
                let full = ui.available_rect_before_wrap();
                self.scene_area_ui(ui, t, full, narrow);
                ui.allocate_rect(full, egui::Sense::hover());
            });

        if narrow && t.view.drawer_open {
            let top = self
                .report
                .regions
                .get("toolbar")
                .map_or(screen.top(), |r| r.bottom());
            let bottom = self
                .report
                .regions
                .get("status")
                .map_or(screen.bottom(), |r| r.top());
            let rect = Rect::from_min_max(
                egui::pos2(screen.left(), top),
                egui::pos2(
                    screen.left() + (screen.width() * 0.92).min(PARAMS_W + 20.0),
                    bottom,
                ),
            );
            changes = self.params_drawer_ui(ui, t, rect);
        }
        self.report.drawer_open = narrow && t.view.drawer_open;

        self.help_overlay_ui(ui, t);
        self.shortcut_sheet_ui(ui, t);
        self.report.help = t.view.help;
        self.report.shortcuts = t.view.shortcuts;
        changes
    }

    /// The parameters as a drawer over the scene (narrow layout).
    fn params_drawer_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner, rect: Rect) -> panel::Changes {
        let mut changes = panel::Changes::default();
        egui::Area::new(egui::Id::unique("params drawer"))
            .order(egui::Order::Foreground)
            .fixed_pos(rect.min)
            .show(ui.ctx(), |ui| {
                Frame::new()
                    .fill(ui.visuals().window_fill)
                    .stroke(ui.visuals().window_stroke)
                    .inner_margin(8)
                    .show(ui, |ui| {
                        ui.set_width(rect.width() - 16.0);
                        ui.set_height(rect.height() - 16.0);
                        ui.horizontal(|ui| {
                            ui.strong("Parameters");
                            ui.with_layout(
                                egui::Layout::right_to_left(egui::Align::Center),
                                |ui| {
                                    if ui.button("✕ close").on_hover_text("M or Esc").clicked() {
                                        t.view.drawer_open = false;
                                    }
                                },
                            );
                        });
                        ui.separator();
                        changes = self.params_ui(ui, t);
                    });
            });
        self.report.region("params", rect);
        changes
    }
}
