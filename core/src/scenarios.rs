//! Named scenario sets: the paper's case and its variations (terrains, plateau widths, seeds,
//! speeds). The reproduction tests, the generalisation table of the README and the gain search
//! of `examples/tune.rs` all draw on these, so they describe the same walks.

use crate::error::Error;
use crate::preset::{apply_set, builtin_or_err, param_or_err, Preset};
use crate::run::{walk, DEFAULT_DURATION_S};
use crate::walk::Walker;

/// One walk: a built-in preset, overrides, and the MSM speed it should settle at.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Human-readable name.
    pub name: String,
    /// Built-in preset it starts from.
    pub base: &'static str,
    /// `key=value` overrides.
    pub sets: Vec<String>,
    /// Desired MSM speed, m/s.
    pub v_des: f64,
}

impl Scenario {
    fn new(name: impl Into<String>, base: &'static str, sets: &[String], v_des: f64) -> Self {
        Self {
            name: name.into(),
            base,
            sets: sets.to_vec(),
            v_des,
        }
    }

    /// The same walk on another built-in preset (its overrides applied on top of `base`).
    pub fn on(&self, base: &'static str) -> Self {
        Self {
            base,
            ..self.clone()
        }
    }

    /// The preset, with `extra` overrides applied after the scenario's own.
    pub fn preset(&self, extra: &[String]) -> Result<Preset, Error> {
        let mut p = builtin_or_err(self.base)?;
        for s in self.sets.iter().chain(extra) {
            apply_set(&mut p, s)?;
        }
        p.validate()?;
        Ok(p)
    }
}

fn sets(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// The README's "Beyond the single case": flat ground; eq. 25 at four amplitudes up to 1 cm and four
/// plateau widths; random 2-cm steps of three widths and five seeds; 0.5 and 0.9 m/s on the paper's
/// terrain and on flat ground. 36 walks.
pub fn generalisation() -> Vec<Scenario> {
    let mut v = vec![Scenario::new("flat", "flat", &[], 0.7)];
    for amp in [0.0025, 0.005, 0.0075, 0.01] {
        for omega in [8.0, 11.0, 15.0, 19.0] {
            v.push(Scenario::new(
                format!("eq. 25, A = {amp} m, ω = {omega} 1/m"),
                "paper",
                &[format!("amp={amp}"), format!("omega={omega}")],
                0.7,
            ));
        }
    }
    for seed in 1..=5 {
        for width in [0.05, 0.1, 0.15] {
            v.push(Scenario::new(
                format!("random steps 2 cm, {width} m wide, seed {seed}"),
                "rough-steps",
                &[format!("seed={seed}"), format!("stepw={width}")],
                0.7,
            ));
        }
    }
    for speed in [0.5, 0.9] {
        let s = [format!("vdes={speed}")];
        v.push(Scenario::new(
            format!("paper terrain at {speed} m/s"),
            "paper",
            &s,
            speed,
        ));
        v.push(Scenario::new(
            format!("flat at {speed} m/s"),
            "flat",
            &s,
            speed,
        ));
    }
    v
}

/// The smaller set the gain search scores (a subset of [`generalisation`], kept distinct from
/// most of it so the defaults are checked on walks they were not chosen on).
pub fn tuning() -> Vec<Scenario> {
    let c =
        |name: &str, base: &'static str, s: &[&str], v: f64| Scenario::new(name, base, &sets(s), v);
    vec![
        c("paper", "paper", &[], 0.7),
        c("flat", "flat", &[], 0.7),
        c("a05", "paper", &["amp=0.005"], 0.7),
        c("w11", "paper", &["omega=11"], 0.7),
        c("w19", "paper", &["omega=19"], 0.7),
        c("st1", "rough-steps", &["seed=1"], 0.7),
        c("st2", "rough-steps", &["seed=2"], 0.7),
        c("st4w05", "rough-steps", &["seed=4", "stepw=0.05"], 0.7),
        c("v05", "paper", &["vdes=0.5"], 0.5),
        c("v09", "paper", &["vdes=0.9"], 0.9),
        c("v05flat", "flat", &["vdes=0.5"], 0.5),
        c("v09flat", "flat", &["vdes=0.9"], 0.9),
        c("w08", "paper", &["omega=8"], 0.7),
        c("st5w15", "rough-steps", &["seed=5", "stepw=0.15"], 0.7),
    ]
}

/// One target of the controller's reach: a name, what "reached" means for it, and its walks.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// Short name (`rough`, `steps`, `slope`, `speed`, `friction`).
    pub name: &'static str,
    /// What the target asks, in one line.
    pub doc: &'static str,
    /// Its walks (20 s each, on top of the preset under test).
    pub cases: Vec<Scenario>,
}

