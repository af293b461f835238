//! The parameter registry: the one place where every parameter of a run has its key, unit,
//! range, scale, meaning, paper equation, panel group and visibility. The CLI's `--set`, the
//! share links, the browser panel, the sweeps and the README table are all generated from it.

use super::{Preset, TerrainSpec};
use crate::control::height::{HeightControl, Tau0};
use crate::control::swing::SwingTracking;
use crate::control::FirstStep;
use crate::error::Error;
use crate::model::Side;
use crate::sim::Integrator;
use crate::terrain::{ContactGeometry, TerrainKind};

/// Largest seed: the largest integer a JavaScript number (and an f64) holds exactly.
pub const MAX_SEED: f64 = 9007199254740991.0;
/// Longest run, s (a day).
pub const MAX_DURATION_S: f64 = 86400.0;

/// What kind of value a parameter holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A real number.
    Real,
    /// A whole number.
    Int,
    /// On or off.
    Bool,
    /// One of the named options (stored as the index).
    Choice(&'static [&'static str]),
}

/// How a parameter's values are best spread: evenly, or by ratios (gains and contact constants
/// that span decades). Sliders and the sweeps' default axes follow it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Evenly spaced values.
    Linear,
    /// Evenly spaced logarithms.
    Log,
}

/// A panel group: its key in [`Param::group`], its title, and whether it starts open.
#[derive(Clone, Copy, Debug)]
pub struct Group {
    /// Key used by the parameters.
    pub key: &'static str,
    /// Title shown in the panel.
    pub title: &'static str,
    /// Open when the panel first shows.
    pub open: bool,
}

/// Panel groups in display order.
pub static GROUPS: &[Group] = &[
    Group {
        key: "speed",
        title: "Speed law (eqs. 4–7)",
        open: true,
    },
    Group {
        key: "swing",
        title: "Swing foot (eqs. 8–15)",
        open: false,
    },
    Group {
        key: "torso",
        title: "Torso posture (eq. 20)",
        open: false,
    },
    Group {
        key: "height",
        title: "Hip height and force (eqs. 23–24)",
        open: false,
    },
    Group {
        key: "ext",
        title: "Extensions beyond the paper (off = paper)",
        open: false,
    },
    Group {
        key: "terrain",
        title: "Terrain (eq. 25) — on reset",
        open: false,
    },
    Group {
        key: "contact",
        title: "Ground contact (eq. 2)",
        open: false,
    },
    Group {
        key: "control",
        title: "Control and actuators",
        open: false,
    },
    Group {
        key: "body",
        title: "Body, Table 1 — on reset",
        open: false,
    },
    Group {
        key: "initial",
        title: "Initial state, Table 2 — on reset",
        open: false,
    },
    Group {
        key: "sim",
        title: "Simulation",
        open: false,
    },
    Group {
        key: "run",
        title: "Run",
        open: false,
    },
];

/// One entry of the registry.
pub struct Param {
    /// Link and `--set` key: short, stable.
    pub key: &'static str,
    /// Panel group ([`GROUPS`]).
    pub group: &'static str,
    /// Symbol or short name as the paper writes it.
    pub label: &'static str,
    /// Unit ("" for none).
    pub unit: &'static str,
    /// Smallest allowed value.
    pub min: f64,
    /// Largest allowed value.
    pub max: f64,
    /// Value kind.
    pub kind: Kind,
    /// Meaning, effect and why the default was chosen.
    pub doc: &'static str,
    /// Where it appears in the paper ("" when it does not).
    pub eq: &'static str,
    /// Takes effect immediately on a running walk (gains) rather than at the next reset.
    pub live: bool,
    /// How values are spread on sliders and sweep axes.
    pub scale: Scale,
    /// The span a slider covers when the valid range is far wider than anything useful (typing
    /// a value beyond it still works, up to the valid range).
    pub slider: Option<(f64, f64)>,
    /// Whether the parameter matters for this preset (the panel hides it otherwise: the
    /// eq. 25 amplitude on flat ground, task-space gains with joint-space tracking …).
    pub shown: fn(&Preset) -> bool,
    get: fn(&Preset) -> f64,
    set: fn(&mut Preset, f64),
}

impl std::fmt::Debug for Param {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Param").field("key", &self.key).finish()
    }
}

fn always(_: &Preset) -> bool {
    true
}
fn no_get(_: &Preset) -> f64 {
    0.0
}
fn no_set(_: &mut Preset, _: f64) {}
fn joint_space(p: &Preset) -> bool {
    p.control.swing.tracking == SwingTracking::JointSpace
}
fn task_space(p: &Preset) -> bool {
    p.control.swing.tracking == SwingTracking::TaskSpace
}
fn position_law(p: &Preset) -> bool {
    p.control.height.law == HeightControl::Position
}

