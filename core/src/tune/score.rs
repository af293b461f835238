//! The grade of one walk and how an objective combines its walks' grades into its score.
//!
//! # One walk (a score in [0, 1])
//! - Invalid (the candidate breaks a constraint between parameters): 0.
//! - Fell (or diverged) at t of a walk of duration D: 0.5 · t / D — every fall scores below
//!   every walk that lasted, and a later fall above an earlier one.
//! - Walked the whole duration: 0.5 + 0.5 · g_v · g_F · g_θ, where
//!   - g_v = tol / max(tol, |e|), e the mean settled MSM speed minus the desired one (1 within
//!     the tolerance, ½ at twice it; 0 without a settled MSM);
//!   - g_F = 1 with the peak vertical force at or under the paper's 2 kN bound
//!     ([`FY_BOUND`]), else 2 kN / F_peak;
//!   - g_θ = 1 with the largest torso excursion at or under [`TORSO_BOUND_RAD`], else that bound
//!     over the excursion.
//!
//! So a walk scores 1 exactly when it walked its whole duration with the MSM speed within
//! tolerance, inside the paper's force bound and with the torso upright; anything less is
//! graded, so a search can climb it. An objective's score is the mean of its walks' (the
//! `push` objective: the smallest push survived over its phases, see [`push_value`]).

use crate::metrics::{Summary, FY_BOUND};
use serde::{Deserialize, Serialize};

/// Largest torso excursion a walk may have and still score 1, rad (about 6°: the paper's
/// gait stays within a few hundredths of a radian; the fall test is at 0.6).
pub const TORSO_BOUND_RAD: f64 = 0.1;
/// The mechanical cost of transport the `efficiency` objective asks for (issue "robustness
/// records": at most 0.5 at 0.7 m/s on flat ground; ATRIAS walks at about 1).
pub const COT_TARGET: f64 = 0.5;

/// What one scenario of an evaluation came to: its grade and the figures a scatter plots it
/// against.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScenarioResult {
    /// The scenario's name.
    pub name: String,
    /// Its grade in [0, 1] (see the module docs).
    pub score: f64,
    /// The candidate's preset for this scenario was valid.
    pub valid: bool,
    /// Why not, or why it fell.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub why: Option<String>,
    /// It fell (or diverged).
    pub fell: bool,
    /// Simulated time reached, s.
    pub t_end_s: f64,
    /// Mean settled MSM speed minus the desired one, m/s.
    pub msm_error_mps: Option<f64>,
    /// Peak vertical contact force, N.
    pub fy_max_n: f64,
    /// Largest |θtor|, rad.
    pub torso_max_abs_rad: f64,
    /// Mechanical cost of transport over the settled steps.
    pub cot_mech: Option<f64>,
    /// The walk's trace hash (replay with the candidate's link and the scenario's sets).
    pub trace_hash: String,
}

impl ScenarioResult {
    /// The result of a candidate that could not be walked on this scenario.
    pub fn invalid(name: &str, why: String) -> Self {
        Self {
            name: name.to_string(),
            score: 0.0,
            valid: false,
            why: Some(why),
            fell: false,
            t_end_s: 0.0,
            msm_error_mps: None,
            fy_max_n: 0.0,
            torso_max_abs_rad: 0.0,
            cot_mech: None,
            trace_hash: String::new(),
        }
    }

    /// The result of a walk of `duration` s at desired speed `v_des` with tolerance `tol`,
    /// graded by [`walk_grade`].
    pub fn of(name: &str, s: &Summary, duration: f64, v_des: f64, tol: f64) -> Self {
        let e = s.msm_speed_mean_mps.map(|m| m - v_des);
        Self {
            name: name.to_string(),
            score: walk_grade(s, duration, v_des, tol),
            valid: true,
            why: s.fall_reason.clone(),
            fell: s.fell,
            t_end_s: s.t_end_s,
            msm_error_mps: e,
            fy_max_n: s.fy_max_n,
            torso_max_abs_rad: s.torso_max_abs_rad,
            cot_mech: s.cot_mech,
            trace_hash: s.trace_hash.clone(),
        }
    }
}

