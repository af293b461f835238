//! The walking controller of paper section 3 (Figure 2): swing-leg control (eqs. 4–15), torso
//! posture (eq. 20) and hip height with an inner loop on the vertical contact force (eqs. 23–24).
//!
//! The controller sees only what a robot measures ([`Sensors`]): joint angles and rates, the
//! torso's attitude and rate, the foot forces, and which foot is the support foot. Hip position
//! and speed relative to the support foot come from the leg's kinematics, assuming the support
//! foot does not move. It never sees the terrain. What it must know of the robot it runs on —
//! the body's dimensions, the friction coefficient the paper's step length is designed for, the
//! actuator limit — it is handed at every sample as a [`Plant`], never kept as a copy, so a live
//! edit of the plant reaches it.
//!
//! One sample runs four stages: [`measure`](Controller::update) the hip and the swing foot from
//! the sensors, plan the step (a new step's path, the MSM and its landing, eqs. 4–15), the swing
//! leg's tracking torques, and the support leg's torso and height torques.

pub mod extensions;
pub mod footholds;
pub mod height;
pub mod swing;
pub mod torso;

use crate::dynamics::RoleTorques;
use crate::model::{BodyParams, Model, Side};
use crate::sim::actuator_torque;
use extensions::ExtensionGains;
use footholds::Footholds;
use height::{HeightControl, HeightGains, PositionServo, SupportKnee, Tau0};
use serde::{Deserialize, Serialize};
use swing::{
    from_slope_frame, Cubic, SwingGains, SwingJoints, SwingPlan, SwingTracking, MIN_BRANCH,
    MIN_REACH_DROP,
};
use torso::TorsoGains;

/// How the first step, which starts at the MSM, chooses its landing (the paper's Table 2 start).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FirstStep {
    /// Eq. (4) with the hip speed at the start as the MSM speed.
    Eq4,
    /// The nominal touchdown angle α_n.
    Nominal,
}

/// Every gain and setting of the controller, grouped by the stage that uses it. Defaults, units
/// and the reason for each are in [`ControllerParams::default`] and in the README's parameter
/// table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerParams {
    /// ẋ_hip,MSM^des, desired hip speed at the middle support moment, m/s (eq. 4).
    pub v_des: f64,
    /// y_hip^des, desired hip height above the support foot, m (eqs. 5, 7, 22, 23).
    pub y_des: f64,
    /// K_v, speed gain of eq. (4), rad/(m/s).
    pub k_v: f64,
    /// h1, swing-foot clearance at the MSM, m (eqs. 10, 15).
    pub h1: f64,
    /// h2, depth below the support-foot level the swing foot aims at, m (eqs. 12, 15).
    pub h2: f64,
    /// Least hip travel, as a fraction of X_n, over which the swing foot reaches its apex after a
    /// step starts (regularises eq. 14's first branch for steps that start late).
    pub pre_min: f64,
    /// Landing rule of a step that starts at or past the MSM (the first step from Table 2).
    pub first_step: FirstStep,
    /// Swing-leg tracking.
    pub swing: SwingGains,
    /// Torso posture, eq. (20).
    pub torso: TorsoGains,
    /// Hip height and contact force, eqs. (23)–(24).
    pub height: HeightGains,
    /// The position-control ablation's servo (used when `height.law` is `Position`).
    pub servo: PositionServo,
    /// Control period, s (zero-order hold between samples).
    pub control_dt: f64,
    /// The opt-in extensions beyond the paper (all off by default).
    pub ext: ExtensionGains,
}

