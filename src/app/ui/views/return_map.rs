//! The live return map beside the phase plane: the MSM speed of step n against step n+1 of the
//! walk being shown, a point per step as it comes (older ones fade), the diagonal, and the fixed
//! point of the step-to-step map where the terrain allows one (the job: `jobs::return_map`).

use crate::app::jobs::return_map::{pairs, Fixed, ReturnMap};
use crate::app::ui::theme;
use biped_core::metrics::StepRecord;
use eframe::egui::{self, Color32};
use egui_plot::{Line, MarkerShape, Plot, PlotPoints, Points};

/// Draws the return map of `steps` with `m`'s fixed point into `rect`.
pub fn return_map_ui(ui: &mut egui::Ui, m: &mut ReturnMap, rect: egui::Rect, steps: &[StepRecord]) {
    let pal = theme::of(ui.ctx());
    let pts = pairs(steps);
    let mut lo: f64 = f64::INFINITY;
    let mut hi: f64 = f64::NEG_INFINITY;
    for p in &pts {
        lo = lo.min(p[0].min(p[1]));
        hi = hi.max(p[0].max(p[1]));
    }
    if let Fixed::Found { speed, .. } = m.fixed {
        lo = lo.min(speed);
        hi = hi.max(speed);
    }
    if !lo.is_finite() {
        (lo, hi) = (0.4, 1.0);
    }
    let pad = 0.1 * (hi - lo).max(0.02);
    let (lo, hi) = (lo - pad, hi + pad);
    let title = match &m.fixed {
        Fixed::Found {
            speed,
            radius,
            exact,
        } => format!(
            "return map at the MSM · fixed point {speed:.3} m/s, |λ|max {radius:.2}{}",
            if *exact {
                ""
            } else {
                " (to the map's roughness)"
            }
        ),
        Fixed::Computing | Fixed::Unknown => {
            "return map at the MSM · fixed point: computing…".into()
        }
        Fixed::Rough => "return map at the MSM · rough terrain: no fixed point".into(),
        Fixed::None(_) => "return map at the MSM · no fixed point found".into(),
    };
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, pal.chart);
    ui.scope_builder(egui::UiBuilder::new().max_rect(rect), |ui| {
        ui.label(egui::RichText::new(title).size(11.5).color(pal.label));
        let n = pts.len().max(1) as f64;
        let resp = Plot::new("return map")
            .width(rect.width())
            .height((rect.height() - 20.0).max(60.0))
            .data_aspect(1.0)
            .include_x(lo)
            .include_x(hi)
            .include_y(lo)
            .include_y(hi)
            .allow_scroll(false)
            .allow_drag(false)
            .allow_zoom(false)
            .show_background(false)
            .x_axis_label("v_MSM step n (m/s)")
            .y_axis_label("step n+1")
            .show(ui, |p| {
                p.line(
                    Line::new("v_{n+1} = v_n", PlotPoints::from(vec![[lo, lo], [hi, hi]]))
                        .color(pal.outline)
                        .width(1.0),
                );
                for (i, q) in pts.iter().enumerate() {
                    // Older steps lighter.
                    let t = (i as f64 + 1.0) / n;
                    p.points(
                        Points::new("", PlotPoints::from(vec![*q]))
                            .color(fade(pal.return_point, pal.grid, t))
                            .radius(if i + 1 == pts.len() { 4.0 } else { 2.5 })
                            .filled(true),
                    );
                }
                if let Fixed::Found { speed, .. } = m.fixed {
                    p.points(
                        Points::new("fixed point", PlotPoints::from(vec![[speed, speed]]))
                            .shape(MarkerShape::Cross)
                            .radius(7.0)
                            .color(pal.marker),
                    );
                }
            });
        let r = resp.response.rect;
        m.drawn = Some([r.min.x, r.min.y, r.max.x, r.max.y]);
    });
}

/// `to` at `t` = 0 → `from` at 1, linearly per channel (older points fade into the grid).
fn fade(from: Color32, to: Color32, t: f64) -> Color32 {
    let t = t.clamp(0.0, 1.0);
    let mix = |a: u8, b: u8| (b as f64 + (a as f64 - b as f64) * t).round() as u8;
    Color32::from_rgb(
        mix(from.r(), to.r()),
        mix(from.g(), to.g()),
        mix(from.b(), to.b()),
    )
}
