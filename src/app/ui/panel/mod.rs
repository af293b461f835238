//! The parameter panel, generated from the registry [`biped_core::preset::PARAMS`]: its groups,
//! every parameter with its symbol, unit, range, scale and a tooltip giving its meaning and paper
//! equation, and which parameters matter for the current preset. Nothing here names a key.
//!
//! A real parameter takes two lines: its name, value field, unit and reset button, then a
//! slider ([`super::slider`]) the width of the panel. Every column has a fixed width, so the
//! panel keeps its width while a value is typed. A typed value outside the valid range is
//! clamped into it and the status line says so.
//!
//! The panel shows the parameters in effect at the time being viewed; an edit of a live
//! parameter goes to [`crate::app::session::driver::Driver::edit`]. Above the parameters: the
//! experiment section ([`experiment`]).

pub mod experiment;
pub mod library;
pub mod slider;

use super::theme;
use super::Screen;
use crate::app::session::driver::EditMode;
use crate::app::tuner::Tuner;
use biped_core::preset::{builtin, Kind, Param, Preset, GROUPS, PARAMS};
use eframe::egui::{self, RichText};
use slider::Marks;

/// What changed in one frame of the panel.
#[derive(Default)]
pub struct Changes {
    /// A slider is being dragged (URL updates are coalesced meanwhile).
    pub dragging: bool,
    /// An edit was refused (a constraint between parameters), and why.
    pub refused: Option<String>,
    /// A typed value was outside the valid range and was clamped: what happened.
    pub clamped: Option<String>,
    /// A slider has keyboard focus.
    pub slider_focused: bool,
}

/// Width of the value field, points.
const VALUE_W: f32 = 92.0;
/// Width of the unit column, points.
const UNIT_W: f32 = 64.0;
/// Width of the reset button, points.
const RESET_W: f32 = 20.0;

fn tooltip(p: &Param, marks: &Marks) -> String {
    let mut s = format!("{} ({})\n\n{}", p.label, p.key, p.doc);
    if !p.eq.is_empty() {
        s.push_str(&format!("\n\nPaper: {}.", p.eq));
    }
    let unit = if p.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", p.unit)
    };
    s.push_str(&format!(
        "\nRange: {} … {}{unit}.",
        p.format(p.min),
        p.format(p.max),
    ));
    let (lo, hi) = p.slider_range();
    if (lo, hi) != (p.min, p.max) {
        s.push_str(&format!(
            " The slider covers {} … {}; type any value in the range.",
            p.format(lo),
            p.format(hi)
        ));
    }
    s.push_str(&format!(
        "\nPaper preset: {}{unit} (▲ under the slider); this preset's default: {}{unit}.",
        p.format(marks.paper),
        p.format(marks.default)
    ));
    s.push_str(if p.live {
        "\nTakes effect immediately."
    } else {
        "\nTakes effect on reset."
    });
    s
}

/// A value as the field shows it: up to 6 significant digits, no trailing zeros.
fn show_value(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-4..1e7).contains(&a) {
        return format!("{v:.4e}");
    }
    let decimals = (5 - libm::floor(libm::log10(a)) as i32).clamp(0, 10) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Parses a typed value: a number, optionally followed by the unit.
fn parse_typed(text: &str, unit: &str) -> Option<f64> {
    let t = text.trim();
    let t = if unit.is_empty() {
        t
    } else {
        t.strip_suffix(unit).unwrap_or(t).trim()
    };
    t.replace(',', ".")
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
}