impl Default for ControllerParams {
    /// The paper gives none of these (docs/model.md, "What the paper does not give").
    /// They were chosen by the measured search of `core/examples/tune.rs` (an evolution strategy
    /// over these gains, scored on 14 scenarios: the paper's terrain, flat ground, eq. 25 at other
    /// amplitudes and plateau widths, random steps, and desired speeds 0.5 and 0.9 m/s, for falls,
    /// MSM-speed error and spread, step-length regularity, torso excursion, step count and peak
    /// force), then rounded; README "Parameters" gives the measured effect of each. In short:
    ///
    /// * y_hip^des = 0.845 m with the ground's μ = 0.35 sets X_n = 0.148 m, steps of 0.29 m: the
    ///   paper's 50-odd steps in 20 s at 0.7 m/s;
    /// * K_v = 0.75 rad/(m/s): larger gains remove the proportional law's small speed offset but make
    ///   the low-speed gait limp (alternating long and short steps);
    /// * h1 = 0.15 m, h2 = 0.022 m: h2 just above the 2 cm roughness, as section 3.2 asks; a high
    ///   apex delays the touchdown towards X_n;
    /// * swing PD hip 350 N·m/rad, 35 N·m·s/rad, knee 800 N·m/rad, 22 N·m·s/rad: soft enough that
    ///   the landing leg does not carry the body's mass into the impact;
    /// * K_tor = 95 1/s, Γst2 = 120 N·m with a 0.22 rad/s boundary layer (see the README for pure
    ///   sign());
    /// * K_p = 12 500 N/m, K_d = 2 700 N·s/m: a stiff, well-damped height loop (the F_des clip
    ///   keeps the force bounded); Γst1 = 9 N·m with a 550 N boundary layer: the inner force loop
    ///   stays stable at 1 kHz, where the knee-to-force gain L_sh sin φ1 makes a larger slope chatter.
    fn default() -> Self {
        Self {
            v_des: 0.7,
            y_des: 0.845,
            k_v: 0.75,
            h1: 0.15,
            h2: 0.022,
            pre_min: 0.5,
            first_step: FirstStep::Eq4,
            swing: SwingGains {
                tracking: SwingTracking::JointSpace,
                kp_task: [3000.0, 3000.0],
                kd_task: [150.0, 150.0],
                kp_joint: [350.0, 800.0],
                kd_joint: [35.0, 22.0],
                gravity_comp: false,
            },
            torso: TorsoGains {
                theta_des: 0.0,
                k_tor: 95.0,
                gamma: 120.0,
                layer: 0.22,
            },
            height: HeightGains {
                law: HeightControl::Force,
                k_p: 12500.0,
                k_d: 2700.0,
                f_clip: [250.0, 1500.0],
                gamma: 9.0,
                k_c: 1.0,
                layer: 550.0,
                tau0: Tau0::ShankStatic,
            },
            servo: PositionServo {
                k_p: 3000.0,
                k_d: 100.0,
                feedforward: true,
            },
            control_dt: 1e-3,
            ext: ExtensionGains::default(),
        }
    }
}

/// What the controller is told about the robot it runs on, at every sample.
#[derive(Clone, Copy, Debug)]
pub struct Plant<'a> {
    /// The body's constants (Table 1).
    pub model: &'a Model,
    /// The ground's friction coefficient μ, which sets the paper's step length
    /// X_n = 0.5 μ y_hip^des (eq. 4).
    pub mu: f64,
    /// The actuators' limit, N·m (the torques the controller reports are the ones applied).
    pub torque_limit: f64,
}

/// What the robot measures at one control sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Sensors {
    /// Time, s.
    pub time: f64,
    /// Which foot carries the robot (foot contact switches and the role logic).
    pub support: Side,
    /// Joint encoders in role order `[θst1, θst2, θsw2, θsw1]`, rad.
    pub joints: [f64; 4],
    /// Their rates, rad/s.
    pub joint_rates: [f64; 4],
    /// Torso attitude θtor (IMU), rad.
    pub torso: f64,
    /// Torso rate, rad/s.
    pub torso_rate: f64,
    /// Support-foot force sensor, world frame, N.
    pub f_st: [f64; 2],
    /// Swing-foot force sensor, world frame, N.
    pub f_sw: [f64; 2],
}

