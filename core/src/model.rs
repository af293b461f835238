//! The walker's constant description (Table 1) and its kinematics.
//!
//! Conventions (docs/model.md, "Conventions"): x forward, y up, angles counter-clockwise from the
//! vertical, `u(φ) = (−sin φ, cos φ)` the unit vector along a link from its lower to its upper joint.
//! The generalized coordinates are the paper's (eq. 1)
//! `q = [x_c, y_c, θst0, θst1, θst2, θsw2, θsw1]`, with the floating base at the support foot.
//!
//! Internally every position-level quantity is written in *absolute* link angles
//! `φ = [φ1 … φ5]` (support shank, support thigh, torso, swing thigh, swing shank). Each point of
//! the walker is then `base + Σ_k c_k u(φ_k)` with constant coefficients `c_k`, which makes the
//! mass matrix, the bias forces and the Jacobians short closed forms (see [`crate::dynamics`]).
//! [`Model`] holds those constants, computed once from [`BodyParams`]; it never changes during a
//! run, like MuJoCo's `mjModel`.

use crate::error::Error;
use serde::{Deserialize, Serialize};

/// Number of generalized coordinates (paper eq. 1).
pub const NQ: usize = 7;
/// Number of links (and of absolute link angles).
pub const NL: usize = 5;

/// One rigid link of the walker.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Link {
    /// Mass, kg.
    pub mass: f64,
    /// Moment of inertia about the link's own centre of mass, kg·m².
    pub inertia: f64,
    /// Distance between the link's two joints (for the torso: hip to top), m.
    pub length: f64,
    /// Distance of the centre of mass from the link's **lower** joint along the link, m
    /// (the foot for a shank, the knee for a thigh, the hip for the torso; docs/model.md,
    /// "Mass distribution").
    pub com: f64,
}

/// Physical parameters of the walker. Both legs are identical.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyParams {
    /// Torso (Table 1: M_to, J_to, L_to, L_to1).
    pub torso: Link,
    /// Thigh, each leg (Table 1: M_th, J_th, L_th, L_th1).
    pub thigh: Link,
    /// Shank, each leg (Table 1: M_sh, J_sh, L_sh, L_sh1).
    pub shank: Link,
    /// Gravitational acceleration along −y, m/s² (9.81 in the paper's case).
    pub gravity: f64,
}

impl BodyParams {
    /// The paper's Table 1.
    pub const fn table1() -> Self {
        Self {
            torso: Link {
                mass: 28.212,
                inertia: 0.461344,
                length: 0.439,
                com: 0.208,
            },
            thigh: Link {
                mass: 6.546,
                inertia: 0.096527,
                length: 0.42,
                com: 0.231,
            },
            shank: Link {
                mass: 2.792,
                inertia: 0.068624,
                length: 0.49,
                com: 0.35,
            },
            gravity: 9.81,
        }
    }

    /// Checks that every parameter describes a physical body: positive, finite masses, inertias and
    /// lengths, centres of mass on their links, gravity finite and non-negative.
    pub fn validate(&self) -> Result<(), Error> {
        let invalid = |what, message| Err(Error::Invalid { what, message });
        for (name, l) in [
            ("torso", self.torso),
            ("thigh", self.thigh),
            ("shank", self.shank),
        ] {
            let finite = l.mass.is_finite()
                && l.inertia.is_finite()
                && l.length.is_finite()
                && l.com.is_finite();
            if !finite {
                return invalid(name, "parameters must be finite numbers".into());
            }
            if l.mass <= 0.0 || l.inertia <= 0.0 || l.length <= 0.0 {
                return invalid(
                    name,
                    format!(
                        "mass, inertia and length must be positive (got m={}, J={}, L={})",
                        l.mass, l.inertia, l.length
                    ),
                );
            }
            if l.com < 0.0 || l.com > l.length {
                return invalid(
                    name,
                    format!(
                        "centre of mass {} m must lie on the link (0..{} m)",
                        l.com, l.length
                    ),
                );
            }
        }
        if !self.gravity.is_finite() || self.gravity < 0.0 {
            return invalid(
                "gravity",
                format!("must be finite and non-negative (got {})", self.gravity),
            );
        }
        Ok(())
    }

