//! The tuner's look in one place: every colour the UI draws is a token of a [`Palette`] — ours
//! and egui's own widgets alike ([`visuals`] builds egui's `Visuals` from the same tokens) — and
//! the gaps and sizes that recur are named here, so a view never writes a colour of its own and
//! a theme is one table.
//!
//! Two themes, [`LIGHT`] and [`DARK`]. egui keeps a style for each and picks one per frame from
//! the theme preference (the system's, through eframe: `prefers-color-scheme` in the browser,
//! the window system natively; or the user's choice, [`ThemeChoice`]); [`apply`] sets both styles
//! completely, so whichever egui picks, every widget, panel and view is drawn from one palette —
//! never a light panel under dark widgets. [`of`] is the palette of the theme in use.
//!
//! Text meets WCAG AA (contrast ≥ 4.5:1) against the fill it is drawn on in both themes: the
//! tests below walk [`Palette::text_pairs`] and the pairs of egui's visuals in use.

use crate::app::session::view::{Shade, ThemeChoice};
use crate::render::geometry::ScenePalette;
use eframe::egui::{self, Color32, Stroke, Theme};

/// The colours of one theme, by what they mean.
#[derive(Clone, Debug, PartialEq)]
pub struct Palette {
    /// Which theme this is.
    pub shade: Shade,
    /// The window's background: the clear colour under every panel and the scene's sky.
    pub background: Color32,
    /// Floating windows and menus.
    pub window: Color32,
    /// Text fields and the slider's value boxes.
    pub field: Color32,
    /// egui's body text (labels, collapsing headers).
    pub text: Color32,
    /// egui's strong text (`strong()`, headings) and a pressed widget's text.
    pub strong_text: Color32,
    /// Separators, indentation lines, a window's frame.
    pub separator: Color32,
    /// A button's fill at rest, hovered, pressed.
    pub widget: [Color32; 3],
    /// A button's text at rest (hovered and pressed: [`Palette::strong_text`]).
    pub widget_text: Color32,
    /// A hovered widget's frame.
    pub widget_outline: Color32,
    /// A selected item's fill (a toggle that is on, the view tab shown, selected text).
    pub selection: Color32,
    /// A selected item's text.
    pub selection_text: Color32,
    /// Links and "… more".
    pub link: Color32,
    /// egui's error text.
    pub error: Color32,
    /// Shadows under windows and menus.
    pub shadow: Color32,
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
    /// Pushes (events, the mouse pull and its label, the F_x push series).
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
    /// The run library's shown runs, in order (their names, curves; their ghosts are these,
    /// translucent).
    pub library: [Color32; 4],
    /// Push test: forward bars.
    pub forward: Color32,
    /// Push test: backward bars.
    pub backward: Color32,
    /// A heatmap cell without a value.
    pub no_value: Color32,
    /// A heatmap cell not computed yet.
    pub pending: Color32,
    /// The heatmap's success boundary and the mark of this run on it.
    pub boundary: Color32,
    /// The walker, its terrain and the phase plot (drawn by `render`).
    pub scene: ScenePalette,
}

/// A translucent colour from its unmultiplied channels (egui's `Color32` is premultiplied).
const fn rgba(r: u8, g: u8, b: u8, a: u8) -> Color32 {
    Color32::from_rgba_unmultiplied_const(r, g, b, a)
}

