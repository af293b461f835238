//! The plot area: a strip with the views' tabs and the plot switches, then the five live plots
//! of the time view sharing the area's height, their time axes linked (zoom or pan one, all
//! follow; the time labels are on the lowest).
//!
//! egui_plot does the axes, their labels (with units), and the interaction (pan, zoom,
//! double-click back to following the data); the tick positions are ours ([`super::ticks`]), so
//! every axis carries at least two labels at any height and zoom. The lines and the grid are
//! drawn by our renderer ([`crate::render::traces`]) in each plot's data area: far cheaper in
//! software rendering than egui's feathered polylines, and the same to look at.

use super::super::report::PlotReport;
use super::super::theme::{self, Palette};
use super::super::Screen;
use super::ticks::{self, MIN_LABEL_PX, MIN_TIME_LABEL_PX};
use crate::app::session::driver::Driver;
use crate::app::session::plot_buffers::{PlotBuffers as History, PlotPoint, Series, WINDOW_S};
use crate::app::session::view::PlotView;
use crate::app::tuner::Tuner;
use crate::render::{self, geometry::Mesh, traces, Layer};
use eframe::egui::{self, Color32, FontId, Pos2, Rect, RichText};
use egui_plot::{AxisHints, GridInput, GridMark, Plot};
use std::cell::RefCell;
use std::sync::Arc;

/// The plots' ids, top to bottom.
pub const IDS: [&str; 5] = ["torso", "hip", "fy", "fx", "tau"];
/// Their short names, for the switches.
const SHORT: [&str; 5] = ["θtor", "y_hip", "F_y", "F_x", "τ"];
/// Height of the time axis' labels under the lowest plot, points.
const TIME_AXIS_H: f32 = 18.0;
/// Least height of one plot, points.
const MIN_PLOT_H: f32 = 60.0;
/// Width of every plot's value axis, points: wider than any tick label it shows (so the axis
/// never changes width as the values change, and the five plots' time axes line up).
const Y_AXIS_W: f32 = 64.0;
/// Font of tick labels and legends.
const SMALL: f32 = 11.0;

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

impl Span {
    /// The plots' window: the last [`WINDOW_S`] up to the time viewed, with up to a quarter of it
    /// after that time when a past sample is viewed (the cursor marks it); the first window
    /// while the run is shorter.
    pub fn of(d: &Driver) -> Self {
        let t = d.walker().time();
        let ahead = (d.head().time() - t).clamp(0.0, 0.25 * WINDOW_S);
        let end = (t + ahead).max(WINDOW_S);
        Self {
            t: (end - WINDOW_S, end),
            cursor: d.scrubbed().then_some(t),
        }
    }
}

/// How a series is drawn.
#[derive(Clone, Copy, PartialEq)]
enum Style {
    Solid,
    Thin,
}

struct Trace<'a> {
    name: std::borrow::Cow<'a, str>,
    pts: std::borrow::Cow<'a, [PlotPoint]>,
    color: Color32,
    style: Style,
}

struct Rule {
    name: String,
    y: f64,
}

struct Def<'a> {
    id: &'static str,
    y_label: &'static str,
    unit: &'static str,
    /// The least value span an auto-scaled axis shows (a flat line is not blown up).
    min_span: f64,
    traces: Vec<Trace<'a>>,
    rules: Vec<Rule>,
}

fn solid<'a>(
    name: impl Into<std::borrow::Cow<'a, str>>,
    s: &'a Series,
    color: Color32,
    span: Span,
) -> Trace<'a> {
    Trace {
        name: name.into(),
        pts: std::borrow::Cow::Borrowed(s.range(span.t.0, span.t.1)),
        color,
        style: Style::Solid,
    }
}

