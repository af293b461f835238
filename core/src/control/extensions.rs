//! Opt-in extensions of the paper's controller that widen the terrain, speed and friction range it
//! walks. Each is one law in one function below, switched by one parameter whose default is the
//! paper's behaviour: with every extension at its default the controller computes exactly what
//! the paper's does, bit for bit (the pinned trace hashes hold it to that). The README's
//! "Extensions" section has each one's measured effect.
//!
//! Like the paper's controller they use only what a robot senses: joint angles and rates, torso
//! attitude, foot forces, and the footholds it has stood on ([`super::footholds`]).

use super::footholds::Footholds;
use super::height::HeightGains;
use super::swing;
// The slope frame's two maps live with the swing path that is written in it (so swing.rs needs
// nothing from here); they are part of this extension's interface.
pub use super::swing::{from_slope_frame, to_slope_frame};
use serde::{Deserialize, Serialize};

/// The extensions' settings. Every default is the paper's behaviour.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExtensionGains {
    /// c_0 of eq. (6)'s lower clip `α_min = atan(c_0 X_n / y_hip^des)` ([`speed_law_pi`]; the
    /// paper: 0.5).
    pub alpha_min_fraction: f64,
    /// X_n set directly, m ([`step_length`]); 0: the paper's `X_n = 0.5 μ y_hip^des`.
    pub step_length: f64,
    /// Exponent e of the speed schedule of X_n ([`step_length`]); 0: no schedule.
    pub step_speed_exponent: f64,
    /// Integral gain of the speed law, rad/(m/s) per step ([`speed_law_pi`]); 0: eq. (4).
    pub k_i: f64,
    /// Footholds in the slope estimate ([`slope_estimate`]); 0: level frame (the paper).
    pub slope_footholds: usize,
    /// The landing approach ([`approach_branches`]).
    pub approach: Approach,
    /// Swing-leg retraction r: at touchdown the foot moves back in the world at `r ẋ_hip`
    /// ([`super::swing::SwingPlan::set_landing`]); 0: at rest (eq. 13).
    pub retraction: f64,
    /// Height-reference blend at a landing ([`blended_reference`]); off: eq. (23)'s fixed
    /// reference.
    pub height_blend: bool,
    /// k of the arc height reference ([`arc_reference`]); 0: the level reference of eq. (23).
    pub height_arc: f64,
    /// κ of the vault limit on the touchdown angle ([`vault_limit`]); 0: off.
    pub vault: f64,
}

/// The landing approach: where the foot finishes its forward swing and how it meets the ground.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Approach {
    /// ρ: fraction of the post-MSM hip travel after which the foot holds its landing point and
    /// descends slowly; 0: off (eqs. 14–15 as printed).
    pub fraction: f64,
    /// h_a: height above the support-foot level (in the slope frame) where the slow descent
    /// starts, m.
    pub height: f64,
}

impl Default for ExtensionGains {
    /// Every extension off: the paper's controller.
    fn default() -> Self {
        Self {
            alpha_min_fraction: swing::ALPHA_CLIP[0],
            step_length: 0.0,
            step_speed_exponent: 0.0,
            k_i: 0.0,
            slope_footholds: 0,
            approach: Approach::default(),
            retraction: 0.0,
            height_blend: false,
            height_arc: 0.0,
            vault: 0.0,
        }
    }
}

impl ExtensionGains {
    /// Eq. (6)'s clip factors `[c_0, c_1]` in use.
    pub fn alpha_clip(&self) -> [f64; 2] {
        [self.alpha_min_fraction, swing::ALPHA_CLIP[1]]
    }

    /// Whether the speed law is the paper's eqs. (4)–(6) unchanged.
    pub fn paper_speed_law(&self) -> bool {
        self.k_i == 0.0 && self.alpha_min_fraction == swing::ALPHA_CLIP[0] && self.vault == 0.0
    }

    /// Whether the slope frame is in use.
    pub fn slope_frame(&self) -> bool {
        self.slope_footholds >= 2
    }

    /// Whether eq. (23)'s reference moves (slope frame, landing blend or arc).
    pub fn moving_height_reference(&self) -> bool {
        self.slope_frame() || self.height_blend || self.height_arc > 0.0
    }
}

/// The speed at which the step-length schedule leaves X_n unchanged, m/s: the paper's desired
/// speed, at which its step length and the default gains were chosen.
pub const SCHEDULE_SPEED: f64 = 0.7;

/// The range of measured speeds the step-length schedule follows, m/s (a stall or a fall
/// measures anything).
pub const SCHEDULE_SPEED_RANGE: [f64; 2] = [0.2, 2.0];