/// Today's light look: egui's light widgets on a pale blue-grey, dark text.
pub const LIGHT: Palette = Palette {
    shade: Shade::Light,
    background: Color32::from_rgb(240, 244, 249),
    window: Color32::from_rgb(252, 253, 255),
    field: Color32::from_rgb(252, 253, 255),
    text: Color32::from_gray(70),
    strong_text: Color32::BLACK,
    separator: Color32::from_gray(190),
    widget: [
        Color32::from_gray(228),
        Color32::from_gray(216),
        Color32::from_gray(190),
    ],
    widget_text: Color32::from_gray(50),
    widget_outline: Color32::from_gray(105),
    selection: Color32::from_rgb(144, 209, 255),
    selection_text: Color32::from_rgb(0, 70, 110),
    link: Color32::from_rgb(0, 95, 190),
    error: Color32::from_rgb(190, 20, 20),
    shadow: Color32::from_black_alpha(25),
    ink: Color32::from_rgb(30, 30, 30),
    weak_ink: Color32::from_gray(90),
    label: Color32::from_gray(60),
    warn: Color32::from_rgb(150, 85, 0),
    notice: Color32::from_rgb(160, 60, 0),
    notice_fill: Color32::from_rgb(255, 243, 205),
    info: Color32::from_rgb(30, 90, 200),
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
    push: Color32::from_rgb(190, 0, 150),
    set_event: Color32::from_rgb(40, 110, 220),
    cursor: Color32::from_gray(90),
    overlay: rgba(240, 244, 249, 225),
    readout: rgba(255, 255, 255, 230),
    outline: Color32::from_gray(170),
    help_ink: Color32::from_rgb(20, 60, 140),
    help_fill: rgba(255, 255, 250, 240),
    help_sheet: rgba(255, 255, 255, 235),
    banner_fill: Color32::from_rgb(255, 228, 228),
    banner_stroke: Color32::from_rgb(200, 40, 40),
    paper_mark: Color32::from_rgb(170, 40, 40),
    chart: Color32::WHITE,
    return_point: Color32::from_rgb(0, 0, 255),
    marker: Color32::from_rgb(220, 40, 30),
    library: [
        Color32::from_rgb(0, 120, 140),
        Color32::from_rgb(150, 90, 0),
        Color32::from_rgb(110, 80, 190),
        Color32::from_rgb(70, 115, 30),
    ],
    forward: Color32::from_rgb(31, 119, 180),
    backward: Color32::from_rgb(230, 120, 20),
    no_value: Color32::from_gray(190),
    pending: Color32::from_gray(242),
    boundary: Color32::BLACK,
    scene: ScenePalette {
        ground: Color32::from_rgb(196, 180, 150),
        ground_line: Color32::from_rgb(110, 90, 60),
        support: Color32::from_rgb(30, 100, 200),
        swing: Color32::from_rgb(230, 120, 20),
        torso: Color32::from_rgb(60, 60, 70),
        joint: Color32::from_rgb(20, 20, 25),
        com: Color32::WHITE,
        force: Color32::from_rgb(20, 160, 60),
        slip: Color32::from_rgb(210, 30, 30),
        cone: Color32::from_rgba_premultiplied(40, 120, 60, 150),
        path: Color32::from_rgba_premultiplied(150, 30, 150, 200),
        axis: Color32::from_gray(150),
        now: Color32::from_rgb(200, 30, 30),
    },
};

