//! The live return map's job: the fixed point of the step-to-step map of the preset being
//! tuned, where the terrain allows one (flat ground, slopes) — `biped stability`'s
//! (`analysis::stability::fixed_point`), computed off the main thread ([`super::Slot`]) for the
//! preset as it is, again after every edit (debounced). The map itself (the MSM speed of step
//! n against n+1 of the walk shown) is drawn by `ui::views::return_map`.

use super::Slot;
use biped_core::analysis::stability;
use biped_core::jobs::{JobKind, JobSpec};
use biped_core::metrics::StepRecord;
use biped_core::preset::{fragment, Preset};
use serde::Deserialize;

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

/// What the tuner reads of a fixed-point row (`stability::QuickFixedPoint`'s JSON).
#[derive(Clone, Debug, Deserialize)]
pub struct FixedRow {
    periodic: bool,
    fixed_point: Option<FixedPointRow>,
    exact: Option<bool>,
    spectral_radius: Option<f64>,
    note: Option<String>,
}

#[derive(Clone, Debug, Deserialize)]
struct FixedPointRow {
    msm_speed_mps: f64,
}

/// The live return map's state.
pub struct ReturnMap {
    /// The fixed point of `key`'s preset.
    pub fixed: Fixed,
    key: String,
    pending: (String, f64),
    slot: Slot<FixedRow>,
    /// The plot's rectangle on the screen last frame, `[x0, y0, x1, y1]` points.
    pub drawn: Option<[f32; 4]>,
}

impl Default for ReturnMap {
    fn default() -> Self {
        Self {
            fixed: Fixed::Unknown,
            key: String::new(),
            pending: (String::new(), f64::NEG_INFINITY),
            slot: Slot::new(JobKind::Fixed),
            drawn: None,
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

    /// The link the fixed point is of.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// Once a frame: follows the preset (debounced) and collects the desktop thread's answer.
    pub fn tick(&mut self, now: f64, preset: &Preset) {
        let key = Self::key_of(preset);
        if key != self.pending.0 {
            self.pending = (key.clone(), now);
        }
        if key != self.key && now - self.pending.1 >= DEBOUNCE_S {
            self.key = key;
            self.start(preset, now);
        }
        for p in self.slot.poll(now) {
            match p {
                super::Polled::Row(_) => self.read_row(),
                super::Polled::Failed(why) => self.fixed = Fixed::None(why),
            }
        }
    }

    fn start(&mut self, preset: &Preset, now: f64) {
        if !stability::periodic(&preset.setup().terrain) {
            self.slot.stop();
            self.fixed = Fixed::Rough;
            return;
        }
        self.fixed = Fixed::Computing;
        self.slot.start(
            JobSpec::Fixed {
                link: self.key.clone(),
            },
            1,
            now,
        );
    }

    /// The slot's next instruction for the page's pool, once.
    pub fn take_request(&mut self) -> Option<super::Request> {
        self.slot.take_request()
    }

    /// The job's row for `generation`.
    pub fn add_row(&mut self, generation: u64, index: usize, line: &str, now: f64) {
        if self.slot.add_row(generation, index, line, now) {
            self.read_row();
        } else if let Some(n) = self.slot.notices.last() {
            if self.slot.is_current(generation) {
                self.fixed = Fixed::None(n.clone());
            }
        }
    }

    fn read_row(&mut self) {
        let Some(r) = self.slot.row(0).map(|r| &r.value) else {
            return;
        };
        self.fixed = match (&r.fixed_point, r.spectral_radius) {
            (Some(f), Some(radius)) => Fixed::Found {
                speed: f.msm_speed_mps,
                radius,
                exact: r.exact.unwrap_or(false),
            },
            _ if !r.periodic => Fixed::Rough,
            _ => Fixed::None(r.note.clone().unwrap_or_else(|| "no fixed point".into())),
        };
    }

    /// The job failed.
    pub fn failed(&mut self, generation: u64, message: &str) {
        if self.slot.failed(generation, message) {
            self.fixed = Fixed::None(message.to_string());
        }
    }

    /// Whether the fixed point is being computed.
    pub fn computing(&self) -> bool {
        self.fixed == Fixed::Computing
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
        m.slot.threads = false;
        let paper = biped_core::preset::builtin("paper").unwrap();
        m.tick(0.0, &paper);
        m.tick(1.0, &paper);
        assert_eq!(m.fixed, Fixed::Rough);
        assert_eq!(m.take_request().unwrap().spec, None);
        let flat = biped_core::preset::builtin("flat").unwrap();
        m.tick(2.0, &flat);
        m.tick(3.0, &flat);
        assert_eq!(m.fixed, Fixed::Computing);
        let g = m.take_request().unwrap().generation;
        m.add_row(g, 0, r#"{"fixed_point":{"msm_speed_mps":0.71},"spectral_radius":0.3,"exact":true,"periodic":true,"note":null}"#, 3.1);
        assert_eq!(
            m.fixed,
            Fixed::Found {
                speed: 0.71,
                radius: 0.3,
                exact: true
            }
        );
        m.add_row(g + 1, 0, r#"{"periodic":false}"#, 3.2);
        assert!(matches!(m.fixed, Fixed::Found { .. }));
    }
}