impl Screen {
    /// The parameter panel (inside the side panel or the drawer).
    pub fn params_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner) -> Changes {
        let mut ch = Changes::default();
        egui::ScrollArea::vertical()
            .auto_shrink([false, false])
            .show(ui, |ui| {
                ui.set_width(ui.available_width());
                self.notices_box_ui(ui, t);
                if let Some(m) = experiment::experiment_ui(ui, &mut t.driver) {
                    t.messages.info(m);
                }
                if let Some(m) = library::library_ui(ui, t, &mut self.library) {
                    t.messages.warn(m);
                }
                let paper = builtin("paper").expect("built-in preset");
                let base = builtin(t.driver.preset().base).unwrap_or_else(|| paper.clone());
                let before = t.driver.shown();
                let mut shown = before.clone();
                for group in GROUPS {
                    egui::CollapsingHeader::new(group.title)
                        .default_open(group.open)
                        .show(ui, |ui| {
                            if group.key == "terrain" {
                                ui.label(format!(
                                    "roughness (peak-to-peak): {:.1} cm",
                                    shown.terrain.terrain().roughness() * 100.0
                                ));
                            }
                            for p in PARAMS.iter().filter(|p| p.group == group.key) {
                                if !(p.shown)(&shown) {
                                    continue;
                                }
                                let marks = Marks {
                                    paper: p.get(&paper),
                                    default: p.get(&base),
                                };
                                let r = row_ui(ui, p, &mut shown, &marks, &mut ch);
                                if let Some(rects) = r {
                                    self.report.params.insert(p.key, rects);
                                }
                            }
                        });
                }
                // Alt while dragging or typing: this edit is a timed event.
                let mode = ui.input(|i| i.modifiers.alt).then_some(EditMode::Event);
                if let Err(why) = t.driver.edit(&before, &shown, mode) {
                    ch.refused = Some(why.to_string());
                }
            });
        self.slider_focused = ch.slider_focused;
        ch
    }

    fn notices_box_ui(&mut self, ui: &mut egui::Ui, t: &mut Tuner) {
        if t.notices.is_empty() {
            return;
        }
        let shown = egui::Frame::new()
            .fill(theme::of(ui.ctx()).notice_fill)
            .inner_margin(6.0)
            .show(ui, |ui| {
                // Dismiss first: whatever the link held, it is one click away.
                ui.horizontal(|ui| {
                    ui.strong("Parts of the link were not applied:");
                    ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                        if ui.button("Dismiss").clicked() {
                            t.notices.clear();
                            t.pasted = None;
                        }
                    });
                });
                egui::ScrollArea::vertical()
                    .id_salt("notices")
                    .max_height(NOTICES_H)
                    .show(ui, |ui| {
                        for n in &t.notices {
                            ui.label(format!("• {}", shorten(&n.message)));
                        }
                        if let Some(pasted) = &t.pasted {
                            ui.label(
                                RichText::new("The address bar keeps the link as given:").small(),
                            );
                            ui.add(
                                egui::Label::new(
                                    RichText::new(shorten(pasted)).monospace().small(),
                                )
                                .wrap(),
                            );
                        }
                    });
            });
        self.report.region("notices", shown.response.rect);
    }
}

/// Height of the notices' list, points (it scrolls past that).
const NOTICES_H: f32 = 140.0;
/// Characters of a notice or a pasted link shown; the rest is summed up by its size.
const SHOWN_CHARS: usize = 120;

/// `text`, or its first [`SHOWN_CHARS`] characters and its size when it is longer (a 100-kB
/// link would fill the panel).
pub fn shorten(text: &str) -> String {
    let n = text.chars().count();
    if n <= SHOWN_CHARS {
        return text.to_string();
    }
    let head: String = text.chars().take(SHOWN_CHARS).collect();
    format!("{head}… ({n} characters in all)")
}

/// A typed value kept in the parameter's valid range, and what was done to it if it was not.
pub fn clamp_typed(p: &Param, x: f64) -> (f64, Option<String>) {
    let Some(clamped) = p.nearest(x) else {
        return (p.min, Some(format!("{}: not a number", p.label)));
    };
    if clamped.to_bits() == x.to_bits() {
        return (x, None);
    }
    let side = if x > p.max {
        "above"
    } else if x < p.min {
        "below"
    } else {
        "not a whole number within"
    };
    let unit = if p.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", p.unit)
    };
    (
        clamped,
        Some(format!(
            "{} = {} is {side} the valid range {} … {}{unit}: set to {}",
            p.label,
            show_value(x),
            p.format(p.min),
            p.format(p.max),
            p.format(clamped)
        )),
    )
}

/// One parameter; returns the rectangles of its slider and value field (reals and integers).
fn row_ui(
    ui: &mut egui::Ui,
    p: &Param,
    preset: &mut Preset,
    marks: &Marks,
    ch: &mut Changes,
) -> Option<(egui::Rect, egui::Rect)> {
    let tip = tooltip(p, marks);
    let mut v = preset.get(p);
    let before = v;
    let mut rects = None;
    let mut typed: Option<f64> = None;
    ui.allocate_ui_with_layout(
        egui::vec2(ui.available_width(), 20.0),
        egui::Layout::right_to_left(egui::Align::Center),
        |ui| {
            // Right to left: reset, then the value (and unit), then the name in what is left.
            let at_default = v.to_bits() == marks.default.to_bits();
            let reset = ui
                .add_enabled_ui(!at_default, |ui| {
                    ui.add_sized([RESET_W, 18.0], egui::Button::new("↺"))
                })
                .inner
                .on_hover_text(format!(
                    "Back to this preset's default: {}",
                    p.format(marks.default)
                ));
            if reset.clicked() {
                v = marks.default;
            }
            let (field, t) = value_ui(ui, p, &mut v, &tip, ch);
            typed = t;
            rects = field.map(|r| (egui::Rect::NOTHING, r));
            ui.allocate_ui_with_layout(
                egui::vec2(ui.available_width(), 18.0),
                egui::Layout::left_to_right(egui::Align::Center),
                |ui| {
                    ui.add(egui::Label::new(p.label).truncate())
                        .on_hover_text(&tip);
                },
            );
        },
    );
    if let Some(x) = typed {
        let (clamped, msg) = clamp_typed(p, x);
        if msg.is_some() {
            ch.clamped = msg;
        }
        v = clamped;
    }
    if p.kind == Kind::Real {
        let out = slider::slider(ui, p, &mut v, marks, ui.available_width());
        let rect = out.response.rect;
        out.response.on_hover_text(&tip);
        if out.dragging {
            ch.dragging = true;
        }
        if out.focused {
            ch.slider_focused = true;
        }
        if let Some(r) = rects.as_mut() {
            r.0 = rect;
        }
        ui.add_space(2.0);
    }
    if v.to_bits() != before.to_bits() {
        if let Err(e) = preset.set(p, v) {
            ch.refused = Some(e.to_string());
        }
    }
    rects
}

