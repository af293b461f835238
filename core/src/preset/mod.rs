//! Presets: the complete definition of a run, the built-in presets, the constraints between
//! parameters, and (in [`link`]) the versioned share-link fragment
//! (`v=1&preset=paper&kv=1.2&terrain=steps`).
//!
//! The registry ([`registry::PARAMS`]) is the one place where every parameter has its key, unit,
//! range, scale, meaning and paper equation; the CLI's `--set`, the share links, the browser panel,
//! the sweeps and the README table are all generated from it.

mod constraints;
pub mod link;
pub mod registry;

pub use constraints::Rule;
pub use link::{
    apply_set, comparison_fragment, event_text, fragment, link, map_part, parse_event, parse_link,
    tune_part, Notice, Parsed, LINK_VERSION, MAP_KEY, MAX_FRAGMENT, TUNE_KEY,
};
pub use registry::{param, param_or_err, Group, Kind, Param, Scale, GROUPS, PARAMS, TERRAIN_KINDS};

use crate::contact::ContactParams;
use crate::control::extensions::{Approach, ExtensionGains};
use crate::control::height::{HeightControl, HeightGains};
use crate::control::swing::SwingGains;
use crate::control::ControllerParams;
use crate::error::Error;
use crate::events::{self, Action, Event};
use crate::model::BodyParams;
use crate::sim::SimParams;
use crate::terrain::{ContactGeometry, Terrain, TerrainKind, PAPER_AMPLITUDE, PAPER_OMEGA};
use crate::walk::{FallParams, InitialState, WalkSetup, Walker};
use serde::Serialize;

/// Which terrain profile, with every profile's parameters kept so switching back and forth keeps
/// them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TerrainSpec {
    /// Which profile is in use.
    pub kind: TerrainKind,
    /// Eq. 25 amplitude A, m.
    pub amplitude: f64,
    /// Eq. 25 ω, 1/m.
    pub omega: f64,
    /// Random steps: peak-to-peak height, m.
    pub step_height: f64,
    /// Random steps: plateau width, m.
    pub step_width: f64,
    /// Random steps: seed.
    pub seed: u64,
    /// Slope angle, rad.
    pub slope: f64,
    /// Base incline under the plateau profiles (eq. 25, random steps), rad; 0 is level.
    pub incline: f64,
}

impl TerrainSpec {
    /// The terrain it describes.
    pub fn terrain(&self) -> Terrain {
        match self.kind {
            TerrainKind::Flat => Terrain::Flat,
            TerrainKind::Eq25 => Terrain::Eq25 {
                amplitude: self.amplitude,
                omega: self.omega,
                incline: self.incline,
            },
            TerrainKind::Steps => Terrain::Steps {
                height: self.step_height,
                width: self.step_width,
                seed: self.seed,
                incline: self.incline,
            },
            TerrainKind::Slope => Terrain::Slope { angle: self.slope },
        }
    }
}

impl Default for TerrainSpec {
    /// The paper's eq. 25 terrain; the other kinds' parameters are where switching to them
    /// starts (2-cm random steps 10 cm wide, a 0.05-rad slope).
    fn default() -> Self {
        Self {
            kind: TerrainKind::Eq25,
            amplitude: PAPER_AMPLITUDE,
            omega: PAPER_OMEGA,
            step_height: 0.02,
            step_width: 0.1,
            seed: 1,
            slope: 0.05,
            incline: 0.0,
        }
    }
}

/// Everything that defines a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Preset {
    /// The built-in preset this one starts from (links write only what differs from it).
    pub base: &'static str,
    /// Body (Table 1).
    pub body: BodyParams,
    /// Terrain.
    pub terrain: TerrainSpec,
    /// Ground model.
    pub contact: ContactParams,
    /// Physics step.
    pub sim: SimParams,
    /// Controller.
    pub control: ControllerParams,
    /// Fall detection.
    pub fall: FallParams,
    /// Initial state.
    pub initial: InitialState,
    /// Stop time (the browser pauses there; `biped run` uses it as the duration), s.
    pub until: Option<f64>,
    /// Timed parameter changes and pushes, in time order ([`crate::events`]).
    pub events: Vec<Event>,
}