/// A series that mostly holds still (a set point), cut to the samples where it changes.
fn steps<'a>(name: &'static str, s: &'a Series, color: Color32, span: Span) -> Trace<'a> {
    let name = std::borrow::Cow::Borrowed(name);
    let pts = s.range(span.t.0, span.t.1);
    let mut out: Vec<PlotPoint> = Vec::new();
    for (i, p) in pts.iter().enumerate() {
        let changes = i == 0
            || i + 1 == pts.len()
            || pts[i - 1].y != p.y
            || pts.get(i + 1).is_some_and(|n| n.y != p.y);
        if changes {
            out.push(*p);
        }
    }
    Trace {
        name,
        pts: std::borrow::Cow::Owned(out),
        color,
        style: Style::Thin,
    }
}

/// Which series of a run's plots.
type Pick = fn(&History) -> &Series;

/// The series of each plot that a compared run (A, the library's) is drawn with, thin, under
/// the current run's.
const GHOSTED: [(&str, Pick); 5] = [
    ("torso angle", |h| &h.torso),
    ("hip height", |h| &h.y_hip),
    ("F_y support", |h| &h.fy),
    ("F_x support", |h| &h.fx),
    ("hip R", |h| &h.tau[0]),
];

/// A compared run's curves: its name, plot buffers and colour.
pub struct Ghost<'a> {
    /// "A", or the library run's name.
    pub name: &'a str,
    /// Its plot buffers.
    pub plots: &'a History,
    /// Its curves' colour.
    pub color: Color32,
}

/// The five plots over `span`, with the curves of every compared run in `ghosts`, in `pal`'s
/// colours.
fn defs<'a>(
    h: &'a History,
    ghosts: &[Ghost<'a>],
    lim: &Limits,
    span: Span,
    pal: &Palette,
) -> [Def<'a>; 5] {
    let mut d = plain_defs(h, lim, span, pal);
    for g in ghosts.iter().rev() {
        for (def, (name, pick)) in d.iter_mut().zip(GHOSTED) {
            def.traces.insert(
                0,
                Trace {
                    style: Style::Thin,
                    ..solid(format!("{}: {name}", g.name), pick(g.plots), g.color, span)
                },
            );
        }
    }
    d
}

fn plain_defs<'a>(h: &'a History, lim: &Limits, span: Span, pal: &Palette) -> [Def<'a>; 5] {
    let tau_colors = pal.series;
    let (blue, red, push_c) = (pal.series[0], pal.reference, pal.push);
    let tau_names = ["hip R", "knee R", "hip L", "knee L"];
    [
        Def {
            id: IDS[0],
            y_label: "θtor (rad)",
            unit: "rad",
            min_span: 0.002,
            traces: vec![solid("torso angle", &h.torso, blue, span)],
            rules: vec![],
        },
        Def {
            id: IDS[1],
            y_label: "y_hip (m)",
            unit: "m",
            min_span: 0.01,
            traces: vec![
                solid("hip height", &h.y_hip, blue, span),
                steps("desired", &h.y_des, red, span),
            ],
            rules: vec![],
        },
        Def {
            id: IDS[2],
            y_label: "F_y (N)",
            unit: "N",
            min_span: 100.0,
            traces: vec![
                solid("F_y support", &h.fy, blue, span),
                solid("F_des (eq. 23)", &h.f_des, red, span),
            ],
            rules: vec![
                Rule {
                    name: format!("F_des clip {:.0} / {:.0} N", lim.f_clip[0], lim.f_clip[1]),
                    y: lim.f_clip[0],
                },
                Rule {
                    name: String::new(),
                    y: lim.f_clip[1],
                },
            ],
        },
        Def {
            id: IDS[3],
            y_label: "F_x (N)",
            unit: "N",
            min_span: 100.0,
            traces: {
                let mut v = vec![
                    solid("F_x support", &h.fx, blue, span),
                    Trace {
                        style: Style::Thin,
                        ..solid("±μ F_y", &h.fx_max, red, span)
                    },
                    Trace {
                        style: Style::Thin,
                        ..solid("", &h.fx_min, red, span)
                    },
                ];
                // The push only where there is one in view: a zero line over F_x hides it.
                let push = solid("push on the torso, x", &h.f_ext, push_c, span);
                if push.pts.iter().any(|p| p.y != 0.0) {
                    v.push(push);
                }
                v
            },
            rules: vec![],
        },
        Def {
            id: IDS[4],
            y_label: "τ (N·m)",
            unit: "N·m",
            min_span: 10.0,
            traces: (0..4)
                .map(|i| solid(tau_names[i], &h.tau[i], tau_colors[i], span))
                .collect(),
            rules: vec![
                Rule {
                    name: "±τ_max".into(),
                    y: lim.torque_limit,
                },
                Rule {
                    name: String::new(),
                    y: -lim.torque_limit,
                },
            ],
        },
    ]
}

