//! Figures of the analyses (plotters, bitmap backend, the bundled font): push recovery's bars,
//! the return map at the MSM with its fixed point, the Floquet multipliers in the unit circle,
//! and the ground study's maps over K_n × D_n.

use crate::figures::{register_font, FigureError, FONT};
use biped_core::analysis::ground::{GroundCell, GroundSummary, SENSIBLE_PENETRATION_M};
use biped_core::analysis::push::PushReport;
use biped_core::analysis::stability::StabilityReport;
use biped_core::metrics::FY_BOUND;
use plotters::prelude::*;
use std::path::Path;

type DrawResult = Result<(), Box<dyn std::error::Error>>;

const FORWARD: RGBColor = RGBColor(31, 119, 180);
const BACKWARD: RGBColor = RGBColor(230, 120, 20);
const GREY: RGBColor = RGBColor(150, 150, 150);

fn finish(path: &Path, r: DrawResult) -> Result<(), FigureError> {
    r.map_err(|e| FigureError::draw(path, e))
}

/// Bars of the largest forward (up) and backward (down) push survived at each phase.
pub fn push(path: &Path, r: &PushReport) -> Result<(), FigureError> {
    register_font();
    finish(path, draw_push(path, r))
}

fn draw_push(path: &Path, r: &PushReport) -> DrawResult {
    let root = BitMapBackend::new(path, (1100, 650)).into_drawing_area();
    root.fill(&WHITE)?;
    let n = r.phases.len();
    let top = r
        .phases
        .iter()
        .map(|p| p.max_forward_ns.max(p.max_backward_ns))
        .fold(10.0, f64::max)
        * 1.15;
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!(
                "Largest push survived: {} s at the torso COM, {:.1} kg walker",
                r.options.duration_s, r.mass_kg
            ),
            (FONT, 24),
        )
        .margin(16)
        .x_label_area_size(52)
        .y_label_area_size(80)
        .right_y_label_area_size(80)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), -top..top)?
        .set_secondary_coord(
            -0.5..(n as f64 - 0.5),
            (-top / r.mass_kg)..(top / r.mass_kg),
        );
    let phases: Vec<f64> = r.phases.iter().map(|p| p.phase).collect();
    c.configure_mesh()
        .x_desc("phase of the step (0 = touchdown)")
        .y_desc("impulse (N·s): forward up, backward down")
        .x_labels(n)
        .x_label_formatter(&|x| {
            let i = x.round() as usize;
            phases.get(i).map_or(String::new(), |p| format!("{p:.3}"))
        })
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    c.configure_secondary_axes()
        .y_desc("speed change of the whole walker (m/s)")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .draw()?;
    for (i, p) in r.phases.iter().enumerate() {
        let x = i as f64;
        c.draw_series(std::iter::once(Rectangle::new(
            [(x - 0.3, 0.0), (x + 0.3, p.max_forward_ns)],
            FORWARD.filled(),
        )))?;
        c.draw_series(std::iter::once(Rectangle::new(
            [(x - 0.3, -p.max_backward_ns), (x + 0.3, 0.0)],
            BACKWARD.filled(),
        )))?;
        for (v, y) in [
            (p.max_forward_ns, p.max_forward_ns + 0.03 * top),
            (p.max_backward_ns, -p.max_backward_ns - 0.08 * top),
        ] {
            c.draw_series(std::iter::once(Text::new(
                format!("{v}"),
                (x - 0.2, y),
                (FONT, 15).into_font(),
            )))?;
        }
    }
    c.draw_series(std::iter::once(PathElement::new(
        vec![(-0.5, 0.0), (n as f64 - 0.5, 0.0)],
        BLACK.stroke_width(1),
    )))?;
    root.draw_text(
        &format!(
            "survived: no fall for {} s after the push and every MSM speed of the last {} s within ±{} m/s of the walk's own · {}",
            r.options.walk_after_s, r.options.settled_window_s, r.options.tolerance_mps, short(&r.preset)
        ),
        &(FONT, 14).into_font().color(&BLACK),
        (20, 626),
    )?;
    root.present()?;
    Ok(())
}