/// Tolerance of "walks": the mean settled MSM speed within this of the desired one, m/s.
pub const REACH_MSM_TOLERANCE: f64 = 0.05;

/// The grids of the controller-reach targets. The sets are written relative to `paper` (every
/// case sets its own terrain and speed), so [`Scenario::on`] runs the same walks on another
/// preset.
pub fn reach() -> Vec<Target> {
    let mut rough = Vec::new();
    for amp in [0.01, 0.015, 0.02] {
        for omega in [5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0, 25.0, 30.0] {
            rough.push(Scenario::new(
                format!("eq25 A={amp} w={omega}"),
                "paper",
                &[
                    "terrain=eq25".into(),
                    format!("amp={amp}"),
                    format!("omega={omega}"),
                ],
                0.7,
            ));
        }
    }
    let mut steps = Vec::new();
    for h in [0.03, 0.04] {
        for w in [0.03, 0.05, 0.1, 0.2, 0.3] {
            for seed in 1..=6 {
                steps.push(Scenario::new(
                    format!("steps h={h} w={w} seed={seed}"),
                    "paper",
                    &[
                        "terrain=steps".into(),
                        format!("steph={h}"),
                        format!("stepw={w}"),
                        format!("seed={seed}"),
                    ],
                    0.7,
                ));
            }
        }
    }
    let mut slope = Vec::new();
    for beta in [-0.1, -0.075, -0.05, -0.025, 0.025, 0.05, 0.075, 0.1] {
        slope.push(Scenario::new(
            format!("slope {beta}"),
            "paper",
            &["terrain=slope".into(), format!("slope={beta}")],
            0.7,
        ));
    }
    for beta in [-0.1, -0.05, 0.05, 0.1] {
        for (amp, omega) in [(0.01, 15.0), (0.02, 10.0)] {
            slope.push(Scenario::new(
                format!("incline {beta} + eq25 A={amp} w={omega}"),
                "paper",
                &[
                    "terrain=eq25".into(),
                    format!("incline={beta}"),
                    format!("amp={amp}"),
                    format!("omega={omega}"),
                ],
                0.7,
            ));
        }
    }
    let mut speed = Vec::new();
    for v in [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3] {
        for (ground, sets) in [("flat", "terrain=flat"), ("paper", "terrain=eq25")] {
            speed.push(Scenario::new(
                format!("{ground} v={v}"),
                "paper",
                &[sets.into(), format!("vdes={v}")],
                v,
            ));
        }
    }
    let mut friction = Vec::new();
    for mu in [0.25, 0.3, 0.35, 0.4, 0.5, 0.6, 0.7, 0.8] {
        for (ground, sets) in [("flat", "terrain=flat"), ("paper", "terrain=eq25")] {
            friction.push(Scenario::new(
                format!("{ground} mu={mu}"),
                "paper",
                &[sets.into(), format!("mu={mu}")],
                0.7,
            ));
        }
    }
    vec![
        Target {
            name: "rough",
            doc: "eq. 25 up to A = 0.02 m (4 cm peak-to-peak) at every ω in 5–30 1/m",
            cases: rough,
        },
        Target {
            name: "steps",
            doc: "random steps up to 4 cm, plateaus 0.03–0.3 m wide, any seed",
            cases: steps,
        },
        Target {
            name: "slope",
            doc: "slopes −0.1 … +0.1 rad, and an incline under eq. 25 roughness",
            cases: slope,
        },
        Target {
            name: "speed",
            doc: "desired MSM speeds 0.3–1.3 m/s on flat ground and the paper's terrain",
            cases: speed,
        },
        Target {
            name: "friction",
            doc: "ground friction μ 0.25–0.8 on flat ground and the paper's terrain",
            cases: friction,
        },
    ]
}