/// The defaults every entry starts from: linear scale, the whole range on the slider, always
/// shown (the macros below fill in the rest).
const BASE: Param = Param {
    key: "",
    group: "",
    label: "",
    unit: "",
    min: 0.0,
    max: 0.0,
    kind: Kind::Real,
    doc: "",
    eq: "",
    live: false,
    scale: Scale::Linear,
    slider: None,
    shown: always,
    get: no_get,
    set: no_set,
};

impl Param {
    const fn log(mut self) -> Self {
        self.scale = Scale::Log;
        self
    }

    const fn slider(mut self, lo: f64, hi: f64) -> Self {
        self.slider = Some((lo, hi));
        self
    }

    const fn shown_if(mut self, f: fn(&Preset) -> bool) -> Self {
        self.shown = f;
        self
    }

    /// The slider's span: [`Param::slider`] or the valid range.
    pub fn slider_range(&self) -> (f64, f64) {
        self.slider.unwrap_or((self.min, self.max))
    }

    /// The value in a preset.
    pub fn get(&self, p: &Preset) -> f64 {
        (self.get)(p)
    }

    /// Writes a checked value into a preset (see [`Preset::set`], which also checks the
    /// constraints between parameters).
    pub(super) fn put(&self, p: &mut Preset, v: f64) {
        (self.set)(p, v)
    }

    fn unit_suffix(&self) -> String {
        if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        }
    }

    /// Checks a value: finite, within range, whole for integers, a valid index for choices.
    pub fn check(&self, v: f64) -> Result<(), Error> {
        let key = self.key;
        if !v.is_finite() {
            return Err(Error::NotFinite { key });
        }
        match self.kind {
            Kind::Int | Kind::Choice(_) | Kind::Bool if v.fract() != 0.0 => {
                return Err(Error::NotWhole { key });
            }
            _ => {}
        }
        if v < self.min || v > self.max {
            return Err(Error::OutOfRange {
                key,
                value: self.format(v),
                min: self.format(self.min),
                max: self.format(self.max),
                unit: self.unit_suffix(),
            });
        }
        Ok(())
    }

    /// The nearest value the parameter accepts (clamped into range, rounded for whole kinds),
    /// or None for a value that is not a number.
    pub fn nearest(&self, v: f64) -> Option<f64> {
        if v.is_nan() {
            return None;
        }
        let v = v.max(self.min).min(self.max);
        Some(match self.kind {
            Kind::Real => v,
            _ => libm::round(v),
        })
    }

    /// Parses a value as written in a link or `--set`.
    pub fn parse(&self, text: &str) -> Result<f64, Error> {
        let key = self.key;
        let t = text.trim();
        let unreadable = |expected| Error::Unreadable {
            key,
            text: short(t),
            expected,
        };
        let v = match self.kind {
            Kind::Choice(names) => match names.iter().position(|n| n.eq_ignore_ascii_case(t)) {
                Some(i) => i as f64,
                None => {
                    return Err(Error::UnknownChoice {
                        key,
                        text: short(t),
                        allowed: names.join(", "),
                    })
                }
            },
            Kind::Bool => match t.to_ascii_lowercase().as_str() {
                "1" | "true" | "on" | "yes" => 1.0,
                "0" | "false" | "off" | "no" => 0.0,
                _ => return Err(unreadable("on/off (allowed: true, false, on, off, 1, 0)")),
            },
            Kind::Int => t
                .parse::<u64>()
                .map(|v| v as f64)
                .map_err(|_| unreadable("a whole number"))?,
            Kind::Real => {
                let v: f64 = t.parse().map_err(|_| unreadable("a number"))?;
                if !v.is_finite() {
                    return Err(unreadable("a finite number"));
                }
                v
            }
        };
        self.check(v)?;
        Ok(v)
    }

    /// Writes a value as links and `--set` read it (shortest exact form for reals).
    pub fn format(&self, v: f64) -> String {
        match self.kind {
            Kind::Choice(names) => names
                .get(v as usize)
                .map(|s| s.to_string())
                .unwrap_or_else(|| format!("{v}")),
            Kind::Bool => if v != 0.0 { "true" } else { "false" }.to_string(),
            Kind::Int => format!("{}", v as u64),
            Kind::Real => format!("{v}"),
        }
    }
}

/// Trims a quoted value so a message stays one readable line (control characters shown as '�').
pub(super) fn short(t: &str) -> String {
    let clean: String = t
        .chars()
        .map(|c| if c.is_control() { '\u{FFFD}' } else { c })
        .collect();
    if clean.chars().count() > 24 {
        format!("{}…", clean.chars().take(24).collect::<String>())
    } else {
        clean
    }
}

fn b(v: bool) -> f64 {
    if v {
        1.0
    } else {
        0.0
    }
}

