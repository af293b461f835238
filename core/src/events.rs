//! Timed events of a run: a change of a live parameter, or a push on the torso, each at a time T
//! of simulated time. They are part of a run's definition (the preset, hence the share link as
//! `e=T:KEY=VALUE` and `e=T:push=IX,IY,DUR`), so the CLI, the WebAssembly core and the tuner
//! replay the same experiment to the same trace hash.
//!
//! An event applies at the first control sample at or after T, and events apply in time order
//! (events at one sample in the order they were given). Times become sample indices once, here
//! ([`sample_index`]), so every front end agrees on the sample. A push delivers its impulse as a
//! constant force on the torso's centre of mass over whole control periods (world axes); pushes
//! that overlap add up. What a parameter change does to the walk is the preset's business (the
//! registry maps keys to fields): this module only says when.

use crate::error::Error;
use crate::walk::Walker;
use serde::Serialize;

/// Largest impulse of one push, N·s, per axis (the whole walker moving at about 15 m/s: far past
/// any fall, still a number the integrator survives long enough to report the fall).
pub const MAX_PUSH_IMPULSE: f64 = 1000.0;
/// Longest push, s.
pub const MAX_PUSH_DURATION: f64 = 60.0;
/// Label of a push in the link syntax and in the trace hash.
pub const PUSH: &str = "push";

/// A push: an impulse delivered as a constant force on the torso's centre of mass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Push {
    /// Impulse `[I_x, I_y]`, N·s, world axes (x forward, y up).
    pub impulse: [f64; 2],
    /// How long the force acts, s (rounded to whole control periods, at least one).
    pub duration: f64,
}

impl Push {
    /// Checks the numbers; the error says which is wrong.
    pub fn check(&self) -> Result<(), Error> {
        for (part, v) in [("IX", self.impulse[0]), ("IY", self.impulse[1])] {
            if !v.is_finite() || v.abs() > MAX_PUSH_IMPULSE {
                return Err(Error::Push {
                    part,
                    value: v,
                    limit: MAX_PUSH_IMPULSE,
                });
            }
        }
        let d = self.duration;
        if !d.is_finite() || d <= 0.0 || d > MAX_PUSH_DURATION {
            return Err(Error::Push {
                part: "DUR",
                value: d,
                limit: MAX_PUSH_DURATION,
            });
        }
        Ok(())
    }

    /// Control periods the force lasts: the duration rounded to whole periods, at least one.
    pub fn periods(&self, control_dt: f64) -> u64 {
        (libm::round(self.duration / control_dt) as u64).max(1)
    }

    /// The constant force, N: the impulse over the periods it lasts, so the impulse delivered is
    /// the one asked for even when the duration is not a whole number of periods.
    pub fn force(&self, control_dt: f64) -> [f64; 2] {
        let t = self.periods(control_dt) as f64 * control_dt;
        [self.impulse[0] / t, self.impulse[1] / t]
    }
}

/// What an event does.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Action {
    /// Sets a live parameter (a registry key; the value as the registry stores it: choices and
    /// flags as their index).
    Set {
        /// Registry key.
        key: &'static str,
        /// New value.
        value: f64,
    },
    /// Pushes the torso.
    Push(Push),
}

impl Action {
    /// The label the trace hash and the link write: the key, or "push".
    pub fn label(&self) -> &'static str {
        match self {
            Action::Set { key, .. } => key,
            Action::Push(_) => PUSH,
        }
    }
}

/// One event: an action at a time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Event {
    /// Simulated time, s; the event applies at the first control sample at or after it.
    pub time: f64,
    /// What happens.
    pub action: Action,
}

/// Tolerance of "at" a sample, in samples: a time typed as a decimal (2.35 s) lands on the
/// sample it names although 2.35 / 0.001 is not exactly 2350 in binary.
const ON_SAMPLE: f64 = 1e-6;