/// A change made in the tuner while the walker walks: at `at` seconds `key` takes `value`, as
/// the panel does it (the edited preset's controller parameters replace the running ones).
#[derive(Clone, Debug, PartialEq)]
pub struct LiveChange {
    /// Human-readable name.
    pub name: &'static str,
    /// Overrides of the walk before the change (relative to the preset under test).
    pub sets: Vec<String>,
    /// When the change is made, s.
    pub at: f64,
    /// The parameter changed (a live one).
    pub key: &'static str,
    /// Its new value.
    pub value: LiveValue,
    /// The MSM speed the walk should hold after the change, m/s.
    pub v_final: f64,
}

/// The new value of a [`LiveChange`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LiveValue {
    /// This value.
    To(f64),
    /// The preset's value times this factor.
    Times(f64),
}

/// The outcome of a [`LiveChange`] walk.
#[derive(Clone, Debug)]
pub struct LiveOutcome {
    /// The walk after 20 s (or its fall).
    pub walker: Walker,
    /// Mean MSM speed over the last [`LIVE_SETTLE_WINDOW_S`] of the walk, m/s (NaN if none).
    pub late_msm_mean: f64,
}

/// The window at the end of a live-change walk over which its speed is judged, s.
pub const LIVE_SETTLE_WINDOW_S: f64 = 5.0;

impl LiveChange {
    /// Walks `base` (a built-in preset) with `extra` overrides for 20 s, making the change at
    /// [`LiveChange::at`].
    pub fn walk(&self, base: &str, extra: &[String]) -> Result<LiveOutcome, Error> {
        let mut p = builtin_or_err(base)?;
        for s in self.sets.iter().chain(extra) {
            apply_set(&mut p, s)?;
        }
        let mut w = walk(&p, self.at, |_| {})?;
        let key = param_or_err(self.key)?;
        let value = match self.value {
            LiveValue::To(v) => v,
            LiveValue::Times(f) => f * p.get(key),
        };
        p.set(key, value)?;
        w.ctrl.params = p.control;
        let t_end = DEFAULT_DURATION_S;
        w.run_until(t_end, |_| {});
        let late: Vec<f64> = w
            .metrics
            .steps
            .iter()
            .filter(|s| s.msm_time >= t_end - LIVE_SETTLE_WINDOW_S)
            .map(|s| s.msm_speed)
            .collect();
        let late_msm_mean = if late.is_empty() {
            f64::NAN
        } else {
            late.iter().sum::<f64>() / late.len() as f64
        };
        Ok(LiveOutcome {
            walker: w,
            late_msm_mean,
        })
    }
}

/// The live changes of the reach targets: a speed step 0.5 → 1.1 m/s (on the paper's terrain and
/// on flat ground) and the speed gain K_v tripled or cut to 0.3×, each at 10 s of a 20-s walk.
pub fn live_changes() -> Vec<LiveChange> {
    vec![
        LiveChange {
            name: "speed step 0.5 → 1.1 m/s at 10 s, paper terrain",
            sets: sets(&["terrain=eq25", "vdes=0.5"]),
            at: 10.0,
            key: "vdes",
            value: LiveValue::To(1.1),
            v_final: 1.1,
        },
        LiveChange {
            name: "speed step 0.5 → 1.1 m/s at 10 s, flat",
            sets: sets(&["terrain=flat", "vdes=0.5"]),
            at: 10.0,
            key: "vdes",
            value: LiveValue::To(1.1),
            v_final: 1.1,
        },
        LiveChange {
            name: "K_v × 3 at 10 s, paper terrain",
            sets: sets(&["terrain=eq25"]),
            at: 10.0,
            key: "kv",
            value: LiveValue::Times(3.0),
            v_final: 0.7,
        },
        LiveChange {
            name: "K_v × 0.3 at 10 s, paper terrain",
            sets: sets(&["terrain=eq25"]),
            at: 10.0,
            key: "kv",
            value: LiveValue::Times(0.3),
            v_final: 0.7,
        },
    ]
}
