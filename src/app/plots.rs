//! The live plots (egui_plot), drawn straight from the history buffers over a time window; their
//! time axes are linked so zooming one zooms all. A pinned comparison run is drawn beside the
//! current one, in grey.

use super::history::{History, Series};
use eframe::egui::{self, Color32};
use egui_plot::{HLine, Legend, Line, LineStyle, Plot, PlotPoints, PlotUi, VLine};

fn line<'a>(name: &str, pts: &'a [egui_plot::PlotPoint], color: Color32) -> Line<'a> {
    Line::new(name.to_string(), PlotPoints::Borrowed(pts))
        .color(color)
        .width(1.2)
}

fn bound(name: &str, y: f64, color: Color32) -> HLine {
    HLine::new(name.to_string(), y)
        .color(color)
        .style(LineStyle::dashed_dense())
        .width(1.0)
}

/// Bounds drawn on the plots.
pub struct Limits {
    /// Clip of the desired force, N.
    pub f_clip: [f64; 2],
    /// Actuator limit, N·m.
    pub torque_limit: f64,
}

/// Which part of the run the plots show.
#[derive(Clone, Copy, Debug)]
pub struct Span {
    /// First and last time shown, s.
    pub t: (f64, f64),
    /// The time being viewed, marked with a vertical line (when it is not the newest sample).
    pub cursor: Option<f64>,
}

/// Colour of the compared run (A).
const GHOST: Color32 = Color32::from_rgb(150, 150, 150);

/// A's curve of a series, in grey, named "A: …".
fn ghost_line<'a>(
    p: &mut PlotUi<'a>,
    ghost: Option<&'a History>,
    name: &str,
    pick: fn(&History) -> &Series,
    span: Span,
) {
    if let Some(g) = ghost {
        p.line(line(
            &format!("A: {name}"),
            pick(g).range(span.t.0, span.t.1),
            GHOST,
        ));
    }
}

/// The time being viewed, as a vertical line.
fn cursor(p: &mut PlotUi<'_>, span: Span) {
    if let Some(t) = span.cursor {
        p.vline(
            VLine::new("", t)
                .color(Color32::from_rgb(90, 90, 90))
                .width(1.0),
        );
    }
}

/// Draws the plots stacked in the available width, each `height` points tall, over `span`;
/// `ghost` is the pinned run A, drawn under the current one.
pub fn show<'a>(
    ui: &mut egui::Ui,
    h: &'a History,
    ghost: Option<&'a History>,
    lim: &Limits,
    height: f32,
    span: Span,
) {
    let group = egui::Id::unique("time axis");
    let base = |id: &str, y_label: &str| {
        Plot::new(id.to_string())
            .height(height)
            .link_axis(group, [true, false])
            .legend(Legend::default().position(egui_plot::Corner::LeftTop))
            .y_axis_label(y_label.to_string())
            .allow_scroll(false)
            .show_background(false)
            .auto_bounds([true, true])
    };
    let (t0, t1) = span.t;
    let w = move |s: &'a Series| -> &'a [egui_plot::PlotPoint] { s.range(t0, t1) };
    let a = move |p: &mut PlotUi<'a>, name: &str, pick: fn(&History) -> &Series| {
        ghost_line(p, ghost, name, pick, span)
    };
    let cursor = move |p: &mut PlotUi<'_>| cursor(p, span);
    let (f_clip, torque_limit) = (lim.f_clip, lim.torque_limit);
    let blue = Color32::from_rgb(40, 110, 220);
    let red = Color32::from_rgb(220, 50, 40);
    let grey = Color32::from_gray(140);
    base("torso", "θtor (rad)").show(ui, move |p| {
        a(p, "torso angle", |g| &g.torso);
        p.line(line("torso angle", w(&h.torso), blue));
        cursor(p);
    });
    base("hip", "y_hip (m)").show(ui, move |p| {
        a(p, "hip height", |g| &g.y_hip);
        p.line(line("hip height", w(&h.y_hip), blue));
        p.line(line("desired", w(&h.y_des), red).style(LineStyle::dashed_dense()));
        cursor(p);
    });
    base("fy", "F_y (N)").show(ui, move |p| {
        a(p, "F_y support", |g| &g.fy);
        p.line(line("F_y support", w(&h.fy), blue));
        p.line(line("F_y des (eq. 23)", w(&h.f_des), red));
        let clip = format!("F_des clip {:.0} / {:.0} N", f_clip[0], f_clip[1]);
        p.hline(bound(&clip, f_clip[0], grey));
        p.hline(bound("", f_clip[1], grey));
        cursor(p);
    });
    base("fx", "F_x (N)").show(ui, move |p| {
        a(p, "F_x support", |g| &g.fx);
        p.line(line("F_x support", w(&h.fx), blue));
        p.line(line("±μ F_y", w(&h.fx_max), red).style(LineStyle::dashed_dense()));
        p.line(line("", w(&h.fx_min), red).style(LineStyle::dashed_dense()));
        p.line(line(
            "push on the torso, x",
            w(&h.f_ext),
            Color32::from_rgb(200, 0, 160),
        ));
        cursor(p);
    });
    let colors = [
        Color32::from_rgb(40, 110, 220),
        Color32::from_rgb(20, 160, 90),
        Color32::from_rgb(230, 120, 20),
        Color32::from_rgb(160, 60, 180),
    ];
    let names = ["hip R", "knee R", "hip L", "knee L"];
    base("tau", "τ (N·m)")
        .x_axis_label("time (s)")
        .show(ui, move |p| {
            a(p, "hip R", |g| &g.tau[0]);
            for i in 0..4 {
                p.line(line(names[i], w(&h.tau[i]), colors[i]));
            }
            p.hline(bound("±τ_max", torque_limit, grey));
            p.hline(bound("", -torque_limit, grey));
            cursor(p);
        });
}
