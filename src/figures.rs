//! The paper's Figures 5–11, regenerated from a walk's samples as PNG or SVG files (plotters'
//! bitmap and SVG backends, with the bundled DejaVu Sans so the output does not depend on system fonts). A
//! comparison draws a second run under the first, in grey.

use biped_core::metrics::{Summary, FY_BOUND};
use biped_core::sample::Sample;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

pub(crate) const FONT: &str = "sans-serif";
const W: u32 = 1100;
const H: u32 = 620;

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        // A bundled, valid TrueType file; failure here would be a build defect.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, bytes);
    });
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Why a figure (of a run, an analysis or a sweep's map) was not written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// A walk too short to plot.
    #[error("too few samples to draw figures")]
    TooFewSamples,
    /// Drawing or encoding the PNG failed (plotters' message: a full disk, a missing folder).
    #[error("{}: {message}", path.display())]
    Draw {
        /// The figure's file.
        path: PathBuf,
        /// What plotters said.
        message: String,
    },
}

impl FigureError {
    /// The failure of drawing into `path`. Plotters' error is boxed and not `Send`, so its
    /// message is what is kept.
    pub(crate) fn draw(path: &Path, e: Box<dyn std::error::Error>) -> Self {
        FigureError::Draw {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    }
}
/// The whole canvas of a figure, on any of plotters' backends (bitmap for PNG, SVG).
type Root<DB> = DrawingArea<DB, Shift>;
/// A polyline of plot coordinates.
type Path2 = Vec<(f64, f64)>;

/// A second run drawn under the first (a comparison): grey, labelled.
pub struct Overlay<'a> {
    /// Its samples, in time order.
    pub samples: &'a [Sample],
    /// Its name in the legends ("A").
    pub label: String,
}

/// What the figures need besides the samples.
pub struct FigureInput<'a> {
    /// Samples of the walk, in time order.
    pub samples: &'a [Sample],
    /// Its summary.
    pub summary: Summary,
    /// Desired hip height, m.
    pub y_des: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Clip of F_des, N.
    pub f_clip: [f64; 2],
    /// Actuator limit, N·m.
    pub torque_limit: f64,
    /// One line naming the preset.
    pub title: String,
    /// The run it is compared with, if any.
    pub other: Option<Overlay<'a>>,
}

/// Colour of the compared run.
const OTHER: RGBColor = RGBColor(150, 150, 150);

impl FigureInput<'_> {
    /// The compared run's samples between the times of `s`'s first and last (all of them when
    /// `s` is the whole walk), or none.
    fn other_over(&self, s: &[Sample]) -> &[Sample] {
        let Some(o) = &self.other else {
            return &[];
        };
        let (t0, t1) = (s[0].time, s[s.len() - 1].time);
        let a = o.samples.partition_point(|x| x.time < t0);
        let b = o.samples.partition_point(|x| x.time <= t1);
        &o.samples[a..b.max(a)]
    }

    /// "B: " for legends of the main run in a comparison.
    fn main_label(&self, what: &str) -> String {
        match &self.other {
            Some(_) => format!("B: {what}"),
            None => what.to_string(),
        }
    }

    /// "A: " for legends of the compared run.
    fn other_label(&self, what: &str) -> String {
        match &self.other {
            Some(o) => format!("{}: {what}", o.label),
            None => what.to_string(),
        }
    }
}

/// A legend entry's line in `c`.
fn key(c: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
}

/// File names of the figures, in paper order.
pub const FILES: &[&str] = &[
    "fig5_phase_plane.png",
    "fig6_torso_angle.png",
    "fig7_hip_height.png",
    "fig8_vertical_force.png",
    "fig9_horizontal_force.png",
    "fig10_swing_foot.png",
    "fig11_torques_right_leg.png",
];

/// The same figures' names as SVG (`--figures svg`).
pub const SVG_FILES: &[&str] = &[
    "fig5_phase_plane.svg",
    "fig6_torso_angle.svg",
    "fig7_hip_height.svg",
    "fig8_vertical_force.svg",
    "fig9_horizontal_force.svg",
    "fig10_swing_foot.svg",
    "fig11_torques_right_leg.svg",
];

