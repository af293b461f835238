//! The experiment section of the panel: pushes, the list of events, and the A/B comparison
//! (pin, unpin, the table).

use super::compare;
use super::driver::Driver;
use biped_core::events::Action;
use biped_core::preset::param;
use eframe::egui::{self, RichText};

/// The preset push of the panel's buttons: impulse, N·s, and duration, s.
pub const PRESET_PUSH: (f64, f64) = (20.0, 0.1);
/// Events listed before the list scrolls.
const LISTED: f32 = 140.0;

fn describe(e: &biped_core::events::Event) -> String {
    match e.action {
        Action::Set { key, value } => {
            let v = param(key)
                .map(|p| {
                    let unit = if p.unit.is_empty() {
                        String::new()
                    } else {
                        format!(" {}", p.unit)
                    };
                    format!("{} = {}{unit}", p.label, p.format(value))
                })
                .unwrap_or_else(|| format!("{key} = {value}"));
            format!("{:8.3} s  {v}", e.time)
        }
        Action::Push(p) => format!(
            "{:8.3} s  push ({}, {}) N·s over {} s",
            e.time, p.impulse[0], p.impulse[1], p.duration
        ),
    }
}

/// Draws the section; returns a message for the status line, if any.
pub fn show(ui: &mut egui::Ui, d: &mut Driver) -> Option<String> {
    let mut msg = None;
    egui::CollapsingHeader::new("Experiment: pushes, events, A/B")
        .default_open(true)
        .show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                ui.label("push the torso");
                let (i, dur) = PRESET_PUSH;
                for (label, ix) in [(format!("← {i} N·s"), -i), (format!("{i} N·s →"), i)] {
                    if ui
                        .button(label)
                        .on_hover_text(format!(
                            "A push of {} N for {dur} s on the torso's centre of mass, now (an event of the run)",
                            ix / dur
                        ))
                        .clicked()
                    {
                        if let Err(e) = d.push([ix, 0.0], dur) {
                            msg = Some(e);
                        }
                    }
                }
            });
            ui.label(
                RichText::new("or drag the walker with the mouse (recorded as pushes)")
                    .small()
                    .italics(),
            );
            let n = d.events().len();
            ui.horizontal(|ui| {
                ui.label(format!("{n} event{}", if n == 1 { "" } else { "s" }));
                if n > 0 && ui.button("Clear events").on_hover_text("Drop every event and restart").clicked() {
                    d.clear_events();
                }
            });
            if n > 0 {
                egui::ScrollArea::vertical()
                    .id_salt("events")
                    .max_height(LISTED)
                    .show(ui, |ui| {
                        for e in d.events() {
                            ui.monospace(describe(e));
                        }
                    });
            }
            ui.separator();
            ui.horizontal(|ui| {
                if ui
                    .button("Pin as A")
                    .on_hover_text("Keep this run for comparison: what runs next (another preset, a changed gain, a fork) is B")
                    .clicked()
                {
                    msg = Some(match d.pin() {
                        Ok(()) => "pinned as A: the next run is B".into(),
                        Err(e) => e,
                    });
                }
                if d.pinned.is_some() && ui.button("Unpin").clicked() {
                    d.pinned = None;
                }
            });
            if let Some(p) = &d.pinned {
                let n = p.preset.events.len();
                ui.label(
                    RichText::new(format!(
                        "A: {} preset, {n} event{}, to {} s",
                        p.preset.base,
                        if n == 1 { "" } else { "s" },
                        p.preset.until.unwrap_or(0.0)
                    ))
                    .small(),
                )
                .on_hover_text(biped_core::preset::fragment(&p.preset));
                compare::table_ui(ui, &p.table(d.head().walker()), p.done());
            }
        });
    msg
}
