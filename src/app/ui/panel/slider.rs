//! A slider made for tuning a parameter of the registry.
//!
//! - Its span and scale come from the registry ([`Param::slider_range`], [`Scale::Log`] for
//!   gains and contact constants); a log slider whose range starts at 0 has a short stop at its
//!   left end that means exactly 0.
//! - Drags are relative and Shift makes them ten times finer (change Shift mid-drag: no jump);
//!   a click on the rail jumps there. The value is rounded to what one pixel (or a tenth of one)
//!   can tell apart, so links stay short.
//! - Focused (after a click), ← → step 1 % of the span (Shift: 0.1 %), Page Up/Down 10 %,
//!   Home/End go to the ends.
//! - Double-click returns to the preset's default. The paper preset's value is marked under the
//!   rail (a filled triangle) and the current preset's default, where it differs, above it.

use biped_core::preset::{Param, Scale};
use eframe::egui::{self, Color32, Key, Pos2, Rect, Sense, Stroke, Vec2};

/// Share of a log slider that is the "0" stop (its left end), when the range starts at 0.
const ZERO_STOP: f64 = 0.03;
/// Decades a log slider spans below its top when its range starts at 0.
const LOG_DECADES_FROM_ZERO: f64 = 4.0;
/// Height of the slider, points.
pub const HEIGHT: f32 = 18.0;

/// How values map to positions along the rail (0 … 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mapping {
    lo: f64,
    hi: f64,
    log: bool,
    /// Log with a 0 at the left end: positions below [`ZERO_STOP`] mean 0.
    zero: bool,
}

impl Mapping {
    /// The mapping of a parameter's slider.
    pub fn of(p: &Param) -> Self {
        let (lo, hi) = p.slider_range();
        let log = p.scale == Scale::Log && hi > 0.0 && lo >= 0.0;
        if log && lo <= 0.0 {
            Self {
                lo: hi * libm::pow(10.0, -LOG_DECADES_FROM_ZERO),
                hi,
                log,
                zero: true,
            }
        } else {
            Self {
                lo,
                hi,
                log,
                zero: false,
            }
        }
    }

    fn span_start(&self) -> f64 {
        if self.zero {
            ZERO_STOP
        } else {
            0.0
        }
    }

