//! The constraints between parameters: values each valid on its own (the registry checks those)
//! that cannot be used together. This is the one place they are written; a preset is checked
//! against them when it is edited ([`Preset::set`]), read from a link ([`super::parse_link`]) or
//! built from `--set` lists and sweep axes ([`Preset::validate`]). With every rule satisfied, no
//! preset the registry accepts can make the simulation panic or start in a state it cannot
//! integrate (the random-preset property test in `core/tests/presets.rs` holds us to that).

use super::Preset;
use crate::error::Error;
use crate::model::Model;
use crate::walk::substeps;

/// One constraint: the keys it involves and its check.
pub struct Rule {
    /// The registry keys whose values the rule relates; a link that set some of them has those
    /// reverted when the rule fails.
    pub keys: &'static [&'static str],
    /// The check: `Err` says why, naming the keys.
    pub check: fn(&Preset) -> Result<(), Error>,
}

/// Every constraint, in the order they are checked.
pub static RULES: &[Rule] = &[
    Rule {
        keys: &["fmin", "fmax"],
        check: force_clip_ordered,
    },
    Rule {
        keys: &["cdt", "dt"],
        check: |p| substeps(p.control.control_dt, p.sim.dt).map(|_| ()),
    },
    Rule {
        keys: &["lsh1", "lsh"],
        check: |p| com_on_link("lsh1", "lsh", p.body.shank.com, p.body.shank.length),
    },
    Rule {
        keys: &["lth1", "lth"],
        check: |p| com_on_link("lth1", "lth", p.body.thigh.com, p.body.thigh.length),
    },
    Rule {
        keys: &["lto1", "lto"],
        check: |p| com_on_link("lto1", "lto", p.body.torso.com, p.body.torso.length),
    },
    Rule {
        keys: &[
            "q0", "q1", "q2", "q3", "q4", "x0", "lsh", "lth", "lto", "terrain", "amp", "omega",
            "steph", "stepw", "seed", "slope", "incline",
        ],
        check: initial_pose_clear,
    },
];

fn force_clip_ordered(p: &Preset) -> Result<(), Error> {
    let [lo, hi] = p.control.height.f_clip;
    if lo <= hi {
        Ok(())
    } else {
        Err(Error::Conflict {
            first: "fmin",
            second: "fmax",
            message: format!(
                "the F_des clip must be ordered (F_des min {lo} N > F_des max {hi} N)"
            ),
        })
    }
}

fn com_on_link(com: &'static str, len: &'static str, c: f64, l: f64) -> Result<(), Error> {
    if c <= l {
        Ok(())
    } else {
        Err(Error::Conflict {
            first: com,
            second: len,
            message: format!(
                "the centre of mass ({c} m from the lower joint) must lie on the link ({l} m long)"
            ),
        })
    }
}

/// Deepest the swing foot may start inside the ground, m: a foot that starts touching lands at
/// once, which the contact model handles; deeper, the first step is a blow-up, not a landing.
pub const MAX_START_DEPTH: f64 = 0.01;

/// The walker must start above the ground: no joint and not the torso's top below the terrain
/// under it, and the swing foot at most [`MAX_START_DEPTH`] inside (the support foot stands on
/// the terrain at x0). A pose that starts inside the ground is not a walk that falls; it is a
/// set-up the simulation cannot start from.
fn initial_pose_clear(p: &Preset) -> Result<(), Error> {
    let model = Model::new(p.body)?;
    let terrain = p.terrain.terrain();
    let x0 = p.initial.x0;
    let mut q = [0.0; crate::model::NQ];
    q[0] = x0;
    q[1] = terrain.height(x0);
    q[2..].copy_from_slice(&p.initial.angles);
    let pts = model.points(&q);
    for (name, pt) in [
        ("support knee", pts.knee_st),
        ("hip", pts.hip),
        ("torso top", pts.torso_top),
        ("swing knee", pts.knee_sw),
        ("swing foot", pts.foot_sw),
    ] {
        let below = terrain.height(pt[0]) - pt[1];
        let allowed = if name == "swing foot" {
            MAX_START_DEPTH
        } else {
            0.0
        };
        if below > allowed {
            return Err(Error::Invalid {
                what: "initial pose (q0…q4, x0)",
                message: format!(
                    "the {name} would start {:.1} mm below the ground at x = {:.3} m",
                    below * 1000.0,
                    pt[0]
                ),
            });
        }
    }
    Ok(())
}

/// The first failing rule, if any.
pub(super) fn check_all(p: &Preset) -> Result<(), Error> {
    RULES.iter().try_for_each(|r| (r.check)(p))
}

/// The first failing rule that involves `key`, with the error naming `key` first.
pub(super) fn check_key(p: &Preset, key: &'static str) -> Result<(), Error> {
    for r in RULES.iter().filter(|r| r.keys.contains(&key)) {
        match (r.check)(p) {
            Ok(()) => {}
            Err(Error::Conflict {
                first,
                second,
                message,
            }) if second == key => {
                return Err(Error::Conflict {
                    first: second,
                    second: first,
                    message,
                })
            }
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// The rules that fail, for a link reader that reverts what it set.
pub(super) fn failing(p: &Preset) -> impl Iterator<Item = (&'static Rule, Error)> + '_ {
    RULES
        .iter()
        .filter_map(move |r| (r.check)(p).err().map(|e| (r, e)))
}