/// The dark look: a blue-black background, light text, the series and marks lightened so they
/// keep their contrast against it.
pub const DARK: Palette = Palette {
    shade: Shade::Dark,
    background: Color32::from_rgb(24, 27, 33),
    window: Color32::from_rgb(34, 38, 46),
    field: Color32::from_rgb(16, 18, 22),
    text: Color32::from_rgb(200, 205, 214),
    strong_text: Color32::WHITE,
    separator: Color32::from_rgb(70, 76, 88),
    widget: [
        Color32::from_rgb(52, 58, 70),
        Color32::from_rgb(66, 73, 88),
        Color32::from_rgb(84, 92, 110),
    ],
    widget_text: Color32::from_rgb(222, 226, 232),
    widget_outline: Color32::from_rgb(150, 158, 172),
    selection: Color32::from_rgb(22, 84, 140),
    selection_text: Color32::from_rgb(225, 238, 255),
    link: Color32::from_rgb(110, 180, 255),
    error: Color32::from_rgb(255, 110, 100),
    shadow: Color32::from_black_alpha(110),
    ink: Color32::from_rgb(228, 231, 236),
    weak_ink: Color32::from_rgb(160, 168, 180),
    label: Color32::from_rgb(190, 196, 206),
    warn: Color32::from_rgb(255, 176, 64),
    notice: Color32::from_rgb(255, 165, 110),
    notice_fill: Color32::from_rgb(66, 50, 22),
    info: Color32::from_rgb(120, 176, 255),
    series: [
        Color32::from_rgb(90, 160, 255),
        Color32::from_rgb(60, 200, 120),
        Color32::from_rgb(255, 150, 60),
        Color32::from_rgb(205, 125, 235),
    ],
    reference: Color32::from_rgb(255, 100, 90),
    bound: Color32::from_gray(150),
    grid: Color32::from_rgb(46, 52, 62),
    zero: Color32::from_rgb(92, 100, 114),
    ghost: Color32::from_gray(135),
    ghost_walker: rgba(200, 200, 215, 100),
    push: Color32::from_rgb(255, 100, 225),
    set_event: Color32::from_rgb(90, 160, 255),
    cursor: Color32::from_gray(170),
    overlay: rgba(24, 27, 33, 225),
    readout: rgba(34, 38, 46, 235),
    outline: Color32::from_rgb(90, 98, 112),
    help_ink: Color32::from_rgb(160, 205, 255),
    help_fill: rgba(18, 28, 46, 242),
    help_sheet: rgba(18, 28, 46, 238),
    banner_fill: Color32::from_rgb(82, 30, 32),
    banner_stroke: Color32::from_rgb(235, 90, 90),
    paper_mark: Color32::from_rgb(245, 110, 110),
    chart: Color32::from_rgb(30, 34, 41),
    return_point: Color32::from_rgb(120, 176, 255),
    marker: Color32::from_rgb(255, 95, 80),
    library: [
        Color32::from_rgb(40, 200, 220),
        Color32::from_rgb(235, 170, 40),
        Color32::from_rgb(175, 145, 255),
        Color32::from_rgb(140, 200, 80),
    ],
    forward: Color32::from_rgb(80, 160, 235),
    backward: Color32::from_rgb(255, 150, 60),
    no_value: Color32::from_gray(80),
    pending: Color32::from_rgb(44, 48, 57),
    boundary: Color32::WHITE,
    scene: ScenePalette {
        ground: Color32::from_rgb(72, 62, 48),
        ground_line: Color32::from_rgb(170, 150, 112),
        support: Color32::from_rgb(80, 150, 255),
        swing: Color32::from_rgb(255, 150, 60),
        torso: Color32::from_rgb(196, 200, 212),
        joint: Color32::from_rgb(240, 242, 248),
        com: Color32::from_rgb(24, 27, 33),
        force: Color32::from_rgb(70, 210, 110),
        slip: Color32::from_rgb(255, 90, 80),
        cone: rgba(90, 200, 120, 150),
        path: rgba(215, 120, 235, 200),
        axis: Color32::from_gray(110),
        now: Color32::from_rgb(255, 90, 80),
    },
};

/// The palette of egui's theme `t`.
pub fn for_theme(t: Theme) -> &'static Palette {
    match t {
        Theme::Light => &LIGHT,
        Theme::Dark => &DARK,
    }
}

/// The palette in use: the theme egui picked for this frame (constant through a frame, see
/// [`follow`]).
pub fn of(ctx: &egui::Context) -> &'static Palette {
    for_theme(ctx.theme())
}

/// Our name of egui's theme.
pub fn shade(t: Theme) -> Shade {
    match t {
        Theme::Light => Shade::Light,
        Theme::Dark => Shade::Dark,
    }
}

/// egui's preference for the user's choice.
pub fn preference(c: ThemeChoice) -> egui::ThemePreference {
    match c {
        ThemeChoice::System => egui::ThemePreference::System,
        ThemeChoice::Light => egui::ThemePreference::Light,
        ThemeChoice::Dark => egui::ThemePreference::Dark,
    }
}

