//! `map.png` of a sweep (plotters, bitmap backend): for two axes a heatmap of the chosen metric
//! with a colour bar and the success boundary, for three axes one heatmap per value of the
//! third, for one axis a line plot. Cells are drawn by position on their axes (a log axis is
//! evenly spaced in the logarithm), labelled with the values.

use crate::figures::{register_font, FigureError, FONT};
use biped_core::sweep::{
    boundary_edges, inside_boundary, ramp, CellStats, Metric, Sweep, BOUNDARY_RATE,
};
use plotters::prelude::*;
use std::path::Path;

type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// What the map shows of one complete cell: the metric's value and the success rate (for the
/// boundary). A sweep of a million cells keeps only these, not the cells' aggregates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapCell {
    /// The metric's value (None: no value, e.g. no valid run).
    pub value: Option<f64>,
    /// The cell's success rate (None: no valid run).
    pub success_rate: Option<f64>,
}

impl MapCell {
    /// The map's view of a cell's aggregate.
    pub fn of(stats: &CellStats, metric: &Metric) -> Self {
        Self {
            value: metric.value(stats),
            success_rate: stats.success_rate,
        }
    }
}

/// The cells of a map, by cell index (None: runs missing).
pub type MapCells = [Option<MapCell>];

/// Width and height of the image, px.
const W: u32 = 1100;
const H: u32 = 820;
/// Colour of cells without a value (no valid run; no settled MSM before a fall).
const INVALID: RGBColor = RGBColor(190, 190, 190);
/// Colour of cells whose runs are not all in.
const MISSING: RGBColor = RGBColor(245, 245, 245);