fn short(s: &str) -> String {
    if s.chars().count() > 70 {
        format!("{}…", s.chars().take(70).collect::<String>())
    } else {
        s.to_string()
    }
}

/// The return map of the MSM speed, v_n → v_{n+1}: the walk's own steps, the map along the
/// MSM speed from the fixed point, the identity, the fixed point and the basin.
pub fn return_map(path: &Path, r: &StabilityReport) -> Result<(), FigureError> {
    register_font();
    finish(path, draw_return_map(path, r))
}

fn draw_return_map(path: &Path, r: &StabilityReport) -> DrawResult {
    let root = BitMapBackend::new(path, (900, 860)).into_drawing_area();
    root.fill(&WHITE)?;
    let walk: Vec<(f64, f64)> = r
        .walk_msm_speeds_mps
        .windows(2)
        .map(|w| (w[0], w[1]))
        .collect();
    let (lo, hi, pad) = speed_range(r, &walk);
    let title = if r.periodic {
        "Return map at the MSM: hip speed of step n → n+1"
    } else {
        "Step-to-step map at the MSM (rough terrain: no fixed point)"
    };
    let mut c = ChartBuilder::on(&root)
        .caption(title, (FONT, 22))
        .margin(16)
        .x_label_area_size(52)
        .y_label_area_size(80)
        .build_cartesian_2d(lo..hi, lo..hi)?;
    c.configure_mesh()
        .x_desc("MSM speed of step n (m/s)")
        .y_desc("MSM speed of step n+1 (m/s)")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    c.draw_series(LineSeries::new(
        vec![(lo, lo), (hi, hi)],
        GREY.stroke_width(1),
    ))?
    .label("v_{n+1} = v_n")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREY.stroke_width(1)));
    if !r.return_map.is_empty() {
        c.draw_series(LineSeries::new(
            r.return_map.iter().map(|p| (p[0], p[1])),
            FORWARD.stroke_width(2),
        ))?
        .label("map from the fixed point with the MSM speed changed")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], FORWARD.stroke_width(2)));
    }
    let nw = walk.len().max(1) as f64;
    c.draw_series(walk.iter().enumerate().map(|(i, p)| {
        let t = i as f64 / nw;
        let shade = (200.0 * (1.0 - t)) as u8;
        Circle::new(*p, 4, RGBColor(shade, shade, shade).filled())
    }))?
    .label("the walk from the initial state (light: early steps)")
    .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.filled()));
    gait_marks(&mut c, r, (lo, hi, pad))?;
    c.configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 15))
        .draw()?;
    root.draw_text(
        &short(&r.preset),
        &(FONT, 14).into_font().color(&BLACK),
        (20, 836),
    )?;
    root.present()?;
    Ok(())
}

/// The speeds the return map shows, padded: `(lo, hi, pad)`, m/s.
fn speed_range(r: &StabilityReport, walk: &[(f64, f64)]) -> (f64, f64, f64) {
    let mut vals: Vec<f64> = walk.iter().flat_map(|p| [p.0, p.1]).collect();
    vals.extend(r.return_map.iter().flat_map(|p| [p[0], p[1]]));
    if let Some(f) = &r.fixed_point {
        vals.push(f.msm_speed_mps);
    }
    let (mut lo, mut hi) = vals
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(0.01);
    (lo - pad, hi + pad, pad)
}

