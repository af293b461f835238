//! The tuner's drawing, with egui: the window's shell ([`shell`]: layout, toolbar, status line,
//! help, keyboard), the parameter panel ([`panel`]), the views ([`views`]: scene, plots,
//! timeline, the mouse pull, A/B, robustness map, push test, return map), the theme
//! ([`theme`]) and what a frame drew ([`report`]). A [`Screen`] holds what only drawing needs;
//! everything else is the [`Tuner`]'s, changed through its methods and commands.

pub mod fonts;
pub mod panel;
pub mod report;
pub mod shell;
pub mod theme;
pub mod views;

#[cfg(test)]
mod drawn_tests;
#[cfg(test)]
mod layout_tests;

use crate::app::tuner::Tuner;
use crate::render::Renderer;
use eframe::egui;

/// Sets up `ctx` for the tuner: both themes' styles ([`theme::apply`]) and the fonts
/// ([`fonts::install`]).
pub fn install(ctx: &egui::Context) {
    theme::apply(ctx);
    fonts::install(ctx);
}

/// What the UI keeps between frames that is not the tuner's state.
pub struct Screen {
    /// What the last frame drew, for the JS API and the tests.
    pub report: report::Report,
    renderer: Option<Renderer>,
    camera_x: f64,
    /// A parameter slider has keyboard focus (it takes the arrow keys).
    slider_focused: bool,
    /// The time under the pointer in a plot (last frame), s.
    hover_time: Option<f64>,
    /// Where the walker's parts are on screen (for the help overlay).
    scene_points: views::scene::ScenePoints,
    /// Where the scene was drawn last frame (for the mouse pull and the JS API).
    scene_map: Option<views::perturbation::ScreenMap>,
    /// The run library's section.
    library: panel::library::LibraryUi,
}

impl Screen {
    /// The screen for `t`, drawing with `renderer` (none: egui alone draws).
    pub fn new(renderer: Option<Renderer>, t: &Tuner) -> Self {
        let w = t.driver.walker();
        Self {
            report: report::Report::default(),
            renderer,
            camera_x: w.sim.data.pose.point(&w.sim.model.hip)[0],
            slider_focused: false,
            hover_time: None,
            scene_points: views::scene::ScenePoints::default(),
            scene_map: None,
            library: panel::library::LibraryUi::default(),
        }
    }

    /// One frame's drawing: the keyboard, the window's regions, the windows over the scene.
    /// Returns whether a slider is being dragged (the link is published once it is let go).
    pub fn frame_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner) -> bool {
        if let Some(text) = t.clipboard.take() {
            ui.ctx().copy_text(text);
        }
        t.view.shade = theme::shade(ui.ctx().theme());
        t.view.system_shade = ui.ctx().system_theme().map(theme::shade);
        self.keyboard(ui, t);
        let changes = self.layout_ui(ui, t);
        t.driver.set_dragging(changes.dragging);
        if let Some(why) = &changes.refused {
            t.messages.warn(format!("not applied: {why}"));
        }
        if let Some(what) = &changes.clamped {
            t.messages.warn(what.clone());
        }
        if let Some(r) = views::robustness::window_ui(ui.ctx(), t) {
            self.report.region("map window", r);
        }
        if let Some(r) = views::push_test::window_ui(ui.ctx(), t) {
            self.report.region("push window", r);
        }
        if let Some(r) = views::tune::window_ui(ui.ctx(), t) {
            self.report.region("tune window", r);
        }
        changes.dragging
    }

    /// Where the torso's centre of mass was drawn, CSS pixels from the canvas's top left.
    pub fn torso_px(&self, t: &Tuner) -> Option<[f32; 2]> {
        let map = self.scene_map?;
        let w = t.driver.walker();
        let p = map.to_screen(w.sim.data.pose.point(&w.sim.model.torso_com));
        Some([p.x, p.y])
    }
}
