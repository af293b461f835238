//! The tuner's look in one place: every colour the UI draws is a token of a [`Palette`], and the
//! gaps and sizes that recur are named here, so a view never writes a colour of its own and a
//! theme is one table.

use eframe::egui::{self, Color32};

/// The colours of one theme, by what they mean.
#[derive(Clone, Debug, PartialEq)]
pub struct Palette {
    /// The window's background: the clear colour under every panel and the scene's sky.
    pub background: Color32,
    /// Floating windows and text fields.
    pub window: Color32,
    /// Body text drawn by us (not egui's widgets).
    pub ink: Color32,
    /// Secondary text and marks (a cursor, an indicator that only informs).
    pub weak_ink: Color32,
    /// Axis labels and the labels of a chart.
    pub label: Color32,
    /// Something was not done as asked (a warning, a slow frame).
    pub warn: Color32,
    /// A notice's text (a refused setting, a failed worker).
    pub notice: Color32,
    /// The fill behind the panel's link notices.
    pub notice_fill: Color32,
    /// Information (reset pending, an export running).
    pub info: Color32,
    /// The primary series (torso angle, hip height, the support leg's quantities).
    pub series: [Color32; 4],
    /// A set point or bound drawn against a series.
    pub reference: Color32,
    /// A bound drawn dashed (a clip, a limit).
    pub bound: Color32,
    /// Grid lines.
    pub grid: Color32,
    /// The zero line.
    pub zero: Color32,
    /// Run A's curves.
    pub ghost: Color32,
    /// Run A's walker, translucent.
    pub ghost_walker: Color32,
    /// Pushes (events, the mouse pull, the F_x push series).
    pub push: Color32,
    /// Parameter changes on the timeline.
    pub set_event: Color32,
    /// The time cursor and a plot's hover line.
    pub cursor: Color32,
    /// Fill behind a plot's legend and readout.
    pub overlay: Color32,
    /// Fill behind a plot's hover readout.
    pub readout: Color32,
    /// Outline of an overlay box.
    pub outline: Color32,
    /// The help overlay's ink.
    pub help_ink: Color32,
    /// The help overlay's callout fill.
    pub help_fill: Color32,
    /// The shortcut sheet's fill.
    pub help_sheet: Color32,
    /// The fall banner's fill.
    pub banner_fill: Color32,
    /// The fall banner's frame.
    pub banner_stroke: Color32,
    /// The paper preset's mark under a slider.
    pub paper_mark: Color32,
    /// A chart's plain background (the return map).
    pub chart: Color32,
    /// The return map's points, newest: older ones fade towards [`Palette::grid`].
    pub return_point: Color32,
    /// A fixed point or a target marked on a chart.
    pub marker: Color32,
    /// The run library's shown runs, in order (curves; their ghosts are these, translucent).
    pub library: [Color32; 4],
    /// Push test: forward bars.
    pub forward: Color32,
    /// Push test: backward bars.
    pub backward: Color32,
    /// A heatmap cell without a value.
    pub no_value: Color32,
    /// A heatmap cell not computed yet.
    pub pending: Color32,
    /// The heatmap's success boundary.
    pub boundary: Color32,
}

/// Today's light look.
pub const LIGHT: Palette = Palette {
    background: Color32::from_rgb(240, 244, 249),
    window: Color32::from_rgb(252, 253, 255),
    ink: Color32::from_rgb(30, 30, 30),
    weak_ink: Color32::from_gray(90),
    label: Color32::from_gray(60),
    warn: Color32::from_rgb(190, 110, 0),
    notice: Color32::from_rgb(160, 60, 0),
    notice_fill: Color32::from_rgb(255, 243, 205),
    info: Color32::from_rgb(40, 100, 210),
    series: [
        Color32::from_rgb(40, 110, 220),
        Color32::from_rgb(20, 160, 90),
        Color32::from_rgb(230, 120, 20),
        Color32::from_rgb(160, 60, 180),
    ],
    reference: Color32::from_rgb(215, 50, 40),
    bound: Color32::from_gray(120),
    grid: Color32::from_rgb(218, 224, 232),
    zero: Color32::from_rgb(175, 182, 192),
    ghost: Color32::from_rgb(150, 150, 150),
    ghost_walker: Color32::from_rgba_premultiplied(70, 70, 80, 110),
    push: Color32::from_rgb(200, 0, 160),
    set_event: Color32::from_rgb(40, 110, 220),
    cursor: Color32::from_gray(90),
    overlay: Color32::from_rgba_unmultiplied_const(240, 244, 249, 225),
    readout: Color32::from_rgba_unmultiplied_const(255, 255, 255, 230),
    outline: Color32::from_gray(170),
    help_ink: Color32::from_rgb(20, 60, 140),
    help_fill: Color32::from_rgba_unmultiplied_const(255, 255, 250, 240),
    help_sheet: Color32::from_rgba_unmultiplied_const(255, 255, 255, 235),
    banner_fill: Color32::from_rgb(255, 228, 228),
    banner_stroke: Color32::from_rgb(200, 40, 40),
    paper_mark: Color32::from_rgb(170, 40, 40),
    chart: Color32::WHITE,
    return_point: Color32::from_rgb(0, 0, 255),
    marker: Color32::from_rgb(220, 40, 30),
    library: [
        Color32::from_rgb(0, 150, 170),
        Color32::from_rgb(190, 120, 0),
        Color32::from_rgb(120, 90, 200),
        Color32::from_rgb(90, 140, 40),
    ],
    forward: Color32::from_rgb(31, 119, 180),
    backward: Color32::from_rgb(230, 120, 20),
    no_value: Color32::from_gray(190),
    pending: Color32::from_gray(242),
    boundary: Color32::BLACK,
};

/// The palette in use.
pub fn of(_ctx: &egui::Context) -> &'static Palette {
    &LIGHT
}

/// Gaps and sizes that recur, points.
pub mod size {
    /// Between items in a row.
    pub const ITEM_GAP: f32 = 6.0;
    /// Between rows.
    pub const ROW_GAP: f32 = 4.0;
    /// The corner radius of widgets: egui draws a corner of radius 2 with 3 vertices, of 4–6
    /// with 5–9, each doubled by anti-aliasing; in software rendering the triangles of ~60
    /// rounded widgets add up.
    pub const CORNER: u8 = 2;
    /// Small text (legends, axis labels).
    pub const SMALL_TEXT: f32 = 11.0;
}

/// Applies the look to egui's own widgets.
pub fn apply(ctx: &egui::Context) {
    let pal = of(ctx);
    ctx.global_style_mut(|s| {
        let w = &mut s.visuals.widgets;
        for state in [
            &mut w.noninteractive,
            &mut w.inactive,
            &mut w.hovered,
            &mut w.active,
            &mut w.open,
        ] {
            state.corner_radius = egui::CornerRadius::same(size::CORNER);
        }
        s.visuals.panel_fill = pal.background;
        s.visuals.window_fill = pal.window;
        s.visuals.extreme_bg_color = pal.window;
        s.spacing.item_spacing = egui::vec2(size::ITEM_GAP, size::ROW_GAP);
    });
}
