//! The live return map beside the phase plane: the MSM speed of step n against step n+1 of the
//! walk being shown, a point per step as it comes, with the fixed point of the step-to-step map
//! marked where the terrain allows one (flat ground, slopes). The fixed point is
//! `biped stability`'s (`analysis::stability::fixed_point`), computed in the background — the
//! robustness view's Web Workers in the browser, a thread on the desktop — for the preset as it
//! is, again after every edit (debounced).

use super::jobs::{Request, KIND_FIXED};
use biped_core::analysis::stability;
use biped_core::metrics::StepRecord;
use biped_core::preset::{fragment, Preset};
use eframe::egui::{self, Color32};
use egui_plot::{Line, MarkerShape, Plot, PlotPoints, Points};

/// Quiet time after the last edit before the fixed point is computed again, s.
pub const DEBOUNCE_S: f64 = 0.6;
/// Pairs of steps drawn (the newest).
pub const PAIRS: usize = 60;

/// What is known of the fixed point of the preset shown.
#[derive(Clone, Debug, PartialEq)]
pub enum Fixed {
    /// Not asked yet (or the preset just changed).
    Unknown,
    /// The background job runs.
    Computing,
    /// The terrain differs under every step: no fixed point.
    Rough,
    /// Found: its MSM speed (m/s) and the largest |multiplier|.
    Found {
        /// MSM speed, m/s.
        speed: f64,
        /// Spectral radius of the map's Jacobian.
        radius: f64,
        /// Newton reached its tolerance.
        exact: bool,
    },
    /// None found (the reason).
    None(String),
}

/// The live return map's state.
pub struct ReturnMap {
    /// The fixed point of `key`'s preset.
    pub fixed: Fixed,
    key: String,
    pending: (String, f64),
    generation: u64,
    request: Option<Request>,
    /// The plot's rectangle on the screen, last frame.
    drawn: Option<egui::Rect>,
    #[cfg(not(target_arch = "wasm32"))]
    native: Option<super::jobs::native::Pool>,
}

impl Default for ReturnMap {
    fn default() -> Self {
        Self {
            fixed: Fixed::Unknown,
            key: String::new(),
            pending: (String::new(), f64::NEG_INFINITY),
            generation: 0,
            request: None,
            drawn: None,
            #[cfg(not(target_arch = "wasm32"))]
            native: None,
        }
    }
}

/// Consecutive pairs `(v_n, v_{n+1})` of the MSM speeds of a step log (steps without an MSM
/// break the sequence), the newest `PAIRS`.
pub fn pairs(steps: &[StepRecord]) -> Vec<[f64; 2]> {
    let v: Vec<f64> = steps.iter().map(|r| r.msm_speed).collect();
    let mut out: Vec<[f64; 2]> = v
        .windows(2)
        .filter(|w| w[0].is_finite() && w[1].is_finite())
        .map(|w| [w[0], w[1]])
        .collect();
    let cut = out.len().saturating_sub(PAIRS);
    out.drain(..cut);
    out
}

impl ReturnMap {
    fn key_of(p: &Preset) -> String {
        let mut q = p.without_events();
        q.until = None;
        fragment(&q)
    }

    /// Once a frame: follows the preset (debounced) and collects the desktop thread's answer.
    pub fn tick(&mut self, now: f64, preset: &Preset) {
        let key = Self::key_of(preset);
        if key != self.pending.0 {
            self.pending = (key.clone(), now);
        }
        if key != self.key && now - self.pending.1 >= DEBOUNCE_S {
            self.key = key;
            self.start(preset);
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            let got = self.native.as_ref().and_then(|p| p.rx.try_recv().ok());
            if let Some((_, r)) = got {
                self.native = None;
                let g = self.generation;
                match r {
                    Ok(line) => self.add_row(g, &line),
                    Err(e) => self.failed(g, &e),
                }
            }
        }
    }