/// The file formats of the figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Bitmaps (the default).
    Png,
    /// Vector graphics, for papers and slides.
    Svg,
}

/// Writes every figure into `dir` as PNG; returns the paths written.
pub fn write_all(dir: &Path, input: &FigureInput) -> Result<Vec<String>, FigureError> {
    write_as(dir, input, Format::Png)
}

/// Writes every figure into `dir` in `format` (the PNG names, with `.svg` for SVG); returns
/// the paths written.
pub fn write_as(
    dir: &Path,
    input: &FigureInput,
    format: Format,
) -> Result<Vec<String>, FigureError> {
    register_font();
    if input.samples.len() < 2 {
        return Err(FigureError::TooFewSamples);
    }
    let mut out = Vec::new();
    for (i, name) in FILES.iter().enumerate() {
        let path = match format {
            Format::Png => dir.join(name),
            Format::Svg => dir.join(name).with_extension("svg"),
        };
        let drawn = match format {
            Format::Png => draw(
                i,
                &BitMapBackend::new(&path, (W, H)).into_drawing_area(),
                input,
            ),
            Format::Svg => draw(
                i,
                &SVGBackend::new(&path, (W, H)).into_drawing_area(),
                input,
            ),
        };
        drawn.map_err(|e| FigureError::draw(&path, e))?;
        out.push(path.display().to_string());
    }
    Ok(out)
}

/// Figure `i` of [`FILES`] on `root`.
fn draw<DB: DrawingBackend>(i: usize, root: &Root<DB>, f: &FigureInput) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    match i {
        0 => fig5(root, f),
        1 => fig6(root, f),
        2 => fig7(root, f),
        3 => fig8(root, f),
        4 => fig9(root, f),
        5 => fig10(root, f),
        _ => fig11(root, f),
    }?;
    root.present()?;
    Ok(())
}

fn range(vals: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = (hi - lo).max(1e-9);
    (lo - pad * span, hi + pad * span)
}

/// A window of about `len` seconds in the middle of the walk (Figures 8–10 show parts, as the
/// paper does "for clearance purposes").
fn window(s: &[Sample], len: f64) -> &[Sample] {
    let t_end = s.last().map(|x| x.time).unwrap_or(0.0);
    let t0 = (0.5 * t_end - 0.5 * len).max(0.0);
    let a = s.partition_point(|x| x.time < t0);
    let b = s.partition_point(|x| x.time < t0 + len);
    if b > a + 1 {
        &s[a..b]
    } else {
        s
    }
}

/// One support phase near the middle of the walk: from a step start to the next.
fn one_step(s: &[Sample]) -> &[Sample] {
    let mid = s.len() / 2;
    let starts: Vec<usize> = s
        .iter()
        .enumerate()
        .filter(|(_, x)| x.ctrl.new_step)
        .map(|(i, _)| i)
        .collect();
    for w in starts.windows(2) {
        if w[0] >= mid && w[1] > w[0] + 5 {
            return &s[w[0]..w[1]];
        }
    }
    window(s, 0.4)
}

macro_rules! chart {
    ($root:expr, $caption:expr, $x:expr, $y:expr, $xl:expr, $yl:expr) => {{
        let mut c = ChartBuilder::on($root)
            .caption($caption, (FONT, 24))
            .margin(16)
            .x_label_area_size(52)
            .y_label_area_size(80)
            .build_cartesian_2d($x.0..$x.1, $y.0..$y.1)?;
        c.configure_mesh()
            .x_desc($xl)
            .y_desc($yl)
            .label_style((FONT, 16))
            .axis_desc_style((FONT, 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        c
    }};
}

macro_rules! legend {
    ($c:expr) => {
        $c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 16))
            .draw()?
    };
}

