//! Foot–ground contact, paper eq. (2): the nonlinear spring-damper ground of Azad & Featherstone
//! (ACRA 2010), the model behind `gcontact` in Featherstone's spatial_v2 (docs/model.md,
//! "Contact").
//!
//! Each foot is a point. With penetration depth `d ≥ 0` along the face normal and its rate `ḋ`:
//!
//! * normal force `F_n = max(0, K_n d^1.5 + D_n d^0.5 ḋ)`; the foot is *in contact* when `F_n > 0`
//!   (a foot leaving faster than the ground recovers feels no force);
//! * the ground's tangential deformation `u` is a state variable. While sticking it follows the
//!   foot, `u̇ = v_t`, and the tangential force is `F_t = −K_t d^0.5 u − D_t d^0.5 u̇`;
//! * if `|F_t| > μ F_n` the foot slips: `F_t` is clipped to `±μ F_n` and `u̇` is the rate that makes
//!   the spring-damper produce exactly that force, `u̇ = −(F_t / d^0.5 + K_t u) / D_t`;
//! * out of contact the deformation relaxes, `u̇ = −(K_t / D_t) u`.
//!
//! On flat ground the normal is vertical and this is eq. (2) as printed (x is `u`, y is `d`).

use crate::error::Error;
use crate::terrain::{ContactGeometry, Face, Heights, Terrain};
use serde::{Deserialize, Serialize};

/// Constants of the ground model (paper eq. 2). The paper gives none; defaults are in
/// [`ContactParams::default`] with their reasons.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactParams {
    /// K_n, normal stiffness, N/m^1.5.
    pub kn: f64,
    /// D_n, normal damping, N·s/m^1.5.
    pub dn: f64,
    /// K_t, tangential stiffness, N/m^1.5.
    pub kt: f64,
    /// D_t, tangential damping, N·s/m^1.5.
    pub dt: f64,
    /// μ, Coulomb friction coefficient (also sets X_n = 0.5 μ y_hip^des in eq. 4).
    pub mu: f64,
    /// How penetration is measured at risers.
    pub geometry: ContactGeometry,
}

impl Default for ContactParams {
    /// K = 1.8e6 N/m^1.5 and D = 3e4 N·s/m^1.5 (normal and tangential alike) are the ground the
    /// study of section 4's table over K × D found (README, "The ground behind the 2000 N";
    /// `biped ground`): the stiffest sensible ground on which the paper's case meets the whole
    /// table, the vertical force below 2000 N included, and every generalisation case walks.
    /// Physically: 4.0 mm of static penetration under the whole walker (460 N); eq. (2)'s d^1.5
    /// is Hertz's law, and this K is a 3-cm rubber foot of contact modulus 7.8 MPa on a rigid
    /// floor; the standing walker bounces on it at ζ = 0.34 and a landing returns 0.17 of its
    /// speed. (The earlier default, K = 1e7 and D = 2e5, a hard-rubber foot with nearly plastic
    /// landings, is [`ContactParams::hard`]: there every landing peaks at 3–4 kN.) μ = 0.35 is a
    /// hard sole on a smooth floor; with y_hip^des = 0.845 m it sets X_n = 0.148 m, steps of
    /// about 0.29 m, the paper's ~52 steps in 20 s (docs/model.md, "Controller findings").
    /// Outline geometry: see [`crate::terrain`].
    fn default() -> Self {
        Self {
            kn: 1.8e6,
            dn: 3.0e4,
            kt: 1.8e6,
            dt: 3.0e4,
            mu: 0.35,
            geometry: ContactGeometry::Outline,
        }
    }
}

impl ContactParams {
    /// The earlier default ground (preset `paper-hard-ground`): K = 1e7 N/m^1.5 (1.3 mm static
    /// penetration), D = 2e5 N·s/m^1.5 (D/K = 0.02 s, the ratio spatial_v2's examples use; the
    /// standing walker at ζ ≈ 0.7, a landing nearly plastic, restitution 0.04).
    pub fn hard() -> Self {
        Self {
            kn: 1.0e7,
            dn: 2.0e5,
            kt: 1.0e7,
            dt: 2.0e5,
            ..Self::default()
        }
    }
}