impl Preset {
    /// The walk this preset defines.
    pub fn setup(&self) -> WalkSetup {
        WalkSetup {
            body: self.body,
            terrain: self.terrain.terrain(),
            contact: self.contact,
            sim: self.sim,
            control: self.control,
            fall: self.fall,
            initial: self.initial,
        }
    }

    /// The value of parameter `p`.
    pub fn get(&self, p: &Param) -> f64 {
        p.get(self)
    }

    /// Sets parameter `p` after checking its range and every constraint it takes part in (see
    /// [`constraints`](Rule)); a refused value leaves the preset as it was. This is what an edit
    /// in the panel or through the JS API does.
    pub fn set(&mut self, p: &Param, v: f64) -> Result<(), Error> {
        p.check(v)?;
        let old = p.get(self);
        p.put(self, v);
        if let Err(e) = constraints::check_key(self, p.key) {
            p.put(self, old);
            return Err(e);
        }
        Ok(())
    }

    /// Sets parameter `p` after checking its range only, for a batch of edits that is validated
    /// as a whole afterwards ([`Preset::validate`]): `--set` lists, links, sweep axes.
    pub fn assign(&mut self, p: &Param, v: f64) -> Result<(), Error> {
        p.check(v)?;
        p.put(self, v);
        Ok(())
    }

    /// Checks every constraint between parameters (the F_des clip, control period against
    /// physics step, the body's geometry, the initial pose), then every event against the
    /// parameters as the events before it leave them; the error names the keys.
    pub fn validate(&self) -> Result<(), Error> {
        constraints::check_all(self)?;
        let mut live = self.without_events();
        for e in &self.events {
            live.check_event(e)?;
            live.apply_event(e);
        }
        Ok(())
    }

    /// The same parameters without the events (what a run starts from).
    pub fn without_events(&self) -> Preset {
        Preset {
            events: Vec::new(),
            ..self.clone()
        }
    }

    /// Checks an event against this preset, taken as the parameters at the event's time (the
    /// preset with the events before it applied): a time within the run (before the stop time,
    /// when there is one), a live registry key other than the stop time with a valid value that
    /// keeps every constraint, or a push with valid numbers.
    pub fn check_event(&self, e: &Event) -> Result<(), Error> {
        let refuse = |message: String| Error::Event {
            event: registry::short(&link::event_text(e)),
            message,
        };
        if !e.time.is_finite() || e.time < 0.0 || e.time > registry::MAX_DURATION_S {
            return Err(refuse(format!(
                "time {} s is outside the run (0 … {} s)",
                e.time,
                registry::MAX_DURATION_S
            )));
        }
        let cdt = self.control.control_dt;
        if let Some(until) = self.until {
            if events::sample_index(e.time, cdt) >= libm::round(until / cdt) as u64 {
                return Err(refuse(format!(
                    "time {} s is not before the stop time until = {until} s",
                    e.time
                )));
            }
        }
        match e.action {
            Action::Push(p) => p.check().map_err(|m| refuse(format!("push: {m}"))),
            Action::Set { key, value } => {
                let p = registry::param_or_err(key).map_err(|err| refuse(err.to_string()))?;
                if p.key == "until" {
                    return Err(refuse(
                        "until is the run's stop time: it cannot change during the run".into(),
                    ));
                }
                if !p.live {
                    return Err(refuse(format!(
                        "{key} applies on reset, not during a run (only live parameters can be events)"
                    )));
                }
                let mut after = self.without_events();
                after.set(p, value).map_err(|err| refuse(err.to_string()))
            }
        }
    }

    /// The parameters after an event (a push changes none).
    pub fn apply_event(&mut self, e: &Event) {
        if let Action::Set { key, value } = e.action {
            if let Some(p) = param(key) {
                p.put(self, value);
            }
        }
    }

    /// Pushes every live parameter into a running walk (the controller's gains, the ground, the
    /// actuator limit, the fall criteria): a live edit in the tuner, or an event.
    pub fn apply_live(&self, w: &mut Walker) {
        let setup = self.setup();
        w.ctrl.params = setup.control;
        w.sim.contact = setup.contact;
        w.sim.params.torque_limit = setup.sim.torque_limit;
        w.setup.fall = setup.fall;
    }
}

/// A built-in preset.
pub struct Builtin {
    /// Name, as in `--preset NAME` and `preset=NAME`.
    pub name: &'static str,
    /// One line on what it shows.
    pub doc: &'static str,
    make: fn() -> Preset,
}