/// The grade of a walk (module docs): survival, then speed error, force peak and torso.
pub fn walk_grade(s: &Summary, duration: f64, v_des: f64, tol: f64) -> f64 {
    if s.fell {
        return 0.5 * (s.t_end_s / duration).clamp(0.0, 1.0);
    }
    let g_v = match s.msm_speed_mean_mps {
        Some(m) if m.is_finite() => tol / tol.max((m - v_des).abs()).max(f64::MIN_POSITIVE),
        _ => 0.0,
    };
    let g_f = ratio(FY_BOUND, s.fy_max_n);
    let g_t = ratio(TORSO_BOUND_RAD, s.torso_max_abs_rad);
    0.5 + 0.5 * (g_v * g_f * g_t).clamp(0.0, 1.0)
}

/// bound / value where the value exceeds the bound, else 1 (0 for a value that is not a
/// number).
fn ratio(bound: f64, value: f64) -> f64 {
    if value.is_nan() {
        0.0
    } else if value <= bound {
        1.0
    } else {
        bound / value
    }
}

/// The `efficiency` objective's grade of a walk: the walk's own grade, halved unless its cost
/// of transport meets [`COT_TARGET`] (then COT_TARGET / cot of the other half): walking comes
/// first, and 1 means a walk that scores 1 at a cost at most the target.
pub fn efficiency_grade(walk: f64, cot: Option<f64>) -> f64 {
    let g = match cot {
        Some(c) if c.is_finite() && c > 0.0 => (COT_TARGET / c).min(1.0),
        _ => 0.0,
    };
    walk * (0.5 + 0.5 * g)
}

/// The `push` objective's value of one phase and direction from its walks at increasing
/// impulses (each a survival fraction after the push, in [0, 1], in order of impulse): the
/// levels survived from the smallest up, plus the fraction of the first failing one, over the
/// number of levels. 1 = the largest impulse survived (and every one below it).
pub fn push_value(survived: &[f64]) -> f64 {
    if survived.is_empty() {
        return 0.0;
    }
    let mut v = 0.0;
    for &s in survived {
        if s >= 1.0 {
            v += 1.0;
        } else {
            v += s.clamp(0.0, 1.0);
            break;
        }
    }
    v / survived.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(fell: bool, t: f64, msm: Option<f64>, fy: f64, torso: f64) -> Summary {
        let s = crate::run::summary("paper", Some(0.05)).unwrap();
        Summary {
            fell,
            t_end_s: t,
            msm_speed_mean_mps: msm,
            fy_max_n: fy,
            torso_max_abs_rad: torso,
            ..s
        }
    }

    #[test]
    fn grades_order_falls_below_walks_and_one_means_a_walk_within_tolerance() {
        let g = |s: &Summary| walk_grade(s, 20.0, 0.7, 0.05);
        assert_eq!(g(&summary(false, 20.0, Some(0.74), 1500.0, 0.05)), 1.0);
        assert!((g(&summary(false, 20.0, Some(0.8), 1500.0, 0.05)) - 0.75).abs() < 1e-12);
        assert_eq!(g(&summary(false, 20.0, Some(0.7), 4000.0, 0.05)), 0.75);
        assert_eq!(g(&summary(false, 20.0, Some(0.7), 1500.0, 0.2)), 0.75);
        assert_eq!(g(&summary(false, 20.0, None, 1500.0, 0.05)), 0.5);
        assert_eq!(g(&summary(true, 10.0, Some(0.7), 1500.0, 0.05)), 0.25);
        assert!(g(&summary(true, 19.9, Some(0.7), 0.0, 0.0)) < 0.5);
        assert_eq!(efficiency_grade(1.0, Some(0.25)), 1.0);
        assert_eq!(efficiency_grade(1.0, Some(1.0)), 0.75);
        assert_eq!(efficiency_grade(0.5, None), 0.25);
        assert_eq!(push_value(&[1.0, 1.0, 1.0]), 1.0);
        assert_eq!(push_value(&[1.0, 0.5, 1.0]), 0.5);
        assert_eq!(push_value(&[0.0, 1.0]), 0.0);
    }
}