/// Everything the controller computed at one sample (for traces, plots and the renderer).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ControlOutput {
    /// Commanded torques after the actuator limit, role order, N·m.
    pub tau: RoleTorques,
    /// Before the limit, N·m.
    pub tau_raw: RoleTorques,
    /// Hip position relative to the support foot (x_hip, y_hip), m.
    pub hip: [f64; 2],
    /// Its rate, m/s.
    pub hip_rate: [f64; 2],
    /// Desired swing-foot position relative to the hip (world axes), m.
    pub swing_des: [f64; 2],
    /// Actual swing-foot position relative to the hip (world axes), m.
    pub swing_act: [f64; 2],
    /// Clipped desired vertical force F_c,y^des, N (eq. 23).
    pub f_des: f64,
    /// Unclipped value of eq. (23), N.
    pub f_des_raw: f64,
    /// Sliding variable of the torso, rad/s.
    pub s_tor: f64,
    /// Sliding variable of the knee force loop.
    pub s_c: f64,
    /// Touchdown angle α in use, rad.
    pub alpha: f64,
    /// Landing placement X_c in use, m.
    pub x_c: f64,
    /// X_n, m.
    pub x_n: f64,
    /// α hit its clip of eq. (6) at this step's MSM.
    pub alpha_saturated: bool,
    /// Hip speed at this step's MSM as the controller measured it, m/s (NaN before the MSM).
    pub v_msm: f64,
    /// The controller started a new step at this sample.
    pub new_step: bool,
}

/// Per-step memory of the controller.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
struct StepMemory {
    plan: SwingPlan,
    /// tan β̂ of the slope frame this step's path and height reference are written in (0: level).
    tan_slope: f64,
    /// Hip height above the reference at the landing that started this step (height blend), m.
    delta0: f64,
    msm_done: bool,
    v_msm: f64,
    alpha: f64,
    x_c: f64,
    saturated: bool,
    last_x_hip: f64,
    last_xd_hip: f64,
}

/// Stage 1: the robot's state as the sensors and the leg kinematics give it.
#[derive(Clone, Copy, Debug)]
struct Measured {
    /// Absolute link angles φ1 … φ5, rad.
    phi: [f64; 5],
    /// Hip relative to the support foot (x_hip, y_hip), m.
    hip: [f64; 2],
    /// Its rate, m/s.
    hip_rate: [f64; 2],
    /// Swing foot relative to the hip, world axes, m.
    swing_act: [f64; 2],
}

/// Stage 4's result.
struct Support {
    tau_st1: f64,
    tau_st2: f64,
    f_des: f64,
    f_des_raw: f64,
    s_tor: f64,
    s_c: f64,
}

/// The controller of Figure 2.
#[derive(Clone, Debug)]
pub struct Controller {
    /// Gains and settings (may be changed between samples; they take effect at the next one).
    pub params: ControllerParams,
    support: Option<Side>,
    step: StepMemory,
    footholds: Footholds,
    speed_sum: f64,
    last_v_msm: Option<f64>,
    /// The last output.
    pub out: ControlOutput,
}

impl Controller {
    /// A controller with the given gains; it learns the robot from the [`Plant`] of each sample.
    pub fn new(params: ControllerParams) -> Self {
        Self {
            params,
            support: None,
            step: StepMemory::default(),
            footholds: Footholds::new(),
            speed_sum: 0.0,
            last_v_msm: None,
            out: ControlOutput::default(),
        }
    }

    /// The swing plan of the current step (for drawing the desired path).
    pub fn plan(&self) -> &SwingPlan {
        &self.step.plan
    }