macro_rules! real {
    ($key:literal, $group:literal, $label:literal, $unit:literal, $min:expr, $max:expr, $eq:literal, $live:expr, $doc:literal, |$p:ident| $field:expr) => {
        Param {
            get: |$p: &Preset| $field,
            set: |$p: &mut Preset, v: f64| $field = v,
            key: $key,
            group: $group,
            label: $label,
            unit: $unit,
            min: $min,
            max: $max,
            kind: Kind::Real,
            eq: $eq,
            live: $live,
            doc: $doc,
            ..BASE
        }
    };
}

/// An enumeration a parameter holds as the index of its name.
pub(super) trait Choice: Copy {
    const NAMES: &'static [&'static str];
    fn index(self) -> usize;
    fn from_index(i: usize) -> Self;
}

macro_rules! choices {
    ($ty:ty, [$($name:literal => $variant:expr),+ $(,)?]) => {
        impl Choice for $ty {
            const NAMES: &'static [&'static str] = &[$($name),+];
            fn index(self) -> usize {
                [$($variant),+].iter().position(|v| *v == self).unwrap_or(0)
            }
            fn from_index(i: usize) -> Self {
                let all = [$($variant),+];
                all[i.min(all.len() - 1)]
            }
        }
    };
}

choices!(SwingTracking, ["joint" => SwingTracking::JointSpace, "task" => SwingTracking::TaskSpace]);
choices!(FirstStep, ["eq4" => FirstStep::Eq4, "nominal" => FirstStep::Nominal]);
choices!(HeightControl, ["force" => HeightControl::Force, "position" => HeightControl::Position]);
choices!(Tau0, ["shank" => Tau0::ShankStatic, "gravity-row" => Tau0::GravityRow]);
choices!(ContactGeometry, ["outline" => ContactGeometry::Outline, "vertical" => ContactGeometry::Vertical]);
choices!(Integrator, ["euler" => Integrator::SemiImplicitEuler, "rk4" => Integrator::Rk4]);
choices!(Side, ["right" => Side::Right, "left" => Side::Left]);
choices!(TerrainKind, [
    "flat" => TerrainKind::Flat,
    "eq25" => TerrainKind::Eq25,
    "steps" => TerrainKind::Steps,
    "slope" => TerrainKind::Slope,
    "drop" => TerrainKind::Drop,
]);

/// Names of the terrain kinds, as the `terrain` parameter writes them.
pub const TERRAIN_KINDS: &[&str] = <TerrainKind as Choice>::NAMES;

impl TerrainSpec {
    /// The name of this terrain kind.
    pub fn kind_name(&self) -> &'static str {
        TERRAIN_KINDS[self.kind.index()]
    }
}

macro_rules! choice {
    ($key:literal, $group:literal, $label:literal, $ty:ty, $eq:literal, $live:expr, $doc:literal, |$p:ident| $field:expr) => {
        Param {
            get: |$p: &Preset| $field.index() as f64,
            set: |$p: &mut Preset, v: f64| $field = <$ty as Choice>::from_index(v as usize),
            key: $key,
            group: $group,
            label: $label,
            max: (<$ty as Choice>::NAMES.len() - 1) as f64,
            kind: Kind::Choice(<$ty as Choice>::NAMES),
            eq: $eq,
            live: $live,
            doc: $doc,
            ..BASE
        }
    };
}

macro_rules! flag {
    ($key:literal, $group:literal, $label:literal, $eq:literal, $live:expr, $doc:literal, |$p:ident| $field:expr) => {
        Param {
            get: |$p: &Preset| b($field),
            set: |$p: &mut Preset, v: f64| $field = v != 0.0,
            key: $key,
            group: $group,
            label: $label,
            max: 1.0,
            kind: Kind::Bool,
            eq: $eq,
            live: $live,
            doc: $doc,
            ..BASE
        }
    };
}