    /// Position of `v` along the rail, 0 … 1 (values beyond the span sit at its ends).
    pub fn pos(&self, v: f64) -> f64 {
        let s0 = self.span_start();
        if self.log {
            if self.zero && v < self.lo {
                return if v <= 0.0 { 0.0 } else { s0 };
            }
            let t = (libm::log(v.max(self.lo)) - libm::log(self.lo))
                / (libm::log(self.hi) - libm::log(self.lo));
            (s0 + (1.0 - s0) * t).clamp(0.0, 1.0)
        } else if self.hi > self.lo {
            ((v - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// The value at position `t` (0 … 1).
    pub fn value(&self, t: f64) -> f64 {
        let t = t.clamp(0.0, 1.0);
        let s0 = self.span_start();
        if self.log {
            if self.zero && t < s0 {
                return 0.0;
            }
            let u = (t - s0) / (1.0 - s0);
            libm::exp(libm::log(self.lo) + u * (libm::log(self.hi) - libm::log(self.lo)))
        } else {
            self.lo + t * (self.hi - self.lo)
        }
    }

    /// The value change that a position change `dt` makes at `v` (for rounding).
    pub fn resolution(&self, v: f64, dt: f64) -> f64 {
        if self.log {
            let v = v.max(self.lo);
            v * (libm::log(self.hi) - libm::log(self.lo)) / (1.0 - self.span_start()) * dt
        } else {
            (self.hi - self.lo) * dt
        }
    }
}

/// `v` rounded to the decade below `res` (a resolution of 0.03 keeps hundredths): as many digits
/// as the gesture can tell apart, no more.
pub fn round_to(v: f64, res: f64) -> f64 {
    if !(res.is_finite() && res > 0.0) || v == 0.0 {
        return v;
    }
    let decimals = -libm::floor(libm::log10(res));
    if decimals > 15.0 {
        return v;
    }
    if decimals >= 0.0 {
        // Round through the decimal text: 0.7300000000000001 becomes 0.73.
        format!("{:.*}", decimals as usize, v).parse().unwrap_or(v)
    } else {
        let q = libm::pow(10.0, -decimals);
        libm::round(v / q) * q
    }
}

/// What a slider did this frame.
pub struct Outcome {
    /// The slider's response (its rect, hover …).
    pub response: egui::Response,
    /// The value changed.
    pub changed: bool,
    /// Being dragged (URL updates wait for the end of a drag).
    pub dragging: bool,
    /// Has keyboard focus.
    pub focused: bool,
}

/// Marks on the rail.
pub struct Marks {
    /// The paper preset's value.
    pub paper: f64,
    /// The current preset's default (double-click returns to it).
    pub default: f64,
}

#[derive(Clone, Copy, Default)]
struct DragState {
    /// Position along the rail, kept unrounded through a drag.
    t: f64,
}

/// Draws the slider for `p` over `width` points; edits `value`.
pub fn slider(ui: &mut egui::Ui, p: &Param, value: &mut f64, marks: &Marks, width: f32) -> Outcome {
    let map = Mapping::of(p);
    let (rect, mut response) =
        ui.allocate_exact_size(Vec2::new(width, HEIGHT), Sense::click_and_drag());
    let id = response.id;
    let pad = 7.0; // room for the handle at both ends
    let rail = Rect::from_min_max(
        Pos2::new(rect.left() + pad, rect.center().y - 2.0),
        Pos2::new(rect.right() - pad, rect.center().y + 2.0),
    );
    let w = rail.width().max(1.0) as f64;
    let before = *value;
    let fine = ui.input(|i| i.modifiers.shift);

    if response.drag_started() || response.clicked() {
        response.request_focus();
    }
    if response.double_clicked() {
        *value = marks.default;
    } else if response.drag_started() {
        let t = if let Some(pos) = response.interact_pointer_pos() {
            // A drag that starts on the handle keeps the value; elsewhere it starts where pressed.
            let handle_x = rail.left() as f64 + map.pos(*value) * w;
            if (pos.x as f64 - handle_x).abs() <= 8.0 {
                map.pos(*value)
            } else {
                (pos.x as f64 - rail.left() as f64) / w
            }
        } else {
            map.pos(*value)
        };
        ui.data_mut(|d| d.insert_temp(id, DragState { t }));
        set_from(value, &map, t, 1.0 / w, p);
    } else if response.dragged() {
        let mut st: DragState = ui
            .data(|d| d.get_temp(id))
            .unwrap_or(DragState { t: map.pos(*value) });
        let k = if fine { 0.1 } else { 1.0 };
        st.t = (st.t + response.drag_delta().x as f64 * k / w).clamp(0.0, 1.0);
        ui.data_mut(|d| d.insert_temp(id, st));
        set_from(value, &map, st.t, k / w, p);
    } else if response.clicked() {
        if let Some(pos) = response.interact_pointer_pos() {
            let t = (pos.x as f64 - rail.left() as f64) / w;
            set_from(value, &map, t, 1.0 / w, p);
        }
    }

    let focused = response.has_focus();
    if focused {
        ui.memory_mut(|m| {
            m.set_focus_lock_filter(
                id,
                egui::EventFilter {
                    horizontal_arrows: true,
                    vertical_arrows: false,
                    ..Default::default()
                },
            )
        });
        let (steps, home, end) = ui.input(|i| {
            let fine = if i.modifiers.shift { 0.1 } else { 1.0 };
            let mut s = 0.0;
            s += fine * i.num_presses(Key::ArrowRight) as f64;
            s -= fine * i.num_presses(Key::ArrowLeft) as f64;
            s += 10.0 * i.num_presses(Key::PageUp) as f64;
            s -= 10.0 * i.num_presses(Key::PageDown) as f64;
            (s, i.key_pressed(Key::Home), i.key_pressed(Key::End))
        });
        if home {
            *value = map.value(0.0);
        } else if end {
            *value = map.value(1.0);
        } else if steps != 0.0 {
            let dt = 0.01 * steps;
            let t = map.pos(*value) + dt;
            set_from(value, &map, t, 0.01 * steps.abs().min(1.0), p);
        }
    }

    let changed = value.to_bits() != before.to_bits();
    if changed {
        response.mark_changed();
    }
    paint(ui, &response, rail, &map, *value, marks, focused);
    Outcome {
        dragging: response.dragged(),
        focused,
        changed,
        response,
    }
}

/// Sets `value` from position `t`, rounded to what a position step `dt` can tell apart, and kept
/// where the parameter accepts it.
fn set_from(value: &mut f64, map: &Mapping, t: f64, dt: f64, p: &Param) {
    let v = map.value(t);
    let v = round_to(v, map.resolution(v, dt) * 0.5);
    if let Some(v) = p.nearest(v) {
        *value = v;
    }
}

fn paint(
    ui: &egui::Ui,
    response: &egui::Response,
    rail: Rect,
    map: &Mapping,
    value: f64,
    marks: &Marks,
    focused: bool,
) {
    let painter = ui.painter();
    let v = ui.visuals();
    let accent = v.selection.bg_fill;
    let x_of = |val: f64| rail.left() + (map.pos(val) as f32) * rail.width();
    painter.rect_filled(rail, 2.0, v.widgets.inactive.bg_fill);
    let hx = x_of(value);
    painter.rect_filled(
        Rect::from_min_max(rail.min, Pos2::new(hx, rail.max.y)),
        2.0,
        accent,
    );
    if map.zero {
        // The "0" stop.
        let x = rail.left() + ZERO_STOP as f32 * rail.width();
        painter.vline(
            x,
            rail.y_range().expand(2.0),
            Stroke::new(1.0, v.weak_text_color()),
        );
    }
    let paper = crate::app::ui::theme::of(ui.ctx()).paper_mark;
    let px = x_of(marks.paper);
    let y = rail.bottom() + 1.5;
    painter.add(egui::Shape::convex_polygon(
        vec![
            Pos2::new(px, y),
            Pos2::new(px - 3.5, y + 5.0),
            Pos2::new(px + 3.5, y + 5.0),
        ],
        paper,
        Stroke::NONE,
    ));
    if marks.default.to_bits() != marks.paper.to_bits() {
        let dx = x_of(marks.default);
        let y = rail.top() - 1.5;
        painter.add(egui::Shape::convex_polygon(
            vec![
                Pos2::new(dx, y),
                Pos2::new(dx + 3.5, y - 5.0),
                Pos2::new(dx - 3.5, y - 5.0),
            ],
            Color32::TRANSPARENT,
            Stroke::new(1.0, v.text_color()),
        ));
    }
    let style = ui.style().interact(response);
    let r = if response.dragged() || response.hovered() {
        7.0
    } else {
        6.0
    };
    let center = Pos2::new(hx, rail.center().y);
    painter.circle(center, r, style.bg_fill, style.fg_stroke);
    if focused {
        painter.circle_stroke(center, r + 2.5, Stroke::new(1.5, accent));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::preset::PARAMS;

    #[test]
    fn positions_and_values_round_trip_on_every_slider() {
        for p in PARAMS
            .iter()
            .filter(|p| p.kind == biped_core::preset::Kind::Real)
        {
            let m = Mapping::of(p);
            for i in 0..=100 {
                let t = i as f64 / 100.0;
                let v = m.value(t);
                assert!(v.is_finite(), "{}: value({t}) = {v}", p.key);
                if m.zero && t < ZERO_STOP {
                    assert_eq!(v, 0.0, "{}: the zero stop", p.key);
                    continue;
                }
                let back = m.pos(v);
                assert!(
                    (back - t).abs() < 1e-9,
                    "{}: pos(value({t})) = {back}",
                    p.key
                );
            }
            let (lo, hi) = p.slider_range();
            assert!(
                (m.value(1.0) - hi).abs() <= 1e-9 * hi.abs().max(1.0),
                "{}",
                p.key
            );
            if !m.zero {
                assert!(
                    (m.value(0.0) - lo).abs() <= 1e-9 * lo.abs().max(1.0),
                    "{}",
                    p.key
                );
            }
        }
    }

    #[test]
    fn log_sliders_spread_decades_evenly() {
        let kp = biped_core::preset::param("kp").unwrap();
        let m = Mapping::of(kp);
        assert!(m.log && m.zero);
        // Each decade of K_p takes the same length of rail.
        let d = |a: f64, b: f64| m.pos(b) - m.pos(a);
        assert!((d(100.0, 1000.0) - d(1000.0, 10000.0)).abs() < 1e-12);
        assert_eq!(m.pos(0.0), 0.0);
        assert_eq!(m.value(0.0), 0.0);
    }

    #[test]
    fn rounding_keeps_what_the_gesture_resolves() {
        assert_eq!(round_to(0.7532981723, 0.03), 0.75);
        assert_eq!(round_to(0.7532981723, 0.003), 0.753);
        assert_eq!(round_to(12345.678, 40.0), 12350.0);
        assert_eq!(round_to(0.73 + 1e-16, 0.001), 0.73);
        // K_v over 300 px: one pixel is 0.033, a Shift-pixel 0.0033.
        let kv = biped_core::preset::param("kv").unwrap();
        let m = Mapping::of(kv);
        assert!((m.resolution(0.75, 1.0 / 300.0) - 10.0 / 300.0).abs() < 1e-12);
    }
}