/// Draws the map of `cells` into `path`.
pub fn write(
    path: &Path,
    sweep: &Sweep,
    cells: &MapCells,
    metric: &Metric,
) -> Result<(), FigureError> {
    register_font();
    draw(path, sweep, cells, metric).map_err(|e| FigureError::draw(path, e))
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

fn axis_title(sweep: &Sweep, k: usize) -> String {
    let p = sweep.axes()[k].param;
    if p.unit.is_empty() {
        format!("{} ({})", p.key, p.label)
    } else {
        format!("{} ({}, {})", p.key, p.label, p.unit)
    }
}

/// A number for a label: three significant digits, no trailing zeros.
fn num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    let s = if !(1e-3..1e5).contains(&a) {
        format!("{v:.2e}")
    } else {
        let digits = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    };
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn draw(path: &Path, sweep: &Sweep, cells: &MapCells, metric: &Metric) -> DrawResult {
    let root = BitMapBackend::new(path, (W, H)).into_drawing_area();
    root.fill(&WHITE)?;
    let (lo, hi) = metric.extent_of(cells.iter().flatten().filter_map(|c| c.value));
    let ok = cells
        .iter()
        .flatten()
        .filter(|c| c.success_rate.is_some_and(|r| r >= 1.0))
        .count();
    let title = format!(
        "{} · {} runs of {} s · all seeds succeed in {ok} of {} cells",
        metric.label,
        sweep.runs(),
        num(sweep.duration()),
        sweep.cells()
    );
    root.draw_text(&title, &(FONT, 20).into_font().color(&BLACK), (20, 14))?;
    root.draw_text(
        &format!(
            "base {} · success: no fall and mean MSM speed within ±{} m/s of vdes · sweep {}",
            sweep.base().base,
            num(sweep.tolerance()),
            sweep.fingerprint()
        ),
        &(FONT, 14).into_font().color(&RGBColor(80, 80, 80)),
        (20, 40),
    )?;
    let plot = (80, 80, W as i32 - 170, H as i32 - 90);
    colour_bar(
        &root,
        metric,
        lo,
        hi,
        (W as i32 - 130, 90, 24, H as i32 - 200),
    )?;
    match sweep.axes().len() {
        1 => line_plot(&root, sweep, cells, metric, plot),
        2 => heatmap(&root, sweep, cells, metric, (lo, hi), plot, None),
        _ => {
            let n3 = sweep.axes()[2].values.len();
            let cols = (n3 as f64).sqrt().ceil() as i32;
            let rows = (n3 as i32 + cols - 1) / cols;
            let (x0, y0, x1, y1) = plot;
            let pw = (x1 - x0) / cols;
            let ph = (y1 - y0) / rows;
            for k in 0..n3 {
                let (c, r) = (k as i32 % cols, k as i32 / cols);
                let rect = (
                    x0 + c * pw + 40,
                    y0 + r * ph + 24,
                    x0 + (c + 1) * pw - 8,
                    y0 + (r + 1) * ph - 46,
                );
                heatmap(&root, sweep, cells, metric, (lo, hi), rect, Some(k))?;
            }
            Ok(())
        }
    }?;
    root.present()?;
    Ok(())
}

fn colour_bar<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    metric: &Metric,
    lo: f64,
    hi: f64,
    (x, y, w, h): (i32, i32, i32, i32),
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    for i in 0..h {
        // Top is the high end of the range.
        let v = hi - (hi - lo) * i as f64 / (h - 1).max(1) as f64;
        let c = rgb(ramp(metric.position(v, lo, hi)));
        root.draw(&Rectangle::new(
            [(x, y + i), (x + w, y + i + 1)],
            c.filled(),
        ))?;
    }
    root.draw(&Rectangle::new(
        [(x, y), (x + w, y + h)],
        BLACK.stroke_width(1),
    ))?;
    let font = (FONT, 13).into_font().color(&BLACK);
    for k in 0..=4 {
        let v = hi - (hi - lo) * k as f64 / 4.0;
        let yy = y + h * k / 4;
        root.draw(&PathElement::new(vec![(x + w, yy), (x + w + 5, yy)], BLACK))?;
        root.draw_text(&num(v), &font, (x + w + 7, yy - 7))?;
    }
    let legend = (FONT, 12).into_font().color(&RGBColor(60, 60, 60));
    root.draw(&Rectangle::new(
        [(x, y + h + 16), (x + w, y + h + 30)],
        INVALID.filled(),
    ))?;
    root.draw_text("no value", &legend, (x + w + 6, y + h + 16))?;
    root.draw(&PathElement::new(
        vec![(x, y + h + 46), (x + w, y + h + 46)],
        BLACK.stroke_width(3),
    ))?;
    root.draw_text(
        &format!("success ≥ {}", num(BOUNDARY_RATE)),
        &legend,
        (x - 20, y + h + 54),
    )?;
    Ok(())
}

/// Where a heatmap's cells go: axis 0 across, axis 1 up, in the pixel rectangle given; with
/// `slice`, the cells whose third axis is at that position.
struct Grid<'a> {
    sweep: &'a Sweep,
    nx: usize,
    ny: usize,
    rect: (i32, i32, i32, i32),
    slice: Option<usize>,
}

impl Grid<'_> {
    fn cell_size(&self) -> (f64, f64) {
        let (x0, y0, x1, y1) = self.rect;
        (
            (x1 - x0) as f64 / self.nx as f64,
            (y1 - y0) as f64 / self.ny as f64,
        )
    }

    /// Pixel x of grid corner column `i` (0..=nx).
    fn px(&self, i: usize) -> i32 {
        self.rect.0 + (i as f64 * self.cell_size().0).round() as i32
    }

    /// Pixel y of grid corner row `j` (0..=ny), upwards.
    fn py(&self, j: usize) -> i32 {
        self.rect.3 - (j as f64 * self.cell_size().1).round() as i32
    }

    fn cell(&self, i: usize, j: usize) -> usize {
        let mut idx = vec![i, j];
        if let Some(k) = self.slice {
            idx.push(k);
        }
        self.sweep.cell_at(&idx)
    }
}