/// egui's visuals for `p`, every colour from its tokens (the rest — shapes, shadows' sizes —
/// from egui's visuals of the same shade).
pub fn visuals(p: &Palette) -> egui::Visuals {
    let mut v = match p.shade {
        Shade::Light => egui::Visuals::light(),
        Shade::Dark => egui::Visuals::dark(),
    };
    v.override_text_color = None;
    v.weak_text_color = Some(p.weak_ink);
    v.hyperlink_color = p.link;
    v.faint_bg_color = p.grid.gamma_multiply(0.5);
    v.extreme_bg_color = p.field;
    v.text_edit_bg_color = Some(p.field);
    v.code_bg_color = p.widget[0];
    v.warn_fg_color = p.warn;
    v.error_fg_color = p.error;
    v.window_fill = p.window;
    v.window_stroke = Stroke::new(1.0, p.separator);
    v.panel_fill = p.background;
    v.window_shadow.color = p.shadow;
    v.popup_shadow.color = p.shadow;
    v.selection.bg_fill = p.selection;
    v.selection.stroke = Stroke::new(1.0, p.selection_text);
    v.text_cursor.stroke = Stroke::new(2.0, p.selection_text);
    v.ime_composition.active_underline_stroke.color = p.selection_text;
    v.ime_composition.inactive_underline_stroke.color = p.selection_text.linear_multiply(0.5);
    let w = &mut v.widgets;
    w.noninteractive.bg_fill = p.background;
    w.noninteractive.weak_bg_fill = p.background;
    w.noninteractive.bg_stroke = Stroke::new(1.0, p.separator);
    w.noninteractive.fg_stroke = Stroke::new(1.0, p.text);
    w.inactive.bg_fill = p.widget[0];
    w.inactive.weak_bg_fill = p.widget[0];
    w.inactive.bg_stroke = Stroke::NONE;
    w.inactive.fg_stroke = Stroke::new(1.0, p.widget_text);
    w.hovered.bg_fill = p.widget[1];
    w.hovered.weak_bg_fill = p.widget[1];
    w.hovered.bg_stroke = Stroke::new(1.0, p.widget_outline);
    w.hovered.fg_stroke = Stroke::new(1.5, p.strong_text);
    w.active.bg_fill = p.widget[2];
    w.active.weak_bg_fill = p.widget[2];
    w.active.bg_stroke = Stroke::new(1.0, p.strong_text);
    w.active.fg_stroke = Stroke::new(2.0, p.strong_text);
    w.open.bg_fill = p.window;
    w.open.weak_bg_fill = p.widget[1];
    w.open.bg_stroke = Stroke::new(1.0, p.separator);
    w.open.fg_stroke = Stroke::new(1.0, p.strong_text);
    for state in [
        &mut w.noninteractive,
        &mut w.inactive,
        &mut w.hovered,
        &mut w.active,
        &mut w.open,
    ] {
        state.corner_radius = egui::CornerRadius::same(size::CORNER);
    }
    v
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

/// Sets both of egui's styles (light and dark) from the palettes, whole, and what egui falls back
/// to when the system says nothing (X11 has no theme setting: light, today's look).
pub fn apply(ctx: &egui::Context) {
    for t in [Theme::Light, Theme::Dark] {
        ctx.style_mut_of(t, |s| {
            s.visuals = visuals(for_theme(t));
            s.spacing.item_spacing = egui::vec2(size::ITEM_GAP, size::ROW_GAP);
        });
    }
    ctx.options_mut(|o| o.fallback_theme = Theme::Light);
}

/// Makes egui's theme preference the user's `choice`; returns whether it changed. Called after
/// a frame is drawn: the next frame is drawn in the new theme from its first widget (a change
/// in the middle of a frame would draw its panels in one theme and its windows in the other).
pub fn follow(ctx: &egui::Context, choice: ThemeChoice) -> bool {
    let want = preference(choice);
    let changed = ctx.options(|o| o.theme_preference) != want;
    if changed {
        ctx.set_theme(want);
        ctx.request_repaint();
    }
    changed
}

/// WCAG 2's relative luminance of an opaque colour (sRGB, gamma-encoded channels).
pub fn luminance(c: Color32) -> f64 {
    let lin = |u: u8| {
        let c = u as f64 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            libm::pow((c + 0.055) / 1.055, 2.4)
        }
    };
    0.2126 * lin(c.r()) + 0.7152 * lin(c.g()) + 0.0722 * lin(c.b())
}