    /// Puts the controller where it stands just after the middle support moment of a step on
    /// `s.support`, with the MSM speed it measures from `s`: eqs. (4)–(7) applied to that speed,
    /// and the landing branch of eqs. (14)–(15) from the apex under the hip (eqs. 10–11), as a
    /// normal step's MSM leaves it. What it carried from before the MSM (the pre-MSM branch,
    /// which is not used again) is dropped. This is how a step-to-step analysis starts a walker
    /// on the Poincaré section at the MSM from any state there, with a controller consistent
    /// with that state (`analysis::section`). With the extensions on, the memory a walk carries
    /// across steps is not part of that state: the integral speed law's sum and the footholds of
    /// the slope frame stay as the controller has them (a fresh one: none, a level frame), the
    /// step length follows the MSM speed measured in `s`, and the height blend starts here.
    pub fn resume_at_msm(&mut self, s: &Sensors, plant: &Plant) {
        let p = self.params;
        let body = &plant.model.body;
        let m = measure(s, body);
        let [x_hip, y_hip] = m.hip;
        let [v, _] = m.hip_rate;
        // The step length a walk on this gait uses: its schedule's value at this MSM speed (the
        // paper's X_n of eq. 5 with the extensions off).
        let x_n = extensions::step_length(&p.ext, plant.mu, p.y_des, Some(v));
        let tan_slope = extensions::slope_estimate(&p.ext, &self.footholds);
        let mut y_ref = extensions::height_reference(tan_slope, p.y_des, x_hip, v).0;
        if p.ext.height_arc > 0.0 {
            y_ref += extensions::arc_reference(p.ext.height_arc, p.y_des, x_hip, v).0 - p.y_des;
        }
        self.support = Some(s.support);
        self.last_v_msm = Some(v);
        self.step = StepMemory {
            last_x_hip: x_hip,
            last_xd_hip: v,
            tan_slope,
            delta0: y_hip - y_ref,
            ..StepMemory::default()
        };
        let plan = &mut self.step.plan;
        plan.x_start = x_hip;
        plan.x_n = x_n;
        plan.tan_slope = tan_slope;
        plan.retraction = p.ext.retraction;
        plan.has_pre = false;
        let (alpha, sat) = self.msm_angle(v, x_n, body);
        self.set_msm(v, alpha, sat);
        let xa = x_hip.max(0.0).min(x_n - MIN_BRANCH);
        self.landing_branch(xa, ([0.0, p.h1 - p.y_des], [0.0, 0.0]), x_n);
    }

    /// One control sample: measurements in, role-order torques (after the actuator limit) out.
    pub fn update(&mut self, s: &Sensors, plant: &Plant) -> RoleTorques {
        let body = &plant.model.body;
        let m = measure(s, body);
        let p = &self.params;
        let x_n = extensions::step_length(&p.ext, plant.mu, p.y_des, self.last_v_msm);
        let new_step = self.plan_step(s.support, &m, x_n, body);
        let (tau_sw2, tau_sw1) = self.swing(s, &m, body);
        let sup = self.support(s, &m, plant);
        let tau_raw = [sup.tau_st1, sup.tau_st2, tau_sw2, tau_sw1];
        let tau = tau_raw.map(|t| actuator_torque(t, plant.torque_limit));
        self.out = ControlOutput {
            tau,
            tau_raw,
            hip: m.hip,
            hip_rate: m.hip_rate,
            swing_des: self.out.swing_des,
            swing_act: m.swing_act,
            f_des: sup.f_des,
            f_des_raw: sup.f_des_raw,
            s_tor: sup.s_tor,
            s_c: sup.s_c,
            alpha: self.step.alpha,
            x_c: self.step.x_c,
            x_n,
            alpha_saturated: self.step.saturated,
            v_msm: if self.step.msm_done {
                self.step.v_msm
            } else {
                f64::NAN
            },
            new_step,
        };
        tau
    }