/// A heatmap of two axes (of a slice of three): the cells, the success boundary, the labels.
fn heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    sweep: &Sweep,
    cells: &MapCells,
    metric: &Metric,
    range: (f64, f64),
    rect: (i32, i32, i32, i32),
    slice: Option<usize>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let g = Grid {
        sweep,
        nx: sweep.axes()[0].values.len(),
        ny: sweep.axes()[1].values.len(),
        rect,
        slice,
    };
    fill_cells(root, &g, cells, metric, range)?;
    let (x0, y0, x1, y1) = rect;
    root.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))?;
    let inside = |i, j| cells[g.cell(i, j)].is_some_and(|c| inside_boundary(c.success_rate));
    let thick = BLACK.stroke_width(3);
    for e in boundary_edges(g.nx, g.ny, inside) {
        let [(xa, ya), (xb, yb)] = e.corners();
        root.draw(&PathElement::new(
            vec![(g.px(xa), g.py(ya)), (g.px(xb), g.py(yb))],
            thick,
        ))?;
    }
    grid_labels(root, &g)
}

/// The cells of a heatmap, coloured by the metric, with the value written where it fits.
fn fill_cells<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    g: &Grid,
    cells: &MapCells,
    metric: &Metric,
    (lo, hi): (f64, f64),
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (cw, ch) = g.cell_size();
    let value_font = (FONT, 13).into_font().color(&RGBColor(30, 30, 30));
    for i in 0..g.nx {
        for j in 0..g.ny {
            let rect = [(g.px(i), g.py(j + 1)), (g.px(i + 1), g.py(j))];
            let Some(c) = cells[g.cell(i, j)] else {
                root.draw(&Rectangle::new(rect, MISSING.filled()))?;
                continue;
            };
            let Some(v) = c.value else {
                root.draw(&Rectangle::new(rect, INVALID.filled()))?;
                root.draw(&PathElement::new(
                    vec![rect[0], rect[1]],
                    RGBColor(120, 120, 120),
                ))?;
                continue;
            };
            root.draw(&Rectangle::new(
                rect,
                rgb(ramp(metric.position(v, lo, hi))).filled(),
            ))?;
            let t = num(v);
            let tw = 7 * t.chars().count() as i32;
            if cw >= tw as f64 + 6.0 && ch >= 18.0 {
                let cx = (rect[0].0 + rect[1].0) / 2;
                let cy = (rect[0].1 + rect[1].1) / 2;
                root.draw_text(&t, &value_font, (cx - tw / 2, cy - 7))?;
            }
        }
    }
    Ok(())
}

/// A heatmap's tick labels (at most about 12 per axis), axis titles and slice title.
fn grid_labels<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    g: &Grid,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (x0, y0, x1, y1) = g.rect;
    let sweep = g.sweep;
    let font = (FONT, 12).into_font().color(&BLACK);
    let step_x = g.nx.div_ceil(12).max(1);
    for i in (0..g.nx).step_by(step_x) {
        let x = (g.px(i) + g.px(i + 1)) / 2;
        let t = num_label(&sweep.axes()[0].label(i));
        root.draw_text(
            &t,
            &font,
            (x - 4 * t.chars().count() as i32 / 2 - 4, y1 + 6),
        )?;
    }
    let step_y = g.ny.div_ceil(12).max(1);
    for j in (0..g.ny).step_by(step_y) {
        let y = (g.py(j) + g.py(j + 1)) / 2;
        let t = num_label(&sweep.axes()[1].label(j));
        root.draw_text(&t, &font, (x0 - 8 - 7 * t.chars().count() as i32, y - 6))?;
    }
    let axis_font = (FONT, 15).into_font().color(&BLACK);
    root.draw_text(
        &axis_title(sweep, 0),
        &axis_font,
        ((x0 + x1) / 2 - 80, y1 + 26),
    )?;
    let ylabel = axis_title(sweep, 1);
    root.draw_text(
        &ylabel,
        &axis_font.transform(FontTransform::Rotate270),
        (x0 - 66, (y0 + y1) / 2 + 4 * ylabel.chars().count() as i32),
    )?;
    if let Some(k) = g.slice {
        let a = &sweep.axes()[2];
        root.draw_text(
            &format!("{} = {}", a.param.key, num_label(&a.label(k))),
            &(FONT, 14).into_font().color(&BLACK),
            (x0, y0 - 20),
        )?;
    }
    Ok(())
}