    /// m_total = m_tor + 2(m_sh + m_th) (paper, below eq. 23).
    pub fn total_mass(&self) -> f64 {
        self.torso.mass + 2.0 * (self.thigh.mass + self.shank.mass)
    }
}

impl Default for BodyParams {
    fn default() -> Self {
        Self::table1()
    }
}

/// Which physical leg plays the support role.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Side {
    /// The right leg (the support leg of Table 2).
    Right,
    /// The left leg.
    Left,
}

impl Side {
    /// The other leg.
    pub fn other(self) -> Self {
        match self {
            Side::Right => Side::Left,
            Side::Left => Side::Right,
        }
    }
    /// Lower-case name, as written in traces.
    pub fn name(self) -> &'static str {
        match self {
            Side::Right => "right",
            Side::Left => "left",
        }
    }
    /// Index of this leg in per-leg arrays (`[right, left]`).
    pub fn index(self) -> usize {
        match self {
            Side::Right => 0,
            Side::Left => 1,
        }
    }
}

/// A point of the walker, as a constant combination `base + Σ_k coef[k]·u(φ_k)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointCoef(pub [f64; NL]);

/// Constants derived from [`BodyParams`]: everything the dynamics needs that does not depend on
/// the state. Build it once with [`Model::new`] and share it between states.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The parameters this model was built from.
    pub body: BodyParams,
    /// Total mass, kg.
    pub m_total: f64,
    /// Link masses in link order (st shank, st thigh, torso, sw thigh, sw shank), kg.
    pub link_mass: [f64; NL],
    /// Link inertias about their COMs, in link order, kg·m².
    pub link_inertia: [f64; NL],
    /// COM coefficients of each link: row i gives link i's COM as `base + Σ_k a[i][k] u(φ_k)`.
    pub com_coef: [[f64; NL]; NL],
    /// `b_k = Σ_i m_i a_ik`: first moment of mass carried by each absolute angle, kg·m.
    pub b: [f64; NL],
    /// `S_jk = Σ_i m_i a_ij a_ik`, kg·m².
    pub s: [[f64; NL]; NL],
    /// Reduced (COM-frame) inertia constants `S_jk − b_j b_k / m_total`, kg·m².
    pub s_red: [[f64; NL]; NL],
    /// Knee of the support leg.
    pub knee_st: PointCoef,
    /// Hip joint.
    pub hip: PointCoef,
    /// Torso centre of mass.
    pub torso_com: PointCoef,
    /// Top of the torso.
    pub torso_top: PointCoef,
    /// Knee of the swing leg.
    pub knee_sw: PointCoef,
    /// Swing foot.
    pub foot_sw: PointCoef,
}