    /// Stage 2: a new support leg starts a step; the hip passing over the support foot is the
    /// middle support moment, where eqs. (4)–(7) choose the landing. Returns whether a step
    /// started.
    fn plan_step(&mut self, support: Side, m: &Measured, x_n: f64, body: &BodyParams) -> bool {
        let [x_hip, _] = m.hip;
        let [xd_hip, _] = m.hip_rate;
        let new_step = self.support != Some(support);
        if new_step {
            if self.support.is_some() {
                // A landing: the new support foot is at −(hip) − (old support foot from the hip)
                // from the old one, both from this sample's kinematics.
                let [hx, hy] = m.hip;
                let [fx, fy] = m.swing_act;
                self.footholds.land([-hx - fx, -hy - fy]);
            }
            self.support = Some(support);
            self.start_step(m, x_n);
        } else if !self.step.msm_done && x_hip >= 0.0 {
            // Middle support moment: the hip passes over the support foot (by eq. 10, the moment
            // the swing foot passes above it). Speed interpolated to the crossing.
            let (x0, v0) = (self.step.last_x_hip, self.step.last_xd_hip);
            let frac = if x_hip > x0 { -x0 / (x_hip - x0) } else { 1.0 };
            let v = v0 + (xd_hip - v0) * frac.clamp(0.0, 1.0);
            self.last_v_msm = Some(v);
            self.plan_landing(v, x_n, body);
        }
        self.step.last_x_hip = x_hip;
        self.step.last_xd_hip = xd_hip;
        new_step
    }

    /// Stage 3: the desired path at this x_hip (eqs. 14–15), tracked in the torso frame.
    fn swing(&mut self, s: &Sensors, m: &Measured, b: &BodyParams) -> (f64, f64) {
        let p = &self.params;
        let [x_hip, _] = m.hip;
        let [xd_hip, _] = m.hip_rate;
        let plan = &self.step.plan;
        let (pd, slope) = match plan.past_end(x_hip) {
            Some(past) if p.ext.step_down.on() => {
                let (q, sl) = extensions::step_down_reach(&p.ext.step_down, past);
                let t = plan.tan_slope;
                (from_slope_frame(t, q), from_slope_frame(t, sl))
            }
            _ => plan.eval(x_hip),
        };
        let vd = [slope[0] * xd_hip, slope[1] * xd_hip];
        let (pd, vd) = if p.ext.step_down.on() {
            let r_max = extensions::STEP_DOWN_REACH * (b.thigh.length + b.shank.length);
            extensions::bounded_reach(pd, vd, r_max)
        } else {
            (pd, vd)
        };
        self.out.swing_des = pd;
        // Desired position and velocity in the torso frame: rotate by −θtor, with the frame's
        // rotation rate.
        let (st, ct) = libm::sincos(s.torso);
        let pt = [ct * pd[0] + st * pd[1], -st * pd[0] + ct * pd[1]];
        let w = s.torso_rate;
        let vt = [
            ct * vd[0] + st * vd[1] + w * pt[1],
            -st * vd[0] + ct * vd[1] - w * pt[0],
        ];
        let joints = SwingJoints {
            hip: s.joints[2],
            knee: s.joints[3],
            hip_rate: s.joint_rates[2],
            knee_rate: s.joint_rates[3],
        };
        let (l_th, l_sh) = (b.thigh.length, b.shank.length);
        let (t2, t1) = swing::track(&p.swing, (l_th, l_sh), pt, vt, &joints);
        if p.swing.gravity_comp {
            let g = b.gravity;
            let (phi4, phi5) = (m.phi[3], m.phi[4]);
            let d4 =
                g * libm::sin(phi4) * (b.thigh.mass * (l_th - b.thigh.com) + b.shank.mass * l_th);
            let d5 = g * b.shank.mass * (l_sh - b.shank.com) * libm::sin(phi5);
            (t2 + d4 + d5, t1 + d5)
        } else {
            (t2, t1)
        }
    }