impl ContactParams {
    /// Checks the constants; the error names the offending one.
    pub fn validate(&self) -> Result<(), Error> {
        for (what, v) in [
            ("kn", self.kn),
            ("kt", self.kt),
            ("dn", self.dn),
            ("dtan", self.dt),
            ("mu", self.mu),
        ] {
            if !v.is_finite() || v <= 0.0 {
                return Err(Error::Invalid {
                    what,
                    message: format!("must be a positive number (got {v})"),
                });
            }
        }
        Ok(())
    }
}

/// Contact state of one foot: the ground's tangential deformation and the face it belongs to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FootContact {
    /// Tangential deformation `u` of eq. (2), m (along the face tangent, `t = (n_y, −n_x)`).
    pub u: f64,
    /// The face the deformation was built on; a new face starts from `u = 0`.
    pub face: Option<Face>,
}

/// Everything eq. (2) gives for one foot at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ContactEval {
    /// World-frame force on the foot, N.
    pub force: [f64; 2],
    /// Normal force F_n ≥ 0, N.
    pub normal_force: f64,
    /// Tangential force F_t (along `t`), N.
    pub tangential_force: f64,
    /// Penetration depth d, m (0 when not below the surface).
    pub depth: f64,
    /// Penetration rate ḋ, m/s.
    pub depth_rate: f64,
    /// Time derivative of the deformation state, m/s.
    pub u_dot: f64,
    /// F_n > 0.
    pub in_contact: bool,
    /// The tangential force is clipped at the friction cone.
    pub slipping: bool,
    /// Face pressed on, if below the surface.
    pub face: Option<Face>,
    /// Unit normal of that face.
    pub normal: [f64; 2],
}

/// Paper eq. (2) in a face's own frame: normal force, clipped tangential force and the rate of the
/// deformation state, from depth `d`, its rate, the deformation `u` and the tangential velocity.
/// Returns `(F_n, F_t, u̇, in_contact, slipping)`.
#[inline]
pub fn eq2(
    p: &ContactParams,
    d: f64,
    d_rate: f64,
    u: f64,
    v_t: f64,
) -> (f64, f64, f64, bool, bool) {
    let relax = -(p.kt / p.dt) * u;
    if d <= 0.0 {
        return (0.0, 0.0, relax, false, false);
    }
    let dr = libm::sqrt(d);
    let fn_ = dr * (p.kn * d + p.dn * d_rate);
    if fn_ <= 0.0 {
        return (0.0, 0.0, relax, false, false);
    }
    let ft = -dr * (p.kt * u + p.dt * v_t);
    let limit = p.mu * fn_;
    if ft.abs() > limit {
        let ft_c = limit.copysign(ft);
        let u_dot = -(ft_c / dr + p.kt * u) / p.dt;
        (fn_, ft_c, u_dot, true, true)
    } else {
        (fn_, ft, v_t, true, false)
    }
}

/// Evaluates the contact of a foot at world position `p` with velocity `v` and deformation
/// state `state` (the deformation counts only on the face it was built on).
#[inline]
pub fn evaluate(
    params: &ContactParams,
    terrain: &Terrain,
    p: [f64; 2],
    v: [f64; 2],
    state: &FootContact,
) -> ContactEval {
    of_surface(params, terrain.surface(p, params.geometry), v, state)
}

/// [`evaluate`] with the terrain's plateau heights looked up in `heights` (the same numbers).
#[inline]
pub fn evaluate_cached(
    params: &ContactParams,
    terrain: &Terrain,
    heights: &mut Heights,
    p: [f64; 2],
    v: [f64; 2],
    state: &FootContact,
) -> ContactEval {
    of_surface(
        params,
        terrain.surface_cached(p, params.geometry, heights),
        v,
        state,
    )
}