/// WCAG 2's contrast ratio of two opaque colours, 1 … 21.
pub fn contrast(a: Color32, b: Color32) -> f64 {
    let (la, lb) = (luminance(a), luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

/// `fg` (premultiplied, maybe translucent) drawn over the opaque `bg`.
pub fn over(fg: Color32, bg: Color32) -> Color32 {
    let a = fg.a() as u32;
    let mix = |f: u8, b: u8| (f as u32 + (b as u32 * (255 - a) + 127) / 255).min(255) as u8;
    Color32::from_rgb(
        mix(fg.r(), bg.r()),
        mix(fg.g(), bg.g()),
        mix(fg.b(), bg.b()),
    )
}

/// A text colour and the fill it is drawn on, each with its token's name.
pub type TextPair = (&'static str, Color32, &'static str, Color32);

impl Palette {
    /// Every pair of a text colour of ours and the fill the views draw it on (translucent fills
    /// over what lies under them).
    pub fn text_pairs(&self) -> Vec<TextPair> {
        let (bg, win) = (self.background, self.window);
        let mut v: Vec<TextPair> = vec![
            ("ink", self.ink, "window", win),
            ("ink", self.ink, "banner_fill", self.banner_fill),
            ("label", self.label, "background", bg),
            ("label", self.label, "window", win),
            ("label", self.label, "chart", self.chart),
            ("weak_ink", self.weak_ink, "background", bg),
            ("weak_ink", self.weak_ink, "window", win),
            ("warn", self.warn, "background", bg),
            ("info", self.info, "background", bg),
            ("notice", self.notice, "window", win),
            ("notice", self.notice, "notice_fill", self.notice_fill),
            ("push", self.push, "background", bg),
            ("text", self.text, "overlay", over(self.overlay, bg)),
            ("text", self.text, "readout", over(self.readout, bg)),
            ("text", self.text, "notice_fill", self.notice_fill),
            (
                "strong_text",
                self.strong_text,
                "notice_fill",
                self.notice_fill,
            ),
            (
                "help_ink",
                self.help_ink,
                "help_fill",
                over(self.help_fill, bg),
            ),
            (
                "help_ink",
                self.help_ink,
                "help_fill",
                over(self.help_fill, win),
            ),
            (
                "help_ink",
                self.help_ink,
                "help_sheet",
                over(self.help_sheet, bg),
            ),
            (
                "help_ink",
                self.help_ink,
                "help_sheet",
                over(self.help_sheet, win),
            ),
        ];
        for (i, c) in self.library.iter().enumerate() {
            let name = ["library[0]", "library[1]", "library[2]", "library[3]"][i];
            v.push((name, *c, "background", bg));
            v.push((name, *c, "window", win));
        }
        v
    }
}

/// Every pair of a text colour and its fill in egui's visuals `v`: each widget state's text on
/// its own fill and on the panel and window it sits on (a checkbox's or collapsing header's text
/// is on the panel), selected text on the selection, weak, strong, link, warning and error text
/// on panels and windows, text in fields.
pub fn visual_pairs(v: &egui::Visuals) -> Vec<TextPair> {
    let w = &v.widgets;
    let states = [
        ("noninteractive", &w.noninteractive),
        ("inactive", &w.inactive),
        ("hovered", &w.hovered),
        ("active", &w.active),
        ("open", &w.open),
    ];
    let mut out = Vec::new();
    let fills = [("panel_fill", v.panel_fill), ("window_fill", v.window_fill)];
    for (name, s) in states {
        let fg = s.fg_stroke.color;
        out.push((name, fg, "its weak_bg_fill", s.weak_bg_fill));
        if name != "noninteractive" {
            // A checkbox's and a radio button's box: the mark is fg on bg_fill.
            out.push((name, fg, "its bg_fill", s.bg_fill));
        }
        for (f, c) in fills {
            out.push((name, fg, f, c));
        }
    }
    out.push((
        "selection.stroke",
        v.selection.stroke.color,
        "selection.bg_fill",
        v.selection.bg_fill,
    ));
    for (f, c) in fills {
        out.push(("weak_text_color", v.weak_text_color(), f, c));
        out.push(("strong_text_color", v.strong_text_color(), f, c));
        out.push(("hyperlink_color", v.hyperlink_color, f, c));
        out.push(("warn_fg_color", v.warn_fg_color, f, c));
        out.push(("error_fg_color", v.error_fg_color, f, c));
        out.push(("selection.stroke", v.selection.stroke.color, f, c));
    }
    for (name, s) in [
        ("noninteractive", &w.noninteractive),
        ("inactive", &w.inactive),
    ] {
        out.push((
            name,
            s.fg_stroke.color,
            "text_edit_bg",
            v.text_edit_bg_color(),
        ));
        out.push((name, s.fg_stroke.color, "code_bg_color", v.code_bg_color));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// WCAG 2.x, success criterion 1.4.3 (level AA): text and images of text.
    const AA: f64 = 4.5;

    #[test]
    fn contrast_matches_wcag_reference_values() {
        assert!((contrast(Color32::BLACK, Color32::WHITE) - 21.0).abs() < 1e-9);
        assert!((contrast(Color32::WHITE, Color32::WHITE) - 1.0).abs() < 1e-9);
        // #777 on white is the classic "just fails AA" grey: 4.48:1.
        let c = contrast(Color32::from_gray(0x77), Color32::WHITE);
        assert!((c - 4.48).abs() < 0.01, "{c}");
        assert_eq!(
            over(Color32::from_black_alpha(0), Color32::WHITE),
            Color32::WHITE
        );
        assert_eq!(
            over(rgba(0, 0, 0, 255), Color32::WHITE),
            Color32::from_rgb(0, 0, 0)
        );
    }

    fn failures(pairs: &[TextPair], theme: &str) -> Vec<String> {
        pairs
            .iter()
            .filter_map(|(f, fc, b, bc)| {
                let c = contrast(over(*fc, *bc), *bc);
                (c < AA).then(|| format!("{theme}: {f} {fc:?} on {b} {bc:?}: {c:.2}:1"))
            })
            .collect()
    }

    #[test]
    fn every_text_token_meets_aa_on_its_fill_in_both_themes() {
        let mut bad = Vec::new();
        for p in [&LIGHT, &DARK] {
            bad.extend(failures(&p.text_pairs(), p.shade.name()));
        }
        assert!(bad.is_empty(), "below 4.5:1:\n{}", bad.join("\n"));
    }

    #[test]
    fn egui_visuals_in_use_meet_aa_in_both_themes() {
        let ctx = egui::Context::default();
        apply(&ctx);
        let mut bad = Vec::new();
        for t in [Theme::Light, Theme::Dark] {
            let v = &ctx.style_of(t).visuals;
            assert_eq!(*v, visuals(for_theme(t)), "egui's {t:?} style is not ours");
            bad.extend(failures(&visual_pairs(v), for_theme(t).shade.name()));
        }
        assert!(bad.is_empty(), "below 4.5:1:\n{}", bad.join("\n"));
    }

    /// The visuals of a theme hold no colour of the other: egui's own defaults of the other
    /// shade (what a half-applied theme shows) appear nowhere.
    #[test]
    fn each_theme_sets_every_colour_of_egui_visuals() {
        for p in [&LIGHT, &DARK] {
            let v = visuals(p);
            assert_eq!(v.dark_mode, p.shade == Shade::Dark);
            assert_eq!(v.panel_fill, p.background);
            assert_eq!(v.window_fill, p.window);
            let w = &v.widgets;
            for s in [
                &w.noninteractive,
                &w.inactive,
                &w.hovered,
                &w.active,
                &w.open,
            ] {
                for c in [s.bg_fill, s.weak_bg_fill, s.fg_stroke.color] {
                    let fill = c == s.bg_fill || c == s.weak_bg_fill;
                    let ok = if fill {
                        [
                            p.background,
                            p.window,
                            p.widget[0],
                            p.widget[1],
                            p.widget[2],
                        ]
                        .contains(&c)
                    } else {
                        [p.text, p.widget_text, p.strong_text].contains(&c)
                    };
                    assert!(ok, "{}: {c:?} is not one of the palette's", p.shade.name());
                }
            }
        }
    }

    #[test]
    fn the_palette_follows_egui_theme_preference() {
        let ctx = egui::Context::default();
        apply(&ctx);
        let frame = |system: Option<Theme>| {
            let input = egui::RawInput {
                system_theme: system,
                ..Default::default()
            };
            let mut seen = None;
            let _ = ctx.run_ui(input, |ui| {
                seen = Some((of(ui.ctx()).shade, ui.visuals().panel_fill));
            });
            seen.unwrap()
        };
        assert_eq!(frame(Some(Theme::Dark)), (Shade::Dark, DARK.background));
        assert_eq!(frame(Some(Theme::Light)), (Shade::Light, LIGHT.background));
        // No system theme (X11): the fallback is light.
        assert_eq!(frame(None), (Shade::Light, LIGHT.background));
        assert!(follow(&ctx, ThemeChoice::Light));
        assert!(!follow(&ctx, ThemeChoice::Light));
        assert_eq!(frame(Some(Theme::Dark)), (Shade::Light, LIGHT.background));
        assert!(follow(&ctx, ThemeChoice::Dark));
        assert_eq!(frame(Some(Theme::Light)), (Shade::Dark, DARK.background));
        assert!(follow(&ctx, ThemeChoice::System));
        assert_eq!(frame(Some(Theme::Light)), (Shade::Light, LIGHT.background));
    }
}