/// The paper's case: Table 1, Table 2, eq. 25 terrain (2 cm), 0.7 m/s ([`WalkSetup::paper`]).
pub(crate) fn paper() -> Preset {
    let s = WalkSetup::paper();
    Preset {
        base: "paper",
        body: s.body,
        terrain: TerrainSpec::default(),
        contact: s.contact,
        sim: s.sim,
        control: s.control,
        fall: s.fall,
        initial: s.initial,
        until: None,
        events: Vec::new(),
    }
}

/// The paper's case walked by the paper's controller with the extensions on (README,
/// "Extensions"; `core/src/control/extensions.rs`). The values are the best point of the search
/// of `core/examples/reach_search.rs` (an evolution strategy on the hardest cases of the reach
/// targets), taken as printed to four decimals: rounding them further moves the first steps
/// from Table 2 enough to change which of the roughest cases walk. They were checked on the full
/// grids of `core/examples/reach.rs`. Only the controller differs from `paper`: body, terrain,
/// ground and the initial state are the paper's. The extensions not listed stay off: each was
/// measured and did not pay on the grids (README, "What we tried").
pub(crate) fn robust() -> Preset {
    let paper = ControllerParams::default();
    let control = ControllerParams {
        // Gains the extensions change the best value of: with the landing approach the foot
        // lands where eq. (7) puts it, so the speed law needs far less gain (the paper's path
        // lands early and short, which weakens every placement).
        k_v: 0.0991,
        h1: 0.1395,
        h2: 0.0216,
        swing: SwingGains {
            kp_joint: [251.2249, 1369.6137],
            kd_joint: [24.5208, 40.9684],
            ..paper.swing
        },
        ext: ExtensionGains {
            alpha_min_fraction: 0.1276,
            step_length: 0.1666,
            step_speed_exponent: 0.9367,
            k_i: 0.0916,
            vault: 0.5815,
            slope_footholds: 6,
            approach: Approach {
                fraction: 0.6491,
                height: 0.052,
            },
            retraction: 0.0876,
            height_blend: true,
            height_arc: 0.9118,
        },
        ..paper
    };
    Preset {
        base: "robust",
        control,
        ..self::paper()
    }
}

/// The built-in presets.
pub static BUILTINS: &[Builtin] = &[
    Builtin {
        name: "paper",
        doc: "Section 4: Table 1 and 2, eq. 25 terrain (2 cm), desired MSM speed 0.7 m/s.",
        make: paper,
    },
    Builtin {
        name: "paper-position-control",
        doc: "The ablation: eqs. 23-24 replaced by a pure position servo of the hip height.",
        make: || Preset {
            base: "paper-position-control",
            control: ControllerParams {
                height: HeightGains {
                    law: HeightControl::Position,
                    ..ControllerParams::default().height
                },
                ..ControllerParams::default()
            },
            ..paper()
        },
    },
    Builtin {
        name: "paper-pure-sign",
        doc: "The paper's controller with pure sign() in eqs. 20 and 24 (no boundary layers).",
        make: || Preset {
            base: "paper-pure-sign",
            control: {
                let mut c = ControllerParams::default();
                c.torso.layer = 0.0;
                c.height.layer = 0.0;
                c
            },
            ..paper()
        },
    },
    Builtin {
        name: "flat",
        doc: "Flat ground, otherwise the paper's case.",
        make: || Preset {
            base: "flat",
            terrain: TerrainSpec {
                kind: TerrainKind::Flat,
                ..TerrainSpec::default()
            },
            ..paper()
        },
    },
    Builtin {
        name: "rough-steps",
        doc: "Seeded random plateaus, 2 cm peak-to-peak, 10 cm wide.",
        make: || Preset {
            base: "rough-steps",
            terrain: TerrainSpec {
                kind: TerrainKind::Steps,
                ..TerrainSpec::default()
            },
            ..paper()
        },
    },
    Builtin {
        name: "slow",
        doc: "The paper's terrain at a desired MSM speed of 0.5 m/s.",
        make: || Preset {
            base: "slow",
            control: ControllerParams {
                v_des: 0.5,
                ..ControllerParams::default()
            },
            ..paper()
        },
    },
    Builtin {
        name: "fast",
        doc: "The paper's terrain at a desired MSM speed of 0.9 m/s.",
        make: || Preset {
            base: "fast",
            control: ControllerParams {
                v_des: 0.9,
                ..ControllerParams::default()
            },
            ..paper()
        },
    },
    Builtin {
        name: "vertical-risers",
        doc:
            "Eq. 2 as printed: vertical penetration everywhere, so a riser acts as a jump in depth.",
        make: || Preset {
            base: "vertical-risers",
            contact: ContactParams {
                geometry: ContactGeometry::Vertical,
                ..ContactParams::default()
            },
            ..paper()
        },
    },
    Builtin {
        name: "robust",
        doc: "The paper's controller with the extensions on (rough and inclined ground, 0.3-1.3 m/s, any friction).",
        make: robust,
    },
    Builtin {
        name: "paper-hard-ground",
        doc: "The paper's case on the earlier default ground: K = 1e7, D = 2e5 (1.3 mm, nearly plastic landings; peaks of 4 kN).",
        make: || Preset {
            base: "paper-hard-ground",
            contact: ContactParams::hard(),
            ..paper()
        },
    },
];

