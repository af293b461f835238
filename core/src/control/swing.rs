//! Swing-leg control (paper section 3.2): the Raibert-style speed law (eqs. 4–7), the swing-foot
//! trajectory as cubic polynomials in x_hip (eqs. 8–15), and its tracking as a 2-link fixed-base
//! manipulator in the torso frame.

use serde::{Deserialize, Serialize};

/// Eq. (6): the touchdown angle is clipped to `[atan(0.5 X_n / y), atan(1.5 X_n / y)]`; these are
/// the multiples of X_n.
pub const ALPHA_CLIP: [f64; 2] = [0.5, 1.5];

/// Shortest hip travel a branch of the swing path spans, m. A branch that would start at or past
/// its end (a step that starts late, an MSM detected late) is given this much room instead, so
/// the Hermite cubic stays finite.
pub const MIN_BRANCH: f64 = 1e-3;

/// Smallest h1 + h2 used for the reach-down curvature past X_n, m (keeps the reach-down
/// searching for the ground when both heights are set to zero).
pub const MIN_REACH_DROP: f64 = 0.01;

/// Below this |det J| the swing leg is taken as singular (stretched) and the desired joint rates
/// are zero.
pub const SINGULAR_DET: f64 = 1e-3;

/// Paper eq. (4)'s step length: the hip travels `X_n = 0.5 μ y_hip^des` past the support foot
/// before the next step, m.
pub fn paper_step_length(mu: f64, y_des: f64) -> f64 {
    0.5 * mu * y_des
}

/// Paper eq. (5): nominal touchdown angle `α_n = atan(X_n / y_hip^des)`.
pub fn nominal_angle(x_n: f64, y_des: f64) -> f64 {
    libm::atan(x_n / y_des)
}

/// Paper eq. (6): `ᾱ` clipped to `[α_min, α_max] = [atan(c_0 X_n / y), atan(c_1 X_n / y)]`, with
/// the paper's `[c_0, c_1]` = [`ALPHA_CLIP`] = [0.5, 1.5]. Returns `(α, saturated)`.
pub fn clip_touchdown(x_n: f64, y_des: f64, a_bar: f64, clip: [f64; 2]) -> (f64, bool) {
    let a_min = libm::atan(clip[0] * x_n / y_des);
    let a_max = libm::atan(clip[1] * x_n / y_des);
    if a_bar <= a_min {
        (a_min, true)
    } else if a_bar >= a_max {
        (a_max, true)
    } else {
        (a_bar, false)
    }
}

/// Paper eqs. (4) and (6): `ᾱ = α_n + K_v (ẋ_MSM − ẋ_MSM^des)` clipped by eq. (6)
/// ([`clip_touchdown`]), for the step length `x_n` of eq. (4). Returns `(α, saturated)`.
pub fn touchdown_angle(x_n: f64, y_des: f64, k_v: f64, v_msm: f64, v_des: f64) -> (f64, bool) {
    let alpha_n = nominal_angle(x_n, y_des);
    clip_touchdown(x_n, y_des, alpha_n + k_v * (v_msm - v_des), ALPHA_CLIP)
}

/// Paper eq. (7): landing placement `X_c = y_hip^des tan α`.
pub fn landing_placement(y_des: f64, alpha: f64) -> f64 {
    y_des * libm::tan(alpha)
}

/// A cubic in x_hip given by its values and slopes (d/dx_hip) at both ends of `[xa, xb]`.
///
/// Eqs. (14) and (15) are such cubics: eq. (14)'s first branch runs from `−X_1` with slope −1
/// (the foot at rest in the world, eq. 9) to 0 with slope 0 (eq. 11); its second from 0 (slope 0)
/// to `X_c` with slope −1 (eq. 13). Writing them in Hermite form lets a step restart from wherever
/// the foot actually is (section 4) while reproducing the printed polynomials exactly when it
/// starts where eq. (8) says (see the tests).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Cubic {
    /// Start of the interval.
    pub xa: f64,
    /// End of the interval.
    pub xb: f64,
    c: [f64; 4],
}