/// Eq. (2) at the penetration `surface` found for a foot moving at `v`.
#[inline(always)]
fn of_surface(
    params: &ContactParams,
    surface: Option<crate::terrain::Surface>,
    v: [f64; 2],
    state: &FootContact,
) -> ContactEval {
    match surface {
        None => ContactEval {
            u_dot: -(params.kt / params.dt) * state.u,
            normal: [0.0, 1.0],
            ..ContactEval::default()
        },
        Some(s) => {
            let n = s.normal;
            let t = [n[1], -n[0]];
            let u = if state.face == Some(s.face) {
                state.u
            } else {
                0.0
            };
            let d_rate = -(v[0] * n[0] + v[1] * n[1]);
            let v_t = v[0] * t[0] + v[1] * t[1];
            let (fn_, ft, u_dot, in_contact, slipping) = eq2(params, s.depth, d_rate, u, v_t);
            ContactEval {
                force: [fn_ * n[0] + ft * t[0], fn_ * n[1] + ft * t[1]],
                normal_force: fn_,
                tangential_force: ft,
                depth: s.depth,
                depth_rate: d_rate,
                u_dot,
                in_contact,
                slipping,
                face: Some(s.face),
                normal: n,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::FaceKind;

    fn flat() -> (ContactParams, Terrain) {
        (ContactParams::hard(), Terrain::Flat)
    }

    #[test]
    fn no_force_above_ground() {
        let (p, t) = flat();
        for y in [1e-9, 1e-3, 0.5] {
            let e = evaluate(&p, &t, [0.3, y], [0.1, -2.0], &FootContact::default());
            assert_eq!(e.force, [0.0, 0.0]);
            assert!(!e.in_contact);
        }
    }

    #[test]
    fn normal_force_matches_eq2_by_hand() {
        let (p, t) = flat();
        // d = 1 mm, sinking at 0.1 m/s: F = 1e7·1e-3^1.5 + 2e5·1e-3^0.5·0.1.
        let e = evaluate(&p, &t, [0.0, -1e-3], [0.0, -0.1], &FootContact::default());
        let expect = 1e7 * 1e-3f64.powf(1.5) + 2e5 * 1e-3f64.sqrt() * 0.1;
        assert!(
            (e.force[1] - expect).abs() < 1e-9 * expect,
            "{} vs {expect}",
            e.force[1]
        );
        assert!((e.force[1] - (316.227766 + 632.455532)).abs() < 1e-4);
        // Rising fast enough: the ground cannot follow, no force.
        let e = evaluate(&p, &t, [0.0, -1e-3], [0.0, 1.0], &FootContact::default());
        assert_eq!(e.normal_force, 0.0);
    }

    #[test]
    fn friction_sticks_then_slips() {
        let (p, t) = flat();
        let face = t.surface([0.0, -1e-3], p.geometry).map(|s| s.face);
        // Small deformation: sticking, F_x = −K_t d^0.5 u, u̇ = v_t.
        let st = FootContact { u: 1e-6, face };
        let e = evaluate(&p, &t, [0.0, -1e-3], [0.0, 0.0], &st);
        assert!(!e.slipping);
        let expect = -1e7 * 1e-3f64.sqrt() * 1e-6;
        assert!((e.force[0] - expect).abs() < 1e-9);
        // Large deformation: clipped at μ F_n.
        let st = FootContact { u: 1e-2, face };
        let e = evaluate(&p, &t, [0.0, -1e-3], [0.0, 0.0], &st);
        assert!(e.slipping);
        assert!((e.force[0] + p.mu * e.normal_force).abs() < 1e-9);
        // The slip rate reproduces the clipped force through the spring-damper.
        let dr = 1e-3f64.sqrt();
        let ft = -dr * (p.kt * st.u + p.dt * e.u_dot);
        assert!((ft - e.tangential_force).abs() < 1e-6);
    }

    #[test]
    fn deformation_resets_on_a_new_face() {
        let (p, t) = flat();
        let st = FootContact {
            u: 1e-4,
            face: Some(Face {
                index: 99,
                kind: FaceKind::Top,
            }),
        };
        let e = evaluate(&p, &t, [0.0, -1e-3], [0.0, 0.0], &st);
        assert_eq!(e.tangential_force, 0.0);
    }
}
