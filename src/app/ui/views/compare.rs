//! A/B comparison, drawn: run A (`session::pinned`) as a translucent ghost at the time being
//! viewed, and the table comparing the two summaries (the same table `biped run --compare`
//! prints).

use crate::render::geometry::Mesh;
use biped_core::compare::{Cell, Comparison};
use biped_core::walk::Walker;
use eframe::egui::{self, Color32, RichText};

/// Draws a compared run's walker in `ghost` (translucent) into the scene (links and joints
/// only).
pub fn draw_ghost(mesh: &mut Mesh, w: &Walker, ghost: Color32) {
    let p = &w.sim.data.pose;
    let m = &w.sim.model;
    let (foot_st, knee_st, hip) = (p.base, p.point(&m.knee_st), p.point(&m.hip));
    let (top, knee_sw, foot_sw) = (
        p.point(&m.torso_top),
        p.point(&m.knee_sw),
        p.point(&m.foot_sw),
    );
    mesh.polyline(&[foot_sw, knee_sw, hip], 7.0, ghost);
    mesh.line(hip, top, 11.0, ghost);
    mesh.polyline(&[foot_st, knee_st, hip], 7.0, ghost);
    mesh.disc(hip, 6.0, ghost);
}

fn cell(c: &Option<Cell>, unit: &str) -> String {
    match c {
        None => "—".into(),
        Some(Cell::Flag(b)) => if *b { "yes" } else { "no" }.into(),
        Some(Cell::Num(v)) if unit.is_empty() => format!("{v}"),
        Some(Cell::Num(v)) => format!("{v:.3}"),
    }
}

/// The A/B table over the runs' common time (`window`, s), for the experiment panel.
pub fn table_ui(ui: &mut egui::Ui, c: &Comparison, window: f64, a_done: bool) {
    ui.label(RichText::new(format!("both runs over 0 … {window:.3} s")).small());
    egui::Grid::new("ab table")
        .num_columns(4)
        .striped(true)
        .spacing([10.0, 2.0])
        .show(ui, |ui| {
            ui.strong("");
            ui.strong("A");
            ui.strong("B");
            ui.strong("B − A");
            ui.end_row();
            for r in &c.rows {
                let unit = if r.unit.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", r.unit)
                };
                ui.label(format!("{}{unit}", r.label));
                ui.monospace(cell(&r.a, r.unit));
                ui.monospace(cell(&r.b, r.unit));
                let d = match r.diff {
                    Some(d) if r.unit.is_empty() => format!("{d:+}"),
                    Some(d) => format!("{d:+.3}"),
                    None => "".into(),
                };
                ui.monospace(d);
                ui.end_row();
            }
        });
    if !a_done {
        ui.label(RichText::new("A is still being simulated …").italics());
    }
}
