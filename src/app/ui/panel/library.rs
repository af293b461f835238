//! The run library's section of the panel: keep the current run under a name, show kept runs
//! beside it (ghost, curves, a column of the table), open or forget them. The table compares
//! every shown run with the current one over their common time.

use crate::app::api::LibraryState;
use crate::app::session::library::MAX_SHOWN;
use crate::app::tuner::Tuner;
use crate::app::ui::theme;
use biped_core::compare::Cell;
use eframe::egui::{self, RichText};

/// Seconds between two computations of the table (each re-walks the runs to the window's end
/// from their last keyframes).
const TABLE_EVERY_S: f64 = 0.25;

/// What the section keeps between frames.
#[derive(Default)]
pub struct LibraryUi {
    /// The name typed for the next run kept.
    pub name: String,
    /// The table, and when it was computed (UI time, s).
    table: Option<(f64, LibraryState)>,
}

fn cell(c: &Option<Cell>, unit: &str) -> String {
    match c {
        None => "—".into(),
        Some(Cell::Flag(b)) => if *b { "yes" } else { "no" }.into(),
        Some(Cell::Num(v)) if unit.is_empty() => format!("{v}"),
        Some(Cell::Num(v)) => format!("{v:.3}"),
    }
}

/// The section; returns a message for the status line, if any.
pub fn library_ui(ui: &mut egui::Ui, t: &mut Tuner, st: &mut LibraryUi) -> Option<String> {
    let mut msg = None;
    let now = ui.input(|i| i.time);
    egui::CollapsingHeader::new("Run library: compare with kept runs")
        .default_open(false)
        .show(ui, |ui| {
            ui.horizontal(|ui| {
                let w = (ui.available_width() - 90.0).max(80.0);
                ui.add(
                    egui::TextEdit::singleline(&mut st.name)
                        .hint_text("name of this run")
                        .desired_width(w),
                );
                if ui
                    .button("Keep")
                    .on_hover_text(
                        "Keep this run (its link, to the time it reached) in the library, which \
                         this browser remembers across reloads",
                    )
                    .clicked()
                {
                    let name = if st.name.trim().is_empty() {
                        format!("run {}", t.library.entries().len() + 1)
                    } else {
                        st.name.clone()
                    };
                    match t.library_add(&name) {
                        Ok(_) => st.name.clear(),
                        Err(e) => msg = Some(e.to_string()),
                    }
                }
            });
            let action = entries_ui(ui, t);
            if let Some((i, what)) = action {
                let r = match what {
                    's' => t.library.show(i, true),
                    'h' => t.library.show(i, false),
                    'r' => t.library.remove(i),
                    _ => t.library_open(i),
                };
                if let Err(e) = r {
                    msg = Some(e.to_string());
                }
                st.table = None;
            }
            if t.library.shown().next().is_none() {
                return;
            }
            let stale = st
                .table
                .as_ref()
                .is_none_or(|(at, _)| now - at >= TABLE_EVERY_S || now < *at);
            if stale {
                st.table = Some((now, LibraryState::of(t)));
            }
            let Some((_, table)) = &st.table else { return };
            if let Some(w) = table.window_s {
                ui.label(RichText::new(format!("every run over 0 … {w:.3} s")).small());
            }
            table_ui(ui, table);
        });
    msg
}

/// The kept runs, one row each: show beside this run, the name (its link on hover), Open and
/// forget. Returns the row clicked and what to do ('s' show, 'h' hide, 'r' forget, 'o' open).
fn entries_ui(ui: &mut egui::Ui, t: &Tuner) -> Option<(usize, char)> {
    let pal = theme::of(ui.ctx());
    let mut action = None;
    let n = t.library.entries().len();
    if n == 0 {
        ui.label(RichText::new("no runs kept yet").small().weak());
    }
    egui::ScrollArea::vertical()
        .id_salt("library runs")
        .max_height(120.0)
        .show(ui, |ui| {
            let mut shown_n = 0;
            for (i, e) in t.library.entries().iter().enumerate() {
                ui.horizontal(|ui| {
                    let mut on = t.library.is_shown(i);
                    let tint = if on {
                        let c = pal.library[shown_n % pal.library.len()];
                        shown_n += 1;
                        c
                    } else {
                        ui.visuals().text_color()
                    };
                    if ui
                        .checkbox(&mut on, "")
                        .on_hover_text(format!("show it beside this run (at most {MAX_SHOWN})"))
                        .changed()
                    {
                        action = Some((i, if on { 's' } else { 'h' }));
                    }
                    ui.add(egui::Label::new(RichText::new(&e.name).color(tint)).truncate())
                        .on_hover_text(&e.link);
                    ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                        if ui.small_button("✕").on_hover_text("forget it").clicked() {
                            action = Some((i, 'r'));
                        }
                        if ui
                            .small_button("Open")
                            .on_hover_text("make it the current run")
                            .clicked()
                        {
                            action = Some((i, 'o'));
                        }
                    });
                });
            }
        });
    action
}

/// The library's table: one column per run shown, one row per measure with its unit.
fn table_ui(ui: &mut egui::Ui, table: &LibraryState) {
    egui::ScrollArea::horizontal()
        .id_salt("library table")
        .show(ui, |ui| {
            egui::Grid::new("library grid")
                .striped(true)
                .spacing([10.0, 2.0])
                .show(ui, |ui| {
                    ui.strong("");
                    for c in &table.columns {
                        ui.strong(c);
                    }
                    ui.end_row();
                    for r in &table.rows {
                        let unit = if r.unit.is_empty() {
                            String::new()
                        } else {
                            format!(" ({})", r.unit)
                        };
                        ui.label(format!("{}{unit}", r.label));
                        for v in &r.values {
                            ui.monospace(cell(v, &r.unit));
                        }
                        ui.end_row();
                    }
                });
        });
}