/// The return map's marks of the gait: the basin along the MSM speed, the fixed point and the
/// 2-step cycle, where the report has them.
fn gait_marks(c: &mut Chart, r: &StabilityReport, (lo, hi, pad): (f64, f64, f64)) -> DrawResult {
    if let Some([a, b]) = r.basin_msm_speed_mps {
        c.draw_series(std::iter::once(PathElement::new(
            vec![(a.max(lo), lo + 0.3 * pad), (b.min(hi), lo + 0.3 * pad)],
            RGBColor(44, 160, 44).stroke_width(6),
        )))?
        .label(format!("basin along the MSM speed: {a:.3} … {b:.3} m/s"))
        .legend(|(x, y)| {
            PathElement::new(
                vec![(x, y), (x + 20, y)],
                RGBColor(44, 160, 44).stroke_width(6),
            )
        });
    }
    if let Some(f) = &r.fixed_point {
        let v = f.msm_speed_mps;
        c.draw_series(std::iter::once(Cross::new((v, v), 9, RED.stroke_width(3))))?
            .label(format!("fixed point {v:.4} m/s"))
            .legend(|(x, y)| Cross::new((x + 10, y), 6, RED.stroke_width(3)));
    }
    if let Some(t) = r.two_step.as_ref().and_then(|t| t.fixed_points.as_ref()) {
        let (a, b) = (t[0].msm_speed_mps, t[1].msm_speed_mps);
        c.draw_series(
            [(a, b), (b, a)]
                .into_iter()
                .map(|p| TriangleMarker::new(p, 8, RGBColor(148, 103, 189).filled())),
        )?
        .label(format!("2-step cycle {a:.3} ↔ {b:.3} m/s"))
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, RGBColor(148, 103, 189).filled()));
    }
    Ok(())
}

/// The Floquet multipliers in the complex plane with the unit circle.
pub fn floquet(path: &Path, r: &StabilityReport) -> Result<(), FigureError> {
    register_font();
    finish(path, draw_floquet(path, r))
}

fn draw_floquet(path: &Path, r: &StabilityReport) -> DrawResult {
    let root = BitMapBackend::new(path, (820, 820)).into_drawing_area();
    root.fill(&WHITE)?;
    let two: &[_] = r
        .two_step
        .as_ref()
        .map_or(&[][..], |t| t.floquet.as_slice());
    let reach = r
        .floquet
        .iter()
        .chain(two)
        .map(|m| m.abs)
        .fold(1.0, f64::max)
        * 1.1;
    let mut c = ChartBuilder::on(&root)
        .caption("Floquet multipliers of the step-to-step map", (FONT, 22))
        .margin(16)
        .x_label_area_size(52)
        .y_label_area_size(70)
        .build_cartesian_2d(-reach..reach, -reach..reach)?;
    c.configure_mesh()
        .x_desc("real part")
        .y_desc("imaginary part")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let circle: Vec<(f64, f64)> = (0..=360)
        .map(|k| {
            let a = k as f64 * std::f64::consts::PI / 180.0;
            (a.cos(), a.sin())
        })
        .collect();
    c.draw_series(LineSeries::new(circle, BLACK.stroke_width(1)))?
        .label("unit circle")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
    if !r.floquet.is_empty() {
        c.draw_series(
            r.floquet
                .iter()
                .map(|m| Circle::new((m.re, m.im), 6, FORWARD.filled())),
        )?
        .label(format!(
            "1-step map ({} of them; largest |λ| = {:.3})",
            r.floquet.len(),
            r.spectral_radius.unwrap_or(f64::NAN)
        ))
        .legend(|(x, y)| Circle::new((x + 10, y), 5, FORWARD.filled()));
    }
    if !two.is_empty() {
        c.draw_series(
            two.iter()
                .map(|m| TriangleMarker::new((m.re, m.im), 7, BACKWARD.filled())),
        )?
        .label("2-step map (the limp)")
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 5, BACKWARD.filled()));
    }
    c.configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 15))
        .draw()?;
    root.present()?;
    Ok(())
}

/// Two maps over K_n × D_n: the peak vertical force of each walk (outlined where the whole
/// table is met) and the landing restitution (outlined where the ground is sensible), with the
/// static penetration under the K_n axis.
pub fn ground(path: &Path, s: &GroundSummary, cells: &[GroundCell]) -> Result<(), FigureError> {
    register_font();
    finish(path, draw_ground(path, s, cells))
}