/// The value's editor, by the parameter's kind: a choice's menu, a flag's box, a number's field
/// with its unit (dragged: the nearest valid value; typed: returned, to be clamped with a
/// message). Returns the number field's rectangle and a typed value.
fn value_ui(
    ui: &mut egui::Ui,
    p: &Param,
    v: &mut f64,
    tip: &str,
    ch: &mut Changes,
) -> (Option<egui::Rect>, Option<f64>) {
    let mut field = None;
    let mut typed = None;
    match p.kind {
        Kind::Choice(names) => {
            let mut idx = *v as usize;
            ui.allocate_ui_with_layout(
                egui::vec2(VALUE_W + UNIT_W, 18.0),
                egui::Layout::left_to_right(egui::Align::Center),
                |ui| {
                    egui::ComboBox::from_id_salt(p.key)
                        .width(VALUE_W + UNIT_W - 24.0)
                        .selected_text(*names.get(idx).unwrap_or(&"?"))
                        .show_ui(ui, |ui| {
                            for (i, n) in names.iter().enumerate() {
                                ui.selectable_value(&mut idx, i, *n);
                            }
                        })
                        .response
                        .on_hover_text(tip);
                },
            );
            *v = idx as f64;
        }
        Kind::Bool => {
            let mut b = *v != 0.0;
            ui.allocate_ui_with_layout(
                egui::vec2(VALUE_W + UNIT_W, 18.0),
                egui::Layout::left_to_right(egui::Align::Center),
                |ui| {
                    ui.checkbox(&mut b, "").on_hover_text(tip);
                },
            );
            *v = if b { 1.0 } else { 0.0 };
        }
        Kind::Int | Kind::Real => {
            ui.add_sized(
                [UNIT_W, 18.0],
                egui::Label::new(RichText::new(p.unit).small().weak()).truncate(),
            );
            let mut x = *v;
            let span = (p.max - p.min).abs().max(1e-12);
            let speed = if p.kind == Kind::Int {
                1.0
            } else {
                (x.abs() * 0.002).max(span * 1e-5)
            };
            let unit = p.unit;
            let r = ui
                .add_sized(
                    [VALUE_W, 18.0],
                    egui::DragValue::new(&mut x)
                        .speed(speed)
                        .update_while_editing(false)
                        .custom_formatter(|v, _| show_value(v))
                        .custom_parser(move |s| parse_typed(s, unit)),
                )
                .on_hover_text(format!("{tip}\n\nType a value (Enter applies, Esc cancels) or drag the number for fine steps."));
            if x.to_bits() != v.to_bits() {
                if r.dragged() {
                    *v = p.nearest(x).unwrap_or(*v);
                } else {
                    typed = Some(x);
                }
            }
            field = Some(r.rect);
            if r.dragged() {
                ch.dragging = true;
            }
        }
    }
    (field, typed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_show_short_and_parse_back() {
        assert_eq!(show_value(0.75), "0.75");
        assert_eq!(show_value(12500.0), "12500");
        assert_eq!(show_value(0.845), "0.845");
        assert_eq!(show_value(1e9), "1.0000e9");
        assert_eq!(parse_typed(" 50 ", "rad/(m/s)"), Some(50.0));
        assert_eq!(parse_typed("0,5 m", "m"), Some(0.5));
        assert_eq!(parse_typed("1e5", ""), Some(1e5));
        assert_eq!(parse_typed("abc", ""), None);
        assert_eq!(parse_typed("inf", ""), None);
    }
}