impl Cubic {
    /// The Hermite cubic with `f(xa) = ya, f'(xa) = sa, f(xb) = yb, f'(xb) = sb`.
    pub fn hermite(xa: f64, ya: f64, sa: f64, xb: f64, yb: f64, sb: f64) -> Self {
        let h = xb - xa;
        // f(xa + t) = ya + sa t + c2 t² + c3 t³.
        let d = yb - ya - sa * h;
        let e = sb - sa;
        let c2 = (3.0 * d - e * h) / (h * h);
        let c3 = (e * h - 2.0 * d) / (h * h * h);
        Self {
            xa,
            xb,
            c: [ya, sa, c2, c3],
        }
    }

    /// Value and slope at `x`, clamped to the interval (held at the ends).
    pub fn eval(&self, x: f64) -> (f64, f64) {
        let t = (x.clamp(self.xa.min(self.xb), self.xa.max(self.xb))) - self.xa;
        let [c0, c1, c2, c3] = self.c;
        let v = c0 + t * (c1 + t * (c2 + t * c3));
        let s = c1 + t * (2.0 * c2 + 3.0 * t * c3);
        let inside = x >= self.xa.min(self.xb) && x <= self.xa.max(self.xb);
        (v, if inside { s } else { 0.0 })
    }
}

/// The desired swing-foot path of one step, relative to the hip (world-aligned axes), as a
/// function of x_hip: the pre-MSM branch on `[x_start, 0]` (empty when the step starts past the
/// MSM) and the post-MSM branch on `[max(x_start, 0), X_n]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SwingPlan {
    /// x_hip at the start of the step (−X̄_c), m.
    pub x_start: f64,
    /// X_n of eq. (4), m.
    pub x_n: f64,
    /// Whether the pre-MSM branch exists.
    pub has_pre: bool,
    /// Eq. (14), x ∈ [−X̄_c, 0].
    pub pre_x: Cubic,
    /// Eq. (15), x ∈ [−X̄_c, 0].
    pub pre_y: Cubic,
    /// Eq. (14), x ∈ (0, X_n].
    pub post_x: Cubic,
    /// Eq. (15), x ∈ (0, X_n].
    pub post_y: Cubic,
    /// Curvature of the reach-down past X_n, 1/m.
    pub reach_curvature: f64,
    /// tan β̂ of the sheared frame `y' = y − tan β̂ · x` the branches are written in; 0 (the
    /// paper) is world-aligned. [`SwingPlan::eval`] returns world-aligned values either way.
    pub tan_slope: f64,
    /// Retraction r: the landing branch ends with slope `−(1 + r)`, the foot moving back in the
    /// world at `r ẋ_hip` (0: at rest, eq. 13).
    pub retraction: f64,
    /// Whether the final approach branch exists (the landing-approach extension): then
    /// `post_*` end where `fin_*` start.
    pub has_fin: bool,
    /// Final approach, x: the foot holds its landing point (moving back at the retraction rate).
    pub fin_x: Cubic,
    /// Final approach, y: a straight, slow descent through the expected ground level.
    pub fin_y: Cubic,
}

impl SwingPlan {
    /// Desired foot position relative to the hip and its slope d/dx_hip, at `x_hip`.
    ///
    /// Past X_n without a touchdown (the ground is lower than planned; the paper does not say
    /// what happens then) the path continues from where eqs. (12)–(13) leave it, with continuous
    /// slope: the foot stays at rest in the world horizontally (slope −1) and reaches down along
    /// a parabola whose curvature mirrors that of eq. (15) at X_n, `6 (h1 + h2) / X_n²`, until it
    /// finds the ground. Before the start of the step it holds the start point.
    pub fn eval(&self, x_hip: f64) -> ([f64; 2], [f64; 2]) {
        let (p, s) = self.eval_in_frame(x_hip);
        let t = self.tan_slope;
        (from_slope_frame(t, p), from_slope_frame(t, s))
    }