/// Step length: `X_n = X_n0 (v / v_0)^e`, with `X_n0 = x_n^set` when set, else the paper's
/// eq. (4) choice `X_n0 = 0.5 μ y_hip^des` ([`swing::paper_step_length`]), and a speed schedule of
/// exponent e about `v_0` = [`SCHEDULE_SPEED`] (e = 0: none) in the last measured MSM speed `v`
/// (clamped to [`SCHEDULE_SPEED_RANGE`]; `v_0` before the first MSM). Setting X_n0 decouples the
/// step from the friction the ground has: eq. (4) ties them so the nominal touchdown angle uses
/// half the friction cone (`tan α_n = μ/2`), which makes steps of 0.34 m at μ = 0.8 and 0.11 m at
/// 0.25. The schedule lengthens the steps of a fast walk, where eq. (6)'s clip (placements
/// 0.5–1.5 X_n) bounds the speed the law can reach, and shortens those of a slow one; following
/// the measured speed rather than the desired one, a change of the desired speed lengthens the
/// steps only as the walk speeds up.
pub fn step_length(ext: &ExtensionGains, mu: f64, y_des: f64, v_msm: Option<f64>) -> f64 {
    let x_n0 = if ext.step_length > 0.0 {
        ext.step_length
    } else {
        swing::paper_step_length(mu, y_des)
    };
    if ext.step_speed_exponent == 0.0 {
        return x_n0;
    }
    let [lo, hi] = SCHEDULE_SPEED_RANGE;
    let v = match v_msm {
        Some(v) if v.is_finite() => v.clamp(lo, hi),
        _ => SCHEDULE_SPEED,
    };
    x_n0 * libm::pow(v / SCHEDULE_SPEED, ext.step_speed_exponent)
}

/// Speed law with integral action and a wider clip (extends eqs. 4 and 6):
/// `ᾱ_k = α_n + K_v e_k + K_i Σ_{j≤k} e_j`, `e_k = ẋ_hip,MSM,k − ẋ_hip,MSM^des`, clipped by
/// eq. (6) with the lower factor c_0 ([`ExtensionGains::alpha_clip`]). The proportional law of
/// eq. (4) leaves a steady speed offset wherever the touchdown angle that holds the speed is not
/// α_n (slopes, the swing leg's push, speeds far from the one the defaults were chosen at); the
/// sum removes it. Eq. (6)'s `α_min = atan(0.5 X_n / y)` bounds how little a step may brake, and
/// so the speed the walk can reach; a smaller c_0 lets it place the foot nearer the hip.
/// Anti-windup: the sum only grows while α is inside its clip (conditional integration), and
/// `K_i Σ e` stays within the clip's width. `sum` is the controller's running Σ e (untouched when
/// K_i = 0). Returns `(α, saturated)`.
pub fn speed_law_pi(
    ext: &ExtensionGains,
    (x_n, y_des): (f64, f64),
    k_v: f64,
    (v_msm, v_des): (f64, f64),
    sum: &mut f64,
) -> (f64, bool) {
    let clip = ext.alpha_clip();
    let e = v_msm - v_des;
    let alpha_n = swing::nominal_angle(x_n, y_des);
    if ext.k_i == 0.0 {
        return swing::clip_touchdown(x_n, y_des, alpha_n + k_v * e, clip);
    }
    let k_i = ext.k_i;
    let width = libm::atan(clip[1] * x_n / y_des) - libm::atan(clip[0] * x_n / y_des);
    let bound = width / k_i;
    let trial = (*sum + e).clamp(-bound, bound);
    let (alpha, sat) = swing::clip_touchdown(x_n, y_des, alpha_n + k_v * e + k_i * trial, clip);
    if !sat {
        *sum = trial;
    }
    (alpha, sat)
}

/// Vault limit on the touchdown angle: a foot placed at α ahead lifts the hip by about
/// `y (1 − cos α)` on the way to the next MSM (the stance leg as an inverted pendulum of length
/// y_hip^des), paid from the kinetic energy the hip has at the landing,
/// `½ v_td² = ½ v_MSM² + g y (1 − cos θ_n)` with `θ_n = atan(X_n / y)` (the drop from this MSM
/// to the landing at X_n). A walker that is slow — starting, stepping up, braking hard — and
/// places the foot far ahead cannot vault over it and falls back. The law keeps the landing
/// within a fraction κ of that energy (the rest is lost in the impact):
/// `α ≤ α_v = acos(1 − κ v_td² / (2 g y))`, never below eq. (6)'s α_min. Returns `(α, limited)`.
pub fn vault_limit(
    kappa: f64,
    (alpha, alpha_min): (f64, f64),
    (x_n, y_des): (f64, f64),
    v_msm: f64,
    g: f64,
) -> (f64, bool) {
    let theta_n = swing::nominal_angle(x_n, y_des);
    let e_td = 0.5 * v_msm * v_msm + g * y_des * (1.0 - libm::cos(theta_n));
    let c = (1.0 - kappa * e_td / (g * y_des)).clamp(-1.0, 1.0);
    let alpha_v = libm::acos(c).max(alpha_min);
    if alpha > alpha_v {
        (alpha_v, true)
    } else {
        (alpha, false)
    }
}