/// Index of the first control sample at or after `time` (samples are at `k · control_dt`).
pub fn sample_index(time: f64, control_dt: f64) -> u64 {
    if time.is_nan() || time <= 0.0 {
        return 0;
    }
    let r = time / control_dt;
    let n = libm::round(r);
    let k = if (r - n).abs() <= ON_SAMPLE {
        n
    } else {
        libm::ceil(r)
    };
    k as u64
}

/// The shortest decimal time that names control sample `k` (2.35, not 2.3500000000000001), for
/// events the tuner records and for stop times.
pub fn sample_time(k: u64, control_dt: f64) -> f64 {
    let exact = k as f64 * control_dt;
    for digits in 0..=12 {
        let scale = libm::pow(10.0, digits as f64);
        let t = libm::round(exact * scale) / scale;
        if sample_index(t, control_dt) == k && (t - exact).abs() <= 0.5 * control_dt {
            return t;
        }
    }
    exact
}

/// Stable sort by time: the order events apply in.
pub fn sort(events: &mut [Event]) {
    events.sort_by(|a, b| a.time.total_cmp(&b.time));
}

/// One event with its control samples worked out.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Scheduled {
    event: Event,
    /// The sample it applies at.
    start: u64,
    /// For a push: the first sample after it (its force acts on samples `start..end`).
    end: u64,
    /// For a push: its force, N.
    force: [f64; 2],
}

/// The events of a run as control samples, in the order they apply.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    items: Vec<Scheduled>,
    control_dt: f64,
}

impl Schedule {
    /// The schedule of `events` at control period `control_dt` (sorted by time, stably).
    pub fn new(events: &[Event], control_dt: f64) -> Self {
        let mut sorted = events.to_vec();
        sort(&mut sorted);
        let items = sorted
            .into_iter()
            .map(|event| {
                let start = sample_index(event.time, control_dt);
                let (end, force) = match event.action {
                    Action::Push(p) => (start + p.periods(control_dt), p.force(control_dt)),
                    Action::Set { .. } => (start, [0.0; 2]),
                };
                Scheduled {
                    event,
                    start,
                    end,
                    force,
                }
            })
            .collect();
        Self { items, control_dt }
    }