    fn start(&mut self, preset: &Preset) {
        self.generation += 1;
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.native = None;
        }
        if !stability::periodic(&preset.setup().terrain) {
            self.fixed = Fixed::Rough;
            self.request = Some(Request {
                kind: KIND_FIXED,
                generation: self.generation,
                spec: None,
                runs: 0,
            });
            return;
        }
        self.fixed = Fixed::Computing;
        let spec = serde_json::json!({ "link": self.key }).to_string();
        self.request = Some(Request {
            kind: KIND_FIXED,
            generation: self.generation,
            spec: Some(spec.clone()),
            runs: 1,
        });
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.native = Some(super::jobs::native::Pool::start(KIND_FIXED, spec, 1));
        }
    }

    /// The pool's next instruction for the fixed point, once.
    pub fn take_request(&mut self) -> Option<Request> {
        self.request.take()
    }

    /// The job's row for `generation`.
    pub fn add_row(&mut self, generation: u64, line: &str) {
        if generation != self.generation {
            return;
        }
        let v: serde_json::Value = match serde_json::from_str(line) {
            Ok(v) => v,
            Err(e) => {
                self.fixed = Fixed::None(format!("unreadable answer: {e}"));
                return;
            }
        };
        self.fixed = match (
            v["fixed_point"]["msm_speed_mps"].as_f64(),
            v["spectral_radius"].as_f64(),
        ) {
            (Some(speed), Some(radius)) => Fixed::Found {
                speed,
                radius,
                exact: v["exact"].as_bool().unwrap_or(false),
            },
            _ if v["periodic"] == false => Fixed::Rough,
            _ => Fixed::None(v["note"].as_str().unwrap_or("no fixed point").to_string()),
        };
    }

    /// The job failed.
    pub fn failed(&mut self, generation: u64, message: &str) {
        if generation == self.generation {
            self.fixed = Fixed::None(message.to_string());
        }
    }

    /// The state as JSON: `pairs` (`[v_n, v_{n+1}]`, newest last), `fixed_point` (`msm_speed_mps`,
    /// `spectral_radius`, `exact`; null), `status` (`computing`, `found`, `rough`, `none`,
    /// `unknown`), `note`, `preset` (the link the fixed point is of), `rect`.
    pub fn state_json(&self, steps: &[StepRecord]) -> String {
        let (status, fp, note) = match &self.fixed {
            Fixed::Unknown => ("unknown", serde_json::Value::Null, None),
            Fixed::Computing => ("computing", serde_json::Value::Null, None),
            Fixed::Rough => (
                "rough",
                serde_json::Value::Null,
                Some("the terrain differs under every step: no fixed point".to_string()),
            ),
            Fixed::Found {
                speed,
                radius,
                exact,
            } => (
                "found",
                serde_json::json!({"msm_speed_mps": speed, "spectral_radius": radius, "exact": exact}),
                None,
            ),
            Fixed::None(why) => ("none", serde_json::Value::Null, Some(why.clone())),
        };
        let rect = self
            .drawn
            .map(|r| serde_json::json!([r.min.x, r.min.y, r.max.x, r.max.y]));
        serde_json::json!({
            "pairs": pairs(steps),
            "fixed_point": fp,
            "status": status,
            "note": note,
            "preset": self.key,
            "rect": rect,
        })
        .to_string()
    }

    /// Draws the map into `rect`.
    pub fn show(&mut self, ui: &mut egui::Ui, rect: egui::Rect, steps: &[StepRecord]) {
        let pts = pairs(steps);
        let mut lo: f64 = f64::INFINITY;
        let mut hi: f64 = f64::NEG_INFINITY;
        for p in &pts {
            lo = lo.min(p[0].min(p[1]));
            hi = hi.max(p[0].max(p[1]));
        }
        if let Fixed::Found { speed, .. } = self.fixed {
            lo = lo.min(speed);
            hi = hi.max(speed);
        }
        if !lo.is_finite() {
            (lo, hi) = (0.4, 1.0);
        }
        let pad = 0.1 * (hi - lo).max(0.02);
        let (lo, hi) = (lo - pad, hi + pad);
        let title = match &self.fixed {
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
        painter.rect_filled(rect, 0.0, Color32::WHITE);
        ui.scope_builder(egui::UiBuilder::new().max_rect(rect), |ui| {
            ui.label(
                egui::RichText::new(title)
                    .size(11.5)
                    .color(Color32::from_gray(60)),
            );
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
                            .color(Color32::from_gray(170))
                            .width(1.0),
                    );
                    for (i, q) in pts.iter().enumerate() {
                        // Older steps lighter.
                        let t = (i as f64 + 1.0) / n;
                        let g = (200.0 * (1.0 - t)) as u8;
                        p.points(
                            Points::new("", PlotPoints::from(vec![*q]))
                                .color(Color32::from_rgb(g, g, 255 - g / 2))
                                .radius(if i + 1 == pts.len() { 4.0 } else { 2.5 })
                                .filled(true),
                        );
                    }
                    if let Fixed::Found { speed, .. } = self.fixed {
                        p.points(
                            Points::new("fixed point", PlotPoints::from(vec![[speed, speed]]))
                                .shape(MarkerShape::Cross)
                                .radius(7.0)
                                .color(Color32::from_rgb(220, 40, 30)),
                        );
                    }
                });
            self.drawn = Some(resp.response.rect);
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_follow_consecutive_msms_and_rough_terrain_needs_no_job() {
        let rec = |v: f64| StepRecord {
            msm_speed: v,
            ..StepRecord::default()
        };
        let steps = [rec(0.1), rec(0.2), rec(f64::NAN), rec(0.4), rec(0.5)];
        assert_eq!(pairs(&steps), vec![[0.1, 0.2], [0.4, 0.5]]);
        let mut m = ReturnMap::default();
        let paper = biped_core::preset::builtin("paper").unwrap();
        m.tick(0.0, &paper);
        m.tick(1.0, &paper);
        assert_eq!(m.fixed, Fixed::Rough);
        assert_eq!(m.take_request().unwrap().spec, None);
        let g = m.generation;
        m.add_row(g, r#"{"fixed_point":{"msm_speed_mps":0.71},"spectral_radius":0.3,"exact":true,"periodic":true}"#);
        assert_eq!(
            m.fixed,
            Fixed::Found {
                speed: 0.71,
                radius: 0.3,
                exact: true
            }
        );
        m.add_row(g + 1, r#"{"periodic":false}"#);
        assert!(matches!(m.fixed, Fixed::Found { .. }));
    }
}