/// The built-in preset called `name`.
pub fn builtin(name: &str) -> Option<Preset> {
    BUILTINS.iter().find(|b| b.name == name).map(|b| (b.make)())
}

/// Names of the built-in presets.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTINS.iter().map(|b| b.name).collect()
}

/// [`builtin`], or an error that lists the names.
pub fn builtin_or_err(name: &str) -> Result<Preset, Error> {
    builtin(name).ok_or_else(|| Error::UnknownPreset {
        name: registry::short(name),
        allowed: builtin_names().join(", "),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registry_keys_are_unique_and_defaults_in_range() {
        for (i, a) in PARAMS.iter().enumerate() {
            for b in &PARAMS[i + 1..] {
                assert_ne!(a.key, b.key);
            }
        }
        for b in BUILTINS {
            let p = (b.make)();
            assert_eq!(p.base, b.name);
            for param in PARAMS {
                let v = param.get(&p);
                if param.key == "until" {
                    continue;
                }
                param
                    .check(v)
                    .unwrap_or_else(|e| panic!("{}: default {v} invalid: {e}", b.name));
            }
        }
    }

    #[test]
    fn fragment_round_trips_and_is_minimal() {
        let mut p = builtin("paper").unwrap();
        assert_eq!(fragment(&p), "v=1&preset=paper");
        apply_set(&mut p, "kv=1.25").unwrap();
        apply_set(&mut p, "terrain=steps").unwrap();
        apply_set(&mut p, "seed=7").unwrap();
        let f = fragment(&p);
        assert_eq!(f, "v=1&preset=paper&kv=1.25&terrain=steps&seed=7");
        let back = parse_link(&f);
        assert!(back.notices.is_empty(), "{:?}", back.notices);
        assert_eq!(back.preset, p);
    }

    #[test]
    fn the_map_key_is_not_a_parameter_and_changes_nothing() {
        let plain = parse_link("v=1&preset=paper&kv=0.8");
        let with_map = parse_link("v=1&preset=paper&kv=0.8&map=amp=0:0.03:8;vdes=0.4:1.1:8");
        assert!(with_map.notices.is_empty(), "{:?}", with_map.notices);
        assert_eq!(with_map.preset, plain.preset);
        assert_eq!(
            map_part("http://x/#v=1&map=amp=0:0.03:8;seeds=2&kv=1").as_deref(),
            Some("amp=0:0.03:8;seeds=2")
        );
        assert_eq!(map_part("v=1&preset=paper"), None);
    }

    #[test]
    fn bad_parts_are_reported_and_the_rest_applied() {
        let r = parse_link("#v=1&kv=abc&zz=1&kp=1e99&h1=NaN&terrain=moon&ydes=0.75&junk");
        assert_eq!(r.preset.control.y_des, 0.75);
        let keys: Vec<&str> = r.notices.iter().map(|n| n.key.as_str()).collect();
        for k in ["kv", "zz", "kp", "h1", "terrain", "junk"] {
            assert!(keys.contains(&k), "{k} missing in {keys:?}");
        }
        let long = "a".repeat(MAX_FRAGMENT + 1);
        let r = parse_link(&long);
        assert_eq!(r.notices.len(), 1);
        assert!(r.notices[0].message.contains(&MAX_FRAGMENT.to_string()));
    }
}