/// Local slope from the footholds: `tan β̂` of the least-squares line through the newest `n`
/// ([`Footholds::line`]), 0 while they are too few. The swing path (eqs. 14–15) and the hip-height
/// reference (eq. 23) are then written in the sheared frame `y' = y − tan β̂ · x` that makes
/// that line level ([`to_slope_frame`], [`height_reference`]), so on a slope the foot aims `h2`
/// below the ground ahead rather than below the support foot's level, and the hip keeps its
/// height above the ground under it rather than above the support foot.
pub fn slope_estimate(ext: &ExtensionGains, footholds: &Footholds) -> f64 {
    if !ext.slope_frame() {
        return 0.0;
    }
    footholds
        .line(ext.slope_footholds)
        .map_or(0.0, |(s, _, _)| s)
}

/// Landing approach (replaces the post-MSM branch of eqs. 14–15 when ρ > 0). Eq. (15) aims the
/// foot h2 below the support level at X_n along a cubic whose steepest part crosses that level:
/// on higher ground the foot lands early, still swinging forward at 2–3× the hip speed and
/// descending at about 1 m/s, and far ahead of its planned point. The approach splits the branch
/// at `x_r = x_a + ρ (X_n − x_a)`:
///
/// * x: a cubic from the apex to `X_c' = X_c + (1 + r)(X_n − x_r)` at x_r, arriving with slope
///   `−(1 + r)`, then the straight line of that slope to X_c at X_n — from x_r on the foot holds
///   its landing point in the world (moving back at `r ẋ_hip` with retraction r), so wherever the
///   ground is met the foot lands where eq. (7) placed it;
/// * y: a cubic from the apex to `h_a` above the support level at x_r with slope `−δ`, then the
///   straight descent of slope `−δ = −(h_a + h2)/(X_n − x_r)` to h2 below it at X_n — the foot
///   meets any ground within `[−h2, h_a]` at the vertical speed `δ ẋ_hip`.
///
/// Past X_n both lines continue at their slopes until the foot finds the ground. `from` is the
/// branch's start (value, slope d/dx_hip) at `xa`; `end` is `(X_n, X_c, y_land = −h2 − y_des)`.
pub fn approach_branches(
    plan: &mut swing::SwingPlan,
    approach: &Approach,
    xa: f64,
    from: ([f64; 2], [f64; 2]),
    end: (f64, f64, f64),
    h2: f64,
) {
    use swing::Cubic;
    let (x_n, x_c, y_land) = end;
    let (v, s) = from;
    // Both branches span at least MIN_BRANCH of hip travel (a step that starts, or an MSM that
    // is decided, late).
    let xa = xa.min(x_n - 2.0 * swing::MIN_BRANCH);
    let x_r = (xa + approach.fraction.clamp(0.0, 1.0) * (x_n - xa))
        .min(x_n - swing::MIN_BRANCH)
        .max(xa + swing::MIN_BRANCH);
    let back = -(1.0 + plan.retraction);
    let x_c_r = x_c - back * (x_n - x_r);
    let y_r = y_land + h2 + approach.height;
    let descent = (y_land - y_r) / (x_n - x_r);
    plan.has_fin = true;
    plan.post_x = Cubic::hermite(xa, v[0], s[0], x_r, x_c_r, back);
    plan.post_y = Cubic::hermite(xa, v[1], s[1], x_r, y_r, descent);
    plan.fin_x = Cubic::hermite(x_r, x_c_r, back, x_n, x_c, back);
    plan.fin_y = Cubic::hermite(x_r, y_r, descent, x_n, y_land, descent);
}

/// Hip-height reference in the slope frame: `y_ref = y_hip^des + tan β̂ · x_hip` with rate
/// `ẏ_ref = tan β̂ · ẋ_hip`, the hip height above the support foot that keeps it `y_hip^des`
/// above the estimated ground line under the hip. Returns `(y_ref, ẏ_ref)`.
pub fn height_reference(tan_beta: f64, y_des: f64, x_hip: f64, xd_hip: f64) -> (f64, f64) {
    (y_des + tan_beta * x_hip, tan_beta * xd_hip)
}