impl Model {
    /// Builds the model, refusing parameters that are not physical.
    pub fn new(body: BodyParams) -> Result<Self, Error> {
        body.validate()?;
        let (sh, th, to) = (body.shank, body.thigh, body.torso);
        let link_mass = [sh.mass, th.mass, to.mass, th.mass, sh.mass];
        let link_inertia = [sh.inertia, th.inertia, to.inertia, th.inertia, sh.inertia];
        // Support knee = foot + L_sh u1, hip = knee + L_th u2, torso COM = hip + L_to1 u3,
        // swing knee = hip − L_th u4, swing foot = knee_sw − L_sh u5; a COM lies `com` above its
        // lower joint, so on the swing leg it is (L − com) below the upper joint.
        let com_coef = [
            [sh.com, 0.0, 0.0, 0.0, 0.0],
            [sh.length, th.com, 0.0, 0.0, 0.0],
            [sh.length, th.length, to.com, 0.0, 0.0],
            [sh.length, th.length, 0.0, -(th.length - th.com), 0.0],
            [sh.length, th.length, 0.0, -th.length, -(sh.length - sh.com)],
        ];
        let m_total = link_mass.iter().sum::<f64>();
        let mut b = [0.0; NL];
        let mut s = [[0.0; NL]; NL];
        for i in 0..NL {
            for j in 0..NL {
                b[j] += link_mass[i] * com_coef[i][j];
                for k in 0..NL {
                    s[j][k] += link_mass[i] * com_coef[i][j] * com_coef[i][k];
                }
            }
        }
        let mut s_red = [[0.0; NL]; NL];
        for j in 0..NL {
            for k in 0..NL {
                s_red[j][k] = s[j][k] - b[j] * b[k] / m_total;
            }
        }
        Ok(Self {
            body,
            m_total,
            link_mass,
            link_inertia,
            com_coef,
            b,
            s,
            s_red,
            knee_st: PointCoef([sh.length, 0.0, 0.0, 0.0, 0.0]),
            hip: PointCoef([sh.length, th.length, 0.0, 0.0, 0.0]),
            torso_com: PointCoef([sh.length, th.length, to.com, 0.0, 0.0]),
            torso_top: PointCoef([sh.length, th.length, to.length, 0.0, 0.0]),
            knee_sw: PointCoef([sh.length, th.length, 0.0, -th.length, 0.0]),
            foot_sw: PointCoef([sh.length, th.length, 0.0, -th.length, -sh.length]),
        })
    }

    /// The Table 1 walker.
    pub fn table1() -> Self {
        Self::new(BodyParams::table1()).expect("Table 1 parameters are valid")
    }
}

/// Absolute link angles `φ = [φ1 … φ5]` from the relative joint angles of `q` (docs/model.md).
#[inline]
pub fn absolute_angles(q: &[f64; NQ]) -> [f64; NL] {
    let p1 = q[2];
    let p2 = p1 + q[3];
    let p3 = p2 + q[4];
    let p4 = p3 + q[5];
    let p5 = p4 + q[6];
    [p1, p2, p3, p4, p5]
}

/// Absolute link angular rates from `q̇` (the same linear map as [`absolute_angles`]).
#[inline]
pub fn absolute_rates(qd: &[f64; NQ]) -> [f64; NL] {
    absolute_angles(qd)
}

/// Position-level cache: the base and the sine and cosine of each absolute angle. Every
/// kinematic and dynamic quantity at one configuration is built from this, so each trigonometric
/// function is evaluated once per configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Support foot position (x_c, y_c), m.
    pub base: [f64; 2],
    /// Absolute link angles, rad.
    pub phi: [f64; NL],
    /// sin φ_k.
    pub sin: [f64; NL],
    /// cos φ_k.
    pub cos: [f64; NL],
}

impl Pose {
    /// Evaluates the pose of configuration `q`.
    #[inline]
    pub fn new(q: &[f64; NQ]) -> Self {
        let phi = absolute_angles(q);
        let mut sin = [0.0; NL];
        let mut cos = [0.0; NL];
        for k in 0..NL {
            let (s, c) = libm::sincos(phi[k]);
            sin[k] = s;
            cos[k] = c;
        }
        Self {
            base: [q[0], q[1]],
            phi,
            sin,
            cos,
        }
    }

    /// World position of a point.
    #[inline]
    pub fn point(&self, c: &PointCoef) -> [f64; 2] {
        let mut p = self.base;
        for k in 0..NL {
            p[0] -= c.0[k] * self.sin[k];
            p[1] += c.0[k] * self.cos[k];
        }
        p
    }