    /// [`SwingPlan::eval`] in the plan's own (possibly sheared) frame.
    pub fn eval_in_frame(&self, x_hip: f64) -> ([f64; 2], [f64; 2]) {
        if self.has_fin {
            if x_hip > self.fin_x.xb {
                // Past X_n with the approach: keep descending and retracting at the end rates.
                let xb = self.fin_x.xb;
                let (x, sx) = self.fin_x.eval(xb);
                let (y, sy) = self.fin_y.eval(xb);
                let d = x_hip - xb;
                return ([x + sx * d, y + sy * d], [sx, sy]);
            }
            if x_hip >= self.fin_x.xa {
                let (x, sx) = self.fin_x.eval(x_hip);
                let (y, sy) = self.fin_y.eval(x_hip);
                return ([x, y], [sx, sy]);
            }
        } else if x_hip > self.post_x.xb {
            let xb = self.post_x.xb;
            let (x, _) = self.post_x.eval(xb);
            let (y, _) = self.post_y.eval(xb);
            let d = x_hip - xb;
            let c = self.reach_curvature;
            let back = 1.0 + self.retraction;
            return ([x - back * d, y - 0.5 * c * d * d], [-back, -c * d]);
        }
        let (cx, cy) = if self.has_pre && x_hip <= self.pre_x.xb {
            (&self.pre_x, &self.pre_y)
        } else {
            (&self.post_x, &self.post_y)
        };
        let (x, sx) = cx.eval(x_hip);
        let (y, sy) = cy.eval(x_hip);
        ([x, y], [sx, sy])
    }

    /// The landing branch, eqs. (12)–(15): from `from` (value and slope at `xa`) to the landing
    /// point `(X_c, y_land)` at X_n, with the foot at rest in the world horizontally (eq. 13's
    /// slope −1, or `−(1 + r)` with retraction) and no vertical speed; with the landing approach
    /// ([`super::extensions::Approach`]) the branch is split at `x_r` into the approach and the
    /// final descent ([`super::extensions::approach_branches`]).
    pub fn set_landing(&mut self, xa: f64, from: ([f64; 2], [f64; 2]), end: (f64, f64, f64)) {
        let (x_n, x_c, y_land) = end;
        let (v, s) = from;
        let back = -(1.0 + self.retraction);
        self.has_fin = false;
        self.post_x = Cubic::hermite(xa, v[0], s[0], x_n, x_c, back);
        self.post_y = Cubic::hermite(xa, v[1], s[1], x_n, y_land, 0.0);
    }
}

/// A hip-relative point (and its slope d/dx_hip) from world-aligned axes into the slope frame of
/// the slope-frame extension ([`super::extensions::slope_estimate`]):
/// `y' = y − tan β̂ · x` (0 slope: unchanged, bit for bit).
pub fn to_slope_frame(tan_beta: f64, p: [f64; 2]) -> [f64; 2] {
    if tan_beta == 0.0 {
        p
    } else {
        [p[0], p[1] - tan_beta * p[0]]
    }
}

/// The inverse of [`to_slope_frame`]: `y = y' + tan β̂ · x`.
pub fn from_slope_frame(tan_beta: f64, p: [f64; 2]) -> [f64; 2] {
    if tan_beta == 0.0 {
        p
    } else {
        [p[0], p[1] + tan_beta * p[0]]
    }
}

/// How the swing foot tracks its trajectory.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SwingTracking {
    /// Task-space PD through the manipulator Jacobian, `τ = Jᵀ(K_p e + K_d ė)` (+ gravity
    /// compensation).
    TaskSpace,
    /// Inverse kinematics of the desired position (human-like knee branch), then joint PD.
    JointSpace,
}

/// Gains of the swing leg's tracking, a PD of a 2-link fixed-base manipulator (section 4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwingGains {
    /// Joint space (the default) or task space.
    pub tracking: SwingTracking,
    /// Task-space stiffness (x, y), N/m.
    pub kp_task: [f64; 2],
    /// Task-space damping (x, y), N·s/m.
    pub kd_task: [f64; 2],
    /// Joint-space stiffness (hip, knee), N·m/rad.
    pub kp_joint: [f64; 2],
    /// Joint-space damping (hip, knee), N·m·s/rad.
    pub kd_joint: [f64; 2],
    /// Add the leg's static gravity torques (the PD-plus-gravity law of a 2-link arm).
    pub gravity_comp: bool,
}

/// The swing leg as its encoders read it: hip θsw2 (relative to the torso) and knee θsw1, with
/// their rates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingJoints {
    /// θsw2, rad.
    pub hip: f64,
    /// θsw1, rad.
    pub knee: f64,
    /// θ̇sw2, rad/s.
    pub hip_rate: f64,
    /// θ̇sw1, rad/s.
    pub knee_rate: f64,
}