    /// Stage 4: the support leg — torso posture at the hip (eq. 20), hip height at the knee
    /// (eqs. 23–24, or the position servo of the ablation).
    fn support(&self, s: &Sensors, m: &Measured, plant: &Plant) -> Support {
        let p = &self.params;
        let b = &plant.model.body;
        let (tau_st2, s_tor) =
            torso::torso_torque(&b.torso, b.gravity, &p.torso, s.torso, s.torso_rate);
        let m_total = b.total_mass();
        let (f_des, f_des_raw) = if p.ext.moving_height_reference() {
            let x = (m.hip[0], m.hip_rate[0]);
            let mut r = extensions::height_reference(self.step.tan_slope, p.y_des, x.0, x.1);
            if p.ext.height_arc > 0.0 {
                let (y, yd) = extensions::arc_reference(p.ext.height_arc, p.y_des, x.0, x.1);
                r = (r.0 - p.y_des + y, r.1 + yd);
            }
            if p.ext.height_blend {
                let span = (self.step.plan.x_start, self.step.plan.x_n);
                r = extensions::blended_reference(r, self.step.delta0, span, x);
            }
            if p.ext.step_down.sink > 0.0 {
                let sigma = p.ext.step_down.sink;
                r = extensions::step_down_sink(sigma, r, self.step.plan.x_n, x);
            }
            let y = (m.hip[1], m.hip_rate[1]);
            extensions::desired_force_tracking(&p.height, r, y, m_total * b.gravity)
        } else {
            height::desired_force(
                &p.height,
                p.y_des,
                m.hip[1],
                m.hip_rate[1],
                m_total,
                b.gravity,
            )
        };
        let phi1 = m.phi[0];
        let (tau_st1, s_c) = match p.height.law {
            HeightControl::Force => {
                let tau0 = match p.height.tau0 {
                    Tau0::ShankStatic => {
                        height::static_knee_torque(phi1, &b.shank, b.gravity, f_des)
                    }
                    Tau0::GravityRow => gravity_row_four(plant.model, s),
                };
                height::knee_torque(tau0, &p.height, f_des, s.f_st[1])
            }
            HeightControl::Position => {
                let ff = if p.servo.feedforward {
                    height::static_knee_torque(phi1, &b.shank, b.gravity, m_total * b.gravity)
                } else {
                    0.0
                };
                let knee = SupportKnee {
                    phi1,
                    theta: s.joints[0],
                    rate: s.joint_rates[0],
                };
                let legs = (b.shank.length, b.thigh.length);
                let (t, _) = height::position_knee_torque(&p.servo, legs, p.y_des, &knee, ff);
                (t, 0.0)
            }
        };
        Support {
            tau_st1,
            tau_st2,
            f_des,
            f_des_raw,
            s_tor,
            s_c,
        }
    }