fn fig5<DB: DrawingBackend>(root: &Root<DB>, f: &FigureInput) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let s = f.samples;
    let o = f.other_over(s);
    // The true motion: hip relative to the support foot, hip velocity in the world.
    let px = |x: &Sample| x.hip_world[0] - x.q[0];
    let xr = range(s.iter().chain(o).map(px), 0.05);
    let yr = range(s.iter().chain(o).map(|x| x.hip_vel[0]), 0.05);
    let mut c = chart!(
        root,
        format!(
            "Fig. 5 — phase plane of the hip's horizontal motion ({})",
            f.title
        ),
        xr,
        yr,
        "x_hip relative to the support foot (m)",
        "hip horizontal velocity (m/s)"
    );
    // One polyline per support phase: x_hip jumps back at each role exchange.
    for (i, seg) in support_phases(o, px).into_iter().enumerate() {
        let series = c.draw_series(LineSeries::new(seg, OTHER.stroke_width(1)))?;
        if i == 0 {
            series
                .label(f.other_label("limit cycle"))
                .legend(key(OTHER));
        }
    }
    let mut seg: Vec<(f64, f64)> = Vec::new();
    let mut first = true;
    for x in s {
        if seg
            .last()
            .is_some_and(|l: &(f64, f64)| (px(x) - l.0).abs() > 0.05)
        {
            let series = c.draw_series(LineSeries::new(seg.drain(..), BLUE.stroke_width(1)))?;
            if first {
                series.label(f.main_label("limit cycle")).legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2))
                });
                first = false;
            }
        }
        seg.push((px(x), x.hip_vel[0]));
    }
    c.draw_series(LineSeries::new(seg, BLUE.stroke_width(1)))?;
    let (a, b) = (&s[0], &s[s.len() - 1]);
    c.draw_series(std::iter::once(TriangleMarker::new(
        (px(a), a.hip_vel[0]),
        9,
        RED.filled(),
    )))?
    .label("initial state")
    .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, RED.filled()));
    c.draw_series(std::iter::once(Circle::new(
        (px(b), b.hip_vel[0]),
        7,
        GREEN.stroke_width(3),
    )))?
    .label("final state")
    .legend(|(x, y)| Circle::new((x + 10, y), 5, GREEN.stroke_width(2)));
    legend!(c);
    Ok(())
}

/// The phase-plane polylines of `s`, one per support phase.
fn support_phases(s: &[Sample], px: impl Fn(&Sample) -> f64) -> Vec<Path2> {
    let mut out: Vec<Path2> = vec![Vec::new()];
    for x in s {
        let jump = out
            .last()
            .and_then(|g| g.last())
            .is_some_and(|l| (px(x) - l.0).abs() > 0.05);
        if jump {
            out.push(Vec::new());
        }
        if let Some(g) = out.last_mut() {
            g.push((px(x), x.hip_vel[0]));
        }
    }
    out.retain(|g| !g.is_empty());
    out
}

fn time_axis(s: &[Sample]) -> (f64, f64) {
    (s[0].time, s[s.len() - 1].time.max(s[0].time + 1e-3))
}

fn fig6<DB: DrawingBackend>(root: &Root<DB>, f: &FigureInput) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let s = f.samples;
    let o = f.other_over(s);
    let yr = range(s.iter().chain(o).map(|x| x.torso), 0.08);
    let mut c = chart!(
        root,
        format!(
            "Fig. 6 — torso posture angle (max |θ| {:.4} rad, last 5 s {:.4} rad)",
            f.summary.torso_max_abs_rad, f.summary.torso_max_abs_recent_rad
        ),
        time_axis(s),
        yr,
        "time (s)",
        "θ_tor (rad)"
    );
    if !o.is_empty() {
        c.draw_series(LineSeries::new(o.iter().map(|x| (x.time, x.torso)), OTHER))?
            .label(f.other_label("θ_tor"))
            .legend(key(OTHER));
    }
    c.draw_series(LineSeries::new(s.iter().map(|x| (x.time, x.torso)), BLUE))?
        .label(f.main_label("θ_tor"))
        .legend(key(BLUE));
    if !o.is_empty() {
        legend!(c);
    }
    Ok(())
}