/// PD tracking of a desired foot position `pt` and velocity `vt` (torso frame, relative to the
/// hip) by the swing leg with link lengths `legs = (L_th, L_sh)`. Returns `(τsw2, τsw1)` without
/// gravity compensation.
pub fn track(
    gains: &SwingGains,
    legs: (f64, f64),
    pt: [f64; 2],
    vt: [f64; 2],
    j: &SwingJoints,
) -> (f64, f64) {
    let (l_th, l_sh) = legs;
    let (a, bq) = (j.hip, j.knee);
    let (ad, bd) = (j.hip_rate, j.knee_rate);
    match gains.tracking {
        SwingTracking::TaskSpace => {
            let x = leg_fk(l_th, l_sh, a, bq);
            let jac = leg_jacobian(l_th, l_sh, a, bq);
            let v = [
                jac[0][0] * ad + jac[0][1] * bd,
                jac[1][0] * ad + jac[1][1] * bd,
            ];
            let f = [
                gains.kp_task[0] * (pt[0] - x[0]) + gains.kd_task[0] * (vt[0] - v[0]),
                gains.kp_task[1] * (pt[1] - x[1]) + gains.kd_task[1] * (vt[1] - v[1]),
            ];
            (
                jac[0][0] * f[0] + jac[1][0] * f[1],
                jac[0][1] * f[0] + jac[1][1] * f[1],
            )
        }
        SwingTracking::JointSpace => {
            let (a_des, b_des) = leg_ik(l_th, l_sh, pt);
            let jac = leg_jacobian(l_th, l_sh, a_des, b_des);
            let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
            let (ad_des, bd_des) = if det.abs() > SINGULAR_DET {
                (
                    (jac[1][1] * vt[0] - jac[0][1] * vt[1]) / det,
                    (-jac[1][0] * vt[0] + jac[0][0] * vt[1]) / det,
                )
            } else {
                (0.0, 0.0)
            };
            (
                gains.kp_joint[0] * (a_des - a) + gains.kd_joint[0] * (ad_des - ad),
                gains.kp_joint[1] * (b_des - bq) + gains.kd_joint[1] * (bd_des - bd),
            )
        }
    }
}

/// Foot position of the 2-link swing leg relative to the hip in the torso frame, from θsw2
/// (hip, relative to the torso) and θsw1 (knee): `p = −L_th u(a) − L_sh u(a + b)`.
pub fn leg_fk(l_th: f64, l_sh: f64, a: f64, b: f64) -> [f64; 2] {
    let (sa, ca) = libm::sincos(a);
    let (sab, cab) = libm::sincos(a + b);
    [l_th * sa + l_sh * sab, -(l_th * ca + l_sh * cab)]
}

/// Jacobian of [`leg_fk`] with respect to (a, b), row-major.
pub fn leg_jacobian(l_th: f64, l_sh: f64, a: f64, b: f64) -> [[f64; 2]; 2] {
    let (sa, ca) = libm::sincos(a);
    let (sab, cab) = libm::sincos(a + b);
    [
        [l_th * ca + l_sh * cab, l_sh * cab],
        [l_th * sa + l_sh * sab, l_sh * sab],
    ]
}