    /// Section 4: every step's path starts from where the swing foot is.
    fn start_step(&mut self, m: &Measured, x_n: f64) {
        let p = self.params;
        let [x_hip, y_hip] = m.hip;
        let [xd_hip, _] = m.hip_rate;
        let tan_slope = extensions::slope_estimate(&p.ext, &self.footholds);
        let mut y_ref = extensions::height_reference(tan_slope, p.y_des, x_hip, xd_hip).0;
        if p.ext.height_arc > 0.0 {
            y_ref +=
                extensions::arc_reference(p.ext.height_arc, p.y_des, x_hip, xd_hip).0 - p.y_des;
        }
        self.step = StepMemory {
            last_x_hip: x_hip,
            last_xd_hip: xd_hip,
            tan_slope,
            delta0: y_hip - y_ref,
            ..StepMemory::default()
        };
        let foot = extensions::to_slope_frame(tan_slope, m.swing_act);
        let plan = &mut self.step.plan;
        plan.x_start = x_hip;
        plan.x_n = x_n;
        plan.tan_slope = tan_slope;
        plan.retraction = p.ext.retraction;
        // Hold the foot where it is until a branch is built (a degenerate branch of MIN_BRANCH).
        plan.post_x = Cubic::hermite(x_hip, foot[0], 0.0, x_hip + MIN_BRANCH, foot[0], 0.0);
        plan.post_y = Cubic::hermite(x_hip, foot[1], 0.0, x_hip + MIN_BRANCH, foot[1], 0.0);
        if x_hip < 0.0 {
            // Eqs. (8)–(11) with eq. (8)'s point replaced by the foot's current position:
            // x from −X_1 at slope −1 (foot at rest in the world), y from the current height, to
            // the apex under the hip. Eq. (14)'s first branch is singular as X̄_c → 0 (the foot
            // would cross from behind the hip to under it in no hip travel), so the apex is
            // reached after at least `pre_min`·X_n of hip travel: past the MSM for a step that
            // starts late (the paper is silent; normal steps, X̄_c > pre_min·X_n, are unchanged).
            let x_apex = (x_hip + p.pre_min * x_n).clamp(0.0, 0.5 * x_n);
            plan.has_pre = true;
            plan.pre_x = Cubic::hermite(x_hip, foot[0], -1.0, x_apex, 0.0, 0.0);
            plan.pre_y = Cubic::hermite(x_hip, foot[1], 0.0, x_apex, p.h1 - p.y_des, 0.0);
            // The landing branch is decided at the MSM (eqs. 4–7); until then the nominal one.
            let a_n = swing::nominal_angle(x_n, p.y_des);
            self.step.alpha = a_n;
            self.step.x_c = swing::landing_placement(p.y_des, a_n);
            self.build_post(x_n);
        } else {
            // The step starts at or past the MSM: the first step from Table 2 (at the MSM, at
            // rest, the swing foot already forward). Eq. (4) read literally takes the hip speed
            // now as the MSM speed (0 at Table 2, so α = α_min); the alternative plans the
            // nominal landing α = α_n, as eq. (4) gives for a speed on target.
            let (alpha, sat) = match p.first_step {
                FirstStep::Eq4 => swing::touchdown_angle(x_n, p.y_des, p.k_v, xd_hip, p.v_des),
                FirstStep::Nominal => (swing::nominal_angle(x_n, p.y_des), false),
            };
            self.step.msm_done = true;
            self.step.v_msm = f64::NAN;
            self.step.alpha = alpha;
            self.step.saturated = sat;
            self.step.x_c = swing::landing_placement(p.y_des, alpha);
            self.step.plan.has_pre = false;
            let xa = x_hip.min(x_n - MIN_BRANCH);
            self.landing_branch(xa, (foot, [0.0, 0.0]), x_n);
        }
    }

    /// The landing branch from `from` (value, slope) at `xa` to X_c at X_n: eqs. (12)–(15), or
    /// the landing approach when it is on.
    fn landing_branch(&mut self, xa: f64, from: ([f64; 2], [f64; 2]), x_n: f64) {
        let p = self.params;
        let end = (x_n, self.step.x_c, -p.h2 - p.y_des);
        let plan = &mut self.step.plan;
        if p.ext.approach.fraction > 0.0 {
            extensions::approach_branches(plan, &p.ext.approach, xa, from, end, p.h2);
        } else {
            plan.set_landing(xa, from, end);
        }
        plan.reach_curvature = reach_curvature(p.h1, p.h2, x_n);
    }

    /// Eqs. (4)–(7) at the MSM with the measured hip speed `v`, then the landing branch.
    fn plan_landing(&mut self, v: f64, x_n: f64, body: &BodyParams) {
        let (alpha, sat) = self.msm_angle(v, x_n, body);
        self.set_msm(v, alpha, sat);
        self.build_post(x_n);
    }

    /// The touchdown angle the MSM speed `v` asks for, and whether it is limited: eqs. (4) and
    /// (6), or the integral speed law and the vault limit when they are on.
    fn msm_angle(&mut self, v: f64, x_n: f64, body: &BodyParams) -> (f64, bool) {
        let p = self.params;
        let (mut alpha, mut sat) = if !p.ext.paper_speed_law() {
            let (y, sum) = ((x_n, p.y_des), &mut self.speed_sum);
            extensions::speed_law_pi(&p.ext, y, p.k_v, (v, p.v_des), sum)
        } else {
            swing::touchdown_angle(x_n, p.y_des, p.k_v, v, p.v_des)
        };
        if p.ext.vault > 0.0 {
            let a_min = libm::atan(p.ext.alpha_clip()[0] * x_n / p.y_des);
            let g = body.gravity;
            let (a, limited) =
                extensions::vault_limit(p.ext.vault, (alpha, a_min), (x_n, p.y_des), v, g);
            alpha = a;
            sat |= limited;
        }
        (alpha, sat)
    }