fn fig7<DB: DrawingBackend>(root: &Root<DB>, f: &FigureInput) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let s = f.samples;
    let o = f.other_over(s);
    let yr = range(
        s.iter()
            .chain(o)
            .map(|x| x.ctrl.hip[1])
            .chain(std::iter::once(f.y_des)),
        0.08,
    );
    let mut c = chart!(
        root,
        "Fig. 7 — hip height with respect to the support foot",
        time_axis(s),
        yr,
        "time (s)",
        "y_hip (m)"
    );
    if !o.is_empty() {
        c.draw_series(LineSeries::new(
            o.iter().map(|x| (x.time, x.ctrl.hip[1])),
            OTHER,
        ))?
        .label(f.other_label("y_hip"))
        .legend(key(OTHER));
    }
    c.draw_series(LineSeries::new(
        s.iter().map(|x| (x.time, x.ctrl.hip[1])),
        BLUE,
    ))?
    .label(f.main_label("y_hip"))
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    let (t0, t1) = time_axis(s);
    c.draw_series(DashedLineSeries::new(
        vec![(t0, f.y_des), (t1, f.y_des)],
        6,
        4,
        RED.into(),
    ))?
    .label("y_hip^des")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    legend!(c);
    Ok(())
}

fn fig8<DB: DrawingBackend>(root: &Root<DB>, f: &FigureInput) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let s = window(f.samples, 2.0);
    let o = f.other_over(s);
    let yr = range(
        s.iter()
            .chain(o)
            .flat_map(|x| [x.f_st[1], x.ctrl.f_des])
            .chain([0.0, FY_BOUND]),
        0.05,
    );
    let mut c = chart!(
        root,
        format!(
            "Fig. 8 — vertical contact force control (peak over the walk {:.0} N)",
            f.summary.fy_max_n
        ),
        time_axis(s),
        yr,
        "time (s)",
        "vertical force on the support foot (N)"
    );
    if !o.is_empty() {
        c.draw_series(LineSeries::new(
            o.iter().map(|x| (x.time, x.f_st[1])),
            OTHER,
        ))?
        .label(f.other_label("F_c,y"))
        .legend(key(OTHER));
    }
    c.draw_series(LineSeries::new(s.iter().map(|x| (x.time, x.f_st[1])), BLUE))?
        .label(f.main_label("F_c,y (contact model)"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    c.draw_series(LineSeries::new(
        s.iter().map(|x| (x.time, x.ctrl.f_des)),
        RED.stroke_width(2),
    ))?
    .label("F_c,y^des (eq. 23, clipped)")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    let (t0, t1) = time_axis(s);
    for (v, col) in [
        (f.f_clip[0], BLACK.mix(0.6)),
        (f.f_clip[1], BLACK.mix(0.6)),
        (FY_BOUND, MAGENTA.mix(0.8)),
    ] {
        c.draw_series(DashedLineSeries::new(
            vec![(t0, v), (t1, v)],
            6,
            4,
            col.into(),
        ))?;
    }
    legend!(c);
    Ok(())
}

fn fig9<DB: DrawingBackend>(root: &Root<DB>, f: &FigureInput) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let s = one_step(f.samples);
    let o = f.other_over(s);
    let yr = range(
        s.iter()
            .flat_map(|x| [x.f_st[0], f.mu * x.f_st[1], -f.mu * x.f_st[1]])
            .chain(o.iter().map(|x| x.f_st[0])),
        0.05,
    );
    let mut c = chart!(
        root,
        "Fig. 9 — horizontal contact force in a typical single support phase",
        time_axis(s),
        yr,
        "time (s)",
        "horizontal force on the support foot (N)"
    );
    if !o.is_empty() {
        c.draw_series(LineSeries::new(
            o.iter().map(|x| (x.time, x.f_st[0])),
            OTHER.stroke_width(2),
        ))?
        .label(f.other_label("F_c,x"))
        .legend(key(OTHER));
    }
    c.draw_series(LineSeries::new(
        s.iter().map(|x| (x.time, x.f_st[0])),
        BLUE.stroke_width(2),
    ))?
    .label(f.main_label("F_c,x"))
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    for sign in [1.0, -1.0] {
        c.draw_series(DashedLineSeries::new(
            s.iter().map(|x| (x.time, sign * f.mu * x.f_st[1])),
            6,
            4,
            RED.into(),
        ))?
        .label(if sign > 0.0 { "±μ F_c,y" } else { "" })
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    }
    legend!(c);
    Ok(())
}