    /// World velocity of a point, given the base velocity and the absolute angular rates.
    #[inline]
    pub fn point_velocity(&self, c: &PointCoef, base_vel: [f64; 2], phid: &[f64; NL]) -> [f64; 2] {
        let mut v = base_vel;
        for k in 0..NL {
            // d/dt u(φ) = w(φ) φ̇ with w(φ) = (−cos φ, −sin φ).
            v[0] -= c.0[k] * self.cos[k] * phid[k];
            v[1] -= c.0[k] * self.sin[k] * phid[k];
        }
        v
    }

    /// Jacobian of a point with respect to the generalized coordinates `q` (2×7, row-major).
    pub fn point_jacobian(&self, c: &PointCoef) -> [[f64; NQ]; 2] {
        // ∂p/∂φ_k = c_k w(φ_k); φ_k depends on q[2..=k+2] with coefficient 1, so column j of the
        // q-Jacobian sums the φ-columns k ≥ j − 2.
        let mut dphi = [[0.0; NL]; 2];
        for k in 0..NL {
            dphi[0][k] = -c.0[k] * self.cos[k];
            dphi[1][k] = -c.0[k] * self.sin[k];
        }
        let mut j = [[0.0; NQ]; 2];
        j[0][0] = 1.0;
        j[1][1] = 1.0;
        for r in 0..2 {
            let mut acc = 0.0;
            for k in (0..NL).rev() {
                acc += dphi[r][k];
                j[r][k + 2] = acc;
            }
        }
        j
    }
}

/// Named points of the walker at one configuration, in world coordinates (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Points {
    /// Support foot.
    pub foot_st: [f64; 2],
    /// Support knee.
    pub knee_st: [f64; 2],
    /// Hip joint.
    pub hip: [f64; 2],
    /// Torso centre of mass.
    pub torso_com: [f64; 2],
    /// Top of the torso.
    pub torso_top: [f64; 2],
    /// Swing knee.
    pub knee_sw: [f64; 2],
    /// Swing foot.
    pub foot_sw: [f64; 2],
    /// Whole-body centre of mass.
    pub com: [f64; 2],
}

impl Model {
    /// Forward kinematics of every joint, both feet, the torso COM and the whole-body COM.
    pub fn points(&self, q: &[f64; NQ]) -> Points {
        let pose = Pose::new(q);
        Points {
            foot_st: pose.base,
            knee_st: pose.point(&self.knee_st),
            hip: pose.point(&self.hip),
            torso_com: pose.point(&self.torso_com),
            torso_top: pose.point(&self.torso_top),
            knee_sw: pose.point(&self.knee_sw),
            foot_sw: pose.point(&self.foot_sw),
            com: self.com(&pose),
        }
    }

    /// Whole-body centre of mass: `base + Σ_k (b_k / m) u(φ_k)`.
    pub fn com(&self, pose: &Pose) -> [f64; 2] {
        let mut c = [0.0; NL];
        for (k, ck) in c.iter_mut().enumerate() {
            *ck = self.b[k] / self.m_total;
        }
        pose.point(&PointCoef(c))
    }

    /// Jacobian of the support foot (the base): `[I₂ 0]`.
    pub fn jacobian_foot_st(&self) -> [[f64; NQ]; 2] {
        let mut j = [[0.0; NQ]; 2];
        j[0][0] = 1.0;
        j[1][1] = 1.0;
        j
    }

    /// Jacobian of the swing foot with respect to `q` (2×7).
    pub fn jacobian_foot_sw(&self, q: &[f64; NQ]) -> [[f64; NQ]; 2] {
        Pose::new(q).point_jacobian(&self.foot_sw)
    }

    /// Kinetic, potential (zero at y = 0) and total energy, J.
    pub fn energy(&self, q: &[f64; NQ], qd: &[f64; NQ]) -> Energy {
        self.energy_at(&Pose::new(q), qd)
    }