/// egui_plot's grid input gives value per point times the grid spacing (8 points by default).
const GRID_SPACING_MIN: f64 = 8.0;

/// Tick marks for an axis, from egui_plot's grid input: our 1-2-5 steps.
fn marks(input: &GridInput, min_px: f64) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    let per_px = input.base_step_size / GRID_SPACING_MIN;
    if !(per_px > 0.0 && per_px.is_finite()) {
        return Vec::new();
    }
    let px = (hi - lo) / per_px;
    let step = ticks::step_for(lo, hi, px, min_px);
    ticks::marks(lo, hi, step)
        .map(|value| GridMark {
            value,
            step_size: step,
        })
        .collect()
}

/// A plot's legend, laid out: its box and swatches (drawn with the plot's lines), and its text.
struct Legend {
    rect: Rect,
    swatches: Vec<(Pos2, Color32, bool)>,
    texts: Vec<(Pos2, Arc<egui::Galley>)>,
}

/// Where one plot goes.
#[derive(Clone, Copy)]
struct Slot {
    height: f32,
    last: bool,
    follow: [f64; 2],
    group: egui::Id,
}

impl Screen {
    /// The plot area (inside its resizable panel).
    pub fn plot_area_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner) {
        let width = ui.available_width();
        ui.set_max_width(width);
        ui.horizontal_wrapped(|ui| {
            for v in PlotView::ALL {
                ui.selectable_value(&mut t.view.plot_view, *v, RichText::new(v.title()).strong());
            }
            ui.separator();
            for (i, name) in SHORT.iter().enumerate() {
                ui.toggle_value(&mut t.view.plots_on[i], *name)
                    .on_hover_text("Show or hide this plot (the others take its room)");
            }
            ui.separator();
            ui.label(RichText::new("(?)").small().weak()).on_hover_text(
                "Drag a plot to pan (the time axes move together), Ctrl+wheel to zoom, \
                 double-click to follow the data again; hover to read the values.",
            );
        });
        match t.view.plot_view {
            PlotView::Time => self.time_plots_ui(ui, t),
        }
    }

    fn time_plots_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner) {
        let lim = Limits {
            f_clip: t.driver.walker().ctrl.params.height.f_clip,
            torque_limit: t.driver.walker().sim.params.torque_limit,
        };
        let span = Span::of(&t.driver);
        let shown: Vec<usize> = (0..IDS.len()).filter(|&i| t.view.plots_on[i]).collect();
        if shown.is_empty() {
            ui.label("All plots are switched off: switch one on above.");
            return;
        }
        let gap = ui.spacing().item_spacing.y;
        let n = shown.len() as f32;
        let each = (ui.available_height() - TIME_AXIS_H - gap * (n - 1.0)) / n;
        if each >= MIN_PLOT_H {
            self.stack_ui(ui, t, &shown, each, span, &lim);
        } else {
            // A window too short for every plot: they keep a readable height and scroll, with
            // the scroll bar always in view.
            egui::ScrollArea::vertical()
                .scroll_bar_visibility(egui::scroll_area::ScrollBarVisibility::AlwaysVisible)
                .auto_shrink([false, false])
                .show(ui, |ui| {
                    self.stack_ui(ui, t, &shown, MIN_PLOT_H, span, &lim)
                });
        }
    }

    fn stack_ui(
        &mut self,
        ui: &mut egui::Ui,
        t: &mut Tuner,
        shown: &[usize],
        each: f32,
        span: Span,
        lim: &Limits,
    ) {
        let pal = theme::of(ui.ctx());
        let mut ghosts: Vec<Ghost> = t
            .driver
            .pinned()
            .map(|p| Ghost {
                name: "A",
                plots: &p.plots,
                color: pal.ghost,
            })
            .into_iter()
            .collect();
        for (n, (i, p)) in t.library.shown().enumerate() {
            ghosts.push(Ghost {
                name: &t.library.entries()[i].name,
                plots: &p.plots,
                color: pal.library[n % pal.library.len()],
            });
        }
        let defs = defs(t.driver.plots(), &ghosts, lim, span, pal);
        let follow = [span.t.0, span.t.1];
        let group = egui::Id::unique("time axis");
        let mut hover_t = None;
        let mut laid = Vec::new();
        for (k, &index) in shown.iter().enumerate() {
            let last = k + 1 == shown.len();
            let slot = Slot {
                height: each + if last { TIME_AXIS_H } else { 0.0 },
                last,
                follow,
                group,
            };
            let (report, hovered, view) = self.one_plot_ui(ui, &defs[index], &slot);
            hover_t = hover_t.or(hovered);
            laid.push((index, report.frame, view, hovered.is_some()));
            self.report.plots.push(report);
        }
        // Every plot's grid, lines and legend box in one mesh, one draw: each draw costs in
        // software rendering, and splits egui's batches around it.
        let area = laid
            .iter()
            .fold(Rect::NOTHING, |r, (_, f, _, _)| r.union(*f));
        let mut mesh = Mesh::new([0.5 * area.width() as f64, 0.5 * area.height() as f64], 1.0);
        let mut legends = Vec::new();
        for (index, frame, mut view, here) in laid {
            view.origin = [
                (frame.left() - area.left()) as f64,
                (area.bottom() - frame.bottom()) as f64,
            ];
            let legend = self.legend(ui, &defs[index], frame, pal);
            let at = (area, span.cursor);
            self.draw_lines(&mut mesh, &defs[index], &view, &legend, at, pal);
            legends.push((index, frame, view, legend, here));
        }
        if let Some(renderer) = &self.renderer {
            let size = [area.width(), area.height()];
            renderer.paint(
                ui,
                area,
                render::Callback {
                    layer: Layer::plot(0),
                    uniforms: mesh.uniforms(size),
                    vertices: Arc::new(mesh.vertices),
                },
            );
        }
        for (index, frame, view, legend, here) in legends {
            let painter = ui.painter_at(frame);
            for (pos, g) in legend.texts {
                painter.galley(pos, g, ui.visuals().text_color());
            }
            if let (Some(ht), true) = (self.hover_time, here) {
                self.readout(ui, &defs[index], frame, &view, ht);
            }
        }
        self.hover_time = hover_t;
    }

    /// Lays out one plot (egui_plot: axes, labels, interaction); returns what it drew, the time
    /// under the pointer, and the view its lines are to be drawn in.
    fn one_plot_ui(
        &self,
        ui: &mut egui::Ui,
        def: &Def<'_>,
        slot: &Slot,
    ) -> (PlotReport, Option<f64>, traces::View) {
        let Slot {
            height,
            last,
            follow,
            group,
        } = *slot;
        // The auto-scaled value range: every series and rule, rounded out to whole ticks.
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for t in &def.traces {
            for p in t.pts.iter() {
                if p.y.is_finite() {
                    lo = lo.min(p.y);
                    hi = hi.max(p.y);
                }
            }
        }
        for r in &def.rules {
            lo = lo.min(r.y);
            hi = hi.max(r.y);
        }
        let data_h = (height - if last { TIME_AXIS_H } else { 0.0 }).max(10.0) as f64;
        let (lo, hi) = ticks::auto_range(lo, hi, def.min_span, data_h);
        let y_labels = RefCell::new(Vec::new());
        let x_labels = RefCell::new(Vec::new());
        let font = FontId::proportional(SMALL);
        let y_axis = AxisHints::new_y()
            .label(def.y_label)
            .tick_label_font(font.clone())
            .label_spacing(1.0..=2.0)
            .min_thickness(Y_AXIS_W)
            .formatter(|m, _| {
                let s = ticks::label(m.value, m.step_size);
                y_labels.borrow_mut().push(s.clone());
                s
            });
        let x_axes = if last {
            vec![AxisHints::new_x()
                .label("time (s)")
                .tick_label_font(font.clone())
                .label_spacing(1.0..=2.0)
                .formatter(|m, _| {
                    let s = ticks::label(m.value, m.step_size);
                    x_labels.borrow_mut().push(s.clone());
                    s
                })]
        } else {
            Vec::new()
        };
        let resp = Plot::new(def.id)
            .height(height)
            .width(ui.available_width())
            .link_axis(group, [true, false])
            .show_grid(false)
            .show_background(false)
            .show_crosshair(false)
            .show_x(false)
            .show_y(false)
            .allow_scroll(false)
            .allow_zoom(true)
            .allow_drag(true)
            .set_margin_fraction(egui::Vec2::ZERO)
            .include_x(follow[0])
            .include_x(follow[1])
            .include_y(lo)
            .include_y(hi)
            .auto_bounds([true, true])
            .custom_y_axes(vec![y_axis])
            .custom_x_axes(x_axes)
            .x_grid_spacer(|input| marks(&input, MIN_TIME_LABEL_PX))
            .y_grid_spacer(|input| marks(&input, MIN_LABEL_PX))
            .show(ui, |p| p.auto_bounds());
        let t = resp.transform;
        let frame = *t.frame();
        let b = t.bounds();
        let view = traces::View {
            x: [b.min()[0], b.max()[0]],
            y: [b.min()[1], b.max()[1]],
            size: [frame.width() as f64, frame.height() as f64],
            origin: [0.0, 0.0],
        };
        let hovered = resp
            .response
            .hover_pos()
            .filter(|p| frame.contains(*p))
            .map(|p| t.value_from_position(p).x);
        let report = PlotReport {
            id: def.id,
            y_label: def.y_label.to_string(),
            frame,
            rect: resp.response.rect,
            x_range: view.x,
            y_range: view.y,
            y_ticks: y_labels.into_inner(),
            x_ticks: x_labels.into_inner(),
            auto_y: resp.inner.y,
        };
        (report, hovered, view)
    }

    /// Grid, rules, series and legend box of one plot, into the plot area's mesh (`area` in
    /// points; the plot's `view` has its origin in it).
    fn draw_lines(
        &self,
        mesh: &mut Mesh,
        def: &Def<'_>,
        view: &traces::View,
        legend: &Legend,
        (area, cursor): (Rect, Option<f64>),
        pal: &Palette,
    ) {
        let ystep = ticks::step_for(view.y[0], view.y[1], view.size[1], MIN_LABEL_PX);
        for y in ticks::marks(view.y[0], view.y[1], ystep) {
            let c = if y == 0.0 { pal.zero } else { pal.grid };
            traces::hline(mesh, view, y, 1.0, None, c);
        }
        let xstep = ticks::step_for(view.x[0], view.x[1], view.size[0], MIN_TIME_LABEL_PX);
        for x in ticks::marks(view.x[0], view.x[1], xstep) {
            traces::vline(mesh, view, x, 1.0, pal.grid);
        }
        for r in &def.rules {
            traces::hline(mesh, view, r.y, 1.0, Some((9.0, 6.0)), pal.bound);
        }
        for tr in &def.traces {
            let w = if tr.style == Style::Thin { 1.0 } else { 1.5 };
            traces::trace(mesh, &tr.pts, |p| [p.x, p.y], view, w, tr.color);
        }
        if let Some(ht) = self.hover_time {
            traces::vline(mesh, view, ht, 1.0, pal.cursor);
        }
        if let Some(t) = cursor {
            traces::vline(mesh, view, t, 1.5, pal.cursor);
        }
        // The legend's box and swatches, over the lines (points from the area's bottom-left).
        let local = |p: Pos2| [(p.x - area.left()) as f64, (area.bottom() - p.y) as f64];
        if legend.rect.is_positive() {
            let r = legend.rect;
            mesh.rect(local(r.left_top()), local(r.right_bottom()), pal.overlay);
        }
        for (p, color, dashed) in &legend.swatches {
            let a = local(*p);
            if *dashed {
                mesh.rect([a[0], a[1] - 1.0], [a[0] + 5.0, a[1] + 1.0], *color);
                mesh.rect([a[0] + 9.0, a[1] - 1.0], [a[0] + 14.0, a[1] + 1.0], *color);
            } else {
                mesh.rect([a[0], a[1] - 1.0], [a[0] + 14.0, a[1] + 1.0], *color);
            }
        }
    }

    /// The plot's legend, one line at the top of its data area: its box and swatches go into
    /// the plot's mesh (drawn by our renderer over the lines), its text is egui's.
    fn legend(&self, ui: &egui::Ui, def: &Def<'_>, frame: Rect, pal: &Palette) -> Legend {
        let font = FontId::proportional(SMALL);
        let mut items: Vec<(String, Color32, bool)> = def
            .traces
            .iter()
            .filter(|t| !t.name.is_empty())
            .map(|t| (t.name.to_string(), t.color, false))
            .collect();
        items.extend(
            def.rules
                .iter()
                .filter(|r| !r.name.is_empty())
                .map(|r| (r.name.clone(), pal.bound, true)),
        );
        let ink = ui.visuals().text_color();
        let mut legend = Legend {
            rect: Rect::NOTHING,
            swatches: Vec::new(),
            texts: Vec::new(),
        };
        let h = SMALL + 5.0;
        let top = frame.top() + 2.0;
        let y = top + 0.5 * h;
        let mut x = frame.left() + 8.0;
        for (name, color, dashed) in items {
            let g = ui.painter().layout_no_wrap(name, font.clone(), ink);
            if x + 18.0 + g.size().x > frame.right() - 4.0 {
                break;
            }
            legend.swatches.push((Pos2::new(x, y), color, dashed));
            x += 18.0;
            let w = g.size().x;
            legend.texts.push((Pos2::new(x, y - 0.5 * g.size().y), g));
            x += w + 8.0;
        }
        legend.rect = Rect::from_min_max(
            Pos2::new(frame.left() + 4.0, top),
            Pos2::new(x - 4.0, top + h),
        );
        legend
    }

    /// The values at the hovered time: a small box in the plot under the pointer, a line in
    /// the others.
    fn readout(&self, ui: &egui::Ui, def: &Def<'_>, frame: Rect, view: &traces::View, t: f64) {
        let mut lines = vec![format!("t = {t:.3} s")];
        for tr in def.traces.iter().filter(|t| !t.name.is_empty()) {
            let pts = &tr.pts;
            let i = pts.partition_point(|p| p.x < t);
            let near = [i.checked_sub(1), Some(i)]
                .into_iter()
                .flatten()
                .filter_map(|j| pts.get(j))
                .min_by(|a, b| (a.x - t).abs().total_cmp(&(b.x - t).abs()));
            if let Some(p) = near {
                lines.push(format!("{}: {:.5} {}", tr.name, p.y, def.unit));
            }
        }
        let painter = ui.painter_at(frame);
        let g = painter.layout_no_wrap(
            lines.join("\n"),
            FontId::monospace(SMALL),
            ui.visuals().text_color(),
        );
        let px = frame.left() + ((t - view.x[0]) / (view.x[1] - view.x[0]) * view.size[0]) as f32;
        let size = g.size() + egui::vec2(8.0, 6.0);
        let x = if px + 8.0 + size.x < frame.right() {
            px + 8.0
        } else {
            px - 8.0 - size.x
        };
        let r = Rect::from_min_size(Pos2::new(x, frame.top() + 2.0), size);
        painter.rect_filled(r, 3.0, theme::of(ui.ctx()).readout);
        painter.rect_stroke(
            r,
            3.0,
            egui::Stroke::new(1.0, theme::of(ui.ctx()).outline),
            egui::StrokeKind::Inside,
        );
        painter.galley(r.min + egui::vec2(4.0, 3.0), g, ui.visuals().text_color());
    }
}