/// The registry: every parameter of a run.
pub static PARAMS: &[Param] = &[
    // --- Speed and swing foot (section 3.2) ---
    real!("vdes", "speed", "v_MSM^des", "m/s", 0.1, 2.0, "eq. 4", true,
        "Desired hip speed at the middle support moment (MSM), the paper's xdot_hip,MSM^des. Paper: 0.7 m/s.",
        |p| p.control.v_des),
    real!("ydes", "speed", "y_hip^des", "m", 0.5, 0.9, "eqs. 5, 7, 22, 23", true,
        "Desired hip height above the support foot. Also sets X_n = 0.5 μ y_hip^des.",
        |p| p.control.y_des),
    real!("kv", "speed", "K_v", "rad/(m/s)", 0.0, 10.0, "eq. 4", true,
        "Speed gain of the Raibert law: touchdown angle change per m/s of MSM speed error.",
        |p| p.control.k_v),
    real!("mu", "speed", "μ", "", 0.05, 1.5, "eqs. 2, 4", true,
        "Friction coefficient of the ground; also sets X_n = 0.5 μ y_hip^des, the hip travel per half step.",
        |p| p.contact.mu),
    real!("h1", "swing", "h1", "m", 0.0, 0.3, "eqs. 10, 15", true,
        "Swing-foot clearance at the MSM (foot height above the support-foot level).",
        |p| p.control.h1),
    real!("h2", "swing", "h2", "m", 0.0, 0.1, "eqs. 12, 15", true,
        "How far below the support-foot level the swing foot aims at x_hip = X_n; slightly more than the roughness so the foot finds the ground.",
        |p| p.control.h2),
    real!("premin", "swing", "X̄_min/X_n", "", 0.0, 1.0, "eq. 14", true,
        "Least hip travel, as a fraction of X_n, over which the swing foot reaches its apex after a step starts: regularises eq. 14's first branch, singular as X̄_c → 0, for steps that start late.",
        |p| p.control.pre_min),
    choice!("first", "swing", "first step", FirstStep, "eqs. 4-6", true,
        "Landing of a step that starts at or past the MSM (the first step from Table 2): eq4 = eq. 4 with the hip speed at the start (0 at Table 2, hence α_min); nominal = α_n.",
        |p| p.control.first_step),
    choice!("swing", "swing", "tracking", SwingTracking, "section 4", true,
        "How the swing foot follows eqs. 14-15 in the torso frame: joint = inverse kinematics and joint PD; task = task-space PD through the Jacobian.",
        |p| p.control.swing.tracking),
    real!("skph", "swing", "K_p hip", "N·m/rad", 0.0, 20000.0, "", true,
        "Joint-space swing PD: hip stiffness.", |p| p.control.swing.kp_joint[0]).log().shown_if(joint_space),
    real!("skdh", "swing", "K_d hip", "N·m·s/rad", 0.0, 2000.0, "", true,
        "Joint-space swing PD: hip damping.", |p| p.control.swing.kd_joint[0]).log().shown_if(joint_space),
    real!("skpk", "swing", "K_p knee", "N·m/rad", 0.0, 20000.0, "", true,
        "Joint-space swing PD: knee stiffness.", |p| p.control.swing.kp_joint[1]).log().shown_if(joint_space),
    real!("skdk", "swing", "K_d knee", "N·m·s/rad", 0.0, 2000.0, "", true,
        "Joint-space swing PD: knee damping.", |p| p.control.swing.kd_joint[1]).log().shown_if(joint_space),
    real!("skpx", "swing", "K_p x", "N/m", 0.0, 100000.0, "", true,
        "Task-space swing PD: horizontal stiffness.", |p| p.control.swing.kp_task[0]).log().shown_if(task_space),
    real!("skpy", "swing", "K_p y", "N/m", 0.0, 100000.0, "", true,
        "Task-space swing PD: vertical stiffness.", |p| p.control.swing.kp_task[1]).log().shown_if(task_space),
    real!("skdx", "swing", "K_d x", "N·s/m", 0.0, 10000.0, "", true,
        "Task-space swing PD: horizontal damping.", |p| p.control.swing.kd_task[0]).log().shown_if(task_space),
    real!("skdy", "swing", "K_d y", "N·s/m", 0.0, 10000.0, "", true,
        "Task-space swing PD: vertical damping.", |p| p.control.swing.kd_task[1]).log().shown_if(task_space),
    flag!("sgrav", "swing", "gravity comp.", "", true,
        "Add the swing leg's static gravity torques to its PD (PD plus gravity compensation of a 2-link arm).",
        |p| p.control.swing.gravity_comp),
    // --- Torso (section 3.3) ---
    real!("ktor", "torso", "K_tor", "1/s", 0.0, 500.0, "eq. 20", true,
        "Slope of the torso sliding surface S_tor = de/dt + K_tor e.", |p| p.control.torso.k_tor).log(),
    real!("g2", "torso", "Γst2", "N·m", 0.0, 300.0, "eq. 20", true,
        "Switching gain of the torso controller; must exceed the swing hip's reaction torque.",
        |p| p.control.torso.gamma),
    real!("tlayer", "torso", "φ_tor", "rad/s", 0.0, 20.0, "eq. 20", true,
        "Boundary layer of sign(S_tor): sat(S/φ) inside it. 0 is the paper's pure sign().",
        |p| p.control.torso.layer).log(),
    real!("tordes", "torso", "θtor^des", "rad", -0.3, 0.3, "eq. 17", true,
        "Desired torso angle (paper: 0, upright).", |p| p.control.torso.theta_des),
    // --- Hip height (section 3.4) ---
    choice!("hctl", "height", "height law", HeightControl, "eqs. 23-24", true,
        "force = the paper's eqs. 23-24 (height outer loop, contact-force inner loop); position = the ablation of section 4 (a pure position servo of the hip height).",
        |p| p.control.height.law),
    real!("kp", "height", "K_p", "N/m", 0.0, 100000.0, "eq. 23", true,
        "Hip-height stiffness of the desired vertical force.", |p| p.control.height.k_p).log(),
    real!("kd", "height", "K_d", "N·s/m", 0.0, 10000.0, "eq. 23", true,
        "Hip-height damping of the desired vertical force.", |p| p.control.height.k_d).log(),
    real!("fmin", "height", "F_des min", "N", 0.0, 3000.0, "section 4", true,
        "Lower clip of the desired vertical force (paper: 250 N, so the support foot never unloads).",
        |p| p.control.height.f_clip[0]),
    real!("fmax", "height", "F_des max", "N", 0.0, 10000.0, "section 4", true,
        "Upper clip of the desired vertical force (paper: 1500 N).", |p| p.control.height.f_clip[1]),
    real!("g1", "height", "Γst1", "N·m", 0.0, 300.0, "eq. 24", true,
        "Switching gain of the knee force loop.", |p| p.control.height.gamma),
    real!("kc", "height", "K_c", "1/N", 0.0, 100.0, "eq. 24", true,
        "Gain of S_c = K_c (F_des − F_y); with pure sign() it has no effect.", |p| p.control.height.k_c).log(),
    real!("flayer", "height", "φ_c", "", 0.0, 10000.0, "eq. 24", true,
        "Boundary layer of sign(S_c) in units of S_c; 0 is pure sign().", |p| p.control.height.layer).log(),
    choice!("tau0", "height", "τ0", Tau0, "eq. 24", true,
        "shank = static knee torque carrying F_des through the support shank; gravity-row = the literal fourth row of eq. 1 without dynamic terms (only G_4).",
        |p| p.control.height.tau0),
    real!("pkp", "height", "K_p pos", "N·m/rad", 0.0, 100000.0, "section 4", true,
        "Position ablation: knee stiffness towards the angle that puts the hip at y_hip^des.",
        |p| p.control.servo.k_p).log().shown_if(position_law),
    real!("pkd", "height", "K_d pos", "N·m·s/rad", 0.0, 5000.0, "section 4", true,
        "Position ablation: knee damping.", |p| p.control.servo.k_d).log().shown_if(position_law),
    flag!("pff", "height", "feed-forward", "", true,
        "Position ablation: add the static knee torque for the whole weight.",
        |p| p.control.servo.feedforward).shown_if(position_law),
    // --- Extensions beyond the paper (each default is the paper's behaviour) ---
    real!("xn", "ext", "X_n", "m", 0.0, 0.4, "eq. 4", true,
        "Step length set directly: the hip travel X_n past the support foot per half step. The paper ties it to the ground, X_n = 0.5 μ y_hip^des (0.148 m at μ = 0.35; 0.34 m at μ = 0.8), which makes a high-friction floor a fall; set, μ is only the ground's. Default 0 = the paper's X_n = 0.5 μ y_hip^des.",
        |p| p.control.ext.step_length),
    real!("xnexp", "ext", "X_n speed exponent e", "", 0.0, 1.0, "eq. 4", true,
        "Step length scheduled by the walking speed: X_n = X_n0 (v / 0.7 m/s)^e, v the last measured MSM speed, X_n0 from xn (or the paper's rule). Longer steps let a fast walk stay inside the eq. 6 clip; shorter ones make a slow walk easier to vault. Default 0 = no schedule.",
        |p| p.control.ext.step_speed_exponent),
    real!("amin", "ext", "α_min factor c_0", "", 0.0, 1.0, "eq. 6", true,
        "Lower clip of the touchdown angle, α_min = atan(c_0 X_n / y_hip^des): how close to the hip a step may land, which bounds how little it brakes and so how fast the walk can go. Default 0.5 = eq. 6 as printed.",
        |p| p.control.ext.alpha_min_fraction),
    real!("ki", "ext", "K_i", "rad/(m/s)", 0.0, 2.0, "eq. 4", true,
        "Integral gain of the speed law: α = α_n + K_v e_k + K_i Σ e_j over the MSMs (conditional integration inside the eq. 6 clip). Removes eq. 4's steady speed offset (slopes, speeds far from 0.7 m/s, a changed K_v). Default 0 = eq. 4 as printed.",
        |p| p.control.ext.k_i),
    real!("vault", "ext", "vault limit κ", "", 0.0, 1.0, "eqs. 4-6", true,
        "Vault limit on the touchdown angle: α ≤ acos(1 − κ v_td²/(2 g y_hip^des)), v_td² = v_MSM² + 2 g y_hip^des (1 − cos atan(X_n/y_hip^des)): a slow walker (starting, stepping up, braking) does not place its foot further ahead than its energy carries it over, and so does not fall back. Default 0 = off.",
        |p| p.control.ext.vault),
    Param {
        key: "slopen", group: "ext", label: "slope footholds N", max: 8.0, kind: Kind::Int, eq: "eqs. 14-15, 23", live: true,
        doc: "Local slope from the footholds: tan β̂ of the least-squares line through the last N footholds (from the leg kinematics). The swing path and the hip-height reference are written in the frame y' = y − tan β̂·x, so the foot aims h2 below the ground ahead and the hip keeps y_hip^des above the ground under it. Default 0 = level frame, the paper (1 acts as 0).",
        get: |p| p.control.ext.slope_footholds as f64,
        set: |p, v| p.control.ext.slope_footholds = v as usize,
        ..BASE
    },
    real!("landr", "ext", "approach ρ", "", 0.0, 0.95, "eqs. 14-15", true,
        "Landing approach: after the fraction ρ of the post-MSM hip travel the foot has reached its landing point (eq. 7) and holds it in the world while it descends in a straight line from h_a above to h2 below the support level at X_n. Wherever the ground is met the foot lands where eq. 7 placed it, and slowly, instead of early, far ahead and fast. Default 0 = eqs. 14-15 as printed.",
        |p| p.control.ext.approach.fraction),
    real!("landh", "ext", "approach h_a", "m", 0.0, 0.2, "eq. 15", true,
        "Landing approach: height above the support level where the straight final descent starts; ground in [−h2, h_a] is met at the vertical speed (h_a + h2)/(X_n − x_r)·ẋ_hip. Used when ρ > 0; default 0.",
        |p| p.control.ext.approach.height).shown_if(|p| p.control.ext.approach.fraction > 0.0),
    real!("retract", "ext", "retraction r", "", 0.0, 2.0, "eq. 13", true,
        "Swing-leg retraction: the landing branch ends with slope −(1 + r) instead of eq. 13's −1, so at touchdown the foot moves back in the world at r·ẋ_hip (a later, lower touchdown lands nearer the hip). Default 0 = at rest, eq. 13.",
        |p| p.control.ext.retraction),
    real!("sdfollow", "ext", "step-down follow φ", "", 0.0, 1.0, "eq. 13", true,
        "Step-down reach: past X_n without a touchdown (the ground is lower than planned, a blind step down) the foot follows the fraction φ of the hip's travel forward instead of staying at rest in the world (or retracting), so it lands ahead of the falling hip; φ = 1 keeps the touchdown angle the speed law chose. Default 0 = the path's own continuation.",
        |p| p.control.ext.step_down.follow),
    real!("sdrate", "ext", "step-down descent λ", "", 0.0, 5.0, "eq. 15", true,
        "Step-down reach: past X_n without a touchdown the foot descends at least λ m per m of hip travel, so it finds lower ground before the walker topples. Default 0 = the path's own descent.",
        |p| p.control.ext.step_down.rate),
    real!("sdsink", "ext", "step-down sink σ", "", 0.0, 3.0, "eq. 23", true,
        "Step-down sink: past X_n without a touchdown the hip-height reference sinks σ m per m of hip travel, so the support knee yields and the swing foot (whose leg reaches only a few cm below the support level) can find lower ground. Default 0 = eq. 23's reference.",
        |p| p.control.ext.step_down.sink),
    real!("harc", "ext", "height arc k", "", 0.0, 1.0, "eq. 23", true,
        "Arc height reference: y_ref = y_hip^des − k (y_hip^des − √(y_hip^des² − x_hip²)), a fraction k of the arc a rigid leg carries the hip on, instead of eq. 23's level hip. The support leg then need not shorten in the first half of the stance, which unloads the foot (F_des at its clip) and lets it slip. Default 0 = level, the paper.",
        |p| p.control.ext.height_arc),
    flag!("hblend", "ext", "height blend", "eq. 23", true,
        "Height-reference blend: after a landing the hip-height reference starts at the hip's height above the new support foot and joins y_hip^des (or its slope-frame or arc value) linearly over one X_n of hip travel, instead of stepping by the height difference of the footholds, which unloads the new support foot on a step down and slams it on a step up. Default off = eq. 23's fixed reference.",
        |p| p.control.ext.height_blend),
    // --- Control and actuators ---
    real!("cdt", "control", "T_c", "s", 1e-4, 0.02, "", false,
        "Control period (zero-order hold); a whole multiple of the physics step.",
        |p| p.control.control_dt).log(),
    real!("taumax", "control", "τ_max", "N·m", 1.0, 1000.0, "section 4", true,
        "Actuator limit on every joint (paper: ±150 N·m).", |p| p.sim.torque_limit),
    // --- Contact (eq. 2) ---
    real!("kn", "contact", "K_n", "N/m^1.5", 1e3, 1e10, "eq. 2", true,
        "Normal ground stiffness.", |p| p.contact.kn).log().slider(1e5, 1e9),
    real!("dn", "contact", "D_n", "N·s/m^1.5", 1.0, 1e8, "eq. 2", true,
        "Normal ground damping.", |p| p.contact.dn).log().slider(1e3, 1e7),
    real!("kt", "contact", "K_t", "N/m^1.5", 1e3, 1e10, "eq. 2", true,
        "Tangential ground stiffness.", |p| p.contact.kt).log().slider(1e5, 1e9),
    real!("dtan", "contact", "D_t", "N·s/m^1.5", 1.0, 1e8, "eq. 2", true,
        "Tangential ground damping.", |p| p.contact.dt).log().slider(1e3, 1e7),
    choice!("geom", "contact", "riser contact", ContactGeometry, "eq. 2", true,
        "outline = penetration is the distance to the terrain outline, force along the face hit (a riser pushes horizontally); vertical = eq. 2 as printed, penetration g(x) − y.",
        |p| p.contact.geometry),
    // --- Terrain ---
    choice!("terrain", "terrain", "terrain", TerrainKind, "eq. 25", false,
        "flat, eq25 = A·sin(round(ω x)), steps = seeded random plateaus, slope = constant incline, drop = flat ground with one step of height droph (down; negative: up) at x = dropx, unseen by the controller.",
        |p| p.terrain.kind),
    real!("amp", "terrain", "A", "m", 0.0, 0.2, "eq. 25", false,
        "Eq. 25 amplitude; the roughness (peak-to-peak) is 2A. Paper: 0.01 m (2 cm).",
        |p| p.terrain.amplitude).shown_if(|p| p.terrain.kind == TerrainKind::Eq25),
    real!("omega", "terrain", "ω", "1/m", 1.0, 200.0, "eq. 25", false,
        "Eq. 25 frequency; plateaus are 1/ω wide. Paper: 15 1/m.", |p| p.terrain.omega).shown_if(|p| p.terrain.kind == TerrainKind::Eq25),
    real!("steph", "terrain", "step height", "m", 0.0, 0.2, "", false,
        "Random steps: peak-to-peak bound of the plateau heights (the roughness).",
        |p| p.terrain.step_height).shown_if(|p| p.terrain.kind == TerrainKind::Steps),
    real!("stepw", "terrain", "plateau width", "m", 0.01, 2.0, "", false,
        "Random steps: plateau width.", |p| p.terrain.step_width).shown_if(|p| p.terrain.kind == TerrainKind::Steps),
    Param {
        key: "seed", group: "terrain", label: "seed", max: MAX_SEED, kind: Kind::Int,
        doc: "Random steps: generator seed (same seed, same terrain, on every platform).",
        get: |p| p.terrain.seed as f64,
        set: |p, v| p.terrain.seed = v as u64,
        ..BASE
    }
    .shown_if(|p| p.terrain.kind == TerrainKind::Steps),
    real!("slope", "terrain", "slope", "rad", -0.3, 0.3, "", false,
        "Slope angle (positive: uphill).", |p| p.terrain.slope).shown_if(|p| p.terrain.kind == TerrainKind::Slope),
    real!("incline", "terrain", "incline β", "rad", -0.3, 0.3, "", false,
        "Base incline under the plateau profiles (eq25, steps): plateau tops become segments of slope tan β, risers stay vertical with their heights unchanged, so roughness and slope mix. Positive: uphill. 0 (default) is the level terrain of eq. 25.",
        |p| p.terrain.incline).shown_if(|p| matches!(p.terrain.kind, TerrainKind::Eq25 | TerrainKind::Steps)),
    real!("dropx", "terrain", "drop x", "m", -1000.0, 1000.0, "", false,
        "Drop: where the ground steps, m from the start (the first support foot at x = 0). Default 3 m: about the seventh step at 0.7 m/s, after the walk from rest has settled.",
        |p| p.terrain.drop_x).slider(0.0, 10.0).shown_if(|p| p.terrain.kind == TerrainKind::Drop),
    real!("droph", "terrain", "drop height", "m", -0.5, 0.5, "", false,
        "Drop: how far the ground steps down at dropx (positive: down, negative: up), as a vertical riser the controller does not know of (a blind step). Default 0.1 m.",
        |p| p.terrain.drop_height).shown_if(|p| p.terrain.kind == TerrainKind::Drop),
    // --- Body (Table 1) ---
    real!("mto", "body", "M_to", "kg", 0.1, 500.0, "Table 1", false, "Torso mass.", |p| p.body.torso.mass),
    real!("jto", "body", "J_to", "kg·m²", 1e-4, 50.0, "Table 1", false, "Torso inertia about its COM.", |p| p.body.torso.inertia),
    real!("lto", "body", "L_to", "m", 0.01, 3.0, "Table 1", false, "Torso length.", |p| p.body.torso.length),
    real!("lto1", "body", "L_to1", "m", 0.0, 3.0, "Table 1", false, "Torso COM above the hip.", |p| p.body.torso.com),
    real!("mth", "body", "M_th", "kg", 0.1, 100.0, "Table 1", false, "Thigh mass.", |p| p.body.thigh.mass),
    real!("jth", "body", "J_th", "kg·m²", 1e-4, 10.0, "Table 1", false, "Thigh inertia about its COM.", |p| p.body.thigh.inertia),
    real!("lth", "body", "L_th", "m", 0.01, 2.0, "Table 1", false, "Thigh length.", |p| p.body.thigh.length),
    real!("lth1", "body", "L_th1", "m", 0.0, 2.0, "Table 1", false, "Thigh COM above the knee.", |p| p.body.thigh.com),
    real!("msh", "body", "M_sh", "kg", 0.1, 100.0, "Table 1", false, "Shank mass.", |p| p.body.shank.mass),
    real!("jsh", "body", "J_sh", "kg·m²", 1e-4, 10.0, "Table 1", false, "Shank inertia about its COM.", |p| p.body.shank.inertia),
    real!("lsh", "body", "L_sh", "m", 0.01, 2.0, "Table 1", false, "Shank length.", |p| p.body.shank.length),
    real!("lsh1", "body", "L_sh1", "m", 0.0, 2.0, "Table 1", false, "Shank COM above the foot.", |p| p.body.shank.com),
    real!("grav", "body", "g", "m/s²", 0.0, 30.0, "", false, "Gravity.", |p| p.body.gravity),
    // --- Initial state (Table 2) ---
    real!("q0", "initial", "θst0", "rad", -3.2, 3.2, "Table 2", false, "Initial support-shank angle.", |p| p.initial.angles[0]),
    real!("q1", "initial", "θst1", "rad", -3.2, 3.2, "Table 2", false, "Initial support knee.", |p| p.initial.angles[1]),
    real!("q2", "initial", "θst2", "rad", -3.2, 3.2, "Table 2", false, "Initial support hip.", |p| p.initial.angles[2]),
    real!("q3", "initial", "θsw2", "rad", -3.2, 3.2, "Table 2", false, "Initial swing hip.", |p| p.initial.angles[3]),
    real!("q4", "initial", "θsw1", "rad", -3.2, 3.2, "Table 2", false, "Initial swing knee.", |p| p.initial.angles[4]),
    real!("vx0", "initial", "v_0", "m/s", -3.0, 3.0, "", false, "Initial forward speed of the whole walker (Table 2: 0).", |p| p.initial.vx0),
    real!("x0", "initial", "x_c,0", "m", -100.0, 100.0, "", false, "Initial support-foot position.", |p| p.initial.x0).slider(-5.0, 5.0),
    choice!("side", "initial", "support leg", Side, "Table 2", false,
        "Initial support leg (Table 2: right).",
        |p| p.initial.support),
    // --- Simulation ---
    real!("dt", "sim", "Δt", "s", 1e-6, 2e-3, "", false,
        "Physics step (fixed).", |p| p.sim.dt).log().slider(1e-5, 1e-3),
    choice!("integ", "sim", "integrator", Integrator, "", false,
        "euler = semi-implicit (symplectic) Euler; rk4 = classical Runge-Kutta.",
        |p| p.sim.integrator),
    real!("fallh", "sim", "fall: hip", "m", 0.0, 2.0, "", true,
        "The walker has fallen when the hip is this close to the ground.", |p| p.fall.min_hip_height),
    real!("fallt", "sim", "fall: torso", "rad", 0.05, 3.2, "", true,
        "The walker has fallen when the torso leans beyond this.", |p| p.fall.max_torso),
    real!("fallstep", "sim", "fall: no step", "s", 0.1, 3600.0, "", true,
        "The walker has stopped walking when it takes no step for this long.", |p| p.fall.max_step_time).log(),
    Param {
        key: "until", group: "run", label: "stop at", unit: "s", max: MAX_DURATION_S, live: true,
        doc: "Stop time: the app pauses there and shows the trace hash; biped run uses it as the duration (0: none).",
        get: |p| p.until.unwrap_or(0.0),
        set: |p, v| p.until = if v > 0.0 { Some(v) } else { None },
        ..BASE
    }
    .slider(0.0, 120.0),
];

/// Looks a parameter up by key.
pub fn param(key: &str) -> Option<&'static Param> {
    PARAMS.iter().find(|p| p.key == key)
}

/// [`param`], or an error that lists the keys.
pub fn param_or_err(key: &str) -> Result<&'static Param, Error> {
    param(key).ok_or_else(|| Error::UnknownKey {
        key: short(key),
        allowed: PARAMS.iter().map(|p| p.key).collect::<Vec<_>>().join(", "),
    })
}