    /// [`Model::energy`] at an already evaluated pose (a walk's samples reuse the step's).
    pub fn energy_at(&self, pose: &Pose, qd: &[f64; NQ]) -> Energy {
        let phid = absolute_rates(qd);
        let base_vel = [qd[0], qd[1]];
        let g = self.body.gravity;
        let mut kinetic = 0.0;
        let mut potential = 0.0;
        for i in 0..NL {
            let c = PointCoef(self.com_coef[i]);
            let v = pose.point_velocity(&c, base_vel, &phid);
            let p = pose.point(&c);
            kinetic += 0.5 * self.link_mass[i] * (v[0] * v[0] + v[1] * v[1])
                + 0.5 * self.link_inertia[i] * phid[i] * phid[i];
            potential += self.link_mass[i] * g * p[1];
        }
        Energy {
            kinetic,
            potential,
            total: kinetic + potential,
        }
    }
}

/// Mechanical energy of the walker, J.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Energy {
    /// Σ ½ m v² + ½ J ω² over the links.
    pub kinetic: f64,
    /// Σ m g y over the links (zero at y = 0).
    pub potential: f64,
    /// kinetic + potential.
    pub total: f64,
}

/// The joint angles of the paper's Table 2, `[θst0, θst1, θst2, θsw2, θsw1]`, rad: the walker
/// at rest at the middle support moment, hip above the support foot, swing foot forward.
pub const TABLE2_ANGLES: [f64; NL] = [-0.364, 0.792, -0.428, 0.997, -0.540];

/// The initial configuration of Table 2 with the support foot at the origin.
pub const TABLE2_Q: [f64; NQ] = {
    let mut q = [0.0; NQ];
    let mut i = 0;
    while i < NL {
        q[i + 2] = TABLE2_ANGLES[i];
        i += 1;
    }
    q
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table2_kinematics_match_the_conventions() {
        let m = Model::table1();
        let p = m.points(&TABLE2_Q);
        // docs/model.md: hip almost exactly above the support foot at about 0.840 m, torso upright,
        // swing foot at about (0.569, 0.172).
        assert!(p.hip[0].abs() < 1e-3, "hip x = {}", p.hip[0]);
        assert!((p.hip[1] - 0.840).abs() < 1e-3, "hip y = {}", p.hip[1]);
        assert!((p.foot_sw[0] - 0.569).abs() < 1e-3, "{:?}", p.foot_sw);
        assert!((p.foot_sw[1] - 0.172).abs() < 1e-3, "{:?}", p.foot_sw);
        let phi = absolute_angles(&TABLE2_Q);
        assert!(phi[2].abs() < 1e-12, "torso angle {}", phi[2]);
        // The COM is ahead of the support foot, so the walker falls forward.
        assert!(p.com[0] > 0.0);
    }

    #[test]
    fn total_mass_is_table1s() {
        assert!((BodyParams::table1().total_mass() - 46.888).abs() < 1e-9);
        assert!((Model::table1().m_total - 46.888).abs() < 1e-9);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let m = Model::table1();
        let q = [0.1, -0.02, -0.3, 0.7, -0.4, 1.0, -0.6];
        let j = m.jacobian_foot_sw(&q);
        let h = 1e-7;
        for c in 0..NQ {
            let mut qp = q;
            let mut qm = q;
            qp[c] += h;
            qm[c] -= h;
            let fp = m.points(&qp).foot_sw;
            let fm = m.points(&qm).foot_sw;
            for r in 0..2 {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                assert!(
                    (fd - j[r][c]).abs() < 1e-7,
                    "J[{r}][{c}] {} vs {fd}",
                    j[r][c]
                );
            }
        }
    }

    #[test]
    fn invalid_parameters_are_refused() {
        let mut b = BodyParams::table1();
        b.thigh.mass = -1.0;
        assert!(Model::new(b).is_err());
        let mut b = BodyParams::table1();
        b.shank.com = 0.6;
        assert!(Model::new(b).is_err());
        let mut b = BodyParams::table1();
        b.torso.inertia = f64::NAN;
        assert!(Model::new(b).is_err());
    }
}
