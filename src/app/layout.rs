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

use super::{panel, status, TunerApp, BACKGROUND};
use eframe::egui::{self, Color32, Frame, Rect};

/// Below this width (points) the parameters become a drawer.
pub const NARROW_PX: f32 = 700.0;
/// Least height left to the scene, points.
const SCENE_MIN: f32 = 150.0;
/// Least height of the plot area, points.
const PLOTS_MIN: f32 = 190.0;
/// Default width of the parameter panel, points.
pub const PARAMS_W: f32 = 360.0;

/// The views of the plot area, as tabs. One today; a view added here gets its tab.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlotView {
    /// The five live time plots.
    #[default]
    Time,
}

impl PlotView {
    /// Every view, in tab order.
    pub const ALL: &'static [PlotView] = &[PlotView::Time];

    /// The tab's title.
    pub fn title(self) -> &'static str {
        match self {
            PlotView::Time => "Time plots",
        }
    }
}

/// What the window shows.
pub struct View {
    /// The plot area is shown.
    pub show_plots: bool,
    /// Which plots of the time view are shown (in [`super::plots::IDS`] order).
    pub plots_on: [bool; 5],
    /// The plot area's view.
    pub plot_view: PlotView,
    /// Wide layout: the parameter panel is shown.
    pub params_wide: bool,
    /// Narrow layout: the drawer is open.
    pub drawer_open: bool,
    /// The help overlay is shown.
    pub help: bool,
    /// The shortcut sheet is shown.
    pub shortcuts: bool,
    /// The last frame used the narrow layout.
    pub narrow: bool,
    /// Share of the height below the toolbar the plot area takes (follows its resize handle).
    pub plots_share: f32,
    /// The window size the plot area was last laid out for, points.
    screen: egui::Vec2,
    /// Bumped when the window size changes, so the plot area takes its share of the new size.
    plots_gen: u32,
}

impl Default for View {
    fn default() -> Self {
        Self {
            show_plots: true,
            plots_on: [true; 5],
            plot_view: PlotView::Time,
            params_wide: true,
            drawer_open: false,
            help: false,
            shortcuts: false,
            narrow: false,
            plots_share: 0.56,
            screen: egui::Vec2::ZERO,
            plots_gen: 0,
        }
    }
}

impl View {
    /// Shows or hides the parameters (the drawer when narrow).
    pub fn toggle_params(&mut self) {
        if self.narrow {
            self.drawer_open = !self.drawer_open;
        } else {
            self.params_wide = !self.params_wide;
        }
    }

    /// Closes the help, the sheet and the drawer (Esc).
    pub fn close_overlays(&mut self) {
        self.help = false;
        self.shortcuts = false;
        self.drawer_open = false;
    }
}

/// The app's look: the background under every panel is the clear colour; widgets have small
/// corner radii (egui draws a corner of radius 2 with 3 vertices, of 4–6 with 5–9, each doubled
/// by anti-aliasing: in software rendering the triangles of ~60 rounded widgets add up).
pub fn style(ctx: &egui::Context) {
    ctx.global_style_mut(|s| {
        let w = &mut s.visuals.widgets;
        for state in [
            &mut w.noninteractive,
            &mut w.inactive,
            &mut w.hovered,
            &mut w.active,
            &mut w.open,
        ] {
            state.corner_radius = egui::CornerRadius::same(2);
        }
        s.visuals.panel_fill = BACKGROUND;
        s.visuals.window_fill = Color32::from_rgb(252, 253, 255);
        s.visuals.extreme_bg_color = Color32::from_rgb(252, 253, 255);
        s.spacing.item_spacing = egui::vec2(6.0, 4.0);
    });
}

/// A panel frame without a fill (the clear colour shows through).
fn bare(ui: &egui::Ui) -> Frame {
    Frame::side_top_panel(ui.style()).fill(Color32::TRANSPARENT)
}

impl TunerApp {
    /// Lays out the window; returns what the parameter panel changed.
    pub(super) fn layout(&mut self, ui: &mut egui::Ui) -> panel::Changes {
        let screen = ui.max_rect();
        self.report.begin(screen, ui.ctx().pixels_per_point());
        let narrow = screen.width() < NARROW_PX;
        if narrow != self.view.narrow {
            self.view.drawer_open = false;
        }
        self.view.narrow = narrow;
        self.report.narrow = narrow;

        let frame = bare(ui);
        let tb = egui::Panel::top("toolbar")
            .frame(frame)
            .show(ui, |ui| self.toolbar(ui));
        self.report.region("toolbar", tb.response.rect);
        let tl = egui::Panel::top("timeline")
            .frame(frame)
            .show(ui, |ui| super::timeline::bar(ui, &mut self.driver));
        self.report.region("timeline", tl.response.rect);

        let st = egui::Panel::bottom("status")
            .exact_size(status::HEIGHT + 6.0)
            .frame(Frame::NONE.inner_margin(egui::Margin::symmetric(8, 3)))
            .show(ui, |ui| self.status_line(ui));
        self.report.region("status", st.response.rect);

        let mut changes = panel::Changes::default();
        if !narrow && self.view.params_wide {
            let r = egui::Panel::left("params")
                .frame(frame)
                .resizable(true)
                .default_size(PARAMS_W)
                .size_range(280.0..=640.0)
                .show(ui, |ui| changes = self.params(ui));
            self.report.region("params", r.response.rect);
        }

        let avail = ui.available_rect_before_wrap();
        if (screen.size() - self.view.screen).length() > 0.5 {
            // A new window size (or the first frame): the plot area takes its share of it.
            self.view.screen = screen.size();
            self.view.plots_gen = self.view.plots_gen.wrapping_add(1);
        }
        if self.view.show_plots {
            // In a very short window the plot area gives way first (its plots scroll), so the
            // scene keeps SCENE_MIN while the plot area keeps at least 45 % of the height.
            let least = PLOTS_MIN.min(0.45 * avail.height());
            let max = (avail.height() - SCENE_MIN).max(least);
            let default = (avail.height() * self.view.plots_share).clamp(least, max);
            let r = egui::Panel::bottom(("plots", self.view.plots_gen))
                .frame(frame)
                .resizable(true)
                .default_size(default)
                .size_range(least..=max)
                .show(ui, |ui| self.plot_area(ui));
            let h = r.response.rect.height();
            if avail.height() > 0.0 && (h - default).abs() > 1.0 {
                // Dragged: remember the share for the next window size.
                self.view.plots_share = (h / avail.height()).clamp(0.2, 0.85);
            }
            self.report.region("plots", r.response.rect);
        }

        egui::CentralPanel::default()
            .frame(Frame::NONE.inner_margin(4))
            .show(ui, |ui| {
                let full = ui.available_rect_before_wrap();
                self.scene_area(ui, full, narrow);
                ui.allocate_rect(full, egui::Sense::hover());
            });

        if narrow && self.view.drawer_open {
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
            changes = self.params_drawer(ui, rect);
        }
        self.report.drawer_open = narrow && self.view.drawer_open;

        self.help_overlay(ui);
        self.shortcut_sheet(ui);
        self.report.help = self.view.help;
        self.report.shortcuts = self.view.shortcuts;
        changes
    }

    /// The parameters as a drawer over the scene (narrow layout).
    fn params_drawer(&mut self, ui: &mut egui::Ui, rect: Rect) -> panel::Changes {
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
                                        self.view.drawer_open = false;
                                    }
                                },
                            );
                        });
                        ui.separator();
                        changes = self.params(ui);
                    });
            });
        self.report.region("params", rect);
        changes
    }
}