    /// No events at all.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The events, in the order they apply.
    pub fn events(&self) -> impl Iterator<Item = &Event> + '_ {
        self.items.iter().map(|s| &s.event)
    }

    /// The control period the sample indices are in, s.
    pub fn control_dt(&self) -> f64 {
        self.control_dt
    }

    /// The cursor of a walk about to take sample `k`: the first event at or after it.
    pub fn cursor(&self, k: u64) -> usize {
        self.items.partition_point(|s| s.start < k)
    }

    /// Applies what is due before `w` takes its next sample `k`: every event at `k` is added to
    /// the trace hash and each parameter change is handed to `set` (in order); then the sum of
    /// the pushes acting on sample `k` becomes the walker's external force (none when no push
    /// acts). `cursor` is [`Schedule::cursor`] of `k` and moves past the events applied. Returns
    /// whether `set` was called. No allocation.
    pub fn begin_sample(
        &self,
        cursor: &mut usize,
        w: &mut Walker,
        mut set: impl FnMut(&'static str, f64),
    ) -> bool {
        let k = w.samples();
        let mut changed = false;
        while let Some(s) = self.items.get(*cursor) {
            if s.start > k {
                break;
            }
            match s.event.action {
                Action::Set { key, value } => {
                    w.hash_event(key, &[value]);
                    set(key, value);
                    changed = true;
                }
                Action::Push(p) => {
                    w.hash_event(PUSH, &[p.impulse[0], p.impulse[1], p.duration]);
                }
            }
            *cursor += 1;
        }
        let mut force: Option<[f64; 2]> = None;
        for s in &self.items[..*cursor] {
            if matches!(s.event.action, Action::Push(_)) && s.start <= k && k < s.end {
                let f = force.get_or_insert([0.0; 2]);
                f[0] += s.force[0];
                f[1] += s.force[1];
            }
        }
        w.set_external_force(force);
        changed
    }

    /// Adds an event at sample `k` (the tuner's edits and pokes) after every event already at or
    /// before `k`, so cursors of walks at or before `k` stay valid. Its time must name `k`.
    pub fn insert(&mut self, event: Event) {
        let start = sample_index(event.time, self.control_dt);
        let (end, force) = match event.action {
            Action::Push(p) => (start + p.periods(self.control_dt), p.force(self.control_dt)),
            Action::Set { .. } => (start, [0.0; 2]),
        };
        let at = self.items.partition_point(|s| s.start <= start);
        self.items.insert(
            at,
            Scheduled {
                event,
                start,
                end,
                force,
            },
        );
    }

    /// Drops every event that applies after sample `k` (the old future of a fork).
    pub fn truncate_after(&mut self, k: u64) {
        let keep = self.items.partition_point(|s| s.start <= k);
        self.items.truncate(keep);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_name_the_first_sample_at_or_after_them() {
        let dt = 1e-3;
        assert_eq!(sample_index(0.0, dt), 0);
        assert_eq!(sample_index(-1.0, dt), 0);
        assert_eq!(sample_index(2.35, dt), 2350);
        assert_eq!(sample_index(0.3, dt), 300);
        assert_eq!(sample_index(0.0001, dt), 1);
        assert_eq!(sample_index(0.0015, dt), 2);
        assert_eq!(sample_index(1.9999, dt), 2000);
        for k in [0, 1, 7, 300, 2350, 12_345, 119_999] {
            let t = sample_time(k, dt);
            assert_eq!(sample_index(t, dt), k, "{t}");
            assert!(format!("{t}").len() <= 8, "{t}");
        }
        assert_eq!(sample_time(2350, dt), 2.35);
        assert_eq!(sample_time(7, 2e-3), 0.014);
    }

    #[test]
    fn a_push_delivers_its_impulse_over_whole_periods() {
        let p = Push {
            impulse: [20.0, -5.0],
            duration: 0.1,
        };
        assert_eq!(p.periods(1e-3), 100);
        let f = p.force(1e-3);
        assert!((f[0] - 200.0).abs() < 1e-9 && (f[1] + 50.0).abs() < 1e-9);
        let short = Push {
            impulse: [1.0, 0.0],
            duration: 1e-5,
        };
        assert_eq!(short.periods(1e-3), 1);
        assert!((short.force(1e-3)[0] - 1000.0).abs() < 1e-9);
        assert!(p.check().is_ok());
        for bad in [
            Push {
                impulse: [f64::NAN, 0.0],
                duration: 0.1,
            },
            Push {
                impulse: [0.0, 2000.0],
                duration: 0.1,
            },
            Push {
                impulse: [1.0, 0.0],
                duration: 0.0,
            },
            Push {
                impulse: [1.0, 0.0],
                duration: 100.0,
            },
        ] {
            assert!(bad.check().is_err(), "{bad:?}");
        }
    }

    #[test]
    fn the_schedule_keeps_time_order_and_inserts_after_equal_samples() {
        let set = |t, v| Event {
            time: t,
            action: Action::Set {
                key: "kv",
                value: v,
            },
        };
        let mut s = Schedule::new(&[set(2.0, 1.0), set(1.0, 2.0), set(1.0, 3.0)], 1e-3);
        let vals: Vec<f64> = s
            .events()
            .map(|e| match e.action {
                Action::Set { value, .. } => value,
                Action::Push(_) => f64::NAN,
            })
            .collect();
        assert_eq!(vals, [2.0, 3.0, 1.0]);
        assert_eq!(s.cursor(1000), 0);
        assert_eq!(s.cursor(1001), 2);
        s.insert(set(1.0, 4.0));
        // After the two already at sample 1000, before the one at 2000.
        let vals: Vec<f64> = s
            .events()
            .map(|e| match e.action {
                Action::Set { value, .. } => value,
                Action::Push(_) => f64::NAN,
            })
            .collect();
        assert_eq!(vals, [2.0, 3.0, 4.0, 1.0]);
        assert_eq!(s.cursor(1001), 3);
        s.truncate_after(1000);
        assert_eq!(s.events().count(), 3);
    }
}