/// A blue-white-red ramp over `t` in [0, 1].
fn diverging(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let (a, b, c) = (
        (49.0, 54.0, 149.0),
        (247.0, 247.0, 247.0),
        (165.0, 0.0, 38.0),
    );
    let mix = |p: (f64, f64, f64), q: (f64, f64, f64), u: f64| {
        RGBColor(
            (p.0 + (q.0 - p.0) * u) as u8,
            (p.1 + (q.1 - p.1) * u) as u8,
            (p.2 + (q.2 - p.2) * u) as u8,
        )
    };
    if t < 0.5 {
        mix(a, b, 2.0 * t)
    } else {
        mix(b, c, 2.0 * t - 1.0)
    }
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;
type Chart<'a, 'b> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<Ranged, Ranged>>;
type Ranged = plotters::coord::types::RangedCoordf64;

/// The ground study's grid: its cells (K_n-major) with the values along each axis.
struct GroundGrid<'a> {
    summary: &'a GroundSummary,
    cells: &'a [GroundCell],
    ks: Vec<f64>,
    ds: Vec<f64>,
}

/// The two maps of the ground figure.
#[derive(Clone, Copy, PartialEq)]
enum GroundPanel {
    Force,
    Restitution,
}

fn draw_ground(path: &Path, s: &GroundSummary, cells: &[GroundCell]) -> DrawResult {
    let root = BitMapBackend::new(path, (1700, 860)).into_drawing_area();
    root.fill(&WHITE)?;
    let (nk, nd) = (s.grid.kn.2 as usize, s.grid.dn.2 as usize);
    let grid = GroundGrid {
        summary: s,
        cells,
        ks: (0..nk).map(|i| cells[i * nd].kn).collect(),
        ds: (0..nd).map(|j| cells[j].dn).collect(),
    };
    root.draw_text(
        &format!(
            "The ground behind section 4's \"< 2000 N\" — {} grounds (K_t = K_n, D_t = D_n), 20-s walks of {}",
            cells.len(),
            short(&s.base)
        ),
        &(FONT, 20).into_font().color(&BLACK),
        (20, 10),
    )?;
    root.draw_text(
        &format!(
            "{} · circle: the base's ground (K_n = {:.1e}, D_n = {:.1e})",
            s.outcome, s.base_kn, s.base_dn
        ),
        &(FONT, 14).into_font().color(&BLACK),
        (20, 836),
    )?;
    let (left, right) = root.margin(36, 30, 0, 0).split_horizontally(850);
    ground_panel(&left, GroundPanel::Force, &grid)?;
    ground_panel(&right, GroundPanel::Restitution, &grid)?;
    root.present()?;
    Ok(())
}

/// A grid value as `1e6` or `2.5e6`.
fn exponent_label(v: f64) -> String {
    let e = v.log10().floor();
    let m = v / 10f64.powf(e);
    if (m - 1.0).abs() < 1e-6 {
        format!("1e{e}")
    } else {
        format!("{m:.1}e{e}")
    }
}

/// One map over K_n × D_n with its cells and marks.
fn ground_panel(area: &Area, panel: GroundPanel, g: &GroundGrid) -> DrawResult {
    let caption = match panel {
        GroundPanel::Force => {
            "peak vertical force (kN); thick outline: the whole section-4 table met"
        }
        GroundPanel::Restitution => {
            "landing restitution; thick outline: sensible (≤ 5 mm static penetration, restitution ≤ 0.5)"
        }
    };
    let (nk, nd) = (g.ks.len(), g.ds.len());
    let mut c = ChartBuilder::on(area)
        .caption(caption, (FONT, 15))
        .margin(10)
        .x_label_area_size(78)
        .y_label_area_size(86)
        .build_cartesian_2d(-0.5..(nk as f64 - 0.5), -0.5..(nd as f64 - 0.5))?;
    c.configure_mesh()
        .disable_mesh()
        .x_labels(nk)
        .y_labels(nd)
        .x_label_formatter(&|x| {
            g.ks.get(x.round() as usize)
                .map_or(String::new(), |k| exponent_label(*k))
        })
        .y_label_formatter(&|y| {
            g.ds.get(y.round() as usize)
                .map_or(String::new(), |d| exponent_label(*d))
        })
        .x_desc("K_n (N/m^1.5); below: static penetration (mm)")
        .y_desc("D_n (N·s/m^1.5)")
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 16))
        .draw()?;
    for (idx, cell) in g.cells.iter().enumerate() {
        let at = ((idx / nd) as f64, (idx % nd) as f64);
        ground_cell(&mut c, panel, at, cell)?;
    }
    ground_marks(area, &mut c, g)
}