/// A value label: numbers shortened, names as they are.
fn num_label(t: &str) -> String {
    match t.parse::<f64>() {
        Ok(v) => num(v),
        Err(_) => t.to_string(),
    }
}

fn line_plot<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    sweep: &Sweep,
    cells: &MapCells,
    metric: &Metric,
    (x0, y0, x1, y1): (i32, i32, i32, i32),
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let axis = &sweep.axes()[0];
    let n = axis.values.len();
    let pts: Vec<(usize, Option<f64>, Option<f64>)> = (0..n)
        .map(|i| {
            let c = cells[i];
            (i, c.and_then(|c| c.value), c.and_then(|c| c.success_rate))
        })
        .collect();
    let (mut lo, mut hi) = metric.range.unwrap_or_else(|| {
        pts.iter()
            .filter_map(|p| p.1)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            })
    });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if hi <= lo {
        (lo, hi) = (lo - 0.5 * lo.abs().max(1e-9), hi + 0.5 * hi.abs().max(1e-9));
    }
    let pad = 0.05 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    let px = |i: usize| x0 + ((i as f64 + 0.5) / n as f64 * (x1 - x0) as f64).round() as i32;
    let py = |v: f64| y1 - ((v - lo) / (hi - lo) * (y1 - y0) as f64).round() as i32;
    root.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))?;
    let font = (FONT, 12).into_font().color(&BLACK);
    for k in 0..=5 {
        let v = lo + (hi - lo) * k as f64 / 5.0;
        let y = py(v);
        root.draw(&PathElement::new(
            vec![(x0, y), (x1, y)],
            RGBColor(225, 225, 225),
        ))?;
        let t = num(v);
        root.draw_text(&t, &font, (x0 - 8 - 7 * t.chars().count() as i32, y - 6))?;
    }
    let line: Vec<(i32, i32)> = pts
        .iter()
        .filter_map(|(i, v, _)| v.map(|v| (px(*i), py(v))))
        .collect();
    root.draw(&PathElement::new(
        line,
        RGBColor(40, 90, 200).stroke_width(2),
    ))?;
    let (clo, chi) = metric.extent_of(cells.iter().flatten().filter_map(|c| c.value));
    for (i, v, rate) in &pts {
        let Some(v) = v else { continue };
        let c = rgb(ramp(metric.position(*v, clo, chi)));
        let inside = inside_boundary(*rate);
        root.draw(&Circle::new((px(*i), py(*v)), 6, c.filled()))?;
        root.draw(&Circle::new(
            (px(*i), py(*v)),
            7,
            BLACK.stroke_width(if inside { 3 } else { 1 }),
        ))?;
    }
    let step = n.div_ceil(12).max(1);
    for i in (0..n).step_by(step) {
        let t = num_label(&axis.label(i));
        root.draw_text(&t, &font, (px(i) - 4 * t.chars().count() as i32, y1 + 6))?;
    }
    let axis_font = (FONT, 15).into_font().color(&BLACK);
    root.draw_text(
        &axis_title(sweep, 0),
        &axis_font,
        ((x0 + x1) / 2 - 80, y1 + 26),
    )?;
    root.draw_text(
        &format!(
            "markers coloured by the metric; thick ring: success rate ≥ {}",
            num(BOUNDARY_RATE)
        ),
        &(FONT, 12).into_font().color(&RGBColor(80, 80, 80)),
        (x0, y0 - 18),
    )?;
    Ok(())
}