    /// The MSM's decision in the step's memory: its speed, α and X_c (eq. 7).
    fn set_msm(&mut self, v: f64, alpha: f64, saturated: bool) {
        self.step.msm_done = true;
        self.step.v_msm = v;
        self.step.alpha = alpha;
        self.step.saturated = saturated;
        self.step.x_c = swing::landing_placement(self.params.y_des, alpha);
    }

    /// Eqs. (10)–(15): from the apex under the hip (eqs. 10–11, zero slope) to
    /// `(X_c, −h2 − y_des)` at X_n with the foot at rest in the world (slope −1, eq. 13) and no
    /// vertical speed. If the hip is already past the apex (an MSM decided late), the branch
    /// starts from the current desired point instead, keeping value and slope.
    fn build_post(&mut self, x_n: f64) {
        let p = self.params;
        let x_apex = self.step.plan.pre_x.xb;
        let x_now = self.step.last_x_hip;
        let (xa, from, slope) = if x_now <= x_apex {
            (x_apex, [0.0, p.h1 - p.y_des], [0.0, 0.0])
        } else {
            let (v, s) = self.step.plan.eval_in_frame(x_now);
            (x_now, v, s)
        };
        let xa = xa.min(x_n - MIN_BRANCH);
        self.landing_branch(xa, (from, slope), x_n);
    }
}

/// Stage 1: absolute link angles from the IMU and the encoders, then the hip relative to the
/// support foot (assumed at rest) and the swing foot relative to the hip.
fn measure(s: &Sensors, b: &BodyParams) -> Measured {
    let (l_sh, l_th) = (b.shank.length, b.thigh.length);
    let phi3 = s.torso;
    let phi2 = phi3 - s.joints[1];
    let phi1 = phi2 - s.joints[0];
    let phi4 = phi3 + s.joints[2];
    let phi5 = phi4 + s.joints[3];
    let w3 = s.torso_rate;
    let w2 = w3 - s.joint_rates[1];
    let w1 = w2 - s.joint_rates[0];
    let (s1, c1) = libm::sincos(phi1);
    let (s2, c2) = libm::sincos(phi2);
    let x_hip = -l_sh * s1 - l_th * s2;
    let y_hip = l_sh * c1 + l_th * c2;
    let xd_hip = -l_sh * c1 * w1 - l_th * c2 * w2;
    let yd_hip = -l_sh * s1 * w1 - l_th * s2 * w2;
    // Swing foot relative to the hip, world axes: −L_th u(φ4) − L_sh u(φ5).
    let (s4, c4) = libm::sincos(phi4);
    let (s5, c5) = libm::sincos(phi5);
    Measured {
        phi: [phi1, phi2, phi3, phi4, phi5],
        hip: [x_hip, y_hip],
        hip_rate: [xd_hip, yd_hip],
        swing_act: [l_th * s4 + l_sh * s5, -(l_th * c4 + l_sh * c5)],
    }
}

/// Curvature of the reach-down past X_n, mirroring that of eq. (15) at X_n, 1/m.
fn reach_curvature(h1: f64, h2: f64, x_n: f64) -> f64 {
    6.0 * (h1 + h2).max(MIN_REACH_DROP) / (x_n * x_n)
}

/// G_4(q): the fourth row of eq. (1)'s gravity vector at the measured configuration (the
/// literal reading of τ0, [`Tau0::GravityRow`]).
fn gravity_row_four(model: &Model, s: &Sensors) -> f64 {
    let q = [
        0.0,
        0.0,
        s.torso - s.joints[1] - s.joints[0],
        s.joints[0],
        s.joints[1],
        s.joints[2],
        s.joints[3],
    ];
    crate::dynamics::gravity(model, &q)[3]
}