/// Inverse kinematics of the swing leg with the human-like knee (b ≤ 0 in swing coordinates:
/// the knee points forward). Targets out of reach are pulled onto the reachable annulus.
pub fn leg_ik(l_th: f64, l_sh: f64, p: [f64; 2]) -> (f64, f64) {
    let r_max = (l_th + l_sh) * 0.9999;
    let r_min = (l_th - l_sh).abs() * 1.0001 + 1e-6;
    let r = libm::sqrt(p[0] * p[0] + p[1] * p[1]).clamp(r_min, r_max);
    let cb = ((r * r - l_th * l_th - l_sh * l_sh) / (2.0 * l_th * l_sh)).clamp(-1.0, 1.0);
    let b = -libm::acos(cb);
    // Angle of p from the downward vertical, counter-clockwise.
    let psi = libm::atan2(p[0], -p[1]);
    let beta = libm::atan2(l_sh * libm::sin(b), l_th + l_sh * libm::cos(b));
    (psi - beta, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eq. (14) and (15) exactly as printed.
    fn eq14(x: f64, xc_bar: f64, x1: f64, x_n: f64, x_c: f64) -> f64 {
        if x <= 0.0 {
            -(xc_bar + 2.0 * x1) / xc_bar.powi(3) * x.powi(3)
                - (xc_bar + 3.0 * x1) / xc_bar.powi(2) * x.powi(2)
        } else {
            -(x_n + 2.0 * x_c) / x_n.powi(3) * x.powi(3) + (x_n + 3.0 * x_c) / x_n.powi(2) * x * x
        }
    }
    fn eq15(x: f64, xc_bar: f64, x_n: f64, h1: f64, h2: f64, y: f64) -> f64 {
        if x <= 0.0 {
            -2.0 * h1 / xc_bar.powi(3) * x.powi(3) - 3.0 * h1 / xc_bar.powi(2) * x * x + h1 - y
        } else {
            2.0 * (h1 + h2) / x_n.powi(3) * x.powi(3) - 3.0 * (h1 + h2) / x_n.powi(2) * x * x + h1
                - y
        }
    }

    #[test]
    fn hermite_form_reproduces_eqs_14_and_15() {
        let (xc_bar, x1, x_n, x_c, h1, h2, y) = (0.15, 0.17, 0.16, 0.19, 0.08, 0.025, 0.8);
        let pre_x = Cubic::hermite(-xc_bar, -x1, -1.0, 0.0, 0.0, 0.0);
        let post_x = Cubic::hermite(0.0, 0.0, 0.0, x_n, x_c, -1.0);
        let pre_y = Cubic::hermite(-xc_bar, -y, 0.0, 0.0, h1 - y, 0.0);
        let post_y = Cubic::hermite(0.0, h1 - y, 0.0, x_n, -h2 - y, 0.0);
        for i in 0..=100 {
            let x = -xc_bar + (xc_bar + x_n) * i as f64 / 100.0;
            let (cx, cy) = if x <= 0.0 {
                (&pre_x, &pre_y)
            } else {
                (&post_x, &post_y)
            };
            assert!((cx.eval(x).0 - eq14(x, xc_bar, x1, x_n, x_c)).abs() < 1e-12);
            assert!((cy.eval(x).0 - eq15(x, xc_bar, x_n, h1, h2, y)).abs() < 1e-12);
        }
        // Boundary conditions, eqs. (8)–(13): slopes −1 / 0 / −1 for x, 0 everywhere for y.
        assert!((pre_x.eval(-xc_bar).1 + 1.0).abs() < 1e-12);
        assert!(pre_x.eval(0.0).1.abs() < 1e-12);
        assert!((post_x.eval(x_n).1 + 1.0).abs() < 1e-12);
        assert!((post_y.eval(x_n).0 + h2 + y).abs() < 1e-12);
    }

    #[test]
    fn touchdown_angle_clips() {
        let x_n = paper_step_length(0.4, 0.8);
        let a_n = nominal_angle(x_n, 0.8);
        assert!((x_n - 0.16).abs() < 1e-15);
        assert!((a_n - (0.2f64).atan()).abs() < 1e-15);
        let (a, sat) = touchdown_angle(x_n, 0.8, 1.5, 0.7, 0.7);
        assert!(!sat && (a - a_n).abs() < 1e-15);
        let (a, sat) = touchdown_angle(x_n, 0.8, 1.5, 5.0, 0.7);
        assert!(sat && (a - (0.3f64).atan()).abs() < 1e-15);
        let (a, sat) = touchdown_angle(x_n, 0.8, 1.5, -5.0, 0.7);
        assert!(sat && (a - (0.1f64).atan()).abs() < 1e-15);
        assert!((landing_placement(0.8, (0.3f64).atan()) - 0.24).abs() < 1e-12);
    }

    #[test]
    fn ik_inverts_fk_on_the_human_branch() {
        for &(a, b) in &[(0.3, -0.5), (-0.2, -1.2), (0.9, -0.1), (0.0, -2.0)] {
            let p = leg_fk(0.42, 0.49, a, b);
            let (a2, b2) = leg_ik(0.42, 0.49, p);
            assert!(
                (a - a2).abs() < 1e-9 && (b - b2).abs() < 1e-9,
                "{a},{b} -> {a2},{b2}"
            );
        }
    }
}