/// One cell of a ground map at grid position `(i, j)`: its colour, outline and number.
fn ground_cell(
    c: &mut Chart,
    panel: GroundPanel,
    (i, j): (f64, f64),
    cell: &GroundCell,
) -> DrawResult {
    let force = panel == GroundPanel::Force;
    let rect = [(i - 0.5, j - 0.5), (i + 0.5, j + 0.5)];
    let sm = cell.summary.as_ref();
    let fell = sm.is_none_or(|s| s.fell);
    let (fill, text) = if force {
        match sm {
            Some(s) if !s.fell => (
                diverging(0.5 + 0.5 * ((s.fy_max_n / FY_BOUND).log2() / 2.0)),
                format!("{:.1}", s.fy_max_n / 1e3),
            ),
            _ => (RGBColor(190, 190, 190), "fell".to_string()),
        }
    } else {
        let e = cell.impact.restitution;
        (diverging(e), format!("{e:.2}"))
    };
    c.draw_series(std::iter::once(Rectangle::new(rect, fill.filled())))?;
    let outline = if force {
        cell.table.as_ref().is_some_and(|t| t.all)
    } else {
        cell.sensible
    };
    if outline {
        c.draw_series(std::iter::once(Rectangle::new(
            [(i - 0.46, j - 0.46), (i + 0.46, j + 0.46)],
            BLACK.stroke_width(3),
        )))?;
    }
    let colour = if force && fell { GREY } else { BLACK };
    c.draw_series(std::iter::once(Text::new(
        text,
        (i - 0.3, j + 0.15),
        (FONT, 12).into_font().color(&colour),
    )))?;
    Ok(())
}

/// A ground map's marks: each column's static penetration under its K_n label, the base's
/// ground as a circle, and the penetration limit of "sensible" as a line between columns.
fn ground_marks(area: &Area, c: &mut Chart, g: &GroundGrid) -> DrawResult {
    let (s, cells) = (g.summary, g.cells);
    let (nk, nd) = (g.ks.len(), g.ds.len());
    for i in 0..nk {
        let (px, py) = c.backend_coord(&(i as f64, -0.5));
        area.draw_text(
            &format!("{:.1}", cells[i * nd].penetration_mm),
            &(FONT, 12).into_font().color(&RGBColor(44, 120, 44)),
            (
                px - 10 - area.get_base_pixel().0,
                py + 22 - area.get_base_pixel().1,
            ),
        )?;
    }
    let pos =
        |v: f64, (lo, hi, n): (f64, f64, u64)| (v / lo).ln() / (hi / lo).ln() * (n as f64 - 1.0);
    let (bx, by) = (pos(s.base_kn, s.grid.kn), pos(s.base_dn, s.grid.dn));
    if (-0.5..nk as f64 - 0.5).contains(&bx) && (-0.5..nd as f64 - 0.5).contains(&by) {
        c.draw_series(std::iter::once(Circle::new(
            (bx, by),
            7,
            BLACK.stroke_width(2),
        )))?;
    }
    if let Some(i) =
        g.ks.iter()
            .enumerate()
            .position(|(i, _)| cells[i * nd].penetration_mm <= SENSIBLE_PENETRATION_M * 1e3)
    {
        c.draw_series(std::iter::once(PathElement::new(
            vec![(i as f64 - 0.5, -0.5), (i as f64 - 0.5, nd as f64 - 0.5)],
            RGBColor(44, 160, 44).stroke_width(3),
        )))?;
    }
    Ok(())
}