/// Arc height reference: eq. (23) holds the hip level at y_hip^des above the support foot, so
/// the support leg must shorten as the hip approaches the foot and lengthen after it — a leg of
/// constant length would carry the hip on the arc `√(y² − x_hip²)`. Shortening the leg takes a
/// force below the weight: the support foot unloads in the first half of every stance (more so on
/// long or fast steps) and slips under the torso torque. The reference follows a fraction k of
/// that arc instead:
/// `y_ref = y_hip^des − k (y_hip^des − √(y_hip^des² − x_hip²))`, with rate
/// `ẏ_ref = −k x_hip ẋ_hip / √(y_hip^des² − x_hip²)` (k = 1: the arc of a rigid leg; the hip is
/// still y_hip^des above the foot at the MSM). Returns `(y_ref, ẏ_ref)` before the slope frame.
pub fn arc_reference(k: f64, y_des: f64, x_hip: f64, xd_hip: f64) -> (f64, f64) {
    let x = x_hip.clamp(-0.9 * y_des, 0.9 * y_des);
    let r = libm::sqrt(y_des * y_des - x * x);
    (y_des - k * (y_des - r), -k * x * xd_hip / r)
}

/// Eq. (23) with a moving reference:
/// `F_des = K_p (y_ref − y_hip) + K_d (ẏ_ref − ẏ_hip) + m_total g`, clipped to `[f_min, f_max]`.
/// Returns `(F_des clipped, F_des unclipped)`.
pub fn desired_force_tracking(
    gains: &HeightGains,
    (y_ref, yd_ref): (f64, f64),
    (y, y_rate): (f64, f64),
    weight: f64,
) -> (f64, f64) {
    let f = gains.k_p * (y_ref - y) + gains.k_d * (yd_ref - y_rate) + weight;
    (f.max(gains.f_clip[0]).min(gains.f_clip[1]), f)
}

/// Height-reference blend: at a landing the hip's height above the new support foot differs
/// from the reference by `Δ_0 = y_hip − y_ref` (the step's height change, up to the roughness),
/// and eq. (23) answers with a force step that unloads the new support foot (F_des at its lower
/// clip, the foot slips under the torso torque) or loads it hard. The reference starts at the
/// hip's height instead and joins eq. (23)'s over one X_n of hip travel:
/// `y_ref' = y_ref + Δ_0 w`, `w = 1 − (x_hip − x_start) / X_n` clamped to [0, 1] (x_start is
/// x_hip at the landing), with rate `ẏ_ref' = ẏ_ref − Δ_0 ẋ_hip / X_n` while `0 < w < 1`.
/// Returns `(y_ref', ẏ_ref')`.
pub fn blended_reference(
    (y_ref, yd_ref): (f64, f64),
    delta0: f64,
    (x_start, x_n): (f64, f64),
    (x_hip, xd_hip): (f64, f64),
) -> (f64, f64) {
    let w = 1.0 - (x_hip - x_start) / x_n;
    if w <= 0.0 {
        (y_ref, yd_ref)
    } else if w >= 1.0 {
        (y_ref + delta0, yd_ref)
    } else {
        (y_ref + delta0 * w, yd_ref - delta0 * xd_hip / x_n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integral_removes_a_steady_offset_and_does_not_wind_up() {
        let (x_n, y) = (0.148, 0.845);
        let mut sum = 0.0;
        // A constant error of +0.05 m/s: the angle keeps growing until the clip, then stops.
        let mut last = 0.0;
        let ext = ExtensionGains {
            k_i: 0.1,
            ..ExtensionGains::default()
        };
        for _ in 0..200 {
            let (a, _) = speed_law_pi(&ext, (x_n, y), 0.75, (0.75, 0.7), &mut sum);
            assert!(a >= last - 1e-15);
            last = a;
        }
        let a_max = libm::atan(1.5 * x_n / y);
        assert!((last - a_max).abs() < 1e-12);
        let width = a_max - libm::atan(0.5 * x_n / y);
        assert!(0.1 * sum <= width + 1e-12);
        // With no error the integral alone holds the angle it reached.
        let (a0, _) = speed_law_pi(&ext, (x_n, y), 0.75, (0.7, 0.7), &mut sum);
        assert!(a0 > swing::nominal_angle(x_n, y));
    }

    #[test]
    fn slope_frame_round_trips_and_is_the_identity_when_level() {
        let p = [0.21, -0.83];
        assert_eq!(to_slope_frame(0.0, p), p);
        let q = from_slope_frame(0.1, to_slope_frame(0.1, p));
        assert!((q[1] - p[1]).abs() < 1e-15);
        let (y, yd) = height_reference(0.1, 0.845, 0.1, 0.7);
        assert!((y - 0.855).abs() < 1e-12 && (yd - 0.07).abs() < 1e-12);
    }
}
