//! The experiment section of the panel: pushes, the list of events, and the A/B comparison
//! (pin, unpin, the table).

use crate::app::session::driver::Driver;
use crate::app::ui::views::compare;
use biped_core::events::Action;
use biped_core::preset::param;
use eframe::egui::{self, RichText};

/// The preset push of the panel's buttons: impulse, N·s, and duration, s.
pub const PRESET_PUSH: (f64, f64) = (20.0, 0.1);
/// Height of the event list, points (it scrolls past that).
const LISTED: f32 = 96.0;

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
pub fn experiment_ui(ui: &mut egui::Ui, d: &mut Driver) -> Option<String> {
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
                            msg = Some(e.to_string());
                        }
                    }
                }
            });
            ui.label(
                RichText::new("or drag the walker with the mouse (recorded as pushes)")
                    .small()
                    .italics(),
            );
            let mut record = d.record_events();
            if ui
                .checkbox(&mut record, "record edits as events")
                .on_hover_text(
                    "Off (the default): an edit is the run's own value, in the link from t = 0 \
                     and applied to the walk at once. On: an edit is a timed event at the time \
                     shown, which the link replays (e=T:key=value). Alt while dragging records \
                     one edit either way.",
                )
                .changed()
            {
                d.set_record_events(record);
            }
            // One row whatever the state (a fork to arm only at a past time, a note of a live
            // edit): the panel below never moves.
            ui.horizontal(|ui| {
                let mut armed = d.fork_armed();
                let r = ui.add_enabled_ui(d.scrubbed(), |ui| {
                    ui.toggle_value(&mut armed, "Fork here").on_hover_text(
                        "At a past time: the next edit there is an event of a new run B that \
                         goes on from there; the run so far is kept as A.",
                    )
                });
                if r.inner.changed() {
                    d.arm_fork(armed);
                }
                let note = if d.live_edited() {
                    "live edit: Reset (R) replays the link from t = 0"
                } else {
                    "\u{a0}"
                };
                ui.add(egui::Label::new(RichText::new(note).small()).truncate())
                    .on_hover_text(
                        "A live edit changes the run's own value: the walk goes on with it now, \
                         and the link starts with it, so the walk shown and its link differ until \
                         the next reset.",
                    );
            });
            if let Some(m) = events_ui(ui, d) {
                msg = Some(m);
            }
            ui.separator();
            if let Some(m) = ab_ui(ui, d) {
                msg = Some(m);
            }
        });
    msg
}

/// The run's events: their count, Clear, and a list of fixed height (newest at the bottom, so
/// adding one moves nothing below). Returns a message.
fn events_ui(ui: &mut egui::Ui, d: &mut Driver) -> Option<String> {
    let mut msg = None;
    let n = d.events().len();
    ui.horizontal(|ui| {
        ui.label(format!("{n} event{}", if n == 1 { "" } else { "s" }));
        if n > 0
            && ui
                .button("Clear events")
                .on_hover_text("Drop every event and restart")
                .clicked()
        {
            if let Err(e) = d.clear_events() {
                msg = Some(format!("not restarted: {e}"));
            }
        }
    });
    // A list of fixed height, newest at the bottom: adding an event moves nothing below.
    let w = ui.available_width();
    ui.allocate_ui(egui::vec2(w, LISTED), |ui| {
        egui::ScrollArea::vertical()
            .id_salt("events")
            .max_height(LISTED)
            .auto_shrink([false, false])
            .stick_to_bottom(true)
            .show(ui, |ui| {
                if n == 0 {
                    ui.label(
                        RichText::new("no events: pushes and recorded edits are listed here")
                            .small()
                            .weak(),
                    );
                }
                for e in d.events() {
                    ui.monospace(describe(e));
                }
            });
    });
    msg
}

/// Pin as A, Unpin, and the A/B table when a run is pinned. Returns a message.
fn ab_ui(ui: &mut egui::Ui, d: &mut Driver) -> Option<String> {
    let mut msg = None;
    ui.horizontal(|ui| {
        if ui
            .button("Pin as A")
            .on_hover_text("Keep this run for comparison: what runs next (another preset, a changed gain, a fork) is B")
            .clicked()
        {
            msg = Some(match d.pin() {
                Ok(()) => "pinned as A: the next run is B".into(),
                Err(e) => e.to_string(),
            });
        }
        if d.pinned().is_some() && ui.button("Unpin").clicked() {
            d.unpin();
        }
    });
    let table = d.ab_table();
    if let (Some(p), Some((table, window))) = (d.pinned(), table) {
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
        // The table scrolls sideways inside the panel: its width never widens the panel.
        egui::ScrollArea::horizontal()
            .id_salt("ab table")
            .show(ui, |ui| compare::table_ui(ui, &table, window, p.done()));
    }
    msg
}