fn fig10<DB: DrawingBackend>(root: &Root<DB>, f: &FigureInput) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let s = window(f.samples, 2.0);
    let o = f.other_over(s);
    let xr = range(
        s.iter()
            .flat_map(|x| [x.ctrl.swing_des[0], x.ctrl.swing_act[0]])
            .chain(o.iter().map(|x| x.ctrl.swing_act[0])),
        0.05,
    );
    let yr = range(
        s.iter()
            .flat_map(|x| [x.ctrl.swing_des[1], x.ctrl.swing_act[1]])
            .chain(o.iter().map(|x| x.ctrl.swing_act[1])),
        0.08,
    );
    let mut c = chart!(
        root,
        "Fig. 10 — trajectories of the swing foot with respect to the hip",
        xr,
        yr,
        "x (m, forward)",
        "y (m, up)"
    );
    // One path per support phase.
    let mut other: Vec<Path2> = vec![Vec::new()];
    for x in o {
        if x.ctrl.new_step && !other.last().is_some_and(|g| g.is_empty()) {
            other.push(Vec::new());
        }
        if let Some(g) = other.last_mut() {
            g.push((x.ctrl.swing_act[0], x.ctrl.swing_act[1]));
        }
    }
    for (i, g) in other.into_iter().filter(|g| !g.is_empty()).enumerate() {
        let a = c.draw_series(LineSeries::new(g, OTHER))?;
        if i == 0 {
            a.label(f.other_label("actual")).legend(key(OTHER));
        }
    }
    let mut segs: Vec<(Path2, Path2)> = vec![(Vec::new(), Vec::new())];
    for x in s {
        if x.ctrl.new_step && !segs.last().is_some_and(|g| g.0.is_empty()) {
            segs.push((Vec::new(), Vec::new()));
        }
        if let Some(g) = segs.last_mut() {
            g.0.push((x.ctrl.swing_des[0], x.ctrl.swing_des[1]));
            g.1.push((x.ctrl.swing_act[0], x.ctrl.swing_act[1]));
        }
    }
    for (i, (des, act)) in segs.into_iter().enumerate() {
        let a = c.draw_series(LineSeries::new(act, BLUE))?;
        if i == 0 {
            a.label(f.main_label("actual"))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
        }
        let d = c.draw_series(DashedLineSeries::new(des, 5, 4, RED.into()))?;
        if i == 0 {
            d.label("desired, eqs. 14–15")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        }
    }
    legend!(c);
    Ok(())
}

fn fig11<DB: DrawingBackend>(root: &Root<DB>, f: &FigureInput) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let s = window(f.samples, 2.0);
    let o = f.other_over(s);
    let lim = f.torque_limit;
    let mut c = chart!(
        root,
        "Fig. 11 — actuation torque of each joint of the right leg",
        time_axis(s),
        (-1.1 * lim, 1.1 * lim),
        "time (s)",
        "torque (N·m)"
    );
    if !o.is_empty() {
        let light = RGBColor(200, 200, 200);
        c.draw_series(LineSeries::new(
            o.iter().map(|x| (x.time, x.torques.hip[0])),
            OTHER,
        ))?
        .label(f.other_label("right hip"))
        .legend(key(OTHER));
        c.draw_series(LineSeries::new(
            o.iter().map(|x| (x.time, x.torques.knee[0])),
            light,
        ))?
        .label(f.other_label("right knee"))
        .legend(key(light));
    }
    c.draw_series(LineSeries::new(
        s.iter().map(|x| (x.time, x.torques.hip[0])),
        BLUE,
    ))?
    .label(f.main_label("right hip"))
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    c.draw_series(LineSeries::new(
        s.iter().map(|x| (x.time, x.torques.knee[0])),
        GREEN.stroke_width(1),
    ))?
    .label(f.main_label("right knee"))
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREEN));
    let (t0, t1) = time_axis(s);
    for v in [lim, -lim] {
        c.draw_series(DashedLineSeries::new(
            vec![(t0, v), (t1, v)],
            6,
            4,
            RED.into(),
        ))?;
    }
    legend!(c);
    Ok(())
}
